//! Write-to-temporary-then-rename helpers.
//!
//! A run that is killed, or a writer that fails half way, must never leave a
//! truncated output file under the final name: a later comparison would read
//! it as if it were complete. Every writer in `io` therefore writes into a
//! sibling temporary file in the same directory (so the final `rename` stays
//! on one filesystem and is atomic), flushes and `fsync`s it, and only then
//! renames it onto the final name. Readers see either the old file or the
//! complete new one.
//!
//! Temporary names start with a dot and carry the process id and a
//! per-process counter, so that two writers (threads or processes) never
//! share a temporary:
//!
//! - `.NAME.tmp-<pid>-<n>` for files written in one go ([`write_atomic`],
//!   [`temporary_path`]); they are removed when the write fails;
//! - `.NAME.partial-<pid>-<n>` for files written over a whole run
//!   ([`AtomicFile`]); they are *kept* when the run stops before
//!   [`AtomicFile::finish`], so a user can see the run was cut short and still
//!   read what it wrote.

use std::ffi::{OsStr, OsString};
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes temporaries made by the same process, so that threads
/// writing the same final path do not write into each other's temporary.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Builds `.NAME.<kind>-<pid>-<n>` next to `path`.
fn sibling(path: &Path, kind: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut name = OsString::from(".");
    // A path without a file name (such as `/` or `..`) cannot be renamed onto
    // anyway; the later rename reports that, so any stand-in name will do.
    name.push(path.file_name().unwrap_or(OsStr::new("unnamed")));
    name.push(format!(".{kind}-{}-{n}", std::process::id()));
    match path.parent() {
        Some(dir) => dir.join(name),
        None => PathBuf::from(name),
    }
}

