//! `texsample._texsample`: the Python module (numpy in, numpy out). Every lookup runs with the
//! GIL released (`Python::detach`), on slices of the caller's arrays where they are already
//! C-contiguous of the right dtype. `python/texsample/__init__.py` re-exports it; the stubs are
//! `python/texsample/_texsample.pyi`.

mod args;
mod bench;
mod convert;
mod families;
mod mips;
mod plan;
mod scene;
mod textures;

use args::{fill, tex, upstream, Keywords, Tex};
use convert::out_array;
use mips::{check_kind, MipKeywords};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use texsample::prelude::*;
use texsample::Backend as _;
use texsample::{AnyBackend, Cpu, Error, Filter, Gpu, Wrt};
use textures::{MipTexture2d, MipTextureCube, Texture1d, Texture2d, Texture3d, TextureCube};

pyo3::create_exception!(
    _texsample,
    GpuError,
    PyRuntimeError,
    "The GPU failed (device lost, out of memory, a driver error); the message has the cause."
);
pyo3::create_exception!(
    _texsample,
    NoAdapter,
    GpuError,
    "No GPU adapter: install a Vulkan driver (apt-get install mesa-vulkan-drivers libvulkan1 for software rendering) or use backend(\"cpu\")."
);

/// A library error as the Python exception a caller expects: `NoAdapter`, `GpuError` for a
/// device failure, `OSError` for a file, `ValueError` for a caller's mistake (the Rust message,
/// which says what to change).
pub(crate) fn py_err(e: Error) -> PyErr {
    let msg = e.to_string();
    match e {
        Error::NoAdapter(_) => NoAdapter::new_err(msg),
        Error::Gpu(_) => GpuError::new_err(msg),
        Error::Io { .. } => pyo3::exceptions::PyOSError::new_err(msg),
        _ => PyValueError::new_err(msg),
    }
}

/// The CPU or the GPU. Safe to share between Python threads: lookups release the GIL, and two
/// threads' lookups on one backend run side by side (the GPU queues them).
#[pyclass(frozen, module = "texsample")]
pub(crate) struct Backend {
    pub(crate) inner: AnyBackend,
}

#[pymethods]
impl Backend {
    /// "cpu" or "gpu".
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    /// What the backend is: the CPU's lanes and threads, or the GPU adapter.
    fn describe(&self) -> String {
        self.inner.describe()
    }

    fn __repr__(&self) -> String {
        format!("texsample.Backend({})", self.inner.describe())
    }

    /// A 2D texture from an (H, W, C) array, C = 1 or 4 (or (H, W): one channel), row 0 at
    /// v = 0: float32 -> rgba32float / r32float, uint8 -> rgba8unorm / r8unorm (or, with
    /// `srgb=True`, a (H, W, 4) uint8 array of sRGB-encoded color -> rgba8unorm-srgb, sampled in
    /// linear light), float16 -> rgba16float (4 channels). The texels are copied once (into the
    /// texture, or to the GPU).
    #[pyo3(signature = (img, *, srgb=false))]
    fn texture2d(&self, py: Python<'_>, img: &Bound<'_, PyAny>, srgb: bool) -> PyResult<Texture2d> {
        let t = convert::texture_2d(img, srgb)?;
        let (size, format) = ([t.width(), t.height(), 1], t.format());
        let inner = py.detach(|| self.inner.upload_2d(&t)).map_err(py_err)?;
        Ok(Texture2d {
            inner,
            host: t,
            size,
            levels: 1,
            channels: format.channels(),
            format,
        })
    }

    /// A 3D texture from a (D, H, W, C) array, C = 1 or 4 (or (D, H, W)), slice 0 at w = 0;
    /// the dtypes as `texture2d`.
    fn texture3d(&self, py: Python<'_>, img: &Bound<'_, PyAny>) -> PyResult<Texture3d> {
        let t = convert::texture_3d(img)?;
        let (size, format) = ([t.width(), t.height(), t.depth()], t.format());
        let inner = py.detach(|| self.inner.upload_3d(&t)).map_err(py_err)?;
        Ok(Texture3d {
            inner,
            host: (),
            size,
            levels: 1,
            channels: format.channels(),
            format,
        })
    }

