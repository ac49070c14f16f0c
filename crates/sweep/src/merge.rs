//! `merge`: joins the output folders of the shards of one sweep into the folder an unsharded
//! run writes: `cases.csv` and the maps byte for byte, `summary.json` equal except its
//! `timing` (summed over the shards).
//!
//! Shard contract: every input folder holds a finished run (`summary.json` present) of the same
//! sweep (same fingerprint and case count), no other process is writing it, its rows all pass
//! their checksums, the same path (backend, precision, adapter) ran every shard unless
//! `--allow-mixed`, and their case ranges tile [0, n_cases) exactly.
//!
//! A refined sweep's shards (each a block of lines of a 1-D bisection or of slices of a map,
//! its own row numbering) are merged by replaying the unsharded refinement ([`merge_refined`]).
//!
//! The merged folder is built in a temporary folder beside `--out` and renamed into place only
//! when complete, so a refused or failed merge leaves no `--out` behind.

use crate::engine::{self, Shard};
use crate::folder::{
    CASES_FILE, CasesWriter, RunPath, SUMS_FILE, SWEEP_FILE, State, Summary, Timing, check_rows,
    data_lines, read_state, read_summary, write_state, write_sweep_file,
};
use crate::{columns, file, refine};
use model::backend::BackendInfo;
use model::error::Error;
use model::output::DirLock;
use std::path::{Path, PathBuf};

fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

/// Removes the temporary merge folder unless the merge completed.
struct TempDir(Option<PathBuf>);

impl Drop for TempDir {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = std::fs::remove_dir_all(p);
        }
    }
}

/// A shard folder: its `state.json`, `summary.json` and path.
type ShardDir<'a> = (State, Summary, &'a PathBuf);

/// Merges `dirs` into `out`; returns the merged summary.
pub fn merge(dirs: &[PathBuf], out: &Path, allow_mixed: bool) -> Result<Summary, Error> {
    if dirs.is_empty() {
        return Err(Error::Input("merge: give at least one shard folder".into()));
    }
    // Held to the end: no shard may change while it is read.
    let _shard_locks = dirs
        .iter()
        .map(|d| DirLock::acquire_existing(d))
        .collect::<Result<Vec<_>, _>>()?;
    if let Some(s) = merge_refined(dirs, out, allow_mixed)? {
        return Ok(s);
    }
    let shards = read_shards(dirs)?;
    out_is_empty(out)?;
    let (s0, sum0, d0) = &shards[0];
    let toml = d0.join(SWEEP_FILE);
    let sweep_text = std::fs::read_to_string(&toml).map_err(io(&toml))?;
    let plan = file::parse(&toml, &sweep_text)?;
    let validated = engine::validate(&plan, 0..plan.n_cases)?;
    if validated.fingerprint != s0.fingerprint {
        return Err(Error::Input(format!(
            "{}: its sweep.toml gives fingerprint {}, its cases {}: built by another rotorsweep version?",
            d0.display(),
            validated.fingerprint,
            s0.fingerprint
        )));
    }
    let infos: Vec<BackendInfo> = shards.iter().map(|(_, s, _)| s.backend_info()).collect();
    let paths = merged_paths(&shards, &infos, allow_mixed)?;
    if infos.iter().any(|i| i.threads != infos[0].threads) {
        eprintln!(
            "notice: the shards ran with different thread counts (results do not depend on it); summary.json records the first shard's"
        );
    }
    // Every row of every shard must pass its checksum before anything is written.
    let header = columns::header_for(&plan).join(",");
    check_shard_rows(&shards, &header)?;

    // Build the merged folder beside --out, then rename it into place.
    let (tmp_path, mut tmp) = temp_beside(out)?;
    let state = State {
        fingerprint: s0.fingerprint.clone(),
        n_cases: s0.n_cases,
        shard: None,
        first_case: 0,
        end_case: s0.n_cases,
        paths,
    };
    let summary = (|| {
        let _lock = DirLock::acquire(&tmp_path)?;
        let parts: Vec<&Path> = shards.iter().map(|(_, _, d)| d.as_path()).collect();
        CasesWriter::concat(&tmp_path, &header, &parts)?;
        write_sweep_file(&tmp_path, &sweep_text)?;
        write_state(&tmp_path, &state)?;
        let s = engine::finish(
            &plan,
            &state,
            validated.case_steps,
            &tmp_path,
            &sum0.sweep_file,
            &infos[0],
            summed_timing(&shards),
        )?;
        let dirs: Vec<&Path> = shards.iter().map(|(_, _, d)| d.as_path()).collect();
        write_parquet_if_asked(&plan, &dirs, &tmp_path)?;
        Ok(s)
    })()
    .map_err(as_out(&tmp_path, out))?;
    put_in_place(&tmp_path, out)?;
    tmp.0 = None;
    Ok(summary)
}

