//! Progress of long runs: a bar with an ETA on a terminal, a plain line every 10 % otherwise
//! (CI logs).

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

static SILENT: AtomicBool = AtomicBool::new(false);

/// Silences every later stage's progress in this process (`demx verify` reports per run
/// instead: a dozen runs side by side would interleave their bars).
pub fn silence() {
    SILENT.store(true, Ordering::Relaxed);
}

/// Progress of one stage.
pub struct Progress {
    bar: Option<ProgressBar>,
    label: String,
    total: u64,
    next_line: u64,
    start: std::time::Instant,
}

impl Progress {
    /// Progress over `total` steps of the stage `label`.
    pub fn new(label: &str, total: u64) -> Progress {
        let terminal = std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
        let quiet = std::env::var_os("DEMX_QUIET").is_some() || SILENT.load(Ordering::Relaxed);
        let bar = (terminal && !quiet).then(|| {
            let b = ProgressBar::new(total);
            if let Ok(style) = ProgressStyle::with_template(
                "{msg:>8} [{bar:40}] {pos}/{len} steps, {per_sec}, ETA {eta}",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            b.set_message(label.to_string());
            b
        });
        Progress {
            bar,
            label: label.to_string(),
            total: if quiet { 0 } else { total },
            next_line: total / 10,
            start: std::time::Instant::now(),
        }
    }

    /// `done` steps are finished.
    pub fn set(&mut self, done: u64) {
        if let Some(b) = &self.bar {
            b.set_position(done);
        } else if self.total >= 10_000 && done >= self.next_line {
            let el = self.start.elapsed().as_secs_f64();
            let eta = el * (self.total - done.min(self.total)) as f64 / done.max(1) as f64;
            eprintln!(
                "{}: {done}/{} steps ({:.0} %), {el:.1} s elapsed, ETA {eta:.1} s",
                self.label,
                self.total,
                100.0 * done as f64 / self.total as f64
            );
            self.next_line += self.total / 10;
        }
    }

    /// The stage is over.
    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}

/// One line of progress on stderr (a calibration's evaluation), unless `DEMX_QUIET` is set; not
/// affected by [`silence`], which is for the bars of the runs themselves.
pub fn line(message: &str) {
    if std::env::var_os("DEMX_QUIET").is_none() {
        eprintln!("{message}");
    }
}