    /// A 1D texture from a (W, C) array, C = 1 or 4 (or (W,)); the dtypes as `texture2d`.
    fn texture1d(&self, py: Python<'_>, img: &Bound<'_, PyAny>) -> PyResult<Texture1d> {
        let t = convert::texture_1d(img)?;
        let (size, format) = ([t.width(), 1, 1], t.format());
        let inner = py.detach(|| self.inner.upload_1d(&t)).map_err(py_err)?;
        Ok(Texture1d {
            inner,
            host: (),
            size,
            levels: 1,
            channels: format.channels(),
            format,
        })
    }

    /// A cube map from a (6, S, S, C) array (or (6, S, S)): the faces +X, -X, +Y, -Y, +Z, -Z,
    /// each as `texture2d` takes it (Vulkan orientation: s right, t down in every face).
    fn cube(&self, py: Python<'_>, faces: &Bound<'_, PyAny>) -> PyResult<TextureCube> {
        let n = faces.len().unwrap_or(0);
        if n != 6
            || faces
                .getattr("ndim")
                .and_then(|d| d.extract::<usize>())
                .unwrap_or(0)
                < 3
        {
            return Err(PyValueError::new_err(format!(
                "a cube is a (6, S, S, C) or (6, S, S) array of faces +X, -X, +Y, -Y, +Z, -Z; got {} faces",
                n
            )));
        }
        let faces: Vec<texsample::Texture2d> = (0..6)
            .map(|i| convert::texture_2d(&faces.get_item(i)?, false))
            .collect::<PyResult<_>>()?;
        let cube = texsample::TextureCube::from_faces(faces.try_into().expect("six faces"))
            .map_err(py_err)?;
        self.upload_cube(py, cube)
    }

    /// A cube map from one image in the horizontal-cross layout (4 faces wide, 3 tall: +Y
    /// above +Z; -X, +Z, +X, -Z across; -Y below), the array as `texture2d` takes it.
    fn cube_from_cross(&self, py: Python<'_>, img: &Bound<'_, PyAny>) -> PyResult<TextureCube> {
        let cross = convert::texture_2d(img, false)?;
        let cube = texsample::TextureCube::from_cross(&cross).map_err(py_err)?;
        self.upload_cube(py, cube)
    }

