//! `rotorsweep._engine`: the compiled part of the Python package `rotorsweep`
//! (python/rotorsweep/__init__.py wraps it; users never import this module).
//!
//! Every function calls the library crates the command line calls, with the same checks:
//! sweep files through [`sweep::runner`] and [`sweep::run`], backends through
//! [`sweep::backend_choice`], one case's parameters through [`model::inputs`]. Each runs the
//! engine on a worker thread with the GIL released; the calling thread waits in slices of
//! [`POLL`] and checks Python's signals between them. On a `KeyboardInterrupt` (Ctrl-C) it asks
//! the engine to stop ([`model::interrupt::request`]), waits for it (the rows already on disk
//! stay, as after a killed command-line run), and raises. Errors are raised as
//! `EngineError(kind, message)`; the Python side turns `kind` into its exception class.

use model::error::Error;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use std::path::PathBuf;
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;
use sweep::backend_choice::BackendChoice;
use sweep::{Opened, SweepOptions, SweepRun};

pyo3::create_exception!(
    _engine,
    EngineError,
    PyException,
    "An engine error: args are (kind, message); rotorsweep raises its own class per kind."
);

/// How often the waiting thread checks Python's signals.
const POLL: Duration = Duration::from_millis(50);

/// The kind of an engine error, as the Python side names its exception classes.
fn kind(e: &Error) -> &'static str {
    match e {
        Error::Param { .. } => "parameter",
        Error::SweepFile { .. } => "sweep_file",
        Error::Input(_) => "input",
        Error::NoAdapter(_) | Error::Gpu(_) => "backend",
        Error::Check(_) => "check",
        Error::Plot(_) => "plot",
        Error::Io { .. } => "io",
        Error::Interrupted(_) => "interrupted",
    }
}

/// An engine error as the Python exception `EngineError(kind, message)`.
fn raise(e: Error) -> PyErr {
    EngineError::new_err((kind(&e), e.to_string()))
}

/// Runs `work` on a worker thread with the GIL released, checking Python's signals every
/// [`POLL`]; a `KeyboardInterrupt` asks the engine to stop and is raised once it has.
fn run_detached<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> Result<T, Error> + Send + 'static,
) -> PyResult<T> {
    model::interrupt::clear();
    let (tx, mut rx) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    let mut signal: Option<PyErr> = None;
    loop {
        let (back, got) = py.detach(move || {
            let got = rx.recv_timeout(POLL);
            (rx, got)
        });
        rx = back;
        match got {
            Ok(result) => {
                let _ = worker.join();
                model::interrupt::clear();
                return match (result, signal) {
                    (Err(e), _) => Err(raise(e)),
                    // the work ended before it saw the stop: the interrupt still stands
                    (Ok(_), Some(s)) => Err(s),
                    (Ok(v), None) => Ok(v),
                };
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => {
                let _ = worker.join();
                model::interrupt::clear();
                return Err(EngineError::new_err((
                    "internal",
                    "the engine thread panicked (a bug: please report it with the input)",
                )));
            }
        }
        if signal.is_none()
            && let Err(e) = py.check_signals()
        {
            model::interrupt::request(libc::SIGINT);
            signal = Some(e);
        }
    }
}

/// The table entries of `params` (name, text) in table order; an unknown name is a
/// `parameter` error listing the known ones.
fn given(
    params: Vec<(String, String)>,
) -> PyResult<Vec<(&'static model::case::params::ParamSpec, String)>> {
    let mut out = Vec::with_capacity(params.len());
    for (name, text) in params {
        let spec = model::inputs::param(&name)
            .map_err(|e| EngineError::new_err(("parameter", e.to_string())))?;
        out.push((spec, text));
    }
    let pos = |n: &str| model::case::params::PARAMS.iter().position(|t| t.name == n);
    out.sort_by_key(|(s, _)| pos(s.name));
    Ok(out)
}

/// Runs a sweep file (`source` a path, or TOML text when `is_text`) into folder `out`, as
/// `rotorsweep sweep` does; returns the folder and the kind of run (`plain`, `map`, `line`,
/// `optimize`).
#[pyfunction]
#[pyo3(signature = (source, is_text, out, backend=None, precision=None, threads=0, chunk=None, resume=false, quiet=true, format=None))]
#[allow(clippy::too_many_arguments)]
fn run_sweep(
    py: Python<'_>,
    source: String,
    is_text: bool,
    out: String,
    backend: Option<String>,
    precision: Option<String>,
    threads: usize,
    chunk: Option<u64>,
    resume: bool,
    quiet: bool,
    format: Option<String>,
) -> PyResult<(String, String)> {
    run_detached(py, move || {
        // as `sweep --format`: the sweep file's `format` key unless given
        let format = format
            .as_deref()
            .map(|f| {
                sweep::folder::OutputFormats::parse(f)
                    .map_err(|m| Error::Input(format!("format {m}")))
            })
            .transpose()?;
        let (file, mut plan, text) = if is_text {
            let file = PathBuf::from("<sweep text>");
            let plan = sweep::file::parse(&file, &source)?;
            (file, plan, source)
        } else {
            let file = PathBuf::from(&source);
            let (plan, text) = sweep::runner::read(&file)?;
            (file, plan, text)
        };
        if let Some(f) = format {
            plan.format = f;
        }
        let choice = BackendChoice {
            backend,
            precision,
            threads,
            ..BackendChoice::default()
        };
        let open = || {
            let c = choice.open("auto", quiet)?;
            Ok(Opened {
                backend: c.backend,
                gpu: c.gpu,
            })
        };
        let opts = SweepOptions {
            sweep_file: file,
            sweep_text: text,
            out: Some(PathBuf::from(&out)),
            shard: None,
            chunk,
            check: false,
            resume,
            repair: false,
            allow_mixed: false,
            dry_run: false,
            quiet,
            check_threads: threads,
            open: &open,
        };
        let kind = match sweep::run(&plan, &opts)? {
            SweepRun::DryRun { .. } => "dry_run",
            SweepRun::Plain { .. } => "plain",
            SweepRun::Map { .. } => "map",
            SweepRun::Optimize { .. } => "optimize",
            SweepRun::Line { .. } => "line",
        };
        Ok((out, kind.to_string()))
    })
}

/// What [`simulate`] returns: outcome, metrics (name, text), trace column names, the trace as
/// little-endian f64 bytes (row-major), the wall time.
type Simulated<'py> = (
    String,
    Vec<(String, String)>,
    Vec<String>,
    Bound<'py, PyBytes>,
    f64,
);

