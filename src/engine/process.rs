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

use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Child, Command, ExitStatus};
use std::time::{Duration, Instant};

/// How long a process group has between SIGTERM and SIGKILL.
const GRACE: Duration = Duration::from_secs(2);

/// How often the child is polled.
const POLL: Duration = Duration::from_millis(20);

/// How a run of an external code ended.
#[derive(Clone, Copy, Debug)]
pub enum Ended {
    /// It exited by itself (successfully or not, or killed by a signal it did not expect).
    Exited(ExitStatus),
    /// It ran past its time limit; its whole process group was stopped.
    TimedOut,
}

/// Starts `cmd` as the leader of a new process group.
pub fn spawn(cmd: &mut Command) -> std::io::Result<Child> {
    cmd.process_group(0).spawn()
}

/// Waits for `child` (started by [`spawn`]) for at most `limit` from `start`; past it, stops the
/// child's whole process group and reaps the child. Whatever else of the group is left when the
/// child exits (a rank or a background job it did not wait for) is killed: nothing the external
/// code started outlives its run.
pub fn wait(child: &mut Child, start: Instant, limit: Duration) -> std::io::Result<Ended> {
    loop {
        if let Some(s) = child.try_wait()? {
            signal_group(child.id() as libc::pid_t, libc::SIGKILL);
            return Ok(Ended::Exited(s));
        }
        if start.elapsed() > limit {
            stop_group(child)?;
            return Ok(Ended::TimedOut);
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
        if child.try_wait()?.is_some() {
            // The leader is gone; its group may not be (a rank that ignores SIGTERM).
            signal_group(group, libc::SIGKILL);
            return Ok(());
        }
        std::thread::sleep(POLL);
    }
    signal_group(group, libc::SIGKILL);
    child.wait().map(|_| ())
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
