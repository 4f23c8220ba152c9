//! Guards of a native run: they stop a run whose state has stopped being physical, with a message
//! naming the particle, the step, the time and the likely cause, and keep the last good state.
//!
//! - **Non-finite values.** Every [`CHECK_EVERY`] steps each particle's position, velocity,
//!   spin, force and torque must be finite; a neighbour list rebuild checks the positions too
//!   (an infinite one would stall the cell grid).
//! - **The domain.** A particle's centre must stay in the box around the initial particles and
//!   the walls at t = 0 (as `walls/*.stl` draws them; a rotating wall's whole sweep), enlarged on
//!   every side by the box's largest side (at least 10 particle diameters), plus the distance the
//!   fastest initial particle (and twice the fastest wall) covers in the run's duration, plus a
//!   free fall ½|g|T². What a particle can reach with the energy it was given stays inside; one
//!   escaping through an open side or a gap, or shot out by an unstable step, leaves. Checked at
//!   every rebuild (a particle that leaves moves far, so it triggers one) and every
//!   [`CHECK_EVERY`] steps.
//! - **Overlap.** A contact overlapping by more than [`Limits::max_overlap`] of the smaller
//!   radius (default [`DEFAULT_MAX_OVERLAP`]) stops the run at that step: the force passes
//!   compare every contact's overlap with the limit (one comparison each).
//! - **Kinetic energy.** Without an energy source the kinetic energy cannot exceed what the run
//!   started with (kinetic and elastic) plus the potential energy released plus the work of
//!   moving walls (bounded by Σ|P|Δt over the steps, P the power of each wall's load). The
//!   guard stops a run whose kinetic energy exceeds [`ENERGY_FACTOR`] times that: an unstable
//!   time step makes it grow geometrically, so the factor costs a few steps of detection and
//!   leaves room for the integrator's own error. The largest release so far is used, so a
//!   particle back at its starting height is not held to zero. Checked on every series row
//!   (the recorder computes the energies anyway) and every [`CHECK_EVERY`] steps; not with a
//!   gas phase, whose drag is a source this bound does not count.

use super::sim::{Alarm, Simulation, Touching};
use crate::case::Case;
use crate::geometry::walls::WallMotion;
use crate::geometry::Vec3;
use crate::io::checkpoint::GuardState;
use crate::io::frame::{Frame, State};
use crate::particles::Particles;

/// Steps between the checks that scan every particle.
pub const CHECK_EVERY: u64 = 256;
/// The default largest overlap, as a fraction of the smaller radius. A quarter of the radius is
/// far beyond what a well-posed case reaches (1–10 %; the hopper case's design impact reaches
/// 14 %) and still short of where the contact geometry stops meaning anything.
pub const DEFAULT_MAX_OVERLAP: f64 = 0.25;
/// How far the kinetic energy may exceed the energy available before the run stops.
pub const ENERGY_FACTOR: f64 = 10.0;

/// What the guards allow.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// The largest overlap of a contact, as a fraction of the smaller radius.
    pub max_overlap: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_overlap: DEFAULT_MAX_OVERLAP,
        }
    }
}

/// The guards of one run (or one settling).
pub struct Guard {
    state: GuardState,
    limits: Limits,
    dt: f64,
    collision_time: f64,
    controlling: String,
    wall_names: Vec<String>,
    energy_checked: bool,
    good: Kept,
    good_step: u64,
    good_time: f64,
}

/// The last state that passed every check: what its snapshot needs, in the particle store's
/// order (sorted by id only when a run stops). Each check copies into the same arrays, so
/// keeping it costs one allocation per quantity in the whole run, and never a second copy of
/// the store beside the first.
#[derive(Default)]
struct Kept {
    id: Vec<u64>,
    material: Vec<u32>,
    radius: Vec<f64>,
    pos: Vec<[f64; 3]>,
    vel: Vec<[f64; 3]>,
    omega: Vec<[f64; 3]>,
}

impl Kept {
    fn keep(&mut self, p: &Particles) {
        self.id.clone_from(&p.id);
        self.material.clone_from(&p.material);
        self.radius.clone_from(&p.radius);
        self.pos.clone_from(&p.pos);
        self.vel.clone_from(&p.vel);
        self.omega.clone_from(&p.omega);
    }

