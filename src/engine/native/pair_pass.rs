//! The particle–particle contacts of one pair block: the distance test over the block's listed
//! pairs, each contact's force and torque, and their sums onto the block's particles (partners in
//! another block get a share, gathered afterwards in pair order; see [`super::sim`]).
//!
//! Both kernels are generic over the contact law ([`PairLaw`]): the law's parts run in their
//! order in [`ContactLaw::forces`], the same kernel the wall pass uses.
//!
//! Two kernels do the same arithmetic. [`batched`], the one a step uses, gathers the contacts it
//! finds, [`BATCH`] at a time, computes them [`LANES`] side by side with the law's own code (on
//! [`Lanes`]), and then adds them up one by one in the order it found them. [`scalar`] computes
//! each contact as it finds it, and measures the dissipation on the steps that record it. Each
//! lane does the IEEE operations the scalar code does, and the sums run in the same order, so the
//! two kernels, and a step that measures and one that does not, give bitwise the same forces.

use super::law::{dissipation_rate, PairLaw};
use super::neighbor::PairList;
use super::sim::{worse, Touching, Worst};
use crate::physics::contact::{ContactLaw, Forces, Touch, MAX_HISTORY};
use crate::physics::real::{add_to, cross, dot, sub, Lanes, PerLane, Real, LANES};

/// The force and torque a pair gives its partner j, N and N·m.
pub(super) type Share = [[f64; 3]; 2];

/// What every block of the pair pass reads: the particles (each array of the same length) and
/// the law of every material pair.
pub(super) struct PairPass<'a, L> {
    pub id: &'a [u64],
    pub pos: &'a [[f64; 3]],
    pub vel: &'a [[f64; 3]],
    pub omega: &'a [[f64; 3]],
    pub radius: &'a [f64],
    pub mass: &'a [f64],
    pub material: &'a [u32],
    pub list: &'a PairList,
    pub pp: &'a [L],
    pub nm: usize,
    pub attraction: bool,
    /// The time the tangential springs advance by in this evaluation: the step, or 0 in the
    /// evaluation before the first step (see [`super::sim::Simulation::prepare`]), which never
    /// measures dissipation (the rate divides by it).
    pub dt: f64,
    pub lever: super::law::Levers,
    pub measuring: bool,
    pub limit: f64,
}

/// One block of rows `lo..hi` of the pair pass, with its pairs' histories (the law's
/// [`ContactLaw::HISTORY`] reals each, side by side), the shares of its crossing pairs (in pair
/// order) and its particles' forces and torques.
pub(super) struct PairJob<'a> {
    pub lo: usize,
    pub hi: usize,
    pub shear: &'a mut [f64],
    pub touch: &'a mut [u8],
    pub share: &'a mut [Share],
    pub force: &'a mut [[f64; 3]],
    pub torque: &'a mut [[f64; 3]],
}

/// The kernel of one block of the pair pass, with the batch buffers it may use (see
/// [`Batch`]). Returns the block's contact count, dissipation rate (when measuring) and worst
/// overlap.
pub(super) type PairKernel<L> = fn(&PairPass<L>, PairJob, &mut Batch) -> (u64, f64, Worst);

/// The kernel of the law `L` (compiled for it, so that nothing of the law is decided per
/// contact): the [`scalar`] one on steps that measure the dissipation, the [`batched`] one
/// otherwise; on an x86-64 CPU with AVX2, the same kernels compiled for it ([`avx2`]).
pub(super) fn pair_kernel<L: PairLaw>(measuring: bool) -> PairKernel<L> {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        return avx2::pair_kernel::<L>(measuring);
    }
    if measuring {
        scalar::<L>
    } else {
        batched::<L>
    }
}