/// Creates a new sibling temporary, never opening an existing file: a stale
/// temporary left by a crashed process with a reused pid is skipped rather
/// than overwritten or appended to.
fn create_sibling(path: &Path, kind: &str) -> io::Result<(PathBuf, File)> {
    let mut last = None;
    for _ in 0..16 {
        let tmp = sibling(path, kind);
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(file) => return Ok((tmp, file)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(with_path(e, "cannot create", &tmp)),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no free temporary name")))
}

/// Adds the path to an I/O error, because a bare "No such file or directory"
/// does not say which of several outputs failed.
fn with_path(e: io::Error, what: &str, path: &Path) -> io::Error {
    io::Error::new(e.kind(), format!("{what} {}: {e}", path.display()))
}

/// Makes a finished rename durable. Best effort: some filesystems refuse to
/// `fsync` a directory, and by this point the data itself is safe.
fn sync_parent(path: &Path) {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// Returns a fresh sibling temporary name for `path`: `.NAME.tmp-<pid>-<n>`
/// in the same directory (same filesystem, so the final rename is atomic).
///
/// Each call returns a different name. Meant for writers that need a file
/// name rather than a stream (such as HDF5): write there, then [`commit`].
pub fn temporary_path(path: &Path) -> PathBuf {
    sibling(path, "tmp")
}

/// Writes a file atomically: `f` writes into a new temporary next to `path`,
/// which is then flushed, `fsync`ed and renamed onto `path`.
///
/// On any error (from `f` or from the file system) the temporary is removed
/// and an existing file at `path` is left untouched.
pub fn write_atomic<F>(path: &Path, f: F) -> io::Result<()>
where
    F: FnOnce(&mut BufWriter<File>) -> io::Result<()>,
{
    let (tmp, file) = create_sibling(path, "tmp")?;
    let result = (|| {
        let mut w = BufWriter::new(file);
        f(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        rename(&tmp, path)
    })();
    if result.is_err() {
        // The original error matters more than a failure to clean up.
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Renames a finished temporary file onto `path`, after `fsync`ing it.
///
/// For writers (such as HDF5) that create the file themselves under a name
/// from [`temporary_path`]; they must have closed it first. The temporary is
/// not removed on failure, so the caller can decide what to do with it.
pub fn commit(tmp: &Path, path: &Path) -> io::Result<()> {
    // The writer closed the file but may not have synced it; without this a
    // crash right after the rename could leave an empty file under `path`.
    File::open(tmp)
        .and_then(|f| f.sync_all())
        .map_err(|e| with_path(e, "cannot sync", tmp))?;
    rename(tmp, path)
}

fn rename(tmp: &Path, path: &Path) -> io::Result<()> {
    fs::rename(tmp, path).map_err(|e| {
        io::Error::new(
            e.kind(),
            format!("cannot rename {} to {}: {e}", tmp.display(), path.display()),
        )
    })?;
    sync_parent(path);
    Ok(())
}

/// A file written progressively over a run (such as a CSV time series) that
/// appears under its final name only when [`AtomicFile::finish`] succeeds.
///
/// Until then the data goes to `.NAME.partial-<pid>-<n>` next to the final
/// path. Dropping an `AtomicFile` without calling `finish` (an error or panic
/// ended the run) flushes what was buffered and *leaves that partial file in
/// place*, on purpose: its name tells the user the run was cut short, and its
/// contents are still readable. An existing file at the final path is left
/// untouched in that case.
#[derive(Debug)]
pub struct AtomicFile {
    writer: BufWriter<File>,
    partial: PathBuf,
    path: PathBuf,
}

impl AtomicFile {
    /// Creates the partial file next to `path`; `path` itself is not touched
    /// until [`AtomicFile::finish`].
    pub fn create(path: &Path) -> io::Result<Self> {
        let (partial, file) = create_sibling(path, "partial")?;
        Ok(Self {
            writer: BufWriter::new(file),
            partial,
            path: path.to_path_buf(),
        })
    }

    /// The final path, where the file appears on [`AtomicFile::finish`].
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The partial file being written now.
    pub fn partial_path(&self) -> &Path {
        &self.partial
    }

    /// Continues a partial file a run that was cut short left behind (a run resumed from a
    /// checkpoint): `partial` is cut back to its first `len` bytes, what the checkpoint saw
    /// written, and writing goes on from there. If the earlier run had already renamed it onto
    /// `path`, it is renamed back first.
    pub fn reopen(path: &Path, partial: &Path, len: u64) -> io::Result<Self> {
        if !partial.exists() && path.exists() {
            fs::rename(path, partial).map_err(|e| with_path(e, "cannot reopen", path))?;
        }
        let mut file = OpenOptions::new()
            .write(true)
            .open(partial)
            .map_err(|e| with_path(e, "cannot reopen", partial))?;
        let size = file.metadata()?.len();
        if size < len {
            return Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                format!(
                    "{} holds {size} bytes, fewer than the {len} it held at the checkpoint",
                    partial.display()
                ),
            ));
        }
        file.set_len(len)?;
        io::Seek::seek(&mut file, io::SeekFrom::End(0))?;
        Ok(Self {
            writer: BufWriter::new(file),
            partial: partial.to_path_buf(),
            path: path.to_path_buf(),
        })
    }

    /// `fsync`s what [`Write::flush`] has pushed to the partial file; returns its length in
    /// bytes. A checkpoint records that length, so a resumed run knows what it may keep.
    pub fn sync_flushed(&self) -> io::Result<u64> {
        let file = self.writer.get_ref();
        file.sync_data()?;
        Ok(file.metadata()?.len())
    }

    /// Flushes, `fsync`s and renames the partial file onto the final path.
    ///
    /// On failure the partial file is kept (it holds the run's data).
    pub fn finish(self) -> io::Result<()> {
        let Self {
            writer,
            partial,
            path,
        } = self;
        let file = writer.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        drop(file);
        rename(&partial, &path)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer.write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Names in `dir`, sorted, to spot leftover temporaries.
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn temporary_is_a_hidden_sibling() {
        let p = Path::new("/some/dir/out.h5");
        let t = temporary_path(p);
        assert_eq!(t.parent(), p.parent());
        let name = t.file_name().unwrap().to_str().unwrap();
        assert!(
            name.starts_with(&format!(".out.h5.tmp-{}-", std::process::id())),
            "{name}"
        );
        assert_ne!(temporary_path(p), t, "each call gives a fresh name");
        let bare = temporary_path(Path::new("x.csv"));
        assert!(bare.to_str().unwrap().starts_with(".x.csv.tmp-"));
    }

    #[test]
    fn write_atomic_writes_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, |w| w.write_all(b"hello")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"hello");
        write_atomic(&p, |w| w.write_all(b"again")).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"again");
        assert_eq!(names(dir.path()), ["a.txt"]);
    }

    #[test]
    fn existing_file_survives_a_failing_write() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        fs::write(&p, b"old").unwrap();
        let e = write_atomic(&p, |w| {
            w.write_all(b"new but incomplete")?;
            Err(io::Error::other("boom"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), "boom");
        assert_eq!(fs::read(&p).unwrap(), b"old");
        assert_eq!(names(dir.path()), ["a.txt"]);
    }

    #[test]
    fn write_atomic_into_missing_directory_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("no/such/dir/a.txt");
        let e = write_atomic(&p, |w| w.write_all(b"x")).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
        assert!(e.to_string().contains("no/such/dir"), "{e}");
    }

    #[test]
    fn commit_renames_a_finished_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.bin");
        let t = temporary_path(&p);
        fs::write(&t, b"data").unwrap();
        commit(&t, &p).unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"data");
        assert_eq!(names(dir.path()), ["b.bin"]);
        assert!(commit(&t, &p).is_err(), "temporary is gone");
    }

    #[test]
    fn atomic_file_appears_only_after_finish() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        fs::write(&p, b"previous run").unwrap();
        let mut f = AtomicFile::create(&p).unwrap();
        writeln!(f, "t,x").unwrap();
        f.flush().unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"previous run");
        assert!(f.partial_path().exists());
        assert_eq!(f.path(), p);
        writeln!(f, "0,1").unwrap();
        f.finish().unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "t,x\n0,1\n");
        assert_eq!(names(dir.path()), ["s.csv"]);
    }

    #[test]
    fn reopened_partial_file_continues_from_the_synced_length() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        let mut f = AtomicFile::create(&p).unwrap();
        let partial = f.partial_path().to_path_buf();
        f.write_all(b"t\n0\n").unwrap();
        f.flush().unwrap();
        assert_eq!(f.sync_flushed().unwrap(), 4);
        f.write_all(b"1\n").unwrap();
        drop(f);
        // The run was killed after writing a row the checkpoint did not see.
        let mut g = AtomicFile::reopen(&p, &partial, 4).unwrap();
        g.write_all(b"1\n2\n").unwrap();
        g.finish().unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "t\n0\n1\n2\n");
        // A file already renamed into place is taken back; one shorter than claimed is refused.
        let mut h = AtomicFile::reopen(&p, &partial, 6).unwrap();
        h.write_all(b"x\n").unwrap();
        h.finish().unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "t\n0\n1\nx\n");
        fs::rename(&p, &partial).unwrap();
        let e = AtomicFile::reopen(&p, &partial, 100).unwrap_err();
        assert!(e.to_string().contains("fewer than the 100"), "{e}");
    }

    #[test]
    fn dropped_atomic_file_leaves_the_partial_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        let mut f = AtomicFile::create(&p).unwrap();
        let partial = f.partial_path().to_path_buf();
        f.write_all(b"cut short").unwrap();
        drop(f);
        assert!(!p.exists());
        assert_eq!(fs::read(&partial).unwrap(), b"cut short");
        let name = partial.file_name().unwrap().to_str().unwrap();
        assert!(name.starts_with(".s.csv.partial-"), "{name}");
    }
}
