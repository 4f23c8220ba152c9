//! The particle–wall contacts of a native run: the walls within reach of each particle at the
//! last neighbour build, each contact's spring ([`EdgeCarry`]), and the wall stage of a step
//! ([`WallContacts::forces`]): each particle within reach of a wall, in fixed blocks of that
//! list, its contacts computed by [`wall_contact`] (the wall's mirror of the pair pass's
//! `pair_contact`, the same law kernel), their forces added to the particles in list order and
//! the loads on the walls summed block by block in block order (docs/design.md, "Determinism").

use rayon::prelude::*;

use super::edge_carry::{EdgeCarry, WallHistory};
use super::law::{dissipation_rate, with_law, LawState, PairLaw, Tables};
use super::measure::Measurement;
use super::neighbor::BLOCK;
use super::pair_contacts::stored_energy;
use super::sim::{worse, Touching, WallLoad, Worst};
use crate::geometry::mesh::MeshContact;
use crate::geometry::walls::{Pose, WallBody, WallContact, WallMotion};
use crate::geometry::Vec3;
use crate::io::checkpoint::WallSpring;
use crate::particles::Particles;
use crate::physics::contact::{ContactLaw, Forces, History, Touch, MAX_HISTORY};
use crate::physics::real::{add_to, cross, sub};

/// Particles near walls handled together in the wall pass (fixed, for determinism).
const WALL_BLOCK: usize = 128;

/// One wall a particle may touch, with its candidate triangles `tris[start..end]`.
#[derive(Clone, Copy, Debug)]
struct WallCandidate {
    wall: u32,
    start: u32,
    end: u32,
}

/// What the wall stage saw: the loads on each wall, the contacts, their dissipation rate
/// (measuring steps) and the largest overlap beyond the guard's limit.
pub(super) struct WallOutcome {
    pub loads: Vec<WallLoad>,
    pub contacts: u64,
    pub power: f64,
    pub worst: Worst,
}

/// The wall springs of a rebuild's old numbering, to be picked up in the new one.
pub(super) struct OldSprings {
    slot: Vec<u32>,
    history: Vec<Vec<WallHistory>>,
}

/// The particles within reach of some wall at the last build, and for each (same order) its
/// candidate walls `cands[cand_start[c]..cand_start[c + 1]]`, its wall springs and its wall
/// forces of the last evaluation.
pub(super) struct WallContacts {
    /// A bound of each wall's surface speed near the particles at the last build, m/s.
    speed: Vec<f64>,
    who: Vec<u32>,
    cand_start: Vec<u32>,
    cands: Vec<WallCandidate>,
    cand_tris: Vec<u32>,
    history: Vec<Vec<WallHistory>>,
    force: Vec<[f64; 3]>,
    torque: Vec<[f64; 3]>,
}

/// What a rebuild of the wall candidates reads: the walls, the particles' radii and their
/// positions at the build, the skin, the time.
pub(super) struct Reach<'a> {
    pub walls: &'a [WallBody],
    pub radius: &'a [f64],
    pub pos: &'a [[f64; 3]],
    pub skin: f64,
    pub t: f64,
}

impl WallContacts {
    /// No particle within reach of any of `walls` walls yet.
    pub fn new(walls: usize) -> WallContacts {
        WallContacts {
            speed: vec![0.0; walls],
            who: Vec::new(),
            cand_start: vec![0],
            cands: Vec::new(),
            cand_tris: Vec::new(),
            history: Vec::new(),
            force: Vec::new(),
            torque: Vec::new(),
        }
    }

    /// How far a wall surface may have moved in `since` seconds, m.
    pub fn moved(&self, since: f64) -> f64 {
        self.speed.iter().map(|v| v * since).fold(0.0, f64::max)
    }

    /// Takes the springs by old particle index (of `n`), before a rebuild renumbers them.
    pub fn take_springs(&mut self, n: usize) -> OldSprings {
        let mut slot = vec![u32::MAX; n];
        for (c, &i) in self.who.iter().enumerate() {
            slot[i as usize] = c as u32;
        }
        OldSprings {
            slot,
            history: std::mem::take(&mut self.history),
        }
    }

    /// The candidates after a rebuild, each particle keeping its springs (`order[new]` = old
    /// index). A particle out of reach of every wall at a build cannot touch one before the next.
    pub fn rebuilt(&mut self, at: &Reach, order: &[u32], mut old: OldSprings) {
        self.set_candidates(at);
        self.history = self
            .who
            .iter()
            .map(|&k| match old.slot[order[k as usize] as usize] {
                u32::MAX => Vec::new(),
                c => std::mem::take(&mut old.history[c as usize]),
            })
            .collect();
        self.reset_forces(at);
    }

