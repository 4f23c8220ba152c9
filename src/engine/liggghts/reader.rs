//! Reading LIGGGHTS' dumps back into the common [`Trajectory`]; LAMMPS writes the same files
//! (src/engine/lammps/deck.rs), and [`read_as`] reads them under its name.
//!
//! `dump custom` text: blocks of `ITEM: TIMESTEP` (the step), `ITEM: NUMBER OF ATOMS`,
//! `ITEM: BOX BOUNDS` (three lines) and `ITEM: ATOMS col…` followed by one row per atom. A row's
//! time is step × dt: the dump is written at the end of that step, after the second half-kick of
//! `fix nve/sphere`, the same point in the step where the native engine records.

use std::collections::HashMap;
use std::io::BufRead;
use std::path::Path;

use super::deck::{Layout, LAST_DUMP, LOADS, PARTICLE_DUMP, PROBE_DUMP};
use crate::case::Case;
use crate::error::{Error, Result};
use crate::io::frame::Frame;
use crate::physics::conversions::{sphere_inertia, sphere_mass};
use crate::trajectory::{Probe, ProbeSample, SeriesRow, Trajectory, WallSample};

/// One dump frame: the step, the column names and the rows.
pub struct DumpFrame {
    /// Time-step index.
    pub step: u64,
    /// Column names of `ITEM: ATOMS`.
    pub columns: Vec<String>,
    /// One row per atom.
    pub rows: Vec<Vec<f64>>,
}

impl DumpFrame {
    /// The index of a column.
    pub fn col(&self, name: &str) -> std::result::Result<usize, String> {
        self.columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| format!("no column {name}"))
    }

    /// The index of the first of three adjacent columns `Ax Ay Az` (`first` = `Ax`).
    pub fn col3(&self, first: &str) -> std::result::Result<usize, String> {
        let at = self.col(first)?;
        let base = first.strip_suffix('x').unwrap_or(first);
        let want = [format!("{base}y"), format!("{base}z")];
        if self.columns.get(at + 1..at + 3) == Some(&want[..]) {
            Ok(at)
        } else {
            Err(format!(
                "columns {first} {} {} are not side by side in {:?}",
                want[0],
                want[1],
                self.columns.join(" ")
            ))
        }
    }
}

/// The last step a dump written every `every` steps holds after a run of `steps` steps: LIGGGHTS
/// writes a dump on the steps that are multiples of its period, from 0 (LAMMPS `dump`).
pub fn last_dump_step(steps: u64, every: u64) -> u64 {
    steps - steps % every.max(1)
}

/// An error unless a dump's frames reach `expected` (a run cut short, or a file cut at a frame's
/// end, reads as well-formed frames that stop early).
fn check_reaches(path: &Path, last: Option<u64>, expected: u64) -> Result<()> {
    match last {
        Some(s) if s >= expected => Ok(()),
        Some(s) => Err(Error::Run(format!(
            "{}: ends at step {s}, before the run's last dump at step {expected}: the file is \
             truncated or the engine stopped early",
            path.display()
        ))),
        None => Err(Error::Run(format!(
            "{}: holds no frame (the run's last dump is at step {expected})",
            path.display()
        ))),
    }
}

/// Calls `f` on every frame of a dump file, in order.
pub fn for_each_frame(
    path: &Path,
    mut f: impl FnMut(DumpFrame) -> std::result::Result<(), String>,
) -> Result<()> {
    let bad = |line: usize, m: String| Error::Run(format!("{}: line {line}: {m}", path.display()));
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut lines = std::io::BufReader::new(file).lines().enumerate();
    let mut next = |what: &str| -> Result<(usize, String)> {
        match lines.next() {
            Some((k, Ok(l))) => Ok((k + 1, l)),
            Some((k, Err(e))) => Err(bad(k + 1, e.to_string())),
            None => Err(Error::Run(format!(
                "{}: ends before {what}",
                path.display()
            ))),
        }
    };
    loop {
        let (k, head) = match next("") {
            Ok(x) => x,
            Err(_) => return Ok(()), // end of file between frames
        };
        if head.trim() != "ITEM: TIMESTEP" {
            return Err(bad(k, format!("expected ITEM: TIMESTEP, got {head:?}")));
        }
        let (k, s) = next("the step")?;
        let step: u64 = s
            .trim()
            .parse()
            .map_err(|_| bad(k, format!("bad step {s:?}")))?;
        next("NUMBER OF ATOMS")?;
        let (k, s) = next("the number of atoms")?;
        let n: usize = s
            .trim()
            .parse()
            .map_err(|_| bad(k, format!("bad count {s:?}")))?;
        for _ in 0..4 {
            next("BOX BOUNDS")?;
        }
        let (k, s) = next("ITEM: ATOMS")?;
        let columns: Vec<String> = s
            .strip_prefix("ITEM: ATOMS")
            .ok_or_else(|| bad(k, format!("expected ITEM: ATOMS, got {s:?}")))?
            .split_whitespace()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::with_capacity(n);
        for _ in 0..n {
            let (k, s) = next("an atom row")?;
            let row: std::result::Result<Vec<f64>, _> =
                s.split_whitespace().map(str::parse::<f64>).collect();
            let row = row.map_err(|e| bad(k, format!("{e} in {s:?}")))?;
            if row.len() != columns.len() {
                return Err(bad(
                    k,
                    format!("{} values for {} columns", row.len(), columns.len()),
                ));
            }
            // `nan` and `inf` parse: a diverged run must not reach the metrics as numbers.
            if let Some(j) = row.iter().position(|x| !x.is_finite()) {
                return Err(bad(k, format!("{} = {} is not finite", columns[j], row[j])));
            }
            rows.push(row);
        }
        f(DumpFrame {
            step,
            columns,
            rows,
        })
        .map_err(|m| Error::Run(format!("{} (step {step}): {m}", path.display())))?;
    }
}

