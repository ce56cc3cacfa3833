//! What the planner needs of each kind of texture it plans for (2D, 3D, cube): its stored
//! variants, its f64 truth, its lookup on a backend, its closed-form bounds.

use super::bounds::{axis_max, diff, Stats};
use super::{PlanSampler, PlanSource, TextureKind, Variant};
use crate::prelude::*;
use crate::{
    AnyBackendRef, AnyTexture2d, AnyTexture3d, AnyTextureCube, CubeFace, Error, Filter, Format,
    Sampler, Sampler3d, Texture2d, Texture3d, TextureCube, Wrap,
};
use glam::{DVec4, Mat3, Mat4, Vec2, Vec3, Vec4};
use rayon::prelude::*;

pub mod sealed {
    use super::*;

    /// The planner's view of one kind of texture (implemented for [`Texture2d`],
    /// [`Texture3d`], [`TextureCube`]).
    pub trait Kind: Sized + Clone + Send + Sync {
        /// One query: uv, uvw, or a direction.
        type Query: Copy + Send + Sync + bytemuck::Pod;
        /// The user's settings the planner keeps: a [`Sampler`], a [`Sampler3d`], or the cube's
        /// color for directions that select no face.
        type UserSampler: Copy;
        /// The texture on a backend.
        type Any;

        fn source(&self) -> PlanSource;
        fn plan_sampler(s: &Self::UserSampler) -> Result<PlanSampler, Error>;
        /// Levels 0 ..= `max_level` of the box-filtered chain of the texture at full precision.
        fn levels(&self, max_level: u32) -> Vec<Self>;
        fn to_format(&self, f: Format) -> Self;
        fn bytes(&self) -> u64;
        /// The candidates' filter, weight bits, seamless, mip filter and taps (format, level
        /// and backend are the planner's loops).
        fn modes() -> &'static [Variant];
        /// Floats a result has.
        fn out_channels(&self) -> usize;
        /// Its meaning: the f64 bilinear (trilinear, seamless) lookup at full precision.
        fn truth(&self, s: &PlanSampler, q: &[Self::Query]) -> Vec<DVec4>;
        /// Every coordinate in [0, 1] (cubes: never, there is nothing to skip).
        fn inside(q: &[Self::Query]) -> bool;
        fn upload(b: AnyBackendRef<'_>, t: &Self) -> Result<Self::Any, Error>;
        #[allow(clippy::too_many_arguments)]
        fn sample_into(
            b: AnyBackendRef<'_>,
            t: &Self::Any,
            s: &PlanSampler,
            v: &Variant,
            inside: bool,
            q: &[Self::Query],
            out: &mut [f32],
        ) -> Result<(), Error>;
        /// The closed forms' inputs, `None` where a mode has none.
        fn stats(&self, s: &PlanSampler) -> Stats;
        /// Largest `|self - stored|` over texels and channels.
        fn storage_error(&self, stored: &Self) -> f64;
    }
}

/// A texture the [`Planner`](super::Planner) plans for: [`Texture2d`] (queries `Vec2`, with a
/// [`Sampler`]), [`Texture3d`] (`Vec3`, [`Sampler3d`]), [`TextureCube`] (directions `Vec3`,
/// with the color for directions that select no face).
pub trait Plannable: sealed::Kind {}
impl Plannable for Texture2d {}
impl Plannable for Texture3d {}
impl Plannable for TextureCube {}

fn all_in_unit(c: &[f32]) -> bool {
    let inside = |c: &[f32]| c.iter().all(|x| (0.0..=1.0).contains(x));
    if c.len() < 1 << 17 {
        inside(c)
    } else {
        c.par_chunks(1 << 15).all(inside)
    }
}

fn storage_error_of(a: &[Vec4], b: &[Vec4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(a, b)| {
            if a.is_nan() && b.is_nan() {
                0.0
            } else {
                diff(*a, *b)
            }
        })
        .fold(0.0, |m, d| if d.is_nan() { f64::NAN } else { m.max(d) })
}

fn max_abs(t: &[Vec4]) -> f64 {
    t.iter()
        .map(|v| v.abs().max_element() as f64)
        .fold(0.0, f64::max)
}

/// A full-precision copy (rgba32float, or r32float for one channel) of a format.
fn full_format(f: Format) -> Format {
    if f.channels() == 4 {
        Format::Rgba32Float
    } else {
        Format::R32Float
    }
}

/// A mode: what `Variant` says besides format, level and backend.
pub(super) const fn mode(
    filter: Filter,
    weight_bits: u32,
    seamless: bool,
    mip: Option<Filter>,
    aniso: u32,
) -> Variant {
    Variant {
        format: Format::Rgba32Float,
        filter,
        weight_bits,
        backend: super::BackendKind::Cpu,
        level: 0,
        seamless,
        mip_filter: mip,
        max_aniso: aniso,
    }
}

pub(crate) const FLAT_MODES: &[Variant] = &[
    mode(Filter::Nearest, 24, false, None, 1),
    mode(Filter::Linear, 8, false, None, 1),
    mode(Filter::Linear, 24, false, None, 1),
];

impl sealed::Kind for Texture2d {
    type Query = Vec2;
    type UserSampler = Sampler;
    type Any = AnyTexture2d;

