//! Bad sweep files and flags, run through the real binary: exit code 2, a message naming the
//! file, the key (and its line where the TOML parser gives one) and what is allowed, and no
//! output folder created.

mod common;
use common::{refused_writing_nothing, rotorsweep_in as rotorsweep};

const HEAD: &str = "name = \"bad\"\n";
const AXIS: &str = "[[axis]]\nparam = \"p_a_per_m\"\nvalues = [8000.0, 12000.0]\n";

/// (what, file text, substrings the message must hold).
fn cases() -> Vec<(&'static str, String, Vec<&'static str>)> {
    vec![
        (
            "unknown top-level key",
            format!("{HEAD}combien = \"grid\"\n{AXIS}"),
            vec!["line 2", "combien"],
        ),
        (
            "unknown key in an axis",
            format!("{HEAD}{AXIS}stepz = 3\n"),
            vec!["line 5", "stepz"],
        ),
        (
            "unknown key in a range",
            format!(
                "{HEAD}[[axis]]\nparam = \"d_as_per_m\"\nrange = {{ start = 1.0, stop = 2.0, steps = 3, lg = true }}\n"
            ),
            vec!["line 4", "lg"],
        ),
        (
            "unknown parameter in [base]",
            format!("{HEAD}[base]\nfroce_n = 10.0\n"),
            vec!["line 3", "froce_n", "force_n"],
        ),
        (
            "unknown axis parameter",
            format!("{HEAD}[[axis]]\nparam = \"gain\"\nvalues = [1.0]\n"),
            vec!["line 3", "gain", "p_a_per_m"],
        ),
        (
            "top-level key after a table lands in it",
            format!("{HEAD}[base]\nforce_n = 10.0\nscenario = \"step\"\n"),
            vec!["line 4", "[base] scenario", "unknown parameter"],
        ),
        (
            "wrong type in [base]",
            format!("{HEAD}[base]\nforce_n = \"big\"\n"),
            vec!["line 3", "force_n", "expected a number"],
        ),
        (
            "wrong type in a range",
            format!(
                "{HEAD}[[axis]]\nparam = \"d_as_per_m\"\nrange = {{ start = 1.0, stop = 2.0, steps = 2.5 }}\n"
            ),
            vec!["line 4", "steps"],
        ),
        (
            "wrong type of name",
            "name = 3\n".to_string(),
            vec!["line 1", "name"],
        ),
        (
            "out-of-range value in [base]",
            format!("{HEAD}[base]\ntau_d_s = -1.0\n"),
            vec!["line 3", "tau_d_s", "in [1e-9, 1000]"],
        ),
        (
            "out-of-range value on an axis",
            format!("{HEAD}[[axis]]\nparam = \"beta\"\nvalues = [0.5, 1.2]\n"),
            vec!["line 2", "beta", "case 1", "(0, 0.999]"],
        ),
        (
            "n_cells not a multiple of 4",
            format!("{HEAD}[[axis]]\nparam = \"n_cells\"\nvalues = [4, 6]\n"),
            vec!["n_cells", "multiple of 4"],
        ),
        (
            "empty values axis",
            format!("{HEAD}[[axis]]\nparam = \"d_as_per_m\"\nvalues = []\n"),
            vec!["line 4", "d_as_per_m", "empty axis"],
        ),
        (
            "empty range axis",
            format!(
                "{HEAD}[[axis]]\nparam = \"d_as_per_m\"\nrange = {{ start = 1.0, stop = 2.0, steps = 0 }}\n"
            ),
            vec!["line 4", "d_as_per_m", "empty axis"],
        ),
        (
            "zip axes of unequal length",
            format!(
                "{HEAD}combine = \"zip\"\n{AXIS}[[axis]]\nparam = \"d_as_per_m\"\nvalues = [1.0, 2.0, 3.0]\n"
            ),
            vec!["line 6", "zip", "equal length", "d_as_per_m"],
        ),
        (
            "unknown combine",
            format!("{HEAD}combine = \"cross\"\n"),
            vec!["line 2", "combine", "grid"],
        ),
        (
            "unknown scenario",
            format!("{HEAD}scenario = \"spin\"\n"),
            vec!["line 2", "scenario", "unbalance"],
        ),
        (
            "unknown material",
            format!("{HEAD}[base]\nmaterial = \"iron\"\n"),
            vec!["line 3", "material", "ja", "linear"],
        ),
        (
            "unknown material on an axis",
            format!("{HEAD}[[axis]]\nparam = \"material\"\nvalues = [\"ja\", \"steel\"]\n"),
            vec!["line 4", "material", "steel", "linear"],
        ),
        (
            "map naming a non-axis",
            format!("{HEAD}maps = [[\"p_a_per_m\", \"force_n\"]]\n{AXIS}"),
            vec!["line 2", "force_n", "not an axis"],
        ),
        (
            "lhs without its settings",
            format!("{HEAD}combine = \"lhs\"\n"),
            vec!["line 2", "lhs = { n"],
        ),
        (
            "not TOML at all",
            format!("{HEAD}[[axis]\n"),
            vec!["line 2"],
        ),
        (
            "parameter set in [base] and swept",
            format!("{HEAD}[base]\np_a_per_m = 1.0\n{AXIS}"),
            vec!["p_a_per_m", "[base]"],
        ),
    ]
}

