//! Recording a native run: time series (CSV), probes, wall loads, HDF5 snapshots and VTK files,
//! and the same data as the common trajectory.
//!
//! A run resumed from a checkpoint goes on writing the partial series files the stopped run
//! left, cut back to what the checkpoint saw, and reads its trajectory so far back from them and
//! from the HDF5 snapshots: CSV numbers and HDF5 values both round-trip exactly, so the resumed
//! run's files and metrics are the uninterrupted run's.

use std::path::{Path, PathBuf};

use super::sim::Simulation;
use crate::case::Case;
use crate::engine::outputs::{
    energy_row, probe_row, wall_columns, write_wall_surfaces, Snapshots, ENERGY_COLUMNS,
    PROBE_COLUMNS,
};
use crate::error::{Error, Result};
use crate::io::checkpoint::{Checkpoint, SeriesProgress};
use crate::io::frame::Frame;
use crate::io::series::SeriesWriter;
use crate::io::snapshot::read_snapshot;
use crate::physics::conversions::sphere_mass;
use crate::run_folder::RunFolder;
use crate::trajectory::{Probe, ProbeSample, SeriesRow, Trajectory, WallSample};

/// How far a recorder has written: each series file, and the snapshots (step, time).
pub type Written = (Vec<SeriesProgress>, Vec<(u64, f64)>);

/// Writes a run's outputs as it goes.
pub struct Recorder<'a> {
    folder: &'a RunFolder,
    series_every: u64,
    snapshot_every: Option<u64>,
    snapshots: Snapshots,
    energy: SeriesWriter,
    walls: Option<SeriesWriter>,
    probes: Option<SeriesWriter>,
    probe_ids: Vec<u64>,
    probe_index: Vec<usize>,
    index_builds: u64,
    traj: Trajectory,
    last_snapshot: Option<u64>,
}

fn io(path: PathBuf) -> impl Fn(std::io::Error) -> Error {
    move |e| Error::io(&path, e)
}

/// Where a series file comes from: a new file, or the partial file of a checkpointed run.
fn open_series(
    folder: &RunFolder,
    rel: &str,
    name: &str,
    columns: &[&str],
    resume: Option<&Checkpoint>,
) -> Result<(SeriesWriter, Vec<Vec<f64>>)> {
    let path = folder.path(rel)?;
    let Some(c) = resume else {
        let w = SeriesWriter::create(&path, columns).map_err(io(path))?;
        return Ok((w, Vec::new()));
    };
    let s = c.series.iter().find(|s| s.name == name).ok_or_else(|| {
        Error::Run(format!(
            "the checkpoint does not say how far {rel} was written"
        ))
    })?;
    let partial = folder.dir.join(&s.partial);
    let w = SeriesWriter::reopen(&path, &partial, s.bytes, columns.len())
        .map_err(io(partial.clone()))?;
    let rows = read_rows(&partial, s.bytes)?;
    if rows.len() as u64 != s.rows || rows.iter().any(|r| r.len() != columns.len()) {
        return Err(Error::Run(format!(
            "{}: holds {} rows of {} columns where the checkpoint counted {} rows",
            partial.display(),
            rows.len(),
            columns.len(),
            s.rows
        )));
    }
    Ok((w, rows))
}

/// The rows (header skipped) of the first `len` bytes of a series file.
fn read_rows(path: &Path, len: u64) -> Result<Vec<Vec<f64>>> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let bytes = bytes.get(..len as usize).unwrap_or(&bytes);
    let mut reader = csv::ReaderBuilder::new().from_reader(bytes);
    let bad = |what: String| Error::Run(format!("{}: {what}", path.display()));
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| bad(e.to_string()))?;
        let row = record
            .iter()
            .map(|f| {
                f.parse::<f64>()
                    .map_err(|_| bad(format!("`{f}` is not a number")))
            })
            .collect::<Result<Vec<f64>>>()?;
        rows.push(row);
    }
    Ok(rows)
}

