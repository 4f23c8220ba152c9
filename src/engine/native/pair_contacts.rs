//! The particle–particle contacts of a native run: the neighbour list, each listed pair's
//! tangential spring and whether it touches, and the shares of pairs that cross a pair block;
//! the pair stage of a step ([`PairContacts::forces`], the kernels of [`super::pair_pass`]) and
//! the gather of the crossing shares ([`PairContacts::gather`]).
//!
//! Determinism (docs/design.md, "Determinism"): a pair's force is computed once; the row's
//! particle i adds it directly, and so does j when it lies in the same pair block; otherwise j's
//! share is stored, one slot per crossing pair, and gathered afterwards in pair order.

use rayon::prelude::*;

use super::law::{with_law, LawState, PairLaw, Tables};
use super::measure::Measurement;
use super::neighbor::{PairList, BLOCK};
use super::pair_pass::{pair_kernel, Batch, PairJob, PairPass, Share};
use super::sim::{worse, Worst};
use crate::io::checkpoint::PairSpring;
use crate::particles::Particles;
use crate::physics::contact::{Coefficients, ContactLaw, History};
use crate::physics::real::{add_to, dot, sub};

/// The histories of touching pairs, by particle index (i < j), as a rebuild carries them.
pub(super) type Carried = Vec<(u32, u32, History)>;

/// What the pair stage saw: the contacts, their dissipation rate (measuring steps) and the
/// largest overlap beyond the guard's limit.
pub(super) struct PairOutcome {
    pub contacts: u64,
    pub power: f64,
    pub worst: Worst,
}

/// The listed pairs and their contact state.
pub(super) struct PairContacts {
    /// The neighbour list (a half list in compressed rows, [`PairList`]).
    pub list: PairList,
    /// The tangential history of each listed pair, [`PairContacts::width`] reals each.
    shear: Vec<f64>,
    /// The law's reals of history per contact ([`ContactLaw::HISTORY`]).
    width: usize,
    /// The history seen from the other particle ([`ContactLaw::swapped`]).
    swap: fn(&mut [f64]),
    /// 1 where the pair touched at the last evaluation.
    touch: Vec<u8>,
    /// For each pair whose partner j lies in another pair block than the row, numbered in pair
    /// order ([`PairList::cross_start`]), the force and torque on j (gathered by
    /// [`PairContacts::gather`]); side by side, so the gather reads one place per pair.
    share: Vec<Share>,
}

impl PairContacts {
    /// No pairs yet, for a law that keeps `width` reals of history per contact and sees them
    /// from the other particle by `swap`.
    pub fn new(width: usize, swap: fn(&mut [f64])) -> PairContacts {
        PairContacts {
            list: PairList::default(),
            shear: Vec::new(),
            width,
            swap,
            touch: Vec::new(),
            share: Vec::new(),
        }
    }

    /// Pair `q`'s history in a fixed slot.
    fn history(&self, q: usize) -> History {
        let mut h = [0.0; crate::physics::contact::MAX_HISTORY];
        h[..self.width].copy_from_slice(&self.shear[q * self.width..(q + 1) * self.width]);
        h
    }

    /// The histories of touching pairs in a new numbering of the particles (`new_of_old`),
    /// i < j (swapping the pair reverses the history's vectors).
    pub fn carried(&self, new_of_old: &[u32]) -> Carried {
        let list = &self.list;
        let mut carried = Vec::new();
        for i in 0..list.row_start.len().saturating_sub(1) {
            for p in list.row_start[i] as usize..list.row_start[i + 1] as usize {
                if self.touch[p] == 0 {
                    continue;
                }
                let (a, b) = (new_of_old[i], new_of_old[list.j[p] as usize]);
                let mut s = self.history(p);
                if a < b {
                    carried.push((a, b, s));
                } else {
                    (self.swap)(&mut s[..self.width]);
                    carried.push((b, a, s));
                }
            }
        }
        carried
    }

    /// Takes a new list, every pair apart, then puts each carried spring back on its pair
    /// (one the new list does not hold has come apart beyond the skin).
    pub fn reset(&mut self, list: PairList, carried: Carried) {
        let m = list.len();
        self.shear = vec![0.0; m * self.width];
        self.touch = vec![0; m];
        self.share = vec![[[0.0; 3]; 2]; list.rev_pair.len()];
        self.list = list;
        for (a, b, s) in carried {
            if let Some(q) = self.list.find(a as usize, b) {
                let w = self.width;
                self.shear[q * w..(q + 1) * w].copy_from_slice(&s[..w]);
                self.touch[q] = 1;
            }
        }
    }

    /// The springs of touching pairs by particle identity, for a checkpoint.
    pub fn springs(&self, id: &[u64]) -> Vec<PairSpring> {
        let list = &self.list;
        let mut springs = Vec::new();
        for i in 0..list.row_start.len().saturating_sub(1) {
            for q in list.row_start[i] as usize..list.row_start[i + 1] as usize {
                if self.touch[q] != 0 {
                    springs.push(PairSpring {
                        ids: [id[i], id[list.j[q] as usize]],
                        shear: self.history(q),
                    });
                }
            }
        }
        springs
    }

