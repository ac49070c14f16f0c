//! Numbers printed for people (issue 30): every stdout and stderr line of the commands below,
//! run on small inputs, has no decimal number with more than 6 significant digits (float
//! noise such as `0.8500000000000001`, a grid value of a linspace, or `11817.3828125`, an f32
//! value widened, printed through `{}`), except the machine-read lines: `key=value` (the
//! metrics of `simulate`, `linear` and `loop`, their `wall_s`) and CSV rows (`boundary`'s
//! brackets), which keep full precision like the files. The commands print through one
//! formatter, `model::util::sig`.

mod common;

use common::{err, ok, run_in};
use std::path::Path;

/// The significant digits of the decimal number `t` (`-?D+(.D+)?(e[+-]?D+)?` with a point or
/// an exponent): the mantissa's digits without its leading zeros.
fn significant(t: &str) -> usize {
    let mantissa = t
        .trim_start_matches('-')
        .split(['e', 'E'])
        .next()
        .unwrap_or("");
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    digits.trim_start_matches('0').len()
}

/// The decimal numbers of `line` that stand alone (not inside a word, path or version such
/// as `s_max_18000rpm`, `/tmp/.tmpA1b2` or `15.0.7`). Integers are counts and ids: exact,
/// not scanned.
fn decimals(line: &str) -> Vec<String> {
    let b = line.as_bytes();
    let word = |c: u8| c.is_ascii_alphanumeric() || c == b'_' || c == b'.' || c == b'/';
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts =
            b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        if !starts || (i > 0 && word(b[i - 1])) {
            i += 1;
            continue;
        }
        let mut j = i + 1;
        let digits = |j: &mut usize| {
            while *j < b.len() && b[*j].is_ascii_digit() {
                *j += 1;
            }
        };
        digits(&mut j);
        let mut decimal = false;
        if j + 1 < b.len() && b[j] == b'.' && b[j + 1].is_ascii_digit() {
            j += 1;
            digits(&mut j);
            decimal = true;
        }
        if j < b.len() && (b[j] == b'e' || b[j] == b'E') {
            let mut k = j + 1;
            if k < b.len() && (b[k] == b'-' || b[k] == b'+') {
                k += 1;
            }
            if k < b.len() && b[k].is_ascii_digit() {
                j = k;
                digits(&mut j);
                decimal = true;
            }
        }
        // a full stop after a number ends it; a point and a digit make a version
        let alone = match b.get(j) {
            None => true,
            Some(b'.') => !b.get(j + 1).is_some_and(u8::is_ascii_digit),
            Some(&c) => !word(c),
        };
        if decimal && alone {
            out.push(line[i..j].to_string());
        }
        i = j;
    }
    out
}

/// A machine-read line: `key=value` (a lower-case key, `=`, and no `: ` of a sentence), or a
/// CSV row (commas, no spaces: `boundary` prints its bracket table).
fn machine_line(line: &str) -> bool {
    if line.contains(',') && !line.contains(' ') {
        return true;
    }
    let Some((key, _)) = line.split_once('=') else {
        return false;
    };
    !key.is_empty()
        && key
            .bytes()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == b'_')
        && !line.contains(": ")
}

/// What the scan of one command found.
#[derive(Default)]
struct Scan {
    lines: usize,
    numbers: usize,
    machine_lines: usize,
    machine_noisy: usize,
    noisy: Vec<String>,
}

