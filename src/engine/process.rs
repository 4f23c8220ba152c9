//! Starting an external code (LIGGGHTS, `mpirun`, YADE) and waiting for it under a time limit.
//!
//! The child is the leader of a process group of its own, so that when it runs past its limit
//! the whole tree it started goes with it: `mpirun`'s ranks, the Python interpreter behind
//! `yade`'s launcher script, anything a wrapper script forked. Killing only the child would leave
//! those running (and writing into the run folder) after demx has reported the run as stopped.
//! The group is sent SIGTERM first (MPI launchers forward it to their ranks and clean up), then
//! SIGKILL after a short grace period.
//!
//! The price of a group of its own: a Ctrl-C typed at demx's terminal reaches demx, not the
//! external code, so demx stops and the external code runs on to its end or its limit.
//!
//! While the code runs, a [`Heartbeat`] reads the last step it logged and says how far it got,
//! so a run of minutes is never silent.
//!
//! The child is reaped with wait4(2), which also gives the peak resident set of its process tree
//! ([`Memory`]): `demx bench` reports it beside each engine's speed.

use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

use crate::run_folder::RunFolder;

/// How long a process group has between SIGTERM and SIGKILL.
const GRACE: Duration = Duration::from_secs(2);

/// How often the child is polled.
const POLL: Duration = Duration::from_millis(20);

/// How often the resident sets of the child's process tree are read (see [`Memory`]).
pub const SAMPLE: Duration = Duration::from_millis(100);

/// How a run of an external code ended.
#[derive(Clone, Copy, Debug)]
pub enum Ended {
    /// It exited by itself (successfully or not, or killed by a signal it did not expect), and
    /// what memory its processes took.
    Exited(ExitStatus, Memory),
    /// It ran past its time limit; its whole process group was stopped.
    TimedOut,
}

/// The memory a run's processes took: the child, and what it started (mpirun's ranks).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Memory {
    /// The peak resident set of the run's largest single process, bytes: the largest `VmHWM`
    /// read (below), or wait4(2)'s `ru_maxrss` for a child gone before the first read. For two
    /// MPI ranks it is one rank.
    pub largest_bytes: u64,
    /// The sum of the peak resident sets of every process of the run (the child and its
    /// descendants: `mpirun` and its ranks), bytes, each its `VmHWM` as last read while it
    /// lived (every [`SAMPLE`]; a process grows little in its last tenth of a second). For a
    /// run of one process it is that process's peak.
    pub total_bytes: u64,
    /// The processes seen: 1 for a run of one process, 1 + ranks under `mpirun`.
    pub processes: usize,
}

/// The peak resident sets of a process tree as read from `/proc` while it runs.
#[derive(Default)]
struct Peaks {
    /// Per process id, the largest `VmHWM` read, bytes.
    by_pid: std::collections::HashMap<libc::pid_t, u64>,
    /// The reads of the tree so far.
    reads: usize,
}

impl Peaks {
    /// Reads the `VmHWM` of `root` and of every process below it.
    fn sample(&mut self, root: libc::pid_t) {
        self.reads += 1;
        let mut todo = vec![root];
        while let Some(pid) = todo.pop() {
            if let Some(hwm) = vm_hwm(pid) {
                let peak = self.by_pid.entry(pid).or_default();
                *peak = (*peak).max(hwm);
            }
            todo.extend(children(pid));
        }
    }

    /// The run's memory from the `VmHWM`s read, or `ru_maxrss` (`wait4_bytes`) for a process
    /// gone before the second read (the first, at the start, may find it before its exec).
    /// `ru_maxrss` is not used where reads exist: Linux carries a
    /// process's high-water mark across exec, so a child starts from the resident set of the
    /// process that spawned it (`demx bench`'s own, after its settling), while `VmHWM` belongs
    /// to the new image alone (docs/performance.md, "Memory").
    fn memory(&self, wait4_bytes: u64) -> Memory {
        let processes = self.by_pid.len().max(1);
        let sum: u64 = self.by_pid.values().sum();
        let largest = match self.by_pid.values().copied().max() {
            Some(hwm) if self.reads >= 2 => hwm,
            _ => {
                return Memory {
                    largest_bytes: wait4_bytes,
                    total_bytes: wait4_bytes,
                    processes,
                }
            }
        };
        Memory {
            largest_bytes: largest,
            total_bytes: sum.max(largest),
            processes,
        }
    }
}

