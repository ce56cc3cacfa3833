//! The CPU backend: every kernel's WGSL, mirrored operation for operation in f32, run in
//! parallel over all cores with rayon.

pub(crate) mod backward_common;
pub(crate) mod barycentric;
#[doc(hidden)]
pub mod common;
pub(crate) mod cube_face;
pub(crate) mod cube_prefilter;
pub(crate) mod cube_sample;
pub(crate) mod cube_sample_backward;
#[doc(hidden)]
pub mod lanes;
#[doc(hidden)]
pub mod lanes512;
pub(crate) mod mipmap2d;
pub(crate) mod mipmap3d;
#[doc(hidden)]
pub mod probe_common;
#[doc(hidden)]
pub mod procedural;
pub(crate) mod sample1d;
pub(crate) mod sample2d;
pub(crate) mod sample2d_backward;
pub(crate) mod sample2d_mip;
#[doc(hidden)]
pub mod sample2d_mip_backward;
#[doc(hidden)]
pub mod sample3d;
pub(crate) mod sample3d_backward;
pub(crate) mod sphere_map;
pub(crate) mod tasks;
pub(crate) mod texel;

use crate::backend::{
    BaryCall, CubeCall, Lookup1dCall, Lookup2dCall, Lookup3dCall, MirrorCall, ProceduralCall,
    SphereLookupCall, SphereUvCall, TexInfo,
};
use crate::{Error, Texture2d};
use glam::{Vec2, Vec3, Vec4};
pub use lanes512::Lanes;
use rayon::prelude::*;

/// Queries per task of the fused two-step calls (`mirror_cube`, `sphere_lookup`): the
/// intermediate directions or uv of one task stay in a small local buffer.
const FUSED: usize = 2048;

/// The CPU backend.
///
/// ```
/// use glam::Vec2;
/// use texsample::prelude::*;
/// use texsample::{Cpu, Filter, Sampler, Texture2d, Wrap};
/// let tex = Texture2d::from_r32f(2, 1, &[0.0, 1.0])?;
/// let cpu = Cpu::new();
/// let out = cpu.sample_2d(&tex, &Sampler::new(Filter::Linear, Wrap::Clamp), &[Vec2::new(0.5, 0.5)])?;
/// assert_eq!(out[0].x, 0.5); // halfway between the two texel centers
/// # Ok::<(), texsample::Error>(())
/// ```
#[derive(Debug)]
pub struct Cpu {
    pool: Option<rayon::ThreadPool>,
    lanes: Lanes,
    /// `lanes` is not `Lanes::Scalar`: the twins with one vector path (AVX2) take it.
    simd: bool,
    /// The backward passes keep per-thread accumulators up to this many bytes in all, shared
    /// atomics above.
    acc_bytes: usize,
}

impl Default for Cpu {
    fn default() -> Self {
        Cpu::new()
    }
}

impl Cpu {
    /// Runs on all cores (rayon's global pool).
    pub fn new() -> Self {
        Cpu {
            pool: None,
            lanes: Lanes::Avx512,
            simd: true,
            acc_bytes: backward_common::PRIVATE_BYTES,
        }
    }

