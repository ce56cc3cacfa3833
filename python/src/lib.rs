//! `texsample._texsample`: the Python module (numpy in, numpy out). Every lookup runs with the
//! GIL released (`Python::detach`), on slices of the caller's arrays where they are already
//! C-contiguous of the right dtype. `python/texsample/__init__.py` re-exports it; the stubs are
//! `python/texsample/_texsample.pyi`.

mod convert;

use convert::{out_array, queries, texture_2d};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use texsample::prelude::*;
use texsample::Backend as _;
use texsample::{AnyBackend, AnyTexture2d, Cpu, Error, Filter, Gpu, Sampler, Wrap, Wrt};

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
struct Backend {
    inner: AnyBackend,
}

/// A 2D texture held by one backend (the CPU's copy, or its upload to the GPU).
#[pyclass(frozen, module = "texsample")]
struct Texture2d {
    inner: AnyTexture2d,
    width: u32,
    height: u32,
    channels: usize,
    format: texsample::Format,
}

#[pymethods]
impl Texture2d {
    /// Width in texels.
    #[getter]
    fn width(&self) -> u32 {
        self.width
    }
    /// Height in texels.
    #[getter]
    fn height(&self) -> u32 {
        self.height
    }
    /// Channels of a lookup's result: 1 (r32float, r8unorm) or 4.
    #[getter]
    fn channels(&self) -> usize {
        self.channels
    }
    /// The storage format's name: rgba32float, rgba16float, rgba8unorm, r32float or r8unorm.
    #[getter]
    fn format(&self) -> &'static str {
        self.format.name()
    }
    /// "cpu" or "gpu": the backend holding it.
    #[getter]
    fn backend(&self) -> &'static str {
        match self.inner {
            texsample::AnyTexture::Cpu(_) => "cpu",
            texsample::AnyTexture::Gpu(_) => "gpu",
        }
    }
    fn __repr__(&self) -> String {
        format!(
            "texsample.Texture2d({}x{} {}, {})",
            self.width,
            self.height,
            self.format.name(),
            self.backend()
        )
    }
}