/// Every bad sweep file: exit 2, message names the file and key (and line), no output folder.
#[test]
fn bad_sweep_files_exit_2_naming_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (what, text, want) in cases() {
        std::fs::write(d.join("bad.toml"), &text).unwrap();
        let o = rotorsweep(&["sweep", "bad.toml", "--out", "out"], d);
        let mut needles = vec!["bad.toml"];
        needles.extend(want);
        refused_writing_nothing(&o, what, &needles, &d.join("out"));
        assert!(
            !d.join("results").exists(),
            "{what}: default output folder created"
        );
    }
}

/// A missing file and a folder given as the file: exit 2, naming the path; no output.
#[test]
fn unreadable_sweep_file_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::create_dir(d.join("adir.toml")).unwrap();
    for f in ["missing.toml", "adir.toml"] {
        let o = rotorsweep(&["sweep", f, "--out", "out"], d);
        let msg = String::from_utf8_lossy(&o.stderr);
        println!("{f}: exit {:?}: {}", o.status.code(), msg.trim());
        assert_eq!(o.status.code(), Some(2));
        assert!(msg.contains(f) && msg.contains("cannot read"));
        assert!(!d.join("out").exists());
    }
}

/// Bad flags of `sweep` and `merge`: unknown backend (names --backend and the allowed
/// values), bad shard, merging an incomplete shard set; exit 2, nothing written.
#[test]
fn bad_flags_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("ok.toml"),
        format!("{HEAD}[base]\nt_end_s = 0.02\n{AXIS}"),
    )
    .unwrap();
    let checks: [(&[&str], &[&str]); 3] = [
        (
            &["sweep", "ok.toml", "--out", "out", "--backend", "quantum"],
            &["--backend", "quantum", "cpu"],
        ),
        (
            &["sweep", "ok.toml", "--out", "out", "--shard", "3/3"],
            &["--shard", "0 <= K < N"],
        ),
        (
            &["sweep", "ok.toml", "--out", "out", "--shard", "x"],
            &["--shard"],
        ),
    ];
    for (args, want) in checks {
        let o = rotorsweep(args, d);
        refused_writing_nothing(&o, &format!("{args:?}"), want, &d.join("out"));
    }
    let o = rotorsweep(
        &[
            "sweep", "ok.toml", "--out", "s0", "--shard", "0/2", "--quiet",
        ],
        d,
    );
    assert!(o.status.success());
    let o = rotorsweep(&["merge", "s0", "--out", "m"], d);
    let msg = String::from_utf8_lossy(&o.stderr);
    println!(
        "merge of one shard of two: exit {:?}: {}",
        o.status.code(),
        msg.trim()
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(msg.contains("missing"));
    assert!(!d.join("m").exists());

    // A folder that is not a sweep output, and shards of two different sweeps.
    std::fs::create_dir(d.join("junk")).unwrap();
    std::fs::write(
        d.join("other.toml"),
        format!("{HEAD}[base]\nt_end_s = 0.03\n{AXIS}"),
    )
    .unwrap();
    let o = rotorsweep(
        &[
            "sweep",
            "other.toml",
            "--out",
            "o1",
            "--shard",
            "1/2",
            "--quiet",
        ],
        d,
    );
    assert!(o.status.success());
    for (dirs, want) in [
        (["s0", "junk"], "not a rotorsweep sweep folder"),
        (["s0", "o1"], "different sweeps"),
    ] {
        let o = rotorsweep(&["merge", dirs[0], dirs[1], "--out", "m"], d);
        let msg = String::from_utf8_lossy(&o.stderr);
        println!("merge {dirs:?}: exit {:?}: {}", o.status.code(), msg.trim());
        assert_eq!(o.status.code(), Some(2));
        assert!(msg.contains(want), "should contain {want:?}");
        assert!(!d.join("m").exists());
    }
}
