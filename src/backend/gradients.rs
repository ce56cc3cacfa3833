//! The backward passes of the lookups: what a differentiable renderer or an optimizer needs
//! from a texture lookup, deterministic on every device. One per lookup:
//! [`Gradients::backward_2d`], [`Gradients::backward_3d`], [`Gradients::backward_cube`] and
//! [`Gradients::backward_2d_mip`] (mip-mapped: every level's texels).
//!
//! For the loss `L` whose gradient with respect to each lookup's result is `g` (one value per
//! query and channel: the upstream gradient), [`Gradients::backward_2d`] returns
//! - `dL/dtexel`: for every texel channel, the sum over queries of (that texel's weight in the
//!   query) * g, the forward lookup's own f32 weights (8-bit ones too when the sampler asks for
//!   them), and `dL/dborder` apart (border taps and non-finite queries);
//! - `dL/dq` per query (on request, [`Wrt::TexelsAndQueries`]): the analytic derivative of the
//!   bilinear blend, `sum_c g_c d value_c / d(u, v)`, through the texture matrix when there is
//!   one. At a texel boundary (the position `x = u * n - 0.5` an integer), where bilinear has a
//!   kink, it is the right-sided derivative: the one of the cell `[floor(x), floor(x) + 1]` that
//!   the forward lookup reads. Nearest is piecewise constant: its coordinate gradient is zero.
//!   With fewer than 24 weight bits the value is a staircase; the gradient given is that of the
//!   bilinear blend through the same texels with the rounded weights.
//! - The cubic filters ([`crate::Filter::CubicBSpline`], `CatmullRom`, `CubicA75`): 16 taps (64
//!   in 3D) with the forward's product weights, some negative; `dL/dq` from the derivative of
//!   the cubic weights (continuous: no one-sided rule needed). The fixed point counts a cubic
//!   query 2 (2D) or 4 (3D) times when it picks `shift`, as |w| sums to up to 1.89 / 2.6.
//!
//! **Determinism.** Every tap's product `weight * g` (one f32 multiply, the same on every
//! device) is turned into a 64-bit integer `round(p * 2^shift)` and summed with integer adds
//! (two u32 atomics with a carry on the GPU, `i64` on the CPU): integer addition does not depend
//! on the order, so the texel gradient is the same bits at any query count, chunking, thread
//! count, run and device. `shift` ([`Grad2d::shift`]) is the largest for which no sum can
//! overflow (`N * max|g| * 2^shift < 2^62`); each tap is rounded by at most `2^-(shift + 1)`,
//! i.e. `max|g| * N * 2^-62`: for 2^20 queries and `|g| <= 1`, 2.3e-13, far below the f32
//! rounding of the result (2^-24 relative). The price: a gradient that is tiny beside the
//! largest one keeps that absolute precision, not a relative one.
//!
//! ```
//! use glam::Vec2;
//! use texsample::prelude::*;
//! use texsample::{Cpu, Filter, Sampler, Texture2d, Wrap, Wrt};
//! // 2x1 texture (0, 1); one query halfway between the texel centers, upstream gradient 1.
//! let tex = Texture2d::from_r32f(2, 1, &[0.0, 1.0])?;
//! let s = Sampler::new(Filter::Linear, Wrap::Clamp);
//! let cpu = Cpu::new();
//! let g = cpu.backward_2d(&tex, &s, &[Vec2::new(0.5, 0.5)], &[1.0], Wrt::TexelsAndQueries)?;
//! assert_eq!(g.texels, [0.5, 0.5]); // each texel weighs one half
//! assert_eq!(g.queries[0], Vec2::new(2.0, 0.0)); // d/du of the blend: (1 - 0) * 2 texels
//! # Ok::<(), texsample::Error>(())
//! ```

use super::check;
use super::{Environments, Lookup2d, LookupMip2d, Volumes};
use crate::kernels::backward_common::from_fixed;
use crate::kernels::cube_sample_backward::CubeSampleBackward;
use crate::kernels::sample2d_backward::Sample2dBackward;
use crate::kernels::sample2d_mip_backward::Sample2dMipBackward;
use crate::kernels::sample3d_backward::Sample3dBackward;
use crate::GradientProblem;
use crate::{Error, Filter, MipQueries, MipSampler, Sampler, Sampler3d};
use glam::{Vec2, Vec3, Vec4};

