//! The planner from Python: `texsample.plan(texture, queries, max_error=...)` -> `Plan`
//! (`.choice`, `.table`, `.to_json()`, `.apply(backend)` -> `PlannedTexture2d`). 2D lookups.

use crate::args::fill;
use crate::convert::{self, out_array};
use crate::textures::Texture2d;
use crate::{py_err, Backend};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use texsample::prelude::*;
use texsample::{AnyBackend, AnyTexture2d, Metric, Planner, Sampler, Wrap};

/// A plan: the fastest 2D lookup variant (storage format, mip level as the base, filter,
/// weight bits, backend) whose error on the sample and on held-out queries is within budget,
/// and the table it was chosen from (from `texsample.plan`, or `Plan.from_json`).
#[pyclass(frozen, module = "texsample")]
pub struct Plan {
    inner: texsample::Plan,
    /// The texture it was made for (None from JSON: `apply` then needs it).
    source: Option<texsample::Texture2d>,
}

fn json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl Plan {
    /// The chosen variant as a dict (the JSON's "choice": format, filter, weight_bits,
    /// backend, level, seamless, mip_filter, max_aniso).
    #[getter]
    fn choice<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.inner.to_json())?.get_item("choice")
    }

    /// Every candidate, fastest first, as a list of dicts with the JSON's keys (the variant's,
    /// bound, measured_error, holdout_error, mq_per_s, texture_bytes).
    #[getter]
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json(py, &self.inner.to_json())?.get_item("candidates")
    }

    /// The budget.
    #[getter]
    fn max_error(&self) -> f64 {
        self.inner.max_error
    }

    /// "max" or "rms".
    #[getter]
    fn metric(&self) -> &'static str {
        self.inner.metric.name()
    }

    /// The plan as JSON: the file `texsample plan` writes and `texsample sample --plan` reads.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The table as text, one line a candidate, the choice marked (what `texsample plan`
    /// prints).
    fn text(&self) -> String {
        self.inner.table()
    }

    /// A plan from `to_json`'s text (or a file `texsample plan` wrote).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Plan> {
        let inner = texsample::Plan::from_json(text).map_err(py_err)?;
        Ok(Plan {
            inner,
            source: None,
        })
    }

    /// The texture stored once as the plan says, on `backend` (of the plan's
    /// `choice["backend"]` for its measured speed; any gives the same bits), ready for
    /// lookups with the plan's filter and weight bits. `texture`: the one the plan was made
    /// for (a Texture2d or an array), needed for a plan read from JSON.
    #[pyo3(signature = (backend, texture=None))]
    fn apply(
        &self,
        py: Python<'_>,
        backend: Py<Backend>,
        texture: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PlannedTexture2d> {
        let given = texture.map(host_texture).transpose()?;
        let Some(tex) = given.as_ref().or(self.source.as_ref()) else {
            return Err(PyValueError::new_err(
                "this plan was read from JSON: pass the texture it was made for, apply(backend, texture)",
            ));
        };
        let b = &backend.get().inner;
        let (stored, texture) = py
            .detach(|| -> Result<_, texsample::Error> {
                let stored = self.inner.store(tex)?;
                let up = b.upload_2d(&stored)?;
                Ok((stored, up))
            })
            .map_err(py_err)?;
        Ok(PlannedTexture2d {
            backend,
            plan: self.inner.clone(),
            texture,
            channels: stored.format().channels(),
            bytes: stored.as_bytes().len() as u64,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "texsample.Plan({} error <= {:e}: {})",
            self.inner.metric.name(),
            self.inner.max_error,
            self.inner.choice
        )
    }
}

/// A plan applied (`Plan.apply`): the stored texture on its backend.
#[pyclass(frozen, module = "texsample")]
pub struct PlannedTexture2d {
    backend: Py<Backend>,
    plan: texsample::Plan,
    texture: AnyTexture2d,
    channels: usize,
    bytes: u64,
}

#[pymethods]
impl PlannedTexture2d {
    /// Samples uv (N, 2) float32 as the plan chose: (N, C), or into `out`.
    #[pyo3(signature = (queries, *, out=None))]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        queries: &Bound<'py, PyAny>,
        out: Option<Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let q = convert::queries(queries, "queries", 2, "a 2D plan")?;
        let out = out_array(py, out, q.len() / 2, self.channels)?;
        let (b, q) = (&self.backend.get().inner, q.as_vec2());
        fill(py, out, |dst| {
            let s = self.plan.sampler_2d(q);
            b.sample_2d_into(&self.texture, &s, q, dst)
        })
    }

    /// Bytes the stored texture takes.
    #[getter]
    fn texture_bytes(&self) -> u64 {
        self.bytes
    }

    /// The variant it runs, in words.
    #[getter]
    fn variant(&self) -> String {
        self.plan.choice.to_string()
    }
}

