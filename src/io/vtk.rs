//! ParaView output: particles as `.vtu`, a `.pvd` time series, and triangle
//! meshes (walls) as `.vtu`.
//!
//! The VTK XML is written by hand rather than through `vtkio`: the crate is
//! built with `default-features = false`, which leaves out vtkio's `xml`
//! feature, so it can only write legacy `.vtk` files. The format needed here
//! is small and fixed, and writing it directly keeps full control of number
//! formatting.
//!
//! Data are written in ASCII (`format="ascii"`, no base64) so the files can
//! be diffed and read by eye. Floating-point values use Rust's shortest
//! round-trip representation (`{:?}`, e.g. `0.1`, `1e-300`, `-0.0`), so a
//! value read back with any correct decimal parser is bitwise identical: no
//! precision is lost to the usual 6 or 15 digits (checked against VTK 9's
//! own `vtkXMLUnstructuredGridReader`). Non-finite values are written as
//! `NaN`, `inf` and `-inf` rather than altered; VTK 9 reads `NaN` and `inf`
//! but turns `-inf` into `inf`. That is acceptable: a non-finite value means
//! the run has already failed, and the HDF5 snapshot keeps it exactly.
//!
//! Every file is written atomically (temporary file, then rename; see
//! [`super::atomic`]), so ParaView never opens a half-written step.

use std::io::{self, Write};
use std::path::Path;

use super::atomic::write_atomic;
use super::frame::Frame;

/// VTK cell type id of a single point.
const VTK_VERTEX: u8 = 1;
/// VTK cell type id of a triangle.
const VTK_TRIANGLE: u8 = 5;

/// A value that can be written into an ASCII `DataArray`.
trait Ascii: Copy {
    fn put<W: Write>(self, w: &mut W) -> io::Result<()>;
}

impl Ascii for f64 {
    fn put<W: Write>(self, w: &mut W) -> io::Result<()> {
        // Debug, unlike Display, switches to exponent notation for very large
        // and small magnitudes, and both are shortest round-trip exact.
        write!(w, "{self:?}")
    }
}

macro_rules! ascii_int {
    ($($t:ty),*) => {
        $(impl Ascii for $t {
            fn put<W: Write>(self, w: &mut W) -> io::Result<()> {
                write!(w, "{self}")
            }
        })*
    };
}
ascii_int!(u8, u32, u64, i64);

/// Writes one `<DataArray>` with `components` values per tuple and one tuple
/// per line.
fn data_array<W: Write, T: Ascii>(
    w: &mut W,
    vtk_type: &str,
    name: &str,
    components: usize,
    values: &[T],
) -> io::Result<()> {
    data_array_lines(w, vtk_type, name, components, components, values)
}

/// Like [`data_array`], but with `per_line` values per line, so that a
/// one-component array (cell connectivity, which VTK requires to have one
/// component) can still show one cell per line.
fn data_array_lines<W: Write, T: Ascii>(
    w: &mut W,
    vtk_type: &str,
    name: &str,
    components: usize,
    per_line: usize,
    values: &[T],
) -> io::Result<()> {
    write!(w, "        <DataArray type=\"{vtk_type}\" Name=\"{name}\"")?;
    if components != 1 {
        write!(w, " NumberOfComponents=\"{components}\"")?;
    }
    writeln!(w, " format=\"ascii\">")?;
    for line in values.chunks(per_line.max(1)) {
        w.write_all(b"         ")?;
        for &v in line {
            w.write_all(b" ")?;
            v.put(w)?;
        }
        w.write_all(b"\n")?;
    }
    writeln!(w, "        </DataArray>")
}

fn begin_piece<W: Write>(w: &mut W, points: usize, cells: usize) -> io::Result<()> {
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">"
    )?;
    writeln!(w, "  <UnstructuredGrid>")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{points}\" NumberOfCells=\"{cells}\">"
    )
}

fn points<W: Write>(w: &mut W, xyz: &[[f64; 3]]) -> io::Result<()> {
    writeln!(w, "      <Points>")?;
    data_array(w, "Float64", "Points", 3, xyz.as_flattened())?;
    writeln!(w, "      </Points>")
}

