//! The time loop of the native engine: neighbour list upkeep, contact forces between particles and
//! with walls, and the integrators.
//!
//! Determinism: all work is split into fixed blocks of [`BLOCK`] particles, independent of the
//! thread count. A pair's force is computed once (half list); the row's particle i adds it
//! directly, the partner j's share is stored per pair and gathered afterwards in pair order. Sums
//! over particles (energies, wall loads) are reduced block by block in block order. Hence the same
//! case gives bitwise the same result on any number of threads.

use std::time::Instant;

use rayon::prelude::*;

use super::neighbor::{build, cell_order, CellGrid, PairList, BLOCK};
use super::store::Particles;
use crate::case::{Case, Integrator, LawKind};
use crate::geometry::mesh::MeshContact;
use crate::geometry::walls::{WallBody, WallContact, WallMotion};
use crate::geometry::Vec3;
use crate::physics::contact::{
    hertz_coefficients, linear_coefficients, normal_force, tangential_force, Coefficients,
    HertzParams, LinearParams,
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
    integrator: Integrator,
    gravity: [f64; 3],
    skin: f64,
    hertz: bool,
    attraction: bool,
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
    cand_start: Vec<u32>,
    cands: Vec<WallCandidate>,
    cand_tris: Vec<u32>,
    wall_history: Vec<Vec<WallHistory>>,
    forces_ready: bool,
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
/// Returns (force on i, n × F_t, F_n).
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
) -> ([f64; 3], [f64; 3], f64) {
    let v_n = dot(v_rel, n);
    let v_t = [
        v_rel[0] - v_n * n[0],
        v_rel[1] - v_n * n[1],
        v_rel[2] - v_n * n[2],
    ];
    let c = law.coefficients(hertz, overlap, r_eff, m_eff);
    let f_n = normal_force(&c, v_n, attraction);
    let f_t = tangential_force(&c, shear, n, &v_t, f_n, law.mu, dt, true);
    let f = [
        -f_n * n[0] + f_t[0],
        -f_n * n[1] + f_t[1],
        -f_n * n[2] + f_t[2],
    ];
    (f, cross(n, &f_t), f_n)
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
        let count = particles.len();
        Simulation {
            wall_history: vec![Vec::new(); count],
            particles,
            walls: case.walls.clone(),
            time: 0.0,
            step: 0,
            dt: case.dt,
            wall_loads: vec![WallLoad::default(); case.walls.len()],
            timers: Timers::default(),
            counts: Counts::default(),
            integrator: case.integrator,
            gravity: case.gravity,
            skin: case.skin,
            hertz: case.law == LawKind::Hertz,
            attraction: case.attraction,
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
            cand_start: vec![0],
            cands: Vec::new(),
            cand_tris: Vec::new(),
            forces_ready: false,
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
        self.particles.permute(&order);
        let old_hist = std::mem::take(&mut self.wall_history);
        let mut old_hist: Vec<Option<Vec<WallHistory>>> = old_hist.into_iter().map(Some).collect();
        self.wall_history = order
            .iter()
            .map(|&o| old_hist[o as usize].take().unwrap_or_default())
            .collect();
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
        let blocks: Vec<(Vec<u32>, Vec<WallCandidate>, Vec<u32>)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let mut counts = Vec::new();
                let mut cands = Vec::new();
                let mut tris = Vec::new();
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
                    counts.push((cands.len() - before) as u32);
                }
                (counts, cands, tris)
            })
            .collect();
        self.cand_start = Vec::with_capacity(n + 1);
        self.cand_start.push(0);
        self.cands.clear();
        self.cand_tris.clear();
        for (counts, cands, tris) in blocks {
            let offset = self.cand_tris.len() as u32;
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
        self.gather_and_walls();
        self.timers.walls += t2.elapsed().as_secs_f64();
        self.forces_ready = true;
    }

    /// Particle–particle contacts, one block of rows at a time.
    fn pair_forces(&mut self) {
        let n = self.particles.len();
        let nblocks = n.div_ceil(BLOCK);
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
                let lo = b * BLOCK;
                let hi = ((b + 1) * BLOCK).min(n);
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
        let contacts: u64 = jobs
            .into_par_iter()
            .map(|(lo, hi, shear, touch, fj, tj, force, torque)| {
                let base = list.row_start[lo] as usize;
                let mut contacts = 0u64;
                for i in lo..hi {
                    let pi = pos[i];
                    let vi = vel[i];
                    let wi = omega[i];
                    let ri = radius[i];
                    let mi = mass[i];
                    let row_law = &pp[material[i] as usize * nm..(material[i] as usize + 1) * nm];
                    let mut fi = [0.0; 3];
                    let mut ti = [0.0; 3];
                    for q in list.row_start[i] as usize..list.row_start[i + 1] as usize {
                        let k = q - base;
                        let j = list.j[q] as usize;
                        let d = sub(&pos[j], &pi);
                        let d2 = dot(&d, &d);
                        let rj = radius[j];
                        let rs = ri + rj;
                        if d2 >= rs * rs {
                            if touch[k] != 0 {
                                touch[k] = 0;
                                shear[k] = [0.0; 3];
                            }
                            continue;
                        }
                        contacts += 1;
                        touch[k] = 1;
                        let dist = d2.sqrt();
                        let inv = 1.0 / dist;
                        let nv = [d[0] * inv, d[1] * inv, d[2] * inv];
                        let overlap = rs - dist;
                        let ci = ri - 0.5 * overlap;
                        let cj = rj - 0.5 * overlap;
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
                        let mj = mass[j];
                        let law = &row_law[material[j] as usize];
                        let (f, nft, _) = contact(
                            law,
                            hertz,
                            attraction,
                            &nv,
                            overlap,
                            &v_rel,
                            ri * rj / rs,
                            mi * mj / (mi + mj),
                            &mut shear[k],
                            dt,
                        );
                        add_to(&mut fi, &f);
                        ti[0] += ci * nft[0];
                        ti[1] += ci * nft[1];
                        ti[2] += ci * nft[2];
                        fj[k] = [-f[0], -f[1], -f[2]];
                        tj[k] = [cj * nft[0], cj * nft[1], cj * nft[2]];
                    }
                    force[i - lo] = fi;
                    torque[i - lo] = ti;
                }
                contacts
            })
            .sum();
        self.counts.particle_contacts = contacts;
    }

    /// Adds the partners' shares of the pair forces, then the wall contacts, particle by particle.
    fn gather_and_walls(&mut self) {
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
        let list = &self.list;
        let (touch, fj, tj) = (&self.touch, &self.fj, &self.tj);
        let (cand_start, cands, cand_tris) = (&self.cand_start, &self.cands, &self.cand_tris);
        let walls = &self.walls;
        let (hertz, attraction, dt, nm, t) = (
            self.hertz,
            self.attraction,
            self.dt,
            self.n_materials,
            self.time,
        );
        let pw = &self.pw;
        let jobs: Vec<_> = force
            .chunks_mut(BLOCK)
            .zip(torque.chunks_mut(BLOCK))
            .zip(self.wall_history.chunks_mut(BLOCK))
            .enumerate()
            .collect();
        let per_block: Vec<(Vec<WallLoad>, u64)> = jobs
            .into_par_iter()
            .map(|(b, ((force, torque), history))| {
                let lo = b * BLOCK;
                let mut loads = vec![WallLoad::default(); nwalls];
                let mut contacts = 0u64;
                let mut scratch: Vec<MeshContact> = Vec::new();
                let mut found: Vec<WallContact> = Vec::new();
                let mut next: Vec<WallHistory> = Vec::new();
                for (k, ((f, tq), hist)) in force
                    .iter_mut()
                    .zip(torque.iter_mut())
                    .zip(history.iter_mut())
                    .enumerate()
                {
                    let i = lo + k;
                    for r in list.rev_start[i] as usize..list.rev_start[i + 1] as usize {
                        let q = list.rev_pair[r] as usize;
                        if touch[q] != 0 {
                            add_to(f, &fj[q]);
                            add_to(tq, &tj[q]);
                        }
                    }
                    let (c0, c1) = (cand_start[i] as usize, cand_start[i + 1] as usize);
                    if c0 == c1 {
                        if !hist.is_empty() {
                            hist.clear();
                        }
                        continue;
                    }
                    next.clear();
                    let centre = Vec3::new(pos[i][0], pos[i][1], pos[i][2]);
                    let ri = radius[i];
                    let law_row = &pw[material[i] as usize * nm..(material[i] as usize + 1) * nm];
                    for cand in &cands[c0..c1] {
                        let wall = &walls[cand.wall as usize];
                        let tris = &cand_tris[cand.start as usize..cand.end as usize];
                        wall.contacts(t, &centre, ri, tris, &mut scratch, &mut found);
                        let law = &law_row[wall.material as usize];
                        let unmatched_old = |key: u64| !found.iter().any(|c| c.key == key);
                        for c in &found {
                            contacts += 1;
                            // The spring of this feature; a contact that moved to a neighbouring
                            // feature (rolling across a mesh edge) keeps the spring it had.
                            let mut shear = hist
                                .iter()
                                .find(|h| h.wall == cand.wall && h.key == c.key)
                                .map(|h| h.shear);
                            if shear.is_none() && found.len() == 1 {
                                let olds: Vec<&WallHistory> = hist
                                    .iter()
                                    .filter(|h| h.wall == cand.wall && unmatched_old(h.key))
                                    .collect();
                                if olds.len() == 1 {
                                    shear = Some(olds[0].shear);
                                }
                            }
                            let mut shear = shear.unwrap_or([0.0; 3]);
                            let nv = [c.normal.x, c.normal.y, c.normal.z];
                            let ci = ri - 0.5 * c.overlap;
                            let vw = wall.surface_velocity(&c.point);
                            let wxn =
                                cross(&[ci * omega[i][0], ci * omega[i][1], ci * omega[i][2]], &nv);
                            let v_rel = [
                                vel[i][0] - vw.x + wxn[0],
                                vel[i][1] - vw.y + wxn[1],
                                vel[i][2] - vw.z + wxn[2],
                            ];
                            let (fc, nft, _) = contact(
                                law, hertz, attraction, &nv, c.overlap, &v_rel, ri, mass[i],
                                &mut shear, dt,
                            );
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
                    hist.clear();
                    hist.extend_from_slice(&next);
                }
                (loads, contacts)
            })
            .collect();
        let mut loads = vec![WallLoad::default(); nwalls];
        let mut contacts = 0;
        for (block, c) in per_block {
            contacts += c;
            for (l, b) in loads.iter_mut().zip(block) {
                add_to(&mut l.force, &b.force);
                add_to(&mut l.torque, &b.torque);
            }
        }
        self.wall_loads = loads;
        self.counts.wall_contacts = contacts;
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
                self.compute_forces();
                let t1 = Instant::now();
                self.kick(0.5 * self.dt);
                self.timers.integration += t1.elapsed().as_secs_f64();
            }
            Integrator::Euler => {
                // Seed eqs. 10–12: v = v₀ + a Δt, r = r₀ + v Δt (with the new v), ω = ω₀ + α Δt.
                self.compute_forces();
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
