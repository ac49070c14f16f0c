//! The `[refine]` section of the generated reference page docs/FORMATS.md: its keys, the
//! columns a refined sweep appends to `cases.csv` and the columns of `boundary_<axis>.csv`
//! (whose header [`crate::refine::bisect::boundary_header`] is built from [`BOUNDARY_1D_DOCS`]).

/// `[refine]` keys: (key, default, meaning).
pub(crate) const REFINE_KEYS: [(&str, &str, &str); 6] = [
    (
        "axes",
        "the first pair of `maps`",
        "Two `range` axes of the grid (`steps >= 2`): a map refinement; or one: a 1-D bisection along it on every line (one line per value of the other axes; its range must not contain 0)",
    ),
    (
        "levels",
        "(required, map)",
        "Map only: the finest level L; a level-0 axis of n points becomes (n - 1)·2^L + 1 points; the finest grid must fit in u32 indices and hold at most 2^24 points",
    ),
    (
        "min_level",
        "0",
        "Map only: every cell is split down to this level (<= levels), whatever its corners",
    ),
    (
        "rel_tol",
        "0.001",
        "1-D only: a bracket is done when |x_hi - x_lo| / min(|x_lo|, |x_hi|) <= rel_tol, in (0, 1)",
    ),
    (
        "budget",
        "the dense finest grid (map), every level's midpoints (1-D)",
        "Most cases in all; a batch that would pass it is not run",
    ),
    (
        "on",
        "(required)",
        "Criteria: `\"outcome\"` and/or `{ metric = \"COLUMN\", threshold = X }` on a numeric `cases.csv` column (a linear-analysis one needs `linear = true`); a cell or bracket is refined where they disagree",
    ),
];

/// Columns a refined sweep appends to `cases.csv`: (name, meaning).
pub(crate) const APPENDED_DOCS: [(&str, &str); 3] = [
    (
        "level",
        "The point's level: the coarsest level whose grid holds it (0 for the sweep's own points)",
    ),
    (
        "fine_i",
        "Index on the finest grid along the first refine axis (1-D: along the line)",
    ),
    (
        "fine_j",
        "Map only: index on the finest grid along the second refine axis",
    ),
];

/// Columns of `boundary_<axis>.csv` (after one column per other axis, the line's values):
/// (name, meaning); `AXIS` stands for the refine axis.
pub(crate) const BOUNDARY_1D_DOCS: [(&str, &str); 10] = [
    ("criterion", "`outcome` or the criterion's column"),
    (
        "crossing",
        "Number of the bracket among this line's and criterion's, in axis order (one per level-0 cell whose ends differ)",
    ),
    ("AXIS_lo", "Lower end of the bracket (axis units)"),
    ("AXIS_hi", "Upper end of the bracket (axis units)"),
    (
        "at_lo",
        "The criterion's field at the lower end: the outcome, or the column as in `cases.csv`",
    ),
    ("at_hi", "The same at the upper end"),
    (
        "rel_width",
        "|AXIS_hi - AXIS_lo| / min(|AXIS_lo|, |AXIS_hi|)",
    ),
    (
        "converged",
        "`true` when rel_width <= rel_tol, `false` when the budget stopped it",
    ),
    ("lo_case", "`case_id` of the lower end in `cases.csv`"),
    ("hi_case", "`case_id` of the upper end"),
];

/// A Markdown table cell: no `|`.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The section of docs/FORMATS.md.
pub(crate) fn formats_section(s: &mut String) {
    s.push_str("\n## `[refine]`: adaptive maps and 1-D bisection\n\n");
    s.push_str(
        "Rules, batches and the output folder: docs/REFINE.md. A sweep with `[refine]` \
         (grid sweeps only) runs the level-0 grid, then batches of new points where the \
         criteria disagree.\n\n| key | default | meaning |\n| --- | --- | --- |\n",
    );
    for (k, d, m) in REFINE_KEYS {
        s.push_str(&format!("| `{k}` | {} | {} |\n", cell(d), cell(m)));
    }
    s.push_str("\nColumns appended to every `cases.csv` row of a refined sweep:\n\n");
    s.push_str("| column | meaning |\n| --- | --- |\n");
    for (k, m) in APPENDED_DOCS {
        s.push_str(&format!("| `{k}` | {} |\n", cell(m)));
    }
    s.push_str(
        "\n`boundary_<AXIS>.csv` of a 1-D refinement (and the output of `rotorsweep \
         boundary`), one row per bracket, after a column per other axis:\n\n\
         | column | meaning |\n| --- | --- |\n",
    );
    for (k, m) in BOUNDARY_1D_DOCS {
        s.push_str(&format!("| `{k}` | {} |\n", cell(m)));
    }
    s.push('\n');
}
