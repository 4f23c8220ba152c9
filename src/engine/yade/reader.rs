//! Reading the script's CSV files back into the common [`Trajectory`].
//!
//! Every file has a header line and rows that start with the step (`O.iter` when the recorder
//! ran, so the time is step × Δt); numbers are Python `repr` (the shortest text that reads back
//! as the same double). Velocities are already the full-step ones (see the script's header).

use std::collections::HashMap;
use std::path::Path;

use super::script::{Layout, CONTACTS, PARTICLES, PROBES, WALLS};
use crate::case::Case;
use crate::error::{Error, Result};
use crate::io::frame::Frame;
use crate::physics::conversions::sphere_mass;
use crate::trajectory::{Probe, ProbeSample, SeriesRow, Trajectory, WallSample};

/// The rows of one CSV file (header checked, each row parsed as numbers).
fn rows(path: &Path, header: &str) -> Result<Vec<Vec<f64>>> {
    let bad = |line: u64, m: String| Error::Run(format!("{}: line {line}: {m}", path.display()));
    // Rows of any length are read, so that a short or long one is named with its line.
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| Error::Run(format!("{}: {e}", path.display())))?;
    let names: Vec<&str> = header.split(',').collect();
    let mut out = Vec::new();
    let mut header_seen = false;
    for (k, record) in reader.records().enumerate() {
        let record = record.map_err(|e| Error::Run(format!("{}: {e}", path.display())))?;
        let line = record.position().map_or(k as u64 + 1, |p| p.line());
        if k == 0 {
            if !record.iter().eq(names.iter().copied()) {
                let got = record.iter().collect::<Vec<_>>().join(",");
                return Err(bad(
                    line,
                    format!("expected header {header:?}, got {got:?}"),
                ));
            }
            header_seen = true;
            continue;
        }
        let r: std::result::Result<Vec<f64>, _> = record.iter().map(str::parse).collect();
        let r = r.map_err(|e| {
            bad(
                line,
                format!("{e} in {:?}", record.iter().collect::<Vec<_>>().join(",")),
            )
        })?;
        if r.len() != names.len() {
            return Err(bad(
                line,
                format!("{} values for {} columns", r.len(), names.len()),
            ));
        }
        // `nan` and `inf` parse: a diverged run must not reach the metrics as numbers.
        if let Some(j) = r.iter().position(|x| !x.is_finite()) {
            return Err(bad(line, format!("{} = {} is not finite", names[j], r[j])));
        }
        out.push(r);
    }
    if !header_seen {
        return Err(bad(
            1,
            format!("expected header {header:?}, got an empty file"),
        ));
    }
    Ok(out)
}

/// An error unless a file's rows reach the run's last step, which the script always records (a
/// file cut at a line's end reads as well-formed rows that stop early).
fn check_reaches(path: &Path, last: Option<f64>, steps: u64) -> Result<()> {
    match last {
        Some(s) if s >= steps as f64 => Ok(()),
        Some(s) => Err(Error::Run(format!(
            "{}: ends at step {s}, before the run's last step {steps}: the file is truncated or \
             YADE stopped early",
            path.display()
        ))),
        None => Err(Error::Run(format!(
            "{}: holds no row (the run records up to step {steps})",
            path.display()
        ))),
    }
}

fn v3(r: &[f64], at: usize) -> [f64; 3] {
    [r[at], r[at + 1], r[at + 2]]
}

/// Spheres that YADE gave more than one contact with one surface of a wall (the script's
/// `doubled` column of walls.csv: contacts with one wall whose normals agree within 30°).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct DoubledContacts {
    /// The wall's name.
    pub wall: String,
    /// The most such spheres in one recorded frame.
    pub max: u64,
    /// Their mean over the recorded frames.
    pub mean: f64,
    /// Frames with at least one.
    pub frames: usize,
    /// Frames recorded.
    pub of_frames: usize,
}

impl DoubledContacts {
    /// Why a run with these doubled contacts is not comparable (`None` where there are none).
    pub fn reason(&self) -> Option<String> {
        (self.max > 0).then(|| {
            format!(
                "YADE gave spheres two or more contacts with one surface of wall {} (facets meeting at an edge or a vertex): up to {} spheres at once, {:.2} on average, in {} of {} frames; native and LIGGGHTS count one",
                self.wall, self.max, self.mean, self.frames, self.of_frames
            )
        })
    }
}

/// Reads the CSV files in `dir` of a run of `case`.
pub fn read(case: &Case, layout: &Layout, dir: &Path) -> Result<Trajectory> {
    read_all(case, layout, dir).map(|(t, _)| t)
}

/// Reads the CSV files in `dir` of a run of `case`: the trajectory, and per wall the spheres
/// YADE gave doubled contacts.
pub fn read_all(
    case: &Case,
    layout: &Layout,
    dir: &Path,
) -> Result<(Trajectory, Vec<DoubledContacts>)> {
    let dt = case.dt;
    let probes = read_probes(case, layout, dir)?;
    let frames = read_frames(case, dir)?;
    let series = read_series(case, dir)?;
    let WallRows { walls, doubled } = read_walls(case, dir)?;
    let traj = Trajectory {
        engine: "yade".into(),
        dt,
        probes,
        series,
        walls,
        frames,
    };
    Ok((traj, doubled))
}

