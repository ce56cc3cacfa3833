//! Lookups by level of detail from Python: the mip keywords of `Backend.sample` and `backward`
//! (`lod=`, `grads=`, `cones=`, `roughness=`, `mip_filter=`, `max_aniso=`, `lod_bias=`,
//! `min_lod=`, `max_lod=`, `cone_scale=`) on a `MipTexture2d` or `MipTextureCube`, and the
//! cube backward passes.

use crate::args::{fill, upstream, Keywords};
use crate::args::{tex, Tex};
use crate::convert::{self, out_array, Floats};
use crate::py_err;
use crate::textures::{MipTexture2d, MipTextureCube, TextureCube};
use crate::Backend;
use glam::{Vec2, Vec3, Vec4};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyList;
use texsample::prelude::*;
use texsample::{AnyBackend, ConeQuery, Filter, GradQuery, LevelQuery, MipQueries};
use texsample::{MipSampler, Wrt, LOD_RANGE};

#[pymethods]
impl Backend {
    /// The mip chain of a Texture2d (box-filtered levels down to 1x1, the library's
    /// `mip_chain_2d`) or a TextureCube (each face's chain), held by this backend: a
    /// MipTexture2d or MipTextureCube for lookups by level of detail.
    fn mipmap(&self, py: Python<'_>, texture: &Bound<'_, PyAny>) -> PyResult<Py<PyAny>> {
        let b = &self.inner;
        match tex(texture)? {
            Tex::D2(t) => {
                let inner = py
                    .detach(|| b.upload_mip_2d(&b.mip_chain_2d(&t.host)?))
                    .map_err(py_err)?;
                let levels = b.info_mip_2d(&inner).map_err(py_err)?.1;
                let m = MipTexture2d {
                    inner,
                    host: (),
                    size: t.size,
                    levels,
                    channels: t.channels,
                    format: t.format,
                };
                Ok(Py::new(py, m)?.into_any())
            }
            Tex::Cube(t) => {
                let chain = py.detach(|| b.mip_chain_cube(&t.host)).map_err(py_err)?;
                Ok(Py::new(py, self.upload_cube_mip(py, t, chain)?)?.into_any())
            }
            _ => Err(PyValueError::new_err(
                "mipmap takes a Texture2d or a TextureCube (3D and 1D lookups have no mip levels)",
            )),
        }
    }

    /// A prefiltered environment of a TextureCube (level k blurred for roughness
    /// k / (levels - 1), the library's `prefilter_cube`): a MipTextureCube for
    /// `sample(env, dirs, roughness=R)`.
    fn prefilter(&self, py: Python<'_>, cube: &Bound<'_, TextureCube>) -> PyResult<MipTextureCube> {
        let t = cube.get();
        let chain = py
            .detach(|| self.inner.prefilter_cube(&t.host))
            .map_err(py_err)?;
        self.upload_cube_mip(py, t, chain)
    }
}

impl Backend {
    fn upload_cube_mip(
        &self,
        py: Python<'_>,
        t: &TextureCube,
        chain: texsample::MipChainCube,
    ) -> PyResult<MipTextureCube> {
        let levels = chain.levels().len() as u32;
        let inner = py
            .detach(|| self.inner.upload_cube_mip(&chain))
            .map_err(py_err)?;
        Ok(MipTextureCube {
            inner,
            host: (),
            size: t.size,
            levels,
            channels: t.channels,
            format: t.format,
        })
    }
}

/// The level-of-detail keywords, as Python passed them.
pub struct MipKeywords<'a, 'py> {
    pub lod: Option<&'a Bound<'py, PyAny>>,
    pub grads: Option<&'a Bound<'py, PyAny>>,
    pub cones: Option<&'a Bound<'py, PyAny>>,
    pub roughness: Option<&'a Bound<'py, PyAny>>,
    pub mip_filter: &'a str,
    pub max_aniso: u32,
    pub lod_bias: f32,
    pub min_lod: Option<f32>,
    pub max_lod: Option<f32>,
    pub cone_scale: f32,
}

/// A footprint array: one float a query, or one for all of them.
enum PerQuery<'py> {
    All(f32),
    Each(Floats<'py>),
}