/// A process's peak resident set (`VmHWM` of `/proc/PID/status`), bytes; `None` once it has
/// exited (a zombie has no memory left to report) or where `/proc` cannot say.
fn vm_hwm(pid: libc::pid_t) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// The children of a process, from every one of its threads (a child belongs to the thread that
/// forked it, and `mpirun` forks from more than its main thread).
fn children(pid: libc::pid_t) -> Vec<libc::pid_t> {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return Vec::new();
    };
    tasks
        .flatten()
        .filter_map(|t| std::fs::read_to_string(t.path().join("children")).ok())
        .flat_map(|c| {
            c.split_whitespace()
                .filter_map(|p| p.parse().ok())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// Reaps `child` once it has exited (`block`: waits until it has): its exit status and the
/// peak resident set of the largest process of its tree, bytes (`ru_maxrss`, in kB on Linux).
/// wait4(2) rather than `Child::try_wait`, which gives no resource usage; the child must not
/// be waited for through `Child` afterwards.
fn reap(child: &Child, block: bool) -> std::io::Result<Option<(ExitStatus, u64)>> {
    let mut status: libc::c_int = 0;
    // SAFETY: `rusage` is plain integers, for which all zeros is a valid value.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let flags = if block { 0 } else { libc::WNOHANG };
    loop {
        // SAFETY: wait4 writes only into `status` and `usage`, which outlive the call.
        let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, flags, &mut usage) };
        match pid {
            0 => return Ok(None),
            -1 => {
                let e = std::io::Error::last_os_error();
                if e.kind() != std::io::ErrorKind::Interrupted {
                    return Err(e);
                }
            }
            _ => {
                let kb = u64::try_from(usage.ru_maxrss).unwrap_or(0);
                return Ok(Some((ExitStatus::from_raw(status), kb * 1024)));
            }
        }
    }
}

/// Starts `cmd` as the leader of a new process group.
pub fn spawn(cmd: &mut Command) -> std::io::Result<Child> {
    cmd.process_group(0).spawn()
}

/// How often a [`Heartbeat`] speaks while an external code runs.
pub const BEAT: Duration = Duration::from_secs(20);

/// The progress of an external run: every `every` ([`BEAT`] in the runners), the last step the code wrote to its log,
/// the case's step count and the time elapsed, as a line of the run folder's `run.log` and (unless
/// `DEMX_QUIET` is set) of standard error. The line names the run folder, so that the runs
/// `demx verify` has going side by side can be told apart.
pub struct Heartbeat<'a> {
    /// The code's name, as the line starts (`LIGGGHTS`, `YADE`).
    pub engine: &'static str,
    /// The code's log, read from its end.
    pub log: PathBuf,
    /// The step a line of the log reports, if it is a progress line.
    pub step_of: fn(&str) -> Option<u64>,
    /// The case's step count.
    pub steps: u64,
    /// The run folder (its `run.log` gets the lines).
    pub folder: &'a RunFolder,
    /// How often it speaks.
    pub every: Duration,
}

impl Heartbeat<'_> {
    /// The progress line after `elapsed`.
    fn line(&self, elapsed: Duration) -> String {
        let tail = tail(&self.log, 50);
        let step = tail.lines().rev().find_map(self.step_of);
        let at = match step {
            Some(s) => format!(
                "step {s} of {} ({:.0} %)",
                self.steps,
                100.0 * s as f64 / self.steps.max(1) as f64
            ),
            None => format!("starting ({} steps to run)", self.steps),
        };
        format!(
            "{} in {}: {at}, {:.0} s elapsed",
            self.engine,
            self.folder.dir.display(),
            elapsed.as_secs_f64()
        )
    }

    fn beat(&self, elapsed: Duration) {
        let line = self.line(elapsed);
        self.folder.note(&line);
        if std::env::var_os("DEMX_QUIET").is_none() {
            eprintln!("{line}");
        }
    }
}

