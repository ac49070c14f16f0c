//! The paper sweeps' `cases.csv` in memory (the one reader, [`sweep::cases::Table`]),
//! and the REPORT.md writer with its verdict scale ([`Level`], the rule in [`RULE`]).
//!
//! REPORT.md has two tables: the paper's statements (each judged on the scale, the counts
//! line above it) and, below, the rows beyond the paper (sources starting with
//! [`BEYOND`]), which are not counted among the paper's rows.

use model::backend::BackendInfo;
pub use sweep::cases::Table;

/// The source prefix of a row beyond the paper (a comparison the paper could not make); such
/// rows go in REPORT.md's second table and are not counted.
pub const BEYOND: &str = "Beyond the paper";

/// The verdict scale, written at the top of REPORT.md.
pub const RULE: &str = "**How rows are judged.** *agrees*: every compared number is within \
the tolerance the row states and the statement holds as worded. *partly agrees*: it holds for \
some of the compared points or quantities and not for others; the row says which. *differs*: it \
fails for every compared point, or for the main quantity of the statement. *not comparable*: \
the paper's basis differs from ours (e.g. its 3-D FE against our ring model with an assumed \
Young's modulus), so what we compute does not judge the paper; the row still gives our \
numbers and what they would say. *shown*: a figure the paper gives without a number to compare. \
Rows beyond the paper are in their own table below and are not counted.";

/// A number for people: the one formatter of every command's printed numbers, here for
/// REPORT.md.
pub use model::util::sig;

/// How a row's measurement compares with the paper's statement ([`RULE`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Every compared number within the stated tolerance; the statement holds as worded.
    Agrees,
    /// Holds for some of the compared points or quantities (the row says which).
    Partly,
    /// Fails for all compared points, or for the main quantity.
    Differs,
    /// The paper's basis differs from ours (e.g. 3-D FE vs our ring model with an assumed E).
    NotComparable,
    /// A figure the paper gives without a number to compare.
    Shown,
    /// Beyond the paper: nothing of the paper to compare with.
    New,
}

impl Level {
    /// Every level, in the order of the counts line.
    pub const ALL: [Level; 6] = [
        Level::Agrees,
        Level::Partly,
        Level::Differs,
        Level::NotComparable,
        Level::Shown,
        Level::New,
    ];

    /// The level as REPORT.md and stdout write it.
    pub fn name(self) -> &'static str {
        match self {
            Level::Agrees => "agrees",
            Level::Partly => "partly agrees",
            Level::Differs => "differs",
            Level::NotComparable => "not comparable",
            Level::Shown => "shown",
            Level::New => "new",
        }
    }

    /// The level of a statement judged on several points: `held` of `of` hold (agrees when
    /// all, differs when none, else partly).
    pub fn of_count(held: usize, of: usize) -> Level {
        if of > 0 && held == of {
            Level::Agrees
        } else if held == 0 {
            Level::Differs
        } else {
            Level::Partly
        }
    }

    /// Agrees when `holds`, else differs.
    pub fn holds(holds: bool) -> Level {
        if holds { Level::Agrees } else { Level::Differs }
    }
}

/// One row of the verdict table.
#[derive(Debug, Clone)]
pub struct Verdict {
    /// Paper section, equation, table or figure ([`BEYOND`] first for a row beyond the paper).
    pub source: String,
    /// What the paper says.
    pub paper: String,
    /// What rotorsweep measured.
    pub measured: String,
    /// How they compare ([`Level`]; [`Level::New`] for a comparison the paper could not make).
    pub level: Level,
    /// The picture that shows it (file name in the output folder), if any.
    pub picture: String,
    /// The numbers the row computes itself (not read from a file the run wrote), as
    /// [`NUMBERS_CSV`] lists them; empty when every number of the row is in a file it names.
    pub numbers: Vec<Cited>,
}

/// The file of the numbers REPORT.md's rows compute themselves (the stress curve's peak, the
/// loop's B_r and H_c, the linear model at the design point, the shell modes): one line per
/// number, `row,quantity,value,unit`, the value at full precision in the unit the row prints.
pub const NUMBERS_CSV: &str = "report_numbers.csv";

/// One number a row cites ([`NUMBERS_CSV`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Cited {
    /// What it is.
    pub quantity: String,
    /// Its value: a number in the shortest round-trip form, or a word (an ISO zone).
    pub value: String,
    /// Its unit as the row prints it (`-` for none).
    pub unit: &'static str,
}

