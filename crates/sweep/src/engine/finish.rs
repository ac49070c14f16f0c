//! The end of a run: the finished `cases.csv` read once into counts and maps, then the maps,
//! `designs.csv` and `summary.json` written.

use super::super::folder::{
    self, CASES_FILE, CasesReader, Counts, State, Summary, SweepNames, Timing,
};
use super::super::map::{self, MapAcc};
use super::super::plan::Plan;
use model::backend::BackendInfo;
use model::error::Error;
use model::output::write_atomic;
use std::path::Path;

/// Reads the finished `cases.csv` of `out` once: counts per outcome and the maps (when the
/// folder holds the whole sweep), then writes the maps and `summary.json`.
pub fn finish(
    plan: &Plan,
    state: &State,
    case_steps: u64,
    out: &Path,
    sweep_file: &str,
    info: &BackendInfo,
    timing: Timing,
) -> Result<Summary, Error> {
    let cases_path = out.join(CASES_FILE);
    let mut rd = CasesReader::open(&cases_path)?;
    let whole = state.first_case == 0 && state.end_case == plan.n_cases;
    let mut maps: Vec<MapAcc> = if whole {
        let header = rd.header()?;
        plan.maps
            .iter()
            .map(|&(a1, a2)| MapAcc::new(plan, a1, a2, header))
            .collect::<Result<_, _>>()?
    } else {
        Vec::new()
    };
    let mut counts = Counts::default();
    map::reduce(plan, &mut rd, state.first_case, &mut maps, |_, o| {
        counts.add(o)
    })?;
    let rows = rd.rows();
    if rows != state.end_case - state.first_case || rd.partial_tail() {
        return Err(Error::Input(format!(
            "{}: {rows} complete rows, expected {}",
            cases_path.display(),
            state.end_case - state.first_case
        )));
    }
    if whole && plan.uncertain.is_some() {
        // the designs.csv hook (issue 12): one row per design point, from the whole cases.csv
        let mut rd = CasesReader::open(&cases_path)?;
        let text = super::super::designs::designs_csv(plan, &mut rd)?;
        write_atomic(out.join("designs.csv"), text.as_bytes())?;
    }
    let mut map_files = Vec::new();
    for m in &maps {
        let name = m.file_name();
        write_atomic(out.join(&name), m.csv().as_bytes())?;
        map_files.push(name);
    }
    let sweep = SweepNames {
        name: &plan.name,
        sweep_file,
        scenario: plan.scenario.name(),
        combine: plan.combine.name(),
    };
    let summary = Summary::new(sweep, state, case_steps, counts, map_files, info, timing);
    folder::write_summary(out, &summary)?;
    Ok(summary)
}
