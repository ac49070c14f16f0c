//! The paper sweeps' `cases.csv` in memory (the one reader, [`sweep::cases::Table`]),
//! and the REPORT.md writer.

use model::backend::BackendInfo;
pub use sweep::cases::Table;

/// One row of the verdict table.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// Paper section, equation, table or figure.
    pub source: String,
    /// What the paper says.
    pub paper: String,
    /// What rotorsweep measured.
    pub measured: String,
    /// Whether they agree (None: a comparison the paper could not make).
    pub agrees: Option<bool>,
    /// The picture that shows it (file name in the output folder), if any.
    pub picture: String,
}

/// REPORT.md: the verdict table, what ran, and the pictures.
pub fn report(v: &[Verdict], info: &BackendInfo, pictures: &[String]) -> String {
    let agreed = v.iter().filter(|x| x.agrees == Some(true)).count();
    let judged = v.iter().filter(|x| x.agrees.is_some()).count();
    let mut s = String::new();
    s.push_str("# rotorsweep reproduces the seed paper\n\n");
    s.push_str(
        "Paper: *Analysis of a Shaftless Semi-Hard Magnetic Material Flywheel on Radial Hysteresis \
         Self-Bearing Drives* (the seed). Model: docs/MODEL.md of the rotorsweep repository, which \
         fixes the paper's open choices and corrects its misprints. Written by `rotorsweep paper`.\n\n",
    );
    s.push_str(&format!(
        "Sweeps ran on: {} {} ({}, {}); traces and the linear analysis on the CPU (f64). \
         rotorsweep {} (git {}).\n\n",
        info.backend,
        info.precision,
        info.adapter,
        info.device_type,
        env!("CARGO_PKG_VERSION"),
        sweep::GIT_REVISION
    ));
    s.push_str(&format!("**{agreed} of {judged} paper statements agree.** Rows marked \"new\" are comparisons the paper could not make; \"shown\" marks a figure the paper gives without a number to compare.\n\n"));
    s.push_str("| source | the paper says | rotorsweep measured | agrees | picture |\n| --- | --- | --- | --- | --- |\n");
    for x in v {
        let a = match x.agrees {
            Some(true) => "yes",
            Some(false) => "**no**",
            None if x.source.starts_with("Beyond the paper") => "new",
            None => "shown",
        };
        let pic = if x.picture.is_empty() {
            String::new()
        } else {
            format!("[{0}]({0})", x.picture)
        };
        // a '|' inside a cell would end it
        let cell = |t: &str| t.replace('|', "\\|");
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            cell(&x.source),
            cell(&x.paper),
            cell(&x.measured),
            a,
            pic
        ));
    }
    s.push_str("\n## Pictures\n\n");
    for p in pictures.iter().filter(|p| p.ends_with(".png")) {
        s.push_str(&format!("![{p}]({p})\n\n"));
    }
    s.push_str(
        "## Notes\n\n- eq. (10) with h = 0.6 m gives 10.04 Wh/kg; the paper's 9.8 Wh/kg is 600 Wh divided \
         by 61.2 kg (the kinetic energy at 18,000 rpm with h = 0.6 m is 614.7 Wh). Both are reported.\n\
         - I_t uses the corrected eq. (9) of docs/MODEL.md §1 (the printed one gives 1.08 kg m^2).\n\
         - Folders: `paper_step/`, `paper_unbalance/`, `paper_gains_16/`, `paper_beta_gains/` hold each \
         sweep's `cases.csv`, `summary.json` and maps; `trace_*.csv` the traced cases.\n",
    );
    s
}
