//! Reading (ASCII and binary) and writing (ASCII) of STL triangle files.
//!
//! The parsers are written here rather than taken from `stl_io` because the
//! solver needs stricter validation than a general-purpose reader gives: a
//! binary file must be exactly the size its header declares (a truncated or
//! padded file usually means a broken export), every coordinate must be
//! finite, and ASCII errors must say on which line and what was expected.
//! Facet normals in the file are ignored; the mesh recomputes them from the
//! vertex order.
//!
//! Error messages never contain the file path: callers add it, so the same
//! message reads well for files, in-memory buffers and tests.

use std::io::Write;
use std::path::Path;

use nalgebra::Vector3;

type Vec3 = Vector3<f64>;

/// Size of the binary STL header: 80 free bytes and a little-endian `u32`
/// triangle count.
const BINARY_HEADER_LEN: u64 = 84;

/// Size of one binary STL triangle record: normal and three vertices as 12
/// little-endian `f32`, then a 2-byte attribute count.
const BINARY_TRIANGLE_LEN: u64 = 50;

/// Longest excerpt of an unexpected token quoted in an error message, so a
/// binary blob misread as text cannot produce a huge message.
const MAX_QUOTED_TOKEN: usize = 40;

/// Errors from reading an STL file.
#[derive(Debug, thiserror::Error)]
pub enum StlError {
    /// Reading the file failed.
    #[error("{0}")]
    Io(#[from] std::io::Error),
    /// The file has no bytes at all.
    #[error("the file is empty")]
    Empty,
    /// The file is neither ASCII STL nor long enough for a binary header.
    #[error(
        "the file is too short to be an STL file ({len} bytes; a binary STL needs at least 84)"
    )]
    TooShort {
        /// File size in bytes.
        len: u64,
    },
    /// The binary header declares more triangles than the file holds.
    #[error(
        "binary STL header declares {declared} triangles, which needs {needed} bytes, \
         but the file has only {actual} bytes"
    )]
    Truncated {
        /// Triangle count in the header.
        declared: u32,
        /// `84 + 50 × declared`.
        needed: u64,
        /// File size in bytes.
        actual: u64,
    },
    /// The binary file is longer than its header's triangle count implies.
    #[error(
        "binary STL header declares {declared} triangles (84 + 50·{declared} = {expected} bytes) \
         but the file has {actual} bytes"
    )]
    SizeMismatch {
        /// Triangle count in the header.
        declared: u32,
        /// `84 + 50 × declared`.
        expected: u64,
        /// File size in bytes.
        actual: u64,
    },
    /// Malformed ASCII STL.
    #[error("ASCII STL parse error at line {line}: expected {expected}, found {found}")]
    Parse {
        /// 1-based line number.
        line: usize,
        /// What the parser expected there.
        expected: String,
        /// What it found (quoted token, or "end of file").
        found: String,
    },
    /// A vertex coordinate is NaN or infinite.
    #[error("triangle {triangle} has a non-finite vertex coordinate (NaN or infinity)")]
    NonFinite {
        /// 0-based index of the triangle in the file.
        triangle: usize,
    },
    /// The file is well formed but has no triangles.
    #[error("the STL file contains no triangles")]
    NoTriangles,
}

/// Reads an STL file, ASCII or binary (detected from the content, see
/// [`read_stl_bytes`]), as a list of triangles (three corners each).
///
/// # Errors
/// [`StlError::Io`] if the file cannot be read, is not a regular file or is larger than
/// [`crate::io::limited::DATA_LIMIT`], otherwise as
/// [`read_stl_bytes`]. The path is not part of the message.
pub fn read_stl(path: &Path) -> Result<Vec<[Vec3; 3]>, StlError> {
    let bytes = crate::io::limited::read(path, crate::io::limited::DATA_LIMIT)?;
    read_stl_bytes(&bytes)
}

