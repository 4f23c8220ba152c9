//! The time loop of the native engine: neighbour list upkeep, contact forces between particles and
//! with walls, and the integrators.
//!
//! Determinism: all work is split into fixed blocks of [`BLOCK`] particles, independent of the
//! thread count. A pair's force is computed once (half list); the row's particle i adds it
//! directly, and so does the partner j when it lies in the same pair block; otherwise j's share
//! is stored (compactly, one slot per pair that crosses a block) and gathered afterwards in
//! pair order. Sums
//! over particles (energies, wall loads) are reduced block by block in block order. Hence the same
//! case gives bitwise the same result on any number of threads.

use std::collections::HashMap;
use std::sync::Arc;
use std::time::Instant;

use rayon::prelude::*;

use super::integrate;
use super::law::{dissipation_rate, with_law, Laws, PairLaw, Tables};
use super::neighbor::{build, cell_order, CellGrid, PairList, BLOCK};
use super::pair_pass::{pair_kernel, PairJob, PairPass, Share};

/// Particles near walls handled together in the wall pass (fixed, for determinism).
const WALL_BLOCK: usize = 128;
use super::store::Particles;
use crate::case::{Case, Integrator};
use crate::geometry::mesh::MeshContact;
use crate::geometry::walls::{WallBody, WallContact, WallMotion};
use crate::geometry::Vec3;
use crate::io::checkpoint::{PairSpring, ParticleState, SimState, WallSpring};
use crate::physics::contact::{Coefficients, LeverArm, Touch};
use crate::physics::real::{add_to, cross, dot, sub};

/// The tangential spring of one particle–wall contact.
#[derive(Clone, Copy, Debug)]
struct WallHistory {
    wall: u32,
    key: u64,
    shear: [f64; 3],
}

/// One wall a particle may touch, with its candidate triangles `tris[start..end]`.
#[derive(Clone, Copy, Debug)]
struct WallCandidate {
    wall: u32,
    start: u32,
    end: u32,
}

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
    alarm: Option<Alarm>,
    measuring: bool,
    pair_dissipation: f64,
    /// The elastic part of the contact force on each particle, filled when measuring (see
    /// [`Simulation::rate_at_full_step_velocities`]).
    elastic: Vec<[f64; 3]>,
    integrator: Integrator,
    gravity: [f64; 3],
    skin: f64,
    attraction: bool,
    /// 0.5 when the contact point is at the overlap's middle (c = r − δ/2), 0 for c = r.
    lever: f64,
    n_materials: usize,
    /// The case's contact law for every material pair (shared, so that a pass can hold it
    /// while it borrows the rest of the simulation).
    laws: Arc<Laws>,
    list: PairList,
    shear: Vec<[f64; 3]>,
    touch: Vec<u8>,
    /// For each pair whose partner j lies in another pair block than the row, numbered in pair
    /// order ([`PairList::cross_start`]), the force and torque on j (gathered by
    /// [`Simulation::gather`]); side by side, so the gather reads one place per pair.
    share: Vec<Share>,
    pos_at_build: Vec<[f64; 3]>,
    time_at_build: f64,
    wall_speed: Vec<f64>,
    /// Particles within reach of some wall at the last build, and for each (same order) its
    /// candidate walls `cands[cand_start[c]..cand_start[c + 1]]` and wall springs.
    wall_particles: Vec<u32>,
    cand_start: Vec<u32>,
    cands: Vec<WallCandidate>,
    cand_tris: Vec<u32>,
    wall_history: Vec<Vec<WallHistory>>,
    wall_force: Vec<[f64; 3]>,
    wall_torque: Vec<[f64; 3]>,
    forces_ready: bool,
    /// Whether the force evaluation under way leaves the tangential springs as they are (the
    /// one before the first step, [`Simulation::prepare`]).
    springs_held: bool,
    /// The fluid's force on the particles, added at the end of every force evaluation (the gas
    /// phase; [`crate::fluid::Dry`], which adds nothing, for a dry run).
    pub coupling: Box<dyn crate::fluid::Coupling>,
}

impl Simulation {
    /// A simulation at t = 0 of the case's initial state.
    pub fn new(case: &Case) -> Simulation {
        let particles = Particles::new(&case.spheres, &case.materials);
        let n = case.materials.len();
        // The case's checks (src/case/resolve.rs) refuse whatever a law's parts would.
        let laws = Laws::of(case).unwrap_or_else(|e| panic!("a checked case has a bad law: {e}"));
        Simulation {
            particles,
            walls: case.walls.clone(),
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
            alarm: None,
            measuring: false,
            pair_dissipation: 0.0,
            elastic: Vec::new(),
            integrator: case.integrator,
            gravity: case.gravity,
            skin: case.skin,
            attraction: case.attraction,
            lever: match case.file.contact.lever_arm {
                LeverArm::Radius => 0.0,
                LeverArm::OverlapMidpoint => 0.5,
            },
            n_materials: n,
            laws: Arc::new(laws),
            list: PairList::default(),
            shear: Vec::new(),
            touch: Vec::new(),
            share: Vec::new(),
            pos_at_build: Vec::new(),
            time_at_build: 0.0,
            wall_speed: vec![0.0; case.walls.len()],
            wall_particles: Vec::new(),
            cand_start: vec![0],
            cands: Vec::new(),
            cand_tris: Vec::new(),
            wall_history: Vec::new(),
            wall_force: Vec::new(),
            wall_torque: Vec::new(),
            forces_ready: false,
            springs_held: false,
            coupling: Box::new(crate::fluid::Dry),
        }
    }