    /// Puts a checkpoint's wall springs back onto the candidates of the last build (`index`:
    /// internal index by particle id).
    pub fn restore(
        &mut self,
        at: &Reach,
        index: &std::collections::HashMap<u64, u32>,
        springs: &[WallSpring],
    ) -> Result<(), String> {
        self.set_candidates(at);
        let mut slot_of = vec![u32::MAX; at.radius.len()];
        for (c, &i) in self.who.iter().enumerate() {
            slot_of[i as usize] = c as u32;
        }
        self.history = vec![Vec::new(); self.who.len()];
        for w in springs {
            let slot = index.get(&w.id).map_or(u32::MAX, |&i| slot_of[i as usize]);
            if slot == u32::MAX || w.wall as usize >= at.walls.len() {
                return Err(format!(
                    "the spring of particle {} on wall {} is not within reach of that wall",
                    w.id, w.wall
                ));
            }
            self.history[slot as usize].push(WallHistory {
                wall: w.wall,
                key: w.feature,
                shear: w.shear,
            });
        }
        self.reset_forces(at);
        Ok(())
    }

    /// Zeroed wall forces of the particles within reach, and each wall's speed bound.
    fn reset_forces(&mut self, at: &Reach) {
        self.force = vec![[0.0; 3]; self.who.len()];
        self.torque = vec![[0.0; 3]; self.who.len()];
        let rmax = at.radius.iter().cloned().fold(0.0, f64::max);
        let reach = rmax + at.skin;
        self.speed = at
            .walls
            .iter()
            .map(|w| w.surface_speed_bound(at.pos.iter(), reach))
            .collect();
    }

    /// The springs by particle identity, for a checkpoint.
    pub fn springs(&self, id: &[u64]) -> Vec<WallSpring> {
        self.who
            .iter()
            .zip(&self.history)
            .flat_map(|(&i, hist)| {
                hist.iter().map(move |h| WallSpring {
                    id: id[i as usize],
                    wall: h.wall,
                    feature: h.key,
                    shear: h.shear,
                })
            })
            .collect()
    }

