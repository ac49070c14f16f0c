//! The reference page of every user-facing format, docs/FORMATS.md, generated from the
//! parameter table ([`model::case::params::PARAMS`]) and the column lists ([`crate::columns`]):
//! [`reference_page`]. The test `tests/formats_page.rs` regenerates it and fails when the
//! committed page differs (`UPDATE_FORMATS=1` rewrites it), and checks that every `cases.csv`
//! column and `summary.json` key of a real run is described here.

use crate::columns;
use crate::file::TOP_LEVEL;
use model::case::params::{CASE_BLOCK, Kind, PARAMS};
use model::metrics::{METRIC_BLOCK, METRIC_NAMES};

/// Top-level sweep-file keys: (key, type, default, meaning); [`fill`] writes the scenario
/// facts in.
pub(crate) const TOP_LEVEL_DOCS: [(&str, &str, &str, &str); 10] = [
    (
        "name",
        "string",
        "(required)",
        "Sweep name: letters, digits, `_`, `-`, `.`; the default output folder is `results/<name>/`",
    ),
    ("description", "string", "none", "Free text"),
    (
        "scenario",
        "string",
        "{default_scenario}",
        "{scenario_docs}",
    ),
    (
        "combine",
        "string",
        "`\"grid\"`",
        "How axes combine: `\"grid\"` (cartesian product, last axis fastest), `\"zip\"` (value k of every axis; equal lengths) or `\"lhs\"` (Latin hypercube)",
    ),
    (
        "lhs",
        "table `{ n, seed }`",
        "none",
        "Latin hypercube: `n` cases (>= 1, whole), `seed` (whole); only with `combine = \"lhs\"`",
    ),
    (
        "maps",
        "array of pairs of strings or tables",
        "`[]`",
        "Stability maps: a pair `[\"p1\", \"p2\"]` of two axes of a grid writes `map_<p1>__<p2>.csv`; or a table `{ axes = [\"p1\", \"p2\"], shade, scale, range, panels }` (grid axes only): `shade` a numeric `cases.csv` column (default {shades}), `scale` `\"linear\"` (default) or `\"log\"`, `range = [lo, hi]` in the column's unit (default the 2nd-98th percentile of the stable cells; lo > 0 on a log scale), `panels` a third axis drawn as small multiples (at most 24 values); docs/PICTURES.md. A pair of a zip or lhs sweep, or one naming an `[uncertain]` parameter, is a scatter picture of the cases",
    ),
    (
        "lines",
        "array of tables",
        "`[]`",
        "Line plots `{ axis = \"p\", metrics = [...], by = \"q\" }` (grid or zip; `by` grid only): numeric `cases.csv` columns (1 to 6; default by scenario) against one axis, one line per value of `by`; a sweep with exactly one axis of more than one value gets one by default; docs/PICTURES.md",
    ),
    (
        "linear",
        "boolean",
        "`true`",
        "Whether rows get the linear-analysis columns (else NaN and `-`)",
    ),
    (
        "linear_speed_range",
        "string",
        "none",
        "The linear analysis also over a speed range, filling the `worst_*` columns: `\"auto\"` (the rotor's minimum speed at 89 % depth of discharge to its maximum speed, 25 speeds, the worst refined), `\"LO:HI\"` or `\"LO:HI:N\"` (rpm, 0 <= LO < HI <= 1e6, the range of `rpm`; 2 <= N <= 10000); needs `linear`",
    ),
    (
        "format",
        "string",
        "`\"csv\"`",
        "`\"parquet\"` or `\"csv,parquet\"`: also write `cases.parquet` (and `designs.parquet` with `[uncertain]`) when the run completes, rebuilt from `cases.csv`, which is always written (the journal of resume and merge); `sweep --format` sets it too; docs/FORMATS.md, Parquet files",
    ),
];

