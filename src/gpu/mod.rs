//! The wgpu backend. One kernel, one file: `NAME.rs` is the host code of `kernels/NAME.wgsl`
//! (its GPU texture type and upload, its one-shot core and its `record_*` form), on four shared
//! pieces that no kernel file repeats:
//!
//! | file | what |
//! | --- | --- |
//! | `device.rs` | adapter choice, limits, the error sink, [`Gpu`] itself |
//! | `pipelines.rs` | the one pipeline cache, keyed by [`crate::kernels::KernelKey`] |
//! | `transfer.rs` | textures (2D, 3D, layered cube) and buffers, mapped reads, buffer checks |
//! | `dispatch.rs` | the chunked dispatch (`record_bulk`, with [`Pass`] for timestamps) and the double-buffered one-shot path (`bulk`) |
//!
//! The `record_*` calls take buffers the caller made with this context's [`Gpu::device`]; their
//! sizes and usages are checked (typed errors), but not their device: a `wgpu::Buffer` does not
//! say which device made it, and wgpu panics on a buffer of another context.
//!
//! ## Adding a kernel
//!
//! 1. `kernels/NAME.wgsl`: the kernel, after `common.wgsl` (bindings 0 uniforms, 1 texture,
//!    2 input, 3 results).
//! 2. `src/kernels/NAME.rs`: its description (WGSL source, `Key` with its
//!    [`crate::kernels::Kernel`] impl: name, module, format, override constants; `Uniforms` as
//!    Pod, query and result strides, a constructor from texture and sampler), and its one line
//!    `Name(NAME),` in the `kernel_list!` of `src/kernels/mod.rs`: the `KernelKey` variant,
//!    its `From`, name, source and constants and its modules in `all_sources` (validated by
//!    naga in `tests/all/kernels_validate.rs`) follow from that line.
//! 3. `src/cpu/NAME.rs`: the CPU twin, same steps in the same order, its lanes included.
//! 4. `src/gpu/NAME.rs`: this host code: `self.pipeline(desc.key)`, a uniform buffer,
//!    `record_bulk` for the `record_*` form, `bulk` for the one-shot core.
//! 5. Its checks in `src/backend/check.rs`, its methods in a family trait of `src/backend/`
//!    (or a new family), implemented by `Cpu`, `Gpu` and `AnyBackend`.
//! 6. `tests/NAME.rs`: GPU = CPU, CPU against the f64 reference (`src/reference.rs`), known
//!    answers, extremes; the uniform layout in `tests/all/kernels_validate.rs`.

mod backward_common;
mod barycentric;
mod cube_face;
mod cube_prefilter;
mod cube_sample;
mod cube_sample_backward;
mod device;
mod dispatch;
mod mipmap2d;
mod mipmap3d;
mod pipelines;
mod probe_common;
mod procedural;
mod sample1d;
mod sample2d;
mod sample2d_backward;
mod sample2d_mip;
mod sample2d_mip_backward;
mod sample3d;
mod sample3d_backward;
mod sphere_map;
mod texture;
mod transfer;

pub use device::{AdapterReport, Gpu, GpuOptions};
pub use dispatch::Pass;
pub use texture::{
    GpuMipTexture2d, GpuTexture, GpuTexture1d, GpuTexture2d, GpuTexture3d, GpuTextureCube,
};

impl crate::Backend for Gpu {
    fn describe(&self) -> String {
        format!("gpu: {}", self.adapter())
    }
}
