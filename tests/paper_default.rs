//! Issue 22 item 4: the README's main command as written, `rotorsweep paper` with the default
//! backend (`auto`), on the README's set-up (Mesa's lavapipe installed: under `CI` a missing
//! adapter fails this test, without `CI` it says so and skips). At 48f10ad it failed after
//! about 45 s ("5 case(s) were cut short by llvmpipe ...'s loop limit with 32 steps per
//! dispatch") and left a folder without REPORT.md. Run without `XDG_RUNTIME_DIR`, as on a
//! headless machine: no `error` line may appear.

mod common;

#[test]
fn readme_main_command_runs_to_report_on_the_default_backend() {
    let Some(ctx) = common::gpu_context(false) else {
        return;
    };
    let software = ctx.summary.device_type == "Cpu";
    drop(ctx);
    let dir = tempfile::tempdir().unwrap();
    let t = std::time::Instant::now();
    let o = common::bin()
        .arg("paper")
        .env_remove("XDG_RUNTIME_DIR")
        .current_dir(dir.path())
        .output()
        .unwrap();
    let (out, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    let notices: Vec<&str> = err.lines().filter(|l| l.starts_with("notice")).collect();
    println!(
        "{out}(took {:.1} s)\nnotices: {notices:#?}",
        t.elapsed().as_secs_f64()
    );
    assert!(o.status.success(), "paper failed: {err}");
    assert!(
        !err.lines().any(|l| l.contains("error")),
        "error lines: {err}"
    );
    let p = dir.path().join("results/paper");
    let report = common::read(p.join("REPORT.md"));
    assert!(report.contains("| agrees |"), "REPORT.md has no verdicts");
    assert!(out.contains("report=results/paper/REPORT.md"), "{out}");
    // auto's choice: on stderr once, and in every sweep's summary.json
    let choice = notices
        .iter()
        .find_map(|l| l.strip_prefix("notice: --backend "))
        .unwrap_or_else(|| panic!("no auto notice on stderr: {err}"));
    assert!(choice.starts_with("auto: "), "{choice}");
    let s: serde_json::Value =
        serde_json::from_str(&common::read(p.join("paper_gains_16/summary.json"))).unwrap();
    println!(
        "paper_gains_16: backend {}, backend_choice {}",
        s["backend"], s["backend_choice"]
    );
    assert_eq!(s["backend_choice"].as_str(), Some(choice));
    if software {
        assert!(choice.starts_with("auto: CPU f64"), "{choice}");
        assert_eq!(s["backend"], "cpu");
    }
}
