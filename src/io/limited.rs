//! Reading an input file whole, only from a regular file and within a size limit: a path such as
//! /dev/zero or /dev/urandom would otherwise be read until memory runs out, and a pipe would
//! block for ever. Every reader of a case, a suite, a calibration spec, a targets file, a packing
//! or a mesh goes through [`read`], or [`open`] to read it as a stream (a packing: its text is
//! about twice the size of the particles it describes).

use std::fs::{self, File};
use std::io::{self, Read};
use std::path::Path;

/// The largest case file, suite, calibration spec or targets file, bytes (16 MiB): each is a page
/// of TOML; a case's particles, when many, come from a packing file.
pub const TEXT_LIMIT: u64 = 16 << 20;

/// The largest packing or mesh file, bytes (2 GiB): 10 million particles in a packing, or 40
/// million triangles in a binary STL.
pub const DATA_LIMIT: u64 = 2 << 30;

/// The regular file `path` opened for reading within `limit` bytes, refused when it is a folder,
/// a device, a pipe or a socket, or larger than `limit` bytes; a read past the limit (a file
/// that grew while it was read) fails. The errors are the operating system's (the file does
/// not exist, it may not be read) or say which of these it is; they do not name the path.
pub fn open(path: &Path, limit: u64) -> io::Result<Bounded> {
    let meta = fs::metadata(path)?;
    let refuse = |why: String| Err(io::Error::new(io::ErrorKind::InvalidInput, why));
    if meta.is_dir() {
        return refuse("is a folder, not a file".into());
    }
    if !meta.is_file() {
        return refuse("is not a regular file (a device, a pipe or a socket): give a file".into());
    }
    if meta.len() > limit {
        return refuse(too_large(meta.len(), limit));
    }
    Ok(Bounded {
        // One byte over the limit tells a file that grew while it was read.
        file: File::open(path)?.take(limit + 1),
        read: 0,
        limit,
        len: meta.len(),
    })
}

/// A file read within a limit ([`open`]).
pub struct Bounded {
    file: io::Take<File>,
    read: u64,
    limit: u64,
    len: u64,
}

impl Bounded {
    /// The file's length when it was opened, bytes.
    pub fn len(&self) -> u64 {
        self.len
    }

    /// Whether the file was empty when it was opened.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Read for Bounded {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.file.read(buf)?;
        self.read += n as u64;
        if self.read > self.limit {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                too_large(self.read, self.limit),
            ));
        }
        Ok(n)
    }
}

fn too_large(len: u64, limit: u64) -> String {
    format!(
        "is {len} bytes, more than the {limit} bytes ({} MiB) this kind of file may hold",
        limit >> 20
    )
}

/// The bytes of the regular file `path`, within `limit` bytes ([`open`]).
pub fn read(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let mut f = open(path, limit)?;
    let mut bytes = Vec::with_capacity(f.len() as usize);
    f.read_to_end(&mut bytes)?;
    Ok(bytes)
}

/// [`read`] as UTF-8 text.
pub fn read_text(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read(path, limit)?).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// [`read_text`] of a TOML input (`what`: "case file", "suite", …) within [`TEXT_LIMIT`], its
/// failure an input error naming the file (exit 2).
pub fn read_input(path: &Path, what: &str) -> crate::error::Result<String> {
    read_text(path, TEXT_LIMIT).map_err(|e| crate::error::Error::Parse {
        file: path.to_path_buf(),
        message: format!("cannot read the {what}: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_folders_and_large_files_are_refused() {
        let e = read(Path::new("/dev/zero"), 10).unwrap_err().to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let e = read(dir.path(), 10).unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
        let f = dir.path().join("f");
        fs::write(&f, b"12345678901").unwrap();
        let e = read(&f, 10).unwrap_err().to_string();
        assert!(e.contains("is 11 bytes, more than the 10 bytes"), "{e}");
        assert_eq!(read(&f, 11).unwrap(), b"12345678901");
        // A file that grows past the limit while it is read fails its read.
        let mut grown = open(&f, 11).unwrap();
        fs::write(&f, b"123456789012").unwrap();
        let mut bytes = Vec::new();
        let e = grown.read_to_end(&mut bytes).unwrap_err().to_string();
        assert!(e.contains("is 12 bytes, more than the 11 bytes"), "{e}");
        fs::write(&f, [b'a', 0xff]).unwrap();
        assert!(read_text(&f, 11)
            .unwrap_err()
            .to_string()
            .contains("not UTF-8"));
        assert!(read(&dir.path().join("none"), 10).is_err());
    }
}
