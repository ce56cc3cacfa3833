//! .npy files for the command line: textures (W, C), (H, W, C), (D, H, W, C), queries (N, k),
//! results (N, C).

use crate::Error;
use npyz::WriterBuilder;
use std::path::Path;
use texsample::{Format, Texture2d};

fn open(path: &Path) -> Result<npyz::NpyFile<std::io::BufReader<std::fs::File>>, Error> {
    let f = std::fs::File::open(path)
        .map_err(|e| texsample::Error::io(format!("cannot open '{}'", path.display()), e))?;
    npyz::NpyFile::new(std::io::BufReader::new(f))
        .map_err(|e| Error::Npy(format!("'{}' is not a .npy file: {e}", path.display())))
}

fn dtype_name(npy: &npyz::NpyFile<impl std::io::Read>) -> String {
    match npy.dtype() {
        npyz::DType::Plain(t) => t.to_string(),
        other => format!("{other:?}"),
    }
}

fn is_dtype(npy: &npyz::NpyFile<impl std::io::Read>, want: &str) -> bool {
    matches!(npy.dtype(), npyz::DType::Plain(t) if t.to_string().trim_start_matches(['<', '|', '=']) == want)
}

fn read_err(path: &Path, e: std::io::Error) -> Error {
    Error::Npy(format!("cannot read the data of '{}': {e}", path.display()))
}

/// A texel grid read from a .npy: sides (slowest axis first, as numpy orders them), channels,
/// and the values as float32 or uint8.
struct Grid {
    sides: Vec<u32>,
    channels: usize,
    data: GridData,
}

enum GridData {
    F32(Vec<f32>),
    U8(Vec<u8>),
}

/// Reads an array of `axes` texel axes plus a channel axis (C in {1, 4}): 2D (H, W, C) (or
/// (H, W), C = 1), 1D (W, C), 3D (D, H, W, C); float32 or uint8, C-ordered. The channel axis
/// is required for 1D and 3D, so that a (W, C) array is never taken for an (H, W) one, nor a
/// (H, W, C) for a (D, H, W). `shape_name` names the shape in messages.
fn read_grid(path: &Path, axes: usize, shape_name: &str) -> Result<Grid, Error> {
    let npy = open(path)?;
    let shape = npy.shape().to_vec();
    let c = match shape.len() {
        2 if axes == 2 => 1,
        n if n == axes + 1 => shape[axes] as usize,
        _ => {
            return Err(Error::Npy(format!(
                "texture '{}' has shape {shape:?}: give a {shape_name} array with C = 1 or 4",
                path.display()
            )))
        }
    };
    if c != 1 && c != 4 {
        return Err(Error::Npy(format!(
            "texture '{}' has {c} channels (shape {shape:?}): give C = 1 or 4",
            path.display()
        )));
    }
    if npy.order() != npyz::Order::C {
        return Err(Error::Npy(format!(
            "texture '{}' is in Fortran order: save it C-contiguous (np.ascontiguousarray)",
            path.display()
        )));
    }
    let sides = shape[..axes]
        .iter()
        .map(|&n| u32::try_from(n).unwrap_or(u32::MAX))
        .collect();
    let data = if is_dtype(&npy, "f4") {
        GridData::F32(npy.into_vec().map_err(|e| read_err(path, e))?)
    } else if is_dtype(&npy, "u1") {
        GridData::U8(npy.into_vec().map_err(|e| read_err(path, e))?)
    } else {
        return Err(Error::Npy(format!(
            "texture '{}' has dtype {}: give float32 or uint8",
            path.display(),
            dtype_name(&npy)
        )));
    };
    Ok(Grid {
        sides,
        channels: c,
        data,
    })
}

