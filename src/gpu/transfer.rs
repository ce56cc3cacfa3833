//! The one way texels and results move: textures (2D, 3D, layered cube) created and written in
//! bounded pieces, uniform buffers, caller-buffer checks, and mapped reads.

use super::Gpu;
use crate::error::GpuError;
use crate::{Error, Format};
use std::sync::mpsc;
use wgpu::util::DeviceExt;

/// Bytes of one `write_texture` at most: no single staging copy is huge.
const PIECE: usize = 64 << 20;

impl Gpu {
    /// Creates a texture of `size` (width, height, and depth for D3 or layers for D2: a cube is
    /// six) holding `format` and writes slice (or layer) `z` from `slice(z)` (tightly packed
    /// rows, x fastest), in bands of at most 64 MiB.
    pub(crate) fn create_texture<'a>(
        &self,
        size: [u32; 3],
        dimension: wgpu::TextureDimension,
        format: Format,
        slice: impl Fn(u32) -> &'a [u8],
    ) -> Result<wgpu::Texture, Error> {
        self.create_texture_levels(size, dimension, format, 1, |_, z| slice(z))
    }

    /// [`Gpu::create_texture`] with `levels` mip levels: level k is `max(1, side >> k)` on each
    /// axis (layers stay), written from `slice(k, z)`.
    pub(crate) fn create_texture_levels<'a>(
        &self,
        size: [u32; 3],
        dimension: wgpu::TextureDimension,
        format: Format,
        levels: u32,
        slice: impl Fn(u32, u32) -> &'a [u8],
    ) -> Result<wgpu::Texture, Error> {
        let [w0, h0, d0] = size;
        let texture = self.scoped("creating a texture", || {
            self.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("texsample texture"),
                size: wgpu::Extent3d {
                    width: w0,
                    height: h0,
                    depth_or_array_layers: d0,
                },
                mip_level_count: levels,
                sample_count: 1,
                dimension,
                format: crate::kernels::texture_format(format),
                usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                view_formats: &[],
            })
        })?;
        self.scoped("uploading texels", || {
            for level in 0..levels {
                let side = |s: u32| (s >> level).max(1);
                let (w, h) = (side(w0), side(h0));
                let d = match dimension {
                    wgpu::TextureDimension::D3 => side(d0),
                    _ => d0,
                };
                let row = w as usize * format.texel_bytes();
                let rows_per_band = (PIECE / row).max(1);
                for z in 0..d {
                    let bytes = slice(level, z);
                    let mut y = 0;
                    while y < h as usize {
                        let rows = rows_per_band.min(h as usize - y);
                        self.queue.write_texture(
                            wgpu::TexelCopyTextureInfo {
                                texture: &texture,
                                mip_level: level,
                                origin: wgpu::Origin3d {
                                    x: 0,
                                    y: y as u32,
                                    z,
                                },
                                aspect: wgpu::TextureAspect::All,
                            },
                            &bytes[y * row..(y + rows) * row],
                            wgpu::TexelCopyBufferLayout {
                                offset: 0,
                                bytes_per_row: Some(row as u32),
                                rows_per_image: Some(rows as u32),
                            },
                            wgpu::Extent3d {
                                width: w,
                                height: rows as u32,
                                depth_or_array_layers: 1,
                            },
                        );
                        y += rows;
                    }
                }
            }
        })?;
        self.take_errors()?;
        Ok(texture)
    }

    /// A uniform buffer holding `contents`.
    pub(crate) fn uniform_buffer(&self, contents: &[u8]) -> wgpu::Buffer {
        self.device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("texsample params"),
                contents,
                usage: wgpu::BufferUsages::UNIFORM,
            })
    }

    /// A buffer of `size` bytes.
    pub(crate) fn buffer(&self, label: &str, size: u64, usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    }

    /// Maps a `MAP_READ` buffer and copies it out as u32 words (blocking).
    pub fn read_buffer(&self, buffer: &wgpu::Buffer) -> Result<Vec<u32>, Error> {
        self.read_range_with(buffer, buffer.size(), |b| bytemuck::cast_slice(b).to_vec())
    }

    /// Maps the first `size` bytes of a `MAP_READ` buffer and hands them to `f` (no copy).
    pub(crate) fn read_range_with<R>(
        &self,
        buffer: &wgpu::Buffer,
        size: u64,
        f: impl FnOnce(&[u8]) -> R,
    ) -> Result<R, Error> {
        let slice = buffer.slice(..size);
        let (tx, rx) = mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.wait_mapped(None, rx)?;
        let view = slice
            .get_mapped_range()
            .map_err(|e| Error::Gpu(GpuError::wgpu("mapping results", e)))?;
        let v = f(&view);
        drop(view);
        buffer.unmap();
        self.take_errors()?;
        Ok(v)
    }

    /// Waits for `submission` (or everything) and for the map that `rx` reports.
    pub(crate) fn wait_mapped(
        &self,
        submission: Option<wgpu::SubmissionIndex>,
        rx: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
    ) -> Result<(), Error> {
        self.device
            .poll(wgpu::PollType::Wait {
                submission_index: submission,
                timeout: None,
            })
            .map_err(|e| Error::Gpu(GpuError::wgpu("waiting for the GPU", e)))?;
        rx.recv()
            .map_err(|_| {
                Error::Gpu(GpuError::new(
                    "reading results back: the map callback was dropped",
                ))
            })?
            .map_err(|e| Error::Gpu(GpuError::wgpu("reading results back", e)))
    }
}

/// A caller's buffer for `count` elements of `stride` bytes: large enough and `STORAGE`.
pub(crate) fn check_storage(
    b: &wgpu::Buffer,
    buffer: &'static str,
    stride: u64,
    count: u64,
) -> Result<(), Error> {
    if !b.usage().contains(wgpu::BufferUsages::STORAGE) {
        return Err(Error::BufferUsage {
            buffer,
            missing: "STORAGE",
        });
    }
    let needed = stride * count;
    if b.size() < needed {
        return Err(Error::BufferTooSmall {
            buffer,
            needed,
            got: b.size(),
            count,
        });
    }
    Ok(())
}

/// A byte range of a buffer, as a binding.
pub(crate) fn range(b: &wgpu::Buffer, offset: u64, size: u64) -> wgpu::BindingResource<'_> {
    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
        buffer: b,
        offset,
        size: wgpu::BufferSize::new(size),
    })
}