/// Writes the merged folder's Parquet files (issue 29) when the shards asked for them: the
/// sweep file's `format` says so, or every shard holds `cases.parquet` (run with `--format`).
fn write_parquet_if_asked(
    plan: &crate::plan::Plan,
    dirs: &[impl AsRef<Path>],
    merged: &Path,
) -> Result<(), Error> {
    let table = crate::arrow_table::Table::Cases;
    let every = dirs
        .iter()
        .all(|d| d.as_ref().join(table.parquet_file()).is_file());
    if plan.format.parquet || every {
        crate::arrow_table::parquet::write_folder(merged)?;
    }
    Ok(())
}

/// Renames the finished merge folder `tmp_path` to `out`: an empty `out` is replaced, anything
/// else that appeared meanwhile is refused.
fn put_in_place(tmp_path: &Path, out: &Path) -> Result<(), Error> {
    if out.is_dir() {
        let _ = std::fs::remove_dir(out);
    }
    std::fs::rename(tmp_path, out).map_err(|e| {
        Error::Input(format!(
            "{}: cannot put the merged folder in place ({e}); --out must not exist or be empty",
            out.display()
        ))
    })
}

/// Refuses an `out` that exists and is not empty.
fn out_is_empty(out: &Path) -> Result<(), Error> {
    // the merged folder is renamed into place: that would replace a link, not fill its folder
    model::output::refuse_link(out)?;
    let empty = match std::fs::read_dir(out) {
        Ok(mut it) => it.next().is_none(),
        Err(_) => true,
    };
    if !empty {
        return Err(Error::Input(format!(
            "{}: --out exists and is not empty; choose another",
            out.display()
        )));
    }
    Ok(())
}

