//! What every backend does, as families of operations, one trait each: [`Lookup2d`],
//! [`LookupMip2d`] (mip-mapped 2D lookups), [`Volumes`] (1D, 3D, carving), [`Environments`]
//! (cube and sphere maps, prefiltered environments), [`Procedurals`], [`Barycentrics`],
//! [`MipChains`] (2D, 3D and cube chains, prefiltered environments), [`Gradients`];
//! [`Backend`] is all of them. Two implementations: [`Cpu`](crate::Cpu) and [`Gpu`](crate::Gpu),
//! and [`AnyBackend`], either of them chosen at run time.
//!
//! Each family's public methods check their input once, here (`check.rs`), and hand a checked
//! call to the backend's core (a `*_core` method, reachable with checked input only). A new
//! family is a new trait beside these, added to [`Backend`] and [`crate::prelude`].
//!
//! ```
//! use texsample::prelude::*; // the family traits
//! use texsample::{Cpu, Filter, Sampler, Texture2d, Wrap};
//! fn mean<B: Backend>(b: &B, tex: &Texture2d) -> Result<f32, texsample::Error> {
//!     let t = b.upload_2d(tex)?;
//!     let out = b.sample_2d(&t, &Sampler::new(Filter::Linear, Wrap::Clamp), &[glam::Vec2::splat(0.5)])?;
//!     Ok(out[0].x)
//! }
//! assert_eq!(mean(&Cpu::new(), &Texture2d::from_r32f(2, 1, &[0.0, 1.0])?)?, 0.5);
//! # Ok::<(), texsample::Error>(())
//! ```

mod any;
mod barycentrics;
pub(crate) mod check;
mod environments;
mod gradients;
mod lookup2d;
mod lookup_mip2d;
mod mip_chains;
mod procedurals;
mod volumes;

pub use any::{
    AnyBackend, AnyBackendRef, AnyMipTexture2d, AnyMipTextureCube, AnyTexture, AnyTexture1d,
    AnyTexture2d, AnyTexture3d, AnyTextureCube,
};
pub use barycentrics::Barycentrics;
pub use check::{
    BaryCall, Call, CubeCall, CubeLodCall, Lookup1dCall, Lookup2dCall, Lookup3dCall,
    MipLookup2dCall, MirrorCall, ProceduralCall, SphereLookupCall, SphereUvCall, TexInfo,
};
pub(crate) use environments::latlong_sampler;
pub use environments::Environments;
pub use gradients::{
    Backward2dCall, Backward3dCall, BackwardCubeCall, BackwardCubeLodCall, BackwardMip2dCall, Grad,
    Grad2d, Grad3d, GradCube, Gradients, Wrt,
};
pub use lookup2d::Lookup2d;
pub use lookup_mip2d::LookupMip2d;
pub use mip_chains::MipChains;
pub use procedurals::{Procedurals, MAX_BAKE_TEXELS};
pub use volumes::Volumes;

/// Every family: what tests, benchmarks and the command line are written against.
pub trait Backend:
    Lookup2d + LookupMip2d + MipChains + Volumes + Environments + Procedurals + Barycentrics + Gradients
{
    /// A one-line description: backend, adapter, threads.
    fn describe(&self) -> String;
}
