//! Recording a native run: time series (CSV), probes, wall loads, HDF5 snapshots and VTK files,
//! and the same data as the common trajectory.

use std::path::PathBuf;

use super::sim::Simulation;
use crate::case::Case;
use crate::error::{Error, Result};
use crate::geometry::stl::write_stl_ascii;
use crate::geometry::walls::{case_spread, particle_spread};
use crate::io::atomic::write_atomic;
use crate::io::series::SeriesWriter;
use crate::io::snapshot::write_snapshot;
use crate::io::vtk::{write_particles_vtu, write_pvd, write_triangles_vtu};
use crate::physics::conversions::sphere_mass;
use crate::run_folder::RunFolder;
use crate::trajectory::{Probe, ProbeSample, SeriesRow, Trajectory, WallSample};

/// Writes a run's outputs as it goes.
pub struct Recorder<'a> {
    folder: &'a RunFolder,
    series_every: u64,
    snapshot_every: Option<u64>,
    vtk: bool,
    hdf5: bool,
    energy: SeriesWriter,
    walls: Option<SeriesWriter>,
    probes: Option<SeriesWriter>,
    probe_ids: Vec<u64>,
    probe_index: Vec<usize>,
    index_builds: u64,
    traj: Trajectory,
    pvd: Vec<(f64, String)>,
    walls_pvd: Vec<(f64, String)>,
    last_snapshot: Option<u64>,
}

fn io(path: PathBuf) -> impl Fn(std::io::Error) -> Error {
    move |e| Error::io(&path, e)
}

impl<'a> Recorder<'a> {
    /// Opens the series files and writes the case and the walls' geometry.
    pub fn new(case: &Case, folder: &'a RunFolder) -> Result<Recorder<'a>> {
        folder.write("case.toml", case.source.as_bytes())?;
        let every = |interval: f64| ((interval / case.dt).round() as u64).max(1);
        let series_every = every(case.file.output.series_interval);
        let snapshot_every = (case.file.output.snapshot_interval > 0.0)
            .then(|| every(case.file.output.snapshot_interval));
        let p = folder.path("series/energy.csv")?;
        let energy = SeriesWriter::create(
            &p,
            &[
                "time",
                "kinetic_translational",
                "kinetic_rotational",
                "potential_gravity",
                "particle_contacts",
                "wall_contacts",
                "dissipation",
            ],
        )
        .map_err(io(p))?;
        let walls = if case.walls.is_empty() {
            None
        } else {
            let mut cols = vec!["time".to_string()];
            for w in &case.walls {
                for c in ["fx", "fy", "fz", "tx", "ty", "tz"] {
                    cols.push(format!("{}_{c}", w.name));
                }
            }
            let cols: Vec<&str> = cols.iter().map(String::as_str).collect();
            let p = folder.path("series/walls.csv")?;
            Some(SeriesWriter::create(&p, &cols).map_err(io(p))?)
        };
        let mut probe_ids = case.file.output.probes.clone();
        if let Some(crate::case::Analysis::Impact {
            particle, other, ..
        }) = &case.file.analysis
        {
            for id in std::iter::once(particle).chain(other.iter()) {
                if !probe_ids.contains(id) {
                    probe_ids.push(*id);
                }
            }
        }
        let probes = if probe_ids.is_empty() {
            None
        } else {
            let p = folder.path("series/probes.csv")?;
            Some(
                SeriesWriter::create(
                    &p,
                    &[
                        "time", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx",
                        "fy", "fz",
                    ],
                )
                .map_err(io(p))?,
            )
        };
        // Walls in their starting position, as STL (the body frame every engine receives).
        for w in &case.walls {
            let (centre, extent) = case_spread(case);
            let tris = w.surface_triangles(0.0, &centre, extent);
            let p = folder.path(&format!("walls/{}.stl", w.name))?;
            write_atomic(&p, |f| write_stl_ascii(f, &w.name, &tris)).map_err(io(p))?;
        }
        let probes_meta = probe_ids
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
        Ok(Recorder {
            folder,
            series_every,
            snapshot_every,
            vtk: case.file.output.vtk,
            hdf5: case.file.output.hdf5,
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
                series: Vec::new(),
                walls: case
                    .walls
                    .iter()
                    .map(|w| (w.name.clone(), Vec::new()))
                    .collect(),
                frames: Vec::new(),
                last: None,
            },
            pvd: Vec::new(),
            walls_pvd: Vec::new(),
            last_snapshot: None,
        })
    }

