//! The Hertz law's Mindlin–Deresiewicz tangential model with partial slip (Mindlin &
//! Deresiewicz 1953, J. Appl. Mech. 20:327; in the incremental form of Thornton 1991,
//! Géotechnique 41:475, and Thornton & Yin 1991, Powder Technol. 65:153; docs/verification.md
//! §1, "Micro-slip").
//!
//! Under a constant normal force N the tangential force T on a Hertz contact of radius a grows
//! with the tangential displacement δ_t at the stiffness k_t = 8G*a θ, where θ falls from 1 to
//! 0 as the stick zone shrinks to nothing at T = μN:
//!
//! - loading (branch 0):   θ³ = 1 − |T|/(μN);
//! - unloading from the turning point T* (branch 1): θ³ = 1 − (T* − T)/(2μN);
//! - reloading from the turning point T** (branch 2): θ³ = 1 − (T − T**)/(2μN);
//!
//! T, T* and T** measured along the axis of the last turning point (Masing's rule: the
//! unloading curve is the loading curve scaled by two, and a branch that reaches the curve it
//! left rejoins it). Each step adds ΔT = 8G*aθ Δδ_t along that axis, at the current N (Thornton
//! 1991, eqs. 9–11, with μN of this step). While the normal force falls the contact radius
//! shrinks, and T, T* and T** are scaled by a/a_prev (Thornton, Cummins & Cleary 2013, Powder
//! Technol. 233:30, eq. 18; the rescale [`super::tangential_rescale`] applies to its force).
//!
//! Thornton's rules also add (−1)^k μΔN (1 − θ) to T while the normal force grows, the slip
//! annulus's traction following μp. That term is left out: at a held tangential displacement it
//! raises T for no work, and unloading gives it back at the higher stiffness, so the law would
//! create energy over a loop of overlap and displacement. Without it the law dissipates over
//! every loop (the energy test of src/physics/contact/laws.rs; docs/verification.md §1,
//! "Micro-slip: what the models give").
//!
//! In three dimensions the branches act along the turning point's axis (or T's, or the
//! increment's where there is none yet); an increment across that axis adds at the branch's
//! stiffness. Where |T + dashpot| exceeds μN the contact slides under the rule `R`
//! ([`super::coulomb`]), T is reset to what the rule has it carry, and the turning points are
//! forgotten: after gross slip the next reversal starts a fresh unloading branch.
//!
//! The dashpot, γ_t v_t with γ_t from the no-slip stiffness 8G*a
//! ([`super::damping_hertz`], LIGGGHTS' form), is added to T before the Coulomb test as for
//! the total spring.
//!
//! History, nine reals: T (3), T* (3), T** (along T*'s axis), the branch and a_prev, the contact
//! radius of the last step (0 before the first; a step with Δt = 0, the evaluation before the
//! first step, does not record it).

use super::coulomb::CoulombRule;
use super::law::{NormalPart, TangentialModel};
use super::tangential_mindlin::mindlin_stiffness;
use super::{checked, BadParameter, Coefficients};
use crate::physics::real::{per_lane, Lanes, Real, LANES};

/// The effective shear modulus of one material pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MindlinDeresiewicz<T = f64> {
    /// Effective shear modulus G*, Pa.
    pub g_star: T,
}

per_lane!(MindlinDeresiewicz { g_star });

impl MindlinDeresiewicz {
    /// The model of effective shear modulus `g_star` (≥ 0).
    pub fn new(g_star: f64) -> Result<MindlinDeresiewicz, BadParameter> {
        Ok(MindlinDeresiewicz {
            g_star: checked("G*", g_star, 0.0, false)?,
        })
    }
}

/// Where each part of the history lies.
const T_AT: usize = 0;
const TURN_AT: usize = 3;
const RETURN_AT: usize = 6;
const BRANCH_AT: usize = 7;
const RADIUS_AT: usize = 8;
/// Reals of history.
const REALS: usize = 9;