impl Scan {
    /// Scans the stdout and stderr of `o` (`what` names the command in the findings).
    fn add(&mut self, what: &str, o: &std::process::Output) {
        let text = format!(
            "{}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
        for line in text.lines() {
            self.lines += 1;
            let long: Vec<String> = decimals(line)
                .into_iter()
                .inspect(|_| self.numbers += 1)
                .filter(|t| significant(t) > 6)
                .collect();
            if machine_line(line) {
                self.machine_lines += 1;
                self.machine_noisy += usize::from(!long.is_empty());
            } else if !long.is_empty() {
                self.noisy.push(format!("{what}: {long:?} in {line:?}"));
            }
        }
        println!("--- {what}\n{text}");
    }
}

/// The scanner itself: noise is found, short numbers, integers, words and versions pass.
#[test]
fn scanner_finds_float_noise() {
    let line = "beta=0.8500000000000001: P = 11817.3828125, 2.0000e11 Pa, 12039 A/m, \
                s_max_18000rpm_db, /tmp/.tmp1.5e3/x, LLVM 15.0.7, 1.23457e6, -20.5 dB";
    let found: Vec<(String, usize)> = decimals(line)
        .into_iter()
        .map(|t| {
            let n = significant(&t);
            (t, n)
        })
        .collect();
    println!("{line}\n-> {found:?}");
    let want = [
        ("0.8500000000000001", 16),
        ("11817.3828125", 12),
        ("2.0000e11", 5),
        ("1.23457e6", 6),
        ("-20.5", 3),
    ];
    assert_eq!(found.len(), want.len(), "{found:?}");
    for ((t, n), (wt, wn)) in found.iter().zip(want) {
        assert_eq!((t.as_str(), *n), (wt, wn));
    }
    assert!(machine_line("peak_x_a_m=1.2345678901234e-5"));
    assert!(!machine_line(
        "beta=0.85: 3 of 3 designs feasible (folder 1 3)"
    ));
}

/// A small step sweep over P 2000..24000 A/m (4 steps: 9333.333333333332 and
/// 16666.666666666664 in the files) with a current constraint.
fn gains_sweep(dir: &Path, name: &str, max_a: f64) -> String {
    let toml = format!(
        "name = \"{name}\"\n[base]\nmaterial = \"linear\"\nt_end_s = 0.004\nt_step_s = 0.001\n\
         [[axis]]\nparam = \"p_a_per_m\"\nrange = {{ start = 2000.0, stop = 24000.0, steps = 4 }}\n\
         [[constraint]]\nmetric = \"max_current_a\"\nmax = {max_a}\n"
    );
    std::fs::write(dir.join(format!("{name}.toml")), toml).unwrap();
    name.to_string()
}

/// Linear material, short runs: maximise k_i over the bias subject to k_x <= 20000 N/m
/// (tests/sweep_optimize.rs); a 1-D bisection of the linear stability limit along P.
const BIAS: &str = "name = \"bias\"\n[base]\nmaterial = \"linear\"\nt_end_s = 0.005\n\
t_step_s = 0.001\n[optimize]\nmaximize = \"k_i_n_per_a\"\nbudget = 60\nseed = 2\n\
[[optimize.variable]]\nparam = \"i0_a\"\nmin = 0.5\nmax = 2.5\n\
[[constraint]]\nmetric = \"k_x_n_per_m\"\nmax = 20000.0\n";
const LINE: &str = "name = \"lin\"\n[base]\nmaterial = \"linear\"\nt_end_s = 0.02\n\
[[axis]]\nparam = \"p_a_per_m\"\nrange = { start = 500.0, stop = 2500.0, steps = 5 }\n\
[[axis]]\nparam = \"d_as_per_m\"\nvalues = [40.0, 120.0]\n[refine]\naxes = [\"p_a_per_m\"]\n\
rel_tol = 1e-4\non = [{ metric = \"max_re_eig_per_s\", threshold = 0.0 }]\n";

/// design, campbell, sweep (plain, optimised, bisected; each with its closing lines), join,
/// boundary, and simulate, linear and loop (their `key=value` lines exempt, and shown to
/// hold full-precision numbers, so the scan would see noise there).
#[test]
fn printed_numbers_have_at_most_6_significant_digits() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let mut scan = Scan::default();
    let mut run = |what: &str, args: &[&str]| {
        let o = run_in(args, d);
        ok(&o, what);
        scan.add(what, &o);
        o
    };
    run("design table", &["design", "--beta-range", "0.8:0.9:0.05"]);
    run("design", &["design"]);
    run(
        "campbell",
        &["campbell", "--rpm-range", "0:20000:250", "--out", "c"],
    );
    for (name, max_a) in [("a", 8.0), ("b", 3.0)] {
        let n = gains_sweep(d, name, max_a);
        run(
            &format!("sweep {n}"),
            &[
                "sweep",
                &format!("{n}.toml"),
                "--backend",
                "cpu",
                "--out",
                &n,
            ],
        );
    }
    let o = run(
        "join",
        &[
            "join",
            "a",
            "b",
            "--on",
            "p_a_per_m",
            "--group-from",
            "0",
            "--out",
            "j.csv",
        ],
    );
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("p_a_per_m=9333.33: "),
        "the grid value 9333.333333333332 as a person writes it: {}",
        err(&o)
    );
    std::fs::write(d.join("bias.toml"), BIAS).unwrap();
    run(
        "sweep [optimize]",
        &["sweep", "bias.toml", "--backend", "cpu", "--out", "opt"],
    );
    std::fs::write(d.join("lin.toml"), LINE).unwrap();
    run(
        "sweep [refine] 1-D",
        &["sweep", "lin.toml", "--backend", "cpu", "--out", "line"],
    );
    run(
        "boundary",
        &[
            "boundary",
            "--axis",
            "p_a_per_m",
            "--from",
            "500",
            "--to",
            "2500",
            "--steps",
            "5",
            "--rel-tol",
            "1e-4",
            "--on",
            "max_re_eig_per_s=0",
            "--material",
            "linear",
            "--t-end",
            "0.02",
            "--d",
            "120",
            "--backend",
            "cpu",
        ],
    );
    run(
        "simulate",
        &["simulate", "--t-end", "0.02", "--backend", "cpu"],
    );
    run("linear", &["linear"]);
    run("loop", &["loop", "--out", "loop.csv"]);
    println!(
        "scanned {} lines, {} decimal numbers; {} machine key=value lines exempt, {} of them \
         with more than 6 significant digits; {} lines for people with more than 6: {:#?}",
        scan.lines,
        scan.numbers,
        scan.machine_lines,
        scan.machine_noisy,
        scan.noisy.len(),
        scan.noisy
    );
    assert!(scan.numbers > 50, "too few numbers scanned");
    assert!(
        scan.machine_noisy > 0,
        "the exempt key=value lines hold full precision"
    );
    assert!(scan.noisy.is_empty(), "{:#?}", scan.noisy);
}

