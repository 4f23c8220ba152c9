//! Checkpoints of a native run: everything a continuation needs to end bitwise identical to the
//! run never stopped, as HDF5, written atomically (temporary name, `fsync`, rename).
//!
//! # Layout (format `demx-checkpoint`, version 1)
//!
//! ```text
//! /                 attributes: format = "demx-checkpoint", version = 1 (u32), step (u64),
//!                   time (f64, s), dt (f64, s), count (u64, = N), case_path (string),
//!                   case_text (string: the case file as given), case_fingerprint (string,
//!                   FNV-1a 64 of case_text), forces_ready (u8), neighbour_builds (u64),
//!                   time_at_build (f64, s), dissipation (f64, W; absent until measured)
//! /particles/       the engine's internal order (the neighbour list's cell order)
//!   id u64 [N], material u32 [N], radius, mass, inv_mass, inv_inertia f64 [N],
//!   position, velocity, spin, force, torque f64 [N,3],
//!   position_at_build f64 [N,3]   (where each particle was when the list was last built)
//! /springs/         tangential springs of the contacts touching at the checkpoint
//!   pair_ids u64 [P,2] (id_i, id_j), pair_shear f64 [P,3]
//!   wall_particle u64 [W] (id), wall_index u32 [W], wall_feature u64 [W] (face/edge/vertex
//!   key), wall_shear f64 [W,3]
//! /guard/           attributes initial_energy, potential0, max_released, wall_work (f64, J);
//!   domain f64 [2,3] (lower and upper corner, m)
//! /recorder/        snapshot_step u64 [S], snapshot_time f64 [S] (snapshots written so far)
//!   series/NAME/    attributes partial (string: the partial CSV, relative to the run folder),
//!                   bytes (u64: its length at the checkpoint), rows (u64)
//! ```
//!
//! Values are stored exactly as held in memory, so reading a checkpoint back is bitwise exact.
//! The neighbour list is not stored: it is rebuilt from `position_at_build` exactly as it was
//! built, and the springs are put back on their pairs by identity.

use std::fs;
use std::path::{Path, PathBuf};

use hdf5::types::VarLenUnicode;

use crate::particles::Particles;

use super::atomic::{commit, temporary_path};
use super::snapshot::{
    check_format, format_err, h5err, read_attr, read_column, read_string_attr, triples, write_attr,
    write_column, SnapshotError,
};
use crate::physics::contact::{History, MAX_HISTORY};

/// Value of the root `format` attribute.
pub const FORMAT: &str = "demx-checkpoint";
/// Layout version written by this build; readers reject any other.
pub const VERSION: u32 = 1;
/// Checkpoints kept in a run folder: the newest and the one before it, in case the newest
/// cannot be read.
pub const KEEP: usize = 2;

/// The tangential spring of a particle–particle contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairSpring {
    /// The pair (row particle first).
    pub ids: [u64; 2],
    /// The tangential history (the spring, m, for the total springs), the law's reals first.
    pub shear: crate::physics::contact::History,
}

/// The tangential spring of a particle–wall contact.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallSpring {
    /// The particle.
    pub id: u64,
    /// The wall's index in the case.
    pub wall: u32,
    /// The wall feature touched (a mesh's face, edge or vertex key; 0 for a plane or cylinder).
    pub feature: u64,
    /// The tangential history, as [`PairSpring::shear`].
    pub shear: crate::physics::contact::History,
}

/// The run guards' state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GuardState {
    /// The domain particles must stay in: lower and upper corner, m.
    pub domain: [[f64; 3]; 2],
    /// Kinetic and elastic energy at the start, J.
    pub initial_energy: f64,
    /// Gravitational potential energy at the start, J.
    pub potential0: f64,
    /// The most potential energy released so far, J.
    pub max_released: f64,
    /// An upper bound of the work moving walls did so far, J.
    pub wall_work: f64,
}

/// How far one CSV time series had been written.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesProgress {
    /// The series (`energy`, `walls`, `probes`).
    pub name: String,
    /// Its partial file, relative to the run folder.
    pub partial: String,
    /// The partial file's length, bytes.
    pub bytes: u64,
    /// Rows written (the header not counted).
    pub rows: u64,
}