/// Parses the bytes of an STL file, ASCII or binary.
///
/// Many binary files start with `solid` in their free-form header, so that
/// prefix alone does not mean ASCII. The file is parsed as ASCII only if it
/// starts with `solid` (after optional whitespace), its size is *not* exactly
/// `84 + 50·N` for the count `N` in bytes 80..84, it contains the word
/// `facet` or `endsolid`, and it has no NUL byte (which no text file has but
/// nearly every binary one does); otherwise it is parsed as binary, which must
/// then be exactly `84 + 50·N` bytes.
///
/// # Errors
/// Every [`StlError`] variant but `Io`: empty or too short input, truncated
/// or wrongly sized binary data, ASCII syntax errors (with line number),
/// non-finite coordinates, no triangles.
pub fn read_stl_bytes(bytes: &[u8]) -> Result<Vec<[Vec3; 3]>, StlError> {
    if bytes.is_empty() {
        return Err(StlError::Empty);
    }
    if looks_ascii(bytes) {
        parse_ascii(bytes)
    } else {
        parse_binary(bytes)
    }
}

/// The file length as `u64` (lossless on every supported platform).
fn len_u64(bytes: &[u8]) -> u64 {
    u64::try_from(bytes.len()).unwrap_or(u64::MAX)
}

/// Triangle count declared by a binary header, if the file has one.
fn declared_count(bytes: &[u8]) -> Option<u32> {
    let raw: [u8; 4] = bytes.get(80..84)?.try_into().ok()?;
    Some(u32::from_le_bytes(raw))
}

fn binary_size(n: u32) -> u64 {
    BINARY_HEADER_LEN + BINARY_TRIANGLE_LEN * u64::from(n)
}

/// Skips a UTF-8 byte-order mark and leading ASCII whitespace.
fn trim_start(bytes: &[u8]) -> &[u8] {
    let b = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let start = b
        .iter()
        .position(|c| !c.is_ascii_whitespace())
        .unwrap_or(b.len());
    &b[start..]
}

fn contains_ignore_case(haystack: &[u8], needle: &[u8]) -> bool {
    haystack
        .windows(needle.len())
        .any(|w| w.eq_ignore_ascii_case(needle))
}

/// The ASCII/binary decision documented on [`read_stl_bytes`].
fn looks_ascii(bytes: &[u8]) -> bool {
    let starts_solid = trim_start(bytes)
        .get(..5)
        .is_some_and(|p| p.eq_ignore_ascii_case(b"solid"));
    if !starts_solid {
        return false;
    }
    // A binary file whose size matches its header exactly is binary, whatever
    // its header text says.
    if declared_count(bytes).is_some_and(|n| binary_size(n) == len_u64(bytes)) {
        return false;
    }
    // A text file never contains NUL, while binary records almost always do
    // (zero coordinates, the attribute count), so a truncated binary file
    // whose data happens to contain "facet" still gets the binary diagnosis.
    if bytes.contains(&0) {
        return false;
    }
    contains_ignore_case(bytes, b"facet") || contains_ignore_case(bytes, b"endsolid")
}

fn parse_binary(bytes: &[u8]) -> Result<Vec<[Vec3; 3]>, StlError> {
    let actual = len_u64(bytes);
    let Some(declared) = declared_count(bytes) else {
        return Err(StlError::TooShort { len: actual });
    };
    let expected = binary_size(declared);
    if actual < expected {
        return Err(StlError::Truncated {
            declared,
            needed: expected,
            actual,
        });
    }
    if actual > expected {
        return Err(StlError::SizeMismatch {
            declared,
            expected,
            actual,
        });
    }
    if declared == 0 {
        return Err(StlError::NoTriangles);
    }
    let body = &bytes[84..];
    let mut tris = Vec::with_capacity(body.len() / 50);
    for (t, rec) in body.chunks_exact(50).enumerate() {
        // Bytes 0..12 are the stored normal (ignored), then three vertices of
        // three f32 each, then the 2-byte attribute count (ignored).
        let f = |i: usize| -> f64 {
            let o = 12 + 4 * i;
            let raw = [rec[o], rec[o + 1], rec[o + 2], rec[o + 3]];
            f64::from(f32::from_le_bytes(raw))
        };
        let tri = [0, 1, 2].map(|k| Vec3::new(f(3 * k), f(3 * k + 1), f(3 * k + 2)));
        if !tri.iter().all(|p| p.iter().all(|x| x.is_finite())) {
            return Err(StlError::NonFinite { triangle: t });
        }
        tris.push(tri);
    }
    Ok(tris)
}