/// Each query's footprint, as the caller's arrays hold it.
enum Footprint<'py> {
    Lod(PerQuery<'py>),
    Grads(Floats<'py>),
    Cones(Floats<'py>),
}

/// Queries packed with their footprints, as the library takes them.
enum Packed {
    Level(Vec<LevelQuery>),
    Grad(Vec<GradQuery>),
    Cone(Vec<ConeQuery>),
}

impl Packed {
    fn queries(&self) -> MipQueries<'_> {
        match self {
            Packed::Level(q) => MipQueries::Level(q),
            Packed::Grad(q) => MipQueries::Grad(q),
            Packed::Cone(q) => MipQueries::Cone(q),
        }
    }
}

/// A footprint's floats, borrowed from the caller's arrays (what crosses into `detach`).
#[derive(Clone, Copy)]
enum Floats1<'a> {
    All(f32),
    Each(&'a [f32]),
}

impl Floats1<'_> {
    fn get(&self, i: usize) -> f32 {
        match self {
            Floats1::All(v) => *v,
            Floats1::Each(a) => a[i],
        }
    }
}

impl PerQuery<'_> {
    fn floats(&self) -> Floats1<'_> {
        match self {
            PerQuery::All(v) => Floats1::All(*v),
            PerQuery::Each(a) => Floats1::Each(a.as_f32()),
        }
    }
}

/// [`Footprint`]'s floats, borrowed.
#[derive(Clone, Copy)]
enum Foot<'a> {
    Lod(Floats1<'a>),
    Grads(&'a [f32]),
    Cones(&'a [f32]),
}

impl Footprint<'_> {
    fn floats(&self) -> Foot<'_> {
        match self {
            Footprint::Lod(l) => Foot::Lod(l.floats()),
            Footprint::Grads(g) => Foot::Grads(g.as_f32()),
            Footprint::Cones(c) => Foot::Cones(c.as_f32()),
        }
    }
}

impl Foot<'_> {
    /// `uv` packed with the footprint (one copy, with the GIL released by the caller).
    fn pack(self, uv: &[Vec2]) -> Packed {
        match self {
            Foot::Lod(l) => Packed::Level(
                uv.iter()
                    .enumerate()
                    .map(|(i, &uv)| LevelQuery { uv, lod: l.get(i) })
                    .collect(),
            ),
            Foot::Grads(g) => Packed::Grad(
                uv.iter()
                    .zip(g.chunks_exact(4))
                    .map(|(&uv, g)| GradQuery {
                        uv,
                        dx: Vec2::new(g[0], g[1]),
                        dy: Vec2::new(g[2], g[3]),
                    })
                    .collect(),
            ),
            Foot::Cones(c) => Packed::Cone(
                uv.iter()
                    .zip(c.chunks_exact(2))
                    .map(|(&uv, c)| ConeQuery {
                        uv,
                        spread: c[0],
                        distance: c[1],
                    })
                    .collect(),
            ),
        }
    }
}

/// `lod` or `roughness`: a float for every query, or an (N,) float32 array.
fn per_query<'py>(obj: &Bound<'py, PyAny>, name: &str, n: usize) -> PyResult<PerQuery<'py>> {
    if let Ok(v) = obj.extract::<f32>() {
        return Ok(PerQuery::All(v));
    }
    let a = convert::queries(obj, name, 1, "one value a query")?;
    rows(name, a.len(), n)?;
    Ok(PerQuery::Each(a))
}

fn rows(name: &str, got: usize, n: usize) -> PyResult<()> {
    if got != n {
        return Err(PyValueError::new_err(format!(
            "{name} has {got} rows, queries {n}: pass one row per query"
        )));
    }
    Ok(())
}

