//! Every operation's input checks, written once, before either backend runs: lengths, formats,
//! sampler and matrix rules, the same device. A check that passes returns a [`Call`]: the
//! texture, the kernel's description (built here, once, from the texture and the sampler) and
//! the queries. Only this module makes a `Call`, so a backend's unchecked core can be reached
//! with checked input only.

use crate::kernels::{cube_sample::CubeSample, procedural::ProceduralEval, sample1d::Sample1d};
use crate::kernels::{
    sample2d::Sample2d, sample2d_mip::Sample2dMip, sample3d::Sample3d, sphere_map,
};
use crate::SamplerProblem;
use crate::{BaryQuery, Bounds, Error, Filter, Format, Interpolation, Procedural, Sampler};
use crate::{MipQueries, MipSampler};
use crate::{Sampler3d, Triangle, Viewport, Wrap};
use glam::{Vec2, Vec3, Vec4};

/// The format and size of a texture as a backend holds it, or [`Error::WrongDevice`] when
/// another backend holds it.
#[derive(Clone, Copy, Debug)]
pub struct TexInfo {
    /// Storage format.
    pub format: Format,
    /// Width, height, depth (1 for 1D and 2D; the face side twice and 1 for cubes).
    pub size: [u32; 3],
}

/// A checked call: what a backend's core runs. Made only by the functions of this module.
#[derive(Clone, Copy, Debug)]
pub struct Call<T, D, Q> {
    pub(crate) tex: T,
    pub(crate) desc: D,
    pub(crate) queries: Q,
}

/// A checked 2D lookup, as a backend's core receives it.
pub type Lookup2dCall<'a, T> = Call<&'a T, Sample2d, &'a [Vec2]>;
/// A checked mip-mapped 2D lookup.
pub type MipLookup2dCall<'a, T> = Call<&'a T, Sample2dMip, MipQueries<'a>>;
/// A checked 1D lookup.
pub type Lookup1dCall<'a, T> = Call<&'a T, Sample1d, &'a [f32]>;
/// A checked 3D lookup or carving.
pub type Lookup3dCall<'a, T> = Call<&'a T, Sample3d, &'a [Vec3]>;
/// A checked cube lookup.
pub type CubeCall<'a, T> = Call<&'a T, CubeSample, &'a [Vec3]>;
/// A checked cube lookup by level of detail: (direction, lod) queries.
pub type CubeLodCall<'a, T> = Call<&'a T, CubeSample, &'a [Vec4]>;
/// A checked mirror lookup: (normal, view) pairs.
pub type MirrorCall<'a, T> = Call<&'a T, CubeSample, (&'a [Vec3], &'a [Vec3])>;
/// A checked sphere-map uv call: normals and, for the view-dependent form, views.
pub type SphereUvCall<'a> = Call<(), sphere_map::Key, (&'a [Vec3], Option<&'a [Vec3]>)>;
/// A checked sphere-map lookup: uv, then the clamped 2D lookup described.
pub type SphereLookupCall<'a, T> = Call<&'a T, Sample2d, (&'a [Vec3], Option<&'a [Vec3]>)>;
/// A checked procedural evaluation.
pub type ProceduralCall<'a> = Call<(), ProceduralEval, &'a [Vec3]>;
/// A checked barycentric call.
pub type BaryCall<'a> = Call<&'a [Triangle], (Viewport, Interpolation), &'a [BaryQuery]>;

/// An output of one element per query.
pub(crate) fn out_len(queries: usize, got: usize) -> Result<(), Error> {
    if got != queries {
        return Err(Error::OutputLength {
            expected: queries,
            got,
        });
    }
    Ok(())
}

/// An output of `channels` floats per query.
pub(crate) fn out_floats(format: Format, queries: usize, got: usize) -> Result<(), Error> {
    out_len(queries * format.channels(), got)
}

/// One view direction per normal, when there are views.
pub(crate) fn views(normals: &[Vec3], views: Option<&[Vec3]>) -> Result<(), Error> {
    match views {
        Some(v) if v.len() != normals.len() => Err(Error::InputLength {
            what: "view directions",
            expected: normals.len(),
            got: v.len(),
        }),
        _ => Ok(()),
    }
}

/// The 2D lookup's description: the sampler's weight bits and matrix checked.
pub(crate) fn sample_2d_desc(info: TexInfo, s: &Sampler) -> Result<Sample2d, Error> {
    s.validate()?;
    let [w, h, _] = info.size;
    Ok(Sample2d::new(info.format, w, h, s))
}

/// A 2D lookup into an output of `out` floats.
pub(crate) fn sample_2d<'a, T>(
    info: TexInfo,
    tex: &'a T,
    s: &Sampler,
    queries: &'a [Vec2],
    out: usize,
) -> Result<Lookup2dCall<'a, T>, Error> {
    let desc = sample_2d_desc(info, s)?;
    out_floats(info.format, queries.len(), out)?;
    Ok(Call { tex, desc, queries })
}