/// Whitespace-separated tokens of an ASCII STL, with their 1-based line.
struct Tokens<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
        Tokens {
            bytes,
            pos: 0,
            line: 1,
        }
    }

    fn skip_whitespace(&mut self) {
        while let Some(&c) = self.bytes.get(self.pos) {
            if c == b'\n' {
                self.line += 1;
            } else if !c.is_ascii_whitespace() {
                break;
            }
            self.pos += 1;
        }
    }

    /// Next token and its line, without consuming it.
    fn peek(&mut self) -> Option<(&'a [u8], usize)> {
        self.skip_whitespace();
        let start = self.pos;
        let len = self.bytes[start..]
            .iter()
            .position(|c| c.is_ascii_whitespace())
            .unwrap_or(self.bytes.len() - start);
        (len > 0).then(|| (&self.bytes[start..start + len], self.line))
    }

    fn next_token(&mut self) -> Option<(&'a [u8], usize)> {
        let tok = self.peek()?;
        self.pos += tok.0.len();
        Some(tok)
    }

    /// Skips the rest of the current line (a solid's name).
    fn skip_line(&mut self) {
        while let Some(&c) = self.bytes.get(self.pos) {
            if c == b'\n' {
                break;
            }
            self.pos += 1;
        }
    }

    /// The line of the next token, or of the end of the file.
    fn line_here(&mut self) -> usize {
        self.skip_whitespace();
        self.line
    }

    fn error(&mut self, expected: &str, found: Option<(&[u8], usize)>) -> StlError {
        let (found, line) = match found {
            Some((tok, line)) => (quote(tok), line),
            None => ("end of file".to_owned(), self.line_here()),
        };
        StlError::Parse {
            line,
            expected: expected.to_owned(),
            found,
        }
    }

    /// Consumes `keyword` (case-insensitive) or fails.
    fn expect(&mut self, keyword: &str) -> Result<(), StlError> {
        match self.next_token() {
            Some((tok, _)) if tok.eq_ignore_ascii_case(keyword.as_bytes()) => Ok(()),
            other => Err(self.error(&format!("'{keyword}'"), other)),
        }
    }

    /// Consumes a number. NaN and infinities parse here and are rejected by
    /// the caller, which knows the triangle index.
    fn number(&mut self, what: &str) -> Result<f64, StlError> {
        let tok = self.next_token();
        match tok {
            Some((t, _)) => match std::str::from_utf8(t).ok().and_then(|s| s.parse().ok()) {
                Some(x) => Ok(x),
                None => Err(self.error(what, tok)),
            },
            None => Err(self.error(what, None)),
        }
    }

    fn peek_is(&mut self, keyword: &str) -> bool {
        self.peek()
            .is_some_and(|(t, _)| t.eq_ignore_ascii_case(keyword.as_bytes()))
    }
}

/// A token quoted for an error message, shortened and made printable.
fn quote(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(tok);
    let mut q: String = s.chars().take(MAX_QUOTED_TOKEN).collect();
    if s.chars().count() > MAX_QUOTED_TOKEN {
        q.push('…');
    }
    format!("'{}'", q.escape_debug())
}

