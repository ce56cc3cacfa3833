//! The host code of `kernels/barycentric.wgsl`: barycentrics and interpolated uv on the GPU.

use super::dispatch::{Bind, BulkSource, Pass};
use super::transfer::check_storage;
use super::Gpu;
use crate::backend::{check, BaryCall};
use crate::kernels::barycentric::{BaryUniforms, GpuBaryQuery, GpuBaryResult, GpuVertex, Key};
use crate::{BaryQuery, BaryResult, BaryStatus, Error, Interpolation, Viewport};
use wgpu::util::DeviceExt;

/// Queries in the kernel's layout.
impl BulkSource for [BaryQuery] {
    const STRIDE: usize = std::mem::size_of::<GpuBaryQuery>();
    fn count(&self) -> usize {
        self.len()
    }
    fn write(&self, first: usize, dst: &mut [u8]) {
        let n = dst.len() / Self::STRIDE;
        let q = GpuBaryQuery::from_queries(&self[first..first + n]);
        dst.copy_from_slice(bytemuck::cast_slice(&q));
    }
}

/// Bytes of one result, one uv and one vertex in the kernel's layout.
const RESULT: u64 = std::mem::size_of::<GpuBaryResult>() as u64;
const UV: u64 = 8;
const VERTEX: u64 = std::mem::size_of::<GpuVertex>() as u64;

impl Gpu {
    /// Records barycentrics for `count` queries on caller-owned buffers: `vertices` holds
    /// `triangles * 3` [`GpuVertex`], `queries` `count` [`GpuBaryQuery`]; `results` receives
    /// `count` [`GpuBaryResult`] and `uvs` the interpolated uv packed as `vec2<f32>`, the layout
    /// [`Gpu::record_sample_2d`] reads as queries, so a lookup can follow in the same
    /// submission. All four need `STORAGE` usage.
    #[allow(clippy::too_many_arguments)]
    pub fn record_barycentric<'a>(
        &self,
        pass: impl Into<Pass<'a>>,
        vertices: &wgpu::Buffer,
        triangles: u32,
        viewport: Viewport,
        interp: Interpolation,
        queries: &wgpu::Buffer,
        results: &wgpu::Buffer,
        uvs: &wgpu::Buffer,
        count: u64,
    ) -> Result<(), Error> {
        check::viewport_ok(viewport)?;
        let tris = triangles.max(1) as u64;
        let vbytes = self.vertex_bytes(tris)?;
        check_storage(vertices, "vertex", 3 * VERTEX, tris)?;
        check_storage(uvs, "uv", UV, count)?;
        let pipeline = self.pipeline(Key { interp })?;
        let ub = self.bary_uniforms(viewport, triangles);
        let binds = [
            Bind::Uniforms(&ub),
            Bind::Whole(1, vertices, vbytes),
            Bind::PerQuery(4, uvs, UV),
        ];
        let input = (queries, std::mem::size_of::<GpuBaryQuery>() as u64);
        self.record_bulk(
            pass.into(),
            &pipeline,
            &binds,
            input,
            (results, RESULT),
            count,
        )
    }

    /// Bytes of the vertices of `tris` triangles, bound whole: within one binding of this
    /// device, else a typed error.
    fn vertex_bytes(&self, tris: u64) -> Result<u64, Error> {
        let needed = tris * 3 * VERTEX;
        if needed > self.max_binding_bytes {
            return Err(Error::BufferTooLarge {
                buffer: "vertex",
                needed,
                max: self.max_binding_bytes,
            });
        }
        Ok(needed)
    }

    fn bary_uniforms(&self, viewport: Viewport, triangles: u32) -> wgpu::Buffer {
        let u = BaryUniforms {
            viewport: [viewport.width, viewport.height],
            triangles,
            pad: 0,
        };
        self.uniform_buffer(bytemuck::bytes_of(&u))
    }
}

impl crate::Barycentrics for Gpu {
    fn barycentric_core(&self, c: BaryCall<'_>) -> Result<Vec<BaryResult>, Error> {
        let (viewport, interp) = c.desc;
        let (tris, queries) = (c.tex, c.queries);
        if queries.is_empty() {
            return Ok(Vec::new());
        }
        let mut verts = GpuVertex::from_triangles(tris);
        if verts.is_empty() {
            // A binding may not be empty; no query can name a triangle anyway.
            verts.resize(3, GpuVertex::default());
        }
        let vbytes = self.vertex_bytes(verts.len() as u64 / 3)?;
        let vb = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("texsample vertices"),
                contents: bytemuck::cast_slice(&verts),
                usage: wgpu::BufferUsages::STORAGE,
            });
        // The uv the kernel also writes are not read back: one chunk's worth of scratch.
        let chunk = self.bulk_chunk(RESULT).min(queries.len() as u64);
        let uv = self.buffer(
            "texsample uv scratch",
            chunk * UV,
            wgpu::BufferUsages::STORAGE,
        );
        let pipeline = self.pipeline(Key { interp })?;
        let ub = self.bary_uniforms(viewport, tris.len() as u32);
        let binds = [
            Bind::Uniforms(&ub),
            Bind::Whole(1, &vb, vbytes),
            Bind::Scratch(4, &uv, UV),
        ];
        let mut out = Vec::with_capacity(queries.len());
        self.bulk(
            &pipeline,
            &binds,
            queries,
            RESULT as usize,
            &mut |_, bytes| {
                let raw: &[GpuBaryResult] = bytemuck::cast_slice(bytes);
                out.extend(raw.iter().map(|r| BaryResult {
                    b: glam::Vec3::from_array(r.b),
                    uv: glam::Vec2::from_array(r.uv),
                    status: BaryStatus::from_code(r.status),
                }));
            },
        )?;
        Ok(out)
    }
}