/// The numbers of one row, recorded where the row's text formats them, so the text and
/// [`NUMBERS_CSV`] cannot disagree.
#[derive(Debug, Default)]
pub struct Numbers(Vec<Cited>);

/// How [`Numbers::styled`] prints a number.
#[derive(Debug, Clone, Copy)]
pub enum Style {
    /// This many decimals (`586.7`).
    Fixed(usize),
    /// This many decimals, the sign always written (`+1.87`).
    Signed(usize),
    /// Scientific notation with this many decimals (`5.2e-5`).
    Sci(usize),
    /// [`sig`]: 6 significant digits (`11817.4`).
    Sig,
}

impl Numbers {
    /// Records `value` (in `unit`, as the row prints it) and returns it with `decimals` decimals.
    pub fn num(
        &mut self,
        quantity: &str,
        value: f64,
        unit: &'static str,
        decimals: usize,
    ) -> String {
        self.styled(quantity, value, unit, Style::Fixed(decimals))
    }

    /// Records `value` (in `unit`, as the row prints it) and returns it printed in `style`.
    pub fn styled(
        &mut self,
        quantity: &str,
        value: f64,
        unit: &'static str,
        style: Style,
    ) -> String {
        self.record(quantity, model::util::fmt_f64(value), unit);
        match style {
            Style::Fixed(d) => format!("{value:.d$}"),
            Style::Signed(d) => format!("{value:+.d$}"),
            Style::Sci(d) => format!("{value:.d$e}"),
            Style::Sig => sig(value),
        }
    }

    fn record(&mut self, quantity: &str, value: String, unit: &'static str) -> String {
        self.0.push(Cited {
            quantity: quantity.into(),
            value: value.clone(),
            unit,
        });
        value
    }

    /// Records a count and returns it.
    pub fn count(&mut self, quantity: &str, value: usize) -> String {
        self.record(quantity, value.to_string(), "-")
    }

    /// Records a value that is a word (an ISO 14839-3 zone) and returns it.
    pub fn word(&mut self, quantity: &str, value: &str) -> String {
        self.record(quantity, value.into(), "-")
    }

    /// The recorded numbers, in the order the row prints them.
    pub fn done(self) -> Vec<Cited> {
        self.0
    }
}

/// [`NUMBERS_CSV`]'s text: the header and one line per number of every row, in row order.
pub fn numbers_csv(v: &[Verdict]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut rows = vec![["row", "quantity", "value", "unit"].map(String::from)];
    for x in v {
        for n in &x.numbers {
            rows.push([
                x.source.clone(),
                n.quantity.clone(),
                n.value.clone(),
                n.unit.to_string(),
            ]);
        }
    }
    for r in rows {
        w.write_record(&r).expect("a record into memory");
    }
    String::from_utf8(w.into_inner().expect("a buffer in memory")).expect("UTF-8 cells")
}

impl Verdict {
    /// Whether the row is beyond the paper (REPORT.md's second table, not counted).
    pub fn beyond(&self) -> bool {
        self.source.starts_with(BEYOND)
    }
}

/// How many of the paper's rows (not those beyond it) are at each level, in [`Level::ALL`]
/// order, levels with no row left out.
pub fn counts(v: &[Verdict]) -> Vec<(Level, usize)> {
    Level::ALL
        .iter()
        .map(|&l| (l, v.iter().filter(|x| !x.beyond() && x.level == l).count()))
        .filter(|&(_, n)| n > 0)
        .collect()
}

/// The counts line: "26 paper statements: 15 agree, 4 partly agree, ...".
pub fn counts_line(v: &[Verdict]) -> String {
    let n = v.iter().filter(|x| !x.beyond()).count();
    let parts: Vec<String> = counts(v)
        .into_iter()
        .map(|(l, k)| {
            let word = match l {
                Level::Agrees => "agree",
                Level::Partly => "partly agree",
                Level::Differs => "differ",
                other => other.name(),
            };
            format!("{k} {word}")
        })
        .collect();
    format!("{n} paper statements: {}", parts.join(", "))
}

/// One markdown table of `rows` with the level column headed `level`.
fn table(rows: &[&Verdict], level: &str) -> String {
    let mut s = format!(
        "| source | the paper says | rotorsweep measured | {level} | picture |\n| --- | --- | --- | --- | --- |\n"
    );
    // a '|' inside a cell would end it
    let cell = |t: &str| t.replace('|', "\\|");
    for x in rows {
        let a = match x.level {
            Level::Differs | Level::Partly => format!("**{}**", x.level.name()),
            l => l.name().to_string(),
        };
        let pic = if x.picture.is_empty() {
            String::new()
        } else {
            format!("[{0}]({0})", x.picture)
        };
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} |\n",
            cell(&x.source),
            cell(&x.paper),
            cell(&x.measured),
            a,
            pic
        ));
    }
    s
}