fn v3(row: &[f64], at: usize) -> [f64; 3] {
    [row[at], row[at + 1], row[at + 2]]
}

/// Wall samples per wall, and the series rows (contacts and energies) by step.
type WallLoadsAndSeries = (Vec<Vec<WallSample>>, Vec<SeriesRow>);

/// The rows of [`LOADS`]: per wall its samples (force on the wall; torque moved from
/// LIGGGHTS' reference point r to the layout's point d: τ_d = τ_r + (r − d) × F), and the series
/// rows (particle–particle contacts, translational, rotational and potential energy).
pub fn read_loads(layout: &Layout, dt: f64, path: &Path) -> Result<WallLoadsAndSeries> {
    let nw = layout.torque_points.len();
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut walls = vec![Vec::new(); nw];
    let mut series = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |m: String| Error::Run(format!("{}: line {}: {m}", path.display(), k + 1));
        let vals: std::result::Result<Vec<f64>, _> =
            line.split_whitespace().map(str::parse::<f64>).collect();
        let vals = vals.map_err(|e| bad(format!("{e} in {line:?}")))?;
        if let Some(j) = vals.iter().position(|x| !x.is_finite()) {
            return Err(bad(format!("value {} = {} is not finite", j + 1, vals[j])));
        }
        if vals.len() != 5 + 9 * nw {
            return Err(bad(format!(
                "{} values, expected {} for {nw} walls",
                vals.len(),
                5 + 9 * nw
            )));
        }
        let step = vals[0] as u64;
        if step == 0 {
            // LAMMPS' `fix print` writes a row at the run's setup, LIGGGHTS' does not: step 0's
            // series row comes from the first particle frame, and walls have no sample there.
            continue;
        }
        for (w, samples) in walls.iter_mut().enumerate() {
            let v = &vals[1 + 9 * w..10 + 9 * w];
            let f = crate::geometry::Vec3::new(v[0], v[1], v[2]);
            let tau = crate::geometry::Vec3::new(v[3], v[4], v[5]);
            let r = crate::geometry::Vec3::new(v[6], v[7], v[8]);
            let t = tau + (r - layout.torque_points[w]).cross(&f);
            samples.push(WallSample {
                time: step as f64 * dt,
                force: [f.x, f.y, f.z],
                torque: [t.x, t.y, t.z],
            });
        }
        let e = &vals[1 + 9 * nw..];
        series.push(SeriesRow {
            time: step as f64 * dt,
            particle_contacts: e[0].round() as u64,
            kinetic: e[1],
            rotational: e[2],
            potential: e[3],
            ..SeriesRow::default()
        });
    }
    Ok((walls, series))
}

/// The energies of a frame (the series row of step 0, which `fix print` does not write).
fn frame_row(case: &Case, f: &Frame) -> SeriesRow {
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let mut row = SeriesRow {
        time: f.time,
        ..SeriesRow::default()
    };
    for i in 0..f.id.len() {
        let (r, v, w, p) = (f.radius[i], f.velocity[i], f.spin[i], f.position[i]);
        let m = sphere_mass(case.materials[f.material[i] as usize].density, r);
        row.kinetic += 0.5 * m * dot(v, v);
        row.rotational += 0.5 * sphere_inertia(m, r) * dot(w, w);
        row.potential -= m * dot(case.gravity, p);
    }
    row
}