/// What to differentiate with respect to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Wrt {
    /// The texels (and the border color) only.
    #[default]
    Texels,
    /// The texels and every query's coordinates.
    TexelsAndQueries,
}

/// The gradients of one backward pass, with coordinate gradients of type `Q` ([`Grad2d`],
/// [`Grad3d`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Grad<Q> {
    /// `dL/dtexel`, in the texture's layout: `width * height * channels` f32, texel `(x, y)`
    /// at `(y * width + x) * channels` (3D: `width * height * depth * channels`, texel
    /// `(x, y, z)` at `((z * height + y) * width + x) * channels`), with respect to the decoded
    /// values (an rgba8 texel's gradient is per unit of its [0, 1] value).
    pub texels: Vec<f32>,
    /// `dL/dborder`: the border color's share (border taps, non-finite queries); one-channel
    /// formats use its red channel only, `(b, 0, 0, 0)`.
    pub border: Vec4,
    /// `dL/dq`, one per query; empty unless asked for with [`Wrt::TexelsAndQueries`].
    pub queries: Vec<Q>,
    /// Fraction bits of the fixed point the texel gradient was summed in: each tap's product
    /// is rounded to a multiple of `2^-shift` (see the [module](self) notes).
    pub shift: i32,
}

/// The gradients of a 2D backward pass.
pub type Grad2d = Grad<Vec2>;
/// The gradients of a 3D backward pass.
pub type Grad3d = Grad<Vec3>;
/// The gradients of a cube backward pass ([`Gradients::backward_cube`]): `texels` holds the six
/// faces in the Vulkan order (+X, -X, +Y, -Y, +Z, -Z), each `size * size * channels` in a 2D
/// texture's layout (texel `(x, y)` of face `f` at `((f * size + y) * size + x) * channels`),
/// `border` the share of the color of directions that select no face, `queries` `d/d(x, y, z)`
/// of the direction.
pub type GradCube = Grad<Vec3>;

impl<Q> Grad<Q> {
    /// The gradients from integer sums (texel channels, then the border's `channels`), given
    /// in parts (one accumulator a thread on the CPU) that are added and turned into f32 in one
    /// pass.
    /// `slots` entries each (no parts: all zero).
    pub(crate) fn from_parts(
        parts: &[Vec<i64>],
        slots: usize,
        channels: usize,
        shift: i32,
        queries: Vec<Q>,
    ) -> Self {
        use rayon::prelude::*;
        let sum = |i: usize| parts.iter().fold(0i64, |s, p| s.wrapping_add(p[i]));
        let n = slots - channels;
        let texels = (0..n)
            .into_par_iter()
            .with_min_len(1 << 14)
            .map(|i| from_fixed(sum(i), shift))
            .collect();
        let mut border = [0.0f32; 4];
        for (c, b) in border.iter_mut().enumerate().take(channels) {
            *b = from_fixed(sum(n + c), shift);
        }
        Grad {
            texels,
            border: Vec4::from_array(border),
            queries,
            shift,
        }
    }
}

/// A checked 2D backward pass, as a backend's core receives it.
pub type Backward2dCall<'a, T> = check::Call<&'a T, Sample2dBackward, (&'a [Vec2], &'a [f32])>;
/// A checked 3D backward pass.
pub type Backward3dCall<'a, T> = check::Call<&'a T, Sample3dBackward, (&'a [Vec3], &'a [f32])>;
/// A checked mip-mapped 2D backward pass.
pub type BackwardMip2dCall<'a, T> =
    check::Call<&'a T, Sample2dMipBackward, (MipQueries<'a>, &'a [f32])>;
/// A checked cube backward pass (the upstream gradients `channels` a direction).
pub type BackwardCubeCall<'a, T> = check::Call<&'a T, CubeSampleBackward, (&'a [Vec3], &'a [f32])>;
/// A checked cube backward pass by lod (queries: direction and lod).
pub type BackwardCubeLodCall<'a, T> =
    check::Call<&'a T, CubeSampleBackward, (&'a [Vec4], &'a [f32])>;

