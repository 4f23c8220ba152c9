//! The native engine: demx's own DEM solver for spheres (the seed's particle model).
//!
//! `run` drives a [`sim::Simulation`] through a case: settling first when the case asks for it,
//! then the run, recording the time series, probes, snapshots and wall loads into the run folder
//! and into the common [`Trajectory`].

pub mod neighbor;
pub mod record;
pub mod sim;
pub mod store;

use std::time::Instant;

use crate::case::Case;
use crate::error::{Error, Result};
use crate::fluid::record::GasRecorder;
use crate::fluid::GasPhase;
use crate::geometry::walls::WallMotion;
use crate::io::packing::write_packing;
use crate::progress::Progress;
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;
use record::Recorder;
pub use sim::Simulation;

/// What a native run reports besides its trajectory.
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunStats {
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
    /// Time step, s.
    pub dt: f64,
    /// Wall-clock time of the stepping, s.
    pub wall_time_s: f64,
    /// Particle-steps per second.
    pub particle_steps_per_s: f64,
    /// Seconds per stage: neighbour, contacts, walls, integration, output.
    pub stages: [(String, f64); 5],
    /// Neighbour list builds.
    pub neighbour_builds: u64,
    /// Threads used.
    pub threads: usize,
}

/// Settles the case's inserted particles under gravity until their kinetic energy per particle
/// falls below the threshold (or the time limit passes), and returns the case starting from the
/// settled packing.
pub fn settle(case: &Case, folder: &RunFolder) -> Result<Case> {
    let Some(st) = &case.settle else {
        return Ok(case.clone());
    };
    let mut sim = Simulation::new(case);
    // Gates stay shut while the packing settles; `remove_at` counts from the run's start. Walls
    // stand still (a mill starts turning with the run): the run starts every wall in its body
    // frame, so one that moved while settling would jump back into the packing.
    for w in &mut sim.walls {
        w.removed_at = None;
        w.motion = WallMotion::Fixed;
    }
    sim.prepare();
    let n = sim.particles.len().max(1) as f64;
    let steps = (st.max_time / case.dt).ceil() as u64;
    let check = ((1e-3 / case.dt).round() as u64).max(1);
    folder.log(&format!(
        "settling {} particles: until kinetic energy < {:e} J per particle, at most {} s",
        sim.particles.len(),
        st.kinetic_energy_per_particle,
        st.max_time
    ));
    // Particles inserted at rest start below any threshold: do not stop before they have had
    // the time to fall through the packing's height.
    let g = case.gravity;
    let g = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    let (lo, hi) = case
        .spheres
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s.position[2]), b.max(s.position[2]))
        });
    let min_time = if g > 0.0 && hi > lo {
        (2.0 * (hi - lo) / g).sqrt() + case.timestep.collision_time
    } else {
        0.0
    };
    let mut progress = Progress::new("settle", steps);
    let mut settled = false;
    for k in 0..steps {
        sim.step();
        if (k + 1) % check == 0 {
            let e = sim.energies();
            progress.set(k + 1);
            if sim.time >= min_time && (e[0] + e[1]) / n < st.kinetic_energy_per_particle {
                settled = true;
                break;
            }
        }
    }
    progress.finish();
    let e = sim.energies();
    folder.log(&format!(
        "settling {} after {:.4} s: kinetic energy {:.3e} J per particle",
        if settled {
            "done"
        } else {
            "stopped at max_time"
        },
        sim.time,
        (e[0] + e[1]) / n
    ));
    let spheres = sim.particles.spheres();
    let path = folder.path("packing.csv")?;
    write_packing(&path, &spheres).map_err(|e| Error::io(&path, e))?;
    let mut out = case.clone();
    out.spheres = spheres;
    out.settle = None;
    Ok(out)
}

/// Runs a case natively, writing the run folder's files; returns the trajectory and statistics.
pub fn run(case: &Case, folder: &RunFolder, threads: usize) -> Result<(Trajectory, RunStats)> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Run(format!("cannot start {threads} threads: {e}")))?;
    pool.install(|| run_in_pool(case, folder, threads))
}

