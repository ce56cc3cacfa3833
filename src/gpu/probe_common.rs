//! The host code of `kernels/probe_common.wgsl` (tests of `common.wgsl` only).

use super::Gpu;
use crate::kernels::probe_common::{ProbeInput, PROBE_OUTPUTS};
use crate::kernels::{KernelKey, WORKGROUP_SIZE};
use crate::Error;
use wgpu::util::DeviceExt;

impl Gpu {
    /// Runs the common-math probe: [`PROBE_OUTPUTS`] u32 per input.
    #[doc(hidden)]
    pub fn run_probe(&self, inputs: &[ProbeInput]) -> Result<Vec<u32>, Error> {
        let pipeline = self.pipeline(KernelKey::ProbeCommon(crate::kernels::probe_common::Key))?;
        use wgpu::BufferUsages as U;
        let input = self
            .device
            .create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("probe in"),
                contents: bytemuck::cast_slice(inputs),
                usage: U::STORAGE,
            });
        let size = (inputs.len() * PROBE_OUTPUTS * 4) as u64;
        let output = self.buffer("probe out", size, U::STORAGE | U::COPY_SRC);
        let readback = self.buffer("probe readback", size, U::MAP_READ | U::COPY_DST);
        let bg = self.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: None,
            layout: &pipeline.get_bind_group_layout(0),
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: input.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: output.as_entire_binding(),
                },
            ],
        });
        let mut enc = self.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bg, &[]);
            pass.dispatch_workgroups((inputs.len() as u32).div_ceil(WORKGROUP_SIZE), 1, 1);
        }
        enc.copy_buffer_to_buffer(&output, 0, &readback, 0, size);
        self.queue.submit([enc.finish()]);
        self.read_buffer(&readback)
    }
}