impl MipKeywords<'_, '_> {
    /// The first keyword that only a mip chain takes, if the caller gave one.
    pub fn given(&self) -> Option<&'static str> {
        [
            (self.lod.is_some(), "lod="),
            (self.grads.is_some(), "grads="),
            (self.cones.is_some(), "cones="),
            (self.roughness.is_some(), "roughness="),
            (self.mip_filter != "linear", "mip_filter="),
            (self.max_aniso != 1, "max_aniso="),
            (self.lod_bias != 0.0, "lod_bias="),
            (self.min_lod.is_some(), "min_lod="),
            (self.max_lod.is_some(), "max_lod="),
            (self.cone_scale != 1.0, "cone_scale="),
        ]
        .into_iter()
        .find_map(|(given, name)| given.then_some(name))
    }

    fn sampler(&self, k: &Keywords<'_, '_>) -> PyResult<MipSampler> {
        let s = MipSampler::new(k.sampler()?)
            .with_mip_filter(self.mip_filter.parse().map_err(py_err)?)
            .with_max_aniso(self.max_aniso)
            .with_lod_bias(self.lod_bias)
            .with_lod_range(
                self.min_lod.unwrap_or(-LOD_RANGE),
                self.max_lod.unwrap_or(LOD_RANGE),
            )
            .with_cone_scale(self.cone_scale);
        s.validate().map_err(py_err)?;
        Ok(s)
    }

    /// The 2D chain's footprint: exactly one of lod=, grads=, cones=.
    fn footprint_2d<'py>(&self, n: usize) -> PyResult<Footprint<'py>>
    where
        Self: 'py,
    {
        if self.roughness.is_some() {
            return Err(PyValueError::new_err(
                "roughness= is for prefiltered cube maps (Backend.prefilter): give a 2D chain lod=, grads= or cones=",
            ));
        }
        match (self.lod, self.grads, self.cones) {
            (Some(l), None, None) => Ok(Footprint::Lod(per_query(l, "lod", n)?)),
            (None, Some(g), None) => {
                let g = convert::queries(g, "grads", 4, "derivatives (du/dx, dv/dx, du/dy, dv/dy)")?;
                rows("grads", g.len() / 4, n)?;
                Ok(Footprint::Grads(g))
            }
            (None, None, Some(c)) => {
                let c = convert::queries(c, "cones", 2, "ray cones (spread, distance)")?;
                rows("cones", c.len() / 2, n)?;
                Ok(Footprint::Cones(c))
            }
            _ => Err(PyValueError::new_err(
                "a mip-mapped lookup takes exactly one of lod= (levels), grads= ((N, 4) screen derivatives) or cones= ((N, 2) spread and distance)",
            )),
        }
    }

    /// The cube chain's queries (direction, lod) from lod=, or None for roughness=.
    fn cube_lods(&self, dirs: &[Vec3]) -> PyResult<Option<Vec<Vec4>>> {
        let other = [
            (self.grads.is_some(), "grads="),
            (self.cones.is_some(), "cones="),
            (self.max_aniso != 1, "max_aniso="),
            (self.lod_bias != 0.0, "lod_bias="),
            (
                self.min_lod.is_some() || self.max_lod.is_some(),
                "min_lod=/max_lod=",
            ),
            (self.cone_scale != 1.0, "cone_scale="),
        ];
        if let Some((_, name)) = other.iter().find(|(g, _)| *g) {
            return Err(PyValueError::new_err(format!(
                "{name} is for 2D mip chains: a cube chain takes lod= or roughness= (and mip_filter=)"
            )));
        }
        match (self.lod, self.roughness) {
            (Some(l), None) => {
                let l = per_query(l, "lod", dirs.len())?;
                let l = l.floats();
                let q = dirs.iter().enumerate();
                Ok(Some(q.map(|(i, d)| d.extend(l.get(i))).collect()))
            }
            (None, Some(_)) => Ok(None),
            _ => Err(PyValueError::new_err(
                "a cube chain lookup takes exactly one of lod= (levels) or roughness= ([0, 1], a prefiltered environment's)",
            )),
        }
    }
}

/// `Backend.sample` on a 2D mip chain: (N, C).
pub fn sample_2d<'py>(
    py: Python<'py>,
    b: &AnyBackend,
    t: &MipTexture2d,
    (k, m): (&Keywords<'_, 'py>, &MipKeywords<'_, 'py>),
    queries: &Bound<'py, PyAny>,
    out: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let s = m.sampler(k)?;
    let q = convert::queries(queries, "queries", 2, "a 2D mip chain (uv)")?;
    let n = q.len() / 2;
    let foot = m.footprint_2d(n)?;
    let out = out_array(py, out, n, t.channels)?;
    let (uv, foot) = (q.as_vec2(), foot.floats());
    let packed = py.detach(|| foot.pack(uv));
    fill(py, out, |dst| {
        b.sample_2d_mip_into(&t.inner, &s, packed.queries(), dst)
    })
}