/// Parses one or more `solid … endsolid` blocks.
fn parse_ascii(bytes: &[u8]) -> Result<Vec<[Vec3; 3]>, StlError> {
    let mut tk = Tokens::new(bytes);
    let mut tris = Vec::new();
    loop {
        tk.expect("solid")?;
        // The rest of the line is the solid's name. Some writers put the
        // whole file on one line, so stop early at a `facet normal`.
        let solid_line = tk.line_here();
        while let Some((tok, line)) = tk.peek() {
            if line != solid_line
                || tok.eq_ignore_ascii_case(b"endsolid")
                || tok.eq_ignore_ascii_case(b"facet")
            {
                break;
            }
            tk.next_token();
        }
        loop {
            match tk.next_token() {
                Some((tok, _)) if tok.eq_ignore_ascii_case(b"endsolid") => {
                    tk.skip_line();
                    break;
                }
                Some((tok, _)) if tok.eq_ignore_ascii_case(b"facet") => {
                    tk.expect("normal")?;
                    for _ in 0..3 {
                        tk.number("a facet normal component")?;
                    }
                    tk.expect("outer")?;
                    tk.expect("loop")?;
                    let mut tri = [Vec3::zeros(); 3];
                    for corner in &mut tri {
                        tk.expect("vertex")?;
                        for x in corner.iter_mut() {
                            *x = tk.number("a vertex coordinate")?;
                        }
                    }
                    tk.expect("endloop")?;
                    tk.expect("endfacet")?;
                    if !tri.iter().all(|p| p.iter().all(|x| x.is_finite())) {
                        return Err(StlError::NonFinite {
                            triangle: tris.len(),
                        });
                    }
                    tris.push(tri);
                }
                other => return Err(tk.error("'facet' or 'endsolid'", other)),
            }
        }
        // Several solids may follow each other; anything else is an error.
        if tk.peek().is_none() {
            break;
        }
        if !tk.peek_is("solid") {
            let other = tk.next_token();
            return Err(tk.error("'solid' or end of file", other));
        }
    }
    if tris.is_empty() {
        return Err(StlError::NoTriangles);
    }
    Ok(tris)
}