    /// The pair stage: every listed pair's contact, one block of rows at a time, the springs
    /// advanced by `spring_dt`; with a `measure`, the dissipation rate (the scalar kernel) and
    /// the elastic part of each particle's pair forces.
    pub fn forces(
        &mut self,
        law: &LawState,
        p: &mut Particles,
        spring_dt: f64,
        limit: f64,
        measure: Option<&mut Measurement>,
    ) -> PairOutcome {
        with_law!(&law.laws, t => {
            let out = self.forces_with(t, law, p, spring_dt, limit, measure.is_some());
            if let Some(m) = measure {
                self.elastic(t, law.n_materials, p, m);
            }
            out
        })
    }

    /// [`PairContacts::forces`] under the law `L`.
    fn forces_with<L: PairLaw>(
        &mut self,
        laws: &Tables<L>,
        law: &LawState,
        p: &mut Particles,
        spring_dt: f64,
        limit: f64,
        measuring: bool,
    ) -> PairOutcome {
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
        } = p;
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
            nm: law.n_materials,
            attraction: law.attraction,
            dt: spring_dt,
            lever: law.lever,
            measuring,
            limit,
        };
        debug_assert_eq!(self.width, <L as ContactLaw<f64>>::HISTORY);
        let jobs = split_jobs(
            &self.list,
            self.width,
            &mut self.shear,
            &mut self.touch,
            &mut self.share,
            force,
            torque,
        );
        let kernel = pair_kernel::<L>(measuring);
        let (contacts, power, worst) = jobs
            .into_par_iter()
            // One set of batch buffers per worker's run of blocks, not per block.
            .map_init(Batch::new, |batch, job| kernel(&ctx, job, batch))
            .collect::<Vec<_>>()
            .into_iter()
            // Summed in block order, so the figure does not depend on the thread count.
            .fold((0u64, 0.0, None), |(c, p, w), (cb, pb, wb)| {
                (c + cb, p + pb, worse(w, wb))
            });
        PairOutcome {
            contacts,
            power,
            worst,
        }
    }

    /// Adds the shares of pairs whose row lies in another pair block.
    pub fn gather(&self, p: &mut Particles) {
        let list = &self.list;
        let share = &self.share;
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

    /// The elastic part of the particle–particle contact forces on each particle, into the
    /// measurement (zeroed first). Only on measuring steps: one more pass over the pair list.
    fn elastic<L: PairLaw>(&self, laws: &Tables<L>, nm: usize, p: &Particles, m: &mut Measurement) {
        let n = p.len();
        let elastic = &mut m.elastic;
        elastic.clear();
        elastic.resize(n, [0.0; 3]);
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
                add_to(&mut elastic[j], &f);
                add_to(&mut elastic[i], &[-f[0], -f[1], -f[2]]);
            }
        }
    }

    /// The elastic energy in the particle–particle contacts, J (see
    /// [`super::Simulation::elastic_energy`]), in list order.
    pub fn elastic_energy<L: PairLaw>(&self, laws: &Tables<L>, nm: usize, p: &Particles) -> f64 {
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
                let w = self.width;
                e += stored_energy(law, &c, overlap, &self.shear[q * w..(q + 1) * w]);
            }
        }
        e
    }

    /// Puts a checkpoint's spring on the listed pair of particles `a` and `b` (internal
    /// indices); false when the list holds no such pair.
    pub fn restore_spring(&mut self, a: usize, b: u32, shear: &History) -> bool {
        match self.list.find(a, b) {
            Some(slot) => {
                let w = self.width;
                self.shear[slot * w..(slot + 1) * w].copy_from_slice(&shear[..w]);
                self.touch[slot] = 1;
                true
            }
            None => false,
        }
    }
}

/// The elastic energy of one contact, J: the normal spring's share of F_el δ and what the
/// tangential history holds ([`ContactLaw::stored`]; ½ k_t |ξ|² for a spring).
pub(super) fn stored_energy<L: PairLaw>(
    law: &L,
    c: &Coefficients,
    overlap: f64,
    history: &[f64],
) -> f64 {
    <L as ContactLaw<f64>>::ENERGY_SHARE * c.elastic * overlap + law.stored(c, history)
}

/// The per-pair and per-particle outputs split into the pair blocks' disjoint ranges.
fn split_jobs<'a>(
    list: &PairList,
    width: usize,
    shear: &'a mut [f64],
    touch: &'a mut [u8],
    share: &'a mut [Share],
    force: &'a mut [[f64; 3]],
    torque: &'a mut [[f64; 3]],
) -> Vec<PairJob<'a>> {
    let n = force.len();
    let block = list.block;
    let nblocks = n.div_ceil(block);
    let mut jobs = Vec::with_capacity(nblocks);
    let (mut shear, mut touch, mut share) = (shear, touch, share);
    let (mut force, mut torque) = (force, torque);
    for b in 0..nblocks {
        let lo = b * block;
        let hi = ((b + 1) * block).min(n);
        let pairs = (list.row_start[hi] - list.row_start[lo]) as usize;
        let (s, rest) = std::mem::take(&mut shear).split_at_mut(pairs * width);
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
    jobs
}
