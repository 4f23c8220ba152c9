//! The files of a run folder that every engine's run has (docs/run-folder.md): the walls'
//! starting surfaces (`walls/*.stl`), the time series (`series/*.csv`), the HDF5 snapshots
//! (`snapshots/`) and the VTK files (`vtk/`, a PVD per kind). One set of writers: the native
//! recorder calls them as it runs, and after a LIGGGHTS or YADE run [`write_trajectory`] writes
//! the same files from the common trajectory demx read back, so that every engine's folder opens
//! in the same tools with the same columns.

use std::path::PathBuf;

use crate::case::Case;
use crate::error::{Error, Result};
use crate::geometry::stl::write_stl_ascii;
use crate::geometry::walls::{particle_spread, WallBody, WallGeometry, WallMotion};
use crate::io::atomic::write_atomic;
use crate::io::frame::Frame;
use crate::io::series::SeriesWriter;
use crate::io::snapshot::write_snapshot;
use crate::io::vtk::{write_particles_vtu, write_pvd, write_triangles_vtu};
use crate::run_folder::RunFolder;
use crate::trajectory::{ProbeSample, SeriesRow, Trajectory};

fn io(path: PathBuf) -> impl Fn(std::io::Error) -> Error {
    move |e| Error::io(&path, e)
}

/// The columns of `series/energy.csv`.
pub const ENERGY_COLUMNS: [&str; 7] = [
    "time",
    "kinetic_translational",
    "kinetic_rotational",
    "potential_gravity",
    "particle_contacts",
    "wall_contacts",
    "dissipation",
];

/// The columns of `series/probes.csv`.
pub const PROBE_COLUMNS: [&str; 14] = [
    "time", "id", "x", "y", "z", "vx", "vy", "vz", "wx", "wy", "wz", "fx", "fy", "fz",
];

/// The columns of `series/walls.csv`: the time, then each wall's force and torque.
pub fn wall_columns<'a>(walls: impl Iterator<Item = &'a str>) -> Vec<String> {
    let mut cols = vec!["time".to_string()];
    for w in walls {
        for c in ["fx", "fy", "fz", "tx", "ty", "tz"] {
            cols.push(format!("{w}_{c}"));
        }
    }
    cols
}

/// A row of `series/energy.csv` (an engine that does not report the dissipation writes NaN).
pub fn energy_row(r: &SeriesRow) -> [f64; 7] {
    [
        r.time,
        r.kinetic,
        r.rotational,
        r.potential,
        r.particle_contacts as f64,
        r.wall_contacts as f64,
        r.dissipation.unwrap_or(f64::NAN),
    ]
}

/// A row of `series/probes.csv`.
pub fn probe_row(id: u64, s: &ProbeSample) -> Vec<f64> {
    let mut vals = vec![s.time, id as f64];
    for v in [s.position, s.velocity, s.spin, s.force] {
        vals.extend_from_slice(&v);
    }
    vals
}

/// The walls in their starting position as STL (the body frame every engine receives).
pub fn write_wall_surfaces(case: &Case, folder: &RunFolder) -> Result<()> {
    for w in &case.walls {
        let (centre, extent) = case.spread();
        let tris = w.surface_triangles(0.0, &centre, extent);
        let p = folder.path(&format!("walls/{}.stl", w.name))?;
        write_atomic(&p, |f| write_stl_ascii(f, &w.name, &tris)).map_err(io(p))?;
    }
    Ok(())
}

/// The snapshot files of a run as they are written: each frame's HDF5 file and VTU files, as
/// the case's `output` keys ask, and the PVD lists at the end.
pub struct Snapshots {
    vtk: bool,
    hdf5: bool,
    /// Whether the walls look the same at every snapshot ([`drawn_once`]).
    walls_fixed: bool,
    pvd: Vec<(f64, String)>,
    walls_pvd: Vec<(f64, String)>,
}

/// Whether every wall is a mesh that does not move, so that the walls' drawing is the same at
/// every snapshot and is written once, at the first, for `vtk/walls.pvd` to list at every
/// time: a mesh of a million triangles is 225 MB of VTK (docs/performance.md "Mesh walls").
/// Planes and cylinders are drawn around the particles, which move.
fn drawn_once(walls: &[WallBody]) -> bool {
    walls
        .iter()
        .all(|w| matches!(w.geometry, WallGeometry::Mesh { .. }) && w.motion == WallMotion::Fixed)
}

impl Snapshots {
    /// As the case's `output.vtk` and `output.hdf5` ask.
    pub fn new(case: &Case) -> Snapshots {
        Snapshots {
            vtk: case.file.output.vtk,
            hdf5: case.file.output.hdf5,
            walls_fixed: drawn_once(&case.walls),
            pvd: Vec::new(),
            walls_pvd: Vec::new(),
        }
    }

    /// Counts a frame written before (a resumed run's) in the PVD lists.
    pub fn written_before(&mut self, step: u64, time: f64, walls: bool) {
        if self.vtk {
            self.pvd.push((time, format!("particles_{step:09}.vtu")));
            if walls {
                let drawn = match self.walls_pvd.first() {
                    Some((_, rel)) if self.walls_fixed => rel.clone(),
                    _ => format!("walls_{step:09}.vtu"),
                };
                self.walls_pvd.push((time, drawn));
            }
        }
    }

