//! Progress of long runs: a bar with an ETA on a terminal, a plain line every 10 % otherwise
//! (CI logs). The lines also go into the run's `run.log`, whatever the terminal, so a run looked
//! at afterwards (or one of `demx verify`'s, whose progress is silenced) shows how it went.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};

use indicatif::{ProgressBar, ProgressStyle};

use crate::run_folder::RunFolder;

static SILENT: AtomicBool = AtomicBool::new(false);

/// Silences every later stage's progress in this process (`demx verify` reports per run
/// instead: a dozen runs side by side would interleave their bars).
pub fn silence() {
    SILENT.store(true, Ordering::Relaxed);
}

/// Stages shorter than this many steps print no lines (they end before a line would help).
const LINES_FROM: u64 = 10_000;

/// Progress of one stage.
pub struct Progress<'a> {
    bar: Option<ProgressBar>,
    label: String,
    total: u64,
    quiet: bool,
    next_line: u64,
    start: std::time::Instant,
    folder: &'a RunFolder,
}

impl<'a> Progress<'a> {
    /// Progress over `total` steps of the stage `label` of the run in `folder`.
    pub fn new(label: &str, total: u64, folder: &'a RunFolder) -> Progress<'a> {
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
            total,
            quiet,
            next_line: total / 10,
            start: std::time::Instant::now(),
            folder,
        }
    }

    /// `done` steps are finished.
    pub fn set(&mut self, done: u64) {
        if let Some(b) = &self.bar {
            b.set_position(done);
        }
        if self.total < LINES_FROM || done < self.next_line {
            return;
        }
        let el = self.start.elapsed().as_secs_f64();
        let eta = el * (self.total - done.min(self.total)) as f64 / done.max(1) as f64;
        let line = format!(
            "{}: {done}/{} steps ({:.0} %), {el:.1} s elapsed, ETA {eta:.1} s",
            self.label,
            self.total,
            100.0 * done as f64 / self.total as f64
        );
        self.folder.note(&line);
        if self.bar.is_none() && !self.quiet {
            eprintln!("{line}");
        }
        // The next tenth after `done` (a resumed run starts past several).
        let tenth = self.total / 10;
        self.next_line = (done / tenth + 1) * tenth;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Every tenth of a long stage is a line of run.log, even when nothing is printed.
    #[test]
    fn lines_go_into_the_run_log() {
        let dir = tempfile::tempdir().unwrap();
        let folder = RunFolder::create(&dir.path().join("run"), true).unwrap();
        let mut p = Progress::new("run", 20_000, &folder);
        // Past three tenths at once (a resumed run), then step by step to the end.
        p.set(7_000);
        for done in (7_256..=20_000).step_by(256).chain([20_000]) {
            p.set(done);
        }
        p.finish();
        drop(folder);
        let log = std::fs::read_to_string(dir.path().join("run/run.log")).unwrap();
        let lines: Vec<&str> = log.lines().filter(|l| l.starts_with("run: ")).collect();
        assert_eq!(lines.len(), 8, "{log}");
        assert!(
            lines[0].starts_with("run: 7000/20000 steps (35 %)"),
            "{}",
            lines[0]
        );
        assert!(
            lines[7].starts_with("run: 20000/20000 steps (100 %)"),
            "{}",
            lines[7]
        );
    }
}