/// The branch a contact is on.
const LOADING: f64 = 0.0;
const UNLOADING: f64 = 1.0;
const RELOADING: f64 = 2.0;

fn dot3(a: &[f64], b: &[f64]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `v` turned into the plane normal to `n`, its length kept.
fn turn(v: &mut [f64], n: &[f64; 3]) {
    let size = dot3(v, v).sqrt();
    let along = dot3(v, n);
    for k in 0..3 {
        v[k] -= along * n[k];
    }
    let kept = dot3(v, v).sqrt();
    let scale = if kept > 0.0 { size / kept } else { 0.0 };
    for x in &mut v[..3] {
        *x *= scale;
    }
}

/// θ = (1 − x)^(1/3) for the share `x` of the slip zone, clipped to [0, 1].
fn theta(x: f64) -> f64 {
    (1.0 - x).clamp(0.0, 1.0).cbrt()
}

/// One contact's step (see the module docs): the force on i, advancing `h`.
fn step<R: CoulombRule>(
    c: &Coefficients<f64>,
    h: &mut [f64],
    n: &[f64; 3],
    v_t: &[f64; 3],
    limit: f64,
    dt: f64,
) -> [f64; 3] {
    turn(&mut h[T_AT..T_AT + 3], n);
    turn(&mut h[TURN_AT..TURN_AT + 3], n);
    let (a, a_prev) = (c.radius, h[RADIUS_AT]);
    if a < a_prev {
        let f = a / a_prev;
        for k in 0..3 {
            h[T_AT + k] *= f;
            h[TURN_AT + k] *= f;
        }
        h[RETURN_AT] *= f;
    }
    advance(c.k_t, h, v_t, dt, limit);
    let t = [h[T_AT], h[T_AT + 1], h[T_AT + 2]];
    let dashpot = [c.gamma_t * v_t[0], c.gamma_t * v_t[1], c.gamma_t * v_t[2]];
    let trial = [0, 1, 2].map(|k| R::trial(t[k], dashpot[k]));
    let size = dot3(&trial, &trial).sqrt();
    let sliding = size > limit;
    let ratio = if sliding { limit / size } else { 1.0 };
    let free = R::UNSPRUNG_SLIDES_FREE && dot3(&t, &t) == 0.0;
    let mut f = [0.0; 3];
    for k in 0..3 {
        let capped = trial[k] * ratio;
        f[k] = R::force(sliding, capped, t[k], dashpot[k]);
        if sliding {
            h[T_AT + k] = if free {
                0.0
            } else {
                R::reset(capped, dashpot[k])
            };
            h[TURN_AT + k] = 0.0;
        }
        if sliding && free {
            f[k] = 0.0;
        }
    }
    if sliding {
        h[RETURN_AT] = 0.0;
        h[BRANCH_AT] = LOADING;
    }
    if dt > 0.0 {
        h[RADIUS_AT] = a;
    }
    f
}

/// Adds the step's increment to T (`h[0..3]`) on the branch it takes, at the no-slip stiffness
/// `k0` = 8G*a scaled by θ, under the cap `limit` = μN.
fn advance(k0: f64, h: &mut [f64], v_t: &[f64; 3], dt: f64, limit: f64) {
    // The elastic force's increment opposes i's slip: ΔT = −k Δδ_t.
    let d = [-v_t[0] * dt, -v_t[1] * dt, -v_t[2] * dt];
    let size = |v: &[f64]| dot3(v, v).sqrt();
    let turned = size(&h[TURN_AT..TURN_AT + 3]);
    let held = size(&h[T_AT..T_AT + 3]);
    let moved = size(&d);
    // The axis of the branches: the last turning point's, else T's, else the increment's.
    let axis: [f64; 3] = if turned > 0.0 {
        [0, 1, 2].map(|k| h[TURN_AT + k] / turned)
    } else if held > 0.0 {
        [0, 1, 2].map(|k| h[T_AT + k] / held)
    } else if moved > 0.0 {
        d.map(|x| x / moved)
    } else {
        return;
    };
    let s = dot3(&d, &axis);
    let mut branch = h[BRANCH_AT];
    // A reversal starts the next branch; a new one on a reloading branch starts a fresh
    // unloading from where T is.
    if s < 0.0 && branch != UNLOADING {
        for k in 0..3 {
            h[TURN_AT + k] = h[T_AT + k];
        }
        h[RETURN_AT] = 0.0;
        branch = UNLOADING;
        return advance_on(k0, h, &d, limit, branch);
    }
    if s > 0.0 && branch == UNLOADING {
        h[RETURN_AT] = dot3(&h[T_AT..T_AT + 3], &axis);
        branch = RELOADING;
    }
    advance_on(k0, h, &d, limit, branch)
}

/// The increment `d` (of −δ_t) on `branch`, along the turning point's axis (or T's), and the
/// branch's end where it meets the loading curve.
fn advance_on(k0: f64, h: &mut [f64], d: &[f64; 3], limit: f64, branch: f64) {
    let size = |v: &[f64]| dot3(v, v).sqrt();
    let turned = size(&h[TURN_AT..TURN_AT + 3]);
    let held = size(&h[T_AT..T_AT + 3]);
    let moved = size(d);
    let axis: [f64; 3] = if branch != LOADING && turned > 0.0 {
        [0, 1, 2].map(|k| h[TURN_AT + k] / turned)
    } else if held > 0.0 {
        [0, 1, 2].map(|k| h[T_AT + k] / held)
    } else if moved > 0.0 {
        d.map(|x| x / moved)
    } else {
        return;
    };
    let tau = dot3(&h[T_AT..T_AT + 3], &axis);
    // No normal force, no stick zone: the Coulomb test then takes T to zero.
    let theta = if limit <= 0.0 {
        0.0
    } else if branch == UNLOADING {
        theta((turned - tau) / (2.0 * limit))
    } else if branch == RELOADING {
        theta((tau - h[RETURN_AT]) / (2.0 * limit))
    } else {
        theta(held / limit)
    };
    let spring = k0 * theta;
    for k in 0..3 {
        h[T_AT + k] += spring * d[k];
    }
    let tau = dot3(&h[T_AT..T_AT + 3], &axis);
    // Masing: an unloading branch that reaches −T*, or a reloading one that reaches T*, is back
    // on the loading curve.
    let ended = (branch == UNLOADING && tau <= -turned) || (branch == RELOADING && tau >= turned);
    h[BRANCH_AT] = if ended { LOADING } else { branch };
    if ended {
        for k in 0..3 {
            h[TURN_AT + k] = 0.0;
        }
        h[RETURN_AT] = 0.0;
    }
}

impl TangentialModel<f64> for MindlinDeresiewicz<f64> {
    const HISTORY: usize = REALS;
    const NEEDS_RADIUS: bool = true;

    #[inline(always)]
    fn stiffness(&self, normal: &NormalPart<f64>) -> (f64, f64) {
        mindlin_stiffness(self.g_star, normal)
    }

    #[inline(always)]
    fn force<R: CoulombRule>(
        &self,
        c: &Coefficients<f64>,
        history: &mut [f64],
        n: &[f64; 3],
        v_t: &[f64; 3],
        limit: f64,
        dt: f64,
    ) -> [f64; 3] {
        step::<R>(c, history, n, v_t, limit, dt)
    }

    fn released(&self, _history: &[f64]) -> Option<f64> {
        None
    }

    /// ½ |T|²/(8G*a): the energy at the no-slip stiffness (an upper bound of the partial-slip
    /// contact's, which stores less for the same T).
    fn stored(&self, c: &Coefficients<f64>, history: &[f64]) -> f64 {
        0.5 * dot3(history, history) * c.inv_k_t
    }

    fn swapped(history: &mut [f64]) {
        for x in &mut history[T_AT..TURN_AT + 3] {
            *x = -*x;
        }
    }
}

/// Side by side: each lane through the scalar step (the branches make a lane-wise form no
/// faster), so a lane's result is the scalar one bit for bit.
impl TangentialModel<Lanes> for MindlinDeresiewicz<Lanes> {
    const HISTORY: usize = REALS;
    const NEEDS_RADIUS: bool = true;

    #[inline(always)]
    fn stiffness(&self, normal: &NormalPart<Lanes>) -> (Lanes, Lanes) {
        mindlin_stiffness(self.g_star, normal)
    }

    fn force<R: CoulombRule>(
        &self,
        c: &Coefficients<Lanes>,
        history: &mut [Lanes],
        n: &[Lanes; 3],
        v_t: &[Lanes; 3],
        limit: Lanes,
        dt: Lanes,
    ) -> [Lanes; 3] {
        let mut out = [Lanes::splat(0.0); 3];
        for l in 0..LANES {
            let c1 = Coefficients {
                elastic: c.elastic.0[l],
                gamma_n: c.gamma_n.0[l],
                k_t: c.k_t.0[l],
                inv_k_t: c.inv_k_t.0[l],
                gamma_t: c.gamma_t.0[l],
                radius: c.radius.0[l],
            };
            let mut h = [0.0; REALS];
            for (x, lanes) in h.iter_mut().zip(history.iter()) {
                *x = lanes.0[l];
            }
            let f = step::<R>(
                &c1,
                &mut h,
                &n.map(|x| x.0[l]),
                &v_t.map(|x| x.0[l]),
                limit.0[l],
                dt.0[l],
            );
            for (lanes, x) in history.iter_mut().zip(h) {
                lanes.0[l] = x;
            }
            for k in 0..3 {
                out[k].0[l] = f[k];
            }
        }
        out
    }

    fn released(&self, _history: &[Lanes]) -> Option<Lanes> {
        None
    }

    fn stored(&self, c: &Coefficients<Lanes>, history: &[Lanes]) -> Lanes {
        let t2 = history[0] * history[0] + history[1] * history[1] + history[2] * history[2];
        Lanes::splat(0.5) * t2 * c.inv_k_t
    }

    fn swapped(history: &mut [f64]) {
        <MindlinDeresiewicz<f64> as TangentialModel<f64>>::swapped(history)
    }
}

#[cfg(test)]
mod tests {
    use super::super::compliance;
    use super::super::coulomb::TotalLimit;
    use super::*;

    /// A contact of radius `a`, G* = 1e9 Pa, no dashpot.
    fn coefficients(a: f64) -> Coefficients {
        let k_t = 8e9 * a;
        Coefficients {
            elastic: 0.0,
            gamma_n: 0.0,
            k_t,
            inv_k_t: compliance(k_t),
            gamma_t: 0.0,
            radius: a,
        }
    }

    /// T after displacing the contact monotonically by `delta` in `steps` steps at constant
    /// N (μN = `limit`), radius `a`.
    fn load(h: &mut [f64; REALS], a: f64, limit: f64, delta: f64, steps: usize) -> f64 {
        let m = MindlinDeresiewicz::new(1e9).unwrap();
        let n = [0.0, 0.0, 1.0];
        let dt = 1e-6;
        let v = [delta / (steps as f64 * dt), 0.0, 0.0];
        let mut f = [0.0; 3];
        for _ in 0..steps {
            f = m.force::<TotalLimit>(&coefficients(a), h, &n, &v, limit, dt);
        }
        f[0]
    }

    #[test]
    fn monotonic_loading_follows_mindlins_closed_form() {
        // Mindlin (1949): T/μN = 1 − (1 − 8G*a δ/(1.5 μN))^(3/2) for δ below the slip
        // displacement 3μN/(16G*a); with G* = 1e9, a = 1e-4, μN = 10: δ_slip = 1.875e-5.
        let (a, limit) = (1e-4, 10.0);
        for delta in [2e-6, 8e-6, 1.5e-5, 1.8e-5] {
            let mut h = [0.0; REALS];
            let t = -load(&mut h, a, limit, delta, 20_000);
            let exact = limit * (1.0 - (1.0 - 16e9 * a * delta / (3.0 * limit)).powf(1.5));
            assert!(
                (t - exact).abs() < 2e-3 * exact,
                "δ = {delta}: {t} vs {exact}"
            );
        }
        // Past the slip displacement the contact slides at μN.
        let mut h = [0.0; REALS];
        assert!((-load(&mut h, a, limit, 3e-5, 20_000) - limit).abs() < 1e-9);
    }

    #[test]
    fn unloading_is_the_loading_curve_doubled_and_rejoins_it() {
        // Load to δ₁, unload by 2δ₁: Masing gives T = −T(δ₁) at the end, then reloading by 2δ₁
        // returns to T(δ₁) (the loop closes), to 2e-3 of the closed forms.
        let (a, limit) = (1e-4, 10.0);
        let d1 = 1.2e-5;
        let t1 = |d: f64| limit * (1.0 - (1.0 - 16e9 * a * d / (3.0 * limit)).powf(1.5));
        let mut h = [0.0; REALS];
        let top = -load(&mut h, a, limit, d1, 20_000);
        assert!((top - t1(d1)).abs() < 2e-3 * top);
        // Half-way down: T* − T = 2 T(Δ/2), the unloading law.
        let mid = -load(&mut h, a, limit, -d1, 20_000);
        assert!((top - mid - 2.0 * t1(d1 / 2.0)).abs() < 2e-3 * top, "{mid}");
        let bottom = -load(&mut h, a, limit, -d1, 20_000);
        assert!((bottom + top).abs() < 2e-3 * top, "{bottom} vs −{top}");
        let back = -load(&mut h, a, limit, 2.0 * d1, 40_000);
        assert!((back - top).abs() < 2e-3 * top, "{back} vs {top}");
    }

    #[test]
    fn a_shrinking_contact_scales_the_force_and_its_turning_points() {
        let m = MindlinDeresiewicz::new(1e9).unwrap();
        let mut h = [-2.0, 0.0, 0.0, -3.0, 0.0, 0.0, 0.5, UNLOADING, 2e-4];
        m.force::<TotalLimit>(
            &coefficients(1e-4),
            &mut h,
            &[0.0, 0.0, 1.0],
            &[0.0; 3],
            10.0,
            1e-6,
        );
        assert_eq!(h, [-1.0, 0.0, 0.0, -1.5, 0.0, 0.0, 0.25, UNLOADING, 1e-4]);
    }

    #[test]
    fn lanes_give_the_scalar_step() {
        let m = MindlinDeresiewicz::new(1e9).unwrap();
        let ml: MindlinDeresiewicz<Lanes> = crate::physics::real::PerLane::splat(&m);
        let c = coefficients(1e-4);
        let cl = Coefficients {
            elastic: Lanes::splat(0.0),
            gamma_n: Lanes::splat(0.0),
            k_t: Lanes::splat(c.k_t),
            inv_k_t: Lanes::splat(c.inv_k_t),
            gamma_t: Lanes::splat(0.0),
            radius: Lanes::splat(1e-4),
        };
        let v = [0.3, -0.1, 0.0];
        let n = [0.0, 0.0, 1.0];
        let mut h = [0.0; REALS];
        let mut hl = [Lanes::splat(0.0); REALS];
        for _ in 0..5 {
            let f = m.force::<TotalLimit>(&c, &mut h, &n, &v, 1.0, 1e-8);
            let fl = ml.force::<TotalLimit>(
                &cl,
                &mut hl,
                &n.map(Lanes::splat),
                &v.map(Lanes::splat),
                Lanes::splat(1.0),
                Lanes::splat(1e-8),
            );
            for k in 0..3 {
                assert_eq!(fl[k].0, [f[k]; LANES]);
            }
        }
    }
}
