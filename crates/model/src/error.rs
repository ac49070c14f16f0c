//! The library's one error type. Every variant is a user-facing problem (exit code 2) unless
//! noted.

use std::path::PathBuf;

/// Errors of rotorsweep.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A case parameter has a value outside what is allowed. The library names the parameter
    /// only (as in sweep files and `cases.csv`); the command line adds its flag
    /// (the binary's `cli::case_args::name_flags`), a sweep the file, line and case.
    #[error("{name} = {value}: must be {allowed}")]
    Param {
        /// Parameter name, as in sweep files and CSV columns.
        name: &'static str,
        /// The offending value.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A sweep file is malformed or names something unknown.
    #[error("{path}: {msg}")]
    SweepFile {
        /// The sweep file.
        path: PathBuf,
        /// What is wrong, naming the key (and line when known) and what is allowed.
        msg: String,
    },
    /// Any other bad input (command-line value, output directory state).
    #[error("{0}")]
    Input(String),
    /// No GPU adapter matched, or the adapter lacks a needed feature.
    #[error("{0}")]
    NoAdapter(String),
    /// A GPU operation failed after the device was set up (a bug or driver problem; exit 1).
    #[error("GPU: {0}")]
    Gpu(String),
    /// `sweep --check`: the GPU and CPU results disagree beyond the bar (exit 1).
    #[error("check failed: {0}")]
    Check(String),
    /// Rendering a picture failed (exit 1).
    #[error("picture: {0}")]
    Plot(String),
    /// Reading or writing a file failed (exit 1). The cause is part of the message, not an
    /// error source, so `{:#}` prints the operating system's words once.
    #[error("{path}: {cause}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        cause: std::io::Error,
    },
    /// A run embedded in a host process (the Python package) stopped because the host asked it
    /// to ([`crate::interrupt::request`]); the message says what is on disk (exit 130, as a
    /// SIGINT).
    #[error("{0}")]
    Interrupted(String),
}

impl Error {
    /// A [`Error::Param`] from any displayable value.
    pub fn param(
        name: &'static str,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::Param {
            name,
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// An [`Error::Io`] for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause: source,
        }
    }

    /// The process exit code: 2 for bad input, 1 for failures of the run itself.
    pub fn exit_code(&self) -> i32 {
        match self {
            Error::Param { .. }
            | Error::SweepFile { .. }
            | Error::Input(_)
            | Error::NoAdapter(_) => 2,
            Error::Gpu(_) | Error::Check(_) | Error::Plot(_) | Error::Io { .. } => 1,
            Error::Interrupted(_) => 128 + libc::SIGINT,
        }
    }
}