/// The kernels compiled with AVX2 enabled: [`batched`] then computes its four lanes in one
/// register, and in both the three-operand VEX forms spare most register copies. FMA is not
/// enabled, and Rust never contracts a·b + c by itself, so every floating-point operation is the
/// same IEEE operation as in the baseline kernels, and the results are bitwise the same on any
/// x86-64 CPU, with AVX2 or without.
#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::{batched, scalar, Batch, PairJob, PairKernel, PairLaw, PairPass, Worst};

    #[target_feature(enable = "avx2")]
    fn scalar_avx2<L: PairLaw>(
        ctx: &PairPass<L>,
        job: PairJob,
        b: &mut Batch,
    ) -> (u64, f64, Worst) {
        scalar::<L>(ctx, job, b)
    }

    #[target_feature(enable = "avx2")]
    fn batched_avx2<L: PairLaw>(
        ctx: &PairPass<L>,
        job: PairJob,
        b: &mut Batch,
    ) -> (u64, f64, Worst) {
        batched::<L>(ctx, job, b)
    }

    /// The AVX2 kernels; only for a CPU that has AVX2.
    pub(super) fn pair_kernel<L: PairLaw>(measuring: bool) -> PairKernel<L> {
        assert!(std::arch::is_x86_feature_detected!("avx2"));
        if measuring {
            // SAFETY: calling a `#[target_feature(enable = "avx2")]` function is sound when the
            // CPU running it supports AVX2, which the assertion above has just checked; the
            // kernel is otherwise ordinary safe code.
            |c, j, b| unsafe { scalar_avx2::<L>(c, j, b) }
        } else {
            // SAFETY: as above, AVX2 is present.
            |c, j, b| unsafe { batched_avx2::<L>(c, j, b) }
        }
    }
}

/// How two particles i and j in contact meet (one contact, or several side by side): the
/// separation d = x_j − x_i and its square, the radii, the masses (read only by a law that
/// needs m*, [`ContactLaw::SIZED`]), the relative
/// velocity of the centres v_i − v_j, and the spins.
struct Approach<T> {
    d: [T; 3],
    d2: T,
    ri: T,
    rj: T,
    mi: T,
    mj: T,
    dv: [T; 3],
    wi: [T; 3],
    wj: [T; 3],
}

/// What one contact gives: the law's forces, how the contact stands (normal, overlap, slip
/// velocity) and the two lever arms.
struct Outcome<T> {
    forces: Forces<T>,
    touch: Touch<T>,
    ci: T,
    cj: T,
}

/// One particle–particle contact (seed eqs. 1–6 and 3): the normal n = d/|d|, the overlap
/// δ = r_i + r_j − |d|, the lever arms c = r − torque·δ, the slip velocity
/// v_ij = v_i − v_j + (s_i ω_i + s_j ω_j) × n with s = r − slip·δ (s = c but in LAMMPS'
/// rule), and the law's forces, advancing the spring. `levers` is (torque, slip).
#[inline(always)]
fn pair_contact<T: Real, L: ContactLaw<T>>(
    a: &Approach<T>,
    law: &L,
    shear: &mut [T],
    levers: (T, T),
    dt: T,
    attraction: bool,
) -> Outcome<T> {
    let dist = a.d2.sqrt();
    let inv = T::splat(1.0) / dist;
    let n = [a.d[0] * inv, a.d[1] * inv, a.d[2] * inv];
    let rs = a.ri + a.rj;
    let overlap = rs - dist;
    let (torque, slip) = levers;
    let ci = a.ri - torque * overlap;
    let cj = a.rj - torque * overlap;
    let (si, sj) = (a.ri - slip * overlap, a.rj - slip * overlap);
    let w = [
        si * a.wi[0] + sj * a.wj[0],
        si * a.wi[1] + sj * a.wj[1],
        si * a.wi[2] + sj * a.wj[2],
    ];
    let wxn = cross(&w, &n);
    let v_rel = [a.dv[0] + wxn[0], a.dv[1] + wxn[1], a.dv[2] + wxn[2]];
    // Only a law that reads them needs R* and m* (two divisions per contact).
    let (r_eff, m_eff) = if L::SIZED {
        (a.ri * a.rj / rs, a.mi * a.mj / (a.mi + a.mj))
    } else {
        (T::splat(0.0), T::splat(0.0))
    };
    let touch = Touch {
        n,
        overlap,
        v_rel,
        r_eff,
        m_eff,
    };
    let forces = law.forces(&touch, shear, dt, attraction);
    Outcome {
        forces,
        touch,
        ci,
        cj,
    }
}