/// The derivatives of a 2D lookup into an output of `out` floats (`2 * channels` a query).
pub(crate) fn derivatives_2d<'a, T>(
    info: TexInfo,
    tex: &'a T,
    s: &Sampler,
    queries: &'a [Vec2],
    out: usize,
) -> Result<Lookup2dCall<'a, T>, Error> {
    let desc = sample_2d_desc(info, s)?.derivatives();
    out_floats(info.format, 2 * queries.len(), out)?;
    Ok(Call { tex, desc, queries })
}

/// The mip-mapped 2D lookup's description: the sampler checked, for queries of `form`.
pub(crate) fn sample_2d_mip_desc(
    info: TexInfo,
    levels: u32,
    s: &MipSampler,
    form: crate::LodFrom,
) -> Result<Sample2dMip, Error> {
    s.validate()?;
    let [w, h, _] = info.size;
    Ok(Sample2dMip::new(info.format, [w, h], levels, s, form))
}

/// A mip-mapped 2D lookup into an output of `out` floats.
pub(crate) fn sample_2d_mip<'a, T>(
    info: TexInfo,
    levels: u32,
    tex: &'a T,
    s: &MipSampler,
    queries: MipQueries<'a>,
    out: usize,
) -> Result<MipLookup2dCall<'a, T>, Error> {
    let desc = sample_2d_mip_desc(info, levels, s, queries.form())?;
    out_floats(info.format, queries.len(), out)?;
    Ok(Call { tex, desc, queries })
}

/// The 1D lookup's description: weight bits checked, and no texture matrix.
pub(crate) fn sample_1d_desc(info: TexInfo, s: &Sampler) -> Result<Sample1d, Error> {
    s.validate()?;
    s.filter.hardware_only("1D lookups")?;
    if s.matrix.is_some() {
        return Err(Error::BadSampler(SamplerProblem::Matrix1d));
    }
    Ok(Sample1d::new(info.format, info.size[0], s))
}

/// A 1D lookup into an output of `out` `Vec4`s.
pub(crate) fn sample_1d<'a, T>(
    info: TexInfo,
    tex: &'a T,
    s: &Sampler,
    us: &'a [f32],
    out: usize,
) -> Result<Lookup1dCall<'a, T>, Error> {
    let desc = sample_1d_desc(info, s)?;
    out_len(us.len(), out)?;
    Ok(Call {
        tex,
        desc,
        queries: us,
    })
}

/// The 3D lookup's description (carving with `bounds`): sampler and box checked.
pub(crate) fn sample_3d_desc(
    info: TexInfo,
    s: &Sampler3d,
    bounds: Option<Bounds>,
) -> Result<Sample3d, Error> {
    s.validate()?;
    let carve = bounds.map(|b| b.carve_map()).transpose()?;
    Ok(Sample3d::new(info.format, info.size, s, carve))
}

/// A 3D lookup (carving with `bounds`) into an output of `out` `Vec4`s.
pub(crate) fn sample_3d<'a, T>(
    info: TexInfo,
    tex: &'a T,
    s: &Sampler3d,
    bounds: Option<Bounds>,
    queries: &'a [Vec3],
    out: usize,
) -> Result<Lookup3dCall<'a, T>, Error> {
    let desc = sample_3d_desc(info, s, bounds)?;
    out_len(queries.len(), out)?;
    Ok(Call { tex, desc, queries })
}

/// The derivatives of a 3D lookup (not carving) into an output of `out` `Vec4`s (3 a query).
pub(crate) fn derivatives_3d<'a, T>(
    info: TexInfo,
    tex: &'a T,
    s: &Sampler3d,
    queries: &'a [Vec3],
    out: usize,
) -> Result<Lookup3dCall<'a, T>, Error> {
    let desc = sample_3d_desc(info, s, None)?.derivatives();
    out_len(3 * queries.len(), out)?;
    Ok(Call { tex, desc, queries })
}

/// The cube lookup's description: nearest or linear.
pub(crate) fn sample_cube_desc(
    info: TexInfo,
    filter: Filter,
    seamless: bool,
    none: Vec4,
) -> Result<CubeSample, Error> {
    filter.hardware_only("cube lookups")?;
    Ok(CubeSample::new(
        info.format,
        info.size[0],
        filter,
        seamless,
        none,
    ))
}

