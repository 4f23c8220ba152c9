//! The native engine: demx's own DEM solver for spheres (the seed's particle model).
//!
//! `run` drives a [`sim::Simulation`] through a case: settling first when the case asks for it,
//! then the run, recording the time series, probes, snapshots and wall loads into the run folder
//! and into the common [`Trajectory`]. [`guard`] stops a run whose state stops being physical;
//! with `output.checkpoint_interval` the run writes checkpoints ([`crate::io::checkpoint`]) that
//! `demx run --resume` continues from, bitwise as if the run had never stopped.

mod edge_carry;
pub mod guard;
mod integrate;
mod law;
mod measure;
pub mod neighbor;
mod pair_contacts;
mod pair_pass;
pub mod record;
pub mod sim;
mod wall_contacts;

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::case::{Case, Settle};
use crate::error::{Error, Result};
use crate::fluid::record::{GasMetrics, GasRecorder};
use crate::fluid::GasPhase;
use crate::geometry::walls::WallMotion;
use crate::io::checkpoint::{self, Checkpoint};
use crate::io::packing::write_packing;
use crate::io::snapshot::write_snapshot;
use crate::particles::Particles;
use crate::progress::Progress;
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;
use guard::{Guard, Limits, Stop, CHECK_EVERY};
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
    /// The checkpoint step this process resumed from (its wall time and speed cover the steps
    /// after it).
    pub resumed_from_step: Option<u64>,
    /// The gas phase's metrics, when the case has one (`metrics.json` carries them as `gas`).
    #[serde(skip)]
    pub gas: Option<crate::fluid::record::GasMetrics>,
    /// Wall-clock time in the gas phase and its coupling, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gas_wall_time_s: Option<f64>,
}

/// How a native run is run, beyond what the case says.
#[derive(Clone, Copy, Debug)]
pub struct RunOptions {
    /// Threads.
    pub threads: usize,
    /// What the guards allow.
    pub limits: Limits,
    /// Continue from the newest checkpoint in the run folder.
    pub resume: bool,
}

impl RunOptions {
    /// A fresh run on `threads` threads with the default guards.
    pub fn new(threads: usize) -> RunOptions {
        RunOptions {
            threads,
            limits: Limits::default(),
            resume: false,
        }
    }
}

/// Where a run folder keeps its checkpoints.
pub fn checkpoint_dir(dir: &Path) -> PathBuf {
    dir.join("checkpoints")
}

/// The case file the run in `dir` was started with, from its newest checkpoint.
pub fn checkpointed_case(dir: &Path) -> Result<PathBuf> {
    let (_, c) = checkpoint::latest(&checkpoint_dir(dir))
        .map_err(|e| Error::Run(format!("cannot resume: {e}")))?;
    Ok(PathBuf::from(c.case_path))
}

/// Writes the last state that passed the guards as `snapshots/NAME_STEP.h5` and returns the
/// run's error: the guard's message and where that state is.
fn stopped(folder: &RunFolder, stop: Stop, name: &str) -> Error {
    let Stop { message, last_good } = stop;
    let kept = folder
        .path(&format!("snapshots/{name}_{:09}.h5", last_good.step))
        .and_then(|p| {
            write_snapshot(&p, &last_good)
                .map(|()| p)
                .map_err(|e| Error::Run(e.to_string()))
        });
    match kept {
        Ok(p) => Error::Run(format!(
            "{message}. The last state that passed every check (step {}, t = {:e} s) is in {}",
            last_good.step,
            last_good.time,
            p.display()
        )),
        Err(e) => Error::Run(format!(
            "{message}. The last good state could not be kept: {e}"
        )),
    }
}

/// Settles the case's inserted particles under gravity until their kinetic energy per particle
/// falls below the threshold (or the time limit passes), and returns the case starting from the
/// settled packing.
pub fn settle(case: &Case, folder: &RunFolder) -> Result<Case> {
    settle_with(case, folder, Limits::default())
}

/// [`settle`] under the given guard limits.
pub fn settle_with(case: &Case, folder: &RunFolder, limits: Limits) -> Result<Case> {
    settle_for(case, folder, limits, fall_time(case))
}

/// [`settle`] for particles that start at rest at most `drop` metres above where they come to
/// rest (a stack of settled layers, each copy a little above the one below), not a whole
/// packing's height: settling then runs at least the free fall through `drop`.
pub fn settle_dropped(case: &Case, folder: &RunFolder, drop: f64) -> Result<Case> {
    settle_for(case, folder, Limits::default(), free_fall(case, drop))
}