    /// Runs on `threads` threads (1 for a single-threaded baseline).
    pub fn with_threads(threads: usize) -> Result<Self, Error> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
            .map_err(|e| {
                Error::io(
                    format!("cannot start {threads} CPU threads"),
                    std::io::Error::other(e),
                )
            })?;
        Ok(Cpu {
            pool: Some(pool),
            lanes: Lanes::Avx512,
            simd: true,
            acc_bytes: backward_common::PRIVATE_BYTES,
        })
    }

    /// The same backend with the vector lanes switched off: one query at a time. Results are
    /// bit-identical either way; this exists to test exactly that.
    #[doc(hidden)]
    pub fn without_simd(self) -> Self {
        self.with_lanes_at_most(Lanes::Scalar)
    }

    /// The same backend with its vector paths limited to `lanes` (the CPU's own features still
    /// decide below that): to test each path against the others on one machine.
    #[doc(hidden)]
    pub fn with_lanes_at_most(mut self, lanes: Lanes) -> Self {
        self.lanes = self.lanes.min(lanes);
        self.simd = self.lanes != Lanes::Scalar;
        self
    }

    /// The same backend with the backward passes' per-thread accumulators limited to `bytes`
    /// in all (0: always the shared atomics): to test both accumulations against each other.
    #[doc(hidden)]
    pub fn with_accumulator_bytes(mut self, bytes: usize) -> Self {
        self.acc_bytes = bytes;
        self
    }

    /// The adjoint of [`MipChains::mip_chain_2d`](crate::MipChains::mip_chain_2d): the texel gradients of every level of a `width x
    /// height` chain with `channels` a texel (the levels one after another, as
    /// [`Gradients::backward_2d_mip`](crate::Gradients::backward_2d_mip) returns them), pushed
    /// down through the box filter into the base's gradient: what fitting a base texture through
    /// mip-mapped lookups needs. Exact for the f32 formats (their chain is linear in the base);
    /// the other formats round each level, which this passes straight through. Summed in f64 in
    /// one fixed order: the same bits on every run. [`Error::InputLength`] if `level_grads` is
    /// not the chain's size.
    ///
    /// ```
    /// use texsample::Cpu;
    /// // A 2x1 base: level 1 (1x1) is the mean of the two texels, so its gradient splits in halves.
    /// let base = Cpu::new().mip_chain_2d_backward(2, 1, 1, &[1.0, 0.0, 4.0])?;
    /// assert_eq!(base, [3.0, 2.0]);
    /// # Ok::<(), texsample::Error>(())
    /// ```
    pub fn mip_chain_2d_backward(
        &self,
        width: u32,
        height: u32,
        channels: usize,
        level_grads: &[f32],
    ) -> Result<Vec<f32>, Error> {
        use crate::kernels::mipmap2d::{level_count, level_size};
        let texels: usize = (0..level_count(width, height))
            .map(|k| level_size(width, k) as usize * level_size(height, k) as usize)
            .sum();
        if level_grads.len() != texels * channels {
            return Err(Error::InputLength {
                what: "level gradient values (every level's texels, channels each)",
                expected: texels * channels,
                got: level_grads.len(),
            });
        }
        Ok(mipmap2d::mip_chain_2d_backward(
            width,
            height,
            channels,
            level_grads,
        ))
    }

    /// Threads this backend uses.
    pub fn threads(&self) -> usize {
        self.pool
            .as_ref()
            .map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }

    /// Runs `f` on this backend's threads (for baselines measured under the same conditions).
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        match &self.pool {
            Some(p) => p.install(f),
            None => f(),
        }
    }
}

/// A CPU texture is a host texture: any one this process made.
fn info(format: crate::Format, size: [u32; 3]) -> Result<TexInfo, Error> {
    Ok(TexInfo { format, size })
}

impl crate::Backend for Cpu {
    fn describe(&self) -> String {
        format!("cpu ({} threads)", self.threads())
    }
}

impl crate::Lookup2d for Cpu {
    type Texture2d = Texture2d;

    fn upload_2d(&self, tex: &Texture2d) -> Result<Texture2d, Error> {
        Ok(tex.clone())
    }

    fn format_of(tex: &Texture2d) -> crate::Format {
        tex.format()
    }

    fn info_2d(&self, tex: &Texture2d) -> Result<TexInfo, Error> {
        info(tex.format(), [tex.width(), tex.height(), 1])
    }

    fn sample_2d_core(&self, c: Lookup2dCall<'_, Texture2d>, out: &mut [f32]) -> Result<(), Error> {
        self.install(|| sample2d::sample_2d(c.tex, &c.desc, c.queries, out, self.lanes));
        Ok(())
    }

    fn derivatives_2d_core(
        &self,
        c: Lookup2dCall<'_, Texture2d>,
        out: &mut [f32],
    ) -> Result<(), Error> {
        self.install(|| sample2d::derivatives_2d(c.tex, &c.desc, c.queries, out));
        Ok(())
    }
}

impl crate::Gradients for Cpu {
    fn backward_2d_core(
        &self,
        c: crate::calls::Backward2dCall<'_, Texture2d>,
    ) -> Result<crate::Grad2d, Error> {
        let (q, g) = c.queries;
        let acc = self.acc_bytes;
        Ok(self.install(|| sample2d_backward::backward_2d(c.tex, &c.desc, q, g, acc)))
    }