/// One case on the f64 CPU path, as `rotorsweep simulate --out`: the outcome, the metrics
/// (as `simulate` prints them) and every `every`-th step of the trace (`t_s` and the trace
/// CSV's columns).
#[pyfunction]
#[pyo3(signature = (scenario, params, every=10))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: Option<String>,
    params: Vec<(String, String)>,
    every: u32,
) -> PyResult<Simulated<'py>> {
    let given = given(params)?;
    if every == 0 {
        return Err(raise(Error::Input(
            "every = 0: must be a positive step count".into(),
        )));
    }
    let (outcome, metrics, columns, data, wall) = run_detached(py, move || {
        let p = model::inputs::case_params(scenario.as_deref(), &given)?;
        let case = model::analysis::controls::resolve_to_run(&p)?;
        let start = std::time::Instant::now();
        let integral = model::trace::has_integral(&case);
        let mut data: Vec<u8> = Vec::new();
        let dt = case.dt_s;
        let mut cb = |n: u32, tr: &model::cpu::StepTrace| {
            if n.is_multiple_of(every) {
                data.extend((n as f64 * dt).to_le_bytes());
                for v in model::trace::values(tr, integral) {
                    data.extend(v.to_le_bytes());
                }
            }
        };
        let mut reached = 0;
        let watch = |n: u32| {
            reached = n;
            !model::interrupt::stopping()
        };
        let Some((m, _raw)) = model::cpu::run_case_watched(&case, Some(&mut cb), watch) else {
            return Err(Error::Interrupted(format!(
                "interrupted: simulate stopped at step {reached} of {}; nothing returned",
                case.n_steps
            )));
        };
        // what `rotorsweep simulate` prints: the metrics the case's scenario defines
        let metrics: Vec<(String, String)> = m
            .reported(case.scenario)
            .into_iter()
            .map(|(k, v)| (k.to_string(), v))
            .collect();
        let columns = model::trace::header(integral)
            .split(',')
            .map(String::from)
            .collect();
        let wall = start.elapsed().as_secs_f64();
        Ok((m.outcome.name().to_string(), metrics, columns, data, wall))
    })?;
    Ok((outcome, metrics, columns, PyBytes::new(py, &data), wall))
}