/// The contacts of one block of rows, computed one at a time as they are found, under the law
/// `L`; measures the dissipation when the step asks for it. Needs no batch buffers.
///
/// Partners inside the block get their share here, in row order; the others through the
/// block's share slots and the gather.
#[inline(always)]
fn scalar<L: PairLaw>(ctx: &PairPass<L>, job: PairJob, _: &mut Batch) -> (u64, f64, Worst) {
    let PairJob {
        lo,
        hi,
        shear,
        touch,
        share,
        force,
        torque,
    } = job;
    let list = ctx.list;
    let base = list.row_start[lo] as usize;
    let starts = &list.row_start[lo..=hi];
    force.fill([0.0; 3]);
    torque.fill([0.0; 3]);
    let mut out = ScalarBlock {
        lo,
        hi,
        share,
        force,
        torque,
        slots_used: 0,
        contacts: 0,
        power: 0.0,
        worst: None,
    };
    for (i, row) in (lo..hi).zip(starts.windows(2)) {
        let (q0, q1) = (row[0] as usize, row[1] as usize);
        let (p0, p1) = (q0 - base, q1 - base);
        // The row's slices, all of the row's length, indexed together (cheaper than zipping).
        let js = &list.j[q0..q1];
        let len = js.len();
        let w = <L as ContactLaw<f64>>::HISTORY;
        let (shear, touch) = (
            &mut shear[p0 * w..p1 * w][..len * w],
            &mut touch[p0..p1][..len],
        );
        scalar_row(ctx, i, js, shear, touch, &mut out);
    }
    (out.contacts, out.power, out.worst)
}

/// Where the [`scalar`] kernel adds up one block: the particles' forces and torques and the
/// crossing pairs' shares (the share slots used so far), the contacts, the dissipation rate
/// and the worst overlap.
struct ScalarBlock<'a> {
    lo: usize,
    hi: usize,
    share: &'a mut [Share],
    force: &'a mut [[f64; 3]],
    torque: &'a mut [[f64; 3]],
    slots_used: usize,
    contacts: u64,
    power: f64,
    worst: Worst,
}

/// The contacts of row i (partners `js`, with their histories and touch flags) for [`scalar`].
#[inline(always)]
fn scalar_row<L: PairLaw>(
    ctx: &PairPass<L>,
    i: usize,
    js: &[u32],
    shear: &mut [f64],
    touch: &mut [u8],
    out: &mut ScalarBlock,
) {
    // Every per-particle array cut to the same length: one bounds check on a partner j then
    // covers them all.
    let (pos, n) = (ctx.pos, ctx.pos.len());
    let (id, vel, omega) = (&ctx.id[..n], &ctx.vel[..n], &ctx.omega[..n]);
    let (radius, mass, material) = (&ctx.radius[..n], &ctx.mass[..n], &ctx.material[..n]);
    let (pi, ri, dt) = (pos[i], radius[i], ctx.dt);
    let row_law = &ctx.pp[material[i] as usize * ctx.nm..(material[i] as usize + 1) * ctx.nm];
    let mut fi = [0.0; 3];
    let mut ti = [0.0; 3];
    let w = <L as ContactLaw<f64>>::HISTORY;
    for k in 0..js.len() {
        let j = js[k] as usize;
        let (shear, touch) = (&mut shear[k * w..(k + 1) * w], &mut touch[k]);
        // j > i ≥ lo: the pair crosses the block exactly when j ≥ hi; its share slot is the
        // next one of the block's.
        let crossing = j >= out.hi;
        let slot = out.slots_used;
        out.slots_used += usize::from(crossing);
        let d = sub(&pos[j], &pi);
        let d2 = dot(&d, &d);
        let rj = radius[j];
        let rs = ri + rj;
        let law = &row_law[material[j] as usize];
        if d2 >= rs * rs {
            if *touch != 0 {
                if let Some(e) = ended(law, shear, touch, ctx.measuring) {
                    out.power += e / dt;
                }
                if crossing {
                    out.share[slot] = [[0.0; 3]; 2];
                }
            }
            continue;
        }
        out.contacts += 1;
        *touch = 1;
        let approach = Approach {
            d,
            d2,
            ri,
            rj,
            mi: mass[i],
            mj: mass[j],
            dv: sub(&vel[i], &vel[j]),
            wi: omega[i],
            wj: omega[j],
        };
        let mut before = [0.0; MAX_HISTORY];
        before[..w].copy_from_slice(shear);
        let levers = (ctx.lever.torque, ctx.lever.slip);
        let o = pair_contact(&approach, law, shear, levers, dt, ctx.attraction);
        let overlap = o.touch.overlap;
        // One comparison per contact: the guard against a time step too large or a
        // stiffness too low costs next to nothing.
        let rmin = ri.min(rj);
        if overlap > ctx.limit * rmin {
            let here = Some((overlap / rmin, i as u32, Touching::Particle(id[j])));
            out.worst = worse(out.worst, here);
        }
        let (fo, t) = (&o.forces, &o.touch);
        if ctx.measuring {
            let stored = [law.stored(&fo.c, &before[..w]), law.stored(&fo.c, shear)];
            out.power += dissipation_rate(&fo.f, fo.f_n, &fo.c, &t.n, &t.v_rel, stored, dt);
        }
        add_pair(fo, o.ci, o.cj, j, slot, [&mut fi, &mut ti], out);
    }
    add_to(&mut out.force[i - out.lo], &fi);
    add_to(&mut out.torque[i - out.lo], &ti);
}

