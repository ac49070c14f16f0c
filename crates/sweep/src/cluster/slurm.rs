//! `rotorsweep submit` on Slurm: the array and merge job scripts ([`SubmitPlan::array_script`],
//! [`SubmitPlan::merge_script`]) and their submission ([`submit`]).
//!
//! Submission is all or nothing: the array is submitted held (`sbatch --parsable --hold`), the
//! merge job after it (`--dependency=afterok:<array>`), and only then is the array released
//! (`scontrol release`). If the merge job or the release is refused, the held array is
//! cancelled (`scancel`) before any task ran, and the job folder is removed: nothing is left
//! submitted or half-written.

use super::{Layout, Submission, sh_quote};
use model::error::Error;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Scheduler options given to `submit`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SlurmOptions {
    /// `--partition` of both jobs (default: the cluster's default partition).
    pub partition: Option<String>,
    /// `--time` of both jobs (Slurm's forms: minutes, `MM:SS`, `HH:MM:SS`, `D-HH[:MM[:SS]]`).
    pub time: Option<String>,
    /// `--cpus-per-task` of each array task; the shard runs with that many threads (default 1).
    pub cpus_per_task: Option<u32>,
    /// `--gpus-per-task` of each array task (GPU backend only).
    pub gpus_per_task: Option<u32>,
    /// Further `#SBATCH` options, in both scripts, as given.
    pub extra: Vec<String>,
}

/// Options `submit` sets itself (or has its own flag for), in the scripts or on the sbatch
/// command line: refused in `--sbatch-arg`, and so is every abbreviation of one (sbatch reads
/// long options with getopt_long, which takes any unambiguous prefix: `--arr=0-5` is
/// `--array=0-5`). (long name, short letter, what to use instead)
const MANAGED: &[(&str, Option<char>, &str)] = &[
    ("array", Some('a'), "submit sets it from --shards"),
    (
        "dependency",
        Some('d'),
        "submit makes the merge job depend on the array",
    ),
    ("output", Some('o'), "submit writes the logs into DIR/logs"),
    ("error", Some('e'), "submit writes the logs into DIR/logs"),
    ("chdir", Some('D'), "submit runs the jobs in DIR"),
    (
        "hold",
        Some('H'),
        "submit holds the array until the merge job is accepted",
    ),
    ("parsable", None, "submit reads the job ids itself"),
    ("wrap", None, "the scripts are the job"),
    ("partition", Some('p'), "use submit's --partition"),
    ("time", Some('t'), "use submit's --time"),
    ("cpus-per-task", Some('c'), "use submit's --cpus-per-task"),
    ("gpus-per-task", None, "use submit's --gpus-per-task"),
    (
        "job-name",
        Some('J'),
        "submit names the jobs rs-NAME and rs-NAME-merge",
    ),
    ("ntasks", Some('n'), "each array task runs one shard"),
    (
        "requeue",
        None,
        "submit sets it: a requeued task resumes its shard",
    ),
    (
        "no-requeue",
        None,
        "submit sets --requeue: a requeued task resumes its shard",
    ),
    (
        "kill-on-invalid-dep",
        None,
        "submit sets it on the merge job",
    ),
];

/// sbatch options that are a prefix of a [`MANAGED`] one but an option of their own (an exact
/// name wins over an abbreviation in getopt_long): `--gpus` is not `--gpus-per-task`.
const EXACT_OPTIONS: &[&str] = &["gpus"];

/// sbatch's short options that take no argument: in `-vH` more options follow them.
const SHORT_FLAGS: &str = "hHkOQsuvVW";

/// The managed option one word of an `#SBATCH` line sets, if any: a long option that is a
/// managed name or an abbreviation of one, or a group of short options holding a managed
/// letter before the first one that takes an argument.
fn managed_option(word: &str) -> Option<&'static (&'static str, Option<char>, &'static str)> {
    if let Some(long) = word.strip_prefix("--") {
        let name = long.split_once('=').map_or(long, |(n, _)| n);
        if name.is_empty() || EXACT_OPTIONS.contains(&name) {
            return None;
        }
        return MANAGED.iter().find(|(l, _, _)| l.starts_with(name));
    }
    for c in word.strip_prefix('-')?.chars() {
        if let Some(m) = MANAGED.iter().find(|(_, s, _)| *s == Some(c)) {
            return Some(m);
        }
        if !SHORT_FLAGS.contains(c) {
            return None; // the rest of the word is this option's argument
        }
    }
    None
}

