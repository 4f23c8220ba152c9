//! HDF5 snapshots of a [`Frame`], written atomically and read back with
//! validation.
//!
//! # Layout (format `demx-snapshot`, version 1)
//!
//! ```text
//! /                      attributes: format = "demx-snapshot" (string), version = 1 (u32),
//!                                    step (u64), time (f64, s), count (u64, = N)
//! /id        u64  [N]
//! /material  u32  [N]
//! /radius    f64  [N]   m
//! /position  f64  [N,3] m
//! /velocity  f64  [N,3] m/s
//! /spin      f64  [N,3] rad/s    (angular velocity)
//! ```
//!
//! Rows are sorted by strictly increasing `id`. Values are stored exactly as
//! held in memory (IEEE 754 binary64, native byte order recorded by HDF5), so
//! a write followed by a read is bitwise exact. `format` is a variable-length
//! UTF-8 string so that tools such as `h5py` and `h5dump` read it as text.
//!
//! The file is written under a temporary name next to the destination and
//! renamed onto it only once complete (see [`super::atomic`]), so an
//! interrupted run never leaves a truncated snapshot under the final name.

use std::fmt::Display;
use std::fs;
use std::path::Path;

use hdf5::types::{TypeDescriptor, VarLenAscii, VarLenUnicode};
use hdf5::H5Type;

use super::atomic::{commit, temporary_path};
use super::frame::Frame;

/// Value of the root `format` attribute.
pub const FORMAT: &str = "demx-snapshot";
/// Layout version written by this build; readers reject any other.
pub const VERSION: u32 = 1;

/// Why a snapshot could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum SnapshotError {
    /// The HDF5 library reported an error (message includes the file).
    #[error("HDF5 error: {0}")]
    Hdf5(String),
    /// An operating-system level I/O error (missing file, failed rename).
    #[error("I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// The file is HDF5 but not a valid demx snapshot, or the frame to write
    /// is inconsistent.
    #[error("invalid snapshot: {0}")]
    Format(String),
}

/// Wraps an HDF5 error with the file it concerns.
pub(super) fn h5err(path: &Path) -> impl Fn(hdf5::Error) -> SnapshotError + '_ {
    move |e| SnapshotError::Hdf5(format!("{}: {e}", path.display()))
}

pub(super) fn format_err(path: &Path, msg: impl Display) -> SnapshotError {
    SnapshotError::Format(format!("{}: {msg}", path.display()))
}

/// Writes `frame` to `path` in the layout above, atomically: the file is
/// written to [`temporary_path`]`(path)` and renamed onto `path` only when
/// complete. An inconsistent frame is rejected before anything is written.
pub fn write_snapshot(path: &Path, frame: &Frame) -> Result<(), SnapshotError> {
    frame.check_consistent().map_err(|m| format_err(path, m))?;
    let tmp = temporary_path(path);
    let result = write_to(&tmp, frame).and_then(|()| Ok(commit(&tmp, path)?));
    if result.is_err() {
        // Leave nothing behind: the error is what the caller needs.
        let _ = fs::remove_file(&tmp);
    }
    result
}

fn write_to(tmp: &Path, frame: &Frame) -> Result<(), SnapshotError> {
    let e = h5err(tmp);
    let file = hdf5::File::create(tmp).map_err(&e)?;
    let n = frame.len();

    let format: VarLenUnicode = FORMAT
        .parse()
        .map_err(|err| SnapshotError::Hdf5(format!("{err}")))?;
    file.new_attr::<VarLenUnicode>()
        .create("format")
        .and_then(|a| a.write_scalar(&format))
        .map_err(&e)?;
    write_attr(&file, "version", &VERSION).map_err(&e)?;
    write_attr(&file, "step", &frame.step).map_err(&e)?;
    write_attr(&file, "time", &frame.time).map_err(&e)?;
    write_attr(&file, "count", &(n as u64)).map_err(&e)?;

    write_column(&file, "id", &[n], &frame.id).map_err(&e)?;
    write_column(&file, "material", &[n], &frame.material).map_err(&e)?;
    write_column(&file, "radius", &[n], &frame.radius).map_err(&e)?;
    write_column(&file, "position", &[n, 3], frame.position.as_flattened()).map_err(&e)?;
    write_column(&file, "velocity", &[n, 3], frame.velocity.as_flattened()).map_err(&e)?;
    write_column(&file, "spin", &[n, 3], frame.spin.as_flattened()).map_err(&e)?;

    // Closing explicitly surfaces errors from the final flush, which a drop
    // would swallow.
    file.close().map_err(&e)
}