/// Adds one contact's force and torque (`fo`, lever arms `ci`, `cj`) to row i's sums `row`
/// and to partner j: onto j directly inside the block, else into j's share `slot`.
#[inline(always)]
fn add_pair(
    fo: &Forces<f64>,
    ci: f64,
    cj: f64,
    j: usize,
    slot: usize,
    row: [&mut [f64; 3]; 2],
    out: &mut ScalarBlock,
) {
    let [fi, ti] = row;
    let (f, nft) = (fo.f, fo.nft);
    add_to(fi, &f);
    ti[0] += ci * nft[0];
    ti[1] += ci * nft[1];
    ti[2] += ci * nft[2];
    let fjk = [-f[0], -f[1], -f[2]];
    let mut tjk = [cj * nft[0], cj * nft[1], cj * nft[2]];
    if let Some(r) = fo.rolling {
        add_to(ti, &r);
        tjk = sub(&tjk, &r);
    }
    // j − lo is inside this block's arrays exactly when j < hi.
    match (
        out.force.get_mut(j - out.lo),
        out.torque.get_mut(j - out.lo),
    ) {
        (Some(fo), Some(to)) => {
            add_to(fo, &fjk);
            add_to(to, &tjk);
        }
        _ => out.share[slot] = [fjk, tjk],
    }
}

/// A contact that just ended: its spring and touch flag forgotten (its share for j too, by the
/// caller: the gather adds every pair's share without testing). Returns, on a measuring step,
/// the energy the spring held, J, lost now ([`ContactLaw::released`]).
#[inline(always)]
fn ended<L: PairLaw>(law: &L, shear: &mut [f64], touch: &mut u8, measuring: bool) -> Option<f64> {
    let lost = if measuring { law.released(shear) } else { None };
    *touch = 0;
    shear.fill(0.0);
    lost
}

/// Contacts a [`batched`] kernel gathers before it computes them: a multiple of [`LANES`]. What
/// it keeps of them (about 57 KB, [`Batch`]) stays in the L2 cache.
const BATCH: usize = 256;

/// Where a [`batched`] kernel keeps one batch: the contacts found, what the distance test
/// already has of them, and what computing them gives. One per worker of the pass, reused
/// block after block, not zeroed for every block (docs/performance.md has what that cost):
/// every entry a batch reads it has written first, but for the padding lanes of its last
/// group, whose results are never read.
pub(super) struct Batch {
    found: [Found; BATCH],
    near: [Near; BATCH / LANES],
    given: [Given; BATCH / LANES],
}

impl Batch {
    /// Zeroed buffers, on the heap (too large to move about on the stack).
    pub(super) fn new() -> Box<Batch> {
        Box::new(Batch {
            found: [Found::default(); BATCH],
            near: [Near::default(); BATCH / LANES],
            given: [Given::default(); BATCH / LANES],
        })
    }
}

/// A contact the distance test found: its row i, partner j, pair (within the block) and share
/// slot ([`INSIDE`] when j is in the block).
#[derive(Clone, Copy, Default)]
struct Found {
    i: u32,
    j: u32,
    pair: u32,
    slot: u32,
}

/// The share slot of a pair whose partner lies inside the block.
const INSIDE: u32 = u32::MAX;

/// What the distance test already has of [`LANES`] found contacts, lane by lane: the
/// separation d = x_j − x_i, its square, and the radii.
#[derive(Clone, Copy, Default)]
struct Near {
    d: [[f64; LANES]; 3],
    d2: [f64; LANES],
    ri: [f64; LANES],
    rj: [f64; LANES],
}

