//! The run folder every engine writes into, and the run's log.
//!
//! Layout (docs/run-folder.md): `case.toml` (the case as given), `run.log`, `metrics.json`,
//! `series/` (CSV time series), `snapshots/` (HDF5), `vtk/` (ParaView), `walls/` (STL of the
//! walls), `packing.csv` when the case settles its particles first, `checkpoints/` (HDF5) when
//! the case asks for them, `liggghts/` or `yade/` for an external engine's files,
//! `discharge.*`/`occupancy.*` for a hopper's or a mill's pictures, and `status`: `running` while
//! the run goes, then `ok` or `failed: REASON` (a run killed outright leaves `running`).
//!
//! A folder holds exactly one run's outputs. A new run into an existing folder first removes
//! every output an earlier run left there, so no file of the old run can pass for the new one's;
//! it refuses a non-empty folder that no demx run wrote (one without `run.log`, or with a file
//! the layout above does not name), rather than delete what demx did not write. A resume keeps
//! the folder as it is.
//!
//! Two processes must never write into one folder. A `.demx.lock` file holds the owner's pid
//! and an exclusive `flock` for as long as the owner lives: the kernel releases it when the
//! process ends in any way, so a run killed with SIGKILL leaves a lock file that the next run
//! (a resume) simply takes over, while a live owner keeps every other process out.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;

/// A run folder, locked for this process while it lives.
pub struct RunFolder {
    /// The folder.
    pub dir: PathBuf,
    log: Mutex<File>,
    lock: PathBuf,
    // Holds the flock; released when the folder is dropped (or the process dies).
    _lock_file: File,
    quiet: bool,
}

/// Takes the folder's lock, or says which process holds it.
fn lock(dir: &Path) -> Result<(PathBuf, File)> {
    let path = dir.join(".demx.lock");
    // A few tries: the previous owner may remove the file between our open and our lock, and a
    // lock on a removed file keeps nobody out.
    for _ in 0..8 {
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| Error::io(&path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => {
                let pid = fs::read_to_string(&path).unwrap_or_default();
                return Err(Error::Run(format!(
                    "{} is in use by another demx process (pid {}); wait for it to finish or \
                     choose another --out",
                    dir.display(),
                    pid.trim()
                )));
            }
            Err(fs::TryLockError::Error(e)) => return Err(Error::io(&path, e)),
        }
        let held = file.metadata().map_err(|e| Error::io(&path, e))?;
        let same =
            fs::metadata(&path).is_ok_and(|m| m.dev() == held.dev() && m.ino() == held.ino());
        if same {
            file.set_len(0).map_err(|e| Error::io(&path, e))?;
            (&file)
                .write_all(format!("{}\n", std::process::id()).as_bytes())
                .map_err(|e| Error::io(&path, e))?;
            return Ok((path, file));
        }
    }
    Err(Error::Run(format!(
        "cannot lock {}: the lock file keeps changing",
        path.display()
    )))
}

/// What a run writes at the top of its folder (the layout above); a folder holding anything
/// else is not a demx run folder.
const OUTPUTS: &[&str] = &[
    "case.toml",
    "run.log",
    "status",
    "metrics.json",
    "series",
    "snapshots",
    "vtk",
    "walls",
    "plots",
    "packing.csv",
    "checkpoints",
    "liggghts",
    "yade",
    "lammps",
    "discharge.csv",
    "discharge.png",
    "occupancy.csv",
    "occupancy.png",
    "bench_native.json",
];

/// The temporaries [`crate::io::atomic`] leaves when a writer is killed: `.NAME.tmp-…` and
/// `.NAME.partial-…`.
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && (name.contains(".tmp-") || name.contains(".partial-"))
}