    /// Samples a texture at queries: a Texture2d at uv (N, 2), a Texture3d at uvw (N, 3), a
    /// Texture1d at u (N,) or (N, 1); float32, coordinates in [0, 1] across the texture, texel
    /// centers at (i + 0.5) / size. Returns (N, C) float32 for 2D (C the texture's channels)
    /// and (N, 4) for 1D and 3D (one channel as (r, 0, 0, 1)), or fills `out` (C-contiguous
    /// float32 of that shape) and returns it. NaN or infinite coordinates give the border
    /// color. `wrap` sets every axis, `wrap_v`/`wrap_w` override one. `matrix`: an affine map
    /// applied to (u, v, 1) (3x3) or (u, v, w, 1) (4x4) first. `weight_bits`: fraction bits of
    /// the linear weights (1 to 24; 8 is a hardware sampler's). A TextureCube takes
    /// directions (N, 3) (any length; the face by the largest axis, ties to z over y over x) and
    /// returns (N, 4): `filter` nearest or linear, `seamless=True` filters across face edges,
    /// `border` is the color of a direction that picks no face (zero, NaN); the wrap, matrix
    /// and weight keywords do not apply.
    ///
    /// A MipTexture2d (from `mipmap`) takes uv with exactly one footprint: `lod` (levels, a
    /// float or (N,)), `grads` ((N, 4): du/dx, dv/dx, du/dy, dv/dy) or `cones` ((N, 2): spread
    /// in radians, hit distance; times `cone_scale`), and `mip_filter` (between levels),
    /// `max_aniso` (1 to 16 taps), `lod_bias`, `min_lod`/`max_lod` (the library's
    /// MipSampler); the queries are packed with their footprint once. A MipTextureCube takes
    /// directions with `lod` or, from `prefilter`, `roughness` ([0, 1], a float or (N,)).
    #[pyo3(signature = (texture, queries, *, filter="linear", wrap="repeat", wrap_v=None, wrap_w=None, border=(0.0, 0.0, 0.0, 0.0), matrix=None, weight_bits=24, seamless=false, lod=None, grads=None, cones=None, roughness=None, mip_filter="linear", max_aniso=1, lod_bias=0.0, min_lod=None, max_lod=None, cone_scale=1.0, out=None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        texture: &Bound<'py, PyAny>,
        queries: &Bound<'py, PyAny>,
        filter: &str,
        wrap: &str,
        wrap_v: Option<&str>,
        wrap_w: Option<&str>,
        border: (f32, f32, f32, f32),
        matrix: Option<&Bound<'py, PyAny>>,
        weight_bits: u32,
        seamless: bool,
        lod: Option<&Bound<'py, PyAny>>,
        grads: Option<&Bound<'py, PyAny>>,
        cones: Option<&Bound<'py, PyAny>>,
        roughness: Option<&Bound<'py, PyAny>>,
        mip_filter: &str,
        max_aniso: u32,
        lod_bias: f32,
        min_lod: Option<f32>,
        max_lod: Option<f32>,
        cone_scale: f32,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = Keywords {
            filter,
            wrap,
            wrap_v,
            wrap_w,
            border,
            matrix,
            weight_bits,
        };
        let m = MipKeywords {
            lod,
            grads,
            cones,
            roughness,
            mip_filter,
            max_aniso,
            lod_bias,
            min_lod,
            max_lod,
            cone_scale,
        };
        let b = &self.inner;
        let kind = tex(texture)?;
        check_kind(&kind, seamless, &m)?;
        match kind {
            Tex::Mip2d(t) => mips::sample_2d(py, b, t, (&k, &m), queries, out),
            Tex::MipCube(t) => mips::sample_cube(py, b, t, (&k, &m, seamless), queries, out),
            Tex::Cube(t) => {
                let filter: Filter = filter.parse().map_err(py_err)?;
                let q = convert::queries(queries, "queries", 3, "a cube map (directions)")?;
                let out = out_array(py, out, q.len() / 3, 4)?;
                let (q, none) = (q.as_vec3(), k.border());
                fill(py, out, |dst| {
                    let dst = bytemuck::cast_slice_mut(dst);
                    b.sample_cube_into(&t.inner, filter, seamless, none, q, dst)
                })
            }
            Tex::D2(t) => {
                let s = k.sampler()?;
                let q = convert::queries(queries, "queries", 2, "a 2D texture")?;
                let out = out_array(py, out, q.len() / 2, t.channels)?;
                let q = q.as_vec2();
                fill(py, out, |dst| b.sample_2d_into(&t.inner, &s, q, dst))
            }
            Tex::D3(t) => {
                let s = k.sampler_3d()?;
                let q = convert::queries(queries, "queries", 3, "a 3D texture")?;
                let out = out_array(py, out, q.len() / 3, 4)?;
                let q = q.as_vec3();
                fill(py, out, |dst| {
                    b.sample_3d_into(&t.inner, &s, q, bytemuck::cast_slice_mut(dst))
                })
            }
            Tex::D1(t) => {
                let s = k.sampler()?;
                let q = convert::queries(queries, "queries", 1, "a 1D texture")?;
                let out = out_array(py, out, q.len(), 4)?;
                let q = q.as_f32();
                fill(py, out, |dst| {
                    b.sample_1d_into(&t.inner, &s, q, bytemuck::cast_slice_mut(dst))
                })
            }
        }
    }

    /// The backward pass of `sample` with the same texture, queries and keywords, for the
    /// upstream gradient `grad_out` (float32, `sample`'s result shape; a one-channel 3D texture
    /// reads the red column of its (N, 4), a cube's one-channel faces the red column too).
    /// Returns the texel gradient, summed in a fixed point so that it is the same bits on every
    /// run and backend: in the texture's shape ((H, W, C), (D, H, W, C), a cube's
    /// (6, S, S, C)), or a list of one such array a level for a MipTexture2d or
    /// MipTextureCube (a cube chain takes lod=, not roughness=). With `coords=True`, also the
    /// gradient with respect to the queries ((N, 2) or (N, 3); a cube's is orthogonal to the
    /// direction; the footprint gets none), as a tuple. 1D textures have no backward pass.
    #[pyo3(signature = (texture, queries, grad_out, *, filter="linear", wrap="repeat", wrap_v=None, wrap_w=None, border=(0.0, 0.0, 0.0, 0.0), matrix=None, weight_bits=24, seamless=false, lod=None, grads=None, cones=None, mip_filter="linear", max_aniso=1, lod_bias=0.0, min_lod=None, max_lod=None, cone_scale=1.0, coords=false))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn backward<'py>(
        &self,
        py: Python<'py>,
        texture: &Bound<'py, PyAny>,
        queries: &Bound<'py, PyAny>,
        grad_out: &Bound<'py, PyAny>,
        filter: &str,
        wrap: &str,
        wrap_v: Option<&str>,
        wrap_w: Option<&str>,
        border: (f32, f32, f32, f32),
        matrix: Option<&Bound<'py, PyAny>>,
        weight_bits: u32,
        seamless: bool,
        lod: Option<&Bound<'py, PyAny>>,
        grads: Option<&Bound<'py, PyAny>>,
        cones: Option<&Bound<'py, PyAny>>,
        mip_filter: &str,
        max_aniso: u32,
        lod_bias: f32,
        min_lod: Option<f32>,
        max_lod: Option<f32>,
        cone_scale: f32,
        coords: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = Keywords {
            filter,
            wrap,
            wrap_v,
            wrap_w,
            border,
            matrix,
            weight_bits,
        };
        let m = MipKeywords {
            lod,
            grads,
            cones,
            roughness: None,
            mip_filter,
            max_aniso,
            lod_bias,
            min_lod,
            max_lod,
            cone_scale,
        };
        let wrt = if coords {
            Wrt::TexelsAndQueries
        } else {
            Wrt::Texels
        };
        let b = &self.inner;
        let kind = tex(texture)?;
        check_kind(&kind, seamless, &m)?;
        let (texels, dq, shape, dims) = match kind {
            Tex::Mip2d(t) => {
                return mips::backward_2d(py, b, t, (&k, &m), queries, grad_out, coords)
            }
            Tex::MipCube(t) => {
                let km = (&k, &m, seamless);
                return mips::backward_cube_mip(py, b, t, km, queries, grad_out, coords);
            }
            Tex::Cube(t) => {
                return mips::backward_cube(py, b, t, (&k, seamless), queries, grad_out, coords)
            }
            Tex::D2(t) => {
                let s = k.sampler()?;
                let q = convert::queries(queries, "queries", 2, "a 2D texture")?;
                let g = upstream(grad_out, q.len() / 2, t.channels)?;
                let (q, g) = (q.as_vec2(), g.as_f32());
                let r = py
                    .detach(|| b.backward_2d(&t.inner, &s, q, g, wrt))
                    .map_err(py_err)?;
                let [w, h, _] = t.size.map(|x| x as usize);
                let dq: Vec<f32> = bytemuck::cast_slice(&r.queries).to_vec();
                (r.texels, dq, vec![h, w, t.channels], 2)
            }
            Tex::D3(t) => {
                let s = k.sampler_3d()?;
                let q = convert::queries(queries, "queries", 3, "a 3D texture")?;
                // As `sample`'s result: (N, 4), one channel as (r, 0, 0, 1), whose red
                // column is the one-channel pass's upstream gradient.
                let g = upstream(grad_out, q.len() / 3, 4)?;
                let red: Vec<f32>;
                let g = if t.channels == 1 {
                    red = g.as_f32().iter().step_by(4).copied().collect();
                    &red[..]
                } else {
                    g.as_f32()
                };
                let q = q.as_vec3();
                let r = py
                    .detach(|| b.backward_3d(&t.inner, &s, q, g, wrt))
                    .map_err(py_err)?;
                let [w, h, d] = t.size.map(|x| x as usize);
                let dq: Vec<f32> = bytemuck::cast_slice(&r.queries).to_vec();
                (r.texels, dq, vec![d, h, w, t.channels], 3)
            }
            Tex::D1(_) => {
                return Err(PyValueError::new_err(
                    "1D lookups have no backward pass: sample a Texture2d of height 1 instead",
                ))
            }
        };
        let texels = PyArray1::from_vec(py, texels).reshape(shape)?;
        mips::result(py, texels.into_any(), &dq, dims, coords)
    }
}

