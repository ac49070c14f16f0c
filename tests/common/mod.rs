//! Helpers shared by the integration tests (each test file that needs them says `mod common;`).

use rotorsweep::gpu::GpuContext;

/// The GPU adapter for a test (lavapipe in CI, or a real GPU). With `CI` set a missing adapter
/// fails the test; without it the test says so and skips (`None`).
pub fn gpu_context(need_f64: bool) -> Option<GpuContext> {
    match GpuContext::new(None, need_f64) {
        Ok(c) => {
            println!(
                "adapter: {} ({}, {}), f64 {}",
                c.summary.name, c.summary.backend, c.summary.device_type, c.summary.f64
            );
            Some(c)
        }
        Err(e) if std::env::var_os("CI").is_some() => panic!("CI is set and no GPU adapter: {e}"),
        Err(e) => {
            eprintln!("SKIPPED (no GPU adapter, CI unset): {e}");
            None
        }
    }
}
