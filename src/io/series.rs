//! CSV time series: a header row of column names, then one row of numbers per
//! sample.
//!
//! Numbers are written with Rust's shortest round-trip representation
//! (`{:?}`: `0.1`, `1e-300`, `-0.0`, `NaN`, `inf`), so reading a value back
//! gives the identical `f64`, and tools such as pandas or numpy parse it.
//! Lines end in `\n`; names that need it are quoted by the `csv` crate.
//!
//! A [`SeriesWriter`] fills a file progressively over a run and shows it under
//! its final name only on [`SeriesWriter::finish`]; until then, and for good
//! if the run is cut short, the data sit in a `.NAME.partial-<pid>-<n>` file
//! next to it (see [`super::atomic::AtomicFile`]).

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::atomic::{write_atomic, AtomicFile};

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

fn csv_writer<W: Write>(w: W) -> csv::Writer<W> {
    csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(w)
}

fn check_columns(columns: &[&str]) -> io::Result<()> {
    if columns.is_empty() {
        return Err(invalid("a table needs at least one column".into()));
    }
    Ok(())
}

/// Writes one row, or fails without writing anything if its length is wrong.
fn put_row<W: Write>(
    csv: &mut csv::Writer<W>,
    columns: usize,
    values: &[f64],
    buf: &mut String,
) -> io::Result<()> {
    if values.len() != columns {
        return Err(invalid(format!(
            "row has {} values but the table has {columns} columns",
            values.len()
        )));
    }
    for v in values {
        buf.clear();
        // Writing into a String cannot fail.
        let _ = write!(buf, "{v:?}");
        csv.write_field(buf.as_bytes())?;
    }
    csv.write_record(None::<&[u8]>)?;
    Ok(())
}

/// A CSV time series written progressively during a run, appearing under its
/// final name only when [`SeriesWriter::finish`] succeeds.
#[derive(Debug)]
pub struct SeriesWriter {
    csv: csv::Writer<AtomicFile>,
    columns: usize,
    buf: String,
}

impl SeriesWriter {
    /// Starts a series with the given column names (at least one), writing
    /// the header row into the partial file.
    pub fn create(path: &Path, columns: &[&str]) -> io::Result<Self> {
        check_columns(columns)?;
        let mut csv = csv_writer(AtomicFile::create(path)?);
        csv.write_record(columns)?;
        Ok(Self {
            csv,
            columns: columns.len(),
            buf: String::new(),
        })
    }

    /// Appends one row. A row whose length differs from the number of
    /// columns is an `InvalidInput` error and is not written.
    pub fn row(&mut self, values: &[f64]) -> io::Result<()> {
        put_row(&mut self.csv, self.columns, values, &mut self.buf)
    }

    /// Pushes buffered rows to the partial file, so a long run can be watched
    /// (or survives a kill) without waiting for [`SeriesWriter::finish`].
    pub fn flush(&mut self) -> io::Result<()> {
        self.csv.flush()
    }

    /// Continues a series a run cut short left in `partial` (see [`AtomicFile::reopen`]): its
    /// first `len` bytes, header included, are kept.
    pub fn reopen(path: &Path, partial: &Path, len: u64, columns: usize) -> io::Result<Self> {
        Ok(Self {
            csv: csv_writer(AtomicFile::reopen(path, partial, len)?),
            columns,
            buf: String::new(),
        })
    }

    /// Flushes and `fsync`s the rows written so far; returns the partial file and its length,
    /// which a checkpoint records.
    pub fn sync(&mut self) -> io::Result<(PathBuf, u64)> {
        self.csv.flush()?;
        let file = self.csv.get_ref();
        let len = file.sync_flushed()?;
        Ok((file.partial_path().to_path_buf(), len))
    }

    /// Flushes, syncs and renames the series onto its final path.
    pub fn finish(self) -> io::Result<()> {
        let file = self.csv.into_inner().map_err(|e| e.into_error())?;
        file.finish()
    }
}

/// Writes a whole table at once, atomically. Every row must have one value
/// per column; otherwise nothing is written and an existing file is kept.
pub fn write_table(path: &Path, columns: &[&str], rows: &[Vec<f64>]) -> io::Result<()> {
    check_columns(columns)?;
    // Checked up front so a bad row cannot leave a temporary to clean up.
    if let Some((i, r)) = rows
        .iter()
        .enumerate()
        .find(|(_, r)| r.len() != columns.len())
    {
        return Err(invalid(format!(
            "row {i} has {} values but the table has {} columns",
            r.len(),
            columns.len()
        )));
    }
    write_atomic(path, |w| {
        let mut csv = csv_writer(w);
        csv.write_record(columns)?;
        let mut buf = String::new();
        for r in rows {
            put_row(&mut csv, columns.len(), r, &mut buf)?;
        }
        csv.flush()
    })
}