/// The merge of the shards of a refined sweep (a `[refine]` table in the first folder's
/// `sweep.toml`), or `None` for a plain sweep. Shard K of N owns a contiguous block of whole
/// lines (1-D, [`refine::owned_lines`]) or slices (map, [`refine::owned_slices`]) and numbers
/// its own rows, so the merge replays the unsharded refinement taking every row from the
/// shard owning its line or slice ([`refine::Table::merge`]); refused
/// unless the folders are the N finished shards `0/N` .. `N-1/N` of one sweep, run on one
/// path, every row passing its checksum.
fn merge_refined(
    dirs: &[PathBuf],
    out: &Path,
    allow_mixed: bool,
) -> Result<Option<Summary>, Error> {
    let d0 = &dirs[0];
    let toml = d0.join(SWEEP_FILE);
    let Ok(text) = std::fs::read_to_string(&toml) else {
        return Ok(None); // the plain merge says what is missing
    };
    let plan = file::parse(&toml, &text)?;
    let Some(table) = refine::parse(&plan, &toml, &text)? else {
        return Ok(None);
    };
    if allow_mixed {
        return Err(Error::Input(
            "merge --allow-mixed: not possible for a refined sweep (its state.json records one path); rerun the odd shard on the same path".into(),
        ));
    }
    let (header, units, unit, n_cases) = match &table {
        refine::Table::Line(b) => (
            refine::line::header().join(","),
            b.lines.lines,
            "line",
            b.lines.max_cases(),
        ),
        refine::Table::Map(r) => (
            refine::header().join(","),
            r.slices,
            "slice",
            r.dense_at(r.levels),
        ),
    };
    let owned = |k: Shard| match &table {
        refine::Table::Line(b) => refine::owned_lines(b, Some(k)),
        refine::Table::Map(r) => refine::owned_slices(r, Some(k)),
    };
    let shards = refined_shards(dirs, units, unit)?;
    let info = shards[0].1.backend_info();
    let want = refine_state(&header, &text, n_cases, &info);
    let mut rows = refine::ShardRows {
        unit,
        dirs: Vec::new(),
        ranges: Vec::new(),
        rows: Vec::new(),
    };
    for (st, sum, d) in &shards {
        same_refined_sweep(st, &want, d)?;
        rows.dirs.push(d.to_path_buf());
        rows.ranges.push(owned(shard_of(st, d)?)?);
        rows.rows.push(refined_rows(d, &header, sum.n_cases)?);
    }
    out_is_empty(out)?;
    let (tmp_path, mut tmp) = temp_beside(out)?;
    let timing = summed_timing(&shards);
    let sweep = (shards[0].1.sweep_file.as_str(), text.as_str());
    let s = (|| {
        let _lock = DirLock::acquire(&tmp_path)?;
        let s = table.merge(&plan, sweep, &info, rows, &tmp_path, timing)?;
        write_parquet_if_asked(&plan, dirs, &tmp_path)?;
        Ok(s)
    })()
    .map_err(as_out(&tmp_path, out))?;
    put_in_place(&tmp_path, out)?;
    tmp.0 = None;
    Ok(Some(s))
}

/// The state a refined run of `text` writes (its fingerprint and path).
fn refine_state(header: &str, text: &str, n: u64, info: &BackendInfo) -> State {
    refine::folder_state(header, text, n, info)
}

/// The shard of a refined folder's state.
fn shard_of(st: &State, d: &Path) -> Result<Shard, Error> {
    let label = st.shard.as_deref().ok_or_else(|| {
        Error::Input(format!(
            "{}: a whole refined run, not a shard (state.json's shard is null); merge the folders of `--shard K/N` runs",
            d.display()
        ))
    })?;
    Shard::parse(label)
}

/// The shards in order 0..N: refused unless they are N distinct shards of one N (of a sweep
/// with `units` lines or slices, `unit` naming which).
fn refined_shards<'a>(
    dirs: &'a [PathBuf],
    units: u64,
    unit: &str,
) -> Result<Vec<ShardDir<'a>>, Error> {
    let mut shards: Vec<ShardDir> = Vec::new();
    for d in dirs {
        shards.push((read_state(d)?, read_summary(d)?, d));
    }
    let mut ks = Vec::new();
    for (st, _, d) in &shards {
        ks.push(shard_of(st, d)?);
    }
    let n = ks[0].n;
    for (k, (_, _, d)) in ks.iter().zip(&shards) {
        if k.n != n {
            return Err(Error::Input(format!(
                "{} is shard {} and {} shard {}: shards of different splits; merge the N shards of one --shard K/N split",
                dirs[0].display(),
                ks[0].label(),
                d.display(),
                k.label()
            )));
        }
    }
    let mut order: Vec<usize> = (0..shards.len()).collect();
    order.sort_by_key(|&i| ks[i].k);
    for (want, &i) in order.iter().enumerate() {
        if ks[i].k != want as u64 {
            return Err(Error::Input(format!(
                "{}: shard {}, expected shard {want}/{n} next: a shard is missing or given twice",
                shards[i].2.display(),
                ks[i].label()
            )));
        }
    }
    if order.len() as u64 != n {
        return Err(Error::Input(format!(
            "{} shards given, the split has {n} ({units} {unit}s): a shard is missing",
            order.len()
        )));
    }
    let mut sorted: Vec<Option<ShardDir>> = shards.into_iter().map(Some).collect();
    Ok(order
        .iter()
        .map(|&i| sorted[i].take().expect("once"))
        .collect())
}