/// A Texture2d argument's host texels, or an array's.
fn host_texture(t: &Bound<'_, PyAny>) -> PyResult<texsample::Texture2d> {
    match t.cast::<Texture2d>() {
        Ok(t) => Ok(t.get().host.clone()),
        Err(_) => convert::texture_2d(t, false),
    }
}

/// Plans a 2D lookup of `texture` (a Texture2d or an (H, W, C) array: the full-precision
/// truth) at `queries` (N, 2) under `max_error` ("max" or "rms" over every channel of every
/// query, against the f64 bilinear lookup of the texture as given): every storage format,
/// base level 0 to 3, nearest or bilinear with 8- or 24-bit weights, on each of `backends`
/// (default: a CPU of its own), measured on the queries (and `holdout` (M, 2), else every
/// fourth query held out); `calibration_ms` of timing a candidate; `cache` a JSON file of
/// throughputs (read instead of timing again). The wraps, border and matrix are the user's.
#[pyfunction]
#[pyo3(signature = (texture, queries, *, max_error, metric="max", holdout=None, wrap="repeat", wrap_v=None, border=(0.0, 0.0, 0.0, 0.0), matrix=None, backends=None, calibration_ms=30, cache=None))]
#[allow(
    clippy::too_many_arguments,
    reason = "the Python keyword arguments, one each"
)]
pub fn plan(
    py: Python<'_>,
    texture: &Bound<'_, PyAny>,
    queries: &Bound<'_, PyAny>,
    max_error: f64,
    metric: &str,
    holdout: Option<&Bound<'_, PyAny>>,
    wrap: &str,
    wrap_v: Option<&str>,
    border: (f32, f32, f32, f32),
    matrix: Option<&Bound<'_, PyAny>>,
    backends: Option<Vec<Py<Backend>>>,
    calibration_ms: u64,
    cache: Option<std::path::PathBuf>,
) -> PyResult<Plan> {
    let tex = host_texture(texture)?;
    let metric: Metric = metric.parse().map_err(py_err)?;
    let u: Wrap = wrap.parse().map_err(py_err)?;
    let v: Wrap = wrap_v.map_or(Ok(u), str::parse).map_err(py_err)?;
    let b = border;
    let mut s = Sampler::new(texsample::Filter::Linear, u)
        .with_wrap_v(v)
        .with_border(glam::Vec4::new(b.0, b.1, b.2, b.3));
    if let Some(m) = matrix {
        s = s.with_matrix(convert::matrix3(m)?);
    }
    let q = convert::queries(queries, "queries", 2, "a 2D plan")?;
    let h = holdout
        .map(|h| convert::queries(h, "holdout", 2, "a 2D plan"))
        .transpose()?;
    let backends = backends.unwrap_or_default();
    let mut p = Planner::new(&tex, s).with_calibration_ms(calibration_ms);
    for b in &backends {
        p = match &b.get().inner {
            AnyBackend::Cpu(c) => p.with_cpu(c),
            AnyBackend::Gpu(g) => p.with_gpu(g),
        };
    }
    if let Some(h) = &h {
        p = p.with_holdout(h.as_vec2());
    }
    if let Some(c) = cache {
        p = p.with_cache_file(c);
    }
    let q = q.as_vec2();
    let inner = py.detach(|| p.plan(q, max_error, metric)).map_err(py_err)?;
    Ok(Plan {
        inner,
        source: Some(tex),
    })
}