/// What [`LANES`] computed contacts give, lane by lane: the history after the step (the law's
/// [`ContactLaw::HISTORY`] reals), the force on i, the torques c_i n × F_t on i and c_j n × F_t
/// on j, and whether the overlap passed the guard's limit.
#[derive(Clone, Copy, Default)]
struct Given {
    shear: [[f64; LANES]; MAX_HISTORY],
    f: [[f64; LANES]; 3],
    ti: [[f64; LANES]; 3],
    tj: [[f64; LANES]; 3],
    overlap: [f64; LANES],
    rmin: [f64; LANES],
    over: [bool; LANES],
}

/// Where the distance test of a [`batched`] kernel has got to: the row, the listed pair, and
/// the share slots used so far.
struct Cursor {
    i: usize,
    q: usize,
    slots: u32,
}

/// The force and torque of the row being summed (row i's own sums, added to the particle when
/// the row ends, as [`scalar`] does).
struct RowSum {
    row: usize,
    f: [f64; 3],
    t: [f64; 3],
}

impl RowSum {
    fn new(row: usize) -> RowSum {
        RowSum {
            row,
            f: [0.0; 3],
            t: [0.0; 3],
        }
    }

    /// Adds the row's sums to its particle. A row without contacts adds +0.0, which changes
    /// nothing: the particle's sums start at +0.0 and so can never be −0.0.
    fn close(&self, lo: usize, force: &mut [[f64; 3]], torque: &mut [[f64; 3]]) {
        add_to(&mut force[self.row - lo], &self.f);
        add_to(&mut torque[self.row - lo], &self.t);
    }
}

/// The contacts of one block of rows, found [`BATCH`] at a time by the distance test, computed
/// [`LANES`] side by side, and added up one by one in the order they were found; for the law
/// and rule of [`scalar`], whose forces, springs, shares and guard it gives bit for bit. Never
/// measures the dissipation (the [`scalar`] kernel does, on the steps that record it).
#[inline(always)]
fn batched<L: PairLaw>(ctx: &PairPass<L>, job: PairJob, batch: &mut Batch) -> (u64, f64, Worst) {
    debug_assert!(!ctx.measuring, "the batched kernel does not measure");
    let PairJob {
        lo,
        hi,
        shear,
        touch,
        share,
        force,
        torque,
    } = job;
    force.fill([0.0; 3]);
    torque.fill([0.0; 3]);
    let mut cursor = Cursor {
        i: lo,
        q: ctx.list.row_start[lo] as usize,
        slots: 0,
    };
    let Batch { found, near, given } = batch;
    let mut sum = RowSum::new(lo);
    let mut contacts = 0u64;
    let mut worst: Worst = None;
    loop {
        let (m, more) = find(ctx, lo, hi, &mut cursor, touch, shear, share, found, near);
        contacts += m as u64;
        compute_found(ctx, shear, m, found, near, given);
        for (c, at) in found[..m].iter().enumerate() {
            let (g, l) = (&given[c / LANES], c % LANES);
            let (i, j) = (at.i as usize, at.j as usize);
            if i != sum.row {
                sum.close(lo, force, torque);
                sum = RowSum::new(i);
            }
            if g.over[l] {
                let here = Some((
                    g.overlap[l] / g.rmin[l],
                    i as u32,
                    Touching::Particle(ctx.id[j]),
                ));
                worst = worse(worst, here);
            }
            let w = <L as ContactLaw<f64>>::HISTORY;
            let at_pair = at.pair as usize * w;
            for (x, lanes) in shear[at_pair..at_pair + w].iter_mut().zip(&g.shear) {
                *x = lanes[l];
            }
            add_to(&mut sum.f, &[g.f[0][l], g.f[1][l], g.f[2][l]]);
            add_to(&mut sum.t, &[g.ti[0][l], g.ti[1][l], g.ti[2][l]]);
            let fj = [-g.f[0][l], -g.f[1][l], -g.f[2][l]];
            let tj = [g.tj[0][l], g.tj[1][l], g.tj[2][l]];
            if at.slot == INSIDE {
                add_to(&mut force[j - lo], &fj);
                add_to(&mut torque[j - lo], &tj);
            } else {
                share[at.slot as usize] = [fj, tj];
            }
        }
        if !more {
            break;
        }
    }
    sum.close(lo, force, torque);
    (contacts, 0.0, worst)
}

