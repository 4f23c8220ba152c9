//! The time loop of the native engine: neighbour list upkeep, contact forces between particles and
//! with walls, and the integrators.
//!
//! Determinism: all work is split into fixed blocks of [`BLOCK`] particles, independent of the
//! thread count. A pair's force is computed once (half list); the row's particle i adds it
//! directly, and so does the partner j when it lies in the same pair block; otherwise j's share
//! is stored per pair and gathered afterwards in pair order. Sums
//! over particles (energies, wall loads) are reduced block by block in block order. Hence the same
//! case gives bitwise the same result on any number of threads.

use std::time::Instant;

use rayon::prelude::*;

use super::neighbor::{build, cell_order, CellGrid, PairList, BLOCK};

/// Particles near walls handled together in the wall pass (fixed, for determinism).
const WALL_BLOCK: usize = 128;
use super::store::Particles;
use crate::case::{Case, Integrator, LawKind};
use crate::geometry::mesh::MeshContact;
use crate::geometry::walls::{WallBody, WallContact, WallMotion};
use crate::geometry::Vec3;
use crate::physics::contact::{
    hertz_coefficients, linear_coefficients, normal_force, tangential_force, Coefficients,
    CoulombLimit, HertzParams, LeverArm, LinearParams,
};

/// The parameters of one material pair, flattened for the force loop.
#[derive(Clone, Copy, Debug, Default)]
struct LawParams {
    k_n: f64,
    k_t: f64,
    eta_n: f64,
    eta_t: f64,
    e_star: f64,
    g_star: f64,
    beta: f64,
    mu: f64,
}

impl LawParams {
    #[inline(always)]
    fn coefficients(&self, hertz: bool, overlap: f64, r_eff: f64, m_eff: f64) -> Coefficients {
        if hertz {
            hertz_coefficients(
                &HertzParams {
                    e_star: self.e_star,
                    g_star: self.g_star,
                    beta: self.beta,
                },
                overlap,
                r_eff,
                m_eff,
            )
        } else {
            linear_coefficients(
                &LinearParams {
                    k_n: self.k_n,
                    k_t: self.k_t,
                    eta_n: self.eta_n,
                    eta_t: self.eta_t,
                },
                overlap,
            )
        }
    }
}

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
    measuring: bool,
    pair_dissipation: f64,
    /// The elastic part of the contact force on each particle, filled when measuring (see
    /// [`Simulation::rate_at_full_step_velocities`]).
    elastic: Vec<[f64; 3]>,
    integrator: Integrator,
    gravity: [f64; 3],
    skin: f64,
    hertz: bool,
    attraction: bool,
    coulomb: CoulombLimit,
    /// 0.5 when the contact point is at the overlap's middle (c = r − δ/2), 0 for c = r.
    lever: f64,
    n_materials: usize,
    pp: Vec<LawParams>,
    pw: Vec<LawParams>,
    list: PairList,
    shear: Vec<[f64; 3]>,
    touch: Vec<u8>,
    fj: Vec<[f64; 3]>,
    tj: Vec<[f64; 3]>,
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
    /// The fluid's force on the particles, added at the end of every force evaluation (the gas
    /// phase; [`crate::fluid::Dry`], which adds nothing, for a dry run).
    pub coupling: Box<dyn crate::fluid::Coupling>,
}

fn flatten(p: Option<&crate::case::PairParams>) -> LawParams {
    let Some(p) = p else {
        return LawParams::default();
    };
    let mut out = LawParams {
        mu: p.mu,
        ..LawParams::default()
    };
    if let Some(l) = p.linear {
        out.k_n = l.k_n;
        out.k_t = l.k_t;
        out.eta_n = l.eta_n;
        out.eta_t = l.eta_t;
    }
    if let Some(h) = p.hertz {
        out.e_star = h.e_star;
        out.g_star = h.g_star;
        out.beta = h.beta;
    }
    out
}

#[inline(always)]
fn sub(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline(always)]
fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn add_to(a: &mut [f64; 3], b: &[f64; 3]) {
    a[0] += b[0];
    a[1] += b[1];
    a[2] += b[2];
}

