//! Packing files: the particles a case can start from (`kind = "file"`), written by `demx pack`
//! and by settling. CSV with the header `id,radius,x,y,z,vx,vy,vz,wx,wy,wz` (SI units), values
//! written with Rust's shortest round-trip representation, so a packing read back is bitwise the
//! one written and every engine gets identical particles.

use std::path::Path;

use super::atomic::write_atomic;
use crate::particles::InitialSphere;

/// The packing file's columns.
pub const COLUMNS: [&str; 11] = [
    "id", "radius", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz",
];

/// Writes a packing (atomically).
pub fn write_packing(path: &Path, spheres: &[InitialSphere]) -> std::io::Result<()> {
    write_atomic(path, |w| {
        use std::io::Write;
        writeln!(w, "{}", COLUMNS.join(","))?;
        for s in spheres {
            writeln!(
                w,
                "{},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
                s.id,
                s.radius,
                s.position[0],
                s.position[1],
                s.position[2],
                s.velocity[0],
                s.velocity[1],
                s.velocity[2],
                s.spin[0],
                s.spin[1],
                s.spin[2]
            )?;
        }
        Ok(())
    })
}

/// Reads a packing; the material index is left 0 for the caller to set. Errors name the line.
pub fn read_packing(path: &Path) -> Result<Vec<InitialSphere>, String> {
    // Streamed: a packing's text is about twice the size of the spheres it describes, and read
    // whole it would all be held at once beside them (docs/performance.md, "Native's memory").
    let file = crate::io::limited::open(path, crate::io::limited::DATA_LIMIT)
        .map_err(|e| format!("cannot read: {e}"))?;
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(std::io::BufReader::new(file));
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| format!("bad header: {e}"))?
        .iter()
        .map(str::to_string)
        .collect();
    if header != COLUMNS {
        return Err(format!(
            "header must be {:?}, got {:?}",
            COLUMNS.join(","),
            header.join(",")
        ));
    }
    let mut out = Vec::new();
    for (k, rec) in rd.records().enumerate() {
        let line = k + 2;
        let rec = rec.map_err(|e| format!("line {line}: {e}"))?;
        if rec.len() != COLUMNS.len() {
            return Err(format!(
                "line {line}: expected {} values, got {}",
                COLUMNS.len(),
                rec.len()
            ));
        }
        let id: u64 = rec[0]
            .parse()
            .map_err(|_| format!("line {line}: id {:?} is not a positive integer", &rec[0]))?;
        let mut v = [0.0f64; 10];
        for j in 0..10 {
            let x: f64 = rec[j + 1].parse().map_err(|_| {
                format!(
                    "line {line}: {} = {:?} is not a number",
                    COLUMNS[j + 1],
                    &rec[j + 1]
                )
            })?;
            if !x.is_finite() {
                return Err(format!(
                    "line {line}: {} must be finite, got {x}",
                    COLUMNS[j + 1]
                ));
            }
            v[j] = x;
        }
        out.push(InitialSphere {
            id,
            material: 0,
            radius: v[0],
            position: [v[1], v[2], v[3]],
            velocity: [v[4], v[5], v[6]],
            spin: [v[7], v[8], v[9]],
        });
    }
    // The spheres are kept as long as the case is: without the growth's slack (up to half the
    // list's capacity).
    out.shrink_to_fit();
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_is_bitwise() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("pack.csv");
        let s = vec![InitialSphere {
            id: 7,
            material: 0,
            radius: 0.1 + 0.2,
            position: [1e-300, -0.0, std::f64::consts::PI],
            velocity: [1.0 / 3.0, 2.0, -5e-7],
            spin: [0.0, 1e10, -1.0],
        }];
        write_packing(&p, &s).unwrap();
        assert_eq!(read_packing(&p).unwrap(), s);
    }
}