/// REPORT.md: the rule, the paper's verdict table, the rows beyond the paper, what ran, and
/// the pictures.
pub fn report(v: &[Verdict], info: &BackendInfo, pictures: &[String]) -> String {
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
    s.push_str(RULE);
    s.push_str("\n\n");
    s.push_str(&format!("**{}.**\n\n", counts_line(v)));
    let (paper, beyond): (Vec<&Verdict>, Vec<&Verdict>) = v.iter().partition(|x| !x.beyond());
    s.push_str(&table(&paper, "verdict"));
    if !beyond.is_empty() {
        s.push_str(&format!(
            "\n## Beyond the paper\n\nComparisons the paper could not make ({} rows, not counted above); \"new\" marks a row with nothing of the paper to judge.\n\n",
            beyond.len()
        ));
        s.push_str(&table(&beyond, "result"));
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
         sweep's `cases.csv`, `summary.json` and maps; `trace_*.csv` the traced cases.\n\
         - Every number a row cites is in the file it names: `design_point.csv` (Sec. 3.1), \
         `trace_step_metrics.csv` and `trace_unbalance_metrics.csv` (the traced cases' metrics and \
         timings), `fig13_steady_state.csv` (Fig. 13, force by force), \
         `realistic_gains/ideal_chain_map.csv` and `realistic_gains/design_gain_margin.csv`, \
         `report_numbers.csv` (what the rows compute themselves: the stress peak, the loop's B_r \
         and H_c, the linear model at the design point, the shell modes), or a sweep's \
         `cases.csv`.\n",
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(source: &str, level: Level) -> Verdict {
        Verdict {
            source: source.into(),
            paper: "p".into(),
            measured: "m".into(),
            level,
            picture: String::new(),
            numbers: Vec::new(),
        }
    }

    /// The point rule: all -> agrees, none -> differs, some -> partly.
    #[test]
    fn counted_points_reach_each_level() {
        assert_eq!(Level::of_count(6, 6), Level::Agrees);
        assert_eq!(Level::of_count(5, 6), Level::Partly);
        assert_eq!(Level::of_count(0, 6), Level::Differs);
        assert_eq!(Level::of_count(0, 0), Level::Differs);
        assert_eq!(Level::holds(true), Level::Agrees);
        assert_eq!(Level::holds(false), Level::Differs);
    }

    /// REPORT.md: the rule on top, the counts of the paper's rows only, every level written,
    /// and the rows beyond the paper in their own table below the paper's.
    #[test]
    fn report_counts_paper_rows_and_separates_beyond() {
        let v = vec![
            row("Table 4: a", Level::Agrees),
            row("Table 4: b", Level::Agrees),
            row("Fig. 13a: c", Level::Partly),
            row("eq. (10): d", Level::Differs),
            row("Sec. 3.2: e", Level::NotComparable),
            row("Fig. 9: f", Level::Shown),
            row("Beyond the paper: g", Level::New),
            row("Beyond the paper: h", Level::Agrees),
        ];
        let line = counts_line(&v);
        println!("{line}");
        assert_eq!(
            line,
            "6 paper statements: 2 agree, 1 partly agree, 1 differ, 1 not comparable, 1 shown"
        );
        let info = BackendInfo::new("cpu", "f64", "host", "host", 1);
        let r = report(&v, &info, &[]);
        println!("{r}");
        assert!(r.contains("**How rows are judged.** *agrees*"));
        assert!(r.contains(&format!("**{line}.**")));
        let paper_at = r.find("| Table 4: a |").unwrap();
        let beyond_head = r.find("## Beyond the paper").unwrap();
        assert!(paper_at < beyond_head && r.find("| Beyond the paper: g |").unwrap() > beyond_head);
        assert!(r.find("| Fig. 9: f |").unwrap() < beyond_head);
        for cell in [
            "| agrees |",
            "| **partly agrees** |",
            "| **differs** |",
            "| not comparable |",
            "| shown |",
            "| new |",
        ] {
            assert!(r.contains(cell), "{cell}");
        }
        assert!(r[beyond_head..].contains("| Beyond the paper: h | p | m | agrees |"));
    }
}