    fn frame(&self, step: u64, time: f64) -> Frame {
        let state = State {
            id: &self.id,
            material: &self.material,
            radius: &self.radius,
            position: &self.pos,
            velocity: &self.vel,
            spin: &self.omega,
        };
        Frame::of_state(&state, step, time)
    }
}

/// Why a run was stopped, and the last state that passed every check.
pub struct Stop {
    /// The message: the particle, the step, the time and the likely cause.
    pub message: String,
    /// The last good state, sorted by id.
    pub last_good: Box<Frame>,
}

/// The box particles must stay in (see the module doc), for a run of `duration` seconds.
pub fn domain(case: &Case, duration: f64) -> [[f64; 3]; 2] {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut grow = |p: [f64; 3], r: f64| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] - r);
            hi[k] = hi[k].max(p[k] + r);
        }
    };
    for s in &case.spheres {
        grow(s.position, s.radius);
    }
    let (centre, extent) = case.spread();
    for w in &case.walls {
        let points = w
            .surface_triangles(0.0, &centre, extent)
            .into_iter()
            .flatten();
        match &w.motion {
            WallMotion::Rotate { origin, .. } => {
                let r = points.map(|p| (p - origin).norm()).fold(0.0, f64::max);
                grow([origin.x, origin.y, origin.z], r);
            }
            _ => points.for_each(|p| grow([p.x, p.y, p.z], 0.0)),
        }
    }
    if case.spheres.is_empty() && case.walls.is_empty() {
        return [[0.0; 3]; 2];
    }
    let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let dmax = case
        .spheres
        .iter()
        .map(|s| 2.0 * s.radius)
        .fold(0.0, f64::max);
    let norm = |v: &[f64; 3]| Vec3::from(*v).norm();
    let vmax = case
        .spheres
        .iter()
        .map(|s| norm(&s.velocity))
        .fold(0.0, f64::max);
    let wmax = case
        .walls
        .iter()
        .map(|w| w.max_surface_speed(&case.spheres))
        .fold(0.0, f64::max);
    let g = norm(&case.gravity);
    let margin =
        size.max(10.0 * dmax) + (vmax + 2.0 * wmax) * duration + 0.5 * g * duration * duration;
    [lo.map(|x| x - margin), hi.map(|x| x + margin)]
}

impl Guard {
    /// Guards for a run of `duration` seconds of `case`, in a fresh simulation: sets the
    /// simulation's overlap limit and domain. Call [`Guard::start`] once its forces are
    /// evaluated.
    pub fn new(case: &Case, sim: &mut Simulation, limits: Limits, duration: f64) -> Guard {
        let state = GuardState {
            domain: domain(case, duration),
            ..GuardState::default()
        };
        Guard::resume(case, sim, limits, state)
    }

    /// Guards that go on from a checkpoint's state.
    pub fn resume(case: &Case, sim: &mut Simulation, limits: Limits, state: GuardState) -> Guard {
        sim.overlap_limit = limits.max_overlap;
        sim.domain = Some(state.domain);
        let mut good = Kept::default();
        good.keep(&sim.particles);
        Guard {
            state,
            limits,
            dt: case.dt,
            collision_time: case.timestep.collision_time,
            controlling: case.timestep.controlling.clone(),
            wall_names: case.walls.iter().map(|w| w.name.clone()).collect(),
            energy_checked: sim.coupling.gas().is_none(),
            good,
            good_step: sim.step,
            good_time: sim.time,
        }
    }

    /// Checks the starting state (its forces evaluated, so the contacts known) and takes the
    /// energies the run starts with.
    pub fn start(&mut self, sim: &Simulation) -> Result<(), Stop> {
        self.check_alarm(sim)?;
        self.scan(sim)?;
        let e = sim.energies();
        self.state.initial_energy = e[0] + e[1] + sim.elastic_energy();
        self.state.potential0 = e[2];
        self.state.max_released = 0.0;
        self.state.wall_work = 0.0;
        self.keep_good(sim);
        Ok(())
    }

    /// What a checkpoint keeps.
    pub fn state(&self) -> GuardState {
        self.state
    }

    /// An alarm from the force passes or a rebuild.
    pub fn check_alarm(&self, sim: &Simulation) -> Result<(), Stop> {
        match sim.alarm() {
            Some(a) => Err(self.stop(self.alarm_message(sim, a))),
            None => Ok(()),
        }
    }