/// Computes the `m` contacts [`find`] put in `found`, [`LANES`] at a time, into `given`.
#[inline(always)]
fn compute_found<L: PairLaw>(
    ctx: &PairPass<L>,
    shear: &[f64],
    m: usize,
    found: &mut [Found; BATCH],
    near: &[Near; BATCH / LANES],
    given: &mut [Given; BATCH / LANES],
) {
    let groups = m.div_ceil(LANES);
    // The lanes past the last contact repeat it: their loads stay in bounds, and what
    // they give is never read.
    if m > 0 {
        let last = found[m - 1];
        found[m..groups * LANES].fill(last);
    }
    compute(
        ctx,
        shear,
        &found[..groups * LANES],
        &near[..groups],
        &mut given[..groups],
    );
}

/// The distance test over the block's listed pairs from the cursor on, until [`BATCH`]
/// contacts are found or the block ends. A contact that just ended has its spring and its
/// share for j forgotten (the gather adds every pair's share without testing). Returns the
/// contacts found and whether pairs remain.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn find<L: PairLaw>(
    ctx: &PairPass<L>,
    lo: usize,
    hi: usize,
    cursor: &mut Cursor,
    touch: &mut [u8],
    shear: &mut [f64],
    share: &mut [Share],
    found: &mut [Found; BATCH],
    near: &mut [Near; BATCH / LANES],
) -> (usize, bool) {
    let PairPass {
        pos, radius, list, ..
    } = *ctx;
    let radius = &radius[..pos.len()];
    let base = list.row_start[lo] as usize;
    let mut m = 0;
    while cursor.i < hi {
        let i = cursor.i;
        let (pi, ri) = (pos[i], radius[i]);
        let end = list.row_start[i + 1] as usize;
        while cursor.q < end {
            if m == BATCH {
                return (m, true);
            }
            let q = cursor.q;
            cursor.q += 1;
            let j = list.j[q] as usize;
            let pair = q - base;
            // j > i ≥ lo: the pair crosses the block exactly when j ≥ hi; its share slot is the
            // next one of the block's.
            let crossing = j >= hi;
            let slot = cursor.slots;
            cursor.slots += u32::from(crossing);
            let d = sub(&pos[j], &pi);
            let d2 = dot(&d, &d);
            let rj = radius[j];
            let rs = ri + rj;
            // No branch on whether the pair touches: in a dense bed that is a coin toss, and a
            // mispredicted branch would wait each time for x_j to load and the distance to be
            // computed. The record is written anyway and kept (m advances) only for a contact.
            let apart = d2 >= rs * rs;
            let contact = !apart;
            // One branch, on a contact that just ended (rare): touched before (1), not now (0).
            let now = u8::from(contact);
            let ended = touch[pair] > now;
            touch[pair] = now;
            if ended {
                // A contact that just ended: forget its history and its share for j (the gather
                // adds every pair's share without testing).
                let w = <L as ContactLaw<f64>>::HISTORY;
                shear[pair * w..(pair + 1) * w].fill(0.0);
                if crossing {
                    share[slot as usize] = [[0.0; 3]; 2];
                }
            }
            found[m] = Found {
                i: i as u32,
                j: j as u32,
                pair: pair as u32,
                slot: if crossing { slot } else { INSIDE },
            };
            let (g, l) = (&mut near[m / LANES], m % LANES);
            for (lanes, x) in g.d.iter_mut().zip(d) {
                lanes[l] = x;
            }
            g.d2[l] = d2;
            g.ri[l] = ri;
            g.rj[l] = rj;
            m += usize::from(contact);
        }
        cursor.i += 1;
    }
    (m, false)
}

/// The lanes of a per-particle (or per-pair) vector, at the given indices.
#[inline(always)]
fn gather3(a: &[[f64; 3]], at: [usize; LANES]) -> [Lanes; 3] {
    let v = at.map(|k| a[k]);
    [0, 1, 2].map(|c| Lanes(v.map(|x| x[c])))
}

/// The lanes of a per-particle value, at the given indices.
#[inline(always)]
fn gather1(a: &[f64], at: [usize; LANES]) -> Lanes {
    Lanes(at.map(|k| a[k]))
}