/// The frames of a particle dump.
fn read_frames(case: &Case, layout: &Layout, path: &Path) -> Result<Vec<Frame>> {
    let mut frames = Vec::new();
    for_each_frame(path, |f| {
        let (id, ty, rad, x, v, w) = (
            f.col("id")?,
            f.col("type")?,
            f.col("radius")?,
            f.col3("x")?,
            f.col3("vx")?,
            f.col3("omegax")?,
        );
        let mut frame = Frame {
            step: f.step,
            time: f.step as f64 * case.dt,
            ..Frame::default()
        };
        for r in &f.rows {
            let pid = r[id] as u64;
            let t = r[ty] as usize;
            let material = *layout
                .type_material
                .get(t.wrapping_sub(1))
                .ok_or_else(|| format!("particle {pid} has unknown type {t}"))?;
            frame.id.push(pid);
            frame.material.push(material);
            frame.radius.push(r[rad]);
            frame.position.push(v3(r, x));
            frame.velocity.push(v3(r, v));
            frame.spin.push(v3(r, w));
        }
        frames.push(frame);
        Ok(())
    })?;
    Ok(frames)
}

/// Reads the dumps in `dir` of a LIGGGHTS run of `case`.
pub fn read(case: &Case, layout: &Layout, dir: &Path) -> Result<Trajectory> {
    read_as(case, layout, dir, "liggghts")
}

/// Reads the dumps in `dir` of a run of `case` in `engine` (`liggghts`, `lammps`).
pub fn read_as(case: &Case, layout: &Layout, dir: &Path, engine: &str) -> Result<Trajectory> {
    let dt = case.dt;
    let probes = read_probes(case, layout, dir)?;
    let (wall_samples, mut series) = read_loads(layout, dt, &dir.join(LOADS))?;
    // `fix print` writes at the end of steps every, 2·every, …: none in a run shorter than that.
    let last_load = last_dump_step(case.steps, layout.series_every);
    if last_load > 0 {
        check_reaches(
            &dir.join(LOADS),
            series.last().map(|r| (r.time / dt).round() as u64),
            last_load,
        )?;
    }
    let frames = read_particle_frames(case, layout, dir)?;
    let first = frames
        .first()
        .ok_or_else(|| Error::Run(format!("{}: no frame", dir.join(PARTICLE_DUMP).display())))?;
    series.insert(0, frame_row(case, first));
    Ok(Trajectory {
        engine: engine.into(),
        dt,
        probes,
        series,
        walls: case
            .walls
            .iter()
            .map(|w| w.name.clone())
            .zip(wall_samples)
            .collect(),
        frames,
    })
}

/// The probes' samples from the probe dump, in the layout's probe order (mass and radius from
/// the case's spheres).
fn read_probes(case: &Case, layout: &Layout, dir: &Path) -> Result<Vec<Probe>> {
    let dt = case.dt;
    let spheres: HashMap<u64, &crate::case::InitialSphere> =
        case.spheres.iter().map(|s| (s.id, s)).collect();
    let mass_of = |id: u64| {
        spheres
            .get(&id)
            .map(|s| sphere_mass(case.materials[s.material as usize].density, s.radius))
    };
    let mut probes: Vec<Probe> = layout
        .probe_ids
        .iter()
        .map(|&id| Probe {
            id,
            radius: spheres.get(&id).map_or(0.0, |s| s.radius),
            mass: mass_of(id).unwrap_or(0.0),
            samples: Vec::new(),
        })
        .collect();
    if !probes.is_empty() {
        let slot: HashMap<u64, usize> = layout
            .probe_ids
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k))
            .collect();
        let path = dir.join(PROBE_DUMP);
        let mut last = None;
        for_each_frame(&path, |f| {
            last = Some(f.step);
            let (id, x, v, w, fc) = (
                f.col("id")?,
                f.col3("x")?,
                f.col3("vx")?,
                f.col3("omegax")?,
                f.col3("fx")?,
            );
            for r in &f.rows {
                if let Some(&k) = slot.get(&(r[id] as u64)) {
                    probes[k].samples.push(ProbeSample {
                        time: f.step as f64 * dt,
                        position: v3(r, x),
                        velocity: v3(r, v),
                        spin: v3(r, w),
                        force: v3(r, fc),
                    });
                }
            }
            Ok(())
        })?;
        check_reaches(&path, last, last_dump_step(case.steps, layout.series_every))?;
    }
    Ok(probes)
}

/// The particle frames: the particle dump's, then the last step's from its own dump where the
/// layout writes one.
fn read_particle_frames(case: &Case, layout: &Layout, dir: &Path) -> Result<Vec<Frame>> {
    let path = dir.join(PARTICLE_DUMP);
    let mut frames = read_frames(case, layout, &path)?;
    check_reaches(
        &path,
        frames.last().map(|f| f.step),
        last_dump_step(case.steps, layout.particle_every),
    )?;
    if layout.last_dump {
        let path = dir.join(LAST_DUMP);
        let last = read_frames(case, layout, &path)?
            .into_iter()
            .find(|f| f.step == case.steps);
        frames.push(last.ok_or_else(|| {
            Error::Run(format!(
                "{}: no frame of the last step {}: the file is truncated or the engine stopped early",
                path.display(),
                case.steps
            ))
        })?);
    }
    Ok(frames)
}