/// Waits for `child` (started by [`spawn`]) for at most `limit` from `start`; past it, stops the
/// child's whole process group and reaps the child. Whatever else of the group is left when the
/// child exits (a rank or a background job it did not wait for) is killed: nothing the external
/// code started outlives its run. `heartbeat`, if any, speaks meanwhile; the memory of the
/// child's process tree is read every [`SAMPLE`].
pub fn wait(
    child: &mut Child,
    start: Instant,
    limit: Duration,
    heartbeat: Option<&Heartbeat>,
) -> std::io::Result<Ended> {
    let every = heartbeat.map_or(Duration::MAX, |h| h.every);
    let mut next_beat = every;
    let mut peaks = Peaks::default();
    let mut next_sample = Duration::ZERO;
    loop {
        if let Some((s, largest)) = reap(child, false)? {
            signal_group(child.id() as libc::pid_t, libc::SIGKILL);
            return Ok(Ended::Exited(s, peaks.memory(largest)));
        }
        let elapsed = start.elapsed();
        if elapsed > limit {
            stop_group(child)?;
            return Ok(Ended::TimedOut);
        }
        if elapsed >= next_sample {
            peaks.sample(child.id() as libc::pid_t);
            next_sample = elapsed + SAMPLE;
        }
        if elapsed >= next_beat {
            if let Some(h) = heartbeat {
                h.beat(elapsed);
            }
            next_beat = elapsed.saturating_add(every);
        }
        std::thread::sleep(POLL);
    }
}

/// SIGTERM to the child's group, SIGKILL after [`GRACE`] if the child is still there, then the
/// child is reaped. The group id is the child's pid, valid while the child is unreaped.
fn stop_group(child: &mut Child) -> std::io::Result<()> {
    let group = child.id() as libc::pid_t;
    signal_group(group, libc::SIGTERM);
    let t = Instant::now();
    while t.elapsed() < GRACE {
        if reap(child, false)?.is_some() {
            // The leader is gone; its group may not be (a rank that ignores SIGTERM).
            signal_group(group, libc::SIGKILL);
            return Ok(());
        }
        std::thread::sleep(POLL);
    }
    signal_group(group, libc::SIGKILL);
    reap(child, true).map(|_| ())
}

fn signal_group(group: libc::pid_t, signal: libc::c_int) {
    // SAFETY: kill(2) has no memory-safety preconditions; a negative pid addresses the group.
    // ESRCH (the group is already empty) is the outcome wanted, so the result is not checked.
    unsafe {
        libc::kill(-group, signal);
    }
}

/// What an exit status means, in words: `exited with status 1`, `was killed by signal 11
/// (SIGSEGV: a crash)`.
pub fn describe(status: ExitStatus) -> String {
    if let Some(code) = status.code() {
        return format!("exited with status {code}");
    }
    match status.signal() {
        Some(sig) => {
            let name = match sig {
                libc::SIGSEGV => "SIGSEGV: a crash, an invalid memory access",
                libc::SIGBUS => "SIGBUS: a crash",
                libc::SIGFPE => "SIGFPE: an arithmetic fault",
                libc::SIGILL => "SIGILL: an illegal instruction",
                libc::SIGABRT => "SIGABRT: it aborted",
                libc::SIGKILL => "SIGKILL: killed from outside, often out of memory",
                libc::SIGTERM => "SIGTERM: stopped from outside",
                libc::SIGINT => "SIGINT: interrupted",
                _ => "",
            };
            let core = if status.core_dumped() {
                ", core dumped"
            } else {
                ""
            };
            if name.is_empty() {
                format!("was killed by signal {sig}{core}")
            } else {
                format!("was killed by signal {sig} ({name}{core})")
            }
        }
        None => format!("ended ({status})"),
    }
}

/// Whether an executable file of this name is in a folder on PATH.
pub fn on_path(name: &str) -> bool {
    use std::os::unix::fs::PermissionsExt;
    std::env::var_os("PATH").is_some_and(|paths| {
        std::env::split_paths(&paths).any(|d| {
            std::fs::metadata(d.join(name))
                .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        })
    })
}

/// The last `n` lines of a file (for error messages); lossy, so a log with stray bytes still
/// shows.
pub fn tail(path: &Path, n: usize) -> String {
    use std::io::{Read, Seek, SeekFrom};
    // Only the end is read: an engine's log can run to hundreds of megabytes.
    const TAIL_BYTES: u64 = 64 << 10;
    let mut bytes = Vec::new();
    if let Ok(mut f) = std::fs::File::open(path) {
        let len = f.metadata().map_or(0, |m| m.len());
        if f.seek(SeekFrom::Start(len.saturating_sub(TAIL_BYTES)))
            .is_ok()
        {
            let _ = f.take(TAIL_BYTES).read_to_end(&mut bytes);
        }
    }
    let text = String::from_utf8_lossy(&bytes);
    let lines: Vec<&str> = text.lines().collect();
    lines[lines.len().saturating_sub(n)..].join("\n")
}