/// Checks one `--sbatch-arg`: an option (starting with `-`), one line, not one that `submit`
/// manages itself nor an abbreviation of one ([`MANAGED`]), in any of its words (sbatch splits
/// an `#SBATCH` line at blanks: `--qos=low --array=0-5` is two options).
pub fn check_extra(arg: &str) -> Result<(), Error> {
    let bad = |why: &str| Err(Error::Input(format!("--sbatch-arg {arg:?}: {why}")));
    if !arg.starts_with('-') || arg.len() < 2 || arg == "--" {
        return bad("must be an sbatch option such as --account=NAME or --qos=NAME");
    }
    if arg.chars().any(|c| c.is_control()) {
        return bad("must be one line (no control characters)");
    }
    for word in arg.split_whitespace().filter(|w| w.starts_with('-')) {
        if let Some((long, _, instead)) = managed_option(word) {
            let spelled = if word.starts_with("--") && !word[2..].starts_with(long) {
                format!(
                    " ({} abbreviates --{long})",
                    word.split('=').next().unwrap_or(word)
                )
            } else {
                String::new()
            };
            return bad(&format!("--{long} is not allowed here{spelled}: {instead}"));
        }
    }
    Ok(())
}

/// Checks `--time`: Slurm's forms (minutes, `MM:SS`, `HH:MM:SS`, `D-HH`, `D-HH:MM`,
/// `D-HH:MM:SS`) or `UNLIMITED`/`INFINITE`.
pub fn check_time(t: &str) -> Result<(), Error> {
    if t == "UNLIMITED" || t == "INFINITE" {
        return Ok(());
    }
    let num = |s: &str| !s.is_empty() && s.len() <= 6 && s.chars().all(|c| c.is_ascii_digit());
    let (days, rest) = match t.split_once('-') {
        Some((d, r)) => (Some(d), r),
        None => (None, t),
    };
    let parts: Vec<&str> = rest.split(':').collect();
    let ok = days.is_none_or(num) && parts.len() <= 3 && parts.iter().all(|p| num(p));
    if ok {
        Ok(())
    } else {
        Err(Error::Input(format!(
            "--time {t}: must be minutes, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS, UNLIMITED or INFINITE"
        )))
    }
}

/// Checks `--partition`: one word.
pub fn check_partition(p: &str) -> Result<(), Error> {
    if p.is_empty()
        || !p
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "_-.,".contains(c))
    {
        return Err(Error::Input(format!(
            "--partition {p:?}: must be a partition name (letters, digits, '_', '-', '.'; several joined by ',')"
        )));
    }
    Ok(())
}

/// Checks that the job folder can stand in `#SBATCH` lines (which take no shell quoting, and
/// where `%` starts a file-name pattern).
pub fn check_dir(dir: &Path) -> Result<(), Error> {
    let s = dir.to_string_lossy();
    if let Some(c) = s
        .chars()
        .find(|c| c.is_whitespace() || c.is_control() || "\"'\\%$#".contains(*c))
    {
        return Err(Error::Input(format!(
            "--out {}: the path holds {c:?}, which #SBATCH lines cannot carry; choose a folder without whitespace, quotes, '\\', '%', '$' or '#'",
            dir.display()
        )));
    }
    Ok(())
}

/// A validated `submit`: everything the scripts need.
#[derive(Debug, Clone)]
pub struct SubmitPlan {
    /// The rotorsweep binary (absolute: the one running `submit`).
    pub exe: PathBuf,
    /// The sweep file (absolute).
    pub sweep_file: PathBuf,
    /// The job folder.
    pub layout: Layout,
    /// Sweep name.
    pub name: String,
    /// Cases in the sweep.
    pub n_cases: u64,
    /// A refined sweep ([`Submission::refined`]).
    pub refined: bool,
    /// Fingerprint of the resolved cases.
    pub fingerprint: String,
    /// Number of shards (array tasks).
    pub shards: u64,
    /// `cpu` or `gpu`.
    pub backend: String,
    /// Further `sweep` flags (precision, adapter, k-steps, chunk), as separate words.
    pub sweep_flags: Vec<String>,
    /// Scheduler options.
    pub slurm: SlurmOptions,
}