    /// After every step: an alarm, and the work the walls did in the step.
    pub fn after_step(&mut self, sim: &Simulation) -> Result<(), Stop> {
        self.check_alarm(sim)?;
        for (w, load) in sim.walls.iter().zip(&sim.wall_loads) {
            let power = match &w.motion {
                WallMotion::Fixed => 0.0,
                WallMotion::Translate { velocity } => (Vec3::from(load.force).dot(velocity)).abs(),
                WallMotion::Rotate { axis, omega, .. } => {
                    (Vec3::from(load.torque).dot(axis) * omega).abs()
                }
            };
            self.state.wall_work += power * self.dt;
        }
        Ok(())
    }

    /// The energy check, with energies the caller has (translational, rotational, potential).
    pub fn check_energy(&mut self, sim: &Simulation, e: [f64; 3]) -> Result<(), Stop> {
        let kinetic = e[0] + e[1];
        if !kinetic.is_finite() || !e[2].is_finite() {
            // Name the particle whose values broke; finite values can still overflow the sum.
            self.scan(sim)?;
        } else if !self.energy_checked {
            return Ok(());
        }
        self.state.max_released = self.state.max_released.max(self.state.potential0 - e[2]);
        let available = self.state.initial_energy + self.state.max_released + self.state.wall_work;
        if kinetic.is_nan() || kinetic > ENERGY_FACTOR * available {
            let (id, speed) = fastest(&sim.particles);
            return Err(self.stop(format!(
                "the kinetic energy, {kinetic:.4e} J at step {} (t = {:e} s), exceeds \
                     {ENERGY_FACTOR} × the energy the particles can have been given \
                     ({available:.4e} J: initial kinetic and elastic energy, potential energy \
                     released, work of moving walls): it grows without a source; the fastest \
                     particle is {id}, at {speed:.4e} m/s. Likely cause: {}",
                sim.step,
                sim.time,
                self.dt_cause()
            )));
        }
        Ok(())
    }

    /// The full check (every [`CHECK_EVERY`] steps): finite values, the domain, the energy;
    /// a state that passes becomes the last good one.
    pub fn check(&mut self, sim: &Simulation) -> Result<(), Stop> {
        self.scan(sim)?;
        self.check_energy(sim, sim.energies())?;
        self.keep_good(sim);
        Ok(())
    }

    /// Every particle's values are finite and its centre inside the domain.
    fn scan(&self, sim: &Simulation) -> Result<(), Stop> {
        let p = &sim.particles;
        let [lo, hi] = self.state.domain;
        for i in 0..p.len() {
            let quantities = [
                ("position", &p.pos[i]),
                ("velocity", &p.vel[i]),
                ("spin", &p.omega[i]),
                ("force", &p.force[i]),
                ("torque", &p.torque[i]),
            ];
            if let Some((what, _)) = quantities
                .iter()
                .find(|(_, v)| !v.iter().all(|x| x.is_finite()))
            {
                let m = self.non_finite(sim, p.id[i], what);
                return Err(self.stop(m));
            }
            let x = p.pos[i];
            if (0..3).any(|k| x[k] < lo[k] || x[k] > hi[k]) {
                let m = self.left_domain(sim, p.id[i], x);
                return Err(self.stop(m));
            }
        }
        Ok(())
    }

    fn keep_good(&mut self, sim: &Simulation) {
        self.good.keep(&sim.particles);
        self.good_step = sim.step;
        self.good_time = sim.time;
    }

    fn stop(&self, message: String) -> Stop {
        Stop {
            message,
            last_good: Box::new(self.good.frame(self.good_step, self.good_time)),
        }
    }

    /// The time step against the collision time, and whether it is above the t_c/10 a case
    /// may only have with `allow_large_dt`: the likely causes are ordered by it.
    fn timestep(&self) -> (bool, String) {
        let ratio = self.collision_time / self.dt;
        let text = format!(
            "dt = {:.4e} s = t_c/{ratio:.3}, t_c = {:.4e} s from {}",
            self.dt, self.collision_time, self.controlling
        );
        (ratio < 10.0, text)
    }

    /// "the time step is too large …", with the numbers.
    fn dt_cause(&self) -> String {
        let (large, text) = self.timestep();
        if large {
            format!("the time step is too large for the stiffness ({text})")
        } else {
            format!(
                "the time step is too large for the stiffness ({text}; a dense packing, with \
                 many contacts a particle, needs less than t_c/10)"
            )
        }
    }

