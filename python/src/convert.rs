//! numpy arrays in and out: zero-copy views where an array is already C-contiguous of the right
//! dtype, one copy where it is not contiguous, a `TypeError` naming the dtype for another one.

use numpy::{Element, PyArray2, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A caller's float32 array, borrowed where it is C-contiguous, else copied once.
pub type Floats<'py> = BorrowedOr<'py, f32>;

impl Floats<'_> {
    pub fn as_f32(&self) -> &[f32] {
        self.slice()
    }
    pub fn as_vec2(&self) -> &[glam::Vec2] {
        bytemuck::cast_slice(self.slice())
    }
    pub fn as_vec3(&self) -> &[glam::Vec3] {
        bytemuck::cast_slice(self.slice())
    }
    pub fn len(&self) -> usize {
        self.slice().len()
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
fn view<'py, T: Element + Copy>(
    obj: &Bound<'py, PyAny>,
) -> Option<(Vec<usize>, BorrowedOr<'py, T>)> {
    let a = obj.extract::<PyReadonlyArrayDyn<'py, T>>().ok()?;
    let shape = a.shape().to_vec();
    Some(if a.is_c_contiguous() {
        (shape, BorrowedOr::View(a))
    } else {
        let v = a.as_array().iter().copied().collect();
        (shape, BorrowedOr::Copy(v))
    })
}

/// An array's elements: a view of the caller's array, or its one copy.
pub enum BorrowedOr<'py, T: Element> {
    View(PyReadonlyArrayDyn<'py, T>),
    Copy(Vec<T>),
}

impl<T: Element> BorrowedOr<'_, T> {
    pub fn slice(&self) -> &[T] {
        match self {
            BorrowedOr::View(a) => a.as_slice().expect("checked C-contiguous"),
            BorrowedOr::Copy(v) => v,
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
    let Some((shape, a)) = view::<f32>(obj) else {
        return Err(PyTypeError::new_err(format!(
            "{name} must be a numpy float32 array of shape (N, {cols}); got {} \
             (convert it with numpy.asarray({name}, dtype=numpy.float32))",
            type_name(obj)
        )));
    };
    let flat_1d = cols == 1 && shape.len() == 1;
    if !flat_1d && (shape.len() != 2 || shape[1] != cols) {
        return Err(PyValueError::new_err(format!(
            "{name} must have shape (N, {cols}) for {what}; got {}",
            shape_str(&shape)
        )));
    }
    Ok(a)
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

/// A texture array's texels: (spatial dims..., C) with C = 1 or 4, or the spatial dims alone
/// (one channel), in one of the three dtypes a texture takes.
pub struct Texels<'py> {
    /// The spatial dims, outermost first: (H, W), (D, H, W) or (W,).
    pub dims: Vec<u32>,
    pub channels: usize,
    pub data: TexelData<'py>,
}

pub enum TexelData<'py> {
    F32(BorrowedOr<'py, f32>),
    U8(BorrowedOr<'py, u8>),
    /// float16 texels widened (exactly) for the rgba16float constructors.
    F16(Vec<glam::Vec4>),
}

/// `img` as a texture of `spatial` dimensions named by `what` ("(H, W)", "(D, H, W)", "(W)").
pub fn texels<'py>(img: &Bound<'py, PyAny>, spatial: usize, what: &str) -> PyResult<Texels<'py>> {
    let dims = |shape: &[usize]| -> PyResult<(Vec<u32>, usize)> {
        let c = if shape.len() == spatial {
            1
        } else if shape.len() == spatial + 1 {
            shape[spatial]
        } else {
            0
        };
        if !(c == 1 || c == 4) {
            return Err(PyValueError::new_err(format!(
                "this texture is an {what} array, or {what} + (C,) with C = 1 or 4; got shape {}",
                shape_str(shape)
            )));
        }
        let d: Result<Vec<u32>, _> = shape[..spatial].iter().map(|&x| u32::try_from(x)).collect();
        let d = d.map_err(|_| PyValueError::new_err("a texture side must fit in 32 bits"))?;
        Ok((d, c))
    };
    if let Some((shape, a)) = view::<f32>(img) {
        let (dims, channels) = dims(&shape)?;
        return Ok(Texels {
            dims,
            channels,
            data: TexelData::F32(a),
        });
    }
    if let Some((shape, a)) = view::<u8>(img) {
        let (dims, channels) = dims(&shape)?;
        return Ok(Texels {
            dims,
            channels,
            data: TexelData::U8(a),
        });
    }
    if let Some((shape, a)) = view::<half::f16>(img) {
        let (dims, channels) = dims(&shape)?;
        if channels != 4 {
            return Err(PyValueError::new_err(
                "float16 textures are rgba16float: pass 4 channels, or float32 for one",
            ));
        }
        let texels = a
            .slice()
            .chunks_exact(4)
            .map(|t| glam::Vec4::new(t[0].into(), t[1].into(), t[2].into(), t[3].into()))
            .collect();
        return Ok(Texels {
            dims,
            channels,
            data: TexelData::F16(texels),
        });
    }
    Err(PyTypeError::new_err(format!(
        "a texture must be a numpy float32, uint8 or float16 array; got {}",
        type_name(img)
    )))
}

/// A 2D texture from an (H, W, C) or (H, W) array (see `Backend.texture2d`; `srgb`: a
/// (H, W, 4) uint8 array as rgba8unorm-srgb).
pub fn texture_2d(img: &Bound<'_, PyAny>, srgb: bool) -> PyResult<texsample::Texture2d> {
    use texsample::Texture2d as T;
    let t = texels(img, 2, "(H, W)")?;
    let (h, w, four) = (t.dims[0], t.dims[1], t.channels == 4);
    if srgb && !(four && matches!(t.data, TexelData::U8(_))) {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "srgb=True takes an (H, W, 4) uint8 array of sRGB-encoded color; give that, or \
             leave srgb out for linear values",
        ));
    }
    match &t.data {
        TexelData::U8(a) if srgb => T::from_srgba8(w, h, a.slice()),
        TexelData::F32(a) if four => T::from_rgba32f_flat(w, h, a.slice()),
        TexelData::F32(a) => T::from_r32f(w, h, a.slice()),
        TexelData::U8(a) if four => T::from_rgba8(w, h, a.slice()),
        TexelData::U8(a) => T::from_r8(w, h, a.slice()),
        TexelData::F16(v) => T::from_rgba16f(w, h, v),
    }
    .map_err(crate::py_err)
}