    /// Steps between rows of the time series.
    pub fn series_every(&self) -> u64 {
        self.series_every
    }

    /// Records the current state if it is due (or if `last`).
    pub fn record(&mut self, sim: &mut Simulation, last: bool) -> Result<()> {
        let step = sim.step;
        if step.is_multiple_of(self.series_every) || last {
            self.series(sim)?;
        }
        let snap_due = match self.snapshot_every {
            Some(k) => step.is_multiple_of(k),
            None => step == 0,
        };
        if (snap_due || last) && self.last_snapshot != Some(step) {
            self.snapshot(sim)?;
            self.last_snapshot = Some(step);
        }
        Ok(())
    }

    fn series(&mut self, sim: &Simulation) -> Result<()> {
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
            .row(&[
                row.time,
                row.kinetic,
                row.rotational,
                row.potential,
                row.particle_contacts as f64,
                row.wall_contacts as f64,
                row.dissipation.unwrap_or(f64::NAN),
            ])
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
                let mut vals = vec![sim.time, p.id[i] as f64];
                for v in [s.position, s.velocity, s.spin, s.force] {
                    vals.extend_from_slice(&v);
                }
                pw.row(&vals)
                    .map_err(|e| Error::Run(format!("writing series/probes.csv: {e}")))?;
                self.traj.probes[k].samples.push(s);
            }
        }
        Ok(())
    }

    fn snapshot(&mut self, sim: &Simulation) -> Result<()> {
        let frame = sim.particles.frame(sim.step, sim.time);
        let name = format!("{:09}", sim.step);
        if self.hdf5 {
            let p = self.folder.path(&format!("snapshots/snap_{name}.h5"))?;
            write_snapshot(&p, &frame).map_err(|e| Error::Run(e.to_string()))?;
        }
        if self.vtk {
            let rel = format!("particles_{name}.vtu");
            let p = self.folder.path(&format!("vtk/{rel}"))?;
            write_particles_vtu(&p, &frame).map_err(io(p))?;
            self.pvd.push((sim.time, rel));
            if !sim.walls.is_empty() {
                let (centre, extent) = particle_spread(
                    frame
                        .position
                        .iter()
                        .copied()
                        .zip(frame.radius.iter().copied()),
                );
                let mut vertices = Vec::new();
                let mut triangles = Vec::new();
                for w in &sim.walls {
                    for t in w.surface_triangles(sim.time, &centre, extent) {
                        let base = vertices.len() as u32;
                        vertices.extend(t.iter().map(|v| [v.x, v.y, v.z]));
                        triangles.push([base, base + 1, base + 2]);
                    }
                }
                let rel = format!("walls_{name}.vtu");
                let p = self.folder.path(&format!("vtk/{rel}"))?;
                write_triangles_vtu(&p, &vertices, &triangles).map_err(io(p))?;
                self.walls_pvd.push((sim.time, rel));
            }
        }
        self.traj.frames.push(frame.clone());
        self.traj.last = Some(frame);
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
        if self.vtk {
            let p = self.folder.path("vtk/particles.pvd")?;
            write_pvd(&p, &self.pvd).map_err(io(p))?;
            if !self.walls_pvd.is_empty() {
                let p = self.folder.path("vtk/walls.pvd")?;
                write_pvd(&p, &self.walls_pvd).map_err(io(p))?;
            }
        }
        let mut traj = self.traj;
        if traj.last.is_none() {
            traj.last = Some(sim.particles.frame(sim.step, sim.time));
        }
        Ok(traj)
    }
}
