//! `rotorsweep campbell [case flags] [--rpm-range LO:HI:STEP] [--out DIR]`: the Campbell
//! diagram of one case ([`crate::analysis::campbell`]) with the rotor's shell modes
//! (`--frame stationary|rotating`): DIR/campbell.csv (every rigid-body mode at every speed),
//! DIR/critical_speeds.csv, DIR/shell_modes.csv, DIR/campbell.png and .svg. The case's own `--rpm` is not
//! used: the speed is what the diagram sweeps.

use super::case_args::CaseArgs;
use crate::error::Error;
use crate::util::fmt_f64;
use std::path::{Path, PathBuf};

/// Flags of `campbell`.
#[derive(Debug, Clone, clap::Args)]
pub struct CampbellArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    /// Speeds LO:HI:STEP (rpm, 0 <= LO < HI <= 1e6, STEP > 0, at most 10,000 speeds); default
    /// 0:MAX:250 with MAX the rotor's maximum speed.
    #[arg(long, value_name = "LO:HI:STEP", allow_hyphen_values = true)]
    pub rpm_range: Option<String>,
    /// Frame of the shell-mode lines: stationary (inertial, the default) or rotating.
    #[arg(long, value_name = "FRAME", default_value = "stationary")]
    pub frame: String,
    /// Output folder (created if missing); default `campbell`. A folder that is not empty is
    /// refused unless --overwrite; a sweep output folder (holding state.json) always.
    #[arg(long, value_name = "DIR", default_value = "campbell")]
    pub out: PathBuf,
    /// Replace the Campbell files of a --out folder that is not empty (other files in it stay).
    #[arg(long)]
    pub overwrite: bool,
}

/// The case flags that change nothing in a Campbell diagram (the linearised closed loop's
/// eigenvalues against speed): measured, each leaves campbell.csv and shell_modes.csv
/// byte-identical; they are refused rather than ignored (issue 22).
const NO_EFFECT: [(&str, &str); 8] = [
    ("t_end_s", "sets the length of a time-domain simulation"),
    ("force_n", "sets the force of a time-domain step"),
    ("t_step_s", "sets the time of a time-domain step"),
    (
        "clearance_m",
        "sets the touchdown clearance of a time-domain simulation",
    ),
    (
        "unbalance_scale",
        "scales the unbalance forces of a time-domain simulation",
    ),
    (
        "balance_grade_mm_s",
        "sets the unbalance of a time-domain simulation",
    ),
    (
        "n_cells",
        "sets the ring elements of the time-domain material transport",
    ),
    ("rpm", "sets the speed of one case"),
];

/// Refuses the flags a Campbell diagram would ignore ([`NO_EFFECT`] and `--scenario`).
fn refuse_unused(case: &CaseArgs) -> Result<(), Error> {
    if let Some(s) = &case.scenario {
        return Err(Error::Input(format!(
            "--scenario {s}: does nothing for campbell: the diagram is the linearised closed loop at each speed of --rpm-range, the same for every time-domain scenario; drop it"
        )));
    }
    for (spec, text) in &case.given {
        if let Some((_, what)) = NO_EFFECT.iter().find(|(n, _)| *n == spec.name) {
            let why = if spec.name == "rpm" {
                "the diagram sweeps the speed: set it with --rpm-range LO:HI:STEP"
            } else {
                "the diagram is the linearised closed loop's modes, which no time-domain setting changes"
            };
            return Err(Error::Input(format!(
                "{} {text}: {what}, and does nothing for campbell ({why}); drop it",
                spec.flag
            )));
        }
    }
    Ok(())
}

/// Most speeds of one diagram.
pub const MAX_SPEEDS: usize = 10_000;