fn triple(r: &[f64]) -> [f64; 3] {
    [r[0], r[1], r[2]]
}

/// The time series read back from the energy file's rows.
fn series_rows(energy_rows: &[Vec<f64>]) -> Vec<SeriesRow> {
    energy_rows
        .iter()
        .map(|r| SeriesRow {
            time: r[0],
            kinetic: r[1],
            rotational: r[2],
            potential: r[3],
            particle_contacts: r[4] as u64,
            wall_contacts: r[5] as u64,
            dissipation: (!r[6].is_nan()).then_some(r[6]),
        })
        .collect()
}

/// Every wall's load samples read back from the wall file's rows (six columns per wall).
fn wall_samples(case: &Case, wall_rows: &[Vec<f64>]) -> Vec<(String, Vec<WallSample>)> {
    let mut wall_series: Vec<(String, Vec<WallSample>)> = case
        .walls
        .iter()
        .map(|w| (w.name.clone(), Vec::new()))
        .collect();
    for r in wall_rows {
        for (k, (_, samples)) in wall_series.iter_mut().enumerate() {
            samples.push(WallSample {
                time: r[0],
                force: triple(&r[1 + 6 * k..]),
                torque: triple(&r[4 + 6 * k..]),
            });
        }
    }
    wall_series
}

/// The case's probes (mass and radius from its spheres) with their samples read back from the
/// probe file's rows.
fn probe_samples(case: &Case, probe_ids: &[u64], probe_rows: &[Vec<f64>]) -> Result<Vec<Probe>> {
    let mut probes_meta: Vec<Probe> = probe_ids
        .iter()
        .map(|id| {
            let s = case.spheres.iter().find(|s| s.id == *id);
            Probe {
                id: *id,
                radius: s.map_or(0.0, |s| s.radius),
                mass: s.map_or(0.0, |s| {
                    sphere_mass(case.materials[s.material as usize].density, s.radius)
                }),
                samples: Vec::new(),
            }
        })
        .collect();
    for r in probe_rows {
        let id = r[1] as u64;
        let Some(probe) = probes_meta.iter_mut().find(|p| p.id == id) else {
            return Err(Error::Run(format!(
                "series/probes.csv names particle {id}, which is not a probe of the case"
            )));
        };
        probe.samples.push(ProbeSample {
            time: r[0],
            position: triple(&r[2..]),
            velocity: triple(&r[5..]),
            spin: triple(&r[8..]),
            force: triple(&r[11..]),
        });
    }
    Ok(probes_meta)
}

/// The frames of the snapshots a checkpointed run wrote (none when starting), read back, and
/// the snapshot writer that goes on after them.
fn read_snapshots(
    case: &Case,
    folder: &RunFolder,
    resume: Option<&Checkpoint>,
) -> Result<(Vec<Frame>, Snapshots)> {
    let mut frames = Vec::new();
    let mut snapshots = Snapshots::new(case);
    for &(step, time) in resume.map_or(&[][..], |c| &c.snapshots[..]) {
        let p = folder.dir.join(format!("snapshots/snap_{step:09}.h5"));
        frames.push(read_snapshot(&p).map_err(|e| {
            Error::Run(format!("cannot read back the snapshot of step {step}: {e}"))
        })?);
        snapshots.written_before(step, time, !case.walls.is_empty());
    }
    Ok((frames, snapshots))
}

