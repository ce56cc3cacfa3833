//! What a lookup's arguments are: the keywords (`Keywords`), the texture's kind (`Tex`), the
//! upstream gradient, and `fill`, which runs a lookup into its result with the GIL released.

use crate::convert;
use crate::py_err;
use crate::textures::{MipTexture2d, MipTextureCube, Texture1d, Texture2d, Texture3d, TextureCube};
use numpy::PyArrayMethods;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use texsample::{Error, Filter, Sampler, Sampler3d, Wrap};

/// The lookup's keyword arguments, as Python passed them.
pub struct Keywords<'a, 'py> {
    pub filter: &'a str,
    pub wrap: &'a str,
    pub wrap_v: Option<&'a str>,
    pub wrap_w: Option<&'a str>,
    pub border: (f32, f32, f32, f32),
    pub matrix: Option<&'a Bound<'py, PyAny>>,
    pub weight_bits: u32,
}

impl Keywords<'_, '_> {
    fn wraps(&self) -> PyResult<[Wrap; 3]> {
        let u: Wrap = self.wrap.parse().map_err(py_err)?;
        let v: Wrap = self.wrap_v.map_or(Ok(u), str::parse).map_err(py_err)?;
        let w: Wrap = self.wrap_w.map_or(Ok(u), str::parse).map_err(py_err)?;
        Ok([u, v, w])
    }

    pub fn border(&self) -> glam::Vec4 {
        let b = self.border;
        glam::Vec4::new(b.0, b.1, b.2, b.3)
    }

    /// The sampler of a 1D or 2D lookup (a 1D lookup refuses a matrix).
    pub fn sampler(&self) -> PyResult<Sampler> {
        let filter: Filter = self.filter.parse().map_err(py_err)?;
        let [u, v, _] = self.wraps()?;
        let mut s = Sampler::new(filter, u)
            .with_wrap_v(v)
            .with_border(self.border())
            .with_weight_bits(self.weight_bits);
        if let Some(m) = self.matrix {
            s = s.with_matrix(convert::matrix3(m)?);
        }
        Ok(s)
    }

    pub fn sampler_3d(&self) -> PyResult<Sampler3d> {
        let filter: Filter = self.filter.parse().map_err(py_err)?;
        let [u, v, w] = self.wraps()?;
        let mut s = Sampler3d::new(filter, u)
            .with_wrap(1, v)
            .with_wrap(2, w)
            .with_border(self.border())
            .with_weight_bits(self.weight_bits);
        if let Some(m) = self.matrix {
            s = s.with_matrix(convert::matrix4(m)?);
        }
        Ok(s)
    }
}

/// Runs `f` on `out`'s floats with the GIL released.
pub fn fill<'py>(
    py: Python<'py>,
    out: Bound<'py, numpy::PyArray2<f32>>,
    f: impl FnOnce(&mut [f32]) -> Result<(), Error> + Send,
) -> PyResult<Bound<'py, PyAny>> {
    {
        let mut rw = out.try_readwrite().map_err(|e| {
            PyValueError::new_err(format!("out is in use elsewhere ({e}): pass another array"))
        })?;
        let dst = rw.as_slice_mut().expect("checked C-contiguous");
        py.detach(|| f(dst)).map_err(py_err)?;
    }
    Ok(out.into_any())
}

/// What a texture argument is: one of the three kinds.
pub enum Tex<'a> {
    D1(&'a Texture1d),
    D2(&'a Texture2d),
    D3(&'a Texture3d),
    Cube(&'a TextureCube),
    Mip2d(&'a MipTexture2d),
    MipCube(&'a MipTextureCube),
}

pub fn tex<'a>(t: &'a Bound<'_, PyAny>) -> PyResult<Tex<'a>> {
    if let Ok(t) = t.cast::<Texture2d>() {
        return Ok(Tex::D2(t.get()));
    }
    if let Ok(t) = t.cast::<Texture3d>() {
        return Ok(Tex::D3(t.get()));
    }
    if let Ok(t) = t.cast::<Texture1d>() {
        return Ok(Tex::D1(t.get()));
    }
    if let Ok(t) = t.cast::<TextureCube>() {
        return Ok(Tex::Cube(t.get()));
    }
    if let Ok(t) = t.cast::<MipTexture2d>() {
        return Ok(Tex::Mip2d(t.get()));
    }
    if let Ok(t) = t.cast::<MipTextureCube>() {
        return Ok(Tex::MipCube(t.get()));
    }
    Err(PyTypeError::new_err(format!(
        "texture must be a texsample Texture1d, Texture2d, Texture3d, TextureCube, MipTexture2d or MipTextureCube (from Backend.texture1d/2d/3d, cube, cube_from_cross, mipmap, prefilter); got {}",
        t.get_type().name().map(|n| n.to_string()).unwrap_or_default()
    )))
}

/// The upstream gradient: (n, c) float32.
pub fn upstream<'py>(g: &Bound<'py, PyAny>, n: usize, c: usize) -> PyResult<convert::Floats<'py>> {
    let f = convert::queries(g, "grad_out", c, "this lookup's result")?;
    if f.len() / c != n {
        return Err(PyValueError::new_err(format!(
            "grad_out has {} rows, queries {n}: pass one gradient row per query",
            f.len() / c
        )));
    }
    Ok(f)
}
