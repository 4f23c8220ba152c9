//! The run folder every engine writes into, and the run's log.
//!
//! Layout (see the README): `case.toml` (the case as given), `run.log`, `metrics.json`,
//! `series/` (CSV time series), `snapshots/` (HDF5), `vtk/` (ParaView), `walls/` (STL of the
//! walls), `packing.csv` when the case settles its particles first. A `.demx.lock` file, created
//! exclusively, keeps two processes out of one folder.

use std::fs::{self, File, OpenOptions};
use std::io::Write;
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
    quiet: bool,
}

impl RunFolder {
    /// Creates (or reuses) `dir` and locks it. Fails if another demx holds it.
    pub fn create(dir: &Path, quiet: bool) -> Result<RunFolder> {
        fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let lock = dir.join(".demx.lock");
        OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&lock)
            .map_err(|e| {
                if e.kind() == std::io::ErrorKind::AlreadyExists {
                    Error::Run(format!(
                        "{} is in use by another demx process (remove {} if none is running)",
                        dir.display(),
                        lock.display()
                    ))
                } else {
                    Error::io(&lock, e)
                }
            })?
            .write_all(format!("{}\n", std::process::id()).as_bytes())
            .map_err(|e| Error::io(&lock, e))?;
        let log_path = dir.join("run.log");
        let log = File::create(&log_path).map_err(|e| Error::io(&log_path, e))?;
        Ok(RunFolder {
            dir: dir.to_path_buf(),
            log: Mutex::new(log),
            lock,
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
        if let Ok(mut f) = self.log.lock() {
            let _ = writeln!(f, "{line}");
        }
        if !self.quiet {
            eprintln!("{line}");
        }
    }

    /// Writes a whole file atomically.
    pub fn write(&self, rel: &str, bytes: &[u8]) -> Result<PathBuf> {
        let p = self.path(rel)?;
        write_atomic(&p, |w| w.write_all(bytes)).map_err(|e| Error::io(&p, e))?;
        Ok(p)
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
        let _ = fs::remove_file(&self.lock);
    }
}
