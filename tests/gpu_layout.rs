//! Without a GPU: every shader parses and validates with naga, and each host Pod struct has the
//! size and member offsets of its WGSL twin (naga's layouter), for both precisions.

use rotorsweep::gpu::layout::{GpuDispatch, f32_layout, f64_layout};
use rotorsweep::gpu::shader::{Precision, validate};

fn wgsl_layout(module: &naga::Module, name: &str) -> (Vec<(String, usize)>, usize) {
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (handle, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, span } = &ty.inner
        {
            let m = members
                .iter()
                .map(|m| (m.name.clone().unwrap_or_default(), m.offset as usize))
                .collect();
            assert_eq!(layouter[handle].size, *span);
            return (m, *span as usize);
        }
    }
    panic!("struct {name} not in the shader");
}

fn check(
    module: &naga::Module,
    name: &str,
    rust: Vec<(&'static str, usize)>,
    rust_size: usize,
    p: Precision,
) {
    let (wgsl, size) = wgsl_layout(module, name);
    println!(
        "{} {name}: WGSL size {size} B, Rust size {rust_size} B, {} members",
        p.name(),
        wgsl.len()
    );
    assert_eq!(size, rust_size, "{name} size ({})", p.name());
    let rust: Vec<(String, usize)> = rust.into_iter().map(|(n, o)| (n.to_string(), o)).collect();
    for (w, r) in wgsl.iter().zip(&rust) {
        assert_eq!(w, r, "{name} member ({}): WGSL vs Rust", p.name());
    }
    assert_eq!(wgsl.len(), rust.len(), "{name} member count");
}

/// STYLE.md §3: every shader validated by naga in `cargo test`.
#[test]
fn kernels_validate_with_naga() {
    for p in [Precision::F32, Precision::F64] {
        let r = validate(p);
        if let Err(e) = &r {
            println!("{e}");
        }
        assert!(r.is_ok(), "{} kernel fails naga validation", p.name());
        println!("{} kernel: naga validation ok", p.name());
    }
}

/// Host structs match the WGSL structs member for member (name, offset) and in size.
#[test]
fn pod_structs_match_wgsl_layout() {
    let m32 = validate(Precision::F32).unwrap();
    let m64 = validate(Precision::F64).unwrap();
    check(
        &m32,
        "GpuCase",
        f32_layout::GpuCase::layout(),
        size_of::<f32_layout::GpuCase>(),
        Precision::F32,
    );
    check(
        &m32,
        "GpuState",
        f32_layout::GpuState::layout(),
        size_of::<f32_layout::GpuState>(),
        Precision::F32,
    );
    check(
        &m64,
        "GpuCase",
        f64_layout::GpuCase::layout(),
        size_of::<f64_layout::GpuCase>(),
        Precision::F64,
    );
    check(
        &m64,
        "GpuState",
        f64_layout::GpuState::layout(),
        size_of::<f64_layout::GpuState>(),
        Precision::F64,
    );
    for m in [&m32, &m64] {
        check(
            m,
            "GpuDispatch",
            GpuDispatch::layout(),
            size_of::<GpuDispatch>(),
            Precision::F32,
        );
    }
}