/// The sampler of a 2D lookup from the keyword arguments.
#[allow(
    clippy::too_many_arguments,
    reason = "the Python keyword arguments, one each"
)]
fn sampler_2d(
    filter: &str,
    wrap: &str,
    wrap_v: Option<&str>,
    border: (f32, f32, f32, f32),
    matrix: Option<&Bound<'_, PyAny>>,
    weight_bits: u32,
) -> PyResult<Sampler> {
    let filter: Filter = filter.parse().map_err(py_err)?;
    let wrap_u: Wrap = wrap.parse().map_err(py_err)?;
    let wrap_v: Wrap = match wrap_v {
        Some(w) => w.parse().map_err(py_err)?,
        None => wrap_u,
    };
    let mut s = Sampler::new(filter, wrap_u)
        .with_wrap_v(wrap_v)
        .with_border(glam::Vec4::new(border.0, border.1, border.2, border.3))
        .with_weight_bits(weight_bits);
    if let Some(m) = matrix {
        s = s.with_matrix(convert::matrix3(m)?);
    }
    Ok(s)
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
    /// v = 0: float32 -> rgba32float / r32float, uint8 -> rgba8unorm / r8unorm, float16 ->
    /// rgba16float (4 channels). The texels are copied once (into the texture, or to the GPU).
    fn texture2d(&self, py: Python<'_>, img: &Bound<'_, PyAny>) -> PyResult<Texture2d> {
        let tex = texture_2d(img)?;
        let (width, height, format) = (tex.width(), tex.height(), tex.format());
        let inner = py.detach(|| self.inner.upload_2d(&tex)).map_err(py_err)?;
        Ok(Texture2d {
            inner,
            width,
            height,
            channels: format.channels(),
            format,
        })
    }

    /// Samples a 2D texture at uv, an (N, 2) float32 array (u, v in [0, 1] across the texture;
    /// texel centers at (i + 0.5) / size). Returns (N, C) float32, C the texture's channels,
    /// or fills `out` (C-contiguous (N, C) float32) and returns it. NaN or infinite
    /// coordinates give the border color. `matrix`: a 3x3 affine map applied to (u, v, 1)
    /// first. `weight_bits`: fraction bits of the linear weights (1 to 24; 8 is a hardware
    /// sampler's).
    #[pyo3(signature = (texture, uv, *, filter="linear", wrap="repeat", wrap_v=None, border=(0.0, 0.0, 0.0, 0.0), matrix=None, weight_bits=24, out=None))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        texture: &Texture2d,
        uv: &Bound<'py, PyAny>,
        filter: &str,
        wrap: &str,
        wrap_v: Option<&str>,
        border: (f32, f32, f32, f32),
        matrix: Option<&Bound<'py, PyAny>>,
        weight_bits: u32,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let s = sampler_2d(filter, wrap, wrap_v, border, matrix, weight_bits)?;
        let q = queries(uv, "uv", 2, "a 2D texture")?;
        let n = q.len() / 2;
        let out = out_array(py, out, n, texture.channels)?;
        {
            let mut rw = out.try_readwrite().map_err(|e| {
                PyValueError::new_err(format!("out is in use elsewhere ({e}): pass another array"))
            })?;
            let dst = rw.as_slice_mut().expect("checked C-contiguous");
            let q = q.as_vec2();
            py.detach(|| self.inner.sample_2d_into(&texture.inner, &s, q, dst))
                .map_err(py_err)?;
        }
        Ok(out.into_any())
    }

    /// The backward pass of `sample` with the same texture, uv and sampler keywords, for the
    /// upstream gradient `grad_out` ((N, C) float32, as `sample`'s result). Returns the texel
    /// gradient, (H, W, C) float32, summed in a fixed point so that it is the same bits on
    /// every run and backend; with `coords=True`, also the (N, 2) float32 gradient with
    /// respect to uv, as a tuple.
    #[pyo3(signature = (texture, uv, grad_out, *, filter="linear", wrap="repeat", wrap_v=None, border=(0.0, 0.0, 0.0, 0.0), matrix=None, weight_bits=24, coords=false))]
    #[allow(
        clippy::too_many_arguments,
        reason = "the Python keyword arguments, one each"
    )]
    fn backward<'py>(
        &self,
        py: Python<'py>,
        texture: &Texture2d,
        uv: &Bound<'py, PyAny>,
        grad_out: &Bound<'py, PyAny>,
        filter: &str,
        wrap: &str,
        wrap_v: Option<&str>,
        border: (f32, f32, f32, f32),
        matrix: Option<&Bound<'py, PyAny>>,
        weight_bits: u32,
        coords: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let s = sampler_2d(filter, wrap, wrap_v, border, matrix, weight_bits)?;
        let q = queries(uv, "uv", 2, "a 2D texture")?;
        let n = q.len() / 2;
        let g = queries(
            grad_out,
            "grad_out",
            texture.channels,
            "this texture's result",
        )?;
        if g.len() / texture.channels != n {
            return Err(PyValueError::new_err(format!(
                "grad_out has {} rows, uv {n}: pass one gradient row per query",
                g.len() / texture.channels
            )));
        }
        let wrt = if coords {
            Wrt::TexelsAndQueries
        } else {
            Wrt::Texels
        };
        let (qs, gs) = (q.as_vec2(), g.as_f32());
        let grad = py
            .detach(|| self.inner.backward_2d(&texture.inner, &s, qs, gs, wrt))
            .map_err(py_err)?;
        let (h, w, c) = (
            texture.height as usize,
            texture.width as usize,
            texture.channels,
        );
        let texels = PyArray1::from_vec(py, grad.texels).reshape([h, w, c])?;
        if !coords {
            return Ok(texels.into_any());
        }
        let dq: Vec<f32> = bytemuck::cast_slice(&grad.queries).to_vec();
        let dq = PyArray1::from_vec(py, dq).reshape([n, 2])?;
        Ok((texels, dq).into_pyobject(py)?.into_any())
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

#[pymodule]
fn _texsample(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(backend, m)?)?;
    m.add_class::<Backend>()?;
    m.add_class::<Texture2d>()?;
    m.add("GpuError", m.py().get_type::<GpuError>())?;
    m.add("NoAdapter", m.py().get_type::<NoAdapter>())?;
    Ok(())
}