/// The relative velocity split, the contact forces, and the torque arm of one contact.
/// Returns (force on i, n × F_t, F_n, the law's coefficients at this overlap).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn contact(
    law: &LawParams,
    hertz: bool,
    attraction: bool,
    n: &[f64; 3],
    overlap: f64,
    v_rel: &[f64; 3],
    r_eff: f64,
    m_eff: f64,
    shear: &mut [f64; 3],
    dt: f64,
    coulomb: CoulombLimit,
) -> ([f64; 3], [f64; 3], f64, Coefficients) {
    let v_n = dot(v_rel, n);
    let v_t = [
        v_rel[0] - v_n * n[0],
        v_rel[1] - v_n * n[1],
        v_rel[2] - v_n * n[2],
    ];
    let c = law.coefficients(hertz, overlap, r_eff, m_eff);
    let f_n = normal_force(&c, v_n, attraction);
    let f_t = tangential_force(&c, shear, n, &v_t, f_n, law.mu, dt, coulomb);
    let f = [
        -f_n * n[0] + f_t[0],
        -f_n * n[1] + f_t[1],
        -f_n * n[2] + f_t[2],
    ];
    (f, cross(n, &f_t), f_n, c)
}

/// The rate at which one contact dissipates energy, W: the power the contact force takes out of
/// the relative motion, less what goes into its springs. Normal: (F_n − F_elastic)·δ̇ (the dashpot,
/// or the spring energy lost while the force is clipped at zero); tangential: −F_t·v_t less the
/// change of the spring energy ½k_t|ξ|² over the step (the dashpot while sticking, Coulomb sliding
/// when the spring is reset). At steady state in a mill their sum over all contacts balances the
/// drive power τω (VERIFICATION.md §5), a check that the contact bookkeeping loses nothing.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn dissipation_rate(
    f: &[f64; 3],
    f_n: f64,
    c: &Coefficients,
    n: &[f64; 3],
    v_rel: &[f64; 3],
    shear_before: &[f64; 3],
    shear_after: &[f64; 3],
    dt: f64,
) -> f64 {
    let v_n = dot(v_rel, n);
    // −F·v_rel over the contact: the normal part of F on i is −F_n n, so −F·v_rel = F_n v_n − F_t·v_t.
    let work = -dot(f, v_rel);
    let spring = 0.5 * c.k_t * (dot(shear_after, shear_after) - dot(shear_before, shear_before));
    debug_assert!(f_n.is_finite());
    work - c.elastic * v_n - spring / dt
}