/// An error's message without the "run failed: " of [`Error::Run`], for a message that wraps it.
pub fn reason(e: &crate::error::Error) -> String {
    match e {
        crate::error::Error::Run(m) => m.clone(),
        e => e.to_string(),
    }
}

/// Removes an output file an earlier run may have left, before the external code is started (so
/// that a code ending without writing its own is caught, not read as having written the old one).
pub fn remove_stale(path: &Path) -> crate::error::Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(crate::error::Error::io(path, e)),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A stand-in code that logs two thermo lines a while apart: the heartbeat reports the
    /// last step logged before each beat, in run.log.
    #[test]
    fn the_heartbeat_reports_the_last_step_logged() {
        let dir = tempfile::tempdir().unwrap();
        let folder = RunFolder::create(&dir.path().join("run"), true).unwrap();
        let log = dir.path().join("code.log");
        let out = std::fs::File::create(&log).unwrap();
        let mut cmd = Command::new("sh");
        cmd.arg("-c")
            .arg("echo '   100   5   0.5'; sleep 0.6; echo '   700   5   0.25'; sleep 0.6")
            .stdout(out);
        let mut child = spawn(&mut cmd).unwrap();
        let heartbeat = Heartbeat {
            engine: "LIGGGHTS",
            log,
            step_of: crate::engine::liggghts::runner::step_of,
            steps: 1000,
            folder: &folder,
            every: Duration::from_millis(400),
        };
        let ended = wait(&mut child, Instant::now(), GRACE * 5, Some(&heartbeat)).unwrap();
        assert!(matches!(ended, Ended::Exited(s, _) if s.success()));
        drop(folder);
        let run_log = std::fs::read_to_string(dir.path().join("run/run.log")).unwrap();
        let beats: Vec<&str> = run_log
            .lines()
            .filter(|l| l.starts_with("LIGGGHTS in "))
            .collect();
        assert!(beats.len() >= 2, "{run_log}");
        assert!(
            beats[0].contains(": step 100 of 1000 (10 %), "),
            "{}",
            beats[0]
        );
        assert!(
            beats
                .last()
                .unwrap()
                .contains(": step 700 of 1000 (70 %), "),
            "{run_log}"
        );
    }

    /// One process holding 40 MB: its exact peak; two such processes under a shell: the largest
    /// is one of them, the sum (read from /proc while they live) both.
    #[test]
    fn the_memory_of_one_process_and_of_a_tree_is_measured() {
        // dd fills a 40 MB buffer, then blocks writing it into a pipe that sleep never reads:
        // it holds the memory until sleep exits.
        let holder = "dd if=/dev/zero bs=40M count=1 status=none | sleep 0.6";
        let run = |script: &str| {
            let mut cmd = Command::new("sh");
            cmd.arg("-c").arg(script);
            let mut child = spawn(&mut cmd).unwrap();
            match wait(&mut child, Instant::now(), GRACE * 5, None).unwrap() {
                Ended::Exited(s, m) if s.success() => m,
                e => panic!("{e:?}"),
            }
        };
        let mb = |b: u64| b as f64 / 1e6;
        let one = run("exec dd if=/dev/zero bs=40M count=1 status=none of=/dev/null");
        assert!((40.0..60.0).contains(&mb(one.largest_bytes)), "{one:?}");
        assert_eq!(one.total_bytes, one.largest_bytes, "{one:?}");
        // A child's figure is its own, not the spawning process's: with 200 MB held here, a
        // shell that sleeps is still a few MB.
        let held = vec![1u8; 200_000_000];
        let small = run("sleep 0.5");
        assert!(mb(small.largest_bytes) < 20.0, "{small:?}");
        drop(std::hint::black_box(held));
        let two = run(&format!("{holder} & {holder}; wait"));
        assert!((40.0..60.0).contains(&mb(two.largest_bytes)), "{two:?}");
        assert!(mb(two.total_bytes) >= 80.0, "{two:?}");
        assert!(two.processes >= 3, "{two:?}");
    }
}