/// `[[axis]]` keys: (key, meaning).
pub(crate) const AXIS_DOCS: [(&str, &str); 4] = [
    (
        "param",
        "The parameter swept: a name of the parameter table; each parameter at most once, and not also in `[base]`",
    ),
    (
        "range",
        "`{ start, stop, steps, log }`: `steps` points (>= 1, both ends included; 1 only with stop = start; not with lhs) from `start` to `stop` (finite); point k = start + k (stop - start) / (steps - 1), computed in decimal from the written numbers when that terminates (so it prints as written, 0.8), else in binary; `log = true` (start, stop > 0) spaces them geometrically. Not for `material`",
    ),
    (
        "values",
        "An explicit, non-empty list of values of the parameter's kind",
    ),
    (
        "random",
        "`{ min, max, n, seed }`: `n` (>= 1) uniform draws in [min, max) of SplitMix64(seed), value k computed from k alone; numbers only, not with lhs",
    ),
];

/// The derived case columns after the parameters: (name, unit, meaning).
pub(crate) const DERIVED_DOCS: [(&str, &str, &str); 9] = [
    ("m_kg", "kg", "Rotor mass m (Table 4, from beta and h)"),
    ("ip_kgm2", "kg m^2", "Polar moment of inertia I_p"),
    (
        "it_kgm2",
        "kg m^2",
        "Transversal moment of inertia I_t (eq. 9 corrected, MODEL.md §1)",
    ),
    ("a_m", "m", "Axial coordinate of bearing A (negative)"),
    ("b_m", "m", "Axial coordinate of bearing B (= -a_m)"),
    (
        "m_eps_kgm",
        "kg m",
        "Static unbalance m_eps from the balance grade",
    ),
    ("u_c_kgm2", "kg m^2", "Couple unbalance U_c"),
    ("max_rpm", "rpm", "The rotor's maximum speed (eq. 8 design)"),
    ("n_steps", "-", "Time steps N = t_end_s / dt_s"),
];

/// The result columns other than the metrics (whose rows are [`model::metrics::METRICS`]):
/// (name, unit, meaning), MODEL.md §8 and issue 5.
pub(crate) const RESULT_DOCS: [(&str, &str, &str); 6] = [
    (
        "outcome",
        "-",
        "`touchdown` (an orbit reached clearance_m), `diverged` (a non-finite value, or more than 1% of the solves unconverged), `unsettled` (step scenario: settling_time_s > 0.8 t_end_s - t_step_s), else `stable`",
    ),
    (
        "max_re_eig_per_s",
        "1/s",
        "Linear analysis: largest real part of the closed-loop eigenvalues (< 0 is stable); NaN with `linear = false`",
    ),
    (
        "min_damping_ratio",
        "-",
        "Linear analysis: smallest damping ratio -Re/|lambda|",
    ),
    (
        "least_damped_hz",
        "Hz",
        "Linear analysis: frequency |Im|/2pi of the least-damped mode",
    ),
    (
        "sensitivity_peak_db",
        "dB",
        "Linear analysis: largest sensitivity |1/(1 + L_j)| over loops and 1 Hz to 10 kHz",
    ),
    (
        "iso_zone",
        "-",
        "Linear analysis: ISO 14839-3 zone of the peak (A, B, C, D; D when unstable); `-` with `linear = false`",
    ),
];

