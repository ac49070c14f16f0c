//! Ctrl-C (SIGINT) and SIGTERM: say how far the run got and how to finish it, then exit 130
//! (SIGINT) or 143 (SIGTERM), the shell's codes for those signals.
//!
//! The signal handler only stores the signal number (all a handler may safely do); a watcher
//! thread prints the message and exits. Sweeps: rows are appended and flushed per chunk, so
//! what is on disk is a whole number of rows with their checksums, which `--resume` continues
//! from. Between sweeps (`paper`) the message is the run's [`context`]. A run that must clean
//! up before it ends (`simulate` with a trace file open) asks to be [`polled`]: the watcher
//! then leaves the stop to the run, which checks [`requested`] and ends with
//! [`exit_interrupted`] once its temporary file is gone (a second signal ends it at once).
//!
//! A host process with signal handling of its own (the Python package, whose Ctrl-C is
//! Python's `KeyboardInterrupt`) calls [`embedded`] first: no handler and no watcher are
//! installed, nothing exits the process, and the host asks a running sweep to stop with
//! [`request`]. The engine then checks [`stopping`] between cases and chunks and ends with
//! [`interrupted`]'s error (the watcher's message), the rows already on disk kept for `--resume`.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicI32, AtomicU32, AtomicU64, Ordering};

static SIGNAL: AtomicI32 = AtomicI32::new(0);
static COUNT: AtomicU32 = AtomicU32::new(0);
static ROWS: AtomicU64 = AtomicU64::new(0);
static POLLED: AtomicBool = AtomicBool::new(false);
static RUN: Mutex<Option<(PathBuf, u64)>> = Mutex::new(None);
static CONTEXT: Mutex<Option<String>> = Mutex::new(None);
static EMBEDDED: AtomicBool = AtomicBool::new(false);

extern "C" fn on_signal(sig: libc::c_int) {
    SIGNAL.store(sig, Ordering::SeqCst);
    COUNT.fetch_add(1, Ordering::SeqCst);
}

/// Installs the handler and the watcher thread (once).
fn install() {
    if EMBEDDED.load(Ordering::SeqCst) {
        return;
    }
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // SAFETY: `on_signal` only stores into atomics, which is async-signal-safe.
        unsafe {
            libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
            libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
        }
        std::thread::spawn(|| {
            loop {
                std::thread::sleep(std::time::Duration::from_millis(20));
                let sig = SIGNAL.load(Ordering::SeqCst);
                if sig == 0 || (POLLED.load(Ordering::SeqCst) && COUNT.load(Ordering::SeqCst) < 2) {
                    continue;
                }
                eprintln!("\n{}", message());
                std::process::exit(128 + sig);
            }
        });
    });
}

/// What the watcher says on a signal.
fn message() -> String {
    let run = RUN.lock().unwrap_or_else(|e| e.into_inner()).clone();
    let context = CONTEXT.lock().unwrap_or_else(|e| e.into_inner()).clone();
    match (run, context) {
        (Some((out, total)), _) => format!(
            "interrupted: {} of {total} rows are on disk in {}; run the same command with --resume to finish",
            ROWS.load(Ordering::SeqCst),
            out.display()
        ),
        (None, Some(c)) => format!("interrupted: {c}"),
        (None, None) => "interrupted".into(),
    }
}

/// From now on a SIGINT or SIGTERM reports `total` rows' progress in `out` (`done` already
/// on disk) and exits.
pub fn watch(out: &Path, total: u64, done: u64) {
    ROWS.store(done, Ordering::SeqCst);
    *RUN.lock().unwrap_or_else(|e| e.into_inner()) = Some((out.to_path_buf(), total));
    install();
}

/// `n` rows (with their checksums) are now on disk.
pub fn rows_on_disk(n: u64) {
    ROWS.store(n, Ordering::SeqCst);
}

/// The run has ended: a signal now only says so (or the [`context`]).
pub fn done() {
    *RUN.lock().unwrap_or_else(|e| e.into_inner()) = None;
}

/// What a signal outside a sweep says after `interrupted: ` (`None`: nothing more); the
/// handler is installed from now on.
pub fn context(what: Option<String>) {
    *CONTEXT.lock().unwrap_or_else(|e| e.into_inner()) = what;
    install();
}

/// With `on`, the first signal is left to the run ([`requested`]); a second one still exits.
pub fn polled(on: bool) {
    POLLED.store(on, Ordering::SeqCst);
    install();
}

/// The signal received, if any.
pub fn requested() -> Option<i32> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        s => Some(s),
    }
}

/// The process is a host with signal handling of its own (the Python package): from now on no
/// signal handler or watcher is installed (and none was before, if this comes first), nothing
/// here exits the process, and a stop is asked with [`request`].
pub fn embedded() {
    EMBEDDED.store(true, Ordering::SeqCst);
}

/// An embedded host asks the running work to stop, as signal `sig` would (e.g. `libc::SIGINT`).
pub fn request(sig: i32) {
    SIGNAL.store(sig, Ordering::SeqCst);
    COUNT.fetch_add(1, Ordering::SeqCst);
}

/// An embedded host starts new work: a stop asked before is forgotten.
pub fn clear() {
    SIGNAL.store(0, Ordering::SeqCst);
    COUNT.store(0, Ordering::SeqCst);
}

/// Whether embedded work was asked to stop ([`request`]); always `false` outside [`embedded`]
/// mode, where the watcher ends the process instead.
pub fn stopping() -> bool {
    EMBEDDED.load(Ordering::SeqCst) && SIGNAL.load(Ordering::SeqCst) != 0
}

/// The error that embedded work ends with when it stops on [`request`]: the watcher's message
/// (for a sweep: the rows on disk and that `--resume` finishes it).
pub fn interrupted() -> crate::error::Error {
    crate::error::Error::Interrupted(message())
}

/// Ends a polled run that stopped on a signal: prints `interrupted: {what}` and exits with
/// the signal's code (130 for SIGINT).
pub fn exit_interrupted(what: &str) -> ! {
    eprintln!("\ninterrupted: {what}");
    std::process::exit(128 + requested().unwrap_or(libc::SIGINT));
}