/// The simulation's own state: what the time loop needs to go on exactly as it would have.
#[derive(Clone, Debug, PartialEq)]
pub struct SimState {
    /// Steps done.
    pub step: u64,
    /// Time, s.
    pub time: f64,
    /// The particles, in the engine's internal order (the neighbour list's cell order).
    pub particles: Particles,
    /// Centres when the neighbour list was last built, m.
    pub position_at_build: Vec<[f64; 3]>,
    /// Whether the forces belong to the current state (velocity Verlet).
    pub forces_ready: bool,
    /// The last measured dissipation rate, W.
    pub dissipation: Option<f64>,
    /// Neighbour list builds so far.
    pub neighbour_builds: u64,
    /// Time of the last build, s.
    pub time_at_build: f64,
    /// The reals of tangential history each contact keeps (the law's; 3 for a spring).
    pub history: usize,
    /// Springs of touching particle pairs.
    pub pair_springs: Vec<PairSpring>,
    /// Springs of touching particle–wall contacts, in the engine's order.
    pub wall_springs: Vec<WallSpring>,
}

/// One checkpoint.
#[derive(Clone, Debug, PartialEq)]
pub struct Checkpoint {
    /// Time step, s.
    pub dt: f64,
    /// The case file the run was started with.
    pub case_path: String,
    /// Its text, as given.
    pub case_text: String,
    /// The simulation.
    pub sim: SimState,
    /// The guards.
    pub guard: GuardState,
    /// The time series.
    pub series: Vec<SeriesProgress>,
    /// Snapshots written so far: (step, time).
    pub snapshots: Vec<(u64, f64)>,
}