fn run_in_pool(case: &Case, folder: &RunFolder, threads: usize) -> Result<(Trajectory, RunStats)> {
    folder.log(&format!("case {} ({})", case.name(), case.path.display()));
    folder.log(&format!("time step: {}", case.timestep.describe()));
    for note in &case.notes {
        folder.log(note);
    }
    let case = settle(case, folder)?;
    let mut sim = Simulation::new(&case);
    let mut rec = Recorder::new(&case, folder)?;
    let mut gas_rec = couple_gas(&case, folder, &mut sim)?;
    sim.measure_dissipation_every = rec.series_every();
    let start = Instant::now();
    sim.prepare();
    let out0 = Instant::now();
    rec.record(&mut sim, false)?;
    record_gas(&mut gas_rec, &sim, false)?;
    let mut output_time = out0.elapsed().as_secs_f64();
    folder.log(&format!(
        "running {} particles, {} walls, {} steps of {:e} s on {threads} thread(s)",
        sim.particles.len(),
        sim.walls.len(),
        case.steps,
        case.dt
    ));
    let mut progress = Progress::new("run", case.steps);
    for k in 0..case.steps {
        sim.step();
        let t = Instant::now();
        rec.record(&mut sim, k + 1 == case.steps)?;
        record_gas(&mut gas_rec, &sim, k + 1 == case.steps)?;
        output_time += t.elapsed().as_secs_f64();
        if (k + 1) % 256 == 0 {
            progress.set(k + 1);
            check_state(&sim)?;
        }
    }
    progress.finish();
    check_state(&sim)?;
    let wall_time = start.elapsed().as_secs_f64();
    sim.timers.output = output_time;
    let traj = rec.finish(&sim)?;
    if let (Some(r), Some(g)) = (gas_rec, sim.coupling.gas()) {
        r.finish(g)?;
    }
    let t = sim.timers;
    let steps = case.steps;
    let stats = RunStats {
        particles: sim.particles.len(),
        steps,
        dt: case.dt,
        wall_time_s: wall_time,
        particle_steps_per_s: sim.particles.len() as f64 * steps as f64 / wall_time.max(1e-12),
        stages: [
            ("neighbour".into(), t.neighbour),
            ("contacts".into(), t.contacts),
            ("walls".into(), t.walls),
            ("integration".into(), t.integration),
            ("output".into(), t.output),
        ],
        neighbour_builds: sim.counts.builds,
        threads,
    };
    folder.log(&format!(
        "done: {} steps in {:.3} s, {:.4e} particle-steps/s, {} neighbour builds",
        steps, wall_time, stats.particle_steps_per_s, stats.neighbour_builds
    ));
    for (name, secs) in &stats.stages {
        folder.log(&format!(
            "  {name:<12} {secs:>9.3} s  {:>5.1} %",
            100.0 * secs / wall_time.max(1e-12)
        ));
    }
    Ok((traj, stats))
}

/// Stops a run whose state is no longer physical, naming the particle and the likely cause.
fn check_state(sim: &Simulation) -> Result<()> {
    let p = &sim.particles;
    for i in 0..p.len() {
        let bad = p.pos[i]
            .iter()
            .chain(p.vel[i].iter())
            .any(|x| !x.is_finite());
        if bad {
            return Err(Error::Run(format!(
                "particle {} has a non-finite position or velocity at step {} (t = {:e} s): \
                 the time step is probably too large for the stiffness",
                p.id[i], sim.step, sim.time
            )));
        }
    }
    Ok(())
}

/// Gives `sim` the case's gas phase, if it has one (issue 7), and returns its recorder.
fn couple_gas<'a>(
    case: &Case,
    folder: &'a RunFolder,
    sim: &mut Simulation,
) -> Result<Option<GasRecorder<'a>>> {
    let Some(gas) = &case.file.gas else {
        return Ok(None);
    };
    folder.log(&format!(
        "gas: {:?} cells of {:?} m from {:?}, ρ = {} kg/m³, μ = {} Pa·s, drag {:?}, voidage {:?}, \
         advanced every {} particle step(s)",
        gas.cells,
        gas.cell_size,
        gas.origin,
        gas.density,
        gas.viscosity,
        gas.drag,
        gas.voidage,
        gas.coupling_interval.unwrap_or(1)
    ));
    sim.coupling = Box::new(GasPhase::new(gas, case.dt, case.gravity));
    Ok(Some(GasRecorder::new(case, folder)?))
}

/// Records the gas when there is one.
fn record_gas(rec: &mut Option<GasRecorder>, sim: &Simulation, last: bool) -> Result<()> {
    if let (Some(r), Some(g)) = (rec.as_mut(), sim.coupling.gas()) {
        r.record(g, sim.step, sim.time, last)?;
    }
    Ok(())
}