impl Simulation {
    /// A simulation at t = 0 of the case's initial state.
    pub fn new(case: &Case) -> Simulation {
        let particles = Particles::new(&case.spheres, &case.materials);
        let n = case.materials.len();
        let pp = (0..n * n)
            .map(|k| flatten(case.pairs.particle[k].as_ref()))
            .collect();
        let pw = (0..n * n)
            .map(|k| flatten(case.pairs.wall[k].as_ref()))
            .collect();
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
            measuring: false,
            pair_dissipation: 0.0,
            elastic: Vec::new(),
            integrator: case.integrator,
            gravity: case.gravity,
            skin: case.skin,
            hertz: case.law == LawKind::Hertz,
            attraction: case.attraction,
            coulomb: case.file.contact.coulomb_limit,
            lever: match case.file.contact.lever_arm {
                LeverArm::Radius => 0.0,
                LeverArm::OverlapMidpoint => 0.5,
            },
            n_materials: n,
            pp,
            pw,
            list: PairList::default(),
            shear: Vec::new(),
            touch: Vec::new(),
            fj: Vec::new(),
            tj: Vec::new(),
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
            coupling: Box::new(crate::fluid::Dry),
        }
    }

    /// Whether some particle, or some wall, has moved far enough to invalidate the list.
    fn needs_rebuild(&self) -> bool {
        if self.pos_at_build.len() != self.particles.len() || self.counts.builds == 0 {
            return true;
        }
        let max2 = self
            .particles
            .pos
            .par_iter()
            .zip(self.pos_at_build.par_iter())
            .with_min_len(BLOCK)
            .map(|(p, q)| {
                let d = sub(p, q);
                dot(&d, &d)
            })
            .reduce(|| 0.0, f64::max);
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
        self.fj = vec![[0.0; 3]; m];
        self.tj = vec![[0.0; 3]; m];
        for (a, b, s) in carried {
            if let Some(q) = self.list.find(a as usize, b) {
                self.shear[q] = s;
                self.touch[q] = 1;
            }
        }
        self.build_wall_candidates();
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
        self.pos_at_build = self.particles.pos.clone();
        self.time_at_build = self.time;
        let reach = rmax + self.skin;
        self.wall_speed = self
            .walls
            .iter()
            .map(|w| w.surface_speed_bound(self.particles.pos.iter(), reach))
            .collect();
        self.counts.builds += 1;
        self.counts.pairs = m as u64;
    }

    fn build_wall_candidates(&mut self) {
        let n = self.particles.len();
        let walls = &self.walls;
        let p = &self.particles;
        let t = self.time;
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
                    let c = Vec3::new(p.pos[i][0], p.pos[i][1], p.pos[i][2]);
                    for (w, wall) in walls.iter().enumerate() {
                        if wall.candidates(t, &c, p.radius[i] + skin, &mut found) {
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
        let t0 = Instant::now();
        if self.needs_rebuild() {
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
        let n = self.particles.len();
        let block = self.list.block;
        let nblocks = n.div_ceil(block);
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
        let list = &self.list;
        let (hertz, attraction, dt, nm) = (self.hertz, self.attraction, self.dt, self.n_materials);
        let (coulomb, lever, measuring) = (self.coulomb, self.lever, self.measuring);
        let pp = &self.pp;
        // Split the per-pair and per-particle outputs into the blocks' disjoint ranges.
        let mut jobs = Vec::with_capacity(nblocks);
        {
            let mut shear = self.shear.as_mut_slice();
            let mut touch = self.touch.as_mut_slice();
            let mut fj = self.fj.as_mut_slice();
            let mut tj = self.tj.as_mut_slice();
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
                let (f, rest) = std::mem::take(&mut fj).split_at_mut(pairs);
                fj = rest;
                let (tq, rest) = std::mem::take(&mut tj).split_at_mut(pairs);
                tj = rest;
                let (fo, rest) = std::mem::take(&mut force).split_at_mut(hi - lo);
                force = rest;
                let (tor, rest) = std::mem::take(&mut torque).split_at_mut(hi - lo);
                torque = rest;
                jobs.push((lo, hi, s, to, f, tq, fo, tor));
            }
        }
        let (contacts, power) = jobs
            .into_par_iter()
            .map(|(lo, hi, shear, touch, fj, tj, force, torque)| {
                let base = list.row_start[lo] as usize;
                let mut contacts = 0u64;
                let mut power = 0.0;
                // Partners inside the block get their share here, in row order; the others
                // through the per-pair store and the gather.
                force.fill([0.0; 3]);
                torque.fill([0.0; 3]);
                for i in lo..hi {
                    let pi = pos[i];
                    let vi = vel[i];
                    let wi = omega[i];
                    let ri = radius[i];
                    let mi = mass[i];
                    let row_law = &pp[material[i] as usize * nm..(material[i] as usize + 1) * nm];
                    let mut fi = [0.0; 3];
                    let mut ti = [0.0; 3];
                    let (q0, q1) = (list.row_start[i] as usize, list.row_start[i + 1] as usize);
                    let row = list.j[q0..q1]
                        .iter()
                        .zip(shear[q0 - base..q1 - base].iter_mut())
                        .zip(touch[q0 - base..q1 - base].iter_mut())
                        .zip(
                            fj[q0 - base..q1 - base]
                                .iter_mut()
                                .zip(tj[q0 - base..q1 - base].iter_mut()),
                        );
                    for (((&j, shear), touch), (fj, tj)) in row {
                        let j = j as usize;
                        let d = sub(&pos[j], &pi);
                        let d2 = dot(&d, &d);
                        let rj = radius[j];
                        let rs = ri + rj;
                        if d2 >= rs * rs {
                            // A contact that just ended: forget its spring and its share for j
                            // (the gather adds every pair's share without testing).
                            if *touch != 0 {
                                if measuring && !hertz {
                                    // The spring's energy is lost when the contact ends.
                                    let k_t = row_law[material[j] as usize].k_t;
                                    power += 0.5 * k_t * dot(shear, shear) / dt;
                                }
                                *touch = 0;
                                *shear = [0.0; 3];
                                *fj = [0.0; 3];
                                *tj = [0.0; 3];
                            }
                            continue;
                        }
                        contacts += 1;
                        *touch = 1;
                        let dist = d2.sqrt();
                        let inv = 1.0 / dist;
                        let nv = [d[0] * inv, d[1] * inv, d[2] * inv];
                        let overlap = rs - dist;
                        let ci = ri - lever * overlap;
                        let cj = rj - lever * overlap;
                        let vj = vel[j];
                        let wj = omega[j];
                        let w = [
                            ci * wi[0] + cj * wj[0],
                            ci * wi[1] + cj * wj[1],
                            ci * wi[2] + cj * wj[2],
                        ];
                        let wxn = cross(&w, &nv);
                        let v_rel = [
                            vi[0] - vj[0] + wxn[0],
                            vi[1] - vj[1] + wxn[1],
                            vi[2] - vj[2] + wxn[2],
                        ];
                        let law = &row_law[material[j] as usize];
                        // Only Hertz needs R* and m* (two divisions per contact).
                        let (r_eff, m_eff) = if hertz {
                            (ri * rj / rs, mi * mass[j] / (mi + mass[j]))
                        } else {
                            (0.0, 0.0)
                        };
                        let before = *shear;
                        let (f, nft, f_n, c) = contact(
                            law, hertz, attraction, &nv, overlap, &v_rel, r_eff, m_eff, shear, dt,
                            coulomb,
                        );
                        if measuring {
                            power += dissipation_rate(&f, f_n, &c, &nv, &v_rel, &before, shear, dt);
                        }
                        add_to(&mut fi, &f);
                        ti[0] += ci * nft[0];
                        ti[1] += ci * nft[1];
                        ti[2] += ci * nft[2];
                        let fjk = [-f[0], -f[1], -f[2]];
                        let tjk = [cj * nft[0], cj * nft[1], cj * nft[2]];
                        if j < hi {
                            add_to(&mut force[j - lo], &fjk);
                            add_to(&mut torque[j - lo], &tjk);
                        } else {
                            *fj = fjk;
                            *tj = tjk;
                        }
                    }
                    add_to(&mut force[i - lo], &fi);
                    add_to(&mut torque[i - lo], &ti);
                }
                (contacts, power)
            })
            .collect::<Vec<_>>()
            .into_iter()
            // Summed in block order, so the figure does not depend on the thread count.
            .fold((0u64, 0.0), |(c, p), (cb, pb)| (c + cb, p + pb));
        self.counts.particle_contacts = contacts;
        self.pair_dissipation = power;
    }

    /// Adds the shares of pairs whose row lies in another pair block.
    fn gather(&mut self) {
        let list = &self.list;
        let (fj, tj) = (&self.fj, &self.tj);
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
                        add_to(&mut fs, &fj[q as usize]);
                        add_to(&mut ts, &tj[q as usize]);
                    }
                    *f = fs;
                    *tq = ts;
                }
            });
    }

    /// Particle–wall contacts of the particles within reach of a wall, in fixed blocks of that
    /// list; their forces are then added to the particles in list order.
    fn wall_forces(&mut self) {
        let nwalls = self.walls.len();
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
        let (hertz, attraction, dt, nm, t) = (
            self.hertz,
            self.attraction,
            self.dt,
            self.n_materials,
            self.time,
        );
        let (coulomb, lever, measuring) = (self.coulomb, self.lever, self.measuring);
        let pw = &self.pw;
        type Elastic = Vec<(u32, [f64; 3])>;
        let per_block: Vec<(Vec<WallLoad>, u64, f64, Elastic)> = self
            .wall_force
            .par_chunks_mut(WALL_BLOCK)
            .zip(self.wall_torque.par_chunks_mut(WALL_BLOCK))
            .zip(self.wall_history.par_chunks_mut(WALL_BLOCK))
            .enumerate()
            .map(|(b, ((wforce, wtorque), history))| {
                let mut loads = vec![WallLoad::default(); nwalls];
                let mut contacts = 0u64;
                let mut power = 0.0;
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
                            let (fc, nft, f_n, co) = contact(
                                law, hertz, attraction, &nv, c.overlap, &v_rel, ri, mass[i],
                                &mut shear, dt, coulomb,
                            );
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
                    if measuring && !hertz {
                        // Springs of contacts that ended lose their energy.
                        for h in hist.iter() {
                            if !next.iter().any(|n| n.wall == h.wall && n.key == h.key) {
                                let k_t = law_row[walls[h.wall as usize].material as usize].k_t;
                                power += 0.5 * k_t * dot(&h.shear, &h.shear) / dt;
                            }
                        }
                    }
                    hist.clear();
                    hist.extend_from_slice(&next);
                }
                (loads, contacts, power, elastic)
            })
            .collect();
        for (slot, &i) in who.iter().enumerate() {
            add_to(&mut force[i as usize], &self.wall_force[slot]);
            add_to(&mut torque[i as usize], &self.wall_torque[slot]);
        }
        let mut loads = vec![WallLoad::default(); nwalls];
        let mut contacts = 0;
        let mut power = 0.0;
        if self.measuring {
            self.pair_elastic();
        }
        for (block, c, p, e) in per_block {
            contacts += c;
            power += p;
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
        if self.measuring {
            self.dissipation = Some(self.pair_dissipation + power);
        }
    }

    /// The elastic part of the particle–particle contact forces on each particle, into
    /// `elastic` (zeroed first). Only on measuring steps: one more pass over the pair list.
    fn pair_elastic(&mut self) {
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
                let law = &self.pp[p.material[i] as usize * nm + p.material[j] as usize];
                let (r_eff, m_eff) = if self.hertz {
                    (
                        p.radius[i] * p.radius[j] / rs,
                        p.mass[i] * p.mass[j] / (p.mass[i] + p.mass[j]),
                    )
                } else {
                    (0.0, 0.0)
                };
                let e = law
                    .coefficients(self.hertz, rs - dist, r_eff, m_eff)
                    .elastic
                    / dist;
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
    /// at dt = t_c/40, where the power balance of VERIFICATION.md §5 must hold to 2 %).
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
                if !self.forces_ready {
                    self.compute_forces();
                }
                let t0 = Instant::now();
                self.kick(0.5 * self.dt);
                self.drift(self.dt);
                self.time = (self.step + 1) as f64 * self.dt;
                self.timers.integration += t0.elapsed().as_secs_f64();
                // These forces belong to the state the step ends in, the one recorded next.
                self.measuring = self.measure_due(self.step + 1);
                self.compute_forces();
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

    /// v += h (F/m + g), ω += h T/I.
    fn kick(&mut self, h: f64) {
        let g = self.gravity;
        let p = &mut self.particles;
        p.vel
            .par_iter_mut()
            .zip(p.omega.par_iter_mut())
            .zip(p.force.par_iter())
            .zip(p.torque.par_iter())
            .zip(p.inv_mass.par_iter().zip(p.inv_inertia.par_iter()))
            .with_min_len(BLOCK)
            .for_each(|((((v, w), f), t), (im, ii))| {
                for k in 0..3 {
                    v[k] += h * (f[k] * im + g[k]);
                    w[k] += h * t[k] * ii;
                }
            });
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
    pub fn prepare(&mut self) {
        if !self.forces_ready {
            self.compute_forces();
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
}