impl SubmitPlan {
    fn common_directives(&self, s: &mut String) {
        let o = &self.slurm;
        s.push_str(&format!("#SBATCH --chdir={}\n", self.layout.dir.display()));
        if let Some(p) = &o.partition {
            s.push_str(&format!("#SBATCH --partition={p}\n"));
        }
        if let Some(t) = &o.time {
            s.push_str(&format!("#SBATCH --time={t}\n"));
        }
        for a in &o.extra {
            s.push_str(&format!("#SBATCH {a}\n"));
        }
    }

    /// `array.sbatch`: task K runs shard K/N with `--resume` into `shards/K/`.
    pub fn array_script(&self) -> String {
        let l = &self.layout;
        let n = self.shards;
        let last = n - 1;
        let mut s = String::from("#!/bin/bash\n");
        s.push_str(&format!(
            "# Written by `rotorsweep submit`: sweep {} ({} cases, fingerprint {}) as {n} shards,\n\
             # one array task each. Task K runs shard K/{n} with --resume into shards/K/, so a\n\
             # requeued task, or a resubmitted one, finishes its shard instead of starting over.\n\
             # Resubmit the shards that `rotorsweep status {}` lists as running (and no longer\n\
             # queued) or missing, e.g. 1 and 3:  sbatch --array=1,3 {}\n",
            self.name,
            self.n_cases,
            self.fingerprint,
            l.dir.display(),
            l.array_script().display()
        ));
        s.push_str(&format!("#SBATCH --job-name=rs-{}\n", self.name));
        s.push_str(&format!("#SBATCH --array=0-{last}\n"));
        s.push_str(&format!(
            "#SBATCH --output={}/shard-%a.%A.out\n",
            l.logs().display()
        ));
        s.push_str("#SBATCH --ntasks=1\n#SBATCH --requeue\n");
        if let Some(c) = self.slurm.cpus_per_task {
            s.push_str(&format!("#SBATCH --cpus-per-task={c}\n"));
        }
        if let Some(g) = self.slurm.gpus_per_task {
            s.push_str(&format!("#SBATCH --gpus-per-task={g}\n"));
        }
        self.common_directives(&mut s);
        s.push_str("set -euo pipefail\n");
        s.push_str(&format!("N={n}\n"));
        s.push_str(&format!(
            "K=${{SLURM_ARRAY_TASK_ID:?run this script as a Slurm array job: sbatch --array=0-{last} {}}}\n",
            l.array_script().display()
        ));
        let mut cmd = vec![
            "exec".to_string(),
            sh_quote(&self.exe.to_string_lossy()),
            "sweep".into(),
            sh_quote(&self.sweep_file.to_string_lossy()),
            "--shard".into(),
            "\"$K/$N\"".into(),
            "--out".into(),
            format!("{}/\"$K\"", sh_quote(&l.shards().to_string_lossy())),
            "--resume".into(),
            "--backend".into(),
            self.backend.clone(),
        ];
        if self.backend == "cpu" {
            cmd.push("--threads".into());
            cmd.push("\"${SLURM_CPUS_PER_TASK:-1}\"".into());
        }
        cmd.extend(self.sweep_flags.iter().map(|f| sh_quote(f)));
        s.push_str(&cmd.join(" "));
        s.push('\n');
        s
    }

    /// `merge.sbatch`: merges `shards/0..N-1` into `merged/`.
    pub fn merge_script(&self) -> String {
        let l = &self.layout;
        let mut s = String::from("#!/bin/bash\n");
        s.push_str(&format!(
            "# Written by `rotorsweep submit`: merges the {} shards of sweep {} into merged/.\n\
             # Submitted after the array:  sbatch --dependency=afterok:<array job> {}\n\
             # (a failed or cancelled shard cancels this job: resubmit the shard, then this).\n",
            self.shards,
            self.name,
            l.merge_script().display()
        ));
        s.push_str(&format!("#SBATCH --job-name=rs-{}-merge\n", self.name));
        s.push_str(&format!(
            "#SBATCH --output={}/merge.%j.out\n",
            l.logs().display()
        ));
        s.push_str("#SBATCH --ntasks=1\n#SBATCH --kill-on-invalid-dep=yes\n");
        self.common_directives(&mut s);
        s.push_str("set -euo pipefail\n");
        s.push_str(&format!("N={}\n", self.shards));
        s.push_str(&format!("D={}\n", sh_quote(&l.shards().to_string_lossy())));
        s.push_str("shards=()\nfor ((k = 0; k < N; k++)); do shards+=(\"$D/$k\"); done\n");
        s.push_str(&format!(
            "exec {} merge \"${{shards[@]}}\" --out {}\n",
            sh_quote(&self.exe.to_string_lossy()),
            sh_quote(&l.merged().to_string_lossy())
        ));
        s
    }
}