/// Replaces every character outside `[A-Za-z0-9_.-]` by `_` (LIGGGHTS reads
/// the solid name as one whitespace-free token); an empty name becomes
/// `mesh`.
fn sanitise_name(name: &str) -> String {
    if name.is_empty() {
        return "mesh".to_owned();
    }
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Writes `triangles` as an ASCII STL solid called `name` (sanitised to
/// `[A-Za-z0-9_.-]`, other characters becoming `_`).
///
/// Coordinates are written with 17 significant digits (`{:.16e}`), enough
/// for every `f64` to read back bit-identical. Facet normals are computed from
/// the vertex order (right-hand rule); a degenerate triangle gets a zero
/// normal.
///
/// # Errors
/// Errors of `w`, or [`std::io::ErrorKind::InvalidInput`] if a coordinate is
/// not finite (checked before anything is written, since such a file could not
/// be read back).
pub fn write_stl_ascii<W: Write>(
    w: &mut W,
    name: &str,
    triangles: &[[Vec3; 3]],
) -> std::io::Result<()> {
    if let Some(t) = triangles
        .iter()
        .position(|tri| !tri.iter().all(|p| p.iter().all(|x| x.is_finite())))
    {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("triangle {t} has a non-finite vertex coordinate"),
        ));
    }
    let name = sanitise_name(name);
    writeln!(w, "solid {name}")?;
    for [a, b, c] in triangles {
        let n = (b - a).cross(&(c - a));
        let len = n.norm();
        let n = if len > 0.0 { n / len } else { Vec3::zeros() };
        writeln!(w, "  facet normal {:.16e} {:.16e} {:.16e}", n.x, n.y, n.z)?;
        writeln!(w, "    outer loop")?;
        for p in [a, b, c] {
            writeln!(w, "      vertex {:.16e} {:.16e} {:.16e}", p.x, p.y, p.z)?;
        }
        writeln!(w, "    endloop")?;
        writeln!(w, "  endfacet")?;
    }
    writeln!(w, "endsolid {name}")?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    fn sample() -> Vec<[Vec3; 3]> {
        vec![
            [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)],
            [
                v(0.1, -2.5e-7, 3.0),
                v(1.0 / 3.0, 2.0f64.sqrt(), -1e10),
                v(-0.0, 123456.789, 1e-300),
            ],
        ]
    }

    /// A binary STL with the given 80-byte header prefix and f32 triangles.
    fn binary(header: &[u8], tris: &[[[f32; 3]; 3]], declared: u32) -> Vec<u8> {
        let mut b = vec![b' '; 80];
        b[..header.len()].copy_from_slice(header);
        b.extend_from_slice(&declared.to_le_bytes());
        for tri in tris {
            b.extend_from_slice(&[0u8; 12]);
            for p in tri {
                for x in p {
                    b.extend_from_slice(&x.to_le_bytes());
                }
            }
            b.extend_from_slice(&[0u8; 2]);
        }
        b
    }

    const TRIS: [[[f32; 3]; 3]; 2] = [
        [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        [[1.5, -2.0, 3.25], [4.0, 5.0, 6.0], [-7.0, 8.5, 0.125]],
    ];

    fn check_tris(got: &[[Vec3; 3]]) {
        assert_eq!(got.len(), TRIS.len());
        for (g, e) in got.iter().zip(TRIS.iter()) {
            for (gp, ep) in g.iter().zip(e.iter()) {
                for (gx, ex) in gp.iter().zip(ep.iter()) {
                    assert_eq!(*gx, f64::from(*ex));
                }
            }
        }
    }

    #[test]
    fn ascii_round_trip_is_exact() {
        let tris = sample();
        let mut buf = Vec::new();
        write_stl_ascii(&mut buf, "my wall (v2)/ü", &tris).expect("write to Vec");
        let text = String::from_utf8(buf.clone()).expect("ASCII output");
        assert!(text.starts_with("solid my_wall__v2___\n"), "{text}");
        assert!(text.trim_end().ends_with("endsolid my_wall__v2___"));
        // Normal of the first triangle, from the vertex order.
        assert!(text.contains(
            "facet normal 0.0000000000000000e0 0.0000000000000000e0 1.0000000000000000e0"
        ));
        let back = read_stl_bytes(&buf).expect("read back");
        assert_eq!(back.len(), tris.len());
        for (a, b) in back.iter().zip(tris.iter()) {
            for (p, q) in a.iter().zip(b.iter()) {
                for (x, y) in p.iter().zip(q.iter()) {
                    assert_eq!(x.to_bits(), y.to_bits());
                }
            }
        }
    }

    #[test]
    fn ascii_variants_parse() {
        // Upper case, CRLF, blank lines, one-line file, several solids.
        let text = "\r\n  SOLID part\r\nFACET NORMAL 0 0 1\r\nOUTER LOOP\r\n\
                    VERTEX 0 0 0\r\nVERTEX 1 0 0\r\nVERTEX 0 1 0\r\nENDLOOP\r\nENDFACET\r\n\
                    ENDSOLID part\r\n\
                    solid b facet normal 0 0 0 outer loop vertex 1e0 2E+0 -3.5e-1 \
                    vertex 1 1 1 vertex 2 2 3 endloop endfacet endsolid";
        let tris = read_stl_bytes(text.as_bytes()).expect("valid ASCII");
        assert_eq!(tris.len(), 2);
        assert_eq!(tris[1][0], v(1.0, 2.0, -0.35));
    }

    #[test]
    fn binary_reads() {
        let b = binary(b"demx test", &TRIS, 2);
        assert_eq!(b.len(), 84 + 100);
        check_tris(&read_stl_bytes(&b).expect("valid binary"));
    }

    #[test]
    fn solid_prefixed_binary_reads_as_binary() {
        // A header starting with "solid" and even mentioning "facet", but of
        // exactly the declared binary size.
        let b = binary(b"solid exported facet endsolid", &TRIS, 2);
        check_tris(&read_stl_bytes(&b).expect("valid binary"));
    }

    #[test]
    fn read_stl_from_file() {
        let dir = std::env::temp_dir().join(format!("demx_stl_test_{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("t.stl");
        std::fs::write(&path, binary(b"x", &TRIS, 2)).expect("write file");
        check_tris(&read_stl(&path).expect("read file"));
        let missing = read_stl(&dir.join("missing.stl"));
        assert!(matches!(missing, Err(StlError::Io(_))));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn truncated_binary_is_rejected() {
        let mut b = binary(b"solid x", &TRIS, 2);
        b.truncate(84 + 50 + 20);
        let err = read_stl_bytes(&b).expect_err("truncated");
        assert!(
            matches!(
                err,
                StlError::Truncated {
                    declared: 2,
                    needed: 184,
                    actual: 154
                }
            ),
            "{err:?}"
        );
        assert_eq!(
            err.to_string(),
            "binary STL header declares 2 triangles, which needs 184 bytes, \
             but the file has only 154 bytes"
        );
    }

    #[test]
    fn truncated_solid_binary_mentioning_facet_is_still_binary() {
        let mut b = binary(b"solid with facet and endsolid words", &TRIS, 2);
        b.truncate(150);
        let err = read_stl_bytes(&b).expect_err("truncated");
        assert!(matches!(err, StlError::Truncated { .. }), "{err:?}");
    }

    #[test]
    fn count_size_mismatch_is_rejected() {
        let mut b = binary(b"", &TRIS, 2);
        b.extend_from_slice(&[0u8; 7]);
        let err = read_stl_bytes(&b).expect_err("padded");
        assert!(matches!(
            err,
            StlError::SizeMismatch {
                declared: 2,
                expected: 184,
                actual: 191
            }
        ));
        assert_eq!(
            err.to_string(),
            "binary STL header declares 2 triangles (84 + 50·2 = 184 bytes) \
             but the file has 191 bytes"
        );
    }

    #[test]
    fn non_finite_coordinates_are_rejected() {
        let mut tris = TRIS;
        tris[1][2][1] = f32::NAN;
        let err = read_stl_bytes(&binary(b"", &tris, 2)).expect_err("NaN");
        assert!(
            matches!(err, StlError::NonFinite { triangle: 1 }),
            "{err:?}"
        );
        assert!(err.to_string().contains("triangle 1"));

        let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n\
                    vertex 1 0 0\nvertex 0 inf 0\nendloop\nendfacet\nendsolid s\n";
        let err = read_stl_bytes(text.as_bytes()).expect_err("inf");
        assert!(
            matches!(err, StlError::NonFinite { triangle: 0 }),
            "{err:?}"
        );

        let mut bad = sample();
        bad[0][1].y = f64::NAN;
        let mut buf = Vec::new();
        let err = write_stl_ascii(&mut buf, "x", &bad).expect_err("NaN on write");
        assert_eq!(err.kind(), std::io::ErrorKind::InvalidInput);
        assert!(buf.is_empty());
    }

    #[test]
    fn garbage_and_empty_inputs_are_rejected() {
        assert!(matches!(read_stl_bytes(b""), Err(StlError::Empty)));
        assert!(matches!(
            read_stl_bytes(b"hello"),
            Err(StlError::TooShort { len: 5 })
        ));
        // 200 bytes of noise: read as binary, the count cannot match.
        let noise: Vec<u8> = (0..200u32).map(|i| (i * 37 % 251) as u8).collect();
        let err = read_stl_bytes(&noise).expect_err("noise");
        assert!(
            matches!(
                err,
                StlError::Truncated { .. } | StlError::SizeMismatch { .. }
            ),
            "{err:?}"
        );
        // A "solid" file that has no STL keywords at all is treated as binary.
        let err = read_stl_bytes(b"solid but then nothing useful").expect_err("short");
        assert!(matches!(err, StlError::TooShort { .. }), "{err:?}");
        // Valid empty containers.
        assert!(matches!(
            read_stl_bytes(b"solid empty\nendsolid empty\n"),
            Err(StlError::NoTriangles)
        ));
        assert!(matches!(
            read_stl_bytes(&binary(b"", &[], 0)),
            Err(StlError::NoTriangles)
        ));
    }

    #[test]
    fn ascii_errors_name_the_line() {
        let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n\
                    vertex 1 zero 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n";
        let err = read_stl_bytes(text.as_bytes()).expect_err("bad number");
        assert_eq!(
            err.to_string(),
            "ASCII STL parse error at line 5: expected a vertex coordinate, found 'zero'"
        );
        let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n";
        let err = read_stl_bytes(text.as_bytes()).expect_err("truncated ASCII");
        assert!(
            matches!(&err, StlError::Parse { line: 5, found, .. } if found == "end of file"),
            "{err:?}"
        );
        let text = "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n\
                    vertex 0 1 0\nendloop\nendfacet\nfoo\nendsolid s\n";
        let err = read_stl_bytes(text.as_bytes()).expect_err("unknown keyword");
        assert_eq!(
            err.to_string(),
            "ASCII STL parse error at line 9: expected 'facet' or 'endsolid', found 'foo'"
        );
    }
}
