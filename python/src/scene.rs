//! Scenes from Python: `texsample.Scene.load(path)` (or `from_toml`), `.render(backend)` ->
//! an (H, W, 3) float32 array of linear RGB, `.render_planned(backend, max_error=)` -> a dict
//! with the planned image, the default and reference images, each material's plan and the
//! errors.

use crate::{py_err, Backend};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use texsample::scene::Image;
use texsample::Metric;

/// A scene file (TOML: textures, objects with materials, camera, image size) with its textures
/// made, ready to render on any backend (paths in it relative to its folder).
#[pyclass(frozen, module = "texsample")]
pub struct Scene {
    inner: texsample::scene::Scene,
}

/// An image as (H, W, 3) float32, row 0 at the top.
fn array<'py>(py: Python<'py>, img: &Image) -> PyResult<Bound<'py, PyAny>> {
    let flat: &[f32] = bytemuck::cast_slice(&img.pixels);
    let (h, w) = (img.height as usize, img.width as usize);
    Ok(PyArray1::from_slice(py, flat)
        .reshape([h, w, 3])?
        .into_any())
}

#[pymethods]
impl Scene {
    /// Reads a scene file (see docs/scenes.md for its keys; `scenes/` has examples).
    #[staticmethod]
    fn load(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Scene> {
        let inner = py
            .detach(|| texsample::scene::Scene::load(&path))
            .map_err(py_err)?;
        Ok(Scene { inner })
    }

    /// A scene from TOML text, texture paths relative to `folder`.
    #[staticmethod]
    #[pyo3(signature = (text, folder=None))]
    fn from_toml(
        py: Python<'_>,
        text: &str,
        folder: Option<std::path::PathBuf>,
    ) -> PyResult<Scene> {
        let folder = folder.unwrap_or_else(|| ".".into());
        let inner = py
            .detach(|| texsample::scene::Scene::from_toml(text, &folder))
            .map_err(py_err)?;
        Ok(Scene { inner })
    }

    /// (width, height) in pixels.
    #[getter]
    fn size(&self) -> (u32, u32) {
        let c = &self.inner.file.camera;
        (c.width, c.height)
    }

    /// Renders on `backend`: `samples` x `samples` rays a pixel (1: one ray with footprints,
    /// 2D materials trilinear anisotropic up to 16), every material's lookups gathered into
    /// one bulk call. Returns (H, W, 3) float32, linear RGB.
    #[pyo3(signature = (backend, samples=1))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        backend: &Bound<'py, Backend>,
        samples: u32,
    ) -> PyResult<Bound<'py, PyAny>> {
        let b = &backend.get().inner;
        let img = py
            .detach(|| self.inner.render_samples(b, samples))
            .map_err(py_err)?;
        array(py, &img)
    }

    /// Plans every material's lookup under `max_error` ("max" or "rms" per RGB channel,
    /// against the reference render of 32 x 32 rays a pixel with f64 lookups; three pixels in
    /// four to choose by, every fourth held out) on `backend` and renders with the plans. Returns a dict: "image", "default" (the render without plans),
    /// "reference" ((H, W, 3) arrays), "image_error" and "default_error" ((max, rms) against
    /// the reference), "lookup_secs" (planned, default), "texture_bytes" (planned, default),
    /// "plans" (one dict a material: name, pixels, chosen (in words), error, holdout_error,
    /// mpx_per_s, texture_bytes), "table" (every candidate as text).
    #[pyo3(signature = (backend, *, max_error, metric="max"))]
    fn render_planned<'py>(
        &self,
        py: Python<'py>,
        backend: &Bound<'py, Backend>,
        max_error: f64,
        metric: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let metric: Metric = metric.parse().map_err(py_err)?;
        // One backend: the library plans across a slice of owned backends, and a Python
        // Backend is its own object (planning over the CPU and the GPU at once is the CLI's).
        let b = std::slice::from_ref(&backend.get().inner);
        let r = py
            .detach(|| self.inner.render_planned(b, max_error, metric))
            .map_err(py_err)?;
        let d = PyDict::new(py);
        d.set_item("image", array(py, &r.image)?)?;
        d.set_item("default", array(py, &r.default)?)?;
        d.set_item("reference", array(py, &r.reference)?)?;
        d.set_item("image_error", r.image_error)?;
        d.set_item("default_error", r.default_error)?;
        d.set_item("lookup_secs", r.lookup_secs)?;
        d.set_item("texture_bytes", r.texture_bytes)?;
        let plans = pyo3::types::PyList::empty(py);
        for p in &r.plans {
            let c = p.chosen();
            let m = PyDict::new(py);
            m.set_item("name", &p.name)?;
            m.set_item("pixels", p.pixels)?;
            m.set_item("chosen", c.describe())?;
            m.set_item("error", c.error)?;
            m.set_item("holdout_error", c.holdout_error)?;
            m.set_item("mpx_per_s", c.mpx_per_s)?;
            m.set_item("texture_bytes", c.texture_bytes)?;
            plans.append(m)?;
        }
        d.set_item("plans", plans)?;
        d.set_item("table", r.table())?;
        Ok(d)
    }
}
