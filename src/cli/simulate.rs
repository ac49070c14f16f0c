//! `rotorsweep simulate`: one case, its metrics as `key=value` lines and an optional trace.

use crate::cli::backend_args::BackendArgs;
use crate::cli::case_args::CaseArgs;
use model::cpu::{self, StepTrace};
use model::error::Error;
use model::output::AtomicFile;
use model::trace;
use model::util::fmt_f64;
use std::io::Write;
use std::path::PathBuf;

/// Flags of `simulate`.
#[derive(Debug, Clone, clap::Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub case: CaseArgs,
    #[command(flatten)]
    pub backend: BackendArgs,
    /// Write a trace CSV of every K-th step: t_s, the sensor displacements at A and B (m),
    /// the bearing forces (N) and the eight coil currents (A).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Trace decimation: every K-th step.
    #[arg(long, value_name = "K", default_value_t = 10)]
    pub every: u32,
    /// Replace an existing --out file (never one inside a sweep output folder). Not called
    /// --force: that is the step force of a case.
    #[arg(long)]
    pub overwrite: bool,
}

/// Runs `simulate`.
pub fn run(args: &SimulateArgs) -> Result<(), Error> {
    model::interrupt::context(Some(
        "simulate stopped before its first step; nothing written".into(),
    ));
    let case = model::analysis::controls::resolve_to_run(&args.case.params()?)?;
    if args.every == 0 {
        return Err(Error::Input(
            "--every 0: must be a positive step count".into(),
        ));
    }
    if let Some(p) = &args.out {
        model::output::check_target(p, args.overwrite)?;
    }
    let chosen = args.backend.open("cpu", false)?;
    if let Some(g) = &chosen.gpu {
        return run_gpu(args, &case, g);
    }
    let start = std::time::Instant::now();
    // from here a signal is the run's to handle: the temporary trace file goes first
    model::interrupt::polled(true);
    // a case with integral action adds the anti-windup state (CPU path only)
    let integral = trace::has_integral(&case);
    let mut file = match &args.out {
        Some(p) => {
            let mut f = AtomicFile::create(p)?;
            writeln!(f.writer(), "{}", trace::header(integral)).map_err(|e| Error::io(p, e))?;
            Some(f)
        }
        None => None,
    };
    let mut io_err: Option<std::io::Error> = None;
    let progress = StepProgress::new(case.n_steps);
    let watch = |n: u32| progress.at(n) && model::interrupt::requested().is_none();
    let run = if let Some(f) = file.as_mut() {
        let every = args.every;
        let dt = case.dt_s;
        let mut cb = |n: u32, tr: &StepTrace| {
            if n.is_multiple_of(every)
                && io_err.is_none()
                && let Err(e) = writeln!(
                    f.writer(),
                    "{}",
                    trace::row(n as f64 * dt, &trace::values(tr, integral))
                )
            {
                io_err = Some(e);
            }
        };
        cpu::run_case_watched(&case, Some(&mut cb), watch)
    } else {
        cpu::run_case_watched(&case, None, watch)
    };
    let stopped_at = progress.finish();
    let Some((metrics, _raw)) = run.filter(|_| model::interrupt::requested().is_none()) else {
        // the temporary trace file is removed before the process ends
        drop(file);
        model::interrupt::exit_interrupted(&format!(
            "simulate stopped at step {stopped_at} of {} (t = {:.3} s of {} s); nothing written",
            case.n_steps,
            stopped_at as f64 * case.dt_s,
            case.t_end_s
        ));
    };
    if let (Some(e), Some(p)) = (io_err, &args.out) {
        return Err(Error::io(p, e));
    }
    if let Some(f) = file {
        model::output::commit(f, args.overwrite)?;
    }
    model::interrupt::polled(false);
    print_metrics(
        &metrics,
        case.scenario,
        start.elapsed().as_secs_f64(),
        &chosen.backend.info(),
    );
    Ok(())
}

/// Prints `outcome` and the metrics reported for `scenario` ([`model::metrics::Metrics::reported`]:
/// those it defines, and an undefined one only where the case computed it), each as in
/// `cases.csv`.
fn print_metrics(
    metrics: &model::metrics::Metrics,
    scenario: model::case::Scenario,
    wall: f64,
    info: &model::backend::BackendInfo,
) {
    let mut out = format!("outcome={}\n", metrics.outcome.name());
    for (name, v) in metrics.reported(scenario) {
        out.push_str(&format!("{name}={v}\n"));
    }
    out.push_str(&format!("wall_s={}\n", fmt_f64(wall)));
    out.push_str(&format!(
        "backend={} precision={} adapter={}\n",
        info.backend, info.precision, info.adapter
    ));
    print!("{out}");
    let loss = metrics.spin_loss_fraction;
    if loss > model::physics::backup::SPIN_LOSS_NOTE {
        eprintln!(
            "note: spin_loss_fraction = {}: the backup friction would take more than {} of the spin, but Omega is held constant (MODEL.md §11), so the friction is overstated towards the end of this run",
            model::util::sig(loss),
            model::physics::backup::SPIN_LOSS_NOTE
        );
    }
}

