//! The other lookup families from Python: sphere maps (`sphere_uv`, `sphere_map`), mirrors in a
//! cube map (`mirror`), procedural textures (`procedural`, `bake`) and perspective-correct
//! barycentrics (`barycentric`).

use crate::args::fill;
use crate::convert::{self, out_array};
use crate::py_err;
use crate::textures::{MipTexture2d, Texture2d, Texture3d, TextureCube};
use crate::Backend;
use glam::{Vec2, Vec3, Vec4};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use texsample::prelude::*;
use texsample::{Along, BaryQuery, Bounds, Filter, Format, Interpolation, Procedural, Vertex};
use texsample::{Triangle, Viewport};

/// An RGBA color from Python.
type Rgba = (f32, f32, f32, f32);

/// The procedural keywords as Python passed them.
struct Proc<'a> {
    kind: &'a str,
    frequency: f32,
    along: Option<&'a Bound<'a, PyAny>>,
    colors: Option<(Rgba, Rgba)>,
    seed: u32,
}

fn vec4(c: Rgba) -> Vec4 {
    Vec4::new(c.0, c.1, c.2, c.3)
}

impl Proc<'_> {
    fn procedural(&self) -> PyResult<Procedural> {
        let along: Along = match self.along.map(|a| (a, a.extract::<String>())) {
            None => Along::X,
            Some((_, Ok(a))) => a.parse().map_err(py_err)?,
            Some((a, Err(_))) => {
                let d: (f32, f32, f32) = a.extract().map_err(|_| {
                    PyValueError::new_err(
                        "along must be \"x\", \"y\", \"z\" or a direction (dx, dy, dz)",
                    )
                })?;
                Along::Direction(Vec3::new(d.0, d.1, d.2))
            }
        };
        let p = match self.kind {
            "stripes" => Procedural::stripes(self.frequency, along),
            "checker" => Procedural::checker(self.frequency),
            "noise" => Procedural::noise(self.frequency, self.seed),
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown procedural kind {other:?}: use \"stripes\", \"checker\" or \"noise\""
                )))
            }
        };
        let p = match self.colors {
            Some((bright, dark)) => p.with_colors(vec4(bright), vec4(dark)),
            None => p,
        };
        p.validate().map_err(py_err)?;
        Ok(p)
    }
}

/// Optional view directions: (N, 3) float32 rows matching the normals.
fn views<'py>(v: Option<&Bound<'py, PyAny>>, n: usize) -> PyResult<Option<convert::Floats<'py>>> {
    let Some(v) = v else { return Ok(None) };
    let v = convert::queries(v, "views", 3, "view directions (eye to point)")?;
    if v.len() / 3 != n {
        return Err(PyValueError::new_err(format!(
            "views has {} rows, normals {n}: pass one view direction per normal",
            v.len() / 3
        )));
    }
    Ok(Some(v))
}