/// Refuses a shard of another sweep (fingerprint) or run on another path than `want`'s.
fn same_refined_sweep(st: &State, want: &State, d: &Path) -> Result<(), Error> {
    if st.fingerprint != want.fingerprint || st.n_cases != want.n_cases {
        return Err(Error::Input(format!(
            "{}: holds sweep {}, the first shard's sweep.toml gives {}: shards of different sweeps; merge the shards of one sweep",
            d.display(),
            st.fingerprint,
            want.fingerprint
        )));
    }
    if let (Some(p), Some(w)) = (st.paths.first(), want.paths.first())
        && !p.same_path(w)
    {
        return Err(Error::Input(format!(
            "{}: ran on {}, the first shard on {}: results would mix paths; rerun that shard on the same path",
            d.display(),
            p.describe(),
            w.describe()
        )));
    }
    Ok(())
}

/// A finished shard's `cases.csv` rows (`n` of them, each passing its checksum).
fn refined_rows(
    d: &Path,
    header: &str,
    n: u64,
) -> Result<std::collections::VecDeque<String>, Error> {
    let c = check_rows(d, header, 0)?;
    if !c.damaged.is_empty() || c.csv_rows != n || c.sum_rows != n {
        return Err(Error::Input(format!(
            "{}: {} rows and {} checksums ({} failing), its summary.json says {n}: unfinished or damaged; finish it with --resume (a damaged refined folder must be run again)",
            d.display(),
            c.csv_rows,
            c.sum_rows,
            c.damaged.len()
        )));
    }
    data_lines(&d.join(CASES_FILE))
}

/// The shards' states and summaries in case order; refused unless they hold one sweep and
/// their case ranges tile it exactly.
fn read_shards(dirs: &[PathBuf]) -> Result<Vec<ShardDir<'_>>, Error> {
    let mut shards: Vec<ShardDir> = Vec::new();
    for d in dirs {
        let state = read_state(d)?;
        let summary = read_summary(d)?;
        shards.push((state, summary, d));
    }
    shards.sort_by_key(|(s, _, _)| s.first_case);
    let (s0, _, d0) = &shards[0];
    for (s, _, d) in &shards[1..] {
        if s.fingerprint != s0.fingerprint || s.n_cases != s0.n_cases {
            return Err(Error::Input(format!(
                "{} and {} hold different sweeps (fingerprints {} and {}); merge shards of one sweep",
                d0.display(),
                d.display(),
                s0.fingerprint,
                s.fingerprint
            )));
        }
    }
    let mut next = 0;
    for (s, _, d) in &shards {
        if s.first_case != next {
            return Err(Error::Input(format!(
                "{}: covers cases {}..{}, expected the next shard to start at case {next}: a shard is missing or given twice",
                d.display(),
                s.first_case,
                s.end_case
            )));
        }
        next = s.end_case;
    }
    if next != s0.n_cases {
        return Err(Error::Input(format!(
            "the shards cover cases 0..{next} of {}: a shard is missing",
            s0.n_cases
        )));
    }
    Ok(shards)
}

/// Which path ran which rows: each shard's record (an older folder's: its summary's);
/// refused when the paths differ, unless `allow_mixed`.
fn merged_paths(
    shards: &[ShardDir],
    infos: &[BackendInfo],
    allow_mixed: bool,
) -> Result<Vec<RunPath>, Error> {
    let d0 = shards[0].2;
    let mut paths: Vec<RunPath> = Vec::new();
    for ((s, _, d), info) in shards.iter().zip(infos) {
        let own: Vec<RunPath> = if s.paths.is_empty() {
            vec![RunPath::of(info, s.first_case)]
        } else {
            s.paths.clone()
        };
        for p in own {
            if let Some(first) = paths.first()
                && !first.same_path(&p)
                && !allow_mixed
            {
                return Err(Error::Input(format!(
                    "{}: its rows from case {} ran on {}, those of {} on {}: results would mix paths; rerun that shard on the same path, or pass --allow-mixed to accept it (recorded per row range in summary.json)",
                    d.display(),
                    p.from_case,
                    p.describe(),
                    d0.display(),
                    first.describe()
                )));
            }
            if paths.last().is_none_or(|l| !l.same_path(&p)) {
                paths.push(p);
            }
        }
    }
    Ok(paths)
}