/// [`settle`] under the given guard limits, for at least `min_time` seconds.
fn settle_for(case: &Case, folder: &RunFolder, limits: Limits, min_time: f64) -> Result<Case> {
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
    let mut guard = Guard::new(case, &mut sim, limits, st.max_time);
    sim.prepare();
    guard
        .start(&sim)
        .map_err(|s| stopped(folder, s, "last_good_settle"))?;
    let n = sim.particles.len().max(1) as f64;
    let steps = (st.max_time / case.dt).ceil() as u64;
    let check = ((1e-3 / case.dt).round() as u64).max(1);
    let stop = SettleStop::new(st, case.gravity, check as f64 * case.dt);
    folder.log(&format!(
        "settling {} particles: until kinetic energy < {:e} J per particle{}, at most {} s",
        sim.particles.len(),
        st.kinetic_energy_per_particle,
        stop.describe(),
        st.max_time
    ));
    let mut progress = Progress::new("settle", steps, folder);
    let mut settled = false;
    let mut tops = Vec::new();
    let name = "last_good_settle";
    for k in 0..steps {
        sim.step();
        guard
            .after_step(&sim)
            .map_err(|s| stopped(folder, s, name))?;
        if (k + 1) % CHECK_EVERY == 0 {
            guard.check(&sim).map_err(|s| stopped(folder, s, name))?;
        }
        if (k + 1) % check == 0 {
            let e = sim.energies();
            guard
                .check_energy(&sim, e)
                .map_err(|s| stopped(folder, s, name))?;
            progress.set(k + 1);
            if let Some(top) = stop.top(&sim.particles) {
                tops.push(top);
            }
            if sim.time >= min_time
                && (e[0] + e[1]) / n < st.kinetic_energy_per_particle
                && stop.met(&sim.particles, &tops)
            {
                settled = true;
                break;
            }
        }
    }
    guard.check(&sim).map_err(|s| stopped(folder, s, name))?;
    progress.finish();
    let e = sim.energies();
    folder.log(&format!(
        "settling {} after {:.4} s: kinetic energy {:.3e} J per particle{}",
        if settled {
            "done"
        } else {
            "stopped at max_time"
        },
        sim.time,
        (e[0] + e[1]) / n,
        stop.state(&sim.particles, &tops)
    ));
    settled_case(case, folder, &sim)
}

/// The least time settling runs: the free fall through the packing's height plus a collision.
fn fall_time(case: &Case) -> f64 {
    // Particles inserted at rest start below any threshold: do not stop before they have had
    // the time to fall through the packing's height (along −g).
    let Some(up) = crate::case::up(case.gravity) else {
        return 0.0;
    };
    let height = |p: &[f64; 3]| p[0] * up[0] + p[1] * up[1] + p[2] * up[2];
    let (lo, hi) = case
        .spheres
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(height(&s.position)), b.max(height(&s.position)))
        });
    if hi > lo {
        free_fall(case, hi - lo)
    } else {
        0.0
    }
}

/// The time of a free fall from rest through `height` under the case's gravity, plus a
/// collision (0 without gravity).
fn free_fall(case: &Case, height: f64) -> f64 {
    let gv = case.gravity;
    let g = (gv[0] * gv[0] + gv[1] * gv[1] + gv[2] * gv[2]).sqrt();
    if g == 0.0 {
        return 0.0;
    }
    (2.0 * height / g).sqrt() + case.timestep.collision_time
}

/// Writes the settled packing as `packing.csv` and returns the case starting from it.
fn settled_case(case: &Case, folder: &RunFolder, sim: &Simulation) -> Result<Case> {
    let spheres = sim.particles.spheres();
    let path = folder.path("packing.csv")?;
    write_packing(&path, &spheres).map_err(|e| Error::io(&path, e))?;
    let mut out = case.clone();
    out.spheres = spheres;
    out.settle = None;
    Ok(out)
}

/// The opt-in criteria that settling must also meet (`max_speed`, `height_change` over
/// `height_window` of [`Settle`]): a mean kinetic energy lets a few particles still fall onto
/// the bed, which then stands too high. Without them settling ends as it always has.
struct SettleStop {
    max_speed: Option<f64>,
    /// The bed top's largest change, m, and the checks it is measured over.
    height: Option<(f64, usize)>,
    /// The unit vector against gravity (+z without gravity).
    up: [f64; 3],
}