/// Parses `LO:HI:STEP` into the speeds LO, LO + STEP, ..., and HI itself.
pub fn parse_rpm_range(s: &str) -> Result<Vec<f64>, Error> {
    let bad = |why: String| {
        Error::Input(format!(
            "--rpm-range {s:?}: {why}; allowed: LO:HI:STEP in rpm with 0 <= LO < HI <= 1e6, STEP > 0, at most 10000 speeds"
        ))
    };
    let parts: Vec<&str> = s.split(':').collect();
    if parts.len() != 3 {
        return Err(bad("expected three fields separated by ':'".into()));
    }
    let mut v = [0.0; 3];
    for (k, t) in parts.iter().enumerate() {
        v[k] = t
            .trim()
            .parse::<f64>()
            .map_err(|_| bad(format!("{t:?} is not a number")))?;
    }
    let [lo, hi, step] = v;
    if !(lo.is_finite() && hi.is_finite() && step.is_finite()) {
        return Err(bad("every field must be finite".into()));
    }
    for (k, field) in [(0, "LO"), (1, "HI")] {
        if v[k] < 0.0 {
            return Err(bad(format!(
                "a negative speed: {field} = {} rpm (the rotor turns one way; backward whirl is a branch of the diagram, not a negative speed)",
                parts[k].trim()
            )));
        }
    }
    if !(hi > lo && step > 0.0) {
        return Err(bad("need LO < HI and STEP > 0".into()));
    }
    // the speeds of `--rpm` (its table limit), as `linear --speed-range`: 0:1e300:1e298 drew
    // a diagram of speeds no rotor of the sizing reaches
    let rpm = crate::case::params::spec("rpm").expect("a table entry");
    if !rpm.limit.contains(hi) {
        return Err(bad(format!(
            "HI = {} rpm is outside the range of the rpm parameter, {} ({})",
            parts[1].trim(),
            rpm.limit.allowed(),
            rpm.limit.why
        )));
    }
    // counted in f64 first: a tiny STEP must not wrap the count (1e-300 gave no speeds at all)
    let count = ((hi - lo) / step * (1.0 + 1e-12)).floor() + 1.0;
    if count > MAX_SPEEDS as f64 {
        return Err(bad(format!(
            "{count:.4e} speeds; STEP must be at least {} rpm for this LO:HI",
            fmt_f64((hi - lo) / (MAX_SPEEDS - 1) as f64)
        )));
    }
    let n = count as usize;
    let mut rpms: Vec<f64> = (0..n).map(|k| lo + k as f64 * step).collect();
    if rpms.last().is_some_and(|&r| hi - r > 1e-9 * hi) {
        rpms.push(hi);
    }
    Ok(rpms)
}

/// Runs `campbell`.
pub fn run(args: &CampbellArgs) -> Result<(), Error> {
    // values first (a bad value is named as in every command), then the flags that do nothing
    let case = args.case.params()?.resolve()?;
    refuse_unused(&args.case)?;
    let rpms = match &args.rpm_range {
        Some(s) => parse_rpm_range(s)?,
        None => crate::analysis::campbell::default_rpms(&case),
    };
    let frame = crate::physics::shell::Frame::parse(&args.frame).ok_or_else(|| {
        Error::Input(format!(
            "--frame {}: must be stationary or rotating",
            args.frame
        ))
    })?;
    let target = Target::check(&args.out, args.overwrite)?;
    let (c, files) =
        target.write(|dir| crate::plot::campbell::write_campbell(dir, &case, &rpms, frame))?;
    let unsolved: Vec<String> = c
        .points
        .iter()
        .filter(|p| !p.solved)
        .map(|p| fmt_f64(p.rpm))
        .collect();
    if !unsolved.is_empty() {
        eprintln!(
            "warning: the eigenvalues were not found (a non-finite model or no convergence in {} QR sweeps) at {} of {} speeds, which have no modes: {} rpm",
            crate::analysis::linear::MAX_SCHUR_ITERATIONS,
            unsolved.len(),
            c.points.len(),
            unsolved.join(", ")
        );
    }
    for k in &c.criticals {
        println!(
            "critical speed: {} rpm ({} whirl mode {}, {} Hz, damping ratio {})",
            fmt_f64(k.rpm),
            k.whirl.name(),
            k.rank,
            fmt_f64(k.freq_hz),
            fmt_f64(k.damping_ratio)
        );
    }
    for p in files {
        println!("wrote {}", p.display());
    }
    Ok(())
}

/// Where `campbell` writes: the files go into a temporary sibling folder of `--out`
/// (`.rotorsweep-tmp-PID-campbell`), which is renamed into place when every file is complete; a failed run
/// (a full disk, say) removes it and every folder it created, and its error names the file
/// asked for. With `--overwrite` into a folder that is not empty, the finished files are
/// moved in one by one, under the folder's lock.
struct Target {
    out: PathBuf,
    tmp: PathBuf,
    /// `--out` holds files (`--overwrite`) or links to a folder: move the new files in.
    into_existing: bool,
    /// `--overwrite`.
    overwrite: bool,
    /// The first folder above `--out` that this run created (removed on failure).
    created: Option<PathBuf>,
}

impl Target {
    /// Refuses a sweep folder, a file, and (without `overwrite`) a folder that is not empty;
    /// creates the missing folders above `out`.
    fn check(out: &Path, overwrite: bool) -> Result<Self, Error> {
        out.file_name()
            .filter(|n| !n.is_empty() && *n != "." && *n != "..")
            .ok_or_else(|| {
                Error::Input(format!(
                    "--out {}: give a folder name (not {:?})",
                    out.display(),
                    out.display().to_string()
                ))
            })?;
        if out.join("state.json").exists() {
            return Err(Error::Input(format!(
                "--out {}: a sweep output folder (it holds state.json); write the Campbell diagram elsewhere, outside it",
                out.display()
            )));
        }
        crate::output::refuse_dangling_link(out)?;
        let meta = std::fs::symlink_metadata(out).ok();
        if meta.as_ref().is_some_and(|m| !m.is_dir()) && !out.is_dir() {
            return Err(Error::Input(format!(
                "--out {}: exists and is not a folder; give a folder name",
                out.display()
            )));
        }
        let filled = out.is_dir()
            && std::fs::read_dir(out)
                .map_err(|e| Error::io(out, e))?
                .next()
                .is_some();
        if filled && !overwrite {
            return Err(Error::Input(format!(
                "--out {}: the folder exists and is not empty; pass --overwrite to replace its Campbell files, or choose another --out",
                out.display()
            )));
        }
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let created = first_missing(&parent);
        std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
        // short, whatever the length of NAME (a 255-byte name is valid)
        let tmp = parent.join(format!(
            "{}{}-campbell",
            crate::output::TEMP_PREFIX,
            std::process::id()
        ));
        // a link to a folder is written through, not replaced by a folder
        let linked = meta.is_some_and(|m| m.file_type().is_symlink());
        Ok(Target {
            out: out.to_path_buf(),
            tmp,
            into_existing: filled || linked,
            overwrite,
            created,
        })
    }

