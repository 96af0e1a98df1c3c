//! The GPU handles: instance, adapter, device and queue.

use super::RenderError;

/// Instance, adapter, device and queue: what every GPU call needs.
pub struct Gpu {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter (hardware or software).
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// Opens any adapter without a window, software ones included (lavapipe, llvmpipe); honours
    /// `WGPU_BACKEND` (e.g. `gl`, `vulkan`). The error names the Debian package to install.
    pub fn headless() -> Result<Gpu, RenderError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = match pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        })) {
            Ok(a) => a,
            Err(first) => {
                // Fall back to whatever the instance enumerates (software adapters included).
                let mut all = pollster::block_on(instance.enumerate_adapters(backends));
                if all.is_empty() {
                    return Err(RenderError::NoAdapter { detail: format!("backends {backends:?}: {first}") });
                }
                all.remove(0)
            }
        };
        let summary = summary_of(&adapter);
        let limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("nhsim device"),
            required_features: wgpu::Features::empty(),
            required_limits: limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|e| RenderError::Device { adapter: summary, message: e.to_string() })?;
        Ok(Gpu { instance, adapter, device, queue })
    }

    /// [`Gpu::headless`] for a test: without an adapter the test fails with one line, the
    /// [`RenderError`]'s, which names the package to install; no panic message or backtrace
    /// is printed around it, and the test never passes silently.
    pub fn headless_for_tests() -> Gpu {
        match Gpu::headless() {
            Ok(gpu) => gpu,
            Err(e) => {
                let line = e.to_string().replace(['\n', '\r'], " ");
                eprintln!("{line}");
                // Unwinds without the panic hook: the line above is all the test prints.
                std::panic::resume_unwind(Box::new(line))
            }
        }
    }

    /// Wraps handles the caller made itself (the app, for a window surface).
    pub fn from_parts(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> Gpu {
        Gpu { instance, adapter, device, queue }
    }

    /// One line naming the adapter, its type, backend and driver.
    pub fn adapter_summary(&self) -> String {
        summary_of(&self.adapter)
    }
}

/// One line naming an adapter, its type, backend and driver.
fn summary_of(adapter: &wgpu::Adapter) -> String {
    let info = adapter.get_info();
    format!("{} ({:?}, {:?}, driver {} {})", info.name, info.device_type, info.backend, info.driver, info.driver_info)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_adapter_message_names_the_package() {
        let e = RenderError::NoAdapter { detail: "test".into() };
        let s = e.to_string();
        assert!(s.contains("mesa-vulkan-drivers"), "{s}");
        assert!(s.contains("WGPU_BACKEND=gl"), "{s}");
    }
}