/// Columns of work merged beside issue 8 (the linear gains and speed range of issue 10, the
/// shell modes of issue 17, MODEL.md §10): (name, unit, meaning). A name not in this build's
/// header is not shown.
pub(crate) const LATER_DOCS: [(&str, &str, &str); 11] = [
    (
        "k_i_n_per_a",
        "N/A",
        "Linear analysis: force/current gain k_i per axis",
    ),
    (
        "k_x_n_per_m",
        "N/m",
        "Linear analysis: negative stiffness k_x per axis",
    ),
    (
        "linearised_at",
        "-",
        "Linear analysis: where the gains were taken, `mu_r` (linear material, closed form) or `ja_bias` (Jiles-Atherton chords about the bias state); `-` with `linear = false`",
    ),
    (
        "worst_sensitivity_peak_db",
        "dB",
        "Linear analysis over a speed range (`linear --speed-range`, or a sweep's `linear_speed_range`): largest sensitivity peak; NaN otherwise",
    ),
    (
        "worst_iso_zone",
        "-",
        "Its ISO 14839-3 zone; `-` without a speed range",
    ),
    (
        "worst_min_damping_ratio",
        "-",
        "Smallest damping ratio over the speed range; NaN without one",
    ),
    (
        "worst_at_rpm",
        "rpm",
        "Speed of the largest sensitivity peak; NaN without a speed range",
    ),
    (
        "shell_f0_hz",
        "Hz",
        "Shell mode n = 2, shape A, at rest (with youngs_modulus_pa)",
    ),
    (
        "shell_bw_hz",
        "Hz",
        "That mode's stationary-frame backward branch at the rotor's maximum speed",
    ),
    (
        "shell_fw_rot_hz",
        "Hz",
        "That mode's rotating-frame forward branch at the maximum speed",
    ),
    (
        "shell_margin",
        "-",
        "shell_f0_hz / (maximum speed / 2 pi): below 1 the mode at rest lies inside the speed range",
    ),
];

/// `summary.json` keys: (key, meaning); `counts.*` and `timing.*` are nested objects; [`fill`]
/// writes the scenario facts in.
pub const SUMMARY_DOCS: [(&str, &str); 41] = [
    ("name", "Sweep name"),
    ("sweep_file", "The sweep file as given on the command line"),
    ("scenario", "{scenario_names}"),
    ("combine", "`grid`, `zip` or `lhs`"),
    (
        "fingerprint",
        "FNV-1a 64 (hex) of the header and every case's parameter columns: equal fingerprints, equal cases",
    ),
    ("n_cases", "Cases in the whole sweep"),
    (
        "shard",
        "`K/N` (0-based shard K of N), or null for the whole sweep",
    ),
    ("first_case", "First case in this output"),
    ("end_case", "One past the last case in this output"),
    ("case_steps", "Sum of n_steps over the cases in this output"),
    ("counts", "Cases per outcome (object)"),
    ("counts.stable", "Stable cases"),
    ("counts.unsettled", "Unsettled cases"),
    ("counts.diverged", "Diverged cases"),
    ("counts.touchdown", "Touchdown cases"),
    ("maps", "Map files written"),
    ("backend", "Backend that ran the cases (`cpu`, `gpu`)"),
    ("precision", "`f64` or `f32`"),
    ("adapter", "GPU adapter or CPU description"),
    ("device_type", "Adapter device type; `host` for the CPU"),
    ("threads", "Worker threads (CPU)"),
    (
        "backend_choice",
        "How the path was chosen: `--backend cpu`, `--backend gpu`, `cpu, the command's default`, or `auto: ` and what `--backend auto` chose and why (a hardware GPU adapter; else the CPU, as a software adapter such as lavapipe is slower, unless a GPU-only flag was given); the first shard's in a merged summary; null where no command line chose it (a library caller); absent in older summaries",
    ),
    ("rotorsweep_version", "rotorsweep version"),
    ("git_revision", "Git revision of the build"),
    (
        "timing",
        "Timing (object; the only fields that differ between equal runs)",
    ),
    (
        "timing.wall_s",
        "Wall time of this invocation (s); for `merge`, the sum over shards",
    ),
    (
        "timing.cases_run",
        "Cases run by this invocation (fewer than the range after `--resume`)",
    ),
    (
        "timing.case_steps_run",
        "Case-steps (sum of n_steps) run by this invocation",
    ),
    ("timing.case_steps_per_s", "case_steps_run / wall_s"),
    (
        "timing.chunk",
        "Cases per chunk of this run (GPU default: one batch sized from the adapter's limits and memory budget; 0 in a merged summary)",
    ),
    (
        "timing.integrate_s",
        "Seconds in the backend's integration of the chunks (GPU: upload, kernels, read-back); the chunk loop is pipelined, so the three parts can sum to more than wall_s",
    ),
    (
        "timing.columns_s",
        "Seconds computing the linear-analysis columns on the host, beside the integration (a refined sweep computes each batch's columns while the backend integrates it)",
    ),
    (
        "timing.io_s",
        "Seconds formatting and writing cases.csv rows",
    ),
    (
        "timing.workgroup_size",
        "GPU: invocations per workgroup (--workgroup-size, default from the adapter); 0 on the CPU",
    ),
    (
        "timing.gpu_batch",
        "GPU: cases per device batch, the largest run (a chunk beyond the adapter's limits or memory budget runs as several batches); 0 on the CPU",
    ),
    (
        "timing.bytes_per_case",
        "GPU: device memory per case in bytes (parameters, state, rings, x_A history, delay line, and the copy of state, rings and delay line saved for reruns) of the largest case; 0 on the CPU",
    ),
    (
        "timing.gpu_slices_run",
        "GPU: step-kernel slices (dispatches of --k-steps steps) run, summed over the batches; a batch stops once none of its cases is still running (touchdown, divergence, last step); 0 on the CPU and in a merged summary",
    ),
    (
        "timing.gpu_slices_planned",
        "GPU: the slices the same batches take without that early stop (ceil(longest n_steps / k_steps) a batch, summed); 0 on the CPU and in a merged summary",
    ),
    (
        "timing.gpu_k_steps",
        "GPU: steps per dispatch the run ended with: --k-steps (or the adapter's default), or less where the adapter's loop limit cut slices short and they were rerun with half the steps; 0 on the CPU and in a merged summary",
    ),
    (
        "timing.gpu_slices_rerun",
        "GPU: step slices run again from their saved state with half the steps per dispatch because the adapter's loop limit cut a case short (not in gpu_slices_run; results are those of an uncut run); 0 on the CPU and in a merged summary",
    ),
    (
        "timing.gpu_settle_reruns",
        "GPU: settling scans run again with half the history steps per dispatch, the same way; 0 on the CPU and in a merged summary",
    ),
];