#[pymethods]
impl Backend {
    /// Sphere-map uv of unit normals (N, 3): the parallel-view form, or with `views` (N, 3),
    /// one eye-to-point direction a normal, the view-dependent OpenGL form. Returns (N, 2).
    #[pyo3(signature = (normals, views=None))]
    fn sphere_uv<'py>(
        &self,
        py: Python<'py>,
        normals: &Bound<'py, PyAny>,
        views: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = convert::queries(normals, "normals", 3, "normals")?;
        let v = self::views(views, n.len() / 3)?;
        let (n, v) = (n.as_vec3(), v.as_ref().map(|v| v.as_vec3()));
        let b = &self.inner;
        let uv: Vec<Vec2> = py.detach(|| b.sphere_uv(n, v)).map_err(py_err)?;
        let flat: Vec<f32> = bytemuck::cast_slice(&uv).to_vec();
        Ok(PyArray1::from_vec(py, flat)
            .reshape([uv.len(), 2])?
            .into_any())
    }

    /// A sphere-map lookup: sphere-map uv of `normals` (and `views`, as `sphere_uv`), then a
    /// clamped 2D lookup of `texture` with `filter`. Without views, the lecture's lit-sphere
    /// material; with them, a mirror. Returns (N, 4) (one channel as (r, 0, 0, 1)).
    #[pyo3(signature = (texture, normals, views=None, *, filter="linear", out=None))]
    fn sphere_map<'py>(
        &self,
        py: Python<'py>,
        texture: &Bound<'py, Texture2d>,
        normals: &Bound<'py, PyAny>,
        views: Option<&Bound<'py, PyAny>>,
        filter: &str,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let filter: Filter = filter.parse().map_err(py_err)?;
        let n = convert::queries(normals, "normals", 3, "normals")?;
        let v = self::views(views, n.len() / 3)?;
        let out = out_array(py, out, n.len() / 3, 4)?;
        let (n, v) = (n.as_vec3(), v.as_ref().map(|v| v.as_vec3()));
        let (b, t) = (&self.inner, &texture.get().inner);
        fill(py, out, |dst| {
            b.sphere_lookup_into(t, filter, n, v, bytemuck::cast_slice_mut(dst))
        })
    }

    /// A latitude-longitude (equirectangular) panorama looked up by direction (N, 3): u =
    /// atan2(z, x) / (2 pi) + 1/2, v = acos(y / |d|) / pi (row 0 is +y), computed on the host in
    /// f64 for both backends; repeat in u (the seam filtered across), clamp in v; `border` for
    /// zero, NaN or infinite directions. A MipTexture2d takes `spreads` (ray-cone angles in
    /// radians, a float or (N,)): the footprint widens toward the poles; `mip_filter`,
    /// `max_aniso` as `sample`'s. Returns (N, 4) (one channel as (r, 0, 0, 1)); for a
    /// MipTexture2d (N, C), as `sample` returns.
    #[pyo3(signature = (texture, dirs, *, filter="linear", border=(0.0, 0.0, 0.0, 0.0), spreads=None, mip_filter="linear", max_aniso=1, out=None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn latlong<'py>(
        &self,
        py: Python<'py>,
        texture: &Bound<'py, PyAny>,
        dirs: &Bound<'py, PyAny>,
        filter: &str,
        border: Rgba,
        spreads: Option<&Bound<'py, PyAny>>,
        mip_filter: &str,
        max_aniso: u32,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let filter: Filter = filter.parse().map_err(py_err)?;
        let d = convert::queries(dirs, "dirs", 3, "a lat-long panorama (directions)")?;
        let n = d.len() / 3;
        let (b, d, none) = (&self.inner, d.as_vec3(), vec4(border));
        if let Ok(t) = texture.cast::<Texture2d>() {
            if spreads.is_some() {
                return Err(PyValueError::new_err(
                    "spreads= is for a mip chain: pass Backend.mipmap(texture)",
                ));
            }
            let out = out_array(py, out, n, 4)?;
            let t = &t.get().inner;
            return fill(py, out, |dst| {
                b.sample_latlong_into(t, filter, none, d, bytemuck::cast_slice_mut(dst))
            });
        }
        let t = texture.cast::<MipTexture2d>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "texture must be a Texture2d or a MipTexture2d (a lat-long panorama)",
            )
        })?;
        let t = t.get();
        let Some(spreads) = spreads else {
            return Err(PyValueError::new_err(
                "a mip-mapped lat-long lookup takes spreads= (ray-cone angles, radians)",
            ));
        };
        let a: Vec<f32> = match spreads.extract::<f32>() {
            Ok(v) => vec![v; n],
            Err(_) => convert::queries(spreads, "spreads", 1, "one angle a direction")?
                .as_f32()
                .to_vec(),
        };
        let s = texsample::MipSampler::new(
            texsample::Sampler::new(filter, texsample::Wrap::Repeat).with_border(none),
        )
        .with_mip_filter(mip_filter.parse().map_err(py_err)?)
        .with_max_aniso(max_aniso);
        let c = t.channels;
        let out = out_array(py, out, n, c)?;
        let t = &t.inner;
        fill(py, out, |dst| b.sample_latlong_mip_into(t, &s, d, &a, dst))
    }

    /// Mirrors in a cube map: each (normal, view) pair (N, 3) each reflects the view about the
    /// normal (`r = v - 2 (n.v) n`, n normalized; a zero or non-finite normal reflects nothing:
    /// `border`) and looks the cube up in that direction. Returns (N, 4).
    #[pyo3(signature = (cube, normals, views, *, filter="linear", seamless=false, border=(0.0, 0.0, 0.0, 0.0), out=None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn mirror<'py>(
        &self,
        py: Python<'py>,
        cube: &Bound<'py, TextureCube>,
        normals: &Bound<'py, PyAny>,
        views: &Bound<'py, PyAny>,
        filter: &str,
        seamless: bool,
        border: Rgba,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let filter: Filter = filter.parse().map_err(py_err)?;
        let n = convert::queries(normals, "normals", 3, "normals")?;
        let v = self::views(Some(views), n.len() / 3)?.expect("given");
        let out = out_array(py, out, n.len() / 3, 4)?;
        let (n, v, none) = (n.as_vec3(), v.as_vec3(), vec4(border));
        let (b, t) = (&self.inner, &cube.get().inner);
        fill(py, out, |dst| {
            let dst = bytemuck::cast_slice_mut(dst);
            b.mirror_cube_into(t, filter, seamless, none, n, v, dst)
        })
    }

    /// A procedural texture at 3D points (N, 3), no texture memory: "stripes" (bright where
    /// sin(frequency x) > 0, x the coordinate `along`: "x", "y", "z" or a direction),
    /// "checker" (cubes of side 1 / frequency) or "noise" (value noise, `seed`). `colors`:
    /// (bright, dark) RGBA; by default white and 0.1 gray (noise: white and black). Returns
    /// (N, 4).
    #[pyo3(signature = (kind, points, *, frequency, along=None, colors=None, seed=0, out=None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn procedural<'py>(
        &self,
        py: Python<'py>,
        kind: &str,
        points: &Bound<'py, PyAny>,
        frequency: f32,
        along: Option<Bound<'py, PyAny>>,
        colors: Option<(Rgba, Rgba)>,
        seed: u32,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let along = along.as_ref();
        let p = Proc {
            kind,
            frequency,
            along,
            colors,
            seed,
        }
        .procedural()?;
        let q = convert::queries(points, "points", 3, "a procedural texture (3D points)")?;
        let out = out_array(py, out, q.len() / 3, 4)?;
        let (b, q) = (&self.inner, q.as_vec3());
        fill(py, out, |dst| {
            b.procedural_into(&p, q, bytemuck::cast_slice_mut(dst))
        })
    }

    /// Bakes a procedural texture (the keywords as `procedural`) into a Texture3d of `size`
    /// (W, H, D) texels spanning the box `bounds` ((min x, y, z), (max x, y, z)): texel
    /// (i, j, k) holds the texture at its center, stored in `format` (rgba8unorm, rgba32float,
    /// r32float: red, r8unorm: red). At most 2^30 texels.
    #[pyo3(signature = (kind, size, bounds, *, frequency, along=None, colors=None, seed=0, format="rgba8unorm"))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn bake(
        &self,
        py: Python<'_>,
        kind: &str,
        size: (u32, u32, u32),
        bounds: ((f32, f32, f32), (f32, f32, f32)),
        frequency: f32,
        along: Option<Bound<'_, PyAny>>,
        colors: Option<(Rgba, Rgba)>,
        seed: u32,
        format: &str,
    ) -> PyResult<Texture3d> {
        let along = along.as_ref();
        let p = Proc {
            kind,
            frequency,
            along,
            colors,
            seed,
        }
        .procedural()?;
        let format: Format = format.parse().map_err(py_err)?;
        let (lo, hi) = bounds;
        let bounds = Bounds::new(Vec3::new(lo.0, lo.1, lo.2), Vec3::new(hi.0, hi.1, hi.2));
        let b = &self.inner;
        let (t, inner) = py
            .detach(|| -> Result<_, texsample::Error> {
                let t = b.bake(&p, [size.0, size.1, size.2], bounds, format)?;
                let up = b.upload_3d(&t)?;
                Ok((t, up))
            })
            .map_err(py_err)?;
        Ok(Texture3d {
            inner,
            host: (),
            size: [t.width(), t.height(), t.depth()],
            levels: 1,
            channels: t.format().channels(),
            format: t.format(),
        })
    }

    /// Perspective-correct (or, `affine=True`, screen-linear) barycentrics and interpolated uv:
    /// `triangles` (M, 3, 6) float32, per vertex clip-space x, y, z, w then u, v; `queries`
    /// (N, 3): pixel x, pixel y (y down), triangle index; `viewport` (W, H) in pixels (px =
    /// (x/w + 1)/2 W, py = (1 - y/w)/2 H, as WebGPU). Returns (weights (N, 3), uv (N, 2),
    /// status (N,) uint8): 0 inside, 1 outside (extrapolated), 2 degenerate, 3 behind the eye,
    /// 4 NaN or infinite input, 5 no such triangle (2 to 5 with zeros).
    #[pyo3(signature = (triangles, queries, viewport, *, affine=false))]
    fn barycentric<'py>(
        &self,
        py: Python<'py>,
        triangles: &Bound<'py, PyAny>,
        queries: &Bound<'py, PyAny>,
        viewport: (f32, f32),
        affine: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let t = convert::queries(
            &flat_rows(triangles, 18)?,
            "triangles",
            18,
            "triangles (M, 3, 6)",
        )?;
        let tris: Vec<Triangle> = t
            .as_f32()
            .chunks_exact(18)
            .map(|v| {
                std::array::from_fn(|i| Vertex {
                    clip: Vec4::from_slice(&v[i * 6..i * 6 + 4]),
                    uv: Vec2::new(v[i * 6 + 4], v[i * 6 + 5]),
                })
            })
            .collect();
        let q = convert::queries(
            queries,
            "queries",
            3,
            "barycentrics (pixel x, pixel y, triangle)",
        )?;
        let q: Vec<BaryQuery> = q
            .as_f32()
            .chunks_exact(3)
            .map(|r| BaryQuery {
                p: Vec2::new(r[0], r[1]),
                // A triangle index that is no whole number in range reads as none (status 5).
                tri: if r[2] >= 0.0 && r[2] < u32::MAX as f32 && r[2].fract() == 0.0 {
                    r[2] as u32
                } else {
                    u32::MAX
                },
            })
            .collect();
        let vp = Viewport {
            width: viewport.0,
            height: viewport.1,
        };
        let interp = if affine {
            Interpolation::Affine
        } else {
            Interpolation::Perspective
        };
        let b = &self.inner;
        let r = py
            .detach(|| b.barycentric(&tris, vp, &q, interp))
            .map_err(py_err)?;
        let n = r.len();
        let w: Vec<f32> = r.iter().flat_map(|r| r.b.to_array()).collect();
        let uv: Vec<f32> = r.iter().flat_map(|r| r.uv.to_array()).collect();
        let status: Vec<u8> = r.iter().map(|r| r.status as u8).collect();
        let w = PyArray1::from_vec(py, w).reshape([n, 3])?;
        let uv = PyArray1::from_vec(py, uv).reshape([n, 2])?;
        let status = PyArray1::from_vec(py, status);
        Ok((w, uv, status).into_pyobject(py)?.into_any())
    }
}

/// An (M, 3, 6) array as (M, 18) rows (a reshape: a view where numpy can make one).
fn flat_rows<'py>(a: &Bound<'py, PyAny>, cols: usize) -> PyResult<Bound<'py, PyAny>> {
    match a.getattr("shape").and_then(|s| s.extract::<Vec<usize>>()) {
        Ok(s) if s.len() == 3 && s[1] * s[2] == cols => a.call_method1("reshape", (s[0], cols)),
        _ => Err(PyValueError::new_err(
            "triangles must have shape (M, 3, 6): per vertex clip x, y, z, w, then u, v",
        )),
    }
}
