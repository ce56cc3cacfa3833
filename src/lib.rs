#![warn(missing_docs)]
//! # texsample
//!
//! Bulk texture queries: hand it a texture and millions of query points, get the sampled
//! values back, from WGSL compute kernels on the GPU (wgpu) or from the CPU, with the same math
//! on both, and an f64 reference to measure the error of either.
//!
//! ```
//! use glam::Vec2;
//! use texsample::prelude::*;
//! use texsample::{Cpu, Filter, Sampler, Texture2d, Wrap};
//!
//! // A 2x2 single-channel texture: row v = 0 is (0, 1), row v = 1 is (2, 3).
//! let tex = Texture2d::from_r32f(2, 2, &[0.0, 1.0, 2.0, 3.0])?;
//! let sampler = Sampler::new(Filter::Linear, Wrap::Clamp);
//! let queries = [Vec2::new(0.25, 0.25), Vec2::new(0.5, 0.5), Vec2::new(f32::NAN, 0.0)];
//!
//! let cpu = Cpu::new();
//! let out = cpu.sample_2d(&cpu.upload_2d(&tex)?, &sampler, &queries)?;
//! assert_eq!(out[0].x, 0.0); // the first texel's center
//! assert_eq!(out[1].x, 1.5); // the middle: the average of all four
//! assert_eq!(out[2].x, 0.0); // NaN queries get the border color (transparent black here)
//!
//! // The same on the GPU, when there is one:
//! if let Ok(gpu) = texsample::Gpu::new() {
//!     let out_gpu = gpu.sample_2d(&gpu.upload_2d(&tex)?, &sampler, &queries)?;
//!     assert!((out_gpu[1].x - 1.5).abs() < 1e-6);
//! }
//! # Ok::<(), texsample::Error>(())
//! ```
//!
//! Beyond 2D lookups: [`Texture1d`] and [`Texture3d`] with [`Volumes::sample_1d`],
//! [`Volumes::sample_3d`] (trilinear) and volumetric carving ([`Volumes::carve`], see
//! [`volume`]); procedural textures with exact stripe and checker decisions and a bake into a
//! volume ([`Procedurals::procedural`], [`Procedurals::bake`], see [`procedural`]); cube maps and sphere
//! maps ([`cube`]); perspective-correct barycentrics ([`barycentric`]).
//!
//! Conventions (one choice each, identical on GPU and CPU): texel `i` spans `[i, i+1) / n`;
//! nearest reads `floor(u * n)`; linear uses `x = u * n - 0.5`; wrap modes act on integer
//! indices; see [`Sampler`] for the handling of NaN, Inf, subnormal and large coordinates.

mod backend;
pub mod barycentric;
#[doc(hidden)]
pub mod conventions;
pub mod cpu;
pub mod cube;
mod error;
pub mod gpu;
#[doc(hidden)]
pub mod kernels;
mod lod;
#[cfg(feature = "plan")]
pub mod plan;
pub mod procedural;
pub mod reference;
mod sampler;
#[cfg(feature = "scene")]
pub mod scene;
mod texture;
pub mod volume;

pub use backend::{
    AnyBackend, AnyBackendRef, AnyMipTexture2d, AnyMipTextureCube, AnyTexture, AnyTexture1d,
    AnyTexture2d, AnyTexture3d, AnyTextureCube, Backend, Barycentrics, Environments, Grad, Grad2d,
    Grad3d, GradCube, Gradients, Lookup2d, LookupMip2d, MipChains, Procedurals, Volumes, Wrt,
    MAX_BAKE_TEXELS,
};
/// The checked calls the backends' cores receive (made only by the families' checks).
#[doc(hidden)]
pub mod calls {
    pub use crate::backend::{
        Backward2dCall, Backward3dCall, BackwardCubeCall, BackwardCubeLodCall, BackwardMip2dCall,
        BaryCall, Call, CubeCall, CubeLodCall, Lookup1dCall, Lookup2dCall, Lookup3dCall,
        MipLookup2dCall, MirrorCall, ProceduralCall, SphereLookupCall, SphereUvCall, TexInfo,
    };
}
pub use barycentric::{
    BaryQuery, BaryResult, BaryStatus, Interpolation, Triangle, Vertex, Viewport,
};
pub use cpu::Cpu;
pub use cube::{CubeCoord, CubeFace, TextureCube};
pub use error::{
    BoundsProblem, Cause, Error, GpuError, GradientProblem, MatrixProblem, PlanProblem,
    ProceduralProblem, SamplerProblem, SceneProblem, TextureProblem,
};
pub use gpu::{
    AdapterReport, Gpu, GpuMipTexture2d, GpuOptions, GpuTexture, GpuTexture1d, GpuTexture2d,
    GpuTexture3d, GpuTextureCube, Pass,
};
pub use lod::{ConeQuery, GradQuery, LevelQuery, LodFrom, MipQueries, MipSampler, LOD_RANGE};
#[cfg(feature = "plan")]
pub use plan::{
    BackendKind, Candidate, Metric, Minified2d, Plan, PlanTable, Plannable, PlannedTexture,
    PlannedTexture2d, Planner, TextureKind, Variant, SPEED_TOLERANCE,
};
pub use procedural::{Along, Procedural, ProceduralKind};
pub use sampler::{Filter, Sampler, Sampler3d, Wrap};
pub use texture::{
    ColorSpace, Format, MipChain2d, MipChain3d, MipChainCube, Texture1d, Texture2d, Texture3d,
    MAX_TEXTURE_SIZE,
};
pub use volume::Bounds;

/// The family traits, for `use texsample::prelude::*;`: every backend method in scope.
pub mod prelude {
    pub use crate::{
        Backend, Barycentrics, Environments, Gradients, Lookup2d, LookupMip2d, MipChains,
        Procedurals, Volumes,
    };
}

/// README.md's Rust examples run as doc tests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

/// The guides' Rust examples (docs/) run as doc tests too.
#[cfg(doctest)]
#[doc = include_str!("../docs/conventions.md")]
#[doc = include_str!("../docs/accuracy.md")]
#[doc = include_str!("../docs/benchmarks.md")]
#[doc = include_str!("../docs/mipmaps.md")]
#[doc = include_str!("../docs/environments.md")]
#[doc = include_str!("../docs/lookups.md")]
#[cfg_attr(feature = "plan", doc = include_str!("../docs/planning.md"))]
#[doc = include_str!("../docs/gradients.md")]
#[cfg_attr(feature = "scene", doc = include_str!("../docs/scenes.md"))]
#[doc = include_str!("../docs/architecture.md")]
pub struct GuideDoctests;