/// `text` with the facts of the scenario table ([`model::case::SCENARIOS`]) written in for
/// `{default_scenario}`, `{scenario_docs}`, `{scenario_names}` and `{shades}`.
pub fn fill(text: &str) -> String {
    use model::case::{SCENARIOS, Scenario};
    text.replace(
        "{default_scenario}",
        &format!("`\"{}\"`", Scenario::default().name()),
    )
    .replace(
        "{scenario_docs}",
        &Scenario::names(|r| format!("`\"{}\"` ({}, {})", r.name, r.doc, r.source)),
    )
    .replace("{scenario_names}", &scenario_names())
    .replace(
        "{shades}",
        &SCENARIOS
            .iter()
            .map(|r| format!("`{}` for {}", r.shade, r.name))
            .collect::<Vec<_>>()
            .join(", "),
    )
}

/// The scenario names as docs/FORMATS.md lists them: `` `step` or `unbalance` ``.
fn scenario_names() -> String {
    model::case::Scenario::names(|r| format!("`{}`", r.name))
}

/// A Markdown table cell: no `|`, no line breaks.
fn cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

/// The page.
pub fn reference_page() -> String {
    let mut s = String::new();
    s.push_str("# rotorsweep formats: sweep files, `cases.csv`, `summary.json`\n\n");
    s.push_str(
        "Generated from the parameter table (`crates/model/src/case/params.rs`) and the column lists \
         (`crates/sweep/src/columns.rs`, `crates/sweep/src/formats.rs`) by `UPDATE_FORMATS=1 cargo test \
         --release --test formats_page`; the same test fails when this page is out of date. \
         Do not edit by hand.\n\n",
    );
    sweep_file_section(&mut s);
    params_section(&mut s);
    columns_section(&mut s);
    summary_section(&mut s);
    parquet_section(&mut s);
    crate::refine::docs::formats_section(&mut s);
    crate::optimize::docs::formats_section(&mut s);
    trace_section(&mut s);
    s
}