/// The law of each lane: one load when all lanes share a material pair (the common case).
#[inline(always)]
fn gather_law<L: PerLane>(pp: &[L], q: [usize; LANES]) -> L::Lanes {
    if q.iter().all(|&x| x == q[0]) {
        pp[q[0]].splat()
    } else {
        L::gather(q.map(|x| &pp[x]))
    }
}

/// The `w` reals of history of each lane's pair.
#[inline(always)]
fn gather_history(shear: &[f64], at: &[Found; LANES], w: usize) -> [Lanes; MAX_HISTORY] {
    let pairs = at.map(|c| c.pair as usize * w);
    let mut spring = [Lanes::splat(0.0); MAX_HISTORY];
    for (k, lanes) in spring[..w].iter_mut().enumerate() {
        *lanes = Lanes(pairs.map(|p| shear[p + k]));
    }
    spring
}

/// The torques on i and j of each lane's contact: the tangential force's about the lever arms,
/// and the rolling resistance's, opposite on j.
#[inline(always)]
fn lane_torques(o: &Outcome<Lanes>) -> ([Lanes; 3], [Lanes; 3]) {
    let (mut ti, mut tj) = (
        o.forces.nft.map(|x| o.ci * x),
        o.forces.nft.map(|x| o.cj * x),
    );
    if let Some(r) = o.forces.rolling {
        add_to(&mut ti, &r);
        tj = sub(&tj, &r);
    }
    (ti, tj)
}

/// The found contacts' forces, [`LANES`] at a time, each lane with [`scalar`]'s operations.
#[inline(always)]
fn compute<L: PairLaw>(
    ctx: &PairPass<L>,
    shear: &[f64],
    found: &[Found],
    near: &[Near],
    given: &mut [Given],
) {
    let PairPass {
        pos,
        vel,
        omega,
        mass,
        material,
        pp,
        nm,
        ..
    } = *ctx;
    let (levers, dt, limit) = (
        (Lanes::splat(ctx.lever.torque), Lanes::splat(ctx.lever.slip)),
        Lanes::splat(ctx.dt),
        Lanes::splat(ctx.limit),
    );
    // Every per-particle array cut to the same length: one check of an index then covers
    // them all.
    let n = pos.len();
    let (vel, omega, mass, material) = (&vel[..n], &omega[..n], &mass[..n], &material[..n]);
    for ((at, near), out) in found.chunks_exact(LANES).zip(near).zip(given.iter_mut()) {
        let at: &[Found; LANES] = at.try_into().expect("chunks of LANES");
        let i = at.map(|c| c.i as usize);
        let j = at.map(|c| c.j as usize);
        assert!(i.iter().chain(&j).all(|&k| k < n));
        let (ri, rj) = (Lanes(near.ri), Lanes(near.rj));
        let (vi, vj) = (gather3(vel, i), gather3(vel, j));
        let (mi, mj) = if L::SIZED {
            (gather1(mass, i), gather1(mass, j))
        } else {
            (Lanes::splat(0.0), Lanes::splat(0.0))
        };
        let approach = Approach {
            d: near.d.map(Lanes),
            d2: Lanes(near.d2),
            ri,
            rj,
            mi,
            mj,
            dv: sub(&vi, &vj),
            wi: gather3(omega, i),
            wj: gather3(omega, j),
        };
        let q = std::array::from_fn(|l| material[i[l]] as usize * nm + material[j[l]] as usize);
        let law = gather_law(pp, q);
        let w = <L as ContactLaw<f64>>::HISTORY;
        let mut spring = gather_history(shear, at, w);
        let o = pair_contact(
            &approach,
            &law,
            &mut spring[..w],
            levers,
            dt,
            ctx.attraction,
        );
        let rmin = Lanes(std::array::from_fn(|l| ri.0[l].min(rj.0[l])));
        let (ti, tj) = lane_torques(&o);
        let overlap = o.touch.overlap;
        for (given, lanes) in out.shear[..w].iter_mut().zip(&spring) {
            *given = lanes.0;
        }
        out.f = o.forces.f.map(|x| x.0);
        out.ti = ti.map(|x| x.0);
        out.tj = tj.map(|x| x.0);
        out.overlap = overlap.0;
        out.rmin = rmin.0;
        out.over = overlap.gt(limit * rmin);
    }
}
