//! The Hertz law's tangential models that rescale their history while the contact unloads
//! (LAMMPS `pair granular`, `tangential mindlin_rescale` and `mindlin_rescale/force`; its
//! source, `pair_granular.cpp`, docs/engines.md "LAMMPS"), at Mindlin's no-slip stiffness
//! k_t = 8G*a with a = √(R*δ) the normal model's contact radius:
//!
//! - [`RescaledSpring`] (`mindlin_rescale`): the total spring ξ of
//!   [`super::tangential_history`], F_t = −k_t ξ − γ_t v_t, with ξ scaled by a/a_prev whenever the
//!   contact radius has shrunk since the last step;
//! - [`RescaledForce`] (`mindlin_rescale/force`): the incremental force
//!   T ← T − k_t v_t Δt (Thornton, Cummins & Cleary 2013, Powder Technol. 233:30, eq. 18),
//!   F_t = T − γ_t v_t, with T scaled by a/a_prev whenever the contact radius has shrunk.
//!
//! Why: with a stiffness that grows with the overlap, a total spring releases, as the overlap
//! shrinks, a force that was never loaded at that stiffness and so creates energy over a
//! loading–unloading cycle (Thornton, Cummins & Cleary 2011, Powder Technol. 210:189;
//! docs/verification.md §1, "Micro-slip"). The incremental force adds each step's increment at
//! the stiffness of that step; scaling by a/a_prev on unloading takes the force down with the
//! area that carries it. Both keep four reals: the spring (or force) and a_prev, the contact
//! radius at the last step (0 before the first), which a step with Δt = 0 (the evaluation
//! before the first step) does not record, as LAMMPS' `historyupdate` off.
//!
//! The Coulomb limit and the reset while sliding follow the rule `R` ([`super::coulomb`]); under
//! `total_less_dashpot` both are LAMMPS' own.

use super::coulomb::CoulombRule;
use super::law::{NormalPart, TangentialModel};
use super::tangential_mindlin::mindlin_stiffness;
use super::{checked, BadParameter, Coefficients};
use crate::physics::real::{per_lane, Real};

/// Mindlin's spring with the unloading rescale (`mindlin_rescale`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RescaledSpring<T = f64> {
    /// Effective shear modulus G*, Pa.
    pub g_star: T,
}

/// Mindlin's incremental force with the unloading rescale (`mindlin_rescale/force`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RescaledForce<T = f64> {
    /// Effective shear modulus G*, Pa.
    pub g_star: T,
}

per_lane!(RescaledSpring { g_star });
per_lane!(RescaledForce { g_star });

impl RescaledSpring {
    /// The model of effective shear modulus `g_star` (≥ 0).
    pub fn new(g_star: f64) -> Result<RescaledSpring, BadParameter> {
        Ok(RescaledSpring {
            g_star: checked("G*", g_star, 0.0, false)?,
        })
    }
}

impl RescaledForce {
    /// The model of effective shear modulus `g_star` (≥ 0).
    pub fn new(g_star: f64) -> Result<RescaledForce, BadParameter> {
        Ok(RescaledForce {
            g_star: checked("G*", g_star, 0.0, false)?,
        })
    }
}

/// Scales the vector `v` by a/a_prev where the contact radius `a` is below `a_prev` (LAMMPS:
/// `if (a < history[3])`), and leaves it exactly as it is otherwise.
#[inline(always)]
fn rescale<T: Real>(v: &mut [T], a: T, a_prev: T) {
    let factor = T::select(a_prev.gt(a), a / a_prev, T::splat(1.0));
    for x in &mut v[..3] {
        *x = *x * factor;
    }
}

/// Records the contact radius of a step that advanced the history.
#[inline(always)]
fn record<T: Real>(history: &mut [T], a: T, dt: T) {
    history[3] = T::select(dt.gt(T::splat(0.0)), a, history[3]);
}

impl<T: Real> TangentialModel<T> for RescaledSpring<T> {
    /// The spring ξ and a_prev.
    const HISTORY: usize = 4;
    const NEEDS_RADIUS: bool = true;

    #[inline(always)]
    fn stiffness(&self, normal: &NormalPart<T>) -> (T, T) {
        mindlin_stiffness(self.g_star, normal)
    }

