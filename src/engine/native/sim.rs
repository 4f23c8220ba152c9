//! The time loop of the native engine: a step is a short sequence of named stages over separate
//! state — the neighbour list's upkeep, the pair stage ([`PairContacts`]), the gather of the
//! shares, the wall stage ([`WallContacts`]), the gas coupling, and the integrator's kicks and
//! drift — each timed ([`Timers`]). Whether a force evaluation measures the dissipation, and
//! the time its springs advance by, are arguments of [`Simulation::forces_after`], not modes.
//!
//! Determinism: all work is split into fixed blocks of [`BLOCK`] particles, independent of the
//! thread count. A pair's force is computed once (half list); the row's particle i adds it
//! directly, and so does the partner j when it lies in the same pair block; otherwise j's share
//! is stored (compactly, one slot per pair that crosses a block) and gathered afterwards in
//! pair order. Sums
//! over particles (energies, wall loads) are reduced block by block in block order. Hence the same
//! case gives bitwise the same result on any number of threads.

use std::collections::HashMap;
use std::time::Instant;

use rayon::prelude::*;

use super::integrate;
use super::law::{with_law, LawState};
use super::measure::{full_step_correction, Measurement};
use super::neighbor::{build, cell_order, CellGrid, BLOCK};
use super::pair_contacts::PairContacts;
use super::wall_contacts::{Reach, WallContacts, WallStep};
use crate::case::{Case, Integrator};
use crate::geometry::walls::WallBody;
use crate::io::checkpoint::SimState;
use crate::particles::Particles;
use crate::physics::real::{dot, sub};

/// Force and torque of the particles on one wall (torque about the wall's rotation origin, or
/// the world origin for a wall that does not rotate), N and N·m.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WallLoad {
    /// Force on the wall.
    pub force: [f64; 3],
    /// Torque on the wall.
    pub torque: [f64; 3],
}

/// Time spent per stage, s.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timers {
    /// Neighbour list checks and rebuilds (including the spatial sort).
    pub neighbour: f64,
    /// Particle–particle contacts.
    pub contacts: f64,
    /// Gathering forces and particle–wall contacts.
    pub walls: f64,
    /// Integration.
    pub integration: f64,
    /// Writing outputs (kept by the caller).
    pub output: f64,
}

/// Counters of the last force evaluation.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counts {
    /// Particle–particle contacts.
    pub particle_contacts: u64,
    /// Particle–wall contacts.
    pub wall_contacts: u64,
    /// Neighbour list builds so far.
    pub builds: u64,
    /// Pairs in the list.
    pub pairs: u64,
}

/// What a contact touches besides the particle an [`Alarm`] names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Touching {
    /// Another particle (its id).
    Particle(u64),
    /// A wall (its index in the case).
    Wall(u32),
}

/// Something the force passes or a neighbour list rebuild saw that makes the state unphysical;
/// the run's guards turn it into a message and stop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Alarm {
    /// A contact overlaps by more than [`Simulation::overlap_limit`] of the smaller radius
    /// (the largest such overlap of the step).
    Overlap {
        /// The particle.
        id: u64,
        /// What it overlaps.
        other: Touching,
        /// The overlap as a fraction of the smaller radius (the particle's, for a wall).
        fraction: f64,
    },
    /// A particle's centre is not a finite number.
    NonFinite {
        /// The particle.
        id: u64,
    },
    /// A particle's centre left [`Simulation::domain`].
    LeftDomain {
        /// The particle.
        id: u64,
        /// Where it was, m.
        position: [f64; 3],
    },
}

/// The largest overlap beyond the limit seen in one block: (fraction, particle, other).
pub(super) type Worst = Option<(f64, u32, Touching)>;

/// Keeps the larger of two block results; the earlier block wins a tie, so the choice does not
/// depend on the thread count.
pub(super) fn worse(a: Worst, b: Worst) -> Worst {
    match (a, b) {
        (Some(x), Some(y)) if y.0 > x.0 => Some(y),
        (Some(x), _) => Some(x),
        (None, y) => y,
    }
}