    /// Whether some particle, or some wall, has moved far enough to invalidate the list.
    /// `moved2`: the largest squared displacement since the last build, when the caller has
    /// just measured it (the fused pass of [`Simulation::kick_drift`]); `None` measures it here.
    fn needs_rebuild(&self, moved2: Option<f64>) -> bool {
        if self.pos_at_build.len() != self.particles.len() || self.counts.builds == 0 {
            return true;
        }
        let max2 = moved2.unwrap_or_else(|| {
            self.particles
                .pos
                .par_iter()
                .zip(self.pos_at_build.par_iter())
                .with_min_len(BLOCK)
                .map(|(p, q)| {
                    let d = sub(p, q);
                    dot(&d, &d)
                })
                .reduce(|| 0.0, f64::max)
        });
        let moved = max2.sqrt();
        let since = self.time - self.time_at_build;
        let wall = self
            .wall_speed
            .iter()
            .map(|v| v * since)
            .fold(0.0, f64::max);
        moved > 0.5 * self.skin || moved + wall > self.skin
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
        let rmax = self.particles.radius.iter().cloned().fold(0.0, f64::max);
        let grid = CellGrid::new(&self.particles.pos, 2.0 * rmax + self.skin);
        let order = cell_order(&grid, &self.particles.pos);
        let mut new_of_old = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            new_of_old[o as usize] = k as u32;
        }
        // Springs of touching pairs, in the new numbering (i < j; swapping flips the sign).
        let mut carried = Vec::new();
        for i in 0..self.list.row_start.len().saturating_sub(1) {
            for p in self.list.row_start[i] as usize..self.list.row_start[i + 1] as usize {
                if self.touch[p] == 0 {
                    continue;
                }
                let (a, b) = (new_of_old[i], new_of_old[self.list.j[p] as usize]);
                let s = self.shear[p];
                if a < b {
                    carried.push((a, b, s));
                } else {
                    carried.push((b, a, [-s[0], -s[1], -s[2]]));
                }
            }
        }
        // Wall springs by old particle index, to be picked up in the new numbering.
        let mut old_slot = vec![u32::MAX; n];
        for (c, &i) in self.wall_particles.iter().enumerate() {
            old_slot[i as usize] = c as u32;
        }
        let mut old_hist = std::mem::take(&mut self.wall_history);
        self.particles.permute(&order);
        self.list = build(
            &grid,
            &self.particles.pos,
            &self.particles.radius,
            self.skin,
        );
        let m = self.list.len();
        self.shear = vec![[0.0; 3]; m];
        self.touch = vec![0; m];
        self.share = vec![[[0.0; 3]; 2]; self.list.rev_pair.len()];
        for (a, b, s) in carried {
            if let Some(q) = self.list.find(a as usize, b) {
                self.shear[q] = s;
                self.touch[q] = 1;
            }
        }
        self.pos_at_build = self.particles.pos.clone();
        self.time_at_build = self.time;
        self.set_wall_candidates(self.time);
        // A particle out of reach of every wall at a build cannot touch one before the next.
        self.wall_history = self
            .wall_particles
            .iter()
            .map(|&k| match old_slot[order[k as usize] as usize] {
                u32::MAX => Vec::new(),
                c => std::mem::take(&mut old_hist[c as usize]),
            })
            .collect();
        self.wall_force = vec![[0.0; 3]; self.wall_particles.len()];
        self.wall_torque = vec![[0.0; 3]; self.wall_particles.len()];
        self.set_wall_speed();
        self.counts.builds += 1;
        self.counts.pairs = m as u64;
    }

    /// A bound of each wall's surface speed near the particles at the last build.
    fn set_wall_speed(&mut self) {
        let rmax = self.particles.radius.iter().cloned().fold(0.0, f64::max);
        let reach = rmax + self.skin;
        self.wall_speed = self
            .walls
            .iter()
            .map(|w| w.surface_speed_bound(self.pos_at_build.iter(), reach))
            .collect();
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

    /// Finds the walls within reach of each particle as they stand at the last build (the
    /// particles at `pos_at_build`, the walls at time `t`).
    fn set_wall_candidates(&mut self, t: f64) {
        let n = self.particles.len();
        let walls = &self.walls;
        let radius = &self.particles.radius;
        let pos = &self.pos_at_build;
        let skin = self.skin;
        type Found = (Vec<u32>, Vec<u32>, Vec<WallCandidate>, Vec<u32>);
        let blocks: Vec<Found> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let (mut who, mut counts, mut cands, mut tris) =
                    (Vec::new(), Vec::new(), Vec::new(), Vec::new());
                let mut found = Vec::new();
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    let before = cands.len();
                    let c = Vec3::new(pos[i][0], pos[i][1], pos[i][2]);
                    for (w, wall) in walls.iter().enumerate() {
                        if wall.candidates(t, &c, radius[i] + skin, &mut found) {
                            let start = tris.len() as u32;
                            tris.extend_from_slice(&found);
                            cands.push(WallCandidate {
                                wall: w as u32,
                                start,
                                end: tris.len() as u32,
                            });
                        }
                    }
                    if cands.len() > before {
                        who.push(i as u32);
                        counts.push((cands.len() - before) as u32);
                    }
                }
                (who, counts, cands, tris)
            })
            .collect();
        self.wall_particles.clear();
        self.cand_start = vec![0];
        self.cands.clear();
        self.cand_tris.clear();
        for (who, counts, cands, tris) in blocks {
            let offset = self.cand_tris.len() as u32;
            self.wall_particles.extend_from_slice(&who);
            for c in counts {
                let last = *self.cand_start.last().unwrap_or(&0);
                self.cand_start.push(last + c);
            }
            self.cands.extend(cands.into_iter().map(|c| WallCandidate {
                wall: c.wall,
                start: c.start + offset,
                end: c.end + offset,
            }));
            self.cand_tris.extend_from_slice(&tris);
        }
    }

    /// Computes all contact forces and torques at the current positions and velocities.
    pub fn compute_forces(&mut self) {
        self.forces_after(None);
    }

    /// [`Simulation::compute_forces`], given the largest squared displacement since the last
    /// build when the caller has just measured it (see [`Simulation::needs_rebuild`]).
    fn forces_after(&mut self, moved2: Option<f64>) {
        let t0 = Instant::now();
        if self.needs_rebuild(moved2) {
            self.rebuild();
        }
        let t1 = Instant::now();
        self.timers.neighbour += (t1 - t0).as_secs_f64();
        self.pair_forces();
        let t2 = Instant::now();
        self.timers.contacts += (t2 - t1).as_secs_f64();
        self.gather();
        let t3 = Instant::now();
        self.timers.contacts += (t3 - t2).as_secs_f64();
        self.wall_forces();
        self.timers.walls += t3.elapsed().as_secs_f64();
        self.coupling.add_forces(self.time, &mut self.particles);
        self.forces_ready = true;
    }

    /// Particle–particle contacts, one block of rows at a time.
    fn pair_forces(&mut self) {
        let laws = Arc::clone(&self.laws);
        with_law!(&*laws, t => self.pair_forces_with(t));
    }

    /// [`Simulation::pair_forces`] under the law `L`.
    fn pair_forces_with<L: PairLaw>(&mut self, laws: &Tables<L>) {
        let n = self.particles.len();
        let block = self.list.block;
        let nblocks = n.div_ceil(block);
        let spring_dt = self.spring_dt();
        let Particles {
            id,
            pos,
            vel,
            omega,
            radius,
            mass,
            material,
            force,
            torque,
            ..
        } = &mut self.particles;
        let ctx = PairPass {
            id,
            pos,
            vel,
            omega,
            radius,
            mass,
            material,
            list: &self.list,
            pp: &laws.particle,
            nm: self.n_materials,
            attraction: self.attraction,
            dt: spring_dt,
            lever: self.lever,
            measuring: self.measuring,
            limit: self.overlap_limit,
        };
        let list = &self.list;
        // Split the per-pair and per-particle outputs into the blocks' disjoint ranges.
        let mut jobs = Vec::with_capacity(nblocks);
        {
            let mut shear = self.shear.as_mut_slice();
            let mut touch = self.touch.as_mut_slice();
            let mut share = self.share.as_mut_slice();
            let mut force = force.as_mut_slice();
            let mut torque = torque.as_mut_slice();
            for b in 0..nblocks {
                let lo = b * block;
                let hi = ((b + 1) * block).min(n);
                let pairs = (list.row_start[hi] - list.row_start[lo]) as usize;
                let (s, rest) = std::mem::take(&mut shear).split_at_mut(pairs);
                shear = rest;
                let (to, rest) = std::mem::take(&mut touch).split_at_mut(pairs);
                touch = rest;
                let crossing = (list.cross_start[b + 1] - list.cross_start[b]) as usize;
                let (sh, rest) = std::mem::take(&mut share).split_at_mut(crossing);
                share = rest;
                let (fo, rest) = std::mem::take(&mut force).split_at_mut(hi - lo);
                force = rest;
                let (tor, rest) = std::mem::take(&mut torque).split_at_mut(hi - lo);
                torque = rest;
                jobs.push(PairJob {
                    lo,
                    hi,
                    shear: s,
                    touch: to,
                    share: sh,
                    force: fo,
                    torque: tor,
                });
            }
        }
        let kernel = pair_kernel::<L>(self.measuring);
        let (contacts, power, worst) = jobs
            .into_par_iter()
            .map(|job| kernel(&ctx, job))
            .collect::<Vec<_>>()
            .into_iter()
            // Summed in block order, so the figure does not depend on the thread count.
            .fold((0u64, 0.0, None), |(c, p, w), (cb, pb, wb)| {
                (c + cb, p + pb, worse(w, wb))
            });
        self.counts.particle_contacts = contacts;
        self.pair_dissipation = power;
        self.raise_overlap(worst);
    }

    /// Adds the shares of pairs whose row lies in another pair block.
    fn gather(&mut self) {
        let list = &self.list;
        let share = &self.share;
        let p = &mut self.particles;
        p.force
            .par_chunks_mut(BLOCK)
            .zip(p.torque.par_chunks_mut(BLOCK))
            .enumerate()
            .for_each(|(b, (force, torque))| {
                for (k, (f, tq)) in force.iter_mut().zip(torque.iter_mut()).enumerate() {
                    let i = b * BLOCK + k;
                    let pairs =
                        &list.rev_pair[list.rev_start[i] as usize..list.rev_start[i + 1] as usize];
                    if pairs.is_empty() {
                        continue;
                    }
                    let (mut fs, mut ts) = (*f, *tq);
                    for &q in pairs {
                        let [f, t] = &share[q as usize];
                        add_to(&mut fs, f);
                        add_to(&mut ts, t);
                    }
                    *f = fs;
                    *tq = ts;
                }
            });
    }

    /// Particle–wall contacts of the particles within reach of a wall, in fixed blocks of that
    /// list; their forces are then added to the particles in list order.
    fn wall_forces(&mut self) {
        let laws = Arc::clone(&self.laws);
        with_law!(&*laws, t => self.wall_forces_with(t));
    }

    /// [`Simulation::wall_forces`] under the law `L`.
    fn wall_forces_with<L: PairLaw>(&mut self, laws: &Tables<L>) {
        let nwalls = self.walls.len();
        let spring_dt = self.spring_dt();
        let Particles {
            pos,
            vel,
            omega,
            radius,
            mass,
            material,
            force,
            torque,
            ..
        } = &mut self.particles;
        let (pos, vel, omega, radius, mass, material) =
            (&*pos, &*vel, &*omega, &*radius, &*mass, &*material);
        let (who, cand_start, cands, cand_tris) = (
            &self.wall_particles,
            &self.cand_start,
            &self.cands,
            &self.cand_tris,
        );
        let walls = &self.walls;
        let (attraction, dt, nm, t) = (self.attraction, spring_dt, self.n_materials, self.time);
        let (lever, measuring) = (self.lever, self.measuring);
        let limit = self.overlap_limit;
        let pw = &laws.wall;
        type Elastic = Vec<(u32, [f64; 3])>;
        let per_block: Vec<(Vec<WallLoad>, u64, f64, Worst, Elastic)> = self
            .wall_force
            .par_chunks_mut(WALL_BLOCK)
            .zip(self.wall_torque.par_chunks_mut(WALL_BLOCK))
            .zip(self.wall_history.par_chunks_mut(WALL_BLOCK))
            .enumerate()
            .map(|(b, ((wforce, wtorque), history))| {
                let mut loads = vec![WallLoad::default(); nwalls];
                let mut contacts = 0u64;
                let mut power = 0.0;
                let mut worst: Worst = None;
                let mut elastic: Elastic = Vec::new();
                let mut scratch: Vec<MeshContact> = Vec::new();
                let mut found: Vec<WallContact> = Vec::new();
                let mut next: Vec<WallHistory> = Vec::new();
                for (k, ((f, tq), hist)) in wforce
                    .iter_mut()
                    .zip(wtorque.iter_mut())
                    .zip(history.iter_mut())
                    .enumerate()
                {
                    let slot = b * WALL_BLOCK + k;
                    let i = who[slot] as usize;
                    *f = [0.0; 3];
                    *tq = [0.0; 3];
                    next.clear();
                    let centre = Vec3::new(pos[i][0], pos[i][1], pos[i][2]);
                    let ri = radius[i];
                    let law_row = &pw[material[i] as usize * nm..(material[i] as usize + 1) * nm];
                    for cand in &cands[cand_start[slot] as usize..cand_start[slot + 1] as usize] {
                        let wall = &walls[cand.wall as usize];
                        if wall.removed_by(t) {
                            continue;
                        }
                        let tris = &cand_tris[cand.start as usize..cand.end as usize];
                        wall.contacts(t, &centre, ri, tris, &mut scratch, &mut found);
                        let law = &law_row[wall.material as usize];
                        for c in &found {
                            contacts += 1;
                            if c.overlap > limit * ri {
                                let here =
                                    Some((c.overlap / ri, i as u32, Touching::Wall(cand.wall)));
                                worst = worse(worst, here);
                            }
                            // The spring of this feature; a contact that moved to a neighbouring
                            // feature (rolling across a mesh edge) keeps the spring it had.
                            let mut shear = hist
                                .iter()
                                .find(|h| h.wall == cand.wall && h.key == c.key)
                                .map(|h| h.shear);
                            if shear.is_none() && found.len() == 1 {
                                let mut olds = hist.iter().filter(|h| {
                                    h.wall == cand.wall && !found.iter().any(|c| c.key == h.key)
                                });
                                if let (Some(h), None) = (olds.next(), olds.next()) {
                                    shear = Some(h.shear);
                                }
                            }
                            let mut shear = shear.unwrap_or([0.0; 3]);
                            let nv = [c.normal.x, c.normal.y, c.normal.z];
                            let ci = ri - lever * c.overlap;
                            let vw = wall.surface_velocity(&c.point);
                            let wxn =
                                cross(&[ci * omega[i][0], ci * omega[i][1], ci * omega[i][2]], &nv);
                            let v_rel = [
                                vel[i][0] - vw.x + wxn[0],
                                vel[i][1] - vw.y + wxn[1],
                                vel[i][2] - vw.z + wxn[2],
                            ];
                            let before = shear;
                            let touch = Touch {
                                n: nv,
                                overlap: c.overlap,
                                v_rel,
                                r_eff: ri,
                                m_eff: mass[i],
                            };
                            let out = law.forces(&touch, &mut shear, dt, attraction);
                            let (fc, nft, f_n, co) = (out.f, out.nft, out.f_n, out.c);
                            if measuring {
                                power += dissipation_rate(
                                    &fc, f_n, &co, &nv, &v_rel, &before, &shear, dt,
                                );
                                let e = co.elastic;
                                elastic.push((i as u32, [-e * nv[0], -e * nv[1], -e * nv[2]]));
                            }
                            add_to(f, &fc);
                            tq[0] += ci * nft[0];
                            tq[1] += ci * nft[1];
                            tq[2] += ci * nft[2];
                            if let Some(r) = out.rolling {
                                add_to(tq, &r);
                            }
                            next.push(WallHistory {
                                wall: cand.wall,
                                key: c.key,
                                shear,
                            });
                            // The load on the wall acts at the middle of the overlap.
                            let at = [
                                pos[i][0] + ci * nv[0],
                                pos[i][1] + ci * nv[1],
                                pos[i][2] + ci * nv[2],
                            ];
                            let origin = match &wall.motion {
                                WallMotion::Rotate { origin, .. } => [origin.x, origin.y, origin.z],
                                _ => [0.0; 3],
                            };
                            let on_wall = [-fc[0], -fc[1], -fc[2]];
                            let load = &mut loads[cand.wall as usize];
                            add_to(&mut load.force, &on_wall);
                            add_to(&mut load.torque, &cross(&sub(&at, &origin), &on_wall));
                        }
                    }
                    if measuring {
                        // Springs of contacts that ended lose their energy.
                        for h in hist.iter() {
                            if !next.iter().any(|n| n.wall == h.wall && n.key == h.key) {
                                let law = &law_row[walls[h.wall as usize].material as usize];
                                if let Some(e) = law.released(&h.shear) {
                                    power += e / dt;
                                }
                            }
                        }
                    }
                    hist.clear();
                    hist.extend_from_slice(&next);
                }
                (loads, contacts, power, worst, elastic)
            })
            .collect();
        for (slot, &i) in who.iter().enumerate() {
            add_to(&mut force[i as usize], &self.wall_force[slot]);
            add_to(&mut torque[i as usize], &self.wall_torque[slot]);
        }
        let mut loads = vec![WallLoad::default(); nwalls];
        let mut contacts = 0;
        let mut power = 0.0;
        let mut worst = None;
        if self.measuring {
            self.pair_elastic(laws);
        }
        for (block, c, p, w, e) in per_block {
            contacts += c;
            power += p;
            worst = worse(worst, w);
            for (i, f) in e {
                add_to(&mut self.elastic[i as usize], &f);
            }
            for (l, b) in loads.iter_mut().zip(block) {
                add_to(&mut l.force, &b.force);
                add_to(&mut l.torque, &b.torque);
            }
        }
        self.wall_loads = loads;
        self.counts.wall_contacts = contacts;
        self.raise_overlap(worst);
        if self.measuring {
            self.dissipation = Some(self.pair_dissipation + power);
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

    /// The elastic part of the particle–particle contact forces on each particle, into
    /// `elastic` (zeroed first). Only on measuring steps: one more pass over the pair list.
    fn pair_elastic<L: PairLaw>(&mut self, laws: &Tables<L>) {
        let p = &self.particles;
        let n = p.len();
        self.elastic.clear();
        self.elastic.resize(n, [0.0; 3]);
        let nm = self.n_materials;
        for i in 0..n {
            let (q0, q1) = (
                self.list.row_start[i] as usize,
                self.list.row_start[i + 1] as usize,
            );
            for &j in &self.list.j[q0..q1] {
                let j = j as usize;
                let d = sub(&p.pos[j], &p.pos[i]);
                let d2 = dot(&d, &d);
                let rs = p.radius[i] + p.radius[j];
                if d2 >= rs * rs {
                    continue;
                }
                let dist = d2.sqrt();
                let law = &laws.particle[p.material[i] as usize * nm + p.material[j] as usize];
                let (r_eff, m_eff) = if L::SIZED {
                    (
                        p.radius[i] * p.radius[j] / rs,
                        p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]),
                    )
                } else {
                    (0.0, 0.0)
                };
                let e = law.coefficients(rs - dist, r_eff, m_eff).elastic / dist;
                // On i the elastic force pushes away from j: −F_el n, n from i to j.
                let f = [e * d[0], e * d[1], e * d[2]];
                add_to(&mut self.elastic[j], &f);
                add_to(&mut self.elastic[i], &[-f[0], -f[1], -f[2]]);
            }
        }
    }

    /// The dissipation rate was taken with the half-step velocities the forces were computed
    /// with. In velocity Verlet the force F_k does its work with the full-step velocity v_k, the
    /// mean of the half steps around it (ΔKE summed over steps is Σ dt F_k·v_k exactly), and the
    /// elastic energy ½kδ² changes by Σ dt F_el,k v_n,k likewise. So the rate belongs with the
    /// velocities after the closing half kick, Δv = h·F/m: it changes by −Σ_c (f_c − e_c)·Δv_rel,c
    /// (e_c the elastic part), which sums by particle to −Σ_i (F_i − E_i)·Δv_i + T_i·Δω_i (a
    /// wall's velocity does not change). Without it the rate is too high by O(dt) (2 % in a mill
    /// at dt = t_c/40, where the power balance of docs/verification.md §5 must hold to 2 %).
    fn rate_at_full_step_velocities(&mut self, h: f64) {
        let g = self.gravity;
        let p = &self.particles;
        let correction: f64 = p
            .force
            .iter()
            .zip(&p.torque)
            .zip(p.inv_mass.iter().zip(&p.inv_inertia))
            .zip(&self.elastic)
            .map(|(((f, t), (im, ii)), e)| {
                let dv = [
                    h * (f[0] * im + g[0]),
                    h * (f[1] * im + g[1]),
                    h * (f[2] * im + g[2]),
                ];
                dot(&sub(f, e), &dv) + h * ii * dot(t, t)
            })
            .sum();
        if let Some(d) = &mut self.dissipation {
            *d -= correction;
        }
    }

    fn measure_due(&self, step: u64) -> bool {
        self.measure_dissipation_every > 0 && step.is_multiple_of(self.measure_dissipation_every)
    }

    /// Advances one step.
    pub fn step(&mut self) {
        match self.integrator {
            Integrator::VelocityVerlet => {
                // LIGGGHTS `fix nve/sphere`: half kick, drift, forces, half kick.
                self.prepare();
                let t0 = Instant::now();
                let moved2 = self.kick_drift(0.5 * self.dt, self.dt);
                self.time = (self.step + 1) as f64 * self.dt;
                self.timers.integration += t0.elapsed().as_secs_f64();
                // These forces belong to the state the step ends in, the one recorded next.
                self.measuring = self.measure_due(self.step + 1);
                self.forces_after(Some(moved2));
                if self.measuring {
                    self.rate_at_full_step_velocities(0.5 * self.dt);
                }
                self.measuring = false;
                let t1 = Instant::now();
                self.kick(0.5 * self.dt);
                self.timers.integration += t1.elapsed().as_secs_f64();
            }
            Integrator::Euler => {
                // Seed eqs. 10–12: v = v₀ + a Δt, r = r₀ + v Δt (with the new v), ω = ω₀ + α Δt.
                // The forces are those of the state the step starts from: a dissipation rate
                // recorded after this step belongs to the step before.
                self.measuring = self.measure_due(self.step + 1);
                self.compute_forces();
                self.measuring = false;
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
        let g = self.gravity;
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
    /// [`Simulation::kick`] followed by [`Simulation::drift`]. The same pass measures how far each particle has moved
    /// since the last neighbour build, so the rebuild check reads no memory of its own; returns
    /// the largest squared displacement (0 when there was no build yet; a maximum, so the same
    /// for any split into threads).
    fn kick_drift(&mut self, h: f64, dt: f64) -> f64 {
        let g = self.gravity;
        let p = &mut self.particles;
        let at_build = &self.pos_at_build;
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

    /// The time the tangential springs advance by in the force evaluation under way.
    fn spring_dt(&self) -> f64 {
        if self.springs_held {
            0.0
        } else {
            self.dt
        }
    }

    /// Forces are evaluated (for the first step, and for recording at t = 0).
    ///
    /// A contact present at t = 0 (a settled packing) has not moved yet, so this evaluation
    /// leaves its spring at zero: each step then advances it by v_t Δt once, as LIGGGHTS does
    /// (its setup evaluation does not update the shear history). Advancing it here as well gave
    /// every such contact one increment too many, and a packing's first step a tangential force
    /// LIGGGHTS does not have (docs/engines.md, "The first force evaluation").
    pub fn prepare(&mut self) {
        if !self.forces_ready {
            debug_assert!(
                !self.measuring,
                "the dissipation rate divides by the spring step"
            );
            self.springs_held = true;
            self.compute_forces();
            self.springs_held = false;
            if self.integrator == Integrator::Euler {
                self.forces_ready = false;
            }
        }
    }

    /// Kinetic energies (translational, rotational) and gravitational potential −Σ m g·x, J,
    /// summed block by block in a fixed order.
    pub fn energies(&self) -> [f64; 3] {
        let p = &self.particles;
        let g = self.gravity;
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

    /// The elastic energy stored in the contacts, J: normal springs (½ k_n δ² for the linear law,
    /// ∫F dδ = 2/5 F δ for Hertz, F ∝ δ^3/2) and tangential springs (½ k_t |ξ|²). One pass over
    /// the lists, in a fixed order; the guards take it once, at the start, as energy the run may
    /// release.
    pub fn elastic_energy(&self) -> f64 {
        with_law!(&*self.laws, t => self.elastic_energy_with(t))
    }

    /// [`Simulation::elastic_energy`] under the law `L`.
    fn elastic_energy_with<L: PairLaw>(&self, laws: &Tables<L>) -> f64 {
        let p = &self.particles;
        let nm = self.n_materials;
        let share = L::ENERGY_SHARE;
        let spring = |c: &Coefficients, overlap: f64, shear: &[f64; 3]| {
            share * c.elastic * overlap + 0.5 * c.k_t * dot(shear, shear)
        };
        let mut e = 0.0;
        for i in 0..self.list.row_start.len().saturating_sub(1) {
            for q in self.list.row_start[i] as usize..self.list.row_start[i + 1] as usize {
                let j = self.list.j[q] as usize;
                let d = sub(&p.pos[j], &p.pos[i]);
                let rs = p.radius[i] + p.radius[j];
                let overlap = rs - dot(&d, &d).sqrt();
                if overlap <= 0.0 {
                    continue;
                }
                let law = &laws.particle[p.material[i] as usize * nm + p.material[j] as usize];
                let r_eff = p.radius[i] * p.radius[j] / rs;
                let m_eff = p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]);
                let c = law.coefficients(overlap, r_eff, m_eff);
                e += spring(&c, overlap, &self.shear[q]);
            }
        }
        let (mut scratch, mut found) = (Vec::new(), Vec::new());
        for (slot, &i) in self.wall_particles.iter().enumerate() {
            let i = i as usize;
            let centre = Vec3::new(p.pos[i][0], p.pos[i][1], p.pos[i][2]);
            let cands =
                &self.cands[self.cand_start[slot] as usize..self.cand_start[slot + 1] as usize];
            for cand in cands {
                let wall = &self.walls[cand.wall as usize];
                if wall.removed_by(self.time) {
                    continue;
                }
                let tris = &self.cand_tris[cand.start as usize..cand.end as usize];
                wall.contacts(
                    self.time,
                    &centre,
                    p.radius[i],
                    tris,
                    &mut scratch,
                    &mut found,
                );
                let law = &laws.wall[p.material[i] as usize * nm + wall.material as usize];
                for c in &found {
                    let k = law.coefficients(c.overlap, p.radius[i], p.mass[i]);
                    let shear = self.wall_history[slot]
                        .iter()
                        .find(|h| h.wall == cand.wall && h.key == c.key)
                        .map_or([0.0; 3], |h| h.shear);
                    e += spring(&k, c.overlap, &shear);
                }
            }
        }
        e
    }

    /// The state a checkpoint keeps: particles in internal order, the positions the neighbour
    /// list was built from, and the springs of touching contacts by identity.
    pub fn state(&self) -> SimState {
        let p = &self.particles;
        let mut pair_springs = Vec::new();
        for i in 0..self.list.row_start.len().saturating_sub(1) {
            for q in self.list.row_start[i] as usize..self.list.row_start[i + 1] as usize {
                if self.touch[q] != 0 {
                    pair_springs.push(PairSpring {
                        ids: [p.id[i], p.id[self.list.j[q] as usize]],
                        shear: self.shear[q],
                    });
                }
            }
        }
        let wall_springs = self
            .wall_particles
            .iter()
            .zip(&self.wall_history)
            .flat_map(|(&i, hist)| {
                hist.iter().map(move |h| WallSpring {
                    id: p.id[i as usize],
                    wall: h.wall,
                    feature: h.key,
                    shear: h.shear,
                })
            })
            .collect();
        SimState {
            step: self.step,
            time: self.time,
            particles: ParticleState {
                id: p.id.clone(),
                material: p.material.clone(),
                radius: p.radius.clone(),
                mass: p.mass.clone(),
                inv_mass: p.inv_mass.clone(),
                inv_inertia: p.inv_inertia.clone(),
                position: p.pos.clone(),
                velocity: p.vel.clone(),
                spin: p.omega.clone(),
                force: p.force.clone(),
                torque: p.torque.clone(),
                position_at_build: self.pos_at_build.clone(),
            },
            forces_ready: self.forces_ready,
            dissipation: self.dissipation,
            neighbour_builds: self.counts.builds,
            time_at_build: self.time_at_build,
            pair_springs,
            wall_springs,
        }
    }

    /// Puts a checkpoint's state into a simulation of the same case, so that stepping on gives
    /// bitwise what the checkpointed run gave: the neighbour list and wall candidates are rebuilt
    /// from the positions and time of the last build, exactly as that build made them (same
    /// inputs, same order), and each spring goes back onto its pair. Errors say what does not
    /// fit the case.
    pub fn restore(&mut self, s: &SimState) -> Result<(), String> {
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
        if let Some(&m) = q.material.iter().find(|&&m| m as usize >= self.n_materials) {
            return Err(format!(
                "it names material {m}, the case has {}",
                self.n_materials
            ));
        }
        self.particles = Particles {
            id: q.id.clone(),
            material: q.material.clone(),
            radius: q.radius.clone(),
            mass: q.mass.clone(),
            inv_mass: q.inv_mass.clone(),
            inv_inertia: q.inv_inertia.clone(),
            pos: q.position.clone(),
            vel: q.velocity.clone(),
            omega: q.spin.clone(),
            force: q.force.clone(),
            torque: q.torque.clone(),
        };
        self.step = s.step;
        self.time = s.time;
        self.forces_ready = s.forces_ready;
        self.dissipation = s.dissipation;
        self.counts.builds = s.neighbour_builds;
        self.time_at_build = s.time_at_build;
        self.pos_at_build = q.position_at_build.clone();
        let rmax = self.particles.radius.iter().cloned().fold(0.0, f64::max);
        let grid = CellGrid::new(&self.pos_at_build, 2.0 * rmax + self.skin);
        self.list = build(&grid, &self.pos_at_build, &self.particles.radius, self.skin);
        let m = self.list.len();
        self.shear = vec![[0.0; 3]; m];
        self.touch = vec![0; m];
        self.share = vec![[[0.0; 3]; 2]; self.list.rev_pair.len()];
        self.counts.pairs = m as u64;
        let index: HashMap<u64, u32> = self
            .particles
            .id
            .iter()
            .enumerate()
            .map(|(k, &id)| (id, k as u32))
            .collect();
        for sp in &s.pair_springs {
            let (a, b) = (index.get(&sp.ids[0]), index.get(&sp.ids[1]));
            let slot = match (a, b) {
                (Some(&a), Some(&b)) => self.list.find(a as usize, b),
                _ => None,
            };
            let Some(slot) = slot else {
                return Err(format!(
                    "the spring of particles {} and {} has no pair in the rebuilt neighbour list",
                    sp.ids[0], sp.ids[1]
                ));
            };
            self.shear[slot] = sp.shear;
            self.touch[slot] = 1;
        }
        self.set_wall_candidates(self.time_at_build);
        let mut slot_of = vec![u32::MAX; n];
        for (c, &i) in self.wall_particles.iter().enumerate() {
            slot_of[i as usize] = c as u32;
        }
        self.wall_history = vec![Vec::new(); self.wall_particles.len()];
        for w in &s.wall_springs {
            let slot = index.get(&w.id).map_or(u32::MAX, |&i| slot_of[i as usize]);
            if slot == u32::MAX || w.wall as usize >= self.walls.len() {
                return Err(format!(
                    "the spring of particle {} on wall {} is not within reach of that wall",
                    w.id, w.wall
                ));
            }
            self.wall_history[slot as usize].push(WallHistory {
                wall: w.wall,
                key: w.feature,
                shear: w.shear,
            });
        }
        self.wall_force = vec![[0.0; 3]; self.wall_particles.len()];
        self.wall_torque = vec![[0.0; 3]; self.wall_particles.len()];
        self.set_wall_speed();
        Ok(())
    }
}
