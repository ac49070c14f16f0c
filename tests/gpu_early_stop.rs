//! GPU early stop (issue 9): a batch dispatches no more step slices once none of its cases is
//! still running (touchdown, MODEL.md §8), and the results are bitwise those of a batch that
//! runs every slice. Runs on lavapipe (or a real GPU); with `CI` set a missing adapter fails
//! the test, without it the test says so and skips.

mod common;

use rotorsweep::case::{Case, CaseParams, MaterialKind, Scenario};
use rotorsweep::cpu;
use rotorsweep::gpu::ensemble::{self, STEP_SLICES_PER_CHECK};
use rotorsweep::gpu::{GpuContext, Precision};
use rotorsweep::metrics::{Outcome, RawMetrics, Status, finish};
use rotorsweep::sweep::check;

/// A step case of 0.2 s (20,000 steps at the default dt 1e-5, force step at 0.01 s).
fn step_case(material: MaterialKind, p: f64, d: f64) -> Case {
    let mut c = CaseParams::new(Scenario::Step);
    c.material = material;
    c.p_a_per_m = p;
    c.d_as_per_m = d;
    c.t_end_s = Some(0.2);
    c.resolve().expect("a valid case")
}

/// Eight cases with P far below the static stiffness of the bearing: each touches down within
/// a few thousand steps of the 100 N step.
fn touchdowns() -> Vec<Case> {
    let mut v = Vec::new();
    for (k, p) in [200.0, 600.0, 1000.0, 1500.0].into_iter().enumerate() {
        for m in [MaterialKind::Ja, MaterialKind::Linear] {
            v.push(step_case(m, p, 20.0 + 40.0 * k as f64));
        }
    }
    v
}

/// Every field of `m`, bit for bit (`{:?}` of an f64 is its shortest round-trip text).
fn exact(m: &RawMetrics) -> String {
    format!("{m:?}")
}

/// The slices a batch that stops at once after its last case stopped runs: that case's last
/// step (index `steps - 1`) lies in slice `(steps - 1) / k`, and the count is read every
/// [`STEP_SLICES_PER_CHECK`] slices.
fn expected_slices(raw: &[RawMetrics], k: u32, planned: u64) -> u64 {
    let last = raw.iter().map(|r| r.steps).max().unwrap() as u64;
    let slices = (last - 1) / k as u64 + 1;
    slices
        .div_ceil(STEP_SLICES_PER_CHECK as u64)
        .saturating_mul(STEP_SLICES_PER_CHECK as u64)
        .min(planned)
}

fn check_precision(ctx: &GpuContext, p: Precision) {
    let k = ctx.default_k_steps();
    let early_cases = touchdowns();
    // one case that runs to its last step keeps the whole batch going: the full run
    let mut full_cases = early_cases.clone();
    full_cases.push(step_case(MaterialKind::Linear, 12039.0, 111.0));
    let early = ensemble::run(ctx, &early_cases, p, k, None).expect("gpu run");
    let full = ensemble::run(ctx, &full_cases, p, k, None).expect("gpu run");
    let planned = 20_000u64.div_ceil(k as u64);
    let (e, f) = (early.sizing, full.sizing);
    println!(
        "{}: k {k}; all-touchdown batch {} of {} slices, with a running case {} of {} slices",
        p.name(),
        e.slices_run,
        e.slices_planned,
        f.slices_run,
        f.slices_planned
    );
    assert_eq!(e.slices_planned, planned);
    assert_eq!(f.slices_planned, planned);
    assert_eq!(f.slices_run, planned, "a running case: every slice runs");
    assert_eq!(
        full.raw[8].status,
        Status::Running,
        "the keeper ran to its end"
    );
    let expect = expected_slices(&early.raw, k, planned);
    println!(
        "{}: slices expected from the last touchdown step {}: {expect}",
        p.name(),
        early.raw.iter().map(|r| r.steps).max().unwrap()
    );
    assert_eq!(
        e.slices_run, expect,
        "stops at the first count read after the last touchdown"
    );
    assert!(
        e.slices_run < planned,
        "{} slices of {planned}: no early stop",
        e.slices_run
    );
    assert_eq!(early.raw.len(), early_cases.len());
    for (i, c) in early_cases.iter().enumerate() {
        let (a, b) = (&early.raw[i], &full.raw[i]);
        assert_eq!(
            exact(a),
            exact(b),
            "case {i}: early stop changed its result"
        );
        let gpu = finish(c, a);
        let (cpu_m, cpu_raw) = cpu::run_case(c);
        assert_eq!(cpu_m.outcome, Outcome::Touchdown, "case {i} on the CPU");
        assert_eq!(gpu.outcome, Outcome::Touchdown, "case {i} on the GPU");
        for row in check::compare(i as u64, c, &gpu, &cpu_m, p) {
            assert!(
                !row.fails,
                "case {i} {}: gpu {} cpu {} rel {:e}",
                row.metric, row.gpu, row.cpu, row.rel
            );
        }
        println!(
            "{} case {i} ({:?}, P {}): touchdown at step {} (CPU {}), bitwise equal to the full run",
            p.name(),
            c.material_kind,
            c.ctrl.p_a_per_m,
            a.steps,
            cpu_raw.steps
        );
        if p == Precision::F64 {
            assert_eq!(a.steps, cpu_raw.steps, "case {i}: touchdown step (f64)");
        }
    }
}