/// A running native simulation.
/// How the particles move: the integrator and gravity.
#[derive(Clone, Copy, Debug)]
struct Motion {
    integrator: Integrator,
    gravity: [f64; 3],
}

/// The neighbour list's upkeep: the skin, and the positions and time of the last build.
#[derive(Clone, Debug, Default)]
struct Build {
    skin: f64,
    pos: Vec<[f64; 3]>,
    time: f64,
}

/// A running native simulation.
pub struct Simulation {
    /// The particles (in the engine's internal order).
    pub particles: Particles,
    /// The walls.
    pub walls: Vec<WallBody>,
    /// Time, s.
    pub time: f64,
    /// Steps done.
    pub step: u64,
    /// Time step, s.
    pub dt: f64,
    /// Loads on each wall from the last force evaluation.
    pub wall_loads: Vec<WallLoad>,
    /// Stage timers.
    pub timers: Timers,
    /// Counters.
    pub counts: Counts,
    /// Rate of energy dissipation in all contacts at the last force evaluation that measured it
    /// (see [`Simulation::measure_dissipation_every`]), W.
    pub dissipation: Option<f64>,
    /// Measure [`Simulation::dissipation`] on force evaluations at multiples of this many steps
    /// (0 = never): it costs a little in the pair loop, so only when it is recorded.
    pub measure_dissipation_every: u64,
    /// Largest overlap of a contact as a fraction of the smaller radius before the force passes
    /// raise an [`Alarm`] (infinite: never).
    pub overlap_limit: f64,
    /// The box (lower and upper corner, m) a particle's centre must stay in, checked at every
    /// neighbour list rebuild (a particle leaving it must move far, so it triggers one). `None`:
    /// only finiteness is checked.
    pub domain: Option<[[f64; 3]; 2]>,
    /// The fluid's force on the particles, added at the end of every force evaluation (the gas
    /// phase; [`crate::fluid::Dry`], which adds nothing, for a dry run).
    pub coupling: Box<dyn crate::fluid::Coupling>,
    /// The contact law of every material pair and its settings.
    law: LawState,
    motion: Motion,
    build: Build,
    /// The particle–particle contacts.
    pairs: PairContacts,
    /// The particle–wall contacts.
    wall_contacts: WallContacts,
    /// What a measuring force evaluation leaves for the full-step correction.
    measurement: Measurement,
    alarm: Option<Alarm>,
    forces_ready: bool,
}

impl Simulation {
    /// A simulation at t = 0 of the case's initial state.
    pub fn new(case: &Case) -> Simulation {
        let law = LawState::of(case);
        let pairs = PairContacts::new(law.history, law.swap);
        let rmax = case.spheres.iter().map(|s| s.radius).fold(0.0, f64::max);
        Simulation {
            particles: Particles::new(
                &case.spheres,
                &case.materials.iter().map(|m| m.density).collect::<Vec<_>>(),
            ),
            walls: (case.walls.iter())
                .map(|w| w.gridded_for(rmax + case.skin))
                .collect(),
            time: 0.0,
            step: 0,
            dt: case.dt,
            wall_loads: vec![WallLoad::default(); case.walls.len()],
            timers: Timers::default(),
            counts: Counts::default(),
            dissipation: None,
            measure_dissipation_every: 0,
            overlap_limit: f64::INFINITY,
            domain: None,
            coupling: Box::new(crate::fluid::Dry),
            law,
            motion: Motion {
                integrator: case.integrator,
                gravity: case.gravity,
            },
            build: Build {
                skin: case.skin,
                ..Build::default()
            },
            pairs,
            wall_contacts: WallContacts::new(case.walls.len()),
            measurement: Measurement::default(),
            alarm: None,
            forces_ready: false,
        }
    }

