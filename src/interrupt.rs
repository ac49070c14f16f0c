//! Ctrl-C (SIGINT) and SIGTERM during a sweep: say how far the run got and how to finish it,
//! then exit 130 (SIGINT) or 143 (SIGTERM), the shell's codes for those signals.
//!
//! The signal handler only stores the signal number (all a handler may safely do); a watcher
//! thread prints the message and exits. Rows are appended and flushed per chunk, so what is
//! on disk is a whole number of rows with their checksums, which `--resume` continues from.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicI32, AtomicU64, Ordering};

static SIGNAL: AtomicI32 = AtomicI32::new(0);
static ROWS: AtomicU64 = AtomicU64::new(0);
static RUN: Mutex<Option<(PathBuf, u64)>> = Mutex::new(None);

extern "C" fn on_signal(sig: libc::c_int) {
    SIGNAL.store(sig, Ordering::SeqCst);
}

/// From now on a SIGINT or SIGTERM reports `total` rows' progress in `out` (`done` already
/// on disk) and exits.
pub fn watch(out: &Path, total: u64, done: u64) {
    ROWS.store(done, Ordering::SeqCst);
    *RUN.lock().unwrap_or_else(|e| e.into_inner()) = Some((out.to_path_buf(), total));
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // SAFETY: `on_signal` only stores into an atomic, which is async-signal-safe.
        unsafe {
            libc::signal(libc::SIGINT, on_signal as *const () as libc::sighandler_t);
            libc::signal(libc::SIGTERM, on_signal as *const () as libc::sighandler_t);
        }
        std::thread::spawn(|| {
            loop {
                std::thread::sleep(std::time::Duration::from_millis(20));
                let sig = SIGNAL.load(Ordering::SeqCst);
                if sig == 0 {
                    continue;
                }
                let run = RUN.lock().unwrap_or_else(|e| e.into_inner()).clone();
                match run {
                    Some((out, total)) => eprintln!(
                        "\ninterrupted: {} of {total} rows are on disk in {}; run the same command with --resume to finish",
                        ROWS.load(Ordering::SeqCst),
                        out.display()
                    ),
                    None => eprintln!("\ninterrupted"),
                }
                std::process::exit(128 + sig);
            }
        });
    });
}

/// `n` rows (with their checksums) are now on disk.
pub fn rows_on_disk(n: u64) {
    ROWS.store(n, Ordering::SeqCst);
}

/// The run has ended: a signal now only says so.
pub fn done() {
    *RUN.lock().unwrap_or_else(|e| e.into_inner()) = None;
}