/// FNV-1a (64 bit) of a text, as `fnv1a64:` and 16 hex digits: a short name for a case text
/// in messages (the checkpoint keeps the text itself for the comparison).
pub fn fingerprint(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// The file name of the checkpoint at `step`.
pub fn file_name(step: u64) -> String {
    format!("ckpt_{step:09}.h5")
}

/// The checkpoints in `dir` (finished ones: temporaries start with a dot), by step.
pub fn list(dir: &Path) -> std::io::Result<Vec<(u64, PathBuf)>> {
    let mut out = Vec::new();
    for e in fs::read_dir(dir)? {
        let e = e?;
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        let step = name
            .strip_prefix("ckpt_")
            .and_then(|s| s.strip_suffix(".h5"))
            .and_then(|s| s.parse::<u64>().ok());
        if let Some(step) = step {
            out.push((step, e.path()));
        }
    }
    out.sort();
    Ok(out)
}

/// Removes all but the newest [`KEEP`] checkpoints in `dir`.
pub fn prune(dir: &Path) -> std::io::Result<()> {
    let all = list(dir)?;
    for (_, p) in &all[..all.len().saturating_sub(KEEP)] {
        fs::remove_file(p)?;
    }
    Ok(())
}

/// The newest checkpoint in `dir` that reads back whole, with its path. Errors say why none
/// does (each file's reason).
pub fn latest(dir: &Path) -> Result<(PathBuf, Checkpoint), String> {
    let all = match list(dir) {
        Ok(all) => all,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(format!("{}: {e}", dir.display())),
    };
    if all.is_empty() {
        return Err(format!(
            "{} holds no checkpoint (a run writes them when its case sets \
             output.checkpoint_interval)",
            dir.display()
        ));
    }
    let mut why = Vec::new();
    for (_, p) in all.iter().rev() {
        match read_checkpoint(p) {
            Ok(c) => return Ok((p.clone(), c)),
            Err(e) => why.push(describe(&e)),
        }
    }
    Err(format!(
        "no checkpoint in {} can be read: {}",
        dir.display(),
        why.join("; ")
    ))
}

/// An error's message, with "invalid checkpoint" where the snapshot reader would say
/// "invalid snapshot".
pub fn describe(e: &SnapshotError) -> String {
    match e {
        SnapshotError::Format(m) => format!("invalid checkpoint: {m}"),
        other => other.to_string(),
    }
}

/// Writes a checkpoint atomically: into [`temporary_path`]`(path)`, then renamed onto `path`.
pub fn write_checkpoint(path: &Path, c: &Checkpoint) -> Result<(), SnapshotError> {
    check(c).map_err(|m| format_err(path, m))?;
    let tmp = temporary_path(path);
    let result = write_to(&tmp, c).and_then(|()| Ok(commit(&tmp, path)?));
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Every array of a checkpoint has the length its count says.
fn check(c: &Checkpoint) -> Result<(), String> {
    let p = &c.sim.particles;
    let n = p.id.len();
    let lengths = [
        ("material", p.material.len()),
        ("radius", p.radius.len()),
        ("mass", p.mass.len()),
        ("inv_mass", p.inv_mass.len()),
        ("inv_inertia", p.inv_inertia.len()),
        ("position", p.pos.len()),
        ("velocity", p.vel.len()),
        ("spin", p.omega.len()),
        ("force", p.force.len()),
        ("torque", p.torque.len()),
        ("position_at_build", c.sim.position_at_build.len()),
    ];
    for (name, len) in lengths {
        if len != n {
            return Err(format!(
                "/particles/{name} has {len} rows, /particles/id {n}"
            ));
        }
    }
    Ok(())
}

fn write_string(g: &hdf5::Group, name: &str, text: &str) -> Result<(), SnapshotError> {
    let v: VarLenUnicode = text
        .parse()
        .map_err(|e| SnapshotError::Format(format!("attribute `{name}`: {e}")))?;
    g.new_attr::<VarLenUnicode>()
        .create(name)
        .and_then(|a| a.write_scalar(&v))
        .map_err(|e| SnapshotError::Hdf5(format!("attribute `{name}`: {e}")))
}

fn write_to(tmp: &Path, c: &Checkpoint) -> Result<(), SnapshotError> {
    let e = h5err(tmp);
    let file = hdf5::File::create(tmp).map_err(&e)?;
    write_root(&file, tmp, c)?;
    write_particles(&file, tmp, &c.sim)?;
    write_springs(&file, tmp, &c.sim)?;
    write_guard(&file, tmp, &c.guard)?;
    write_recorder(&file, tmp, c)?;
    file.close().map_err(&e)
}

/// The root attributes: format, version, the clock, the case and the engine's scalars.
fn write_root(file: &hdf5::Group, tmp: &Path, c: &Checkpoint) -> Result<(), SnapshotError> {
    let e = h5err(tmp);
    let sim = &c.sim;
    let n = sim.particles.id.len();
    write_string(file, "format", FORMAT)?;
    write_attr(file, "version", &VERSION).map_err(&e)?;
    write_attr(file, "step", &sim.step).map_err(&e)?;
    write_attr(file, "time", &sim.time).map_err(&e)?;
    write_attr(file, "dt", &c.dt).map_err(&e)?;
    write_attr(file, "count", &(n as u64)).map_err(&e)?;
    write_string(file, "case_path", &c.case_path)?;
    write_string(file, "case_text", &c.case_text)?;
    write_string(file, "case_fingerprint", &fingerprint(&c.case_text))?;
    write_attr(file, "forces_ready", &u8::from(sim.forces_ready)).map_err(&e)?;
    write_attr(file, "neighbour_builds", &sim.neighbour_builds).map_err(&e)?;
    write_attr(file, "time_at_build", &sim.time_at_build).map_err(&e)?;
    if let Some(d) = sim.dissipation {
        write_attr(file, "dissipation", &d).map_err(&e)?;
    }
    Ok(())
}

/// `/particles/`: every per-particle column, and where each particle was at the last build.
fn write_particles(file: &hdf5::Group, tmp: &Path, sim: &SimState) -> Result<(), SnapshotError> {
    let e = h5err(tmp);
    let n = sim.particles.id.len();
    let g = file.create_group("particles").map_err(&e)?;
    let p = &sim.particles;
    write_column(&g, "id", &[n], &p.id).map_err(&e)?;
    write_column(&g, "material", &[n], &p.material).map_err(&e)?;
    for (name, v) in [
        ("radius", &p.radius),
        ("mass", &p.mass),
        ("inv_mass", &p.inv_mass),
        ("inv_inertia", &p.inv_inertia),
    ] {
        write_column(&g, name, &[n], v).map_err(&e)?;
    }
    for (name, v) in [
        ("position", &p.pos),
        ("velocity", &p.vel),
        ("spin", &p.omega),
        ("force", &p.force),
        ("torque", &p.torque),
        ("position_at_build", &sim.position_at_build),
    ] {
        write_column(&g, name, &[n, 3], v.as_flattened()).map_err(&e)?;
    }
    Ok(())
}

/// `/springs/`: the tangential springs of the touching pairs and particle–wall contacts.
fn write_springs(file: &hdf5::Group, tmp: &Path, sim: &SimState) -> Result<(), SnapshotError> {
    let e = h5err(tmp);
    let g = file.create_group("springs").map_err(&e)?;
    let np = sim.pair_springs.len();
    let w = sim.history;
    let ids: Vec<u64> = sim.pair_springs.iter().flat_map(|s| s.ids).collect();
    let shear: Vec<f64> = sim
        .pair_springs
        .iter()
        .flat_map(|s| s.shear[..w].to_vec())
        .collect();
    write_column(&g, "pair_ids", &[np, 2], &ids).map_err(&e)?;
    write_column(&g, "pair_shear", &[np, w], &shear).map_err(&e)?;
    let w = &sim.wall_springs;
    let nw = w.len();
    let col = |f: fn(&WallSpring) -> u64| w.iter().map(f).collect::<Vec<u64>>();
    write_column(&g, "wall_particle", &[nw], &col(|s| s.id)).map_err(&e)?;
    let walls: Vec<u32> = w.iter().map(|s| s.wall).collect();
    write_column(&g, "wall_index", &[nw], &walls).map_err(&e)?;
    write_column(&g, "wall_feature", &[nw], &col(|s| s.feature)).map_err(&e)?;
    let shear: Vec<f64> = w
        .iter()
        .flat_map(|s| s.shear[..sim.history].to_vec())
        .collect();
    write_column(&g, "wall_shear", &[nw, sim.history], &shear).map_err(&e)
}

/// `/guard/`: the run guards' energies and domain.
fn write_guard(file: &hdf5::Group, tmp: &Path, s: &GuardState) -> Result<(), SnapshotError> {
    let e = h5err(tmp);
    let g = file.create_group("guard").map_err(&e)?;
    write_attr(&g, "initial_energy", &s.initial_energy).map_err(&e)?;
    write_attr(&g, "potential0", &s.potential0).map_err(&e)?;
    write_attr(&g, "max_released", &s.max_released).map_err(&e)?;
    write_attr(&g, "wall_work", &s.wall_work).map_err(&e)?;
    write_column(&g, "domain", &[2, 3], s.domain.as_flattened()).map_err(&e)
}

/// `/recorder/`: the snapshots written so far and how far each time series had been written.
fn write_recorder(file: &hdf5::Group, tmp: &Path, c: &Checkpoint) -> Result<(), SnapshotError> {
    let e = h5err(tmp);
    let g = file.create_group("recorder").map_err(&e)?;
    let ns = c.snapshots.len();
    let steps: Vec<u64> = c.snapshots.iter().map(|s| s.0).collect();
    let times: Vec<f64> = c.snapshots.iter().map(|s| s.1).collect();
    write_column(&g, "snapshot_step", &[ns], &steps).map_err(&e)?;
    write_column(&g, "snapshot_time", &[ns], &times).map_err(&e)?;
    let series = g.create_group("series").map_err(&e)?;
    for s in &c.series {
        let h = series.create_group(&s.name).map_err(&e)?;
        write_string(&h, "partial", &s.partial)?;
        write_attr(&h, "bytes", &s.bytes).map_err(&e)?;
        write_attr(&h, "rows", &s.rows).map_err(&e)?;
    }
    Ok(())
}

/// Reads a checkpoint written by [`write_checkpoint`], checking its format, version, and the
/// type and shape of every dataset.
pub fn read_checkpoint(path: &Path) -> Result<Checkpoint, SnapshotError> {
    fs::metadata(path)
        .map_err(|err| std::io::Error::new(err.kind(), format!("{}: {err}", path.display())))?;
    let e = h5err(path);
    let file = hdf5::File::open(path).map_err(&e)?;
    let names = file.attr_names().map_err(&e)?;
    check_format(path, &file, &names, FORMAT, VERSION, "checkpoint")?;
    let count: u64 = read_attr(path, &file, &names, "count")?;
    let n = usize::try_from(count)
        .map_err(|_| format_err(path, format!("`count` {count} does not fit in memory")))?;
    let group = |name: &str| {
        file.group(name)
            .map_err(|_| format_err(path, format!("missing group `/{name}`")))
    };
    let (particles, position_at_build) = read_particles(path, &group("particles")?, n)?;
    let (history, pair_springs, wall_springs) = read_springs(path, &group("springs")?)?;
    let guard = read_guard(path, &group("guard")?)?;
    let (series, snapshots) = read_recorder(path, &group("recorder")?)?;

    let forces_ready: u8 = read_attr(path, &file, &names, "forces_ready")?;
    let sim = SimState {
        step: read_attr(path, &file, &names, "step")?,
        time: read_attr(path, &file, &names, "time")?,
        particles,
        position_at_build,
        forces_ready: forces_ready != 0,
        dissipation: if names.iter().any(|a| a == "dissipation") {
            Some(read_attr(path, &file, &names, "dissipation")?)
        } else {
            None
        },
        neighbour_builds: read_attr(path, &file, &names, "neighbour_builds")?,
        time_at_build: read_attr(path, &file, &names, "time_at_build")?,
        history,
        pair_springs,
        wall_springs,
    };
    Ok(Checkpoint {
        dt: read_attr(path, &file, &names, "dt")?,
        case_path: read_string_attr(path, &file, "case_path")?,
        case_text: read_string_attr(path, &file, "case_text")?,
        sim,
        guard,
        series,
        snapshots,
    })
}

/// `/particles/`: the `n` particles, and where each was when the neighbour list was last built.
fn read_particles(
    path: &Path,
    g: &hdf5::Group,
    n: usize,
) -> Result<(Particles, Vec<[f64; 3]>), SnapshotError> {
    let v3 = |name: &str| read_column::<f64>(path, g, name, &[n, 3]).map(triples);
    let v1 = |name: &str| read_column::<f64>(path, g, name, &[n]);
    let particles = Particles {
        id: read_column(path, g, "id", &[n])?,
        material: read_column(path, g, "material", &[n])?,
        radius: v1("radius")?,
        mass: v1("mass")?,
        inv_mass: v1("inv_mass")?,
        inv_inertia: v1("inv_inertia")?,
        pos: v3("position")?,
        vel: v3("velocity")?,
        omega: v3("spin")?,
        force: v3("force")?,
        torque: v3("torque")?,
    };
    let position_at_build = v3("position_at_build")?;
    Ok((particles, position_at_build))
}

/// `/springs/`: the width of each contact's tangential history (the pair histories' columns),
/// the pair histories and the wall histories, each as many as its first dataset's rows.
fn read_springs(
    path: &Path,
    g: &hdf5::Group,
) -> Result<(usize, Vec<PairSpring>, Vec<WallSpring>), SnapshotError> {
    let shape = |name: &str| -> Result<Vec<usize>, SnapshotError> {
        let ds = g
            .dataset(name)
            .map_err(|_| format_err(path, format!("missing dataset `/springs/{name}`")))?;
        Ok(ds.shape())
    };
    let np = shape("pair_ids")?.first().copied().unwrap_or(0);
    let w = shape("pair_shear")?.get(1).copied().unwrap_or(0);
    if !(1..=MAX_HISTORY).contains(&w) {
        return Err(format_err(
            path,
            format!(
                "`/springs/pair_shear` has {w} columns: a history keeps 1 to {MAX_HISTORY} reals"
            ),
        ));
    }
    let rows = |flat: Vec<f64>| -> Vec<History> {
        flat.chunks_exact(w)
            .map(|c| {
                let mut h = [0.0; MAX_HISTORY];
                h[..w].copy_from_slice(c);
                h
            })
            .collect()
    };
    let ids: Vec<u64> = read_column(path, g, "pair_ids", &[np, 2])?;
    let shear = rows(read_column(path, g, "pair_shear", &[np, w])?);
    let pair_springs = ids
        .chunks_exact(2)
        .zip(shear)
        .map(|(i, s)| PairSpring {
            ids: [i[0], i[1]],
            shear: s,
        })
        .collect();
    let nw = shape("wall_particle")?.first().copied().unwrap_or(0);
    let wp: Vec<u64> = read_column(path, g, "wall_particle", &[nw])?;
    let wi: Vec<u32> = read_column(path, g, "wall_index", &[nw])?;
    let wf: Vec<u64> = read_column(path, g, "wall_feature", &[nw])?;
    let ws = rows(read_column(path, g, "wall_shear", &[nw, w])?);
    let wall_springs = (0..nw)
        .map(|k| WallSpring {
            id: wp[k],
            wall: wi[k],
            feature: wf[k],
            shear: ws[k],
        })
        .collect();
    Ok((w, pair_springs, wall_springs))
}

/// `/guard/`: the run guards' state.
fn read_guard(path: &Path, g: &hdf5::Group) -> Result<GuardState, SnapshotError> {
    let gn = g.attr_names().map_err(h5err(path))?;
    let d: Vec<f64> = read_column(path, g, "domain", &[2, 3])?;
    Ok(GuardState {
        domain: [[d[0], d[1], d[2]], [d[3], d[4], d[5]]],
        initial_energy: read_attr(path, g, &gn, "initial_energy")?,
        potential0: read_attr(path, g, &gn, "potential0")?,
        max_released: read_attr(path, g, &gn, "max_released")?,
        wall_work: read_attr(path, g, &gn, "wall_work")?,
    })
}

/// The time series' progress and the snapshots written so far.
type RecorderState = (Vec<SeriesProgress>, Vec<(u64, f64)>);

/// `/recorder/`: how far each time series had been written, and the snapshots written so far.
fn read_recorder(path: &Path, g: &hdf5::Group) -> Result<RecorderState, SnapshotError> {
    let e = h5err(path);
    let ns = g
        .dataset("snapshot_step")
        .map_err(|_| format_err(path, "missing dataset `/recorder/snapshot_step`"))?
        .shape()
        .first()
        .copied()
        .unwrap_or(0);
    let steps: Vec<u64> = read_column(path, g, "snapshot_step", &[ns])?;
    let times: Vec<f64> = read_column(path, g, "snapshot_time", &[ns])?;
    let sg = g
        .group("series")
        .map_err(|_| format_err(path, "missing group `/recorder/series`"))?;
    let mut series = Vec::new();
    for name in sg.member_names().map_err(&e)? {
        let h = sg.group(&name).map_err(&e)?;
        let hn = h.attr_names().map_err(&e)?;
        series.push(SeriesProgress {
            partial: read_string_attr(path, &h, "partial")?,
            bytes: read_attr(path, &h, &hn, "bytes")?,
            rows: read_attr(path, &h, &hn, "rows")?,
            name,
        });
    }
    Ok((series, steps.into_iter().zip(times).collect()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn padded(h: &[f64]) -> crate::physics::contact::History {
        let mut out = [0.0; crate::physics::contact::MAX_HISTORY];
        out[..h.len()].copy_from_slice(h);
        out
    }

    fn sample() -> Checkpoint {
        Checkpoint {
            dt: 1e-5,
            case_path: "/cases/a.toml".into(),
            case_text: "version = 1\nname = \"ä\"\n".into(),
            sim: SimState {
                step: 1234,
                time: 1234.0 * 1e-5,
                particles: Particles {
                    id: vec![7, 3],
                    material: vec![0, 1],
                    radius: vec![1e-3, 2e-3],
                    mass: vec![1e-5, 8e-5],
                    inv_mass: vec![1e5, 1.25e4],
                    inv_inertia: vec![1.0 / 3.0, 5e-324],
                    pos: vec![[0.1, -0.0, 0.3], [f64::MIN_POSITIVE, 2.0, 3.0]],
                    vel: vec![[1.0, 2.0, 3.0], [-1e300, 0.0, 1e-300]],
                    omega: vec![[0.0; 3], [4.0, 5.0, 6.0]],
                    force: vec![[1.5; 3], [-2.5; 3]],
                    torque: vec![[1e-9; 3], [0.0; 3]],
                },
                position_at_build: vec![[0.1, 0.0, 0.29], [0.0, 2.0, 3.0]],
                forces_ready: true,
                dissipation: Some(0.25),
                neighbour_builds: 17,
                time_at_build: 0.01,
                history: 4,
                pair_springs: vec![PairSpring {
                    ids: [7, 3],
                    shear: padded(&[1e-7, -2e-7, 0.0, 3e-4]),
                }],
                wall_springs: vec![WallSpring {
                    id: 3,
                    wall: 2,
                    feature: (1 << 32) | 5,
                    shear: padded(&[0.0, 1e-8, 2e-8, 1e-4]),
                }],
            },
            guard: GuardState {
                domain: [[-1.0, -2.0, -3.0], [1.0, 2.0, 3.0]],
                initial_energy: 1.0,
                potential0: -2.0,
                max_released: 0.5,
                wall_work: 0.0,
            },
            series: vec![SeriesProgress {
                name: "energy".into(),
                partial: "series/.energy.csv.partial-1-0".into(),
                bytes: 4096,
                rows: 12,
            }],
            snapshots: vec![(0, 0.0), (1000, 0.01)],
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join(file_name(1234));
        let c = sample();
        write_checkpoint(&p, &c).unwrap();
        let back = read_checkpoint(&p).unwrap();
        assert_eq!(back, c);
        let mut none = c.clone();
        none.sim.dissipation = None;
        none.sim.pair_springs.clear();
        write_checkpoint(&p, &none).unwrap();
        assert_eq!(read_checkpoint(&p).unwrap(), none);
    }

    #[test]
    fn only_the_newest_two_are_kept_and_the_newest_readable_is_found() {
        let dir = tempfile::tempdir().unwrap();
        for step in [10, 20, 30] {
            let mut c = sample();
            c.sim.step = step;
            write_checkpoint(&dir.path().join(file_name(step)), &c).unwrap();
            prune(dir.path()).unwrap();
        }
        let steps: Vec<u64> = list(dir.path()).unwrap().iter().map(|s| s.0).collect();
        assert_eq!(steps, [20, 30]);
        // A damaged newest file falls back to the one before.
        fs::write(dir.path().join(file_name(30)), b"not HDF5").unwrap();
        let (p, c) = latest(dir.path()).unwrap();
        assert_eq!(c.sim.step, 20);
        assert!(p.ends_with(file_name(20)));
        fs::write(dir.path().join(file_name(20)), b"nor this").unwrap();
        let e = latest(dir.path()).unwrap_err();
        assert!(e.contains("no checkpoint in"), "{e}");
    }

    #[test]
    fn a_snapshot_is_not_a_checkpoint() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("s.h5");
        crate::io::snapshot::write_snapshot(&p, &crate::io::frame::Frame::default()).unwrap();
        let e = describe(&read_checkpoint(&p).unwrap_err());
        assert!(
            e.contains("\"demx-snapshot\", expected \"demx-checkpoint\""),
            "{e}"
        );
    }

    #[test]
    fn fingerprint_tells_texts_apart() {
        assert_eq!(fingerprint(""), "fnv1a64:cbf29ce484222325");
        assert_ne!(fingerprint("a = 1"), fingerprint("a = 2"));
    }
}
