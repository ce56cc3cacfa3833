//! Shared by the benchmarks: GPU kernel time of recorded passes.
// Each benchmark compiles this module on its own and uses part of it.
#![allow(dead_code)]

use std::time::Instant;
use texsample::Gpu;

/// Timed runs per row, after a warm-up.
pub const RUNS: usize = 5;

/// GPU kernel time of recorded passes: GPU timestamps around the pass when the adapter has
/// them, else submit-and-wait wall time (the row says which).
pub struct KernelClock<'a> {
    gpu: &'a Gpu,
    set: Option<wgpu::QuerySet>,
    resolve: Option<(wgpu::Buffer, wgpu::Buffer)>,
}

impl<'a> KernelClock<'a> {
    pub fn new(gpu: &'a Gpu) -> Self {
        let dev = gpu.device();
        let on = dev.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let mk = |usage| {
            dev.create_buffer(&wgpu::BufferDescriptor {
                label: None,
                size: 16,
                usage,
                mapped_at_creation: false,
            })
        };
        use wgpu::BufferUsages as U;
        KernelClock {
            gpu,
            set: on.then(|| {
                dev.create_query_set(&wgpu::QuerySetDescriptor {
                    label: None,
                    ty: wgpu::QueryType::Timestamp,
                    count: 2,
                })
            }),
            resolve: on.then(|| {
                (
                    mk(U::QUERY_RESOLVE | U::COPY_SRC),
                    mk(U::MAP_READ | U::COPY_DST),
                )
            }),
        }
    }

    pub fn name(&self) -> &'static str {
        if self.set.is_some() {
            "gpu timestamps"
        } else {
            "submit+wait wall"
        }
    }

    pub fn seconds(
        &self,
        record: &dyn Fn(&mut wgpu::CommandEncoder, Option<wgpu::ComputePassTimestampWrites>),
    ) -> f64 {
        let dev = self.gpu.device();
        let mut enc = dev.create_command_encoder(&Default::default());
        let tw = self
            .set
            .as_ref()
            .map(|qs| wgpu::ComputePassTimestampWrites {
                query_set: qs,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
        record(&mut enc, tw);
        if let (Some(qs), Some((r, rr))) = (&self.set, &self.resolve) {
            enc.resolve_query_set(qs, 0..2, r, 0);
            enc.copy_buffer_to_buffer(r, 0, rr, 0, 16);
        }
        let t = Instant::now();
        self.gpu.queue().submit([enc.finish()]);
        dev.poll(wgpu::PollType::wait_indefinitely()).unwrap();
        let wall = t.elapsed().as_secs_f64();
        match &self.resolve {
            Some((_, rr)) => {
                let w = self.gpu.read_buffer(rr).unwrap();
                let t0 = w[0] as u64 | (w[1] as u64) << 32;
                let t1 = w[2] as u64 | (w[3] as u64) << 32;
                t1.saturating_sub(t0) as f64 * self.gpu.queue().get_timestamp_period() as f64 * 1e-9
            }
            None => wall,
        }
    }

    /// Median (min, max) of 5 after a warm-up, as the benchmarks' CPU rows.
    pub fn median(
        &self,
        record: &dyn Fn(&mut wgpu::CommandEncoder, Option<wgpu::ComputePassTimestampWrites>),
    ) -> (f64, f64, f64) {
        self.seconds(record);
        let mut t: Vec<f64> = (0..RUNS).map(|_| self.seconds(record)).collect();
        t.sort_by(|a, b| a.partial_cmp(b).unwrap());
        (t[RUNS / 2], t[0], t[RUNS - 1])
    }
}
