//! The `[optimize]` section of the generated reference page docs/FORMATS.md: its keys, the
//! variable keys, the columns an optimisation appends to `cases.csv`, and the columns of
//! `candidates.csv` and `history.csv` (whose headers [`super::run`] builds from
//! [`CANDIDATE_DOCS`] and [`HISTORY_DOCS`]).

/// `[optimize]` keys: (key, default, meaning).
pub(crate) const OPTIMIZE_KEYS: [(&str, &str, &str); 10] = [
    (
        "minimize",
        "(one of the two)",
        "The objective column to minimise: a numeric `cases.csv` column the sweep fills (a `worst_*` one needs `linear_speed_range`); with `[uncertain]` a numeric `designs.csv` column (`p_feasible_lo`, `max_current_a_p95`, ...)",
    ),
    ("maximize", "(one of the two)", "The same, maximised"),
    (
        "method",
        "`\"cmaes\"`",
        "`\"cmaes\"` (CMA-ES, Hansen 2016, reflection at the bounds) or `\"lhs\"` (one Latin hypercube of the whole budget, run in generations: the baseline)",
    ),
    (
        "budget",
        "(this or generations)",
        "Cases in all, `[uncertain]` samples included: ⌊budget / (population · samples)⌋ generations; at least one generation",
    ),
    (
        "generations",
        "(this or budget)",
        "The budget as generations (>= 1): generations · population · samples cases",
    ),
    ("seed", "1", "Seed of the search's random numbers (whole)"),
    (
        "population",
        "4 + ⌊3 ln n⌋",
        "Candidates a generation (>= 2), n = the number of variables",
    ),
    (
        "sigma0",
        "0.3",
        "CMA-ES's initial step, a fraction of each normalised range, in (0, 1]",
    ),
    (
        "tol_x",
        "0.001",
        "CMA-ES stops (\"converged\") once σ·√(max eig C) < tol_x, in (0, 1]",
    ),
    (
        "variable",
        "(at least one)",
        "`[[optimize.variable]]` tables, at most 12: `param` (a number or whole-number parameter of the table, not in `[base]`, `[uncertain]` or an axis), `min` < `max` (finite), `log = true` to search log(x) (min > 0); whole numbers are rounded",
    ),
];

/// Columns an optimisation appends to `cases.csv`: (name, meaning).
pub(crate) const APPENDED_DOCS: [(&str, &str); 3] = [
    (
        "generation",
        "The generation of the case's candidate (0 first)",
    ),
    ("candidate", "The candidate's index in its generation"),
    (
        "sample",
        "With `[uncertain]` only: the sample, drawn as sample s of a tolerance study",
    ),
];

/// Columns of `candidates.csv` (the variables' columns come after `candidate`): (name,
/// meaning).
pub(crate) const CANDIDATE_DOCS: [(&str, &str); 6] = [
    ("generation", "The generation"),
    (
        "candidate",
        "The candidate's index in it (then one column per variable, its value as run)",
    ),
    ("objective", "The objective's value (NaN when not a number)"),
    (
        "feasible",
        "No touchdown, every constraint held and the objective a number (with `[uncertain]`: the objective a number)",
    ),
    (
        "violation",
        "0 when feasible, else 1 per touchdown, NaN objective, NaN metric or failed outcome/zone list, plus each bound's excess / |bound|",
    ),
    (
        "rank",
        "Its rank in its generation (0 best): feasible by objective, then infeasible by violation",
    ),
];

/// Columns of `history.csv`: (name, meaning).
pub(crate) const HISTORY_DOCS: [(&str, &str); 7] = [
    ("generation", "The generation"),
    ("evaluations", "Cases run up to and including it"),
    ("best", "Best feasible objective so far (NaN while none)"),
    ("gen_best", "Best feasible objective of the generation"),
    ("median", "Median of the generation's feasible objectives"),
    (
        "sigma",
        "CMA-ES's spread σ·√(max eig C) after the generation's update, in normalised units (NaN for lhs)",
    ),
    (
        "feasible_fraction",
        "Fraction of the generation's candidates that are feasible",
    ),
];

/// A Markdown table cell: no `|`.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// A two-column table of `rows` under `title`.
fn table(s: &mut String, title: &str, rows: &[(&str, &str)]) {
    s.push_str(&format!(
        "\n{title}\n\n| column | meaning |\n| --- | --- |\n"
    ));
    for (k, m) in rows {
        s.push_str(&format!("| `{k}` | {} |\n", cell(m)));
    }
}

/// The section of docs/FORMATS.md.
pub(crate) fn formats_section(s: &mut String) {
    s.push_str("\n## `[optimize]`: design optimisation\n\n");
    s.push_str(
        "Method, ranking, budget and the output folder: docs/OPTIMIZE.md. A sweep with \
         `[optimize]` (no `[[axis]]`, no `[refine]`) runs generations of candidates, each \
         generation one batch; `[[constraint]]` and `[uncertain]` apply per candidate.\n\n\
         | key | default | meaning |\n| --- | --- | --- |\n",
    );
    for (k, d, m) in OPTIMIZE_KEYS {
        s.push_str(&format!("| `{k}` | {} | {} |\n", cell(d), cell(m)));
    }
    table(
        s,
        "Columns appended to every `cases.csv` row of an optimisation:",
        &APPENDED_DOCS,
    );
    table(
        s,
        "`candidates.csv`, one row per candidate in run order:",
        &CANDIDATE_DOCS,
    );
    table(s, "`history.csv`, one row per generation:", &HISTORY_DOCS);
    s.push_str(
        "\n`best.toml`: a plain sweep file that reruns the best candidate (the least violating \
         one when none is feasible): the sweep file without `[optimize]`, named \
         `<name>_best`, the variables in `[base]`, `[uncertain]` and constraints kept. \
         `summary.json` adds `optimize`: method, objective, direction, variables, budget, \
         population, generations, cases_run, stopped (`converged` or `budget`), \
         feasible_found, best (variable -> value), best_objective, best_candidate \
         ([generation, candidate]), cases_to_best.\n",
    );
}