/// `Backend.sample` on a cube chain: (N, 4).
pub fn sample_cube<'py>(
    py: Python<'py>,
    b: &AnyBackend,
    t: &MipTextureCube,
    (k, m, seamless): (&Keywords<'_, 'py>, &MipKeywords<'_, 'py>, bool),
    queries: &Bound<'py, PyAny>,
    out: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let filter: Filter = k.filter.parse().map_err(py_err)?;
    let mip_filter: Filter = m.mip_filter.parse().map_err(py_err)?;
    let q = convert::queries(queries, "queries", 3, "a cube chain (directions)")?;
    let (dirs, none) = (q.as_vec3(), k.border());
    let lods = m.cube_lods(dirs)?;
    let rough = match (&lods, m.roughness) {
        (None, Some(_)) if mip_filter != Filter::Linear => {
            return Err(PyValueError::new_err(
                "a roughness lookup blends two levels (linear): leave mip_filter= out",
            ))
        }
        (None, Some(r)) => Some(per_query(r, "roughness", dirs.len())?),
        _ => None,
    };
    let rough = rough.as_ref().map(PerQuery::floats);
    let out = out_array(py, out, dirs.len(), 4)?;
    fill(py, out, |dst| {
        let dst: &mut [Vec4] = bytemuck::cast_slice_mut(dst);
        match (lods, rough) {
            (Some(q), _) => {
                b.sample_cube_lod_into(&t.inner, filter, seamless, mip_filter, none, &q, dst)
            }
            (None, Some(r)) => {
                let r: Vec<f32> = (0..dirs.len()).map(|i| r.get(i)).collect();
                let v = b.sample_cube_rough(&t.inner, filter, seamless, none, dirs, &r)?;
                dst.copy_from_slice(&v);
                Ok(())
            }
            (None, None) => unreachable!("cube_lods refuses neither"),
        }
    })
}

/// A gradient of levels laid end to end, as one array a level, each `shape(k)`.
fn split_levels<'py>(
    py: Python<'py>,
    texels: &[f32],
    levels: u32,
    shape: impl Fn(u32) -> Vec<usize>,
) -> PyResult<Vec<Bound<'py, PyAny>>> {
    let mut at = 0;
    (0..levels)
        .map(|k| {
            let s = shape(k);
            let len: usize = s.iter().product();
            let a = PyArray1::from_slice(py, &texels[at..at + len]).reshape(s)?;
            at += len;
            Ok(a.into_any())
        })
        .collect()
}

/// The texel gradient and, with `coords`, the query gradient (`dims` columns), as `backward`
/// returns them.
pub fn result<'py>(
    py: Python<'py>,
    texels: Bound<'py, PyAny>,
    dq: &[f32],
    dims: usize,
    coords: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if !coords {
        return Ok(texels);
    }
    let dq = PyArray1::from_slice(py, dq).reshape([dq.len() / dims, dims])?;
    Ok((texels, dq).into_pyobject(py)?.into_any())
}

fn wrt(coords: bool) -> Wrt {
    if coords {
        Wrt::TexelsAndQueries
    } else {
        Wrt::Texels
    }
}

/// `Backend.backward` on a 2D mip chain: a list of the levels' texel gradients.
#[allow(clippy::too_many_arguments, reason = "backward's arguments, one each")]
pub fn backward_2d<'py>(
    py: Python<'py>,
    b: &AnyBackend,
    t: &MipTexture2d,
    (k, m): (&Keywords<'_, 'py>, &MipKeywords<'_, 'py>),
    queries: &Bound<'py, PyAny>,
    grad_out: &Bound<'py, PyAny>,
    coords: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let s = m.sampler(k)?;
    let q = convert::queries(queries, "queries", 2, "a 2D mip chain (uv)")?;
    let n = q.len() / 2;
    let foot = m.footprint_2d(n)?;
    let g = upstream(grad_out, n, t.channels)?;
    let (uv, g, foot) = (q.as_vec2(), g.as_f32(), foot.floats());
    let r = py
        .detach(|| {
            let packed = foot.pack(uv);
            b.backward_2d_mip(&t.inner, &s, packed.queries(), g, wrt(coords))
        })
        .map_err(py_err)?;
    let [w, h, _] = t.size;
    let c = t.channels;
    let levels = split_levels(py, &r.texels, t.levels, |k| {
        vec![(h >> k).max(1) as usize, (w >> k).max(1) as usize, c]
    })?;
    let levels = PyList::new(py, levels)?.into_any();
    result(py, levels, bytemuck::cast_slice(&r.queries), 2, coords)
}