/// Writes the `<Cells>` block for cells that all have `per_cell` points.
fn cells<W: Write>(
    w: &mut W,
    connectivity: &[i64],
    per_cell: usize,
    cell_type: u8,
) -> io::Result<()> {
    let n = connectivity.len() / per_cell;
    let offsets: Vec<i64> = (1..=n).map(|k| (k * per_cell) as i64).collect();
    writeln!(w, "      <Cells>")?;
    data_array_lines(w, "Int64", "connectivity", 1, per_cell, connectivity)?;
    data_array(w, "Int64", "offsets", 1, &offsets)?;
    data_array(w, "UInt8", "types", 1, &vec![cell_type; n])?;
    writeln!(w, "      </Cells>")
}

fn end_piece<W: Write>(w: &mut W) -> io::Result<()> {
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </UnstructuredGrid>")?;
    writeln!(w, "</VTKFile>")
}

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, msg)
}

/// Writes `frame` as an UnstructuredGrid of one `VTK_VERTEX` cell per
/// particle, at the particle centres.
///
/// Point data: `id` (UInt64), `material` (UInt32), and as Float64 `radius`,
/// `diameter`, `velocity` (3 components), `spin` (3 components, rad/s) and
/// `speed` (|velocity|). `diameter` is the active scalar so that ParaView's
/// Glyph filter with a sphere of diameter 1, scaled by `diameter`, draws the
/// particles at true size. An inconsistent frame is an `InvalidInput` error.
pub fn write_particles_vtu(path: &Path, frame: &Frame) -> io::Result<()> {
    frame.check_consistent().map_err(invalid)?;
    let n = frame.len();
    let diameter: Vec<f64> = frame.radius.iter().map(|r| 2.0 * r).collect();
    let speed: Vec<f64> = frame
        .velocity
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .collect();
    let connectivity: Vec<i64> = (0..n as i64).collect();
    write_atomic(path, |w| {
        begin_piece(w, n, n)?;
        writeln!(
            w,
            "      <PointData Scalars=\"diameter\" Vectors=\"velocity\">"
        )?;
        data_array(w, "UInt64", "id", 1, &frame.id)?;
        data_array(w, "UInt32", "material", 1, &frame.material)?;
        data_array(w, "Float64", "radius", 1, &frame.radius)?;
        data_array(w, "Float64", "diameter", 1, &diameter)?;
        data_array(w, "Float64", "velocity", 3, frame.velocity.as_flattened())?;
        data_array(w, "Float64", "spin", 3, frame.spin.as_flattened())?;
        data_array(w, "Float64", "speed", 1, &speed)?;
        writeln!(w, "      </PointData>")?;
        points(w, &frame.position)?;
        cells(w, &connectivity, 1, VTK_VERTEX)?;
        end_piece(w)
    })
}

/// Writes a triangle surface mesh (walls) as an UnstructuredGrid of
/// `VTK_TRIANGLE` cells. A vertex index out of range is an `InvalidInput`
/// error and nothing is written.
pub fn write_triangles_vtu(
    path: &Path,
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
) -> io::Result<()> {
    if let Some((t, tri)) = triangles
        .iter()
        .enumerate()
        .find(|(_, tri)| tri.iter().any(|&i| i as usize >= vertices.len()))
    {
        return Err(invalid(format!(
            "triangle {t} {tri:?} refers to a vertex beyond the {} given",
            vertices.len()
        )));
    }
    let connectivity: Vec<i64> = triangles
        .as_flattened()
        .iter()
        .map(|&i| i64::from(i))
        .collect();
    write_atomic(path, |w| {
        begin_piece(w, vertices.len(), triangles.len())?;
        points(w, vertices)?;
        cells(w, &connectivity, 3, VTK_TRIANGLE)?;
        end_piece(w)
    })
}