    #[inline(always)]
    fn force<R: CoulombRule>(
        &self,
        c: &Coefficients<T>,
        history: &mut [T],
        n: &[T; 3],
        v_t: &[T; 3],
        limit: T,
        dt: T,
    ) -> [T; 3] {
        let a_prev = history[3];
        rescale(history, c.radius, a_prev);
        let spring: &mut [T; 3] = (&mut history[..3]).try_into().expect("three reals");
        let f = super::tangential_history::spring_force::<T, R>(c, spring, n, v_t, limit, dt);
        record(history, c.radius, dt);
        f
    }

    /// None: the stiffness vanishes with the overlap, and the spring's energy with it.
    #[inline(always)]
    fn released(&self, _history: &[T]) -> Option<T> {
        None
    }
}

impl<T: Real> TangentialModel<T> for RescaledForce<T> {
    /// The elastic force T and a_prev.
    const HISTORY: usize = 4;
    const NEEDS_RADIUS: bool = true;

    #[inline(always)]
    fn stiffness(&self, normal: &NormalPart<T>) -> (T, T) {
        mindlin_stiffness(self.g_star, normal)
    }

    #[inline(always)]
    fn force<R: CoulombRule>(
        &self,
        c: &Coefficients<T>,
        history: &mut [T],
        n: &[T; 3],
        v_t: &[T; 3],
        limit: T,
        dt: T,
    ) -> [T; 3] {
        let a_prev = history[3];
        rescale(history, c.radius, a_prev);
        let t: &mut [T; 3] = (&mut history[..3]).try_into().expect("three reals");
        let f = force_history::<T, R>(c, t, n, v_t, limit, dt);
        record(history, c.radius, dt);
        f
    }

    #[inline(always)]
    fn released(&self, _history: &[T]) -> Option<T> {
        None
    }

    /// ½ |T|²/k_t.
    #[inline(always)]
    fn stored(&self, c: &Coefficients<T>, history: &[T]) -> T {
        let t2 = history[0] * history[0] + history[1] * history[1] + history[2] * history[2];
        T::splat(0.5) * t2 * c.inv_k_t
    }
}