    /// Finds the walls within reach of each particle as they stand at the build (the particles
    /// at `at.pos`, the walls at time `at.t`), in fixed blocks of particles.
    fn set_candidates(&mut self, at: &Reach) {
        let n = at.radius.len();
        type Found = (Vec<u32>, Vec<u32>, Vec<WallCandidate>, Vec<u32>);
        let blocks: Vec<Found> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let (mut who, mut counts, mut cands, mut tris) =
                    (Vec::new(), Vec::new(), Vec::new(), Vec::new());
                let mut found = Vec::new();
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    let before = cands.len();
                    let c = Vec3::new(at.pos[i][0], at.pos[i][1], at.pos[i][2]);
                    for (w, wall) in at.walls.iter().enumerate() {
                        // A wall gone by now (a gate) does not come back.
                        if wall.removed_by(at.t) {
                            continue;
                        }
                        if wall.candidates(at.t, &c, at.radius[i] + at.skin, &mut found) {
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
        self.who.clear();
        self.cand_start = vec![0];
        self.cands.clear();
        self.cand_tris.clear();
        for (who, counts, cands, tris) in blocks {
            let offset = self.cand_tris.len() as u32;
            self.who.extend_from_slice(&who);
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

    /// The candidate walls of the particle in `slot`.
    fn candidates(&self, slot: usize) -> &[WallCandidate] {
        &self.cands[self.cand_start[slot] as usize..self.cand_start[slot + 1] as usize]
    }

    /// The wall stage: every contact of the particles within reach of a wall at `step.t`, the
    /// springs advanced by `step.dt`; with a `measure`, the dissipation rate and the elastic
    /// part of each particle's wall forces (added to the pair stage's).
    pub fn forces(
        &mut self,
        law: &LawState,
        walls: &[WallBody],
        p: &mut Particles,
        step: WallStep,
        measure: Option<&mut Measurement>,
    ) -> WallOutcome {
        with_law!(&law.laws, laws => self.forces_with(laws, law, walls, p, step, measure))
    }

    /// [`WallContacts::forces`] under the law `L`.
    fn forces_with<L: PairLaw>(
        &mut self,
        laws: &Tables<L>,
        law: &LawState,
        walls: &[WallBody],
        p: &mut Particles,
        step: WallStep,
        measure: Option<&mut Measurement>,
    ) -> WallOutcome {
        let mut force = std::mem::take(&mut self.force);
        let mut torque = std::mem::take(&mut self.torque);
        let mut history = std::mem::take(&mut self.history);
        let ctx = WallCtx {
            p,
            walls,
            poses: walls.iter().map(|w| w.pose(step.t)).collect(),
            pw: &laws.wall,
            nm: law.n_materials,
            attraction: law.attraction,
            lever: law.wall_lever,
            step,
            measuring: measure.is_some(),
            contacts: self,
        };
        let per_block: Vec<WallBlock> = force
            .par_chunks_mut(WALL_BLOCK)
            .zip(torque.par_chunks_mut(WALL_BLOCK))
            .zip(history.par_chunks_mut(WALL_BLOCK))
            .enumerate()
            .map(|(b, ((f, tq), hist))| ctx.block(b, f, tq, hist))
            .collect();
        for (slot, &i) in self.who.iter().enumerate() {
            add_to(&mut p.force[i as usize], &force[slot]);
            add_to(&mut p.torque[i as usize], &torque[slot]);
        }
        (self.force, self.torque, self.history) = (force, torque, history);
        sum_blocks(per_block, walls.len(), measure)
    }

    /// The elastic energy in the particle–wall contacts at time `t`, J, added to `e` (the pairs'
    /// sum, [`super::Simulation::elastic_energy`]) contact by contact in list order.
    pub fn elastic_energy<L: PairLaw>(
        &self,
        laws: &Tables<L>,
        nm: usize,
        walls: &[WallBody],
        p: &Particles,
        t: f64,
        mut e: f64,
    ) -> f64 {
        let (mut scratch, mut found) = (Vec::new(), Vec::new());
        for (slot, &i) in self.who.iter().enumerate() {
            let i = i as usize;
            let centre = Vec3::new(p.pos[i][0], p.pos[i][1], p.pos[i][2]);
            for cand in self.candidates(slot) {
                let wall = &walls[cand.wall as usize];
                if wall.removed_by(t) {
                    continue;
                }
                let tris = &self.cand_tris[cand.start as usize..cand.end as usize];
                wall.contacts(t, &centre, p.radius[i], tris, &mut scratch, &mut found);
                let law = &laws.wall[p.material[i] as usize * nm + wall.material as usize];
                for c in &found {
                    let k = law.coefficients(c.overlap, p.radius[i], p.mass[i]);
                    let shear = self.history[slot]
                        .iter()
                        .find(|h| h.wall == cand.wall && h.key == c.key)
                        .map_or([0.0; MAX_HISTORY], |h| h.shear);
                    let w = <L as ContactLaw<f64>>::HISTORY;
                    e += stored_energy(law, &k, c.overlap, &shear[..w]);
                }
            }
        }
        e
    }
}

/// The time of a wall stage, and what its contacts are checked against: the time `t` the walls
/// stand at, the time `dt` the springs advance by (0 in the evaluation before the first step),
/// the guard's overlap limit as a fraction of the radius.
#[derive(Clone, Copy, Debug)]
pub(super) struct WallStep {
    pub t: f64,
    pub dt: f64,
    pub limit: f64,
}

/// What every block of the wall stage reads.
struct WallCtx<'a, L> {
    p: &'a Particles,
    walls: &'a [WallBody],
    /// Where each wall stands at the step's time, taken once for the pass.
    poses: Vec<Pose>,
    pw: &'a [L],
    nm: usize,
    attraction: bool,
    lever: super::law::Levers,
    step: WallStep,
    measuring: bool,
    contacts: &'a WallContacts,
}

/// What one block of the wall stage gives: the loads on each wall, the contacts, the
/// dissipation rate, the worst overlap, and the elastic part of each contact's force on its
/// particle (measuring steps).
struct WallBlock {
    loads: Vec<WallLoad>,
    contacts: u64,
    power: f64,
    worst: Worst,
    elastic: Vec<(u32, [f64; 3])>,
}

/// The buffers one block reuses particle after particle: the mesh search's, the contacts
/// found on one wall, the springs of the particle's contacts now.
#[derive(Default)]
struct Scratch {
    mesh: Vec<MeshContact>,
    found: Vec<WallContact>,
    next: Vec<WallHistory>,
}

/// The wall a particle's contacts are with: its index in the case, the wall, and the law of
/// the particle's material on it.
struct OnWall<'a, L> {
    index: u32,
    body: &'a WallBody,
    law: &'a L,
}

/// Where one particle's wall contacts add up: its force and torque, and its springs now.
struct Sums<'a> {
    f: &'a mut [f64; 3],
    tq: &'a mut [f64; 3],
    next: &'a mut Vec<WallHistory>,
}

impl<L: PairLaw> WallCtx<'_, L> {
    /// The contacts of one block of particles within reach of a wall.
    fn block(
        &self,
        b: usize,
        force: &mut [[f64; 3]],
        torque: &mut [[f64; 3]],
        history: &mut [Vec<WallHistory>],
    ) -> WallBlock {
        let mut out = WallBlock {
            loads: vec![WallLoad::default(); self.walls.len()],
            contacts: 0,
            power: 0.0,
            worst: None,
            elastic: Vec::new(),
        };
        let mut s = Scratch::default();
        let rows = force
            .iter_mut()
            .zip(torque.iter_mut())
            .zip(history.iter_mut());
        for (k, ((f, tq), hist)) in rows.enumerate() {
            self.particle(b * WALL_BLOCK + k, f, tq, hist, &mut s, &mut out);
        }
        out
    }