    /// Writes one frame: `snapshots/snap_STEP.h5`, `vtk/particles_STEP.vtu` and, with walls,
    /// `vtk/walls_STEP.vtu` (the walls at the frame's time, planes and cylinders drawn over the
    /// particles' spread).
    pub fn write(&mut self, folder: &RunFolder, frame: &Frame, walls: &[WallBody]) -> Result<()> {
        let name = format!("{:09}", frame.step);
        if self.hdf5 {
            let p = folder.path(&format!("snapshots/snap_{name}.h5"))?;
            write_snapshot(&p, frame).map_err(|e| Error::Run(e.to_string()))?;
        }
        if !self.vtk {
            return Ok(());
        }
        let rel = format!("particles_{name}.vtu");
        let p = folder.path(&format!("vtk/{rel}"))?;
        write_particles_vtu(&p, frame).map_err(io(p))?;
        self.pvd.push((frame.time, rel));
        if walls.is_empty() {
            return Ok(());
        }
        if let Some((_, rel)) = self.walls_pvd.first().filter(|_| self.walls_fixed) {
            let rel = rel.clone();
            self.walls_pvd.push((frame.time, rel));
            return Ok(());
        }
        let (centre, extent) = particle_spread(
            frame
                .position
                .iter()
                .copied()
                .zip(frame.radius.iter().copied()),
        );
        let mut vertices = Vec::new();
        let mut triangles = Vec::new();
        for w in walls {
            for t in w.surface_triangles(frame.time, &centre, extent) {
                let base = vertices.len() as u32;
                vertices.extend(t.iter().map(|v| [v.x, v.y, v.z]));
                triangles.push([base, base + 1, base + 2]);
            }
        }
        let rel = format!("walls_{name}.vtu");
        let p = folder.path(&format!("vtk/{rel}"))?;
        write_triangles_vtu(&p, &vertices, &triangles).map_err(io(p))?;
        self.walls_pvd.push((frame.time, rel));
        Ok(())
    }

    /// Writes `vtk/particles.pvd` and, with walls, `vtk/walls.pvd`.
    pub fn finish(self, folder: &RunFolder) -> Result<()> {
        if !self.vtk {
            return Ok(());
        }
        let p = folder.path("vtk/particles.pvd")?;
        write_pvd(&p, &self.pvd).map_err(io(p))?;
        if !self.walls_pvd.is_empty() {
            let p = folder.path("vtk/walls.pvd")?;
            write_pvd(&p, &self.walls_pvd).map_err(io(p))?;
        }
        Ok(())
    }
}

fn write_series(folder: &RunFolder, rel: &str, columns: &[&str], rows: &[Vec<f64>]) -> Result<()> {
    let path = folder.path(rel)?;
    let mut w = SeriesWriter::create(&path, columns).map_err(io(path.clone()))?;
    for r in rows {
        w.row(r)
            .map_err(|e| Error::Run(format!("writing {rel}: {e}")))?;
    }
    w.finish().map_err(|e| Error::Run(format!("{rel}: {e}")))
}

/// The run folder's common files from an external engine's trajectory: the walls' STL, the
/// series at the rows the engine reported, and a snapshot of every frame (the engines dump the
/// particles at the native snapshot steps).
pub fn write_trajectory(case: &Case, folder: &RunFolder, traj: &Trajectory) -> Result<()> {
    write_wall_surfaces(case, folder)?;
    let energy: Vec<Vec<f64>> = traj.series.iter().map(|r| energy_row(r).to_vec()).collect();
    write_series(folder, "series/energy.csv", &ENERGY_COLUMNS, &energy)?;
    if !traj.walls.is_empty() {
        let rows = traj.walls.first().map_or(0, |(_, s)| s.len());
        let walls: Vec<Vec<f64>> = (0..rows)
            .map(|i| {
                let mut r = vec![traj.walls[0].1[i].time];
                for (_, samples) in &traj.walls {
                    let s = samples.get(i);
                    r.extend_from_slice(&s.map_or([f64::NAN; 3], |s| s.force));
                    r.extend_from_slice(&s.map_or([f64::NAN; 3], |s| s.torque));
                }
                r
            })
            .collect();
        let cols = wall_columns(traj.walls.iter().map(|(name, _)| name.as_str()));
        let cols: Vec<&str> = cols.iter().map(String::as_str).collect();
        write_series(folder, "series/walls.csv", &cols, &walls)?;
    }
    if !traj.probes.is_empty() {
        // In time order, the probes of one instant together, as the native recorder writes.
        let mut rows: Vec<Vec<f64>> = traj
            .probes
            .iter()
            .flat_map(|p| p.samples.iter().map(|s| probe_row(p.id, s)))
            .collect();
        rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
        write_series(folder, "series/probes.csv", &PROBE_COLUMNS, &rows)?;
    }
    let mut snapshots = Snapshots::new(case);
    for f in &traj.frames {
        snapshots.write(folder, f, &case.walls)?;
    }
    snapshots.finish(folder)
}