/// Reads a table written by [`SeriesWriter`] or [`write_table`] (or any CSV
/// with a header row and numeric fields): the column names and the rows.
///
/// Errors name the file, line and column of the problem.
pub fn read_table(path: &Path) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let where_ = |e: csv::Error| format!("{}: {e}", path.display());
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(where_)?;
    let columns: Vec<String> = reader
        .headers()
        .map_err(where_)?
        .iter()
        .map(str::to_owned)
        .collect();
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(where_)?;
        let line = record.position().map_or(0, |p| p.line());
        let row = record
            .iter()
            .zip(&columns)
            .map(|(field, name)| {
                field.parse::<f64>().map_err(|_| {
                    format!(
                        "{}: line {line}, column `{name}`: `{field}` is not a number",
                        path.display()
                    )
                })
            })
            .collect::<Result<Vec<f64>, String>>()?;
        rows.push(row);
    }
    Ok((columns, rows))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    fn bits(rows: &[Vec<f64>]) -> Vec<Vec<u64>> {
        rows.iter()
            .map(|r| r.iter().map(|x| x.to_bits()).collect())
            .collect()
    }

    fn rows() -> Vec<Vec<f64>> {
        vec![
            vec![0.0, 0.1 + 0.2, -0.0],
            vec![1e-300, f64::MAX, 5e-324],
            vec![1.0 / 3.0, f64::INFINITY, -1e16],
        ]
    }

    #[test]
    fn series_round_trips_bitwise_and_appears_on_finish() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("energy.csv");
        let mut s = SeriesWriter::create(&p, &["time", "kinetic energy", "a,b"]).unwrap();
        for r in rows() {
            s.row(&r).unwrap();
        }
        s.flush().unwrap();
        assert!(!p.exists(), "final file appears only on finish");
        s.finish().unwrap();
        let (cols, back) = read_table(&p).unwrap();
        assert_eq!(cols, ["time", "kinetic energy", "a,b"]);
        assert_eq!(bits(&back), bits(&rows()));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
        let text = fs::read_to_string(&p).unwrap();
        assert!(text.starts_with("time,kinetic energy,\"a,b\"\n0.0,0.30000000000000004,-0.0\n"));
    }

    #[test]
    fn nan_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("n.csv");
        write_table(&p, &["x"], &[vec![f64::NAN]]).unwrap();
        assert!(read_table(&p).unwrap().1[0][0].is_nan());
    }

    #[test]
    fn wrong_row_length_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        let mut s = SeriesWriter::create(&p, &["t", "x"]).unwrap();
        s.row(&[0.0, 1.0]).unwrap();
        let e = s.row(&[1.0]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        s.row(&[2.0, 3.0]).unwrap();
        s.finish().unwrap();
        assert_eq!(read_table(&p).unwrap().1, [vec![0.0, 1.0], vec![2.0, 3.0]]);
    }

    #[test]
    fn unfinished_series_leaves_only_a_partial_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.csv");
        let mut s = SeriesWriter::create(&p, &["t"]).unwrap();
        s.row(&[1.0]).unwrap();
        drop(s);
        assert!(!p.exists());
        let names: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 1);
        assert!(names[0].starts_with(".s.csv.partial-"), "{names:?}");
        let partial = dir.path().join(&names[0]);
        assert_eq!(fs::read_to_string(partial).unwrap(), "t\n1.0\n");
    }

    #[test]
    fn write_table_round_trips_and_checks_rows() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("t.csv");
        write_table(&p, &["a", "b", "c"], &rows()).unwrap();
        let (cols, back) = read_table(&p).unwrap();
        assert_eq!(cols, ["a", "b", "c"]);
        assert_eq!(bits(&back), bits(&rows()));

        let e = write_table(&p, &["a", "b", "c"], &[vec![1.0]]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert_eq!(
            bits(&read_table(&p).unwrap().1),
            bits(&rows()),
            "old file kept"
        );
        assert!(write_table(&p, &[], &[]).is_err());

        let empty = dir.path().join("empty.csv");
        write_table(&empty, &["only"], &[]).unwrap();
        assert_eq!(
            read_table(&empty).unwrap(),
            (vec!["only".to_string()], vec![])
        );
    }

    #[test]
    fn read_table_reports_bad_input() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.csv");
        fs::write(&p, "t,x\n0,1\n1,oops\n").unwrap();
        let e = read_table(&p).unwrap_err();
        assert!(e.contains("line 3, column `x`: `oops`"), "{e}");
        fs::write(&p, "t,x\n0,1\n1\n").unwrap();
        assert!(read_table(&p).is_err(), "ragged rows are an error");
        assert!(read_table(&dir.path().join("missing.csv")).is_err());
    }
}
