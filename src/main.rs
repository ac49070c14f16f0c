//! The `rotorsweep` command: parse, run, print the error chain, exit.

use clap::Parser;

fn main() {
    ensure_runtime_dir();
    let cli = rotorsweep::cli::Cli::parse();
    if let Err(e) = rotorsweep::cli::run(cli) {
        eprintln!("error: {e:#}");
        let code = e
            .downcast_ref::<rotorsweep::Error>()
            .map(|e| e.exit_code())
            .unwrap_or(1);
        std::process::exit(code);
    }
}

/// Without `XDG_RUNTIME_DIR`, the Vulkan loader's window-system probing prints
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` (twice) on stderr, which
/// a user reads as a failure of rotorsweep. When it is unset, point it at a private folder
/// (`$TMPDIR/rotorsweep-runtime-<uid>`, mode 0700, owned by this user); if that cannot be
/// had, leave the environment alone (the line is harmless).
fn ensure_runtime_dir() {
    use std::os::unix::fs::{DirBuilderExt, MetadataExt, PermissionsExt};
    if std::env::var_os("XDG_RUNTIME_DIR").is_some() {
        return;
    }
    let Ok(uid) = std::fs::metadata("/proc/self").map(|m| m.uid()) else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("rotorsweep-runtime-{uid}"));
    let _ = std::fs::DirBuilder::new().mode(0o700).create(&dir);
    let private = std::fs::symlink_metadata(&dir)
        .is_ok_and(|m| m.is_dir() && m.uid() == uid && m.permissions().mode() & 0o077 == 0);
    if private {
        // SAFETY: called first thing in `main`, before any other thread exists.
        unsafe { std::env::set_var("XDG_RUNTIME_DIR", &dir) };
    }
}
