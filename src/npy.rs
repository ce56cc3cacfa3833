//! .npy files for the command line: textures (H, W, C), queries (N, 2), results (N, C).

use crate::{Error, Texture2d};
use glam::Vec2;
use npyz::WriterBuilder;
use std::path::Path;

fn open(path: &Path) -> Result<npyz::NpyFile<std::io::BufReader<std::fs::File>>, Error> {
    let f = std::fs::File::open(path)
        .map_err(|e| Error::Io(format!("cannot open '{}': {e}", path.display())))?;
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

/// Reads a texture from an (H, W, C) array of float32 or uint8, C in {1, 4} (an (H, W) array
/// counts as C = 1). float32 C=4 gives rgba32float, C=1 r32float; uint8 C=4 gives rgba8unorm,
/// C=1 r32float with value / 255.
pub fn read_texture(path: &Path) -> Result<Texture2d, Error> {
    let npy = open(path)?;
    let shape = npy.shape().to_vec();
    let (h, w, c) = match shape[..] {
        [h, w] => (h, w, 1),
        [h, w, c] => (h, w, c),
        _ => {
            return Err(Error::Npy(format!(
                "texture '{}' has shape {shape:?}: give an (H, W, C) array with C = 1 or 4",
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
    let (w32, h32) = (
        u32::try_from(w).unwrap_or(u32::MAX),
        u32::try_from(h).unwrap_or(u32::MAX),
    );
    if is_dtype(&npy, "f4") {
        let v: Vec<f32> = npy.into_vec().map_err(|e| read_err(path, e))?;
        if c == 4 {
            Texture2d::from_rgba32f_flat(w32, h32, &v)
        } else {
            Texture2d::from_r32f(w32, h32, &v)
        }
    } else if is_dtype(&npy, "u1") {
        let v: Vec<u8> = npy.into_vec().map_err(|e| read_err(path, e))?;
        if c == 4 {
            Texture2d::from_rgba8(w32, h32, &v)
        } else {
            let f: Vec<f32> = v.iter().map(|&b| b as f32 / 255.0).collect();
            Texture2d::from_r32f(w32, h32, &f)
        }
    } else {
        Err(Error::Npy(format!(
            "texture '{}' has dtype {}: give float32 or uint8",
            path.display(),
            dtype_name(&npy)
        )))
    }
}

/// Reads (N, 2) float32 query points.
pub fn read_queries_2d(path: &Path) -> Result<Vec<Vec2>, Error> {
    let npy = open(path)?;
    let shape = npy.shape().to_vec();
    if shape.len() != 2 || shape[1] != 2 {
        return Err(Error::Npy(format!(
            "queries '{}' have shape {shape:?}: give an (N, 2) float32 array of (u, v)",
            path.display()
        )));
    }
    if !is_dtype(&npy, "f4") {
        return Err(Error::Npy(format!(
            "queries '{}' have dtype {}: give float32 (np.float32)",
            path.display(),
            dtype_name(&npy)
        )));
    }
    if npy.order() != npyz::Order::C {
        return Err(Error::Npy(format!(
            "queries '{}' are in Fortran order: save them C-contiguous",
            path.display()
        )));
    }
    let v: Vec<f32> = npy.into_vec().map_err(|e| read_err(path, e))?;
    Ok(v.chunks_exact(2).map(|p| Vec2::new(p[0], p[1])).collect())
}

/// Writes an (N, C) float32 array, atomically: to a temporary file beside `path`, then renamed,
/// so a failure leaves no partial file.
pub fn write_f32(path: &Path, data: &[f32], cols: usize) -> Result<(), Error> {
    let rows = data.len() / cols.max(1);
    let tmp = path.with_extension(format!("npy.tmp{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let f = std::fs::File::create(&tmp)?;
        let mut w = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&[rows as u64, cols as u64])
            .writer(std::io::BufWriter::new(f))
            .begin_nd()?;
        w.extend(data.iter().copied())?;
        w.finish()?;
        std::fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::Io(format!("cannot write '{}': {e}", path.display()))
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