impl SettleStop {
    /// The criteria of `st`, checked every `interval` s of settling.
    fn new(st: &Settle, gravity: [f64; 3], interval: f64) -> SettleStop {
        let up = crate::case::up(gravity).unwrap_or([0.0, 0.0, 1.0]);
        SettleStop {
            max_speed: st.max_speed,
            height: st
                .height_change
                .zip(st.height_window)
                .map(|(dh, w)| (dh, ((w / interval).round() as usize).max(1))),
            up,
        }
    }

    /// The criteria for the run log's first line.
    fn describe(&self) -> String {
        let mut out = String::new();
        if let Some(v) = self.max_speed {
            out += &format!(", the fastest particle < {v:e} m/s");
        }
        if let Some((dh, k)) = self.height {
            out += &format!(", the bed top moving < {dh:e} m over {k} checks");
        }
        out
    }

    /// The bed top: the 95th percentile of the particle tops along `up`, m; `None` without the
    /// height criterion (which alone uses it) or particles.
    fn top(&self, p: &Particles) -> Option<f64> {
        if self.height.is_none() || p.is_empty() {
            return None;
        }
        let u = self.up;
        let mut tops: Vec<f64> = (0..p.len())
            .map(|i| p.pos[i][0] * u[0] + p.pos[i][1] * u[1] + p.pos[i][2] * u[2] + p.radius[i])
            .collect();
        tops.sort_by(f64::total_cmp);
        Some(tops[(tops.len() - 1) * 95 / 100])
    }

    /// The largest particle speed, m/s.
    fn fastest(p: &Particles) -> f64 {
        p.vel
            .iter()
            .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
            .fold(0.0, f64::max)
    }

    /// The bed top's largest departure from its last value over the window, m, or `None`
    /// while fewer checks than the window have been made.
    fn top_change(&self, tops: &[f64]) -> Option<f64> {
        let (_, k) = self.height?;
        let last = *tops.last()?;
        (tops.len() > k).then(|| {
            tops[tops.len() - 1 - k..]
                .iter()
                .map(|t| (t - last).abs())
                .fold(0.0, f64::max)
        })
    }

    /// Whether the criteria hold, `tops` the bed tops of every check so far.
    fn met(&self, p: &Particles, tops: &[f64]) -> bool {
        let slow = self.max_speed.is_none_or(|v| Self::fastest(p) < v);
        let still = match self.height {
            None => true,
            Some((dh, _)) => self.top_change(tops).is_some_and(|c| c < dh),
        };
        slow && still
    }

    /// The state of the criteria for the run log's last line: each one's value, and whether it
    /// was met (settling ends once all are).
    fn state(&self, p: &Particles, tops: &[f64]) -> String {
        let met = |ok: bool| if ok { "met" } else { "NOT met" };
        let mut out = String::new();
        if let Some(v) = self.max_speed {
            let fastest = Self::fastest(p);
            out += &format!(
                ", the fastest particle at {fastest:.3e} m/s (< {v:e}: {})",
                met(fastest < v)
            );
        }
        if let Some((dh, _)) = self.height {
            match self.top_change(tops) {
                Some(c) => {
                    out += &format!(
                        ", the bed top at {:.6} m moved {c:.3e} m over the window (< {dh:e}: {})",
                        tops.last().copied().unwrap_or(0.0),
                        met(c < dh)
                    )
                }
                None => out += ", the bed top not yet watched over a whole window (NOT met)",
            }
        }
        out
    }
}

/// Runs a case natively, writing the run folder's files; returns the trajectory and statistics.
pub fn run(case: &Case, folder: &RunFolder, threads: usize) -> Result<(Trajectory, RunStats)> {
    run_with(case, folder, &RunOptions::new(threads))
}

/// [`run`] with options: guard limits, or a resume from the run folder's newest checkpoint.
pub fn run_with(
    case: &Case,
    folder: &RunFolder,
    opts: &RunOptions,
) -> Result<(Trajectory, RunStats)> {
    let threads = opts.threads;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Run(format!("cannot start {threads} threads: {e}")))?;
    pool.install(|| run_in_pool(case, folder, opts))
}

