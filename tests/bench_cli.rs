//! `rotorsweep bench` (issue 9 item 5): one run prints, side by side, each path's case-steps/s
//! of the integration work actually done and the wall time of the whole bench sweep (linear
//! columns included), on the CPU and, where an adapter exists, the GPU beside the CPU.

mod common;

fn bench(args: &[&str]) -> String {
    let o = common::bin().arg("bench").args(args).output().unwrap();
    common::ok(&o, "bench");
    let s = String::from_utf8_lossy(&o.stdout).to_string();
    println!("{s}");
    s
}

/// The number before `what` on `line`.
fn number_before(line: &str, what: &str) -> f64 {
    let head = &line[..line
        .find(what)
        .unwrap_or_else(|| panic!("{what} in {line}"))];
    head.split_whitespace().last().unwrap().parse().unwrap()
}

/// The lines of one path in a section: (integration line, sweep line).
fn lines_of<'a>(out: &'a str, path: &str) -> (&'a str, &'a str) {
    let (integ, sweep) = out
        .split_once("whole sweep")
        .expect("a whole-sweep section");
    let find = |s: &'a str| {
        s.lines()
            .find(|l| l.trim_start().starts_with(path))
            .unwrap_or_else(|| panic!("no {path} line in {s}"))
    };
    (find(integ), find(sweep))
}

/// case-steps/s equals the case-steps actually run over the wall time; the sweep's wall time
/// is positive and its parts are printed.
fn check(line: (&str, &str)) {
    let (integ, sweep) = line;
    let wall = number_before(integ, "s, ");
    let steps = number_before(integ, "case-steps,");
    let rate = number_before(integ, "case-steps/s");
    println!(
        "{wall} s, {steps} case-steps, {rate:e}/s (expected {:e})",
        steps / wall
    );
    assert!(
        steps > 0.0 && steps <= 4.0 * 20_000.0,
        "4 cases of at most 20,000 steps"
    );
    // wall is printed to 1 ms
    let tol = rate * (0.6e-3 / wall + 1e-4);
    assert!((rate - steps / wall).abs() <= tol, "rate = steps / wall");
    assert!(number_before(sweep, "s wall") > 0.0);
    assert!(sweep.contains("columns") && sweep.contains("integration"));
}

#[test]
fn bench_prints_integration_and_whole_sweep_side_by_side() {
    let out = bench(&["--backend", "cpu", "--cases", "4"]);
    check(lines_of(&out, "cpu f64"));
    assert!(out.contains("4 cases"), "sweep of the first 4 cases");
    // issue 28: the linear columns' cost per case, ideal and realistic chain
    for chain in ["ideal chain:", "realistic chain:"] {
        let line = out
            .lines()
            .find(|l| l.trim_start().starts_with(chain))
            .unwrap_or_else(|| panic!("no {chain} line in {out}"));
        println!("{line}");
        let still = number_before(line, " us, speed range");
        let range = number_before(line, " ms");
        assert!(still > 0.0 && range > 0.0 && range * 1e3 > still, "{line}");
    }
    if common::gpu_context(false).is_some() {
        let out = bench(&["--backend", "gpu", "--cases", "4"]);
        check(lines_of(&out, "gpu f32"));
        check(lines_of(&out, "cpu f64"));
        // both ratios read the same way: above 1 the GPU is faster
        assert!(out.contains("speed ratio gpu/cpu (case-steps/s)"), "{out}");
        assert!(
            out.contains("speed ratio gpu/cpu (wall cpu / wall gpu)"),
            "{out}"
        );
        assert!(
            out.contains("workgroup"),
            "the GPU sweep line says its sizing"
        );
    }
}