/// The Parquet files of issue 29 (written by `crate::arrow_table`, which reads this file's
/// column docs: the metadata keys are spelled here, and tests/formats_page.rs checks them
/// against its `META_*` constants).
fn parquet_section(s: &mut String) {
    s.push_str("\n## Parquet files (`cases.parquet`, `designs.parquet`)\n\n");
    s.push_str(
        "Written with `sweep --format parquet` (or `csv,parquet`; or the sweep file's `format` \
         key), when the run completes (after `summary.json`), by `merge` when the sweep file \
         asks for them or every shard holds `cases.parquet`, and by `rotorsweep export DIR --to \
         parquet` for an existing finished folder (refused while another rotorsweep holds the \
         folder or before `summary.json` is there). `cases.csv` is always written: it is the \
         journal that `--resume`, `--repair` and `merge` check; each Parquet file is rebuilt \
         from its CSV whole, under a temporary name renamed into place (a `--resume` of a \
         finished folder writes it again). The columns are those of the CSV, in its order; one \
         row group per 65536 rows, Snappy pages. Column types:\n\n\
         | CSV column | Arrow / Parquet type |\n| --- | --- |\n\
         | `case_id`, `design_id`, `sample_id`, `level`, `fine_i`, `fine_j`, `generation`, \
         `candidate`, `sample`, `n_steps`, whole-number parameters, count metrics, \
         `designs.csv` counts | UInt64 |\n\
         | numbers (parameters, derived values, metrics, linear and shell columns, `designs.csv` \
         fractions and quantiles) | Float64; NaN where the CSV writes `NaN`; each value is the \
         f64 its CSV text parses to |\n\
         | `true`/`false` (flag metrics, switch parameters, `feasible`) | Boolean |\n\
         | `outcome`, `scenario`, `material`, word parameters, `iso_zone`, `worst_iso_zone`, \
         `linearised_at` | Dictionary(Int8, Utf8) (pandas: categorical); `-` (not computed) \
         is null |\n\
         | a number-or-word parameter (`notch_phase_deg`), a column this version does not know \
         | Utf8, the text as written |\n\n\
         Field metadata: `unit` (as in the column tables above, `-` for none) and `meaning`. \
         Schema metadata (in the embedded Arrow schema and the Parquet file's key-value \
         metadata): ",
    );
    s.push_str(
        "`rotorsweep.table`, `rotorsweep.fingerprint`, `rotorsweep.sweep_toml`, \
         `rotorsweep.n_cases`, `rotorsweep.first_case`, `rotorsweep.end_case`, \
         `rotorsweep.shard`, `rotorsweep.version`",
    );
    s.push_str(
        " (`cases` or `designs`; the fingerprint and case range of `state.json`; the folder's \
         `sweep.toml` byte for byte; the writing version).\n",
    );
}

/// The trace CSV of `simulate --out` (`model::trace::TRACE_COLUMNS`).
fn trace_section(s: &mut String) {
    s.push_str("\n## Trace CSV (`simulate --out`)\n\n");
    s.push_str(
        "A header line, then one line per traced step (every `--every`-th); numbers in shortest \
         round-trip form. The anti-windup columns come last, and only for a case with integral \
         action (`i_gain_a_per_m_s > 0`) on the CPU path (the GPU kernel's trace has no \
         integrator state). `rotorsweep plot` reads both forms.\n\n",
    );
    s.push_str(
        "| column | unit | meaning | with integral action only |\n| --- | --- | --- | --- |\n",
    );
    for c in model::trace::TRACE_COLUMNS.iter() {
        s.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            c.name,
            c.unit,
            cell(&model::trace::column_doc(c)),
            if c.integral { "yes" } else { "" }
        ));
    }
}