pub(super) fn write_attr<T: H5Type>(file: &hdf5::Group, name: &str, value: &T) -> hdf5::Result<()> {
    file.new_attr::<T>().create(name)?.write_scalar(value)
}

pub(super) fn write_column<T: H5Type>(
    file: &hdf5::Group,
    name: &str,
    shape: &[usize],
    data: &[T],
) -> hdf5::Result<()> {
    let ds = file.new_dataset::<T>().shape(shape).create(name)?;
    if !data.is_empty() {
        ds.write_raw(data)?;
    }
    Ok(())
}

/// Reads a snapshot written by [`write_snapshot`].
///
/// Checks the `format` and `version` attributes, the element type and shape
/// of every dataset (`[N]` or `[N, 3]` with `N = count`), and
/// [`Frame::check_consistent`]; each failure is a
/// [`SnapshotError::Format`] naming the file and the offending item.
pub fn read_snapshot(path: &Path) -> Result<Frame, SnapshotError> {
    // Checked first so that a missing file is a plain I/O "not found" rather
    // than an HDF5 error stack.
    fs::metadata(path)
        .map_err(|err| std::io::Error::new(err.kind(), format!("{}: {err}", path.display())))?;
    let e = h5err(path);
    let file = hdf5::File::open(path).map_err(&e)?;
    let names = file.attr_names().map_err(&e)?;

    check_format(path, &file, &names, FORMAT, VERSION, "snapshot")?;
    let step: u64 = read_attr(path, &file, &names, "step")?;
    let time: f64 = read_attr(path, &file, &names, "time")?;
    let count: u64 = read_attr(path, &file, &names, "count")?;
    let n = usize::try_from(count)
        .map_err(|_| format_err(path, format!("`count` {count} does not fit in memory")))?;

    let frame = Frame {
        step,
        time,
        id: read_column(path, &file, "id", &[n])?,
        material: read_column(path, &file, "material", &[n])?,
        radius: read_column(path, &file, "radius", &[n])?,
        position: triples(read_column(path, &file, "position", &[n, 3])?),
        velocity: triples(read_column(path, &file, "velocity", &[n, 3])?),
        spin: triples(read_column(path, &file, "spin", &[n, 3])?),
    };
    frame.check_consistent().map_err(|m| format_err(path, m))?;
    Ok(frame)
}

pub(super) fn triples(flat: Vec<f64>) -> Vec<[f64; 3]> {
    flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
}

/// Checks the `format` and `version` attributes that every demx HDF5 file (snapshot,
/// checkpoint) carries; `what` names the kind of file in the error.
pub(super) fn check_format(
    path: &Path,
    file: &hdf5::File,
    names: &[String],
    expected: &str,
    expected_version: u32,
    what: &str,
) -> Result<(), SnapshotError> {
    if !names.iter().any(|a| a == "format") {
        return Err(format_err(
            path,
            format!("no `format` attribute (expected \"{expected}\"); not a demx {what}"),
        ));
    }
    let format = read_string_attr(path, file, "format")?;
    if format != expected {
        return Err(format_err(
            path,
            format!("`format` attribute is \"{format}\", expected \"{expected}\""),
        ));
    }
    let version: u32 = read_attr(path, file, names, "version")?;
    if version != expected_version {
        return Err(format_err(
            path,
            format!("unsupported version {version} (this build reads version {expected_version})"),
        ));
    }
    Ok(())
}

/// Reads a text attribute written by us (variable-length UTF-8) or by another
/// tool (variable-length ASCII).
pub(super) fn read_string_attr(
    path: &Path,
    file: &hdf5::Group,
    name: &str,
) -> Result<String, SnapshotError> {
    let e = h5err(path);
    let attr = file.attr(name).map_err(&e)?;
    if !attr.is_scalar() {
        return Err(format_err(
            path,
            format!("attribute `{name}` is not a scalar"),
        ));
    }
    match attr.dtype().and_then(|t| t.to_descriptor()).map_err(&e)? {
        TypeDescriptor::VarLenUnicode => Ok(attr
            .read_scalar::<VarLenUnicode>()
            .map_err(&e)?
            .as_str()
            .to_owned()),
        TypeDescriptor::VarLenAscii => Ok(attr
            .read_scalar::<VarLenAscii>()
            .map_err(&e)?
            .as_str()
            .to_owned()),
        other => Err(format_err(
            path,
            format!("attribute `{name}` has type {other}, expected a variable-length string"),
        )),
    }
}