impl Backend {
    fn upload_cube(&self, py: Python<'_>, cube: texsample::TextureCube) -> PyResult<TextureCube> {
        let (s, format) = (cube.size(), cube.format());
        let inner = py
            .detach(|| self.inner.upload_cube(&cube))
            .map_err(py_err)?;
        Ok(TextureCube {
            inner,
            host: cube,
            size: [s, s, 6],
            levels: 1,
            channels: format.channels(),
            format,
        })
    }
}

/// A backend: "cpu" (all cores, or `threads` of them), "gpu" (the first adapter; `NoAdapter`
/// if there is none) or "auto" (a hardware GPU if there is one, else the CPU).
#[pyfunction]
#[pyo3(signature = (kind="auto", threads=None))]
fn backend(py: Python<'_>, kind: &str, threads: Option<usize>) -> PyResult<Backend> {
    let cpu = || -> PyResult<AnyBackend> {
        Ok(AnyBackend::Cpu(match threads {
            Some(t) => Cpu::with_threads(t).map_err(py_err)?,
            None => Cpu::new(),
        }))
    };
    let inner = match kind {
        "cpu" => cpu()?,
        "gpu" => AnyBackend::Gpu(py.detach(Gpu::new).map_err(py_err)?),
        "auto" => match py.detach(Gpu::new) {
            Ok(g) if !g.adapter().software => AnyBackend::Gpu(g),
            _ => cpu()?,
        },
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown backend {other:?}: use \"cpu\", \"gpu\" or \"auto\""
            )))
        }
    };
    Ok(Backend { inner })
}