    /// The contacts of the particle in `slot` with each of its candidate walls; its springs
    /// (`hist`) become those of the contacts it has now, and, when measuring, the springs of
    /// contacts that ended lose their energy.
    fn particle(
        &self,
        slot: usize,
        f: &mut [f64; 3],
        tq: &mut [f64; 3],
        hist: &mut Vec<WallHistory>,
        s: &mut Scratch,
        out: &mut WallBlock,
    ) {
        let (p, t) = (self.p, self.step.t);
        let i = self.contacts.who[slot] as usize;
        *f = [0.0; 3];
        *tq = [0.0; 3];
        s.next.clear();
        let centre = Vec3::new(p.pos[i][0], p.pos[i][1], p.pos[i][2]);
        let ri = p.radius[i];
        let m = p.material[i] as usize;
        let law_row = &self.pw[m * self.nm..(m + 1) * self.nm];
        for cand in self.contacts.candidates(slot) {
            let wall = &self.walls[cand.wall as usize];
            if wall.removed_by(t) {
                continue;
            }
            let tris = &self.contacts.cand_tris[cand.start as usize..cand.end as usize];
            let pose = &self.poses[cand.wall as usize];
            wall.contacts_at(pose, &centre, ri, tris, &mut s.mesh, &mut s.found);
            let law = &law_row[wall.material as usize];
            let carry = EdgeCarry {
                before: &hist[..],
                wall: cand.wall,
                now: &s.found,
                across_features: wall.carries_springs_across_features(),
            };
            let mut sums = Sums {
                f: &mut *f,
                tq: &mut *tq,
                next: &mut s.next,
            };
            let on = OnWall {
                index: cand.wall,
                body: wall,
                law,
            };
            for c in &s.found {
                out.contacts += 1;
                if c.overlap > self.step.limit * ri {
                    let here = Some((c.overlap / ri, i as u32, Touching::Wall(cand.wall)));
                    out.worst = worse(out.worst, here);
                }
                let shear = carry.spring(c.key);
                self.contact(i, &on, c, shear, &mut sums, out);
            }
        }
        if self.measuring {
            for h in hist.iter() {
                if !s.next.iter().any(|n| n.wall == h.wall && n.key == h.key) {
                    let law = &law_row[self.walls[h.wall as usize].material as usize];
                    if let Some(e) = law.released(&h.shear[..<L as ContactLaw<f64>>::HISTORY]) {
                        out.power += e / self.step.dt;
                    }
                }
            }
        }
        // The springs now become the particle's; its old list, emptied, is the next one's
        // buffer (no copy, no allocation once the buffers have grown).
        std::mem::swap(hist, &mut s.next);
    }