    fn source(&self) -> PlanSource {
        PlanSource {
            kind: TextureKind::D2,
            width: self.width(),
            height: self.height(),
            depth: 1,
            format: self.format(),
        }
    }

    fn plan_sampler(s: &Sampler) -> Result<PlanSampler, Error> {
        s.validate()?;
        let matrix = s
            .matrix
            .filter(|m| *m != Mat3::IDENTITY)
            .map(|m| m.to_cols_array().to_vec());
        Ok(PlanSampler {
            wrap: vec![s.wrap_u, s.wrap_v],
            border: s.border,
            matrix,
        })
    }

    fn levels(&self, max_level: u32) -> Vec<Self> {
        let full = self.to_format(full_format(self.format()));
        let chain = crate::cpu::mipmap2d::mip_chain_2d(&full);
        chain
            .levels()
            .iter()
            .take(max_level as usize + 1)
            .cloned()
            .collect()
    }

    fn to_format(&self, f: Format) -> Self {
        Texture2d::to_format(self, f)
    }

    fn bytes(&self) -> u64 {
        self.as_bytes().len() as u64
    }

    fn modes() -> &'static [Variant] {
        FLAT_MODES
    }

    fn out_channels(&self) -> usize {
        self.format().channels()
    }

    fn truth(&self, s: &PlanSampler, q: &[Vec2]) -> Vec<DVec4> {
        let v = Variant::truth(self.format());
        crate::reference::sample_2d_all(self, &s.sampler_2d(&v, false), q)
    }

    fn inside(q: &[Vec2]) -> bool {
        all_in_unit(bytemuck::cast_slice(q))
    }

    fn upload(b: AnyBackendRef<'_>, t: &Self) -> Result<AnyTexture2d, Error> {
        b.upload_2d(t)
    }

    fn sample_into(
        b: AnyBackendRef<'_>,
        t: &AnyTexture2d,
        s: &PlanSampler,
        v: &Variant,
        inside: bool,
        q: &[Vec2],
        out: &mut [f32],
    ) -> Result<(), Error> {
        let s = s.sampler_2d(v, inside);
        b.sample_2d_into(t, &s, q, out)
    }

    fn stats(&self, s: &PlanSampler) -> Stats {
        let (w, h) = (self.width(), self.height());
        let t = self.texels_rgba();
        let at = |x: u32, y: u32| t[y as usize * w as usize + x as usize];
        let mut m = max_abs(&t);
        if s.wrap.contains(&Wrap::Border) {
            m = m.max(s.border.abs().max_element() as f64);
        }
        let dx = (0..h)
            .map(|y| axis_max(w, s.wrap[0], s.border, |x| at(x, y)))
            .fold(0.0, f64::max);
        let dy = (0..w)
            .map(|x| axis_max(h, s.wrap[1], s.border, |y| at(x, y)))
            .fold(0.0, f64::max);
        Stats::new(m, &[dx, dy])
    }

    fn storage_error(&self, stored: &Self) -> f64 {
        storage_error_of(&self.texels_rgba(), &stored.texels_rgba())
    }
}

fn texels_3d(t: &Texture3d) -> Vec<Vec4> {
    let mut v = Vec::with_capacity(t.width() as usize * t.height() as usize * t.depth() as usize);
    for z in 0..t.depth() {
        for y in 0..t.height() {
            for x in 0..t.width() {
                v.push(t.texel(x, y, z).expect("inside"));
            }
        }
    }
    v
}

