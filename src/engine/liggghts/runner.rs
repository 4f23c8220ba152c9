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
    /// LIGGGHTS' own `Loop time of T`, s, when logged: the sum over the deck's `run` commands
    /// (one per wall removal, and the timing deck's `run 0` after the timed run).
    pub loop_time_s: Option<f64>,
    /// The steps those `Loop time of T on P procs for N steps with A atoms` lines count, summed:
    /// what the run did, which `demx bench` checks against the case's steps.
    pub loop_steps: Option<u64>,
    /// The atoms of the last such line.
    pub atoms: Option<u64>,
    /// `Dangerous builds = N` (neighbour lists rebuilt too late), when logged.
    pub dangerous_builds: Option<u64>,
    /// The memory of its processes (`mpirun` and the ranks with several ranks).
    pub memory: crate::engine::process::Memory,
}

/// What differs between the codes of the LAMMPS family this runner starts: LIGGGHTS 3.8 and
/// LAMMPS (src/engine/lammps/) take the same command line, write the same log lines
/// (`ERROR`, `Loop time of`, `Dangerous builds`) and the same thermo lines.
#[derive(Clone, Copy, Debug)]
pub struct Code {
    /// The code's name in messages.
    pub name: &'static str,
    /// How to install it, for the message of a missing binary.
    pub install: &'static str,
    /// The log its screen output goes to, in the run folder.
    pub log: &'static str,
    /// Arguments before `-in DECK`.
    pub args: &'static [&'static str],
}

/// LIGGGHTS 3.8: its screen output is the log.
pub const LIGGGHTS: Code = Code {
    name: "LIGGGHTS",
    install: "Install LIGGGHTS 3.8 (Debian/Ubuntu package `liggghts`: apt-get install liggghts)",
    log: LOG,
    args: &[],
};

impl Runner {
    /// Runs `deck` (a file name in `dir`) in LIGGGHTS in `dir`; `heartbeat`, if any, reports its
    /// progress (its log being [`LOG`] and its steps read by [`step_of`]).
    pub fn run(
        &self,
        dir: &Path,
        deck: &str,
        heartbeat: Option<&process::Heartbeat>,
    ) -> Result<Finished> {
        self.run_code(&LIGGGHTS, dir, deck, heartbeat)
    }