    fn backward_3d_core(
        &self,
        c: crate::calls::Backward3dCall<'_, crate::Texture3d>,
    ) -> Result<crate::Grad3d, Error> {
        let (q, g) = c.queries;
        let acc = self.acc_bytes;
        Ok(self.install(|| sample3d_backward::backward_3d(c.tex, &c.desc, q, g, acc)))
    }

    fn backward_2d_mip_core(
        &self,
        c: crate::calls::BackwardMip2dCall<'_, crate::MipChain2d>,
    ) -> Result<crate::Grad2d, Error> {
        let (q, g) = c.queries;
        let acc = self.acc_bytes;
        Ok(self.install(|| sample2d_mip_backward::backward_2d_mip(c.tex, &c.desc, q, g, acc)))
    }

    fn backward_cube_lod_core(
        &self,
        c: crate::calls::BackwardCubeLodCall<'_, crate::MipChainCube>,
    ) -> Result<crate::GradCube, Error> {
        let (q, g) = c.queries;
        let acc = self.acc_bytes;
        Ok(self.install(|| cube_sample_backward::backward_cube_lod(c.tex, &c.desc, q, g, acc)))
    }

    fn backward_cube_core(
        &self,
        c: crate::calls::BackwardCubeCall<'_, crate::TextureCube>,
    ) -> Result<crate::GradCube, Error> {
        let (q, g) = c.queries;
        let acc = self.acc_bytes;
        Ok(self.install(|| cube_sample_backward::backward_cube(c.tex, &c.desc, q, g, acc)))
    }
}

impl crate::LookupMip2d for Cpu {
    type MipTexture2d = crate::MipChain2d;

    fn upload_mip_2d(&self, chain: &crate::MipChain2d) -> Result<crate::MipChain2d, Error> {
        Ok(chain.clone())
    }

    fn info_mip_2d(&self, chain: &crate::MipChain2d) -> Result<(TexInfo, u32), Error> {
        let base = &chain.levels()[0];
        let levels = chain.levels().len() as u32;
        Ok((
            info(base.format(), [base.width(), base.height(), 1])?,
            levels,
        ))
    }

    fn sample_2d_mip_core(
        &self,
        c: crate::calls::MipLookup2dCall<'_, crate::MipChain2d>,
        out: &mut [f32],
    ) -> Result<(), Error> {
        self.install(|| sample2d_mip::sample_2d_mip(c.tex, &c.desc, c.queries, out));
        Ok(())
    }
}

impl crate::Volumes for Cpu {
    type Texture1d = crate::Texture1d;
    type Texture3d = crate::Texture3d;

    fn upload_1d(&self, tex: &crate::Texture1d) -> Result<crate::Texture1d, Error> {
        Ok(tex.clone())
    }

    fn upload_3d(&self, tex: &crate::Texture3d) -> Result<crate::Texture3d, Error> {
        Ok(tex.clone())
    }

    fn info_1d(&self, tex: &crate::Texture1d) -> Result<TexInfo, Error> {
        info(tex.format(), [tex.width(), 1, 1])
    }

    fn info_3d(&self, tex: &crate::Texture3d) -> Result<TexInfo, Error> {
        info(tex.format(), [tex.width(), tex.height(), tex.depth()])
    }

    fn sample_1d_core(
        &self,
        c: Lookup1dCall<'_, crate::Texture1d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.install(|| sample1d::sample_1d(c.tex, &c.desc, c.queries, out, self.simd));
        Ok(())
    }

    fn sample_3d_core(
        &self,
        c: Lookup3dCall<'_, crate::Texture3d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.install(|| sample3d::sample_3d(c.tex, &c.desc, c.queries, out, self.simd));
        Ok(())
    }

    fn derivatives_3d_core(
        &self,
        c: Lookup3dCall<'_, crate::Texture3d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.install(|| sample3d::derivatives_3d(c.tex, &c.desc, c.queries, out));
        Ok(())
    }
}

impl crate::Procedurals for Cpu {
    fn procedural_core(&self, c: ProceduralCall<'_>, out: &mut [Vec4]) -> Result<(), Error> {
        self.install(|| procedural::procedural(&c.desc, c.queries, out, self.simd));
        Ok(())
    }
}