/// `name` found on `PATH` (an executable file), as `Command::new` would run it.
pub(crate) fn find_program(name: &str) -> Option<PathBuf> {
    use std::os::unix::fs::PermissionsExt;
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| {
            std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        })
}

/// Runs a scheduler command; its stdout, or a message with its exit status and stderr.
fn run_tool(program: &Path, args: &[String], cwd: &Path) -> Result<String, String> {
    let out = Command::new(program)
        .args(args)
        .current_dir(cwd)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", program.display()))?;
    let stderr = String::from_utf8_lossy(&out.stderr).trim().to_string();
    if !out.status.success() {
        return Err(format!(
            "`{} {}` failed ({}){}",
            program.display(),
            args.join(" "),
            out.status,
            if stderr.is_empty() {
                String::new()
            } else {
                format!(": {stderr}")
            }
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// The job id in `sbatch --parsable`'s output (`ID` or `ID;CLUSTER`).
pub(crate) fn parse_job_id(stdout: &str) -> Option<String> {
    let line = stdout.lines().find(|l| !l.trim().is_empty())?;
    let id = line.split(';').next()?.trim();
    (!id.is_empty() && id.chars().all(|c| c.is_ascii_digit())).then(|| id.to_string())
}

/// Removes what `submit` created when it fails: the job folder when it did not exist
/// before, else the entries written into it (it was empty).
struct Undo {
    dir: PathBuf,
    existed: bool,
    armed: bool,
}

impl Drop for Undo {
    fn drop(&mut self) {
        if !self.armed {
            return;
        }
        if self.existed {
            if let Ok(it) = std::fs::read_dir(&self.dir) {
                for e in it.flatten() {
                    let p = e.path();
                    let _ = if p.is_dir() {
                        std::fs::remove_dir_all(&p)
                    } else {
                        std::fs::remove_file(&p)
                    };
                }
            }
        } else {
            let _ = std::fs::remove_dir_all(&self.dir);
        }
    }
}

/// Writes the job folder and submits both jobs (see the module doc); the written
/// [`Submission`].
pub fn submit(plan: &SubmitPlan) -> Result<Submission, Error> {
    let l = &plan.layout;
    let find = |name: &str| {
        find_program(name).ok_or_else(|| {
            Error::Input(format!(
                "{name} not found on PATH: `rotorsweep submit` runs on a Slurm login node (sbatch, scontrol, scancel); nothing was written or submitted (see --dry-run for the scripts)"
            ))
        })
    };
    let sbatch = find("sbatch")?;
    let scontrol = find("scontrol")?;
    let scancel = find("scancel")?;

    let existed = l.dir.exists();
    if existed
        && std::fs::read_dir(&l.dir)
            .map_err(|e| Error::io(&l.dir, e))?
            .next()
            .is_some()
    {
        return Err(Error::Input(format!(
            "--out {}: exists and is not empty; choose another folder (or delete it)",
            l.dir.display()
        )));
    }
    let mut undo = Undo {
        dir: l.dir.clone(),
        existed,
        armed: true,
    };
    for d in [l.shards(), l.logs()] {
        std::fs::create_dir_all(&d).map_err(|e| Error::io(&d, e))?;
    }
    model::output::write_atomic(l.array_script(), plan.array_script().as_bytes())?;
    model::output::write_atomic(l.merge_script(), plan.merge_script().as_bytes())?;

    let path_arg = |p: PathBuf| p.to_string_lossy().into_owned();
    let refused = |what: &str, msg: String| {
        Error::Input(format!(
            "sbatch refused the {what}: {msg}; nothing was submitted and what submit wrote into {} was removed",
            l.dir.display()
        ))
    };
    let array_out = run_tool(
        &sbatch,
        &[
            "--parsable".into(),
            "--hold".into(),
            path_arg(l.array_script()),
        ],
        &l.dir,
    )
    .map_err(|m| refused("array job", m))?;
    let array_job = parse_job_id(&array_out).ok_or_else(|| {
        refused(
            "array job",
            format!("no job id in its output {:?}", array_out.trim()),
        )
    })?;
    // From here a failure cancels the held array (no task can have started).
    let cancel = |jobs: &[&str], why: String| -> Error {
        let args: Vec<String> = jobs.iter().map(|j| j.to_string()).collect();
        let cancelled = match run_tool(&scancel, &args, &l.dir) {
            Ok(_) => format!(
                "job {} was cancelled (scancel {0}) before any task ran",
                jobs.join(" ")
            ),
            Err(m) => format!(
                "cancelling job {} failed ({m}): cancel it by hand: scancel {0}",
                jobs.join(" ")
            ),
        };
        Error::Input(format!(
            "{why}; the array {cancelled}; nothing is left submitted and what submit wrote into {} was removed",
            l.dir.display()
        ))
    };
    let merge_job = run_tool(
        &sbatch,
        &[
            "--parsable".into(),
            format!("--dependency=afterok:{array_job}"),
            path_arg(l.merge_script()),
        ],
        &l.dir,
    )
    .map_err(|m| format!("sbatch refused the merge job: {m}"))
    .and_then(|o| {
        parse_job_id(&o).ok_or_else(|| {
            format!(
                "sbatch accepted the merge job but printed no job id ({:?})",
                o.trim()
            )
        })
    })
    .map_err(|why| cancel(&[&array_job], why))?;
    let submission = Submission {
        name: plan.name.clone(),
        sweep_file: plan.sweep_file.to_string_lossy().into_owned(),
        fingerprint: plan.fingerprint.clone(),
        n_cases: plan.n_cases,
        refined: plan.refined,
        shards: plan.shards,
        backend: plan.backend.clone(),
        rotorsweep: plan.exe.to_string_lossy().into_owned(),
        array_job: array_job.clone(),
        merge_job: merge_job.clone(),
    };
    let json = serde_json::to_string_pretty(&submission).expect("submission serialises") + "\n";
    model::output::write_atomic(l.submission(), json.as_bytes())
        .map_err(|e| cancel(&[&array_job, &merge_job], e.to_string()))?;
    run_tool(&scontrol, &["release".into(), array_job.clone()], &l.dir).map_err(|m| {
        cancel(
            &[&array_job, &merge_job],
            format!("releasing the held array failed: {m}"),
        )
    })?;
    undo.armed = false;
    Ok(submission)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sbatch_args_that_submit_manages_are_refused() {
        for a in [
            "--array=0-3",
            "-a0-3",
            "--dependency=afterok:1",
            "-o",
            "--output=x",
            "--time=5",
            "-p",
            "--hold",
            "--arr=0-5",
            "--arr",
            "--dep=afterok:1",
            "--job-name=x",
            "-Jx",
            "--out=x",
            "--ch=/tmp",
            "-vH",
            "-va0-3",
            "--qos=low --array=0-5",
            "--no-requeue",
            "--kill-on-inv=no",
            "--ntasks=4",
            "--gpus-per=2",
        ] {
            let e = check_extra(a).expect_err(a).to_string();
            assert!(e.contains("not allowed"), "{a}: {e}");
        }
        for a in [
            "--account=phys",
            "-A",
            "--qos=low",
            "--constraint=a100",
            "--mem=4G",
            "--arrayish",
            "--gpus=1",
            "--time-min=10",
            "--ntasks-per-node=1",
            "-A phys",
            "-vA phys",
            "--comment=x",
        ] {
            assert!(check_extra(a).is_ok(), "{a}");
        }
        assert!(check_extra("account=x").is_err());
        assert!(check_extra("--x\n#SBATCH --y").is_err());
    }

    #[test]
    fn time_forms_of_slurm() {
        for t in [
            "30",
            "30:00",
            "02:00:00",
            "1-12",
            "1-12:30",
            "1-12:30:00",
            "UNLIMITED",
        ] {
            assert!(check_time(t).is_ok(), "{t}");
        }
        for t in ["", "1h", "1:2:3:4", "-5", "1-", "a-1"] {
            assert!(check_time(t).is_err(), "{t}");
        }
    }

    #[test]
    fn job_ids_from_parsable_output() {
        assert_eq!(parse_job_id("4242\n").as_deref(), Some("4242"));
        assert_eq!(parse_job_id("4242;cluster\n").as_deref(), Some("4242"));
        assert_eq!(parse_job_id("Submitted batch job 4242\n"), None);
        assert_eq!(parse_job_id(""), None);
    }

    #[test]
    fn paths_that_sbatch_lines_cannot_carry_are_refused() {
        assert!(check_dir(Path::new("/scratch/me/run_1")).is_ok());
        for d in ["/a b", "/a%b", "/a'b", "/a$b"] {
            assert!(check_dir(Path::new(d)).is_err(), "{d}");
        }
    }
}
