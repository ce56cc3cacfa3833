//! The host code of `kernels/cube_sample.wgsl`: cube textures on the GPU (six layers of a 2D
//! array texture) and their lookups; and the [`crate::Environments`] family on the GPU (with
//! `cube_face.rs` and `sphere_map.rs`).

use super::dispatch::{vec4s_into, BulkSource, Pass};
use super::{Gpu, GpuTextureCube};
use crate::backend::{check, CubeCall, CubeLodCall, SphereUvCall, TexInfo};
use crate::kernels::cube_sample::{QUERY_STRIDE, RESULT_STRIDE};
use crate::{CubeCoord, CubeFace, Error, Filter, MipChainCube, TextureCube};
use glam::{Vec2, Vec3, Vec4};

impl Gpu {
    /// Records a cube lookup of `count` directions on caller-owned buffers: `dirs` holds
    /// `vec4<f32>` per direction (x, y, z, ignored w) from byte 0, `results` receives a
    /// `vec4<f32>` per direction; both need `STORAGE` usage. Nothing is submitted, so a kernel
    /// that computes the directions (reflections at hit points, say) can run before it in the
    /// same submission. `pass` is the caller's encoder, or a [`Pass`] that also writes GPU
    /// timestamps.
    ///
    /// ```
    /// # fn main() -> Result<(), texsample::Error> {
    /// use glam::Vec4;
    /// use texsample::prelude::*;
    /// use texsample::{Filter, Gpu, Texture2d, TextureCube};
    /// use wgpu::util::DeviceExt;
    /// let Ok(gpu) = Gpu::new() else { return Ok(()) };
    /// // Face i (Vulkan order +X, -X, +Y, -Y, +Z, -Z) holds the value i.
    /// let faces = std::array::from_fn(|i| Texture2d::from_r32f(1, 1, &[i as f32]).unwrap());
    /// let cube = gpu.upload_cube(&TextureCube::from_faces(faces)?)?;
    /// let dev = gpu.device();
    /// use wgpu::BufferUsages as U;
    /// let dirs = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
    ///     label: None,
    ///     contents: bytemuck::cast_slice(&[[0.0f32, -2.0, 0.5, 0.0]]), // mostly -Y
    ///     usage: U::STORAGE,
    /// });
    /// let buffer = |usage| {
    ///     dev.create_buffer(&wgpu::BufferDescriptor { label: None, size: 16, usage, mapped_at_creation: false })
    /// };
    /// let (results, read) = (buffer(U::STORAGE | U::COPY_SRC), buffer(U::MAP_READ | U::COPY_DST));
    /// let mut enc = dev.create_command_encoder(&Default::default());
    /// gpu.record_sample_cube(&mut enc, &cube, Filter::Nearest, false, Vec4::ZERO, &dirs, &results, 1)?;
    /// enc.copy_buffer_to_buffer(&results, 0, &read, 0, 16);
    /// gpu.queue().submit([enc.finish()]);
    /// let rgba = gpu.read_buffer(&read)?.into_iter().map(f32::from_bits).collect::<Vec<_>>();
    /// assert_eq!(rgba, [3.0, 0.0, 0.0, 1.0]); // face -Y; one-channel faces give (r, 0, 0, 1)
    /// # Ok(()) }
    /// ```
    #[allow(clippy::too_many_arguments)]
    pub fn record_sample_cube<'a>(
        &self,
        pass: impl Into<Pass<'a>>,
        cube: &GpuTextureCube,
        filter: Filter,
        seamless: bool,
        none: Vec4,
        dirs: &wgpu::Buffer,
        results: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        let d = check::sample_cube_desc(self.info_of(cube)?, filter, seamless, none)?;
        let io = ((dirs, QUERY_STRIDE), (results, RESULT_STRIDE));
        self.record_described(
            pass.into(),
            d.key,
            bytemuck::bytes_of(&d.uniforms),
            Some(&cube.view),
            io.0,
            io.1,
            count,
        )
    }
}

impl Gpu {
    /// A cube texture of `levels.len()` mip levels (level k the six faces of `levels[k]`).
    pub(super) fn upload_cube_levels(
        &self,
        levels: &[TextureCube],
    ) -> Result<GpuTextureCube, Error> {
        let n = levels[0].size();
        self.check_size_2d(n, n)?;
        let format = levels[0].format();
        let texture = self.create_texture_levels(
            [n, n, 6],
            wgpu::TextureDimension::D2,
            format,
            levels.len() as u32,
            |k, layer| {
                levels[k as usize]
                    .face(CubeFace::ALL[layer as usize])
                    .as_bytes()
            },
        )?;
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let count = levels.len() as u32;
        Ok(GpuTextureCube::new(
            self,
            texture,
            view,
            [n, n, 1],
            count,
            format,
        ))
    }
}

impl Gpu {
    /// The one-shot cube lookup (plain or by lod) described by `desc`, RGBA results into `out`.
    fn cube_bulk<S: BulkSource + ?Sized>(
        &self,
        desc: &crate::kernels::cube_sample::CubeSample,
        tex: &GpuTextureCube,
        queries: &S,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.bulk_described(
            desc.key,
            bytemuck::bytes_of(&desc.uniforms),
            Some(&tex.view),
            queries,
            RESULT_STRIDE as usize,
            &mut vec4s_into(4, out),
        )
    }
}

impl crate::Environments for Gpu {
    type TextureCube = GpuTextureCube;

    /// Uploads a cube texture: six layers of a 2D array texture, in the Vulkan face order.
    fn upload_cube(&self, cube: &TextureCube) -> Result<GpuTextureCube, Error> {
        self.upload_cube_levels(std::slice::from_ref(cube))
    }

    type MipTextureCube = GpuTextureCube;

    /// One cube texture holding every level of every face.
    fn upload_cube_mip(&self, chain: &MipChainCube) -> Result<GpuTextureCube, Error> {
        self.upload_cube_levels(chain.levels())
    }

    fn info_cube_mip(&self, cube: &GpuTextureCube) -> Result<(TexInfo, u32), Error> {
        Ok((self.info_of(cube)?, cube.levels()))
    }

    fn sample_cube_lod_core(
        &self,
        c: CubeLodCall<'_, GpuTextureCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.cube_bulk(&c.desc, c.tex, c.queries, out)
    }

    fn info_cube(&self, cube: &GpuTextureCube) -> Result<TexInfo, Error> {
        self.info_of(cube)
    }

    fn sample_cube_core(
        &self,
        c: CubeCall<'_, GpuTextureCube>,
        out: &mut [Vec4],
    ) -> Result<(), Error> {
        self.cube_bulk(&c.desc, c.tex, c.queries, out)
    }

    fn sphere_uv_core(&self, c: SphereUvCall<'_>) -> Result<Vec<Vec2>, Error> {
        self.sphere_uv_run(c)
    }

    fn cube_coords(&self, dirs: &[Vec3]) -> Result<Vec<CubeCoord>, Error> {
        self.cube_coords_run(dirs)
    }
}