/// `simulate --backend gpu`: the case (and its trace) through the kernel.
fn run_gpu(
    args: &SimulateArgs,
    case: &model::case::Case,
    g: &gpu::GpuBackend,
) -> Result<(), Error> {
    use gpu::ensemble::{self, TraceRequest};
    use model::backend::Backend;
    let start = std::time::Instant::now();
    let trace_req = args.out.as_ref().map(|_| TraceRequest {
        case: 0,
        every: args.every,
    });
    // the kernel cannot be asked to stop: a signal ends the process, and nothing is open yet
    model::interrupt::context(Some(format!(
        "simulate stopped during the GPU run of {} steps; nothing written",
        case.n_steps
    )));
    let spinner = gpu_spinner(case.n_steps);
    let r = ensemble::run(
        &g.ctx,
        std::slice::from_ref(case),
        g.precision,
        g.k_steps,
        trace_req,
    );
    spinner.finish_and_clear();
    let r = r?;
    model::interrupt::polled(true);
    let metrics = model::metrics::finish(case, &r.raw[0]);
    if let (Some(path), Some(rows)) = (&args.out, &r.trace) {
        let mut f = AtomicFile::create(path)?;
        let io = |e| Error::io(path, e);
        writeln!(f.writer(), "{}", trace::COLUMNS).map_err(io)?;
        for (k, row) in rows.iter().enumerate() {
            let t = (k as u64 * args.every as u64) as f64 * case.dt_s;
            writeln!(f.writer(), "{}", trace::row(t, row)).map_err(io)?;
        }
        if model::interrupt::requested().is_some() {
            drop(f);
            model::interrupt::exit_interrupted(&format!(
                "simulate stopped while writing {}; nothing written",
                path.display()
            ));
        }
        model::output::commit(f, args.overwrite)?;
    }
    model::interrupt::polled(false);
    print_metrics(
        &metrics,
        case.scenario,
        start.elapsed().as_secs_f64(),
        &g.info(),
    );
    Ok(())
}

/// Seconds a single case runs before its progress bar appears.
const PROGRESS_AFTER_S: f64 = 1.0;

/// The progress bar of one long case on the CPU: steps done, rate, ETA, on stderr when it is a
/// terminal and the case has run for [`PROGRESS_AFTER_S`] (a short case shows nothing).
struct StepProgress {
    n_steps: u32,
    start: std::time::Instant,
    last: std::cell::Cell<u32>,
    bar: std::cell::OnceCell<indicatif::ProgressBar>,
    terminal: bool,
}

impl StepProgress {
    fn new(n_steps: u32) -> Self {
        use std::io::IsTerminal;
        StepProgress {
            n_steps,
            start: std::time::Instant::now(),
            last: std::cell::Cell::new(0),
            bar: std::cell::OnceCell::new(),
            terminal: std::io::stderr().is_terminal(),
        }
    }

    /// Step `n` is about to run; always `true` (the watcher's "go on").
    fn at(&self, n: u32) -> bool {
        self.last.set(n);
        if !self.terminal {
            return true;
        }
        if let Some(b) = self.bar.get() {
            b.set_position(n as u64);
        } else if self.start.elapsed().as_secs_f64() >= PROGRESS_AFTER_S {
            let b =
                indicatif::ProgressBar::new(self.n_steps as u64).with_elapsed(self.start.elapsed());
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40.cyan/blue} {pos}/{len} steps  {per_sec}  elapsed {elapsed}  ETA {eta}  (Ctrl-C stops, writing nothing)",
                )
                .expect("valid template"),
            );
            b.set_position(n as u64);
            // the rate and ETA from here on, not from a jump to step n
            b.reset_eta();
            let _ = self.bar.set(b);
        }
        true
    }

    /// Clears the bar; returns the last step reached.
    fn finish(&self) -> u32 {
        if let Some(b) = self.bar.get() {
            b.finish_and_clear();
        }
        self.last.get()
    }
}

/// `simulate --backend gpu`: the kernel reports no progress, so a spinner with the elapsed time
/// (stderr, when it is a terminal).
fn gpu_spinner(n_steps: u32) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let s = indicatif::ProgressBar::new_spinner();
    s.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} GPU: {msg}, elapsed {elapsed}  (Ctrl-C stops, writing nothing)",
        )
        .expect("valid template"),
    );
    s.set_message(format!("{n_steps} steps"));
    s.enable_steady_tick(std::time::Duration::from_millis(200));
    s
}