    /// Runs `fill` on the temporary folder and puts its files in place; on failure nothing
    /// stays behind. The paths returned are the final ones.
    fn write<T>(
        &self,
        fill: impl FnOnce(&Path) -> Result<(T, Vec<PathBuf>), Error>,
    ) -> Result<(T, Vec<PathBuf>), Error> {
        let r = std::fs::create_dir(&self.tmp)
            .map_err(|e| Error::io(&self.out, e))
            .and_then(|()| fill(&self.tmp))
            .and_then(|(v, files)| self.publish(&files).map(|f| (v, f)));
        let _ = std::fs::remove_dir_all(&self.tmp);
        if r.is_err() {
            self.remove_created();
        }
        r.map_err(|e| self.named(e))
    }

    /// Renames the temporary folder to `out` (refused if `out` filled meanwhile), or with
    /// `into_existing` moves each file into it under its lock.
    fn publish(&self, files: &[PathBuf]) -> Result<Vec<PathBuf>, Error> {
        let finals: Vec<PathBuf> = files.iter().map(|f| self.final_path(f)).collect();
        if !self.into_existing {
            return match std::fs::rename(&self.tmp, &self.out) {
                Ok(()) => Ok(finals),
                Err(e) if matches!(e.raw_os_error(), Some(libc::ENOTEMPTY | libc::EEXIST)) => {
                    Err(filled_meanwhile(&self.out))
                }
                Err(e) => Err(Error::io(&self.out, e)),
            };
        }
        let _lock = crate::output::DirLock::acquire(&self.out)?;
        if !self.overwrite && !holds_only_lock(&self.out)? {
            return Err(filled_meanwhile(&self.out));
        }
        for (f, to) in files.iter().zip(&finals) {
            std::fs::rename(f, to).map_err(|e| Error::io(to, e))?;
        }
        Ok(finals)
    }

    /// `path` under the temporary folder, as it will be named under `out`.
    fn final_path(&self, path: &Path) -> PathBuf {
        match path.strip_prefix(&self.tmp) {
            Ok(rest) => self.out.join(rest),
            Err(_) => path.to_path_buf(),
        }
    }

    /// `e` naming the files asked for, not their temporary names.
    fn named(&self, e: Error) -> Error {
        let (tmp, out) = (
            self.tmp.display().to_string(),
            self.out.display().to_string(),
        );
        match e {
            Error::Io { path, cause } => Error::Io {
                path: self.final_path(&path),
                cause,
            },
            Error::Input(m) => Error::Input(m.replace(&tmp, &out)),
            Error::Plot(m) => Error::Plot(m.replace(&tmp, &out)),
            e => e,
        }
    }

    /// Removes the folders this run created above `out` (only while they are empty).
    fn remove_created(&self) {
        let Some(top) = &self.created else { return };
        let mut d = self.tmp.parent().map(Path::to_path_buf);
        while let Some(p) = d {
            if std::fs::remove_dir(&p).is_err() || p == *top {
                break;
            }
            d = p.parent().map(Path::to_path_buf);
        }
    }
}

fn filled_meanwhile(out: &Path) -> Error {
    Error::Input(format!(
        "--out {}: another process wrote into it while this one ran; nothing was changed: pass --overwrite to replace its Campbell files, or choose another --out",
        out.display()
    ))
}

/// Whether `dir` holds nothing but the lock file.
fn holds_only_lock(dir: &Path) -> Result<bool, Error> {
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let e = e.map_err(|e| Error::io(dir, e))?;
        if e.file_name() != crate::output::LOCK_FILE {
            return Ok(false);
        }
    }
    Ok(true)
}

/// The first missing folder on the way down to `dir` (`None`: it exists).
fn first_missing(dir: &Path) -> Option<PathBuf> {
    if dir.exists() {
        return None;
    }
    let mut top = dir.to_path_buf();
    while let Some(p) = top.parent() {
        if p.as_os_str().is_empty() || p.exists() {
            break;
        }
        top = p.to_path_buf();
    }
    Some(top)
}
