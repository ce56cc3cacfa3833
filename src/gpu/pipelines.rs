//! The one pipeline cache: every compute pipeline of every kernel, keyed by its description
//! ([`KernelKey`]: kernel, format, override constants), compiled on first use. Pipelines of one
//! kernel and format share one shader module.

use super::Gpu;
use crate::kernels::{KernelKey, ENTRY_POINT};
use crate::{Error, Format};
use std::collections::HashMap;
use std::sync::Mutex;

/// Compiled modules and pipelines.
#[derive(Default)]
pub(crate) struct Pipelines {
    modules: Mutex<HashMap<(&'static str, Option<Format>), wgpu::ShaderModule>>,
    pipelines: Mutex<HashMap<KernelKey, wgpu::ComputePipeline>>,
}

impl Gpu {
    /// The pipeline compiled for exactly `key`.
    pub(crate) fn pipeline(
        &self,
        key: impl Into<KernelKey>,
    ) -> Result<wgpu::ComputePipeline, Error> {
        let key = key.into();
        if let Some(p) = self.pipelines.pipelines.lock().unwrap().get(&key) {
            return Ok(p.clone());
        }
        let module = self.module(&key)?;
        let constants = key.constants();
        let p = self.scoped("compiling a kernel", || {
            self.device
                .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                    label: Some(key.name()),
                    layout: None,
                    module: &module,
                    entry_point: Some(ENTRY_POINT),
                    compilation_options: wgpu::PipelineCompilationOptions {
                        constants: &constants,
                        zero_initialize_workgroup_memory: false,
                    },
                    cache: None,
                })
        })?;
        self.pipelines
            .pipelines
            .lock()
            .unwrap()
            .insert(key, p.clone());
        Ok(p)
    }

    /// The pipelines compiled so far, by kernel name and override constants (for tests: a
    /// plan applied on a fresh context compiles only the one it uses).
    #[doc(hidden)]
    pub fn compiled_pipelines(&self) -> Vec<String> {
        let mut v: Vec<String> = self
            .pipelines
            .pipelines
            .lock()
            .unwrap()
            .keys()
            .map(|k| format!("{} {:?} {:?}", k.name(), k.format(), k.constants()))
            .collect();
        v.sort();
        v
    }

    fn module(&self, key: &KernelKey) -> Result<wgpu::ShaderModule, Error> {
        let id = (key.name(), key.format());
        if let Some(m) = self.pipelines.modules.lock().unwrap().get(&id) {
            return Ok(m.clone());
        }
        let source = key.source();
        let m = self.scoped("compiling a kernel", || {
            self.device
                .create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some(key.name()),
                    source: wgpu::ShaderSource::Wgsl(source.into()),
                })
        })?;
        self.pipelines.modules.lock().unwrap().insert(id, m.clone());
        Ok(m)
    }
}
