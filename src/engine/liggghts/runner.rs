//! Starting LIGGGHTS: `liggghts -in in.liggghts` with an argument list (never a shell), in the
//! run folder, standard output and error into `liggghts.log`, stopped with its whole process
//! group (`mpirun`'s ranks too) when it runs past its time limit ([`process`]). Every file it
//! wrote is kept, whatever happened.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::engine::process::{self, Ended};
use crate::error::{Error, Result};

/// The log LIGGGHTS' output goes to, in the run folder.
pub const LOG: &str = "liggghts.log";

/// How to start LIGGGHTS.
#[derive(Clone, Debug)]
pub struct Runner {
    /// The executable (looked up on PATH when it has no slash).
    pub binary: PathBuf,
    /// Wall-clock limit.
    pub timeout: Duration,
    /// MPI ranks: more than one runs `MPIRUN --allow-run-as-root -np N BINARY -in DECK` (the
    /// deck then needs `processors * * *`, see `deck::generate_for`).
    pub ranks: usize,
    /// The MPI launcher (looked up on PATH when it has no slash).
    pub mpirun: PathBuf,
}

impl Default for Runner {
    fn default() -> Self {
        Runner {
            binary: PathBuf::from("liggghts"),
            timeout: Duration::from_secs(3600),
            ranks: 1,
            mpirun: PathBuf::from("mpirun"),
        }
    }
}

/// Whether `liggghts` can be found on PATH (for tests that skip without it).
pub fn available() -> bool {
    on_path("liggghts")
}

pub use crate::engine::process::{on_path, tail};

/// What a finished run reports.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Finished {
    /// Wall-clock time of the process, s.
    pub wall_time_s: f64,
    /// LIGGGHTS' own `Loop time of T`, s, when logged.
    pub loop_time_s: Option<f64>,
    /// `Dangerous builds = N` (neighbour lists rebuilt too late), when logged.
    pub dangerous_builds: Option<u64>,
}

impl Runner {
    /// Runs `deck` (a file name in `dir`) in `dir`.
    pub fn run(&self, dir: &Path, deck: &str) -> Result<Finished> {
        let log_path = dir.join(LOG);
        let log = std::fs::File::create(&log_path).map_err(|e| Error::io(&log_path, e))?;
        let err = log.try_clone().map_err(|e| Error::io(&log_path, e))?;
        let start = Instant::now();
        // `-screen none` crashes LIGGGHTS 3.8 once a mesh is read (docs/engines.md): keep the screen
        // output and send it to the log instead.
        let (program, mut cmd) = if self.ranks > 1 {
            let mut c = Command::new(&self.mpirun);
            c.arg("--allow-run-as-root")
                .arg("-np")
                .arg(self.ranks.to_string())
                .arg(&self.binary);
            (&self.mpirun, c)
        } else {
            (&self.binary, Command::new(&self.binary))
        };
        cmd.arg("-in")
            .arg(deck)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err);
        let mut child = process::spawn(&mut cmd).map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound && self.ranks > 1 {
                Error::Run(format!(
                    "cannot start {}: not found. Install Open MPI (Debian/Ubuntu package \
                     `openmpi-bin`), or run with one rank",
                    program.display()
                ))
            } else if e.kind() == std::io::ErrorKind::NotFound {
                Error::Run(format!(
                    "cannot start {}: not found. Install LIGGGHTS 3.8 (Debian/Ubuntu package \
                     `liggghts`: apt-get install liggghts)",
                    self.binary.display()
                ))
            } else {
                Error::Run(format!("cannot start {}: {e}", program.display()))
            }
        })?;
        let ended = process::wait(&mut child, start, self.timeout)
            .map_err(|e| Error::Run(format!("waiting for {}: {e}", program.display())))?;
        let status = match ended {
            Ended::Exited(s) => s,
            Ended::TimedOut => {
                return Err(Error::Run(format!(
                    "LIGGGHTS ({}) ran past its time limit of {:.0} s (--time-limit) and was \
                     stopped with its process group; files kept in {}; last lines of {}:\n{}",
                    program.display(),
                    self.timeout.as_secs_f64(),
                    dir.display(),
                    log_path.display(),
                    tail(&log_path, 20)
                )));
            }
        };
        let wall_time_s = start.elapsed().as_secs_f64();
        let text =
            String::from_utf8_lossy(&std::fs::read(&log_path).unwrap_or_default()).into_owned();
        // LIGGGHTS can exit 0 after `ERROR:` on some paths; treat either as a failure.
        let error_line = text.lines().find(|l| l.starts_with("ERROR"));
        if !status.success() || error_line.is_some() {
            let what = if status.success() {
                format!(
                    "exited with status 0 after {:?}",
                    error_line.unwrap_or_default()
                )
            } else {
                process::describe(status)
            };
            return Err(Error::Run(format!(
                "LIGGGHTS ({}) {what}; files kept in {}; last lines of {}:\n{}",
                program.display(),
                dir.display(),
                log_path.display(),
                tail(&log_path, 20)
            )));
        }
        let loop_time_s = text
            .lines()
            .find_map(|l| l.strip_prefix("Loop time of "))
            .and_then(|r| r.split_whitespace().next())
            .and_then(|t| t.parse().ok());
        let dangerous_builds = text
            .lines()
            .find_map(|l| l.strip_prefix("Dangerous builds = "))
            .and_then(|t| t.trim().parse().ok());
        Ok(Finished {
            wall_time_s,
            loop_time_s,
            dangerous_builds,
        })
    }
}