/// The probes' samples from probes.csv, in the layout's probe order (mass and radius from the
/// case's spheres).
fn read_probes(case: &Case, layout: &Layout, dir: &Path) -> Result<Vec<Probe>> {
    let dt = case.dt;
    let spheres: HashMap<u64, &crate::case::InitialSphere> =
        case.spheres.iter().map(|s| (s.id, s)).collect();
    let mut probes: Vec<Probe> = layout
        .probe_ids
        .iter()
        .map(|&id| Probe {
            id,
            radius: spheres.get(&id).map_or(0.0, |s| s.radius),
            mass: spheres.get(&id).map_or(0.0, |s| {
                sphere_mass(case.materials[s.material as usize].density, s.radius)
            }),
            samples: Vec::new(),
        })
        .collect();
    let slot: HashMap<u64, usize> = layout
        .probe_ids
        .iter()
        .enumerate()
        .map(|(k, &id)| (id, k))
        .collect();
    let path = dir.join(PROBES);
    let probe_rows = rows(&path, "step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz")?;
    if !layout.probe_ids.is_empty() {
        check_reaches(&path, probe_rows.last().map(|r| r[0]), case.steps)?;
    }
    for r in probe_rows {
        if let Some(&k) = slot.get(&(r[1] as u64)) {
            probes[k].samples.push(ProbeSample {
                time: r[0] * dt,
                position: v3(&r, 2),
                velocity: v3(&r, 5),
                spin: v3(&r, 8),
                force: v3(&r, 11),
            });
        }
    }
    Ok(probes)
}

/// The particle snapshots of particles.csv, one frame per recorded step.
fn read_frames(case: &Case, dir: &Path) -> Result<Vec<Frame>> {
    let dt = case.dt;
    // Frames from the particle rows (written at the snapshot steps), grouped by step in order.
    let mut frames: Vec<Frame> = Vec::new();
    let path = dir.join(PARTICLES);
    let particle_rows = rows(&path, "step,id,material,radius,x,y,z,vx,vy,vz,wx,wy,wz")?;
    check_reaches(&path, particle_rows.last().map(|r| r[0]), case.steps)?;
    for r in particle_rows {
        let step = r[0] as u64;
        if frames.last().is_none_or(|f| f.step != step) {
            frames.push(Frame {
                step,
                time: step as f64 * dt,
                ..Frame::default()
            });
        }
        let frame = frames.last_mut().unwrap();
        let material = r[2] as u32;
        if case.materials.get(material as usize).is_none() {
            return Err(Error::Run(format!(
                "{PARTICLES}: unknown material {material}"
            )));
        }
        frame.id.push(r[1] as u64);
        frame.material.push(material);
        frame.radius.push(r[3]);
        frame.position.push(v3(&r, 4));
        frame.velocity.push(v3(&r, 7));
        frame.spin.push(v3(&r, 10));
    }
    Ok(frames)
}

/// The series of contacts.csv: contacts and energies, every series step.
fn read_series(case: &Case, dir: &Path) -> Result<Vec<SeriesRow>> {
    let dt = case.dt;
    let path = dir.join(CONTACTS);
    let contact_rows = rows(
        &path,
        "step,particle_contacts,wall_contacts,kinetic,rotational,potential",
    )?;
    check_reaches(&path, contact_rows.last().map(|r| r[0]), case.steps)?;
    Ok(contact_rows
        .into_iter()
        .map(|r| SeriesRow {
            time: r[0] * dt,
            particle_contacts: r[1] as u64,
            wall_contacts: r[2] as u64,
            kinetic: r[3],
            rotational: r[4],
            potential: r[5],
            dissipation: None,
        })
        .collect())
}

/// What walls.csv holds: each wall's samples (by name, in the case's order) and its doubled
/// contacts.
struct WallRows {
    walls: Vec<(String, Vec<WallSample>)>,
    doubled: Vec<DoubledContacts>,
}

/// Reads walls.csv: the force and torque samples of every wall, and its doubled contacts.
fn read_walls(case: &Case, dir: &Path) -> Result<WallRows> {
    let dt = case.dt;
    let mut walls: Vec<(String, Vec<WallSample>)> = case
        .walls
        .iter()
        .map(|w| (w.name.clone(), Vec::new()))
        .collect();
    let mut doubled: Vec<DoubledContacts> = case
        .walls
        .iter()
        .map(|w| DoubledContacts {
            wall: w.name.clone(),
            max: 0,
            mean: 0.0,
            frames: 0,
            of_frames: 0,
        })
        .collect();
    for r in rows(&dir.join(WALLS), "step,wall,fx,fy,fz,tx,ty,tz,doubled")? {
        let k = r[1] as usize;
        let w = walls
            .get_mut(k)
            .ok_or_else(|| Error::Run(format!("{WALLS}: unknown wall {k}")))?;
        w.1.push(WallSample {
            time: r[0] * dt,
            force: v3(&r, 2),
            torque: v3(&r, 5),
        });
        let d = &mut doubled[k];
        let n = r[8] as u64;
        d.max = d.max.max(n);
        d.mean += n as f64;
        d.frames += usize::from(n > 0);
        d.of_frames += 1;
    }
    for d in &mut doubled {
        d.mean /= d.of_frames.max(1) as f64;
    }
    Ok(WallRows { walls, doubled })
}