/// The incremental force T (the elastic tangential force on i) turned into the tangent plane of
/// `n` and advanced by −k_t v_t Δt, then the trial force, cap and reset of the rule `R` as for
/// the spring ([`super::tangential_history::spring_force`]), with T in place of −k_t ξ. The
/// rule's `advance` turns T and adds its increment: it is handed the increment's rate −k_t v_t
/// and a unit stiffness, so that LAMMPS' test for turning (|T·n| > 10⁻¹⁰ μ|F_n|) reads T itself.
#[inline(always)]
fn force_history<T: Real, R: CoulombRule>(
    c: &Coefficients<T>,
    t: &mut [T; 3],
    n: &[T; 3],
    v_t: &[T; 3],
    limit: T,
    dt: T,
) -> [T; 3] {
    let rate = [-(c.k_t * v_t[0]), -(c.k_t * v_t[1]), -(c.k_t * v_t[2])];
    R::advance(t, n, &rate, dt, T::splat(1.0), limit);
    let dashpot = [c.gamma_t * v_t[0], c.gamma_t * v_t[1], c.gamma_t * v_t[2]];
    let trial = [0, 1, 2].map(|k| R::trial(t[k], dashpot[k]));
    let size = (trial[0] * trial[0] + trial[1] * trial[1] + trial[2] * trial[2]).sqrt();
    let sliding = size.gt(limit);
    let ratio = T::select(sliding, limit / size, T::splat(1.0));
    // As LAMMPS: a contact sliding with no elastic force yet gets none and keeps none.
    let held = t[0] * t[0] + t[1] * t[1] + t[2] * t[2];
    let free = R::UNSPRUNG_SLIDES_FREE;
    let mut f = [T::splat(0.0); 3];
    for k in 0..3 {
        let capped = trial[k] * ratio;
        let spring = t[k];
        t[k] = T::select(sliding, R::reset(capped, dashpot[k]), spring);
        f[k] = R::force(sliding, capped, spring, dashpot[k]);
        if free {
            let sprung = held.gt(T::splat(0.0));
            t[k] = T::select(sprung, t[k], T::select(sliding, T::splat(0.0), t[k]));
            f[k] = T::select(sprung, f[k], T::select(sliding, T::splat(0.0), f[k]));
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::super::compliance;
    use super::super::coulomb::{TotalLessDashpotLimit, TotalLimit};
    use super::*;

    fn coefficients(a: f64, g_star: f64, gamma_t: f64) -> Coefficients {
        let k_t = 8.0 * g_star * a;
        Coefficients {
            elastic: 0.0,
            gamma_n: 0.0,
            k_t,
            inv_k_t: compliance(k_t),
            gamma_t,
            radius: a,
        }
    }

    #[test]
    fn the_spring_shrinks_with_the_contact_radius_and_not_while_it_grows() {
        let m = RescaledSpring::new(1e9).unwrap();
        let n = [0.0, 0.0, 1.0];
        let mut h = [1e-6, 0.0, 0.0, 2e-4];
        // Radius down from 2e-4 to 1e-4: ξ halves before the step's slip (none) is added.
        let c = coefficients(1e-4, 1e9, 0.0);
        let f = m.force::<TotalLimit>(&c, &mut h, &n, &[0.0; 3], 1e9, 1e-6);
        assert_eq!(h, [0.5e-6, 0.0, 0.0, 1e-4]);
        assert_eq!(f[0], -c.k_t * 0.5e-6);
        // Radius up again: ξ is kept.
        let c = coefficients(3e-4, 1e9, 0.0);
        m.force::<TotalLimit>(&c, &mut h, &n, &[0.0; 3], 1e9, 1e-6);
        assert_eq!(h, [0.5e-6, 0.0, 0.0, 3e-4]);
        // A step with Δt = 0 does not record the radius.
        let c = coefficients(5e-4, 1e9, 0.0);
        m.force::<TotalLimit>(&c, &mut h, &n, &[0.0; 3], 1e9, 0.0);
        assert_eq!(h[3], 3e-4);
    }

    #[test]
    fn the_force_history_adds_each_increment_at_its_own_stiffness() {
        let m = RescaledForce::new(1e9).unwrap();
        let n = [0.0, 0.0, 1.0];
        let v = [1.0, 0.0, 0.0];
        let mut h = [0.0; 4];
        let (a1, a2) = (1e-4, 2e-4);
        m.force::<TotalLimit>(&coefficients(a1, 1e9, 0.0), &mut h, &n, &v, 1e9, 1e-9);
        let f = m.force::<TotalLimit>(&coefficients(a2, 1e9, 0.0), &mut h, &n, &v, 1e9, 1e-9);
        let expected = -(8e9 * a1 * 1e-9) - 8e9 * a2 * 1e-9;
        assert!((f[0] - expected).abs() < 1e-15 * expected.abs(), "{f:?}");
        // A total spring at the second radius would give −8G*a₂ × 2e-9: more.
        assert!(f[0].abs() < 8e9 * a2 * 2e-9);
        // Unloading back to a₁ halves the force.
        let f = m.force::<TotalLimit>(
            &coefficients(a1, 1e9, 0.0),
            &mut h,
            &n,
            &[0.0; 3],
            1e9,
            1e-9,
        );
        assert!(
            (f[0] - expected / 2.0).abs() < 1e-15 * expected.abs(),
            "{f:?}"
        );
    }

    #[test]
    fn sliding_caps_the_force_and_resets_the_history_under_each_rule() {
        let m = RescaledForce::new(1e9).unwrap();
        let n = [0.0, 0.0, 1.0];
        let c = coefficients(1e-4, 1e9, 10.0);
        let v = [1.0, 0.0, 0.0];
        let mut h = [-3.0, 0.0, 0.0, 1e-4];
        let f = m.force::<TotalLimit>(&c, &mut h, &n, &v, 1.0, 1e-9);
        assert!(
            (f[0] + 1.0).abs() < 1e-12 && (h[0] + 1.0).abs() < 1e-12,
            "{f:?} {h:?}"
        );
        let mut h = [-3.0, 0.0, 0.0, 1e-4];
        let f = m.force::<TotalLessDashpotLimit>(&c, &mut h, &n, &v, 1.0, 1e-9);
        // LAMMPS: the history carries the cap plus the dashpot's share, T = −1 + 10.
        assert!(
            (f[0] + 1.0).abs() < 1e-12 && (h[0] - 9.0).abs() < 1e-12,
            "{f:?} {h:?}"
        );
    }
}