/// Backward passes of the lookups.
pub trait Gradients: Lookup2d + LookupMip2d + Volumes + Environments {
    /// The backward pass, checked.
    #[doc(hidden)]
    fn backward_2d_core(&self, call: Backward2dCall<'_, Self::Texture2d>) -> Result<Grad2d, Error>;

    /// The 3D backward pass, checked.
    #[doc(hidden)]
    fn backward_3d_core(&self, call: Backward3dCall<'_, Self::Texture3d>) -> Result<Grad3d, Error>;

    /// The mip-mapped 2D backward pass, checked.
    #[doc(hidden)]
    fn backward_2d_mip_core(
        &self,
        call: BackwardMip2dCall<'_, Self::MipTexture2d>,
    ) -> Result<Grad2d, Error>;

    /// The backward pass of [`LookupMip2d::sample_2d_mip_into`] (every query form: explicit
    /// level, derivatives, ray cones; nearest or linear in a level, nearest or linear between
    /// levels, anisotropic probes; every wrap, border, matrix, format) for upstream gradients
    /// laid out as that call's output (`queries.len() * channels` floats).
    ///
    /// The texel gradient holds every level of the chain, one after another (level `k`,
    /// `max(1, w >> k) x max(1, h >> k)` texels in a 2D texture's layout, starting where level
    /// `k - 1` ends): a lookup between two levels hands `1 - t` of its weight to the finer and
    /// `t` to the coarser, an anisotropic one `1 / taps` to each probe. The coordinate gradient
    /// (on request) is `d/d(u, v)` at the query's lod: the blend of the levels' bilinear
    /// derivatives, summed over the probes, through the matrix; right-sided at texel boundaries.
    /// The lod itself, and the probes' count and axis, are steps of the footprint (1/256 of a
    /// level, whole taps), so their derivative, and with it that of the footprint (derivatives,
    /// cone widths, explicit lods), is zero and not returned.
    ///
    /// ```
    /// use glam::Vec2;
    /// use texsample::prelude::*;
    /// use texsample::{Cpu, LevelQuery, MipQueries, MipSampler, Sampler, Texture2d, Wrt};
    /// let base = Texture2d::from_r32f(2, 2, &[0.0, 1.0, 2.0, 3.0])?;
    /// let cpu = Cpu::new();
    /// let chain = cpu.upload_mip_2d(&cpu.mip_chain_2d(&base)?)?;
    /// // Halfway between level 0 (2x2) and level 1 (1x1), at the center.
    /// let q = [LevelQuery { uv: Vec2::splat(0.5), lod: 0.5 }];
    /// let s = MipSampler::new(Sampler::default());
    /// let g = cpu.backward_2d_mip(&chain, &s, MipQueries::Level(&q), &[1.0], Wrt::Texels)?;
    /// assert_eq!(g.texels, [0.125, 0.125, 0.125, 0.125, 0.5]); // level 0's four, then level 1's one
    /// # Ok::<(), texsample::Error>(())
    /// ```
    fn backward_2d_mip(
        &self,
        chain: &Self::MipTexture2d,
        sampler: &MipSampler,
        queries: MipQueries<'_>,
        grad_out: &[f32],
        wrt: Wrt,
    ) -> Result<Grad2d, Error> {
        let (info, levels) = self.info_mip_2d(chain)?;
        let desc = check::sample_2d_mip_desc(info, levels, sampler, queries.form())?;
        let max_g = upstream(grad_out, queries.len(), info.format.channels())?;
        let [w, h, _] = info.size;
        let desc = Sample2dMipBackward::new(
            info.format,
            [w, h],
            levels,
            sampler,
            desc.key.lod_from,
            wrt == Wrt::TexelsAndQueries,
            max_g,
            queries.len(),
        );
        self.backward_2d_mip_core(check::Call {
            tex: chain,
            desc,
            queries: (queries, grad_out),
        })
    }

    /// The cube backward pass, checked.
    #[doc(hidden)]
    fn backward_cube_core(
        &self,
        call: BackwardCubeCall<'_, Self::TextureCube>,
    ) -> Result<GradCube, Error>;

    /// The backward pass of [`Environments::sample_cube`] (nearest or bilinear, seamless or
    /// not, level 0) with the same cube, filter, seamless switch, none color and directions,
    /// for upstream gradients `grad_out` laid out as that call's output: one `Vec4` a direction
    /// (one-channel faces use its `x` only: their results' other channels are constants).
    ///
    /// The texel gradient comes back face by face ([`GradCube`]); a seamless footprint's texels
    /// on a neighbouring face get their weight there, and at a face corner, where the fourth
    /// texel is the mean of the three that exist, each of those gets a third of its weight
    /// (times f32(1/3)). Directions that select no face (zero, NaN, infinite) hand their whole
    /// gradient to `border` (the none color). The direction gradient (on request) is
    /// `d/d(x, y, z)` of `sum_c g_c value_c`: the bilinear blend's derivative in the face's
    /// (s, t) through the face projection `s = (sc / |ma| + 1) / 2` of the face the lookup
    /// selects; it is orthogonal to the direction (a lookup does not change along it) and
    /// scales as `1 / |d|`. At texel boundaries it is right-sided (as the 2D pass); where two
    /// faces tie, it is that of the face the tie rule picks (z over y over x); nearest: zero.
    ///
    /// ```
    /// use glam::{Vec3, Vec4};
    /// use texsample::prelude::*;
    /// use texsample::{Cpu, Filter, Texture2d, TextureCube, Wrt};
    /// // 2x2 faces, face i holding the value i; one direction at the center of face +Z.
    /// let faces = std::array::from_fn(|i| Texture2d::from_r32f(2, 2, &[i as f32; 4]).unwrap());
    /// let cpu = Cpu::new();
    /// let cube = cpu.upload_cube(&TextureCube::from_faces(faces)?)?;
    /// let g = cpu.backward_cube(&cube, Filter::Linear, false, Vec4::ZERO, &[Vec3::Z], &[Vec4::X], Wrt::Texels)?;
    /// // +Z is face 4: its four texels weigh a quarter each.
    /// assert_eq!(&g.texels[16..20], &[0.25; 4]);
    /// assert_eq!(g.texels.iter().sum::<f32>(), 1.0);
    /// # Ok::<(), texsample::Error>(())
    /// ```
    #[allow(clippy::too_many_arguments)]
    fn backward_cube(
        &self,
        cube: &Self::TextureCube,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        dirs: &[Vec3],
        grad_out: &[Vec4],
        wrt: Wrt,
    ) -> Result<GradCube, Error> {
        let info = self.info_cube(cube)?;
        check::sample_cube_desc(info, filter, seamless, none)?;
        let ch = info.format.channels();
        let grads = cube_upstream(grad_out, dirs.len(), ch)?;
        let max_g = max_abs(&grads, ch)?;
        let coords = wrt == Wrt::TexelsAndQueries;
        let desc = CubeSampleBackward::new(
            info.format,
            info.size[0],
            filter,
            seamless,
            none,
            coords,
            max_g,
            dirs.len(),
        );
        self.backward_cube_core(check::Call {
            tex: cube,
            desc,
            queries: (dirs, &grads),
        })
    }

    /// The cube backward pass by lod, checked.
    #[doc(hidden)]
    fn backward_cube_lod_core(
        &self,
        call: BackwardCubeLodCall<'_, Self::MipTextureCube>,
    ) -> Result<GradCube, Error>;

    /// The backward pass of [`Environments::sample_cube_lod_into`] (queries: direction in xyz,
    /// lod in w), as [`Gradients::backward_cube`] is of the level-0 lookup: the texel gradient
    /// holds every level of the chain, one after another, each its six faces (level k's faces
    /// `max(1, n >> k)` texels a side); a query between two levels hands `1 - t` of its weight
    /// to the finer level and `t` to the coarser (the lod's fraction, `mip_filter` linear). The
    /// direction gradient blends the levels' as the lookup blends their values; the lod (1/256
    /// steps) gets no gradient: a roughness or lod that a network predicts must be
    /// differentiated by other means (its effect is a staircase here).
    #[allow(clippy::too_many_arguments)]
    fn backward_cube_lod(
        &self,
        chain: &Self::MipTextureCube,
        filter: Filter,
        seamless: bool,
        mip_filter: Filter,
        none: Vec4,
        queries: &[Vec4],
        grad_out: &[Vec4],
        wrt: Wrt,
    ) -> Result<GradCube, Error> {
        let (info, levels) = self.info_cube_mip(chain)?;
        check::sample_cube_desc(info, filter, seamless, none)?;
        mip_filter.hardware_only("mip filters")?;
        let ch = info.format.channels();
        let grads = cube_upstream(grad_out, queries.len(), ch)?;
        let max_g = max_abs(&grads, ch)?;
        let desc = CubeSampleBackward::new(
            info.format,
            info.size[0],
            filter,
            seamless,
            none,
            wrt == Wrt::TexelsAndQueries,
            max_g,
            queries.len(),
        )
        .with_mips(levels, mip_filter);
        self.backward_cube_lod_core(check::Call {
            tex: chain,
            desc,
            queries: (queries, &grads),
        })
    }

    /// The backward pass of [`Volumes::sample_3d`] (nearest, trilinear or tricubic; not
    /// carving), as
    /// [`Gradients::backward_2d`] is of the 2D lookup: `grad_out` holds `queries.len() *
    /// channels` floats, the texel gradient comes back in the volume's layout and the
    /// coordinate gradient is `d/d(u, v, w)` (right-sided at kinks, through the matrix).
    fn backward_3d(
        &self,
        tex: &Self::Texture3d,
        sampler: &Sampler3d,
        queries: &[Vec3],
        grad_out: &[f32],
        wrt: Wrt,
    ) -> Result<Grad3d, Error> {
        let info = self.info_3d(tex)?;
        sampler.validate()?;
        let max_g = upstream(grad_out, queries.len(), info.format.channels())?;
        let coords = wrt == Wrt::TexelsAndQueries;
        let desc = Sample3dBackward::new(
            info.format,
            info.size,
            sampler,
            coords,
            max_g,
            queries.len(),
        );
        self.backward_3d_core(check::Call {
            tex,
            desc,
            queries: (queries, grad_out),
        })
    }

    /// The backward pass of [`Lookup2d::sample_2d_into`] with the same texture, sampler and
    /// queries, for upstream gradients `grad_out` laid out as that call's output
    /// (`queries.len() * channels` floats: 4 per query, 1 for one-channel formats). Fails with
    /// [`Error::InputLength`] for another length and [`Error::BadGradient`] for a NaN or
    /// infinite upstream gradient. The texel gradient is the same bits on every backend.
    fn backward_2d(
        &self,
        tex: &Self::Texture2d,
        sampler: &Sampler,
        queries: &[Vec2],
        grad_out: &[f32],
        wrt: Wrt,
    ) -> Result<Grad2d, Error> {
        let info = self.info_2d(tex)?;
        sampler.validate()?;
        let max_g = upstream(grad_out, queries.len(), info.format.channels())?;
        let [w, h, _] = info.size;
        let coords = wrt == Wrt::TexelsAndQueries;
        let desc =
            Sample2dBackward::new(info.format, [w, h], sampler, coords, max_g, queries.len());
        self.backward_2d_core(check::Call {
            tex,
            desc,
            queries: (queries, grad_out),
        })
    }
}

/// A cube lookup's upstream gradients (one `Vec4` a query) as the kernels read them:
/// `channels` floats a query (one-channel faces: `x`), or [`Error::InputLength`].
fn cube_upstream(
    g: &[Vec4],
    queries: usize,
    ch: usize,
) -> Result<std::borrow::Cow<'_, [f32]>, Error> {
    if g.len() != queries {
        return Err(Error::InputLength {
            what: "upstream gradients (one Vec4 per direction)",
            expected: queries,
            got: g.len(),
        });
    }
    Ok(if ch == 4 {
        std::borrow::Cow::Borrowed(bytemuck::cast_slice(g))
    } else {
        std::borrow::Cow::Owned(g.iter().map(|v| v.x).collect())
    })
}

/// Upstream gradients of `channels` values a query: their largest magnitude, or
/// [`Error::InputLength`] / [`Error::BadGradient`].
fn upstream(grads: &[f32], queries: usize, ch: usize) -> Result<f32, Error> {
    if grads.len() != queries * ch {
        return Err(Error::InputLength {
            what: "upstream gradient values (channels per query)",
            expected: queries * ch,
            got: grads.len(),
        });
    }
    max_abs(grads, ch)
}

/// The largest magnitude, or [`Error::BadGradient`] at the first non-finite value. As integers:
/// `|v|`'s bits order as `|v|` does, and NaN and infinities are the bits from 0x7f800000 up (a
/// max over u32 that vectorizes).
fn max_abs(g: &[f32], channels: usize) -> Result<f32, Error> {
    use rayon::prelude::*;
    let m = g
        .par_chunks(1 << 16)
        .map(|c| c.iter().fold(0u32, |m, v| m.max(v.to_bits() & 0x7fff_ffff)))
        .reduce(|| 0, u32::max);
    if m < 0x7f80_0000 {
        return Ok(f32::from_bits(m));
    }
    let i = g.iter().position(|v| !v.is_finite()).unwrap_or(0);
    Err(Error::BadGradient(GradientProblem {
        index: i,
        query: i / channels.max(1),
        value: g.get(i).copied().unwrap_or(f32::NAN),
    }))
}