/// Escapes the five XML special characters for use inside an attribute.
fn escape_xml(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

/// Writes a ParaView collection (`.pvd`) listing `(time, file)` entries, one
/// `<DataSet timestep="time" file="file"/>` each, in the order given.
///
/// File names are written as given (normally relative to the `.pvd`'s
/// directory, which is how ParaView resolves them) with XML special
/// characters escaped. A non-finite time is an `InvalidInput` error, since
/// ParaView cannot place it on the time axis.
pub fn write_pvd(path: &Path, entries: &[(f64, String)]) -> io::Result<()> {
    if let Some((t, f)) = entries.iter().find(|(t, _)| !t.is_finite()) {
        return Err(invalid(format!("timestep {t} of {f:?} is not finite")));
    }
    write_atomic(path, |w| {
        writeln!(w, "<?xml version=\"1.0\"?>")?;
        writeln!(
            w,
            "<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">"
        )?;
        writeln!(w, "  <Collection>")?;
        for (t, file) in entries {
            writeln!(
                w,
                "    <DataSet timestep=\"{t:?}\" group=\"\" part=\"0\" file=\"{}\"/>",
                escape_xml(file)
            )?;
        }
        writeln!(w, "  </Collection>")?;
        writeln!(w, "</VTKFile>")
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    /// The text of attribute `key` in the first element that has it.
    fn attr<'a>(xml: &'a str, key: &str) -> &'a str {
        let start = xml.find(&format!(" {key}=\"")).unwrap() + key.len() + 3;
        let len = xml[start..].find('"').unwrap();
        &xml[start..start + len]
    }

    /// The whitespace-separated values of the `DataArray` called `name`,
    /// and its declared type and component count.
    fn array<'a>(xml: &'a str, name: &str) -> (&'a str, usize, Vec<&'a str>) {
        let open = xml.find(&format!("Name=\"{name}\"")).unwrap();
        let tag_start = xml[..open].rfind("<DataArray").unwrap();
        let tag_end = open + xml[open..].find('>').unwrap();
        let tag = &xml[tag_start..tag_end];
        let ty = attr(tag, "type");
        let comps = if tag.contains("NumberOfComponents") {
            attr(tag, "NumberOfComponents").parse().unwrap()
        } else {
            1
        };
        let body_end = tag_end + xml[tag_end..].find("</DataArray>").unwrap();
        let values = xml[tag_end + 1..body_end].split_whitespace().collect();
        (ty, comps, values)
    }

    fn floats(values: &[&str]) -> Vec<u64> {
        values
            .iter()
            .map(|s| s.parse::<f64>().unwrap().to_bits())
            .collect()
    }

    fn bits(values: &[f64]) -> Vec<u64> {
        values.iter().map(|x| x.to_bits()).collect()
    }

    fn sample() -> Frame {
        Frame {
            step: 10,
            time: 0.001,
            id: vec![2, 3, 9],
            material: vec![0, 1, 4_000_000_000],
            radius: vec![1e-3, 0.1 + 0.2, 1e-300],
            position: vec![
                [-0.0, 1.0 / 3.0, 2.0 / 3.0],
                [1e16, -1e-16, 123_456.789_012_345_67],
                [f64::MAX, f64::MIN_POSITIVE, 5e-324],
            ],
            velocity: vec![[3.0, 4.0, 0.0], [0.0; 3], [-1.0, 0.0, 0.0]],
            spin: vec![[0.1, 0.2, 0.3], [1.0, -1.0, 2.5], [0.0; 3]],
        }
    }

    #[test]
    fn particles_round_trip_to_full_precision() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("p.vtu");
        let f = sample();
        write_particles_vtu(&p, &f).unwrap();
        let xml = fs::read_to_string(&p).unwrap();
        assert!(xml.contains("type=\"UnstructuredGrid\""));
        assert_eq!(attr(&xml, "NumberOfPoints"), "3");
        assert_eq!(attr(&xml, "NumberOfCells"), "3");

        let (ty, c, v) = array(&xml, "Points");
        assert_eq!((ty, c), ("Float64", 3));
        assert_eq!(floats(&v), bits(f.position.as_flattened()));
        let (ty, _, v) = array(&xml, "id");
        assert_eq!(ty, "UInt64");
        assert_eq!(v, ["2", "3", "9"]);
        let (ty, _, v) = array(&xml, "material");
        assert_eq!(ty, "UInt32");
        assert_eq!(v, ["0", "1", "4000000000"]);
        assert_eq!(floats(&array(&xml, "radius").2), bits(&f.radius));
        let d: Vec<f64> = f.radius.iter().map(|r| 2.0 * r).collect();
        assert_eq!(floats(&array(&xml, "diameter").2), bits(&d));
        let (ty, c, v) = array(&xml, "velocity");
        assert_eq!((ty, c), ("Float64", 3));
        assert_eq!(floats(&v), bits(f.velocity.as_flattened()));
        let (_, c, v) = array(&xml, "spin");
        assert_eq!(c, 3);
        assert_eq!(floats(&v), bits(f.spin.as_flattened()));
        assert_eq!(floats(&array(&xml, "speed").2), bits(&[5.0, 0.0, 1.0]));
        assert_eq!(array(&xml, "connectivity").2, ["0", "1", "2"]);
        assert_eq!(array(&xml, "offsets").2, ["1", "2", "3"]);
        assert_eq!(array(&xml, "types").2, ["1", "1", "1"]);

        // 17 significant digits survive, e.g. for 1/3 and 0.1 + 0.2.
        assert!(xml.contains("0.3333333333333333"));
        assert!(xml.contains("0.30000000000000004"));
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn empty_frame_gives_an_empty_grid() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("e.vtu");
        write_particles_vtu(&p, &Frame::default()).unwrap();
        let xml = fs::read_to_string(&p).unwrap();
        assert_eq!(attr(&xml, "NumberOfPoints"), "0");
        assert!(array(&xml, "radius").2.is_empty());
    }

    #[test]
    fn inconsistent_frame_is_rejected() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.vtu");
        let mut f = sample();
        f.spin.pop();
        let e = write_particles_vtu(&p, &f).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(!p.exists());
    }

    #[test]
    fn triangles_are_written() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("wall.vtu");
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.1],
            [1.0, 1.0, 0.0],
        ];
        write_triangles_vtu(&p, &v, &[[0, 1, 2], [1, 3, 2]]).unwrap();
        let xml = fs::read_to_string(&p).unwrap();
        assert_eq!(attr(&xml, "NumberOfPoints"), "4");
        assert_eq!(attr(&xml, "NumberOfCells"), "2");
        assert_eq!(floats(&array(&xml, "Points").2), bits(v.as_flattened()));
        assert_eq!(
            array(&xml, "connectivity").2,
            ["0", "1", "2", "1", "3", "2"]
        );
        assert_eq!(array(&xml, "offsets").2, ["3", "6"]);
        assert_eq!(array(&xml, "types").2, ["5", "5"]);
    }

    #[test]
    fn out_of_range_triangle_is_rejected() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("wall.vtu");
        let e = write_triangles_vtu(&p, &[[0.0; 3]; 3], &[[0, 1, 3]]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(!p.exists());
    }

    #[test]
    fn pvd_lists_entries_and_escapes_names() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.pvd");
        let entries = vec![
            (0.0, "vtk/p_0.vtu".to_string()),
            (0.1 + 0.2, "a&b <\"c\"> 'd'.vtu".to_string()),
        ];
        write_pvd(&p, &entries).unwrap();
        let xml = fs::read_to_string(&p).unwrap();
        assert!(xml.contains("type=\"Collection\""));
        assert_eq!(xml.matches("<DataSet ").count(), 2);
        assert!(xml.contains("timestep=\"0.0\" group=\"\" part=\"0\" file=\"vtk/p_0.vtu\"/>"));
        assert!(xml.contains(
            "timestep=\"0.30000000000000004\" group=\"\" part=\"0\" \
             file=\"a&amp;b &lt;&quot;c&quot;&gt; &apos;d&apos;.vtu\"/>"
        ));
    }

    #[test]
    fn pvd_rejects_non_finite_time() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.pvd");
        let e = write_pvd(&p, &[(f64::NAN, "x.vtu".into())]).unwrap_err();
        assert_eq!(e.kind(), io::ErrorKind::InvalidInput);
        assert!(!p.exists());
    }
}