/// f32: an all-touchdown batch stops at the first count read after its last case touched
/// down; its results are bitwise those of the same cases in a batch that runs every slice,
/// and they pass the `--check` bar against the f64 CPU reference.
#[test]
fn gpu_f32_batch_stops_when_every_case_has_stopped() {
    let Some(ctx) = common::gpu_context(false) else {
        return;
    };
    check_precision(&ctx, Precision::F32);
}

/// The same in f64 (the touchdown step equal to the CPU's). Under CI an adapter without
/// SHADER_F64 fails the test (lavapipe has it).
#[test]
fn gpu_f64_batch_stops_when_every_case_has_stopped() {
    let Some(ctx) = common::gpu_context(true) else {
        return;
    };
    check_precision(&ctx, Precision::F64);
}

const ZIP_SWEEP: &str = r#"
name = "early"
scenario = "step"
combine = "zip"
linear = false

[base]
material = "ja"
t_end_s = 0.1

[[axis]]
param = "p_a_per_m"
values = [800.0, 1200.0, 12039.0]

[[axis]]
param = "d_as_per_m"
values = [40.0, 80.0, 111.0]
"#;

fn timing(dir: &std::path::Path) -> (u64, u64) {
    let s: serde_json::Value =
        serde_json::from_str(&common::read(dir.join("summary.json"))).unwrap();
    let t = &s["timing"];
    (
        t["gpu_slices_run"].as_u64().expect("gpu_slices_run"),
        t["gpu_slices_planned"]
            .as_u64()
            .expect("gpu_slices_planned"),
    )
}

/// `summary.json` records the slices run and planned: a GPU sweep of two touchdowns runs fewer
/// slices than planned, the same two cases with a third that runs to its end run them all, and
/// the two touchdown rows of `cases.csv` are byte-identical in both.
#[test]
fn gpu_sweep_records_slices_and_rows_do_not_change() {
    let Some(_ctx) = common::gpu_context(false) else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let two = ZIP_SWEEP
        .replace(", 12039.0]", "]")
        .replace(", 111.0]", "]");
    std::fs::write(d.join("two.toml"), two).unwrap();
    std::fs::write(d.join("three.toml"), ZIP_SWEEP).unwrap();
    for name in ["two", "three"] {
        let toml = format!("{name}.toml");
        let args = ["sweep", &toml, "--backend", "gpu", "--out", name, "--quiet"];
        common::ok(&common::rotorsweep_in(&args, d), name);
    }
    let (two, three) = (timing(&d.join("two")), timing(&d.join("three")));
    println!("slices run/planned: two touchdowns {two:?}, with a stable case {three:?}");
    assert!(two.0 < two.1, "two touchdowns: {two:?}, no early stop");
    assert_eq!(three.0, three.1, "a case runs to the end: every slice");
    assert_eq!(two.1, three.1, "same n_steps, same plan");
    let rows = |n: &str| -> Vec<String> {
        common::read(d.join(n).join("cases.csv"))
            .lines()
            .map(String::from)
            .collect()
    };
    let (a, b) = (rows("two"), rows("three"));
    assert_eq!(a.len(), 3, "header and two rows");
    assert_eq!(b.len(), 4, "header and three rows");
    assert!(a[1].contains(",touchdown,") && a[2].contains(",touchdown,"));
    assert_eq!(
        a[..],
        b[..3],
        "the touchdown rows (and header) are byte-identical"
    );
    println!("rows 0-1 byte-identical:\n{}\n{}", a[1], a[2]);
}