impl sealed::Kind for Texture3d {
    type Query = Vec3;
    type UserSampler = Sampler3d;
    type Any = AnyTexture3d;

    fn source(&self) -> PlanSource {
        PlanSource {
            kind: TextureKind::D3,
            width: self.width(),
            height: self.height(),
            depth: self.depth(),
            format: self.format(),
        }
    }

    fn plan_sampler(s: &Sampler3d) -> Result<PlanSampler, Error> {
        s.validate()?;
        let matrix = s
            .matrix
            .filter(|m| *m != Mat4::IDENTITY)
            .map(|m| m.to_cols_array().to_vec());
        Ok(PlanSampler {
            wrap: s.wrap.to_vec(),
            border: s.border,
            matrix,
        })
    }

    fn levels(&self, max_level: u32) -> Vec<Self> {
        let full = self.to_format(full_format(self.format()));
        let chain = crate::cpu::mipmap3d::mip_chain_3d(&full);
        chain
            .levels()
            .iter()
            .take(max_level as usize + 1)
            .cloned()
            .collect()
    }

    fn to_format(&self, f: Format) -> Self {
        let size = [self.width(), self.height(), self.depth()];
        Texture3d::from_filtered(f, size, &texels_3d(self))
    }

    fn bytes(&self) -> u64 {
        self.as_bytes().len() as u64
    }

    fn modes() -> &'static [Variant] {
        FLAT_MODES
    }

    fn out_channels(&self) -> usize {
        4
    }

    fn truth(&self, s: &PlanSampler, q: &[Vec3]) -> Vec<DVec4> {
        let s = s.sampler_3d(&Variant::truth(self.format()), false);
        q.par_iter()
            .map(|q| crate::reference::sample_3d(self, &s, *q))
            .collect()
    }

    fn inside(q: &[Vec3]) -> bool {
        all_in_unit(bytemuck::cast_slice(q))
    }

    fn upload(b: AnyBackendRef<'_>, t: &Self) -> Result<AnyTexture3d, Error> {
        b.upload_3d(t)
    }

    fn sample_into(
        b: AnyBackendRef<'_>,
        t: &AnyTexture3d,
        s: &PlanSampler,
        v: &Variant,
        inside: bool,
        q: &[Vec3],
        out: &mut [f32],
    ) -> Result<(), Error> {
        let s = s.sampler_3d(v, inside);
        let out: &mut [Vec4] = bytemuck::cast_slice_mut(out);
        b.sample_3d_into(t, &s, q, out)
    }

    fn stats(&self, s: &PlanSampler) -> Stats {
        let (w, h, d) = (self.width(), self.height(), self.depth());
        let t = texels_3d(self);
        let at = |x: u32, y: u32, z: u32| t[((z * h + y) * w + x) as usize];
        let mut m = max_abs(&t);
        if s.wrap.contains(&Wrap::Border) {
            m = m.max(s.border.abs().max_element() as f64);
        }
        let (mut dx, mut dy, mut dz) = (0.0f64, 0.0f64, 0.0f64);
        for z in 0..d {
            for y in 0..h {
                dx = dx.max(axis_max(w, s.wrap[0], s.border, |x| at(x, y, z)));
            }
            for x in 0..w {
                dy = dy.max(axis_max(h, s.wrap[1], s.border, |y| at(x, y, z)));
            }
        }
        for y in 0..h {
            for x in 0..w {
                dz = dz.max(axis_max(d, s.wrap[2], s.border, |z| at(x, y, z)));
            }
        }
        Stats::new(m, &[dx, dy, dz])
    }

    fn storage_error(&self, stored: &Self) -> f64 {
        storage_error_of(&texels_3d(self), &texels_3d(stored))
    }
}

fn faces(c: &TextureCube) -> [&Texture2d; 6] {
    [0, 1, 2, 3, 4, 5].map(|i| c.face(CubeFace::from_layer(i).expect("six faces")))
}

fn cube_texels(c: &TextureCube) -> Vec<Vec4> {
    faces(c).iter().flat_map(|f| f.texels_rgba()).collect()
}

/// The cube with every face stored in `f`.
pub(crate) fn cube_to(c: &TextureCube, f: Format) -> TextureCube {
    TextureCube::from_faces(faces(c).map(|t| t.to_format(f))).expect("six faces of one size")
}