    /// Whether some particle, or some wall, has moved far enough to invalidate the list.
    /// `moved2`: the largest squared displacement since the last build, when the caller has
    /// just measured it (the fused pass of [`Simulation::kick_drift`]); `None` measures it here.
    fn needs_rebuild(&self, moved2: Option<f64>) -> bool {
        if self.build.pos.len() != self.particles.len() || self.counts.builds == 0 {
            return true;
        }
        let max2 = moved2.unwrap_or_else(|| {
            self.particles
                .pos
                .par_iter()
                .zip(self.build.pos.par_iter())
                .with_min_len(BLOCK)
                .map(|(p, q)| {
                    let d = sub(p, q);
                    dot(&d, &d)
                })
                .reduce(|| 0.0, f64::max)
        });
        let moved = max2.sqrt();
        let wall = self.wall_contacts.moved(self.time - self.build.time);
        let skin = self.build.skin;
        moved > 0.5 * skin || moved + wall > skin
    }

    /// Sorts particles by cell, rebuilds the pair list and wall candidates, and carries every
    /// tangential spring over to the new order.
    fn rebuild(&mut self) {
        // A particle at infinity would make the cell grid search forever for a cell size, and
        // one far away makes every cell huge: stop here, keeping the old list, and let the guard
        // report it.
        if let Some(a) = self.misplaced() {
            self.alarm.get_or_insert(a);
            return;
        }
        let n = self.particles.len();
        let skin = self.build.skin;
        let rmax = self.particles.radius.iter().cloned().fold(0.0, f64::max);
        let grid = CellGrid::new(&self.particles.pos, 2.0 * rmax + skin);
        let order = cell_order(&grid, &self.particles.pos);
        let mut new_of_old = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            new_of_old[o as usize] = k as u32;
        }
        let carried = self.pairs.carried(&new_of_old);
        let old = self.wall_contacts.take_springs(n);
        self.particles.permute(&order);
        let list = build(&grid, &self.particles.pos, &self.particles.radius, skin);
        let m = list.len();
        self.pairs.reset(list, carried);
        self.build.pos = self.particles.pos.clone();
        self.build.time = self.time;
        let at = Reach {
            walls: &self.walls,
            radius: &self.particles.radius,
            pos: &self.build.pos,
            skin,
            t: self.time,
        };
        self.wall_contacts.rebuilt(&at, &order, old);
        self.counts.builds += 1;
        self.counts.pairs = m as u64;
    }

    /// The first particle (in internal order) whose centre is not finite or lies outside the
    /// domain.
    fn misplaced(&self) -> Option<Alarm> {
        let p = &self.particles;
        (0..p.len()).find_map(|i| {
            let x = p.pos[i];
            if !x.iter().all(|v| v.is_finite()) {
                return Some(Alarm::NonFinite { id: p.id[i] });
            }
            let [lo, hi] = self.domain?;
            (0..3)
                .any(|k| x[k] < lo[k] || x[k] > hi[k])
                .then_some(Alarm::LeftDomain {
                    id: p.id[i],
                    position: x,
                })
        })
    }

    /// Computes all contact forces and torques at the current positions and velocities,
    /// advancing the springs by a step, without measuring.
    pub fn compute_forces(&mut self) {
        self.forces_after(None, self.dt, false);
    }

    /// One force evaluation, stage by stage: the neighbour list's upkeep, the pair stage, the
    /// gather of the shares, the wall stage, the gas coupling. `moved2`: the largest squared
    /// displacement since the last build when the caller has just measured it (see
    /// [`Simulation::needs_rebuild`]); `spring_dt`: the time the tangential springs advance by
    /// (0 in the evaluation before the first step, [`Simulation::prepare`]); `measure`: whether
    /// this evaluation measures the dissipation rate (it divides by `spring_dt`).
    fn forces_after(&mut self, moved2: Option<f64>, spring_dt: f64, measure: bool) {
        debug_assert!(
            !measure || spring_dt > 0.0,
            "the dissipation rate divides by dt"
        );
        let t0 = Instant::now();
        if self.needs_rebuild(moved2) {
            self.rebuild();
        }
        let t1 = Instant::now();
        self.timers.neighbour += (t1 - t0).as_secs_f64();
        let mut measurement = measure.then_some(&mut self.measurement);
        let limit = self.overlap_limit;
        let p = &mut self.particles;
        let pairs = self
            .pairs
            .forces(&self.law, p, spring_dt, limit, measurement.as_deref_mut());
        let t2 = Instant::now();
        self.timers.contacts += (t2 - t1).as_secs_f64();
        self.pairs.gather(p);
        let t3 = Instant::now();
        self.timers.contacts += (t3 - t2).as_secs_f64();
        let step = WallStep {
            t: self.time,
            dt: spring_dt,
            limit,
        };
        let walls = (self.wall_contacts).forces(&self.law, &self.walls, p, step, measurement);
        self.timers.walls += t3.elapsed().as_secs_f64();
        self.coupling.add_forces(self.time, &mut self.particles);
        self.forces_ready = true;
        self.counts.particle_contacts = pairs.contacts;
        self.counts.wall_contacts = walls.contacts;
        self.wall_loads = walls.loads;
        self.raise_overlap(pairs.worst);
        self.raise_overlap(walls.worst);
        if measure {
            self.dissipation = Some(pairs.power + walls.power);
        }
    }

    /// Raises the overlap alarm of a pass, unless an earlier alarm is pending.
    fn raise_overlap(&mut self, worst: Worst) {
        if let (None, Some((fraction, i, other))) = (self.alarm, worst) {
            self.alarm = Some(Alarm::Overlap {
                id: self.particles.id[i as usize],
                other,
                fraction,
            });
        }
    }

    /// The first alarm raised since the simulation started (the run stops at it).
    pub fn alarm(&self) -> Option<Alarm> {
        self.alarm
    }

    /// The dissipation rate was taken with the half-step velocities the forces were computed
    /// with; it belongs with the velocities after the closing half kick of `h`
    /// ([`full_step_correction`]).
    fn rate_at_full_step_velocities(&mut self, h: f64) {
        let g = self.motion.gravity;
        let correction = full_step_correction(&self.particles, &self.measurement.elastic, g, h);
        if let Some(d) = &mut self.dissipation {
            *d -= correction;
        }
    }

    fn measure_due(&self, step: u64) -> bool {
        self.measure_dissipation_every > 0 && step.is_multiple_of(self.measure_dissipation_every)
    }

    /// Advances one step.
    pub fn step(&mut self) {
        // The forces of a step belong to the state it ends in (velocity Verlet) or starts from
        // (Euler), the one recorded after it: a dissipation rate recorded then is theirs.
        let measure = self.measure_due(self.step + 1);
        match self.motion.integrator {
            Integrator::VelocityVerlet => {
                // LIGGGHTS `fix nve/sphere`: half kick, drift, forces, half kick.
                self.prepare();
                let t0 = Instant::now();
                let moved2 = self.kick_drift(0.5 * self.dt, self.dt);
                self.time = (self.step + 1) as f64 * self.dt;
                self.timers.integration += t0.elapsed().as_secs_f64();
                self.forces_after(Some(moved2), self.dt, measure);
                if measure {
                    self.rate_at_full_step_velocities(0.5 * self.dt);
                }
                let t1 = Instant::now();
                self.kick(0.5 * self.dt);
                self.timers.integration += t1.elapsed().as_secs_f64();
            }
            Integrator::Euler => {
                // Seed eqs. 10–12: v = v₀ + a Δt, r = r₀ + v Δt (with the new v), ω = ω₀ + α Δt.
                self.forces_after(None, self.dt, measure);
                let t0 = Instant::now();
                self.kick(self.dt);
                self.drift(self.dt);
                self.time = (self.step + 1) as f64 * self.dt;
                self.forces_ready = false;
                self.timers.integration += t0.elapsed().as_secs_f64();
            }
        }
        self.step += 1;
    }

    /// v += h (F/m + g), ω += h T/I, in fixed blocks of particles.
    fn kick(&mut self, h: f64) {
        let g = self.motion.gravity;
        let p = &mut self.particles;
        let (force, torque) = (&p.force, &p.torque);
        let (inv_mass, inv_inertia) = (&p.inv_mass, &p.inv_inertia);
        p.vel
            .par_chunks_mut(BLOCK)
            .zip(p.omega.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, (v, w))| {
                let r = b * BLOCK..b * BLOCK + v.len();
                let (f, t) = (&force[r.clone()], &torque[r.clone()]);
                integrate::kick(v, w, f, t, &inv_mass[r.clone()], &inv_inertia[r], h, g);
            });
    }

    /// The opening half of a velocity-Verlet step in one pass over the particles:
    /// v += h (F/m + g), ω += h T/I, then x += dt v, each particle's arithmetic exactly that of
    /// [`Simulation::kick`] followed by [`Simulation::drift`]. The same pass measures how far
    /// each particle has moved since the last neighbour build, so the rebuild check reads no
    /// memory of its own; returns the largest squared displacement (0 when there was no build
    /// yet; a maximum, so the same for any split into threads).
    fn kick_drift(&mut self, h: f64, dt: f64) -> f64 {
        let g = self.motion.gravity;
        let p = &mut self.particles;
        let at_build = &self.build.pos;
        if at_build.len() != p.pos.len() {
            // The list is rebuilt anyway (see `needs_rebuild`).
            self.kick(h);
            self.drift(dt);
            return 0.0;
        }
        let (force, torque) = (&p.force, &p.torque);
        let (inv_mass, inv_inertia) = (&p.inv_mass, &p.inv_inertia);
        p.pos
            .par_chunks_mut(BLOCK)
            .zip(p.vel.par_chunks_mut(BLOCK))
            .zip(p.omega.par_chunks_mut(BLOCK))
            .enumerate()
            .map(|(b, ((x, v), w))| {
                let r = b * BLOCK..b * BLOCK + x.len();
                let (f, t) = (&force[r.clone()], &torque[r.clone()]);
                let (im, ii) = (&inv_mass[r.clone()], &inv_inertia[r.clone()]);
                integrate::kick_drift(x, v, w, f, t, im, ii, &at_build[r], h, dt, g)
            })
            .reduce(|| 0.0, f64::max)
    }

    /// x += h v.
    fn drift(&mut self, h: f64) {
        let p = &mut self.particles;
        p.pos
            .par_iter_mut()
            .zip(p.vel.par_iter())
            .with_min_len(BLOCK)
            .for_each(|(x, v)| {
                for k in 0..3 {
                    x[k] += h * v[k];
                }
            });
    }

    /// Forces are evaluated (for the first step, and for recording at t = 0).
    ///
    /// A contact present at t = 0 (a settled packing) has not moved yet, so this evaluation
    /// leaves its spring at zero (it advances the springs by 0 s): each step then advances it by
    /// v_t Δt once, as LIGGGHTS does (its setup evaluation does not update the shear history).
    /// Advancing it here as well gave every such contact one increment too many, and a packing's
    /// first step a tangential force LIGGGHTS does not have (docs/engines.md, "The first force
    /// evaluation").
    pub fn prepare(&mut self) {
        if !self.forces_ready {
            self.forces_after(None, 0.0, false);
            if self.motion.integrator == Integrator::Euler {
                self.forces_ready = false;
            }
        }
    }

    /// Kinetic energies (translational, rotational) and gravitational potential −Σ m g·x, J,
    /// summed block by block in a fixed order.
    pub fn energies(&self) -> [f64; 3] {
        let p = &self.particles;
        let g = self.motion.gravity;
        let n = p.len();
        let parts: Vec<[f64; 3]> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let mut e = [0.0; 3];
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    e[0] += 0.5 * p.mass[i] * dot(&p.vel[i], &p.vel[i]);
                    e[1] += 0.5 / p.inv_inertia[i] * dot(&p.omega[i], &p.omega[i]);
                    e[2] -= p.mass[i] * dot(&g, &p.pos[i]);
                }
                e
            })
            .collect();
        parts
            .iter()
            .fold([0.0; 3], |a, e| [a[0] + e[0], a[1] + e[1], a[2] + e[2]])
    }

    /// Index of a particle by id.
    pub fn index_of(&self, id: u64) -> Option<usize> {
        self.particles.id.iter().position(|&x| x == id)
    }

    /// The elastic energy stored in the contacts, J: normal springs (their share of F_el δ:
    /// ½ k_n δ² for the linear law, 2/5 F δ for Hertz, F ∝ δ^3/2) and tangential springs
    /// (½ k_t |ξ|²). One pass over the lists, pairs then walls, in a fixed order; the guards take
    /// it once, at the start, as energy the run may release.
    pub fn elastic_energy(&self) -> f64 {
        let (nm, p) = (self.law.n_materials, &self.particles);
        with_law!(&self.law.laws, t => {
            let e = self.pairs.elastic_energy(t, nm, p);
            self.wall_contacts.elastic_energy(t, nm, &self.walls, p, self.time, e)
        })
    }

    /// The state a checkpoint keeps: particles in internal order, the positions the neighbour
    /// list was built from, and the springs of touching contacts by identity.
    pub fn state(&self) -> SimState {
        let p = &self.particles;
        SimState {
            step: self.step,
            time: self.time,
            particles: p.clone(),
            position_at_build: self.build.pos.clone(),
            forces_ready: self.forces_ready,
            dissipation: self.dissipation,
            neighbour_builds: self.counts.builds,
            time_at_build: self.build.time,
            history: self.law.history,
            pair_springs: self.pairs.springs(&p.id),
            wall_springs: self.wall_contacts.springs(&p.id),
        }
    }

    /// Puts a checkpoint's state into a simulation of the same case, so that stepping on gives
    /// bitwise what the checkpointed run gave: the neighbour list and wall candidates are rebuilt
    /// from the positions and time of the last build, exactly as that build made them (same
    /// inputs, same order), and each spring goes back onto its pair. Errors say what does not
    /// fit the case.
    pub fn restore(&mut self, s: &SimState) -> Result<(), String> {
        if s.history != self.law.history {
            return Err(format!(
                "its contacts keep {} reals of tangential history, the case's tangential model {}",
                s.history, self.law.history
            ));
        }
        self.restore_particles(s)?;
        self.step = s.step;
        self.time = s.time;
        self.forces_ready = s.forces_ready;
        self.dissipation = s.dissipation;
        self.counts.builds = s.neighbour_builds;
        self.build.time = s.time_at_build;
        self.build.pos = s.position_at_build.clone();
        let skin = self.build.skin;
        let rmax = self.particles.radius.iter().cloned().fold(0.0, f64::max);
        let grid = CellGrid::new(&self.build.pos, 2.0 * rmax + skin);
        let list = build(&grid, &self.build.pos, &self.particles.radius, skin);
        self.counts.pairs = list.len() as u64;
        self.pairs.reset(list, Vec::new());
        let index: HashMap<u64, u32> = self
            .particles
            .id
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k as u32))
            .collect();
        for sp in &s.pair_springs {
            let (a, b) = (index.get(&sp.ids[0]), index.get(&sp.ids[1]));
            let put = match (a, b) {
                (Some(&a), Some(&b)) => self.pairs.restore_spring(a as usize, b, &sp.shear),
                _ => false,
            };
            if !put {
                return Err(format!(
                    "the spring of particles {} and {} has no pair in the rebuilt neighbour list",
                    sp.ids[0], sp.ids[1]
                ));
            }
        }
        let at = Reach {
            walls: &self.walls,
            radius: &self.particles.radius,
            pos: &self.build.pos,
            skin,
            t: self.build.time,
        };
        self.wall_contacts.restore(&at, &index, &s.wall_springs)
    }

    /// The particles of a checkpoint, refused unless they are the case's.
    fn restore_particles(&mut self, s: &SimState) -> Result<(), String> {
        let q = &s.particles;
        let n = q.id.len();
        if n != self.particles.len() {
            return Err(format!(
                "it holds {n} particles, the case {}",
                self.particles.len()
            ));
        }
        let mut case_ids = self.particles.id.clone();
        let mut ids = q.id.clone();
        case_ids.sort_unstable();
        ids.sort_unstable();
        if case_ids != ids {
            return Err("its particle ids are not the case's".into());
        }
        let nm = self.law.n_materials;
        if let Some(&m) = q.material.iter().find(|&&m| m as usize >= nm) {
            return Err(format!("it names material {m}, the case has {nm}"));
        }
        self.particles = q.clone();
        Ok(())
    }
}