    /// One contact of particle i with the wall `on`, starting from `shear`: its force and torque
    /// into the particle's sums, its spring into the particle's springs now, the reaction into
    /// the wall's load (acting at the contact point), and, when measuring, its dissipation rate
    /// and elastic force.
    fn contact(
        &self,
        i: usize,
        on: &OnWall<L>,
        c: &WallContact,
        mut shear: History,
        sums: &mut Sums,
        out: &mut WallBlock,
    ) {
        let p = self.p;
        let (w, wall, law) = (on.index, on.body, on.law);
        let approach = WallApproach {
            contact: c,
            surface: wall.surface_velocity(&c.point),
            vel: p.vel[i],
            omega: p.omega[i],
            radius: p.radius[i],
            mass: p.mass[i],
        };
        // Only a measuring step reads the spring as it was.
        let before = if self.measuring {
            shear
        } else {
            [0.0; MAX_HISTORY]
        };
        let dt = self.step.dt;
        let width = <L as ContactLaw<f64>>::HISTORY;
        let o = wall_contact(
            &approach,
            law,
            &mut shear[..width],
            self.lever,
            dt,
            self.attraction,
        );
        let (fo, nv, ci) = (&o.forces, o.touch.n, o.ci);
        let (fc, nft) = (fo.f, fo.nft);
        if self.measuring {
            let v_rel = &o.touch.v_rel;
            let stored = [
                law.stored(&fo.c, &before[..width]),
                law.stored(&fo.c, &shear[..width]),
            ];
            out.power += dissipation_rate(&fc, fo.f_n, &fo.c, &nv, v_rel, stored, dt);
            let e = fo.c.elastic;
            out.elastic
                .push((i as u32, [-e * nv[0], -e * nv[1], -e * nv[2]]));
        }
        add_to(sums.f, &fc);
        sums.tq[0] += ci * nft[0];
        sums.tq[1] += ci * nft[1];
        sums.tq[2] += ci * nft[2];
        if let Some(r) = fo.rolling {
            add_to(sums.tq, &r);
        }
        sums.next.push(WallHistory {
            wall: w,
            key: c.key,
            shear,
        });
        // The load on the wall acts at the contact point, c_i from the centre (the lever arm).
        let x = p.pos[i];
        let at = [x[0] + ci * nv[0], x[1] + ci * nv[1], x[2] + ci * nv[2]];
        let origin = match &wall.motion {
            WallMotion::Rotate { origin, .. } => [origin.x, origin.y, origin.z],
            _ => [0.0; 3],
        };
        let on_wall = [-fc[0], -fc[1], -fc[2]];
        let load = &mut out.loads[w as usize];
        add_to(&mut load.force, &on_wall);
        add_to(&mut load.torque, &cross(&sub(&at, &origin), &on_wall));
    }
}

/// How a particle meets a wall: the contact the wall's geometry found, the wall's surface
/// velocity at its point, and the particle's velocity, spin, radius and mass.
struct WallApproach<'a> {
    contact: &'a WallContact,
    surface: Vec3,
    vel: [f64; 3],
    omega: [f64; 3],
    radius: f64,
    mass: f64,
}

/// What one wall contact gives: the law's forces, how the contact stands, the lever arm.
struct WallTouch {
    forces: Forces<f64>,
    touch: Touch<f64>,
    ci: f64,
}

/// One particle–wall contact (seed eqs. 1–6 and 3, the wall a particle of infinite mass;
/// docs/design.md, "Walls"): the lever arm c_i = r_i − torque·δ, the slip velocity
/// v_ij = v_i − v_wall + s_i ω_i × n (s_i = r_i − slip·δ) with the wall's surface velocity at
/// the contact point,
/// R* = r_i and m* = m_i, and the law's forces, advancing the spring: the mirror of the pair
/// pass's `pair_contact`, with the same law kernel.
#[inline(always)]
fn wall_contact<L: ContactLaw<f64>>(
    a: &WallApproach,
    law: &L,
    shear: &mut [f64],
    lever: super::law::Levers,
    dt: f64,
    attraction: bool,
) -> WallTouch {
    let c = a.contact;
    let n = [c.normal.x, c.normal.y, c.normal.z];
    let ci = a.radius - lever.torque * c.overlap;
    let si = a.radius - lever.slip * c.overlap;
    let (w, vw) = (a.omega, a.surface);
    let wxn = cross(&[si * w[0], si * w[1], si * w[2]], &n);
    let v_rel = [
        a.vel[0] - vw.x + wxn[0],
        a.vel[1] - vw.y + wxn[1],
        a.vel[2] - vw.z + wxn[2],
    ];
    let touch = Touch {
        n,
        overlap: c.overlap,
        v_rel,
        r_eff: a.radius,
        m_eff: a.mass,
    };
    let forces = law.forces(&touch, shear, dt, attraction);
    WallTouch { forces, touch, ci }
}

/// The blocks' results summed in block order (so they do not depend on the thread count), the
/// elastic forces added to the measurement's.
fn sum_blocks(
    per_block: Vec<WallBlock>,
    nwalls: usize,
    mut measure: Option<&mut Measurement>,
) -> WallOutcome {
    let mut loads = vec![WallLoad::default(); nwalls];
    let mut contacts = 0;
    let mut power = 0.0;
    let mut worst = None;
    for block in per_block {
        contacts += block.contacts;
        power += block.power;
        worst = worse(worst, block.worst);
        if let Some(m) = measure.as_deref_mut() {
            for (i, f) in block.elastic {
                add_to(&mut m.elastic[i as usize], &f);
            }
        }
        for (l, b) in loads.iter_mut().zip(block.loads) {
            add_to(&mut l.force, &b.force);
            add_to(&mut l.torque, &b.torque);
        }
    }
    WallOutcome {
        loads,
        contacts,
        power,
        worst,
    }
}