/// Reads a scalar numeric attribute, requiring exactly type `T` so that a
/// value is never silently converted.
pub(super) fn read_attr<T: H5Type>(
    path: &Path,
    file: &hdf5::Group,
    names: &[String],
    name: &str,
) -> Result<T, SnapshotError> {
    if !names.iter().any(|a| a == name) {
        return Err(format_err(path, format!("missing attribute `{name}`")));
    }
    let e = h5err(path);
    let attr = file.attr(name).map_err(&e)?;
    let found = attr.dtype().and_then(|t| t.to_descriptor()).map_err(&e)?;
    let want = T::type_descriptor();
    if found != want {
        return Err(format_err(
            path,
            format!("attribute `{name}` has type {found}, expected {want}"),
        ));
    }
    if !attr.is_scalar() {
        return Err(format_err(
            path,
            format!(
                "attribute `{name}` has shape {:?}, expected a scalar",
                attr.shape()
            ),
        ));
    }
    attr.read_scalar().map_err(&e)
}

/// Reads a dataset, requiring element type `T` and exactly `shape`.
pub(super) fn read_column<T: H5Type>(
    path: &Path,
    file: &hdf5::Group,
    name: &str,
    shape: &[usize],
) -> Result<Vec<T>, SnapshotError> {
    if !file.link_exists(name) {
        return Err(format_err(path, format!("missing dataset `/{name}`")));
    }
    let e = h5err(path);
    let ds = file.dataset(name).map_err(&e)?;
    let found = ds.dtype().and_then(|t| t.to_descriptor()).map_err(&e)?;
    let want = T::type_descriptor();
    if found != want {
        return Err(format_err(
            path,
            format!("dataset `/{name}` has element type {found}, expected {want}"),
        ));
    }
    let actual = ds.shape();
    if actual != shape {
        return Err(format_err(
            path,
            format!(
                "dataset `/{name}` has shape {actual:?}, expected {shape:?} (count = {})",
                shape[0]
            ),
        ));
    }
    if shape.iter().product::<usize>() == 0 {
        return Ok(Vec::new());
    }
    ds.read_raw().map_err(&e)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Frame {
        Frame {
            step: u64::MAX - 1,
            time: 1.234_567_890_123_456_7e-3,
            id: vec![0, 5, u64::MAX],
            material: vec![0, 7, u32::MAX],
            radius: vec![1e-300, 5e-324, f64::MAX],
            position: vec![
                [-0.0, 0.1, 0.2],
                [f64::MIN_POSITIVE, -1e300, 3.0],
                [1.0 / 3.0, 2.0, -7.5],
            ],
            velocity: vec![
                [f64::EPSILON, -0.0, 1e-300],
                [0.0; 3],
                [-f64::MAX, 1e10, -1e-10],
            ],
            spin: vec![
                [f64::INFINITY, f64::NEG_INFINITY, 4.0],
                [1.5; 3],
                [0.1, 0.2, 0.3],
            ],
        }
    }

    /// Bitwise comparison: `PartialEq` would call `-0.0 == 0.0` equal.
    fn bits(f: &Frame) -> Vec<u64> {
        let mut v = vec![f.step, f.time.to_bits()];
        v.extend(&f.id);
        v.extend(f.material.iter().map(|&m| u64::from(m)));
        v.extend(f.radius.iter().map(|x| x.to_bits()));
        for a in [&f.position, &f.velocity, &f.spin] {
            v.extend(a.as_flattened().iter().map(|x| x.to_bits()));
        }
        v
    }

    #[test]
    fn round_trip_is_bitwise_exact() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.h5");
        let f = sample();
        write_snapshot(&p, &f).unwrap();
        let g = read_snapshot(&p).unwrap();
        assert_eq!(bits(&f), bits(&g));
        assert_eq!(g.position[0][0].to_bits(), (-0.0f64).to_bits());
        // Only the final file remains.
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn nan_survives_the_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nan.h5");
        let mut f = sample();
        f.spin[1][2] = f64::NAN;
        write_snapshot(&p, &f).unwrap();
        assert_eq!(bits(&read_snapshot(&p).unwrap()), bits(&f));
    }

    #[test]
    fn empty_frame_works() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("empty.h5");
        let f = Frame {
            step: 9,
            time: 2.5,
            ..Frame::default()
        };
        write_snapshot(&p, &f).unwrap();
        assert_eq!(read_snapshot(&p).unwrap(), f);
    }

    #[test]
    fn overwrite_replaces_previous_snapshot() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.h5");
        write_snapshot(&p, &Frame::default()).unwrap();
        write_snapshot(&p, &sample()).unwrap();
        assert_eq!(bits(&read_snapshot(&p).unwrap()), bits(&sample()));
    }

    #[test]
    fn inconsistent_frame_is_not_written() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.h5");
        let mut f = sample();
        f.radius.pop();
        let e = write_snapshot(&p, &f).unwrap_err();
        assert!(matches!(e, SnapshotError::Format(_)), "{e}");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 0);
    }

    /// Writes a snapshot of `sample()` by hand, leaving out the items named in
    /// `skip`, then lets `extra` add replacements (HDF5 has no public way here
    /// to delete an attribute in place).
    fn custom(
        skip: &[&str],
        extra: impl FnOnce(&hdf5::File),
    ) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("d.h5");
        let f = sample();
        let file = hdf5::File::create(&p).unwrap();
        let keep = |name: &str| !skip.contains(&name);
        if keep("format") {
            let s: VarLenUnicode = FORMAT.parse().unwrap();
            file.new_attr::<VarLenUnicode>()
                .create("format")
                .unwrap()
                .write_scalar(&s)
                .unwrap();
        }
        if keep("version") {
            write_attr(&file, "version", &VERSION).unwrap();
        }
        write_attr(&file, "step", &f.step).unwrap();
        write_attr(&file, "time", &f.time).unwrap();
        write_attr(&file, "count", &3u64).unwrap();
        if keep("id") {
            write_column(&file, "id", &[3], &f.id).unwrap();
        }
        write_column(&file, "material", &[3], &f.material).unwrap();
        if keep("radius") {
            write_column(&file, "radius", &[3], &f.radius).unwrap();
        }
        write_column(&file, "position", &[3, 3], f.position.as_flattened()).unwrap();
        if keep("velocity") {
            write_column(&file, "velocity", &[3, 3], f.velocity.as_flattened()).unwrap();
        }
        if keep("spin") {
            write_column(&file, "spin", &[3, 3], f.spin.as_flattened()).unwrap();
        }
        extra(&file);
        file.close().unwrap();
        (dir, p)
    }

    #[test]
    fn handmade_file_is_accepted() {
        let (_d, p) = custom(&[], |_| {});
        assert_eq!(bits(&read_snapshot(&p).unwrap()), bits(&sample()));
    }

    fn format_message(p: &Path) -> String {
        match read_snapshot(p) {
            Err(SnapshotError::Format(m)) => m,
            other => panic!("expected a format error, got {other:?}"),
        }
    }

    #[test]
    fn wrong_format_attribute_is_rejected() {
        let (_d, p) = custom(&["format"], |f| {
            let s: VarLenUnicode = "liggghts-dump".parse().unwrap();
            f.new_attr::<VarLenUnicode>()
                .create("format")
                .unwrap()
                .write_scalar(&s)
                .unwrap();
        });
        let m = format_message(&p);
        assert!(m.contains("\"liggghts-dump\""), "{m}");
    }

    #[test]
    fn missing_format_attribute_is_rejected() {
        let (_d, p) = custom(&["format"], |_| {});
        assert!(format_message(&p).contains("not a demx snapshot"));
    }

    #[test]
    fn other_version_is_rejected() {
        let (_d, p) = custom(&["version"], |f| {
            write_attr(f, "version", &2u32).unwrap();
        });
        assert!(format_message(&p).contains("unsupported version 2"));
    }

    #[test]
    fn wrong_shape_is_rejected() {
        let (_d, p) = custom(&["spin"], |f| {
            write_column(f, "spin", &[3, 2], &[0.0f64; 6]).unwrap();
        });
        let m = format_message(&p);
        assert!(
            m.contains("`/spin` has shape [3, 2], expected [3, 3]"),
            "{m}"
        );
    }

    #[test]
    fn wrong_element_type_is_rejected() {
        let (_d, p) = custom(&["radius"], |f| {
            write_column(f, "radius", &[3], &[1.0f32; 3]).unwrap();
        });
        assert!(format_message(&p).contains("`/radius` has element type float32"));
    }

    #[test]
    fn missing_dataset_and_unsorted_ids_are_rejected() {
        let (_d, p) = custom(&["velocity"], |_| {});
        assert!(format_message(&p).contains("missing dataset `/velocity`"));
        let (_d, p) = custom(&["id"], |f| {
            write_column(f, "id", &[3], &[3u64, 2, 1]).unwrap();
        });
        assert!(format_message(&p).contains("strictly increasing"));
    }

    #[test]
    fn missing_and_non_hdf5_files_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nope.h5");
        assert!(matches!(read_snapshot(&p), Err(SnapshotError::Io(_))));
        fs::write(&p, b"not hdf5").unwrap();
        assert!(matches!(read_snapshot(&p), Err(SnapshotError::Hdf5(_))));
    }
}