/// Removes every output an earlier run left in `dir` (locked by the caller), or refuses a
/// folder that holds files no demx run writes.
fn clear(dir: &Path) -> Result<()> {
    let mut names = Vec::new();
    for entry in fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let entry = entry.map_err(|e| Error::io(dir, e))?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if name != ".demx.lock" {
            names.push(name);
        }
    }
    if names.is_empty() {
        return Ok(());
    }
    names.sort();
    let foreign: Vec<&String> = names
        .iter()
        .filter(|n| !OUTPUTS.contains(&n.as_str()) && !is_temporary(n))
        .collect();
    if !names.iter().any(|n| n == "run.log") || !foreign.is_empty() {
        let shown: Vec<&String> = if foreign.is_empty() {
            names.iter().collect()
        } else {
            foreign
        };
        return Err(Error::input(
            dir,
            "--out",
            format!(
                "is not empty and is not a demx run folder (it holds {}): choose a new or empty \
                 folder, or an earlier run's folder, whose outputs are then replaced",
                shown
                    .iter()
                    .take(5)
                    .map(|n| format!("{n:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    }
    for name in &names {
        let p = dir.join(name);
        let removed = match fs::symlink_metadata(&p) {
            Ok(m) if m.is_dir() => fs::remove_dir_all(&p),
            Ok(_) => fs::remove_file(&p),
            Err(e) => Err(e),
        };
        match removed {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(Error::io(&p, e)),
        }
    }
    Ok(())
}

impl RunFolder {
    /// Creates `dir` (or takes an earlier run's folder, removing its outputs) and locks it,
    /// starting a new `run.log`. Fails if another demx holds it, if `dir` is not a folder, or if
    /// it holds files no demx run writes.
    pub fn create(dir: &Path, quiet: bool) -> Result<RunFolder> {
        RunFolder::open(dir, quiet, false)
    }

    /// Locks an existing run folder to go on with its run (a resume): `run.log` is appended to.
    pub fn resume(dir: &Path, quiet: bool) -> Result<RunFolder> {
        if !dir.is_dir() {
            return Err(Error::Run(format!(
                "{} is not a run folder: there is nothing to resume",
                dir.display()
            )));
        }
        RunFolder::open(dir, quiet, true)
    }

    fn open(dir: &Path, quiet: bool, append: bool) -> Result<RunFolder> {
        if fs::metadata(dir).is_ok_and(|m| !m.is_dir()) {
            return Err(Error::input(
                dir,
                "--out",
                "exists and is not a folder: name a folder for the run's outputs",
            ));
        }
        fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let (lock, lock_file) = lock(dir)?;
        if !append {
            // No RunFolder owns the lock yet, so its Drop will not remove the lock file.
            if let Err(e) = clear(dir) {
                let _ = fs::remove_file(&lock);
                return Err(e);
            }
        }
        let log_path = dir.join("run.log");
        let log = OpenOptions::new()
            .create(true)
            .write(true)
            .append(append)
            .truncate(!append)
            .open(&log_path)
            .map_err(|e| Error::io(&log_path, e))?;
        Ok(RunFolder {
            dir: dir.to_path_buf(),
            log: Mutex::new(log),
            lock,
            _lock_file: lock_file,
            quiet,
        })
    }

    /// A path inside the folder, creating its parent folder.
    pub fn path(&self, rel: &str) -> Result<PathBuf> {
        let p = self.dir.join(rel);
        if let Some(parent) = p.parent() {
            fs::create_dir_all(parent).map_err(|e| Error::io(parent, e))?;
        }
        Ok(p)
    }

    /// Writes one line to the log and, unless quiet, to standard error.
    pub fn log(&self, line: &str) {
        self.note(line);
        if !self.quiet {
            eprintln!("{line}");
        }
    }

    /// Writes one line to the log only (what the command line prints itself, such as the error
    /// that ends a run).
    pub fn note(&self, line: &str) {
        if let Ok(mut f) = self.log.lock() {
            let _ = writeln!(f, "{line}");
        }
    }

    /// Writes a whole file atomically.
    pub fn write(&self, rel: &str, bytes: &[u8]) -> Result<PathBuf> {
        let p = self.path(rel)?;
        write_atomic(&p, |w| w.write_all(bytes)).map_err(|e| Error::io(&p, e))?;
        Ok(p)
    }

    /// Writes `status`: `running`, `ok` or `failed: REASON` (see the layout above).
    pub fn set_status(&self, status: &str) -> Result<()> {
        self.write("status", format!("{status}\n").as_bytes())
            .map(|_| ())
    }

    /// Writes a value as pretty JSON, atomically.
    pub fn write_json<T: serde::Serialize>(&self, rel: &str, value: &T) -> Result<PathBuf> {
        let text = serde_json::to_string_pretty(value)
            .map_err(|e| Error::Run(format!("cannot serialise {rel}: {e}")))?;
        self.write(rel, format!("{text}\n").as_bytes())
    }
}

impl Drop for RunFolder {
    fn drop(&mut self) {
        // Removed while still locked (the file closes after this), so a process that opened it
        // meanwhile finds it gone when it checks, and retries on a fresh file.
        let _ = fs::remove_file(&self.lock);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_folder_refuses_a_second_owner_and_a_dead_owners_lock_is_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let run = dir.path().join("run");
        let a = RunFolder::create(&run, true).unwrap();
        a.note("first");
        let e = RunFolder::create(&run, true).err().unwrap().to_string();
        assert!(e.contains("in use by another demx process"), "{e}");
        assert!(e.contains(&std::process::id().to_string()), "{e}");
        drop(a);
        assert!(!run.join(".demx.lock").exists());
        // A lock file left by a process that died holds no flock.
        fs::write(run.join(".demx.lock"), "999999\n").unwrap();
        let b = RunFolder::resume(&run, true).unwrap();
        b.note("second");
        drop(b);
        assert_eq!(
            fs::read_to_string(run.join("run.log")).unwrap(),
            "first\nsecond\n"
        );
        assert!(RunFolder::resume(&dir.path().join("none"), true).is_err());
    }
}
