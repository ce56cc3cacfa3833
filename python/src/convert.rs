//! numpy arrays in and out: zero-copy views where an array is already C-contiguous of the right
//! dtype, one copy where it is not contiguous, a `TypeError` naming the dtype for another one.

use numpy::{Element, PyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A caller's float32 array, borrowed where it is C-contiguous, else copied once.
pub enum Floats<'py> {
    Borrowed(PyReadonlyArrayDyn<'py, f32>),
    Owned(Vec<f32>),
}

impl Floats<'_> {
    pub fn as_f32(&self) -> &[f32] {
        match self {
            Floats::Borrowed(a) => a.as_slice().expect("checked C-contiguous"),
            Floats::Owned(v) => v,
        }
    }
    pub fn as_vec2(&self) -> &[glam::Vec2] {
        bytemuck::cast_slice(self.as_f32())
    }
    pub fn len(&self) -> usize {
        self.as_f32().len()
    }
}

/// The dtype's name of a numpy array, or the Python type's name of anything else.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.getattr("dtype")
        .and_then(|d| d.str().map(|s| s.to_string()))
        .unwrap_or_else(|_| {
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        })
}

/// A view of `obj` as `T`'s array, borrowed or copied once (see the module notes).
fn view<'py, T: Element + Copy>(obj: &Bound<'py, PyAny>) -> Option<(Vec<usize>, Borrow<'py, T>)> {
    let a = obj.extract::<PyReadonlyArrayDyn<'py, T>>().ok()?;
    let shape = a.shape().to_vec();
    Some(if a.is_c_contiguous() {
        (shape, Borrow::View(a))
    } else {
        let v = a.as_array().iter().copied().collect();
        (shape, Borrow::Copy(v))
    })
}

enum Borrow<'py, T: Element> {
    View(PyReadonlyArrayDyn<'py, T>),
    Copy(Vec<T>),
}

impl<T: Element> Borrow<'_, T> {
    fn slice(&self) -> &[T] {
        match self {
            Borrow::View(a) => a.as_slice().expect("checked C-contiguous"),
            Borrow::Copy(v) => v,
        }
    }
}

fn shape_str(shape: &[usize]) -> String {
    // As Python writes a tuple: (20,) for one dimension.
    let s: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    match s.len() {
        1 => format!("({},)", s[0]),
        _ => format!("({})", s.join(", ")),
    }
}

/// An (N, cols) float32 array named `name` for `what`.
pub fn queries<'py>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    cols: usize,
    what: &str,
) -> PyResult<Floats<'py>> {
    let Ok(a) = obj.extract::<PyReadonlyArrayDyn<'py, f32>>() else {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a numpy float32 array of shape (N, {cols}); got {} \
             (convert it with numpy.asarray({name}, dtype=numpy.float32))",
            type_name(obj)
        )));
    };
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != cols {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (N, {cols}) for {what}; got {}",
            shape_str(shape)
        )));
    }
    Ok(if a.is_c_contiguous() {
        Floats::Borrowed(a)
    } else {
        Floats::Owned(a.as_array().iter().copied().collect())
    })
}

/// The result array: the caller's `out` (C-contiguous float32 (n, c), checked) or a new one.
pub fn out_array<'py>(
    py: Python<'py>,
    out: Option<Bound<'py, PyAny>>,
    n: usize,
    c: usize,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let Some(out) = out else {
        return Ok(PyArray2::<f32>::zeros(py, [n, c], false));
    };
    let a = out.cast_into::<PyArray2<f32>>().map_err(|e| {
        PyTypeError::new_err(format!(
            "out must be a numpy float32 array of shape ({n}, {c}); got {}",
            type_name(&e.into_inner())
        ))
    })?;
    if a.shape() != [n, c] || !a.is_c_contiguous() {
        return Err(PyValueError::new_err(format!(
            "out must be a C-contiguous float32 array of shape ({n}, {c}); got {}{}",
            shape_str(a.shape()),
            if a.is_c_contiguous() {
                ""
            } else {
                ", not C-contiguous"
            }
        )));
    }
    Ok(a)
}

/// A 2D texture from an (H, W, C) or (H, W) array (see `Backend.texture2d`).
pub fn texture_2d(img: &Bound<'_, PyAny>) -> PyResult<texsample::Texture2d> {
    let err = texsample_err;
    let dims = |shape: &[usize]| -> PyResult<(u32, u32, usize)> {
        let c = match shape.len() {
            2 => 1,
            3 => shape[2],
            _ => 0,
        };
        if !(c == 1 || c == 4) {
            return Err(PyValueError::new_err(format!(
                "a 2D texture is an (H, W, C) array with C = 1 or 4, or (H, W); got shape {}",
                shape_str(shape)
            )));
        }
        let (h, w) = (u32::try_from(shape[0]), u32::try_from(shape[1]));
        match (w, h) {
            (Ok(w), Ok(h)) => Ok((w, h, c)),
            _ => Err(PyValueError::new_err("a texture side must fit in 32 bits")),
        }
    };
    if let Some((shape, a)) = view::<f32>(img) {
        let (w, h, c) = dims(&shape)?;
        let v = a.slice();
        return if c == 4 {
            texsample::Texture2d::from_rgba32f_flat(w, h, v)
        } else {
            texsample::Texture2d::from_r32f(w, h, v)
        }
        .map_err(err);
    }
    if let Some((shape, a)) = view::<u8>(img) {
        let (w, h, c) = dims(&shape)?;
        let v = a.slice();
        return if c == 4 {
            texsample::Texture2d::from_rgba8(w, h, v)
        } else {
            texsample::Texture2d::from_r8(w, h, v)
        }
        .map_err(err);
    }
    if let Some((shape, a)) = view::<half::f16>(img) {
        let (w, h, c) = dims(&shape)?;
        if c != 4 {
            return Err(PyValueError::new_err(
                "float16 textures are rgba16float: pass (H, W, 4), or float32 for one channel",
            ));
        }
        let texels: Vec<glam::Vec4> = a
            .slice()
            .chunks_exact(4)
            .map(|t| glam::Vec4::new(t[0].into(), t[1].into(), t[2].into(), t[3].into()))
            .collect();
        return texsample::Texture2d::from_rgba16f(w, h, &texels).map_err(err);
    }
    Err(PyTypeError::new_err(format!(
        "a texture must be a numpy float32, uint8 or float16 array; got {}",
        type_name(img)
    )))
}

fn texsample_err(e: texsample::Error) -> PyErr {
    crate::py_err(e)
}

/// A 3x3 matrix (anything numpy.asarray takes), applied to column vectors (u, v, 1).
pub fn matrix3(m: &Bound<'_, PyAny>) -> PyResult<glam::Mat3> {
    let np = m.py().import("numpy")?;
    let a = np.call_method1("asarray", (m, "float32"))?;
    let rows: Vec<Vec<f32>> = a
        .call_method0("tolist")?
        .extract()
        .map_err(|_| PyValueError::new_err(format!("matrix must be 3x3; got {}", type_name(m))))?;
    if rows.len() != 3 || rows.iter().any(|r| r.len() != 3) {
        return Err(PyValueError::new_err(
            "matrix must be 3x3 (rows of the map applied to (u, v, 1))",
        ));
    }
    Ok(glam::Mat3::from_cols_array_2d(&[
        [rows[0][0], rows[1][0], rows[2][0]],
        [rows[0][1], rows[1][1], rows[2][1]],
        [rows[0][2], rows[1][2], rows[2][2]],
    ]))
}
