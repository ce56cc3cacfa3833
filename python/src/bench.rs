//! What benchmarks need from inside the module: `Backend._timed_sample`, the 2D lookup with the
//! library call itself timed (the binding's overhead is the Python call's time minus this;
//! `benches/peers/python_peers.py`). Not part of the API (no stub, a leading underscore).

use crate::args::Keywords;
use crate::convert::{self, out_array};
use crate::textures::Texture2d;
use crate::{py_err, Backend};
use numpy::PyArrayMethods;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use texsample::prelude::*;

#[pymethods]
impl Backend {
    /// `sample(texture, queries, filter=, wrap=, out=out)` on a Texture2d, returning the
    /// seconds the library call took (measured inside, with the GIL released), as a Rust
    /// program calling `sample_2d_into` would time it.
    #[pyo3(name = "_timed_sample", signature = (texture, queries, out, *, filter="linear", wrap="repeat"))]
    fn timed_sample<'py>(
        &self,
        py: Python<'py>,
        texture: &Bound<'py, Texture2d>,
        queries: &Bound<'py, PyAny>,
        out: Bound<'py, PyAny>,
        filter: &str,
        wrap: &str,
    ) -> PyResult<f64> {
        let k = Keywords {
            filter,
            wrap,
            wrap_v: None,
            wrap_w: None,
            border: (0.0, 0.0, 0.0, 0.0),
            matrix: None,
            weight_bits: 24,
        };
        let s = k.sampler()?;
        let t = texture.get();
        let q = convert::queries(queries, "queries", 2, "a 2D texture")?;
        let out = out_array(py, Some(out), q.len() / 2, t.channels)?;
        let mut rw = out
            .try_readwrite()
            .map_err(|e| PyValueError::new_err(format!("out is in use elsewhere ({e})")))?;
        let dst = rw.as_slice_mut().expect("checked C-contiguous");
        let (b, q) = (&self.inner, q.as_vec2());
        py.detach(|| {
            let t0 = std::time::Instant::now();
            b.sample_2d_into(&t.inner, &s, q, dst)
                .map(|()| t0.elapsed().as_secs_f64())
        })
        .map_err(py_err)
    }
}