/// The newest checkpoint of the run folder, refused unless it was written for this very case.
fn load_checkpoint(case: &Case, folder: &RunFolder) -> Result<Checkpoint> {
    let (path, c) = checkpoint::latest(&checkpoint_dir(&folder.dir))
        .map_err(|e| Error::Run(format!("cannot resume: {e}")))?;
    if c.case_text != case.source {
        let (old, new) = (c.case_text.lines(), case.source.lines());
        let line = old
            .clone()
            .zip(new.clone())
            .take_while(|(a, b)| a == b)
            .count()
            + 1;
        return Err(Error::input(
            &case.path,
            "case",
            format!(
                "is not the case the run in {} was started with ({} holds {} from {}; this file \
                 is {}, differing from line {line}): resume with that case file unchanged, or \
                 start a new run in another folder",
                folder.dir.display(),
                path.display(),
                checkpoint::fingerprint(&c.case_text),
                c.case_path,
                checkpoint::fingerprint(&case.source)
            ),
        ));
    }
    if c.dt.to_bits() != case.dt.to_bits() {
        return Err(Error::Run(format!(
            "cannot resume: {} was written with dt = {:e} s, this build derives {:e} s from the \
             same case; resume with the demx that started the run",
            path.display(),
            c.dt,
            case.dt
        )));
    }
    // Temporaries of writes the stopped process did not finish are garbage now (the lock says
    // no other process writes here).
    for sub in ["", "snapshots", "vtk", "checkpoints"] {
        let Ok(entries) = std::fs::read_dir(folder.dir.join(sub)) else {
            continue;
        };
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') && name.contains(".tmp-") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
    // The folder's case.toml is the run's own: a hand edit there must not pass for the case
    // the run goes on with. The status says the run goes on (src/run_folder.rs).
    folder.write("case.toml", c.case_text.as_bytes())?;
    folder.set_status("running")?;
    folder.log(&format!(
        "resuming from {} (step {}, t = {:e} s)",
        path.display(),
        c.sim.step,
        c.sim.time
    ));
    Ok(c)
}

/// Writes a checkpoint of the run at its current step, keeping the newest two.
fn write_checkpoint(
    case: &Case,
    folder: &RunFolder,
    sim: &Simulation,
    rec: &mut Recorder,
    guard: &Guard,
) -> Result<()> {
    let (series, snapshots) = rec.sync()?;
    let case_path = std::path::absolute(&case.path).unwrap_or_else(|_| case.path.clone());
    let c = Checkpoint {
        dt: case.dt,
        case_path: case_path.to_string_lossy().into_owned(),
        case_text: case.source.clone(),
        sim: sim.state(),
        guard: guard.state(),
        series,
        snapshots,
    };
    let dir = checkpoint_dir(&folder.dir);
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let p = dir.join(checkpoint::file_name(sim.step));
    checkpoint::write_checkpoint(&p, &c).map_err(|e| {
        Error::Run(format!(
            "writing a checkpoint: {}",
            checkpoint::describe(&e)
        ))
    })?;
    checkpoint::prune(&dir).map_err(|e| Error::io(&dir, e))
}

/// Runs the case (after settling it, or from the run folder's checkpoint) on the current rayon
/// pool of `opts.threads` threads.
fn run_in_pool(
    case: &Case,
    folder: &RunFolder,
    opts: &RunOptions,
) -> Result<(Trajectory, RunStats)> {
    let threads = opts.threads;
    log_case(case, folder);
    let resume = opts
        .resume
        .then(|| load_checkpoint(case, folder))
        .transpose()?;
    let settled;
    // The checkpoint holds the settled particles; a case that does not settle is run as it is,
    // not as a copy (its spheres would be a second store of the particles for the whole run).
    let case = if resume.is_some() || case.settle.is_none() {
        case
    } else {
        settled = settle_with(case, folder, opts.limits)?;
        &settled
    };
    let mut sim = Simulation::new(case);
    let mut rec = match &resume {
        Some(c) => Recorder::resume(case, folder, c)?,
        None => Recorder::new(case, folder)?,
    };
    let mut gas_rec = couple_gas(case, folder, &mut sim)?;
    sim.measure_dissipation_every = rec.series_every();
    let start = Instant::now();
    let mut output_time = 0.0;
    let mut guard = match &resume {
        Some(c) => resume_guard(case, opts, &mut sim, c)?,
        None => match start_fresh(case, opts, &mut sim, &mut rec, &mut gas_rec)? {
            Ok((guard, secs)) => {
                output_time += secs;
                guard
            }
            Err(s) => return Err(fail(folder, rec, &sim, s)),
        },
    };
    let first = sim.step;
    let checkpoint_every = checkpoint_every(case);
    log_running(case, folder, &sim, threads, checkpoint_every);
    let mut progress = Progress::new("run", case.steps, folder);
    progress.set(first);
    for k in first..case.steps {
        sim.step();
        if let Err(s) = guard.after_step(&sim) {
            return Err(fail(folder, rec, &sim, s));
        }
        let last = k + 1 == case.steps;
        let t = Instant::now();
        let energies = rec.record(&mut sim, last)?;
        record_gas(&mut gas_rec, &sim, last)?;
        output_time += t.elapsed().as_secs_f64();
        if let Err(s) = check_step(&mut guard, &sim, energies, k, last) {
            return Err(fail(folder, rec, &sim, s));
        }
        if (k + 1) % 256 == 0 {
            progress.set(k + 1);
        }
        if checkpoint_every.is_some_and(|n| (k + 1) % n == 0) && !last {
            let t = Instant::now();
            write_checkpoint(case, folder, &sim, &mut rec, &guard)?;
            output_time += t.elapsed().as_secs_f64();
        }
    }
    progress.finish();
    let wall_time = start.elapsed().as_secs_f64();
    sim.timers.output = output_time;
    let (traj, gas) = finish_outputs(&sim, rec, gas_rec)?;
    let stats = run_stats(case, &sim, threads, first, wall_time, resume.as_ref(), gas);
    log_stats(folder, &stats, case.steps - first);
    Ok((traj, stats))
}

/// Logs which case runs, with its time step and the notes case loading left.
fn log_case(case: &Case, folder: &RunFolder) {
    folder.log(&format!("case {} ({})", case.name(), case.path.display()));
    folder.log(&format!("time step: {}", case.timestep.describe()));
    for note in &case.notes {
        folder.log(note);
    }
}

/// The error of a run a guard stopped; the run keeps what was recorded: the files are finished
/// and renamed.
fn fail(folder: &RunFolder, rec: Recorder, sim: &Simulation, s: Stop) -> Error {
    let e = stopped(folder, s, "last_good");
    if let Err(f) = rec.finish(sim) {
        folder.log(&format!("finishing the outputs: {f}"));
    }
    e
}

/// Starts a run from step 0: its guard, started on the prepared simulation, and the time spent
/// recording the initial outputs, s; the guard's stop where the initial state fails it.
fn start_fresh(
    case: &Case,
    opts: &RunOptions,
    sim: &mut Simulation,
    rec: &mut Recorder,
    gas_rec: &mut Option<GasRecorder>,
) -> Result<std::result::Result<(Guard, f64), Stop>> {
    let duration = case.steps as f64 * case.dt;
    let mut guard = Guard::new(case, sim, opts.limits, duration);
    sim.prepare();
    if let Err(s) = guard.start(sim) {
        return Ok(Err(s));
    }
    let out0 = Instant::now();
    rec.record(sim, false)?;
    record_gas(gas_rec, sim, false)?;
    Ok(Ok((guard, out0.elapsed().as_secs_f64())))
}

/// Goes on from checkpoint `c`: the simulation restored to its state, and its guard.
fn resume_guard(
    case: &Case,
    opts: &RunOptions,
    sim: &mut Simulation,
    c: &Checkpoint,
) -> Result<Guard> {
    sim.restore(&c.sim)
        .map_err(|e| Error::Run(format!("cannot resume from the checkpoint: {e}")))?;
    Ok(Guard::resume(case, sim, opts.limits, c.guard))
}

/// The steps between checkpoints (`output.checkpoint_interval` in steps, at least 1), `None`
/// without checkpoints.
fn checkpoint_every(case: &Case) -> Option<u64> {
    let interval = case.file.output.checkpoint_interval;
    (interval > 0.0).then(|| ((interval / case.dt).round() as u64).max(1))
}

/// Logs what the run steps: particles, walls, steps, threads and the checkpoints it writes.
fn log_running(
    case: &Case,
    folder: &RunFolder,
    sim: &Simulation,
    threads: usize,
    checkpoint_every: Option<u64>,
) {
    folder.log(&format!(
        "running {} particles, {} walls, {} steps of {:e} s on {threads} thread(s){}",
        sim.particles.len(),
        sim.walls.len(),
        case.steps,
        case.dt,
        checkpoint_every.map_or(String::new(), |k| format!(
            ", a checkpoint every {k} steps in {}",
            checkpoint_dir(&folder.dir).display()
        ))
    ));
}

/// The guard's checks after step `k`: the energies where this step recorded them, the full
/// check every [`CHECK_EVERY`] steps and at the last.
fn check_step(
    guard: &mut Guard,
    sim: &Simulation,
    energies: Option<[f64; 3]>,
    k: u64,
    last: bool,
) -> std::result::Result<(), Stop> {
    match energies {
        Some(e) => guard.check_energy(sim, e),
        None => Ok(()),
    }
    .and_then(|()| {
        if (k + 1).is_multiple_of(CHECK_EVERY) || last {
            guard.check(sim)
        } else {
            Ok(())
        }
    })
}

/// Finishes the run's outputs: the trajectory, and the gas phase's metrics where it has one.
fn finish_outputs(
    sim: &Simulation,
    rec: Recorder,
    gas_rec: Option<GasRecorder>,
) -> Result<(Trajectory, Option<GasMetrics>)> {
    let traj = rec.finish(sim)?;
    let gas = match (gas_rec, sim.coupling.gas()) {
        (Some(r), Some(g)) => Some(r.finish(g)?),
        _ => None,
    };
    Ok((traj, gas))
}

/// The statistics of a finished run that stepped from step `first` (that of `resume`, where it
/// went on from a checkpoint) to the case's last in `wall_time` s.
fn run_stats(
    case: &Case,
    sim: &Simulation,
    threads: usize,
    first: u64,
    wall_time: f64,
    resume: Option<&Checkpoint>,
    gas: Option<GasMetrics>,
) -> RunStats {
    let gas_wall_time_s = sim.coupling.gas().map(|g| g.stats.wall_time);
    let t = sim.timers;
    let steps = case.steps;
    let stepped = steps - first;
    RunStats {
        particles: sim.particles.len(),
        steps,
        dt: case.dt,
        wall_time_s: wall_time,
        particle_steps_per_s: sim.particles.len() as f64 * stepped as f64 / wall_time.max(1e-12),
        stages: [
            ("neighbour".into(), t.neighbour),
            ("contacts".into(), t.contacts),
            ("walls".into(), t.walls),
            ("integration".into(), t.integration),
            ("output".into(), t.output),
        ],
        neighbour_builds: sim.counts.builds,
        threads,
        resumed_from_step: resume.map(|c| c.sim.step),
        gas,
        gas_wall_time_s,
    }
}

/// Logs the run's speed and the share of its wall time in each stage.
fn log_stats(folder: &RunFolder, stats: &RunStats, stepped: u64) {
    let wall_time = stats.wall_time_s;
    folder.log(&format!(
        "done: {} steps in {:.3} s, {:.4e} particle-steps/s, {} neighbour builds",
        stepped, wall_time, stats.particle_steps_per_s, stats.neighbour_builds
    ));
    for (name, secs) in &stats.stages {
        folder.log(&format!(
            "  {name:<12} {secs:>9.3} s  {:>5.1} %",
            100.0 * secs / wall_time.max(1e-12)
        ));
    }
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
        r.record(g, &sim.particles, sim.step, sim.time, last)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two glass spheres 20 mm apart along x at one height, under gravity `g`.
    fn pair_under(g: &str) -> Case {
        let toml = include_str!("../../../verification/cases/impact_plane_linear.toml")
            .replace("gravity = [0.0, 0.0, 0.0]", &format!("gravity = {g}"))
            .replace(
                "spheres = [{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0055], velocity = [0.0, 0.0, -1.0] }]",
                "spheres = [{ id = 1, radius = 0.005, position = [0.01, 0.0, 0.0055] }, { id = 2, radius = 0.005, position = [0.03, 0.0, 0.0055] }]",
            )
            .replace("materials = [\"glass\", \"steel\"]", "materials = [\"glass\", \"steel\"]\nkn = 1.0e4\nrestitution = 0.5\nfriction = 0.0\n\n[[interaction]]\nmaterials = [\"glass\", \"glass\"]");
        Case::from_str(std::path::Path::new("pair.toml"), &toml).unwrap()
    }

    #[test]
    fn settling_falls_through_the_packings_height_along_gravity() {
        // Side by side under gravity along −z: no height to fall through.
        assert_eq!(fall_time(&pair_under("[0.0, 0.0, -9.81]")), 0.0);
        // The same spheres under gravity along −x stand 20 mm apart in height.
        let c = pair_under("[-9.81, 0.0, 0.0]");
        let expected = (2.0 * 0.02f64 / 9.81).sqrt() + c.timestep.collision_time;
        assert!((fall_time(&c) - expected).abs() < 1e-15 * expected);
    }
}
