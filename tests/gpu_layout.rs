//! Without a GPU: every shader parses and validates with naga, and each host Pod struct has the
//! size and member offsets of its WGSL twin (naga's layouter), for both precisions.

use rotorsweep::gpu::ensemble;
use rotorsweep::gpu::layout::{GpuDispatch, f32_layout, f64_layout};
use rotorsweep::gpu::limits;
use rotorsweep::gpu::shader::{self, Precision, validate};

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

/// A naga type as the Rust spelling of its host twin (`f32`, `u32`, `[f64; 4]`).
fn rust_spelling(module: &naga::Module, ty: naga::Handle<naga::Type>) -> String {
    match &module.types[ty].inner {
        naga::TypeInner::Scalar(s) => {
            let k = match s.kind {
                naga::ScalarKind::Float => "f",
                naga::ScalarKind::Uint => "u",
                naga::ScalarKind::Sint => "i",
                other => panic!("unexpected scalar kind {other:?}"),
            };
            format!("{k}{}", 8 * s.width)
        }
        naga::TypeInner::Array {
            base,
            size: naga::ArraySize::Constant(n),
            ..
        } => format!("[{}; {n}]", rust_spelling(module, *base)),
        other => panic!("unexpected member type {other:?}"),
    }
}

fn wgsl_member_types(module: &naga::Module, name: &str) -> Vec<(String, String)> {
    for (_, ty) in module.types.iter() {
        if ty.name.as_deref() == Some(name)
            && let naga::TypeInner::Struct { members, .. } = &ty.inner
        {
            return members
                .iter()
                .map(|m| {
                    (
                        m.name.clone().unwrap_or_default(),
                        rust_spelling(module, m.ty),
                    )
                })
                .collect();
        }
    }
    panic!("struct {name} not in the shader");
}

/// Host structs match the WGSL structs in every member's type (f32/f64/u32/i32, array lengths).
#[test]
fn pod_struct_member_types_match_wgsl() {
    for p in [Precision::F32, Precision::F64] {
        let m = validate(p).unwrap();
        let rust: [(&str, Vec<(&str, &str)>); 3] = match p {
            Precision::F32 => [
                ("GpuCase", f32_layout::GpuCase::member_types()),
                ("GpuState", f32_layout::GpuState::member_types()),
                ("GpuDispatch", GpuDispatch::member_types()),
            ],
            Precision::F64 => [
                ("GpuCase", f64_layout::GpuCase::member_types()),
                ("GpuState", f64_layout::GpuState::member_types()),
                ("GpuDispatch", GpuDispatch::member_types()),
            ],
        };
        for (name, r) in rust {
            let w = wgsl_member_types(&m, name);
            println!("{} {name}: {} member types compared", p.name(), w.len());
            assert_eq!(w.len(), r.len(), "{name} member count ({})", p.name());
            for (w, r) in w.iter().zip(&r) {
                assert_eq!(
                    (w.0.as_str(), w.1.as_str()),
                    *r,
                    "{name} member type ({}): WGSL vs Rust",
                    p.name()
                );
            }
        }
    }
}

/// The storage buffers' element strides in the shader (naga) are the ones the host sizes and
/// indexes them with (`ensemble::buffer_strides`).
#[test]
fn buffer_strides_match_wgsl() {
    for p in [Precision::F32, Precision::F64] {
        let m = validate(p).unwrap();
        for (name, host) in ensemble::buffer_strides(p) {
            let var = m
                .global_variables
                .iter()
                .find(|(_, v)| v.name.as_deref() == Some(name))
                .map(|(_, v)| v)
                .unwrap_or_else(|| panic!("no buffer {name} in the shader"));
            let naga::TypeInner::Array { stride, .. } = m.types[var.ty].inner else {
                panic!("buffer {name} is not an array");
            };
            println!("{} {name}: WGSL stride {stride} B, host {host} B", p.name());
            assert_eq!(stride as u64, host, "{name} stride ({})", p.name());
        }
    }
}

/// The integer constants shared with the host are emitted into the kernel header from the
/// Rust values, and the kernel source defines none of them itself.
#[test]
fn shared_constants_come_from_rust() {
    for p in [Precision::F32, Precision::F64] {
        let header = shader::header(p);
        let body = shader::source(p)[header.len()..].to_string();
        for (name, v) in shader::shared_u32() {
            let line = format!("const {name}: u32 = {v}u;");
            println!("{}: {line}", p.name());
            assert!(header.contains(&line), "header lacks {line}");
            assert!(
                !body.contains(&format!("const {name}")),
                "shaders/ define {name} themselves"
            );
        }
        // the workgroup size is one pipeline-overridable constant (set per adapter), with the
        // host's default, and both entry points take it
        let line = format!(
            "override {}: u32 = {}u;",
            shader::WORKGROUP_SIZE_OVERRIDE,
            limits::WORKGROUP_SIZE
        );
        assert!(header.contains(&line), "header lacks {line}");
        let m = validate(p).unwrap();
        let (handle, o) = m
            .overrides
            .iter()
            .find(|(_, o)| o.name.as_deref() == Some(shader::WORKGROUP_SIZE_OVERRIDE))
            .expect("override WORKGROUP_SIZE");
        let init = o.init.expect("a default");
        assert!(matches!(
            m.global_expressions[init],
            naga::Expression::Literal(naga::Literal::U32(v)) if v == limits::WORKGROUP_SIZE
        ));
        for ep in &m.entry_points {
            let x = ep.workgroup_size_overrides.and_then(|w| w[0]);
            let Some(x) = x else {
                panic!("{}: @workgroup_size is not the override", ep.name)
            };
            assert!(
                matches!(m.global_expressions[x], naga::Expression::Override(h) if h == handle),
                "{}: @workgroup_size is not {}",
                ep.name,
                shader::WORKGROUP_SIZE_OVERRIDE
            );
            println!(
                "{} {}: @workgroup_size({}), default {}",
                p.name(),
                ep.name,
                shader::WORKGROUP_SIZE_OVERRIDE,
                limits::WORKGROUP_SIZE
            );
        }
    }
    assert!(rotorsweep::metrics::Status::from_code(7).is_err());
    for s in rotorsweep::metrics::Status::ALL {
        assert_eq!(rotorsweep::metrics::Status::from_code(s.code()).unwrap(), s);
    }
}