/// Linear values (a float32 array of any shape) as 8-bit sRGB codes (uint8, the same shape):
/// each the nearest code (NaN and below 0: 0, above 1: 255), as the scene renderer's PNGs.
#[pyfunction]
fn srgb_encode<'py>(
    py: Python<'py>,
    values: numpy::PyReadonlyArrayDyn<'py, f32>,
) -> Bound<'py, numpy::PyArrayDyn<u8>> {
    use numpy::IntoPyArray;
    let v = values.as_array().mapv(texsample::conventions::srgb_encode);
    v.into_pyarray(py)
}

/// 8-bit sRGB codes (a uint8 array of any shape) as linear float32: the decode table both
/// backends read rgba8unorm-srgb textures by.
#[pyfunction]
fn srgb_decode<'py>(
    py: Python<'py>,
    codes: numpy::PyReadonlyArrayDyn<'py, u8>,
) -> Bound<'py, numpy::PyArrayDyn<f32>> {
    use numpy::IntoPyArray;
    let v = codes.as_array().mapv(texsample::conventions::srgb_decode);
    v.into_pyarray(py)
}

#[pymodule]
fn _texsample(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(backend, m)?)?;
    m.add_function(wrap_pyfunction!(srgb_encode, m)?)?;
    m.add_function(wrap_pyfunction!(srgb_decode, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_class::<plan::Plan>()?;
    m.add_class::<plan::PlannedTexture2d>()?;
    m.add_class::<scene::Scene>()?;
    m.add_class::<Backend>()?;
    m.add_class::<Texture1d>()?;
    m.add_class::<Texture2d>()?;
    m.add_class::<Texture3d>()?;
    m.add_class::<TextureCube>()?;
    m.add_class::<MipTexture2d>()?;
    m.add_class::<MipTextureCube>()?;
    m.add("GpuError", m.py().get_type::<GpuError>())?;
    m.add("NoAdapter", m.py().get_type::<NoAdapter>())?;
    Ok(())
}