/// A cube lookup's upstream gradient: (N, 4), as its result.
fn cube_grads<'py>(g: &Bound<'py, PyAny>, n: usize) -> PyResult<Floats<'py>> {
    upstream(g, n, 4)
}

/// `Backend.backward` on a cube map: the (6, S, S, C) texel gradient.
pub fn backward_cube<'py>(
    py: Python<'py>,
    b: &AnyBackend,
    t: &TextureCube,
    (k, seamless): (&Keywords<'_, 'py>, bool),
    queries: &Bound<'py, PyAny>,
    grad_out: &Bound<'py, PyAny>,
    coords: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let filter: Filter = k.filter.parse().map_err(py_err)?;
    let q = convert::queries(queries, "queries", 3, "a cube map (directions)")?;
    let g = cube_grads(grad_out, q.len() / 3)?;
    let (dirs, g, none) = (q.as_vec3(), g.as_f32(), k.border());
    let r = py
        .detach(|| {
            let g: &[Vec4] = bytemuck::cast_slice(g);
            b.backward_cube(&t.inner, filter, seamless, none, dirs, g, wrt(coords))
        })
        .map_err(py_err)?;
    let s = t.size[0] as usize;
    let texels = PyArray1::from_vec(py, r.texels).reshape([6, s, s, t.channels])?;
    result(
        py,
        texels.into_any(),
        bytemuck::cast_slice(&r.queries),
        3,
        coords,
    )
}

/// `Backend.backward` on a cube chain by lod: a list of the levels' (6, s, s, C) gradients.
#[allow(clippy::too_many_arguments, reason = "backward's arguments, one each")]
pub fn backward_cube_mip<'py>(
    py: Python<'py>,
    b: &AnyBackend,
    t: &MipTextureCube,
    (k, m, seamless): (&Keywords<'_, 'py>, &MipKeywords<'_, 'py>, bool),
    queries: &Bound<'py, PyAny>,
    grad_out: &Bound<'py, PyAny>,
    coords: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let filter: Filter = k.filter.parse().map_err(py_err)?;
    let mip_filter: Filter = m.mip_filter.parse().map_err(py_err)?;
    let q = convert::queries(queries, "queries", 3, "a cube chain (directions)")?;
    let Some(lods) = m.cube_lods(q.as_vec3())? else {
        return Err(PyValueError::new_err(
            "the backward pass of a cube chain takes lod=: for a roughness lookup pass lod = roughness * (levels - 1)",
        ));
    };
    let g = cube_grads(grad_out, lods.len())?;
    let (g, none) = (g.as_f32(), k.border());
    let r = py
        .detach(|| {
            let g: &[Vec4] = bytemuck::cast_slice(g);
            let w = wrt(coords);
            b.backward_cube_lod(&t.inner, filter, seamless, mip_filter, none, &lods, g, w)
        })
        .map_err(py_err)?;
    let (s, c) = (t.size[0], t.channels);
    let levels = split_levels(py, &r.texels, t.levels, |k| {
        let side = (s >> k).max(1) as usize;
        vec![6, side, side, c]
    })?;
    let levels = PyList::new(py, levels)?.into_any();
    result(py, levels, bytemuck::cast_slice(&r.queries), 3, coords)
}

/// Refuses keywords the texture's kind does not take.
pub fn check_kind(kind: &Tex<'_>, seamless: bool, m: &MipKeywords<'_, '_>) -> PyResult<()> {
    if seamless && !matches!(kind, Tex::Cube(_) | Tex::MipCube(_)) {
        return Err(PyValueError::new_err(
            "seamless= is for cube maps (filtering across face edges): leave it out here",
        ));
    }
    if matches!(kind, Tex::Mip2d(_) | Tex::MipCube(_)) {
        return Ok(());
    }
    match m.given() {
        Some(name) => Err(PyValueError::new_err(format!(
            "{name} is for mip chains: make one with Backend.mipmap(texture) (or prefilter(cube) for roughness=)"
        ))),
        None => Ok(()),
    }
}