/// A 3D texture from a (D, H, W, C) or (D, H, W) array.
pub fn texture_3d(img: &Bound<'_, PyAny>) -> PyResult<texsample::Texture3d> {
    use texsample::Texture3d as T;
    let t = texels(img, 3, "(D, H, W)")?;
    let (d, h, w, four) = (t.dims[0], t.dims[1], t.dims[2], t.channels == 4);
    match &t.data {
        TexelData::F32(a) if four => T::from_rgba32f_flat(w, h, d, a.slice()),
        TexelData::F32(a) => T::from_r32f(w, h, d, a.slice()),
        TexelData::U8(a) if four => T::from_rgba8(w, h, d, a.slice()),
        TexelData::U8(a) => T::from_r8(w, h, d, a.slice()),
        TexelData::F16(v) => T::from_rgba16f(w, h, d, v),
    }
    .map_err(crate::py_err)
}

/// A 1D texture from a (W, C) or (W,) array.
pub fn texture_1d(img: &Bound<'_, PyAny>) -> PyResult<texsample::Texture1d> {
    use texsample::Texture1d as T;
    let t = texels(img, 1, "(W,)")?;
    let (w, four) = (t.dims[0], t.channels == 4);
    match &t.data {
        TexelData::F32(a) if four => T::from_rgba32f_flat(w, a.slice()),
        TexelData::F32(a) => T::from_r32f(w, a.slice()),
        TexelData::U8(a) if four => T::from_rgba8(w, a.slice()),
        TexelData::U8(a) => T::from_r8(w, a.slice()),
        TexelData::F16(v) => T::from_rgba16f(w, v),
    }
    .map_err(crate::py_err)
}

/// An n x n matrix (anything numpy.asarray takes), rows first, as column-major floats for
/// glam (applied to column vectors (u, v, 1) or (u, v, w, 1)).
fn matrix_cols(m: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f32>> {
    let np = m.py().import("numpy")?;
    let a = np.call_method1("asarray", (m, "float32"))?;
    let bad = || PyValueError::new_err(format!("matrix must be {n}x{n} (rows of the affine map)"));
    let rows: Vec<Vec<f32>> = a.call_method0("tolist")?.extract().map_err(|_| bad())?;
    if rows.len() != n || rows.iter().any(|r| r.len() != n) {
        return Err(bad());
    }
    Ok((0..n * n).map(|i| rows[i % n][i / n]).collect())
}

/// A 3x3 matrix for 2D lookups.
pub fn matrix3(m: &Bound<'_, PyAny>) -> PyResult<glam::Mat3> {
    Ok(glam::Mat3::from_cols_slice(&matrix_cols(m, 3)?))
}

/// A 4x4 matrix for 3D lookups.
pub fn matrix4(m: &Bound<'_, PyAny>) -> PyResult<glam::Mat4> {
    Ok(glam::Mat4::from_cols_slice(&matrix_cols(m, 4)?))
}