/// The linearised closed loop of one case, as `rotorsweep linear [--speed-range R]` prints
/// it: (key, value) pairs, then `wall_s`.
#[pyfunction]
#[pyo3(signature = (scenario, params, speed_range=None))]
fn linear(
    py: Python<'_>,
    scenario: Option<String>,
    params: Vec<(String, String)>,
    speed_range: Option<String>,
) -> PyResult<Vec<(String, String)>> {
    let given = given(params)?;
    run_detached(py, move || {
        let case = model::inputs::case_params(scenario.as_deref(), &given)?.resolve()?;
        model::inputs::refuse_for_linear(&given)?;
        let range = speed_range
            .as_deref()
            .map(model::inputs::parse_speed_range)
            .transpose()?;
        let t = std::time::Instant::now();
        let zones = model::analysis::linear::IsoZones::default();
        let r = model::analysis::linear::analyse_with(&case, &zones, range.as_ref());
        let mut out = r.printed();
        let wall = model::util::fmt_f64(t.elapsed().as_secs_f64());
        out.push(("wall_s".into(), wall));
        Ok(out)
    })
}

/// The Campbell diagram of one case into folder `out`, as `rotorsweep campbell --out`: the
/// files written and the speeds (rpm) where the eigenvalues were not found.
#[pyfunction]
#[pyo3(signature = (params, out, rpm_range=None, frame="stationary".to_string(), overwrite=false, engine_orders="1,2,4".to_string(), all_modes=false))]
#[allow(clippy::too_many_arguments)] // the keywords of rotorsweep.campbell, one each
fn campbell(
    py: Python<'_>,
    params: Vec<(String, String)>,
    out: String,
    rpm_range: Option<String>,
    frame: String,
    overwrite: bool,
    engine_orders: String,
    all_modes: bool,
) -> PyResult<(Vec<String>, Vec<f64>)> {
    let given = given(params)?;
    run_detached(py, move || {
        let case = model::inputs::case_params(None, &given)?.resolve()?;
        model::inputs::refuse_for_campbell(None, &given)?;
        let rpms = match &rpm_range {
            Some(s) => model::inputs::parse_rpm_range(s)?,
            None => model::analysis::campbell::default_rpms(&case),
        };
        let orders = model::inputs::parse_orders(&engine_orders)?;
        let frame = model::inputs::parse_frame(&frame)?;
        let target = model::staged::StagedFolder::check(std::path::Path::new(&out), overwrite)?;
        let (c, files) = target.write(|dir| {
            plot::campbell::write_campbell(dir, &case, &rpms, &orders, frame, all_modes)
        })?;
        let unsolved = c.points.iter().filter(|p| !p.solved).map(|p| p.rpm);
        let files = files.iter().map(|p| p.display().to_string()).collect();
        Ok((files, unsolved.collect()))
    })
}

/// The cases of the finished results folder `folder` as an Arrow IPC stream
/// (`sweep::arrow_table::ipc_stream`: the typed table of docs/FORMATS.md, read through the
/// checked `cases.csv` reader), for `rotorsweep.load` to hand to pyarrow.
#[pyfunction]
fn cases_ipc<'py>(py: Python<'py>, folder: String) -> PyResult<Bound<'py, PyBytes>> {
    let bytes = run_detached(py, move || {
        sweep::arrow_table::ipc_stream(
            std::path::Path::new(&folder),
            sweep::arrow_table::Table::Cases,
        )
    })?;
    Ok(PyBytes::new(py, &bytes))
}

/// The parameter table: (name, unit, default, doc, command-line flag) per entry, in table
/// order (the order of `cases.csv`'s parameter columns).
#[pyfunction]
fn parameters() -> Vec<(String, String, String, String, String)> {
    model::case::params::PARAMS
        .iter()
        .map(|p| {
            (
                p.name.to_string(),
                p.unit.to_string(),
                p.default.to_string(),
                p.doc.to_string(),
                p.flag.to_string(),
            )
        })
        .collect()
}

/// The module: the functions above, `EngineError` and `__version__` (the crate's version).
#[pymodule]
fn _engine(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // Python keeps its own SIGINT handling (KeyboardInterrupt): the engine installs none
    model::interrupt::embedded();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("EngineError", m.py().get_type::<EngineError>())?;
    m.add_function(wrap_pyfunction!(run_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(linear, m)?)?;
    m.add_function(wrap_pyfunction!(campbell, m)?)?;
    m.add_function(wrap_pyfunction!(parameters, m)?)?;
    m.add_function(wrap_pyfunction!(cases_ipc, m)?)?;
    Ok(())
}