/// A cube lookup of `queries` (directions, or (normal, view) pairs) into `out` `Vec4`s.
pub(crate) fn sample_cube<T, Q>(
    info: TexInfo,
    tex: &T,
    (filter, seamless, none): (Filter, bool, Vec4),
    queries: Q,
    count: usize,
    out: usize,
) -> Result<Call<&T, CubeSample, Q>, Error> {
    out_len(count, out)?;
    Ok(Call {
        tex,
        desc: sample_cube_desc(info, filter, seamless, none)?,
        queries,
    })
}

/// A cube lookup by level of detail into a chain of `levels` levels.
pub(crate) fn sample_cube_lod<'a, T>(
    info: TexInfo,
    levels: u32,
    tex: &'a T,
    (filter, seamless, none): (Filter, bool, Vec4),
    mip_filter: Filter,
    queries: &'a [Vec4],
    out: usize,
) -> Result<CubeLodCall<'a, T>, Error> {
    out_len(queries.len(), out)?;
    mip_filter.hardware_only("mip filters")?;
    Ok(Call {
        tex,
        desc: sample_cube_desc(info, filter, seamless, none)?.with_mips(levels, mip_filter),
        queries,
    })
}

/// (direction, lod) queries of rough lookups: lod = clamp(roughness, 0, 1) * (levels - 1), NaN
/// roughness read as 0, computed here once for both backends.
pub(crate) fn rough_queries(
    dirs: &[Vec3],
    roughness: &[f32],
    levels: u32,
) -> Result<Vec<Vec4>, Error> {
    if roughness.len() != dirs.len() {
        return Err(Error::InputLength {
            what: "roughness values",
            expected: dirs.len(),
            got: roughness.len(),
        });
    }
    let last = (levels - 1) as f32;
    Ok(dirs
        .iter()
        .zip(roughness)
        .map(|(d, &r)| {
            let r = if r.is_nan() { 0.0 } else { r.clamp(0.0, 1.0) };
            d.extend(r * last)
        })
        .collect())
}

/// Sphere-map uv of `normals` (and `views`).
pub(crate) fn sphere_uv<'a>(
    normals: &'a [Vec3],
    v: Option<&'a [Vec3]>,
) -> Result<SphereUvCall<'a>, Error> {
    views(normals, v)?;
    Ok(Call {
        tex: (),
        desc: sphere_map::Key {
            view_dependent: v.is_some(),
        },
        queries: (normals, v),
    })
}

/// A sphere-map lookup: uv, then a clamped 2D lookup of a texture, into `out` `Vec4`s.
pub(crate) fn sphere_lookup<'a, T>(
    info: TexInfo,
    tex: &'a T,
    filter: Filter,
    normals: &'a [Vec3],
    v: Option<&'a [Vec3]>,
    out: usize,
) -> Result<SphereLookupCall<'a, T>, Error> {
    views(normals, v)?;
    out_len(normals.len(), out)?;
    filter.hardware_only("sphere-map lookups")?;
    let desc = sample_2d_desc(info, &Sampler::new(filter, Wrap::Clamp))?;
    Ok(Call {
        tex,
        desc,
        queries: (normals, v),
    })
}

/// The procedural evaluation's description: frequency and direction checked.
pub(crate) fn procedural_desc(p: &Procedural) -> Result<ProceduralEval, Error> {
    p.validate()?;
    Ok(ProceduralEval::new(p))
}

/// A procedural evaluation into `out` `Vec4`s.
pub(crate) fn procedural<'a>(
    p: &Procedural,
    points: &'a [Vec3],
    out: usize,
) -> Result<ProceduralCall<'a>, Error> {
    let desc = procedural_desc(p)?;
    out_len(points.len(), out)?;
    Ok(Call {
        tex: (),
        desc,
        queries: points,
    })
}

/// Barycentrics of `queries` against `tris`.
pub(crate) fn barycentric<'a>(
    tris: &'a [Triangle],
    viewport: Viewport,
    queries: &'a [BaryQuery],
    interp: Interpolation,
) -> Result<BaryCall<'a>, Error> {
    viewport_ok(viewport)?;
    Ok(Call {
        tex: tris,
        desc: (viewport, interp),
        queries,
    })
}

/// A finite, positive viewport.
pub(crate) fn viewport_ok(vp: Viewport) -> Result<(), Error> {
    if vp.width.is_finite() && vp.height.is_finite() && vp.width > 0.0 && vp.height > 0.0 {
        Ok(())
    } else {
        Err(Error::BadSampler(SamplerProblem::Viewport {
            width: vp.width,
            height: vp.height,
        }))
    }
}

impl<T, D, Q> Call<T, D, Q> {
    /// The same checked call on another handle of its texture (the inner backend's, for
    /// [`crate::AnyBackend`]).
    pub(crate) fn with_tex<U>(self, tex: U) -> Call<U, D, Q> {
        Call {
            tex,
            desc: self.desc,
            queries: self.queries,
        }
    }
}