fn sweep_file_section(s: &mut String) {
    s.push_str("## Sweep files (TOML)\n\n");
    s.push_str(
        "Top-level keys come before the first table (in TOML a key after `[base]` belongs to \
         `[base]`). Unknown keys are errors naming the file, line and key.\n\n",
    );
    s.push_str("| key | type | default | meaning |\n| --- | --- | --- | --- |\n");
    for k in TOP_LEVEL {
        let (_, t, d, m) = TOP_LEVEL_DOCS
            .iter()
            .find(|x| x.0 == k)
            .expect("every top-level key documented");
        s.push_str(&format!(
            "| `{k}` | {t} | {} | {} |\n",
            fill(d),
            cell(&fill(m))
        ));
    }
    s.push_str(
        "\n`[base]`: any case parameter below, as `name = value`; the others keep their \
         defaults.\n\n`[[axis]]` (one table per swept parameter; exactly one of range, values, \
         random):\n\n| key | meaning |\n| --- | --- |\n",
    );
    for (k, m) in AXIS_DOCS {
        s.push_str(&format!("| `{k}` | {} |\n", cell(m)));
    }
    s.push('\n');
}

fn params_section(s: &mut String) {
    s.push_str("## Case parameters\n\n");
    s.push_str(
        "Each name is a `[base]` key, an `[[axis]] param`, a `cases.csv` column (holding the \
         resolved value, defaults filled in) and, as the flag shown, an option of `simulate` \
         and `linear`. Values must be finite; the range is checked before anything runs, and an \
         error names the parameter (the command line adds its flag, a sweep the file, line and \
         case) and what is allowed.\n\n",
    );
    s.push_str("| name | flag | kind | unit | default | allowed | why | meaning |\n");
    s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for p in PARAMS {
        let words = |w: &[&str]| {
            w.iter()
                .map(|x| format!("`{x}`"))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let allowed = match p.kind {
            Kind::Material => "`ja`, `linear`".to_string(),
            Kind::Word(w) => words(w),
            Kind::NumberOr(w) => format!("{} or {}", p.limit.allowed(), words(w)),
            Kind::Number | Kind::Whole => p.limit.allowed(),
        };
        s.push_str(&format!(
            "| `{}` | `{}` | {} | {} | {} | {} | {} | {} |\n",
            p.name,
            p.flag,
            p.kind.name(),
            p.unit,
            cell(p.default),
            cell(&allowed),
            cell(p.limit.why),
            cell(p.doc)
        ));
    }
    s.push_str(
        "\nRules between parameters: `i_sat_a >= i0_a` (the error names the one not at its \
         default); `clearance_m <= g0_m` (an explicit `clearance_m` wins over the default \
         g0_m - 10e-6 and stays fixed while `g0_m` varies; the default must itself be in \
         `clearance_m`'s range, so g0_m > 1.01e-5 without an explicit `clearance_m`); \
         `t_step_s < t_end_s`; `t_end_s` and `t_step_s` whole numbers of `dt_s` (within 1e-6), \
         at most 2^31 steps; at most one ring hop per step (n_cells rpm dt_s / 60 < 1); \
         `dt_s <= 2.785 tau_d_s` (the derivative filter's RK4 stability limit; the error names \
         the one not at its default).\n\n",
    );
    s.push_str(
        "A parameter no case would read is refused (exit 2, naming the flag or the key and its \
         line, and how to make it act), not ignored: a refusal rather than a warning, because \
         each has a valid spelling that says what runs. The command line checks the case \
         given, a sweep file every case (a value of an axis, else `[base]`; a parameter drawn \
         by `[uncertain]` counts as possibly > 0):\n\n",
    );
    for p in PARAMS {
        if let Some(n) = p.needs {
            s.push_str(&format!(
                "- `{}` acts only with `{}` ({})\n",
                p.name,
                cell(&n.when.key_words()),
                cell(n.why)
            ));
        }
    }
    s.push('\n');
}

fn columns_section(s: &mut String) {
    s.push_str("## `cases.csv`\n\n");
    s.push_str(
        "A header line, then one line per case in case order; comma-separated, never quoted; \
         numbers in shortest round-trip form, `NaN` for not-a-number. Reproducible byte for \
         byte (no wall time). Columns, in order:\n\n",
    );
    s.push_str("| # | column | unit | meaning |\n| --- | --- | --- | --- |\n");
    let header = columns::header();
    for (k, name) in header.iter().enumerate() {
        let (unit, meaning) = column_doc(name).expect("every column documented");
        s.push_str(&format!(
            "| {} | `{name}` | {unit} | {} |\n",
            k + 1,
            cell(&meaning)
        ));
    }
    s.push_str(&format!(
        "\nThe parameters from `{}` on were added after the format was fixed (issue 8): their \
         columns come after the linear columns, so older columns keep their positions; the \
         parameters from `{}` on and the metric `{}` (the sensor and amplifier chain, issue 14, \
         MODEL.md §3b) come after the shell columns for the same reason; the parameters from \
         `{}` on and the metrics from `{}` on (controller elements, backup bearings and losses, \
         issues 24-26, MODEL.md §3c, §11, §12) come last, so a row of an older file is a prefix \
         of the new one.\n\n",
        PARAMS[CASE_BLOCK].name,
        PARAMS[model::case::params::SHELL_BLOCK].name,
        METRIC_NAMES[METRIC_BLOCK],
        PARAMS[model::case::params::LATE_BLOCK].name,
        METRIC_NAMES[model::metrics::LATE_METRIC_BLOCK],
    ));
    s.push_str(&format!(
        "`map_<p1>__<p2>.csv`: one row per (p1, p2) grid cell, p1 slowest: `p1,p2,outcome,` \
         and the metric columns `{}` .. `{}` of the worst case over \
         the other axes (highest outcome touchdown > diverged > unsettled > stable, then the \
         largest max(peak_orbit_a_m, peak_orbit_b_m), NaN largest, then the first case), as \
         written in `cases.csv`.\n\n",
        METRIC_NAMES[0],
        METRIC_NAMES[METRIC_NAMES.len() - 1],
    ));
}

/// (unit, meaning) of `cases.csv` column `name`.
pub fn column_doc(name: &str) -> Option<(String, String)> {
    match name {
        "case_id" => return Some(("-".into(), "Case index, 0-based, in case order".into())),
        "scenario" => return Some(("-".into(), scenario_names())),
        _ => {}
    }
    if let Some(p) = model::case::params::spec(name) {
        return Some((p.unit.into(), format!("Parameter (resolved): {}", p.doc)));
    }
    if let Some(m) = model::metrics::spec(name) {
        return Some((m.unit.into(), m.doc.into()));
    }
    DERIVED_DOCS
        .iter()
        .chain(RESULT_DOCS.iter())
        .chain(LATER_DOCS.iter())
        .find(|d| d.0 == name)
        .map(|d| (d.1.into(), d.2.into()))
}

fn summary_section(s: &mut String) {
    s.push_str("## `summary.json`\n\n");
    s.push_str(
        "Written last (its presence marks a finished run; shards write their own, `merge` \
         the joined one). Equal runs give equal files except `timing`.\n\n",
    );
    s.push_str("| key | meaning |\n| --- | --- |\n");
    for (k, m) in SUMMARY_DOCS {
        s.push_str(&format!("| `{k}` | {} |\n", cell(&fill(m))));
    }
    s.push_str(
        "\n`state.json` (written before the first case; what `--resume` and `merge` check): \
         `fingerprint`, `n_cases`, `shard`, `first_case`, `end_case` as above.\n",
    );
}