/// Refuses a shard with a row that fails its checksum, or with too few or too many rows.
fn check_shard_rows(shards: &[ShardDir], header: &str) -> Result<(), Error> {
    for (s, _, d) in shards {
        let c = check_rows(d, header, s.first_case)?;
        let len = s.end_case - s.first_case;
        let bad = if !c.damaged.is_empty() {
            let first = c.damaged[0];
            Some(if c.sums_missing {
                format!("no {SUMS_FILE}: its rows cannot be checked")
            } else {
                format!(
                    "{} rows fail their checksum, the first row {} (case {first})",
                    c.damaged.len(),
                    first - s.first_case + 1
                )
            })
        } else if c.csv_rows != len || c.sum_rows != len {
            Some(format!(
                "{} rows and {} checksums, expected {len}",
                c.csv_rows, c.sum_rows
            ))
        } else {
            None
        };
        if let Some(why) = bad {
            return Err(Error::Input(format!(
                "{}: {why}; repair it with `rotorsweep sweep <file> --out {} --resume --repair{}`, then merge again",
                d.display(),
                d.display(),
                s.shard
                    .as_deref()
                    .map(|k| format!(" --shard {k}"))
                    .unwrap_or_default()
            )));
        }
    }
    Ok(())
}

/// Prefix of the temporary merge folder beside `--out` (`.rotorsweep-merge-tmp-<pid>`): short
/// and fixed, so that any valid `--out` name has a valid temporary sibling.
pub(crate) const MERGE_TEMP_PREFIX: &str = ".rotorsweep-merge-tmp-";

/// An error of writing into the temporary merge folder `tmp`, named by the file of `out` it
/// becomes (the user asked for `out`; the temporary name would only confuse).
fn as_out<'a>(tmp: &'a Path, out: &'a Path) -> impl Fn(Error) -> Error + 'a {
    move |e| match e {
        Error::Io { path, cause } => match path.strip_prefix(tmp) {
            Ok(rel) if rel.as_os_str().is_empty() => Error::io(out, cause),
            Ok(rel) => Error::io(out.join(rel), cause),
            Err(_) => Error::Io { path, cause },
        },
        e => e,
    }
}

/// A fresh temporary folder beside `out` (removed on drop unless disarmed).
fn temp_beside(out: &Path) -> Result<(PathBuf, TempDir), Error> {
    if out.file_name().is_none() {
        return Err(Error::Input(format!(
            "--out {}: needs a folder name",
            out.display()
        )));
    }
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(io(&parent))?;
    let tmp_path = parent.join(format!("{MERGE_TEMP_PREFIX}{}", std::process::id()));
    // a dead merge's of the same pid (a live one's would be this process)
    let _ = std::fs::remove_dir_all(&tmp_path);
    std::fs::create_dir(&tmp_path).map_err(|e| Error::io(out, e))?;
    let tmp = TempDir(Some(tmp_path.clone()));
    Ok((tmp_path, tmp))
}

/// The shards' timings summed.
fn summed_timing(shards: &[ShardDir]) -> Timing {
    let mut timing = Timing::default();
    for (_, s, _) in shards {
        timing.wall_s += s.timing.wall_s;
        timing.cases_run += s.timing.cases_run;
        timing.case_steps_run += s.timing.case_steps_run;
    }
    timing.set_wall(timing.wall_s);
    timing
}