pub(crate) const CUBE_MODES: &[Variant] = &[
    mode(Filter::Nearest, 24, false, None, 1),
    mode(Filter::Linear, 24, false, None, 1),
    mode(Filter::Linear, 24, true, None, 1),
];

impl sealed::Kind for TextureCube {
    type Query = Vec3;
    type UserSampler = Vec4;
    type Any = AnyTextureCube;

    fn source(&self) -> PlanSource {
        PlanSource {
            kind: TextureKind::Cube,
            width: self.size(),
            height: self.size(),
            depth: 6,
            format: self.format(),
        }
    }

    fn plan_sampler(none: &Vec4) -> Result<PlanSampler, Error> {
        Ok(PlanSampler {
            wrap: Vec::new(),
            border: *none,
            matrix: None,
        })
    }

    fn levels(&self, max_level: u32) -> Vec<Self> {
        let full = cube_to(self, full_format(self.format()));
        let chain = crate::cpu::mipmap2d::mip_chain_cube(&full);
        chain
            .levels()
            .iter()
            .take(max_level as usize + 1)
            .cloned()
            .collect()
    }

    fn to_format(&self, f: Format) -> Self {
        cube_to(self, f)
    }

    fn bytes(&self) -> u64 {
        6 * (self.size() as u64).pow(2) * self.format().texel_bytes() as u64
    }

    fn modes() -> &'static [Variant] {
        CUBE_MODES
    }

    fn out_channels(&self) -> usize {
        4
    }

    fn truth(&self, s: &PlanSampler, q: &[Vec3]) -> Vec<DVec4> {
        q.par_iter()
            .map(|d| crate::reference::sample_cube(self, Filter::Linear, true, s.border, *d))
            .collect()
    }

    fn inside(_: &[Vec3]) -> bool {
        false
    }

    fn upload(b: AnyBackendRef<'_>, t: &Self) -> Result<AnyTextureCube, Error> {
        b.upload_cube(t)
    }

    fn sample_into(
        b: AnyBackendRef<'_>,
        t: &AnyTextureCube,
        s: &PlanSampler,
        v: &Variant,
        _: bool,
        q: &[Vec3],
        out: &mut [f32],
    ) -> Result<(), Error> {
        let out: &mut [Vec4] = bytemuck::cast_slice_mut(out);
        let (f, seamless, none) = (v.filter, v.seamless, s.border);
        b.sample_cube_into(t, f, seamless, none, q, out)
    }

    fn stats(&self, _: &PlanSampler) -> Stats {
        // Across face edges the seamless footprint pairs texels of two faces: no neighbour
        // table here, so the largest difference of any two texels stands in for D (it only
        // enters the 24-bit weights' term, 2^-24 D); nearest and clamped-edge variants have
        // no bound (their error at the edges is the cube's own).
        let t = cube_texels(self);
        let (lo, hi) = t
            .iter()
            .fold((Vec4::INFINITY, Vec4::NEG_INFINITY), |(l, h), v| {
                (l.min(*v), h.max(*v))
            });
        Stats::cube(max_abs(&t), (hi - lo).max_element() as f64)
    }

    fn storage_error(&self, stored: &Self) -> f64 {
        storage_error_of(&cube_texels(self), &cube_texels(stored))
    }
}

impl PlanSampler {
    /// The 2D sampler of `v` (mirror as clamp where `inside`).
    pub(crate) fn sampler_2d(&self, v: &Variant, inside: bool) -> Sampler {
        let w = |i: usize| super::wrap_for(self.wrap[i], inside);
        let mut s = Sampler::new(v.filter, w(0))
            .with_wrap_v(w(1))
            .with_border(self.border)
            .with_weight_bits(v.weight_bits);
        s.matrix = self
            .matrix
            .as_ref()
            .filter(|m| m.len() == 9)
            .map(|m| Mat3::from_cols_slice(m));
        s
    }

    /// The 3D sampler of `v`.
    pub(crate) fn sampler_3d(&self, v: &Variant, inside: bool) -> Sampler3d {
        let mut s = Sampler3d::new(v.filter, Wrap::Repeat)
            .with_border(self.border)
            .with_weight_bits(v.weight_bits);
        for (i, w) in self.wrap.iter().enumerate().take(3) {
            s.wrap[i] = super::wrap_for(*w, inside);
        }
        s.matrix = self
            .matrix
            .as_ref()
            .filter(|m| m.len() == 16)
            .map(|m| Mat4::from_cols_slice(m));
        s
    }
}