/// How values become texels, for any dimension: float32 C=4 gives rgba32float, C=1
/// r32float; uint8 C=4 gives rgba8unorm, C=1 r8unorm (both value * (1/255) in the kernel).
/// Returns the format and the stored bytes.
fn grid_texels(g: Grid) -> (Format, Vec<u8>) {
    match (g.data, g.channels) {
        (GridData::F32(v), 4) => (Format::Rgba32Float, bytemuck::cast_slice(&v).to_vec()),
        (GridData::F32(v), _) => (Format::R32Float, bytemuck::cast_slice(&v).to_vec()),
        (GridData::U8(v), 4) => (Format::Rgba8Unorm, v),
        (GridData::U8(v), _) => (Format::R8Unorm, v),
    }
}

/// Reads a texture from an (H, W, C) array of float32 or uint8, C in {1, 4} (an (H, W) array
/// counts as C = 1). float32 C=4 gives rgba32float, C=1 r32float; uint8 C=4 gives rgba8unorm,
/// C=1 r8unorm.
pub fn read_texture(path: &Path) -> Result<Texture2d, Error> {
    let g = read_grid(path, 2, "(H, W, C)")?;
    let (h, w) = (g.sides[0], g.sides[1]);
    let (format, bytes) = grid_texels(g);
    Ok(Texture2d::from_bytes(w, h, format, &bytes)?)
}

/// Reads a 1D texture from a (W, C) array, as [`read_texture`] does.
pub fn read_texture_1d(path: &Path) -> Result<texsample::Texture1d, Error> {
    let g = read_grid(path, 1, "(W, C)")?;
    let w = g.sides[0];
    let (format, bytes) = grid_texels(g);
    Ok(texsample::Texture1d::from_bytes(w, format, &bytes)?)
}

/// Reads a 3D texture from a (D, H, W, C) array (slice z = 0 first), as [`read_texture`]
/// does.
pub fn read_texture_3d(path: &Path) -> Result<texsample::Texture3d, Error> {
    let g = read_grid(path, 3, "(D, H, W, C)")?;
    let (d, h, w) = (g.sides[0], g.sides[1], g.sides[2]);
    let (format, bytes) = grid_texels(g);
    Ok(texsample::Texture3d::from_bytes(w, h, d, format, &bytes)?)
}

/// Writes an (N, C) float32 array, atomically: to a temporary file beside `path`, then renamed,
/// so a failure leaves no partial file.
pub fn write_f32(path: &Path, data: &[f32], cols: usize) -> Result<(), Error> {
    let rows = data.len() / cols.max(1);
    write_f32_shaped(path, data, &[rows as u64, cols as u64])
}

/// Writes a float32 array of `shape` (C order), atomically as [`write_f32`].
pub fn write_f32_shaped(path: &Path, data: &[f32], shape: &[u64]) -> Result<(), Error> {
    let tmp = path.with_extension(format!("npy.tmp{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let f = std::fs::File::create(&tmp)?;
        let mut w = npyz::WriteOptions::new()
            .default_dtype()
            .shape(shape)
            .writer(std::io::BufWriter::new(f))
            .begin_nd()?;
        w.extend(data.iter().copied())?;
        w.finish()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        texsample::Error::io(format!("cannot write '{}'", path.display()), e).into()
    })
}

/// Reads a C-ordered float32 array whose shape passes `shape_ok`; `expected` names the shape in
/// the error message.
pub fn read_f32(
    path: &Path,
    what: &str,
    shape_ok: impl Fn(&[u64]) -> bool,
    expected: &str,
) -> Result<(Vec<u64>, Vec<f32>), Error> {
    let npy = open(path)?;
    let shape = npy.shape().to_vec();
    if !shape_ok(&shape) {
        return Err(Error::Npy(format!(
            "{what} '{}' have shape {shape:?}: give {expected}",
            path.display()
        )));
    }
    if !is_dtype(&npy, "f4") {
        return Err(Error::Npy(format!(
            "{what} '{}' have dtype {}: give float32 (np.float32)",
            path.display(),
            dtype_name(&npy)
        )));
    }
    if npy.order() != npyz::Order::C {
        return Err(Error::Npy(format!(
            "{what} '{}' are in Fortran order: save them C-contiguous",
            path.display()
        )));
    }
    let v: Vec<f32> = npy.into_vec().map_err(|e| read_err(path, e))?;
    Ok((shape, v))
}
