//! Starting YADE: `yade -n -j N -x script.py` with an argument list (never a shell), in the run
//! folder, `OMP_WAIT_POLICY=PASSIVE` (with a busy core, OpenMP's default spinning made `-j 2` 12×
//! slower than `-j 1`, docs/engines.md), standard output and error into `yade.log`, stopped with its
//! whole process group when it runs past its time limit ([`process`]). Every file it wrote is
//! kept, whatever happened.
//!
//! Note for users who care about open ports: every `yade` process opens a TCP Python prompt on
//! localhost (guarded by an auth cookie) and an XML-RPC info server while it runs.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use crate::engine::process::{self, Ended};
use crate::error::{Error, Result};

/// The log YADE's output goes to, in the run folder.
pub const LOG: &str = "yade.log";

/// How to start YADE.
#[derive(Clone, Debug)]
pub struct Runner {
    /// The executable (looked up on PATH when it has no slash).
    pub binary: PathBuf,
    /// Wall-clock limit.
    pub timeout: Duration,
    /// OpenMP threads (`-j N`); capped at the cores this process may use.
    pub threads: usize,
}

impl Default for Runner {
    fn default() -> Self {
        Runner {
            binary: PathBuf::from("yade"),
            timeout: Duration::from_secs(3600),
            threads: 1,
        }
    }
}

/// Whether `yade` can be found on PATH (for tests that skip without it).
pub fn available() -> bool {
    on_path("yade")
}

pub use crate::engine::process::{on_path, tail};

/// What a finished run reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Finished {
    /// Wall-clock time of the process (start-up included, several seconds), s.
    pub wall_time_s: f64,
    /// YADE's own `O.realtime` after the run, s (from the script's completion file): the time
    /// since YADE started, its start-up and the script's building of the bodies included.
    pub realtime_s: Option<f64>,
    /// The time of the `O.run` calls alone, s, where the script measures it (the timing script
    /// of `demx bench`).
    pub loop_s: Option<f64>,
    /// `O.iter` after the run (the full script's last recording iteration makes it steps + 1).
    pub iterations: Option<u64>,
    /// Threads YADE was given.
    pub threads: usize,
    /// The memory of its processes.
    pub memory: crate::engine::process::Memory,
}

impl Runner {
    /// Runs `script` (a file name in `dir`) in `dir`. The script must write `done` (the
    /// completion file named by the caller) when it reaches its end: YADE can exit 0 after an
    /// exception in a `-x` script, so the exit status alone proves nothing.
    ///
    /// `heartbeat`, if any, reports its progress (its log being [`LOG`] and its steps read by
    /// [`step_of`]).
    pub fn run(
        &self,
        dir: &Path,
        script: &str,
        done: &str,
        heartbeat: Option<&process::Heartbeat>,
    ) -> Result<Finished> {
        let log_path = dir.join(LOG);
        let _ = std::fs::remove_file(dir.join(done));
        let log = std::fs::File::create(&log_path).map_err(|e| Error::io(&log_path, e))?;
        let err = log.try_clone().map_err(|e| Error::io(&log_path, e))?;
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let threads = self.threads.clamp(1, cores);
        let start = Instant::now();
        let mut child = self.spawn(dir, script, threads, log, err)?;
        let ended = process::wait(&mut child, start, self.timeout, heartbeat)
            .map_err(|e| Error::Run(format!("waiting for {}: {e}", self.binary.display())))?;
        let (status, memory) = match ended {
            Ended::Exited(s, m) => (s, m),
            Ended::TimedOut => {
                return Err(Error::Run(format!(
                    "YADE ({}) ran past its time limit of {:.0} s (--time-limit) and was stopped \
                     with its process group; files kept in {}; last lines of {}:\n{}",
                    self.binary.display(),
                    self.timeout.as_secs_f64(),
                    dir.display(),
                    log_path.display(),
                    tail(&log_path, 20)
                )));
            }
        };
        let wall_time_s = start.elapsed().as_secs_f64();
        let done_text = std::fs::read_to_string(dir.join(done)).ok();
        if !status.success() || done_text.is_none() {
            return Err(self.unfinished(dir, &log_path, status, done_text.is_some()));
        }
        let done = done_text
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .unwrap_or_default();
        Ok(Finished {
            wall_time_s,
            realtime_s: done["realtime"].as_f64(),
            loop_s: done["loop_s"].as_f64(),
            iterations: done["iterations"].as_u64(),
            threads,
            memory,
        })
    }

    /// Starts YADE on `script` in `dir` with `threads` OpenMP threads, its standard output into
    /// `log` and its standard error into `err`.
    fn spawn(
        &self,
        dir: &Path,
        script: &str,
        threads: usize,
        log: std::fs::File,
        err: std::fs::File,
    ) -> Result<Child> {
        let mut cmd = Command::new(&self.binary);
        cmd.arg("-n")
            .arg("-j")
            .arg(threads.to_string())
            .arg("-x")
            .arg(script)
            .current_dir(dir)
            .env("OMP_WAIT_POLICY", "PASSIVE")
            .env("OMP_NUM_THREADS", threads.to_string())
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err);
        process::spawn(&mut cmd).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                Error::Run(format!(
                    "cannot start {}: not found. Install YADE 2023.02 (Debian/Ubuntu package \
                     `yade`: apt-get install yade)",
                    self.binary.display()
                ))
            } else {
                Error::Run(format!("cannot start {}: {e}", self.binary.display()))
            }
        })
    }

    /// The error of a run that exited with `status` without proving it reached the script's end
    /// (`done_seen`: whether the completion file was written).
    fn unfinished(
        &self,
        dir: &Path,
        log_path: &Path,
        status: ExitStatus,
        done_seen: bool,
    ) -> Error {
        let what = match (status.success(), done_seen) {
            (true, _) => "exited with status 0, but the script did not reach its end".into(),
            (false, true) => process::describe(status),
            (false, false) => format!(
                "{}, before the script reached its end",
                process::describe(status)
            ),
        };
        Error::Run(format!(
            "YADE ({}) {what}; files kept in {}; last lines of {}:\n{}",
            self.binary.display(),
            dir.display(),
            log_path.display(),
            tail(log_path, 20)
        ))
    }
}

/// The step of the script's progress line, `demx: step N of M` (printed and flushed every tenth
/// of the run by its recorder).
pub fn step_of(line: &str) -> Option<u64> {
    line.strip_prefix("demx: step ")?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_is_read_from_the_scripts_progress_lines_only() {
        assert_eq!(step_of("demx: step 1200 of 12000"), Some(1200));
        assert_eq!(step_of("demx: YADE finished 12000 steps in 3.2 s"), None);
        assert_eq!(step_of("step 5"), None);
    }
}