    /// Runs `deck` in `dir` in `code`, its screen output into `code.log`.
    pub fn run_code(
        &self,
        code: &Code,
        dir: &Path,
        deck: &str,
        heartbeat: Option<&process::Heartbeat>,
    ) -> Result<Finished> {
        let name = code.name;
        let log_path = dir.join(code.log);
        let log = std::fs::File::create(&log_path).map_err(|e| Error::io(&log_path, e))?;
        let err = log.try_clone().map_err(|e| Error::io(&log_path, e))?;
        let start = Instant::now();
        let (program, mut cmd) = self.command(code, dir, deck, log, err);
        let mut child = process::spawn(&mut cmd).map_err(|e| self.spawn_error(code, program, e))?;
        let ended = process::wait(&mut child, start, self.timeout, heartbeat)
            .map_err(|e| Error::Run(format!("waiting for {}: {e}", program.display())))?;
        let (status, memory) = match ended {
            Ended::Exited(s, m) => (s, m),
            Ended::TimedOut => {
                return Err(Error::Run(format!(
                    "{name} ({}) ran past its time limit of {:.0} s (--time-limit) and was \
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
        let LogFacts {
            error_line,
            loop_time_s,
            loop_steps,
            atoms,
            dangerous_builds,
        } = scan_log(&log_path);
        // LIGGGHTS (and LAMMPS) can exit 0 after `ERROR:` on some paths; treat either as a
        // failure.
        if !status.success() || error_line.is_some() {
            let what = if status.success() {
                format!(
                    "exited with status 0 after {:?}",
                    error_line.as_deref().unwrap_or_default()
                )
            } else {
                process::describe(status)
            };
            return Err(Error::Run(format!(
                "{name} ({}) {what}; files kept in {}; last lines of {}:\n{}",
                program.display(),
                dir.display(),
                log_path.display(),
                tail(&log_path, 20)
            )));
        }
        Ok(Finished {
            wall_time_s,
            loop_time_s,
            loop_steps,
            atoms,
            dangerous_builds,
            memory,
        })
    }

    /// The program to start (`mpirun` for several ranks, else the code's binary) and its command
    /// line running `deck` in `dir`, standard output into `log` and standard error into `err`.
    fn command(
        &self,
        code: &Code,
        dir: &Path,
        deck: &str,
        log: std::fs::File,
        err: std::fs::File,
    ) -> (&PathBuf, Command) {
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
        cmd.args(code.args)
            .arg("-in")
            .arg(deck)
            .current_dir(dir)
            .stdin(Stdio::null())
            .stdout(log)
            .stderr(err);
        (program, cmd)
    }

    /// Why `program` could not be started: a missing `mpirun` or code binary says what to
    /// install.
    fn spawn_error(&self, code: &Code, program: &Path, e: std::io::Error) -> Error {
        if e.kind() == std::io::ErrorKind::NotFound && self.ranks > 1 {
            Error::Run(format!(
                "cannot start {}: not found. Install Open MPI (Debian/Ubuntu package \
                 `openmpi-bin`), or run with one rank",
                program.display()
            ))
        } else if e.kind() == std::io::ErrorKind::NotFound {
            Error::Run(format!(
                "cannot start {}: not found. {}",
                self.binary.display(),
                code.install
            ))
        } else {
            Error::Run(format!("cannot start {}: {e}", program.display()))
        }
    }
}

/// Logs how a run of `name` (LIGGGHTS, LAMMPS) ended: a warning on dangerous neighbour-list
/// builds, the wall time and the code's own loop time.
pub fn log_finished(name: &str, finished: &Finished, folder: &crate::run_folder::RunFolder) {
    if let Some(n) = finished.dangerous_builds.filter(|&n| n > 0) {
        folder.log(&format!(
            "warning: {name} reports {n} dangerous neighbour-list builds (contacts may have been missed): raise the skin"
        ));
    }
    folder.log(&format!(
        "{name} finished in {:.2} s ({})",
        finished.wall_time_s,
        finished
            .loop_time_s
            .map_or("its log gives no loop time".to_string(), |t| format!(
                "loop time {t:.3} s"
            ))
    ));
}

/// The step of a thermo line of the deck's `thermo_style custom step atoms ke` (flushed to the
/// log as it is written, `thermo_modify flush yes`): three numbers, the first two integers.
pub fn step_of(line: &str) -> Option<u64> {
    let mut t = line.split_whitespace();
    let step = t.next()?.parse().ok()?;
    t.next()?.parse::<u64>().ok()?;
    t.next()?.parse::<f64>().ok()?;
    t.next().is_none().then_some(step)
}

/// The lines of LIGGGHTS' log that matter: the first `ERROR`, every `Loop time of T on P procs
/// for N steps with A atoms` (T and N summed, A the last) and `Dangerous builds = N`.
#[derive(Debug, Default, PartialEq)]
struct LogFacts {
    error_line: Option<String>,
    loop_time_s: Option<f64>,
    loop_steps: Option<u64>,
    atoms: Option<u64>,
    dangerous_builds: Option<u64>,
}

/// T, N and A of a line `Loop time of T on P procs for N steps with A atoms` (N and A where the
/// line has them).
fn loop_line(line: &str) -> Option<(f64, Option<u64>, Option<u64>)> {
    let words: Vec<&str> = line
        .strip_prefix("Loop time of ")?
        .split_whitespace()
        .collect();
    let after = |key: &str| {
        let at = words.iter().position(|w| *w == key)?;
        words.get(at + 1)?.parse().ok()
    };
    Some((words.first()?.parse().ok()?, after("for"), after("with")))
}

/// `a + b` where either is known.
fn add<T: std::ops::Add<Output = T>>(a: Option<T>, b: Option<T>) -> Option<T> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a + b),
        (a, b) => a.or(b),
    }
}

/// Scans the log a line at a time: the log of a long run can reach hundreds of megabytes, and
/// only a few lines of it matter (the tail shown on failure is read by [`tail`]).
fn scan_log(path: &Path) -> LogFacts {
    use std::io::BufRead;
    let mut facts = LogFacts::default();
    let Ok(f) = std::fs::File::open(path) else {
        return facts;
    };
    for line in std::io::BufReader::new(f).split(b'\n') {
        let Ok(line) = line else { break };
        let l = String::from_utf8_lossy(&line);
        if facts.error_line.is_none() && l.starts_with("ERROR") {
            facts.error_line = Some(l.trim_end().to_string());
        }
        if let Some((t, steps, atoms)) = loop_line(&l) {
            facts.loop_time_s = add(facts.loop_time_s, Some(t));
            facts.loop_steps = add(facts.loop_steps, steps);
            facts.atoms = atoms.or(facts.atoms);
        }
        if facts.dangerous_builds.is_none() {
            facts.dangerous_builds = l
                .strip_prefix("Dangerous builds = ")
                .and_then(|t| t.trim().parse().ok());
        }
    }
    facts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_step_is_read_from_thermo_lines_only() {
        assert_eq!(step_of("    4000     1200    0.01234567 "), Some(4000));
        assert_eq!(step_of("Step Atoms KinEng "), None);
        assert_eq!(step_of("Loop time of 1.5 on 1 procs for 100 steps"), None);
        assert_eq!(step_of("1 2"), None);
        assert_eq!(step_of("1 2 3 4"), None);
        assert_eq!(step_of("1.5 2 3"), None);
    }

    #[test]
    fn the_log_is_scanned_for_the_error_the_loop_time_and_dangerous_builds() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("log");
        std::fs::write(
            &p,
            b"LIGGGHTS\n\xff\xfe\nLoop time of 1.5 on 1 procs\nDangerous builds = 3\nERROR: x\nERROR: y\n",
        )
        .unwrap();
        assert_eq!(
            scan_log(&p),
            LogFacts {
                error_line: Some("ERROR: x".into()),
                loop_time_s: Some(1.5),
                dangerous_builds: Some(3),
                ..LogFacts::default()
            }
        );
        // A run in pieces (walls removed on the way, the timing deck's `run 0`): the pieces add.
        std::fs::write(
            &p,
            "Loop time of 1.5 on 2 procs for 300 steps with 5000 atoms\n\
             Loop time of 0.5 on 2 procs for 200 steps with 4990 atoms\n\
             Loop time of 1e-06 on 2 procs for 0 steps with 4990 atoms\n",
        )
        .unwrap();
        let facts = scan_log(&p);
        assert_eq!(
            (facts.loop_steps, facts.atoms, facts.error_line),
            (Some(500), Some(4990), None)
        );
        assert!((facts.loop_time_s.unwrap() - 2.000001).abs() < 1e-12);
        assert_eq!(scan_log(&dir.path().join("none")), LogFacts::default());
    }
}