impl crate::Barycentrics for Cpu {
    fn barycentric_core(&self, c: BaryCall<'_>) -> Result<Vec<crate::BaryResult>, Error> {
        let (viewport, interp) = c.desc;
        Ok(self.install(|| barycentric::barycentric_all(c.tex, viewport, c.queries, interp)))
    }
}

impl crate::Environments for Cpu {
    type TextureCube = crate::TextureCube;

    fn upload_cube(&self, cube: &crate::TextureCube) -> Result<crate::TextureCube, Error> {
        Ok(cube.clone())
    }

    fn info_cube(&self, cube: &crate::TextureCube) -> Result<TexInfo, Error> {
        info(cube.format(), [cube.size(), cube.size(), 1])
    }

    fn sample_cube_core(
        &self,
        c: CubeCall<'_, crate::TextureCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let simd = self.simd;
        self.install(|| cube_sample::cube_sample_into(c.tex, &c.desc, c.queries, out, simd));
        Ok(())
    }

    type MipTextureCube = crate::MipChainCube;

    fn upload_cube_mip(&self, chain: &crate::MipChainCube) -> Result<crate::MipChainCube, Error> {
        Ok(chain.clone())
    }

    fn info_cube_mip(&self, chain: &crate::MipChainCube) -> Result<(TexInfo, u32), Error> {
        let base = &chain.levels()[0];
        let info = info(base.format(), [base.size(), base.size(), 1])?;
        Ok((info, chain.levels().len() as u32))
    }

    fn sample_cube_lod_core(
        &self,
        c: crate::calls::CubeLodCall<'_, crate::MipChainCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.install(|| cube_sample::cube_sample_lod_into(c.tex, &c.desc, c.queries, out));
        Ok(())
    }

    fn cube_coords(&self, dirs: &[Vec3]) -> Result<Vec<crate::CubeCoord>, Error> {
        Ok(self.install(|| cube_face::cube_coords(dirs)))
    }

    fn sphere_uv_core(&self, c: SphereUvCall<'_>) -> Result<Vec<Vec2>, Error> {
        let (normals, views) = c.queries;
        let simd = self.simd;
        Ok(self.install(|| sphere_map::sphere_uv(normals, views, simd)))
    }

    /// Fused on the CPU: each task reflects its directions into a small local buffer and looks
    /// them up at once (no intermediate vector of directions).
    fn mirror_cube_core(
        &self,
        c: MirrorCall<'_, crate::TextureCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let (normals, views) = c.queries;
        let simd = self.simd;
        self.install(|| {
            out.par_chunks_mut(FUSED)
                .zip(normals.par_chunks(FUSED).zip(views.par_chunks(FUSED)))
                .for_each(|(o, (n, v))| {
                    let mut r = [Vec3::ZERO; FUSED];
                    let r = &mut r[..n.len()];
                    sphere_map::reflect_into(n, v, r, simd);
                    cube_sample::cube_sample_into(c.tex, &c.desc, r, o, simd);
                })
        });
        Ok(())
    }

    /// Fused on the CPU: each task computes its sphere-map uv into a small local buffer and
    /// looks them up at once (no intermediate vector of uv).
    fn sphere_lookup_core(
        &self,
        c: SphereLookupCall<'_, Texture2d>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        let (normals, views) = c.queries;
        let (simd, lanes) = (self.simd, self.lanes);
        let one = c.tex.format().channels() == 1;
        self.install(|| {
            out.par_chunks_mut(FUSED).enumerate().for_each(|(k, o)| {
                let r = k * FUSED..k * FUSED + o.len();
                let mut uv = [Vec2::ZERO; FUSED];
                let uv = &mut uv[..o.len()];
                sphere_map::uv_into(&normals[r.clone()], views.map(|v| &v[r]), uv, simd);
                let uv = &*uv;
                if one {
                    let mut red = [0.0f32; FUSED];
                    sample2d::sample_2d(c.tex, &c.desc, uv, &mut red[..o.len()], lanes);
                    for (o, r) in o.iter_mut().zip(red) {
                        *o = Vec4::new(r, 0.0, 0.0, 1.0);
                    }
                } else {
                    sample2d::sample_2d(c.tex, &c.desc, uv, bytemuck::cast_slice_mut(o), lanes);
                }
            })
        });
        Ok(())
    }
}
