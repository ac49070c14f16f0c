//! Issue 10 item 6 in sweeps: `linear_speed_range` fills the `worst_*` columns of every row
//! with the same numbers `linear --speed-range` prints for that case; a bad value, or the key
//! with `linear = false`, is refused with exit 2 before anything is written.

mod common;
use common::run_in as rotorsweep;

#[test]
fn sweep_worst_columns_equal_the_linear_command() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "name = \"speed\"\nscenario = \"unbalance\"\nlinear_speed_range = \"auto\"\n\
                [base]\nt_end_s = 0.002\nmaterial = \"linear\"\n\
                [[axis]]\nparam = \"p_a_per_m\"\nvalues = [9000.0, 12039.0]\n";
    std::fs::write(tmp.path().join("s.toml"), text).unwrap();
    let o = rotorsweep(
        &[
            "sweep",
            "s.toml",
            "--backend",
            "cpu",
            "--quiet",
            "--out",
            "out",
        ],
        tmp.path(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(tmp.path().join("out/cases.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    for (row, p) in lines.zip(["9000", "12039"]) {
        let f: Vec<&str> = row.split(',').collect();
        let o = rotorsweep(
            &[
                "linear",
                "--scenario",
                "unbalance",
                "--material",
                "linear",
                "--p",
                p,
                "--speed-range",
            ],
            tmp.path(),
        );
        let out = String::from_utf8_lossy(&o.stdout);
        let kv = |k: &str| {
            out.lines()
                .find_map(|l| l.strip_prefix(&format!("{k}=")))
                .unwrap_or_else(|| panic!("no {k}= in {out}"))
                .to_string()
        };
        for k in [
            "worst_sensitivity_peak_db",
            "worst_iso_zone",
            "worst_min_damping_ratio",
            "worst_at_rpm",
        ] {
            println!("P = {p}: {k} sweep {} vs linear {}", f[col(k)], kv(k));
            assert_eq!(f[col(k)], kv(k), "{k}");
        }
        assert!(
            f[col("worst_sensitivity_peak_db")]
                .parse::<f64>()
                .unwrap()
                .is_finite()
        );
    }
    for (bad, why) in [
        ("linear_speed_range = \"1000\"\n", "two or three fields"),
        ("linear_speed_range = \"5:1\"\n", "0 <= LO < HI"),
        (
            "linear = false\nlinear_speed_range = \"auto\"\n",
            "needs the linear columns",
        ),
    ] {
        let t = format!("name = \"bad\"\n{bad}[base]\nt_end_s = 0.002\n");
        std::fs::write(tmp.path().join("b.toml"), t).unwrap();
        let o = rotorsweep(&["sweep", "b.toml", "--out", "b"], tmp.path());
        let err = String::from_utf8_lossy(&o.stderr);
        println!("{bad:?}: exit {:?}: {err}", o.status.code());
        assert_eq!(o.status.code(), Some(2));
        assert!(err.contains(why) && err.contains("linear"), "{err}");
        assert!(!tmp.path().join("b").exists());
    }
}
