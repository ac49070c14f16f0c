//! The progress bar of a run.

/// The progress bar: rows on disk as its position, cases integrated but not yet written as
/// its message.
pub(super) struct Progress {
    pb: indicatif::ProgressBar,
    computed: std::sync::atomic::AtomicU64,
}

impl Progress {
    pub(super) fn new(len: u64, done: u64, quiet: bool) -> Self {
        Progress {
            pb: progress_bar(len, done, quiet),
            computed: std::sync::atomic::AtomicU64::new(0),
        }
    }

    /// `n` more cases integrated (called from the backend's threads).
    pub(super) fn computing(&self, n: usize) {
        use std::sync::atomic::Ordering::Relaxed;
        let c = self.computed.fetch_add(n as u64, Relaxed) + n as u64;
        self.pb.set_message(format!("(+{c} computing)"));
    }

    /// Rows up to `on_disk` written.
    pub(super) fn on_disk(&self, on_disk: u64) {
        use std::sync::atomic::Ordering::Relaxed;
        self.computed
            .fetch_sub(on_disk.min(self.computed.load(Relaxed)), Relaxed);
        self.pb.set_message("");
        self.pb.set_position(on_disk);
    }

    pub(super) fn finish(&self) {
        self.pb.finish_and_clear();
    }
}

fn progress_bar(len: u64, done: u64, quiet: bool) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let pb = indicatif::ProgressBar::new(len);
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40.cyan/blue} {pos}/{len} cases on disk {msg}  {per_sec}  elapsed {elapsed}  ETA {eta}",
        )
        .expect("valid template"),
    );
    pb.set_position(done);
    pb.reset_eta();
    pb
}