impl<'a> Recorder<'a> {
    /// Opens the series files and writes the case and the walls' geometry.
    pub fn new(case: &Case, folder: &'a RunFolder) -> Result<Recorder<'a>> {
        Recorder::open(case, folder, None)
    }

    /// Goes on recording a run from a checkpoint: the series files continue from where the
    /// checkpoint saw them, and the trajectory so far is read back from them and from the
    /// snapshots.
    pub fn resume(case: &Case, folder: &'a RunFolder, c: &Checkpoint) -> Result<Recorder<'a>> {
        Recorder::open(case, folder, Some(c))
    }

    /// [`Recorder::new`], or with `resume` [`Recorder::resume`].
    fn open(
        case: &Case,
        folder: &'a RunFolder,
        resume: Option<&Checkpoint>,
    ) -> Result<Recorder<'a>> {
        // A resumed run finds the case and the walls' starting surfaces written already (drawn
        // over the settled packing, which only the stopped run had).
        if resume.is_none() {
            folder.write("case.toml", case.source.as_bytes())?;
            write_wall_surfaces(case, folder)?;
        }
        let every = |interval: f64| ((interval / case.dt).round() as u64).max(1);
        let series_every = every(case.file.output.series_interval);
        let snapshot_every = (case.file.output.snapshot_interval > 0.0)
            .then(|| every(case.file.output.snapshot_interval));
        let (energy, energy_rows) = open_series(
            folder,
            "series/energy.csv",
            "energy",
            &ENERGY_COLUMNS,
            resume,
        )?;
        let (walls, wall_rows) = if case.walls.is_empty() {
            (None, Vec::new())
        } else {
            let cols = wall_columns(case.walls.iter().map(|w| w.name.as_str()));
            let cols: Vec<&str> = cols.iter().map(String::as_str).collect();
            let (w, rows) = open_series(folder, "series/walls.csv", "walls", &cols, resume)?;
            (Some(w), rows)
        };
        let probe_ids = crate::trajectory::probe_ids(case);
        let (probes, probe_rows) = if probe_ids.is_empty() {
            (None, Vec::new())
        } else {
            let (w, rows) = open_series(
                folder,
                "series/probes.csv",
                "probes",
                &PROBE_COLUMNS,
                resume,
            )?;
            (Some(w), rows)
        };
        // The trajectory so far, from the files (nothing when starting).
        let series = series_rows(&energy_rows);
        let wall_series = wall_samples(case, &wall_rows);
        let probes_meta = probe_samples(case, &probe_ids, &probe_rows)?;
        let (frames, snapshots) = read_snapshots(case, folder, resume)?;
        Ok(Recorder {
            folder,
            series_every,
            snapshot_every,
            snapshots,
            energy,
            walls,
            probes,
            probe_ids,
            probe_index: Vec::new(),
            index_builds: u64::MAX,
            traj: Trajectory {
                engine: "native".into(),
                dt: case.dt,
                probes: probes_meta,
                series,
                walls: wall_series,
                frames,
            },
            last_snapshot: resume.and_then(|c| c.snapshots.last()).map(|s| s.0),
        })
    }

    /// Steps between rows of the time series.
    pub fn series_every(&self) -> u64 {
        self.series_every
    }

    /// Records the current state if it is due (or if `last`); returns the energies
    /// (translational, rotational, potential) when it wrote a series row.
    pub fn record(&mut self, sim: &mut Simulation, last: bool) -> Result<Option<[f64; 3]>> {
        let step = sim.step;
        let mut energies = None;
        if step.is_multiple_of(self.series_every) || last {
            energies = Some(self.series(sim)?);
        }
        let snap_due = match self.snapshot_every {
            Some(k) => step.is_multiple_of(k),
            None => step == 0,
        };
        if (snap_due || last) && self.last_snapshot != Some(step) {
            self.snapshot(sim)?;
            self.last_snapshot = Some(step);
        }
        Ok(energies)
    }

    /// Pushes every series row written so far to disk, for a checkpoint: how far each file is
    /// written, and the snapshots taken.
    pub fn sync(&mut self) -> Result<Written> {
        let rows = self.traj.series.len() as u64;
        let probe_rows = self
            .traj
            .probes
            .iter()
            .map(|p| p.samples.len() as u64)
            .sum();
        let mut out = Vec::new();
        let files = [
            ("energy", Some(&mut self.energy), rows),
            ("walls", self.walls.as_mut(), rows),
            ("probes", self.probes.as_mut(), probe_rows),
        ];
        for (name, w, rows) in files {
            let Some(w) = w else { continue };
            let (partial, bytes) = w
                .sync()
                .map_err(|e| Error::Run(format!("syncing series/{name}.csv: {e}")))?;
            let partial = partial
                .strip_prefix(&self.folder.dir)
                .unwrap_or(&partial)
                .to_string_lossy()
                .into_owned();
            out.push(SeriesProgress {
                name: name.into(),
                partial,
                bytes,
                rows,
            });
        }
        let snaps = self.traj.frames.iter().map(|f| (f.step, f.time)).collect();
        Ok((out, snaps))
    }

    fn series(&mut self, sim: &Simulation) -> Result<[f64; 3]> {
        let e = sim.energies();
        let row = SeriesRow {
            time: sim.time,
            kinetic: e[0],
            rotational: e[1],
            potential: e[2],
            particle_contacts: sim.counts.particle_contacts,
            wall_contacts: sim.counts.wall_contacts,
            dissipation: sim.dissipation,
        };
        self.energy
            .row(&energy_row(&row))
            .map_err(|e| Error::Run(format!("writing series/energy.csv: {e}")))?;
        self.traj.series.push(row);
        if let Some(w) = &mut self.walls {
            let mut vals = vec![sim.time];
            for (k, l) in sim.wall_loads.iter().enumerate() {
                vals.extend_from_slice(&l.force);
                vals.extend_from_slice(&l.torque);
                self.traj.walls[k].1.push(WallSample {
                    time: sim.time,
                    force: l.force,
                    torque: l.torque,
                });
            }
            w.row(&vals)
                .map_err(|e| Error::Run(format!("writing series/walls.csv: {e}")))?;
        }
        if let Some(pw) = &mut self.probes {
            if self.index_builds != sim.counts.builds {
                self.probe_index = self
                    .probe_ids
                    .iter()
                    .map(|id| sim.index_of(*id).unwrap_or(usize::MAX))
                    .collect();
                self.index_builds = sim.counts.builds;
            }
            let p = &sim.particles;
            for (k, &i) in self.probe_index.iter().enumerate() {
                if i == usize::MAX {
                    continue;
                }
                let s = ProbeSample {
                    time: sim.time,
                    position: p.pos[i],
                    velocity: p.vel[i],
                    spin: p.omega[i],
                    force: p.force[i],
                };
                pw.row(&probe_row(p.id[i], &s))
                    .map_err(|e| Error::Run(format!("writing series/probes.csv: {e}")))?;
                self.traj.probes[k].samples.push(s);
            }
        }
        Ok(e)
    }

    fn snapshot(&mut self, sim: &Simulation) -> Result<()> {
        let frame = Frame::of_particles(&sim.particles, sim.step, sim.time);
        self.snapshots.write(self.folder, &frame, &sim.walls)?;
        self.traj.frames.push(frame);
        Ok(())
    }

    /// Closes the files (renaming them into place) and returns the trajectory.
    pub fn finish(self, sim: &Simulation) -> Result<Trajectory> {
        self.energy
            .finish()
            .map_err(|e| Error::Run(format!("series/energy.csv: {e}")))?;
        if let Some(w) = self.walls {
            w.finish()
                .map_err(|e| Error::Run(format!("series/walls.csv: {e}")))?;
        }
        if let Some(p) = self.probes {
            p.finish()
                .map_err(|e| Error::Run(format!("series/probes.csv: {e}")))?;
        }
        self.snapshots.finish(self.folder)?;
        let mut traj = self.traj;
        if traj.frames.is_empty() {
            traj.frames
                .push(Frame::of_particles(&sim.particles, sim.step, sim.time));
        }
        Ok(traj)
    }
}