/// `sweep --check` on the GPU in f32: the worst comparisons print the GPU's f32 values (as
/// `check.csv` holds them: `11817.3828125`-like when widened) and the CPU's to 6 significant
/// digits. Skipped without an adapter (CI set: fails).
#[test]
fn check_lines_print_f32_values_short() {
    let Some(ctx) = common::gpu_context(false) else {
        return;
    };
    drop(ctx);
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path();
    let n = gains_sweep(d, "g", 8.0);
    let o = run_in(
        &[
            "sweep",
            &format!("{n}.toml"),
            "--backend",
            "gpu",
            "--precision",
            "f32",
            "--check",
            "--out",
            "g",
        ],
        d,
    );
    let mut scan = Scan::default();
    scan.add("sweep --check (gpu f32)", &o);
    let text = String::from_utf8_lossy(&o.stdout);
    let worst = text.lines().filter(|l| l.starts_with("  case ")).count();
    let csv = std::fs::read_to_string(d.join("g/check.csv")).unwrap();
    let long_in_csv = csv
        .lines()
        .skip(1)
        .filter(|l| {
            decimals(&l.replace(',', " "))
                .iter()
                .any(|t| significant(t) > 6)
        })
        .count();
    println!(
        "{worst} worst-comparison lines; check.csv: {long_in_csv} rows with a value of more \
         than 6 significant digits; {} printed numbers of more: {:?}",
        scan.noisy.len(),
        scan.noisy
    );
    assert!(text.contains("check: ") && worst > 0, "{}", err(&o));
    assert!(long_in_csv > 0, "the file keeps full precision");
    assert!(scan.noisy.is_empty(), "{:#?}", scan.noisy);
}