    fn non_finite(&self, sim: &Simulation, id: u64, what: &str) -> String {
        let (large, text) = self.timestep();
        let cause = if large {
            self.dt_cause()
        } else {
            format!(
                "input the checks let through, such as two particles at one centre or a \
                 stiffness far from the others (the time step, {text}, is within t_c/10)"
            )
        };
        format!(
            "particle {id} has a non-finite {what} at step {} (t = {:e} s). Likely cause: {cause}",
            sim.step, sim.time
        )
    }

    fn left_domain(&self, sim: &Simulation, id: u64, x: [f64; 3]) -> String {
        let [lo, hi] = self.state.domain;
        let speed = sim
            .index_of(id)
            .map_or(f64::NAN, |i| Vec3::from(sim.particles.vel[i]).norm());
        format!(
            "particle {id} left the domain at step {} (t = {:e} s): its centre is at {x:?} \
             moving at {speed:.4e} m/s, outside {lo:?} – {hi:?} (the box around the initial \
             particles and the walls, enlarged by its size and by how far the initial speeds and \
             gravity carry a particle in the run). Likely cause: {}",
            sim.step,
            sim.time,
            match self.timestep() {
                (true, _) => format!(
                    "{}, which shot it out; or a particle escaping the walls (an open side, a \
                     gap between walls or in a mesh, a wall removed)",
                    self.dt_cause()
                ),
                (false, text) => format!(
                    "a particle escaping the walls (an open side, a gap between walls or in a \
                     mesh, a wall removed); not the time step ({text}, within t_c/10)"
                ),
            }
        )
    }

    fn alarm_message(&self, sim: &Simulation, a: Alarm) -> String {
        match a {
            Alarm::NonFinite { id } => self.non_finite(sim, id, "position"),
            Alarm::LeftDomain { id, position } => self.left_domain(sim, id, position),
            Alarm::Overlap {
                id,
                other,
                fraction,
            } => {
                let what = match other {
                    Touching::Particle(j) => format!("particles {id} and {j} overlap"),
                    Touching::Wall(w) => format!(
                        "particle {id} overlaps wall {:?}",
                        self.wall_names.get(w as usize).map_or("?", String::as_str)
                    ),
                };
                let soft = "the stiffness is too low for the load or the impact speed (k_n, or E \
                            for Hertz)";
                let cause = match self.timestep() {
                    (true, _) => format!("{}; or {soft}", self.dt_cause()),
                    (false, text) => format!("{soft}; not the time step ({text}, within t_c/10)"),
                };
                format!(
                    "{what} by {:.2} % of the smaller radius at step {} (t = {:e} s), more than \
                     the {:.2} % allowed (demx run --max-overlap). Likely cause: {cause}",
                    100.0 * fraction,
                    sim.step,
                    sim.time,
                    100.0 * self.limits.max_overlap,
                )
            }
        }
    }
}

/// The fastest particle: (id, speed).
fn fastest(p: &Particles) -> (u64, f64) {
    (0..p.len())
        .map(|i| (p.id[i], Vec3::from(p.vel[i]).norm()))
        .fold((0, f64::NEG_INFINITY), |a, b| if b.1 > a.1 { b } else { a })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::InitialSphere;

    #[test]
    fn the_kept_state_gives_the_snapshot_of_the_store_it_copied() {
        let sphere = |id: u64, x: f64| InitialSphere {
            id,
            material: (id % 2) as u32,
            radius: 0.001 * id as f64,
            position: [x, -x, 2.0 * x],
            velocity: [x, 0.5, -x],
            spin: [0.0, x, 1.0],
        };
        // The store's order is not the ids'.
        let mut p = Particles::new(
            &[sphere(9, 0.3), sphere(2, 0.1), sphere(5, 0.2)],
            &[1.0, 2.0],
        );
        let mut kept = Kept::default();
        kept.keep(&p);
        assert_eq!(kept.frame(7, 0.5), Frame::of_particles(&p, 7, 0.5));
        // A later copy into the same arrays replaces the first, whatever moved.
        p.pos[1] = [4.0, 5.0, 6.0];
        p.permute(&[2, 0, 1]);
        kept.keep(&p);
        let f = kept.frame(8, 0.6);
        assert_eq!(f, Frame::of_particles(&p, 8, 0.6));
        assert_eq!(f.id, [2, 5, 9]);
        assert_eq!(f.position[0], [4.0, 5.0, 6.0]);
    }
}
