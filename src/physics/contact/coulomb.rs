//! The Coulomb limit (seed eqs. 4–6; docs/design.md, "Coulomb limit"): where the tangential
//! trial force exceeds F_crit = μ|F_n| the contact slides, the force is scaled to F_crit along
//! the trial force's direction, and the spring is reset ([`super::tangential_history`]). Which
//! force is compared with F_crit, and what the reset spring carries, is the rule:
//! [`TotalLimit`] (spring and dashpot capped, the spring reset to carry the cap; the seed,
//! `coulomb_limit = "total"`), [`SpringLimit`] (the spring alone, the dashpot added uncapped
//! while sticking; LIGGGHTS 3.8, `coulomb_limit = "spring"`) or [`TotalLessDashpotLimit`]
//! (spring and dashpot capped, the spring reset to carry the cap less the dashpot; LAMMPS,
//! `coulomb_limit = "total_less_dashpot"`). The rule is a type, so the kernels decide it once,
//! not per contact.

use std::marker::PhantomData;

use super::{checked, BadParameter, CoulombLimit};
use crate::physics::real::{Lanes, PerLane, Real, LANES};

/// What the Coulomb limit compares with μ|F_n|, what a sticking contact's force is, and how the
/// spring is reset and kept. The defaults are the seed's rule ([`TotalLimit`]); each other rule
/// overrides where it differs.
pub trait CoulombRule: Copy + Default + Send + Sync + 'static {
    /// The case's name for the rule.
    const LIMIT: CoulombLimit;
    /// The trial force's component from the spring's −k_t ξ and the dashpot's γ_t v_t: by
    /// default both.
    #[inline(always)]
    fn trial<T: Real>(spring: T, dashpot: T) -> T {
        spring - dashpot
    }
    /// The force's component: `capped`, the trial scaled to the limit (by 1 while sticking),
    /// or what the rule adds to it while the contact sticks. By default `capped`.
    #[inline(always)]
    fn force<T: Real>(_sliding: T::Mask, capped: T, _spring: T, _dashpot: T) -> T {
        capped
    }
    /// The force component the spring −k_t ξ is reset to carry where the contact slides: by
    /// default the capped force.
    #[inline(always)]
    fn reset<T: Real>(capped: T, _dashpot: T) -> T {
        capped
    }
    /// Whether a contact that slides with no spring at all (ξ = 0: its dashpot alone exceeds
    /// the cap) gets no tangential force and keeps ξ = 0 (LAMMPS: its reset needs a spring).
    const UNSPRUNG_SLIDES_FREE: bool = false;
    /// Advances the spring `shear` by the slip `v_t` over `dt` and keeps it in the tangent plane
    /// of the current normal `n` (from i towards the contact), for a contact of stiffness `k_t`
    /// and cap `limit`: by default the sum projected, without rescaling (LIGGGHTS 3.8).
    #[inline(always)]
    fn advance<T: Real>(shear: &mut [T; 3], n: &[T; 3], v_t: &[T; 3], dt: T, _k_t: T, _limit: T) {
        for k in 0..3 {
            shear[k] = shear[k] + v_t[k] * dt;
        }
        let along = shear[0] * n[0] + shear[1] * n[1] + shear[2] * n[2];
        for k in 0..3 {
            shear[k] = shear[k] - along * n[k];
        }
    }
}

/// The whole tangential force, spring and dashpot, capped at μ|F_n| (the seed's eqs. 4–6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TotalLimit;

/// LAMMPS' tangential history (`linear_history` and `mindlin`; docs/engines.md, "LAMMPS"): the
/// whole tangential force capped as [`TotalLimit`], the spring reset so that spring and dashpot
/// together give the cap, turned into a new tangent plane keeping its length, and no force
/// where a contact slides with no spring yet. The next step's trial force then starts at the
/// cap if the slip is unchanged; the price is friction impulse lost while the dashpot is large
/// (docs/verification.md §1, test 6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TotalLessDashpotLimit;

/// Only the spring force compared with μ|F_n|; the dashpot added, uncapped, while sticking
/// (LIGGGHTS 3.8 and YADE ViscElPhys; docs/engines.md, "Linear law").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SpringLimit;

impl CoulombRule for TotalLimit {
    const LIMIT: CoulombLimit = CoulombLimit::Total;
}

impl CoulombRule for TotalLessDashpotLimit {
    const LIMIT: CoulombLimit = CoulombLimit::TotalLessDashpot;
    const UNSPRUNG_SLIDES_FREE: bool = true;
    #[inline(always)]
    fn reset<T: Real>(capped: T, dashpot: T) -> T {
        // −k_t ξ − γ_t v_t = capped.
        capped + dashpot
    }
    #[inline(always)]
    fn advance<T: Real>(shear: &mut [T; 3], n: &[T; 3], v_t: &[T; 3], dt: T, k_t: T, limit: T) {
        // The spring is turned into the tangent plane, its length kept, where the force its
        // normal part gives exceeds 1e-10 of the cap (LAMMPS' `frameupdate`).
        let along = shear[0] * n[0] + shear[1] * n[1] + shear[2] * n[2];
        let size = (shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]).sqrt();
        let turn = (along.abs() * k_t).gt(T::splat(1e-10) * limit);
        let along = T::select(turn, along, T::splat(0.0));
        let plane = [0, 1, 2].map(|k| shear[k] - along * n[k]);
        let kept = (plane[0] * plane[0] + plane[1] * plane[1] + plane[2] * plane[2]).sqrt();
        let scale = T::select(
            turn,
            T::select(kept.gt(T::splat(0.0)), size / kept, T::splat(0.0)),
            T::splat(1.0),
        );
        for k in 0..3 {
            shear[k] = plane[k] * scale + v_t[k] * dt;
        }
    }
}

impl CoulombRule for SpringLimit {
    const LIMIT: CoulombLimit = CoulombLimit::Spring;
    #[inline(always)]
    fn trial<T: Real>(spring: T, _dashpot: T) -> T {
        spring
    }
    #[inline(always)]
    fn force<T: Real>(sliding: T::Mask, capped: T, spring: T, dashpot: T) -> T {
        // Sticking under LIGGGHTS' rule: the dashpot is added to the spring, uncapped.
        T::select(sliding, capped, spring - dashpot)
    }
}

/// The friction coefficient of one material pair, under the rule `R`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coulomb<R, T = f64> {
    /// Coulomb friction coefficient μ.
    pub mu: T,
    rule: PhantomData<R>,
}

impl<R: CoulombRule> Coulomb<R> {
    /// The limit of a pair with friction coefficient `mu` (≥ 0; 0 is frictionless).
    pub fn new(mu: f64) -> Result<Coulomb<R>, BadParameter> {
        Ok(Coulomb {
            mu: checked("friction", mu, 0.0, false)?,
            rule: PhantomData,
        })
    }
}

impl<R, T: Real> Coulomb<R, T> {
    /// F_crit = μ|F_n|, N.
    #[inline(always)]
    pub fn critical(&self, f_n: T) -> T {
        self.mu * f_n.abs()
    }
}

impl<R: CoulombRule> PerLane for Coulomb<R> {
    type Lanes = Coulomb<R, Lanes>;
    #[inline(always)]
    fn splat(&self) -> Self::Lanes {
        Coulomb {
            mu: Lanes::splat(self.mu),
            rule: PhantomData,
        }
    }
    #[inline(always)]
    fn gather(each: [&Self; LANES]) -> Self::Lanes {
        Coulomb {
            mu: Lanes(each.map(|p| p.mu)),
            rule: PhantomData,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lammps_turns_the_spring_keeping_its_length() {
        // A spring of 1e-3 m along x, the normal turned to lean 0.1 onto it.
        let n = {
            let m = (1.0f64 + 0.01).sqrt();
            [-0.1 / m, 0.0, 1.0 / m]
        };
        let (k_t, limit) = (1e3, 1.0);
        let mut projected = [1e-3, 0.0, 0.0];
        TotalLimit::advance(&mut projected, &n, &[0.0; 3], 0.0, k_t, limit);
        let mut turned = [1e-3, 0.0, 0.0];
        TotalLessDashpotLimit::advance(&mut turned, &n, &[0.0; 3], 0.0, k_t, limit);
        let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        for s in [&projected, &turned] {
            assert!(dot(s, &n).abs() < 1e-18, "{s:?}");
        }
        // Projected, it is shorter by the factor cos θ; turned, its length stays.
        assert!((dot(&projected, &projected).sqrt() - 1e-3 / 1.01f64.sqrt()).abs() < 1e-15);
        assert!((dot(&turned, &turned).sqrt() - 1e-3).abs() < 1e-15);
        // Below LAMMPS' threshold (k_t|ξ·n| ≤ 1e-10 μ|F_n|) the spring is left as it is.
        let mut small = [1e-3, 0.0, 0.0];
        TotalLessDashpotLimit::advance(&mut small, &n, &[0.0; 3], 0.0, k_t, 1e12);
        assert_eq!(small, [1e-3, 0.0, 0.0]);
    }

    #[test]
    fn the_limit_is_mu_times_the_normal_force_either_sign() {
        let c = Coulomb::<TotalLimit>::new(0.5).unwrap();
        assert_eq!(c.critical(4.0), 2.0);
        assert_eq!(c.critical(-4.0), 2.0);
    }

    #[test]
    fn a_negative_or_infinite_friction_is_refused() {
        assert!(Coulomb::<SpringLimit>::new(-0.1).is_err());
        assert!(Coulomb::<SpringLimit>::new(f64::INFINITY).is_err());
        assert!(Coulomb::<SpringLimit>::new(0.0).is_ok());
    }

    #[test]
    fn the_rules_differ_only_while_sticking() {
        // Sliding: both give the capped force.
        assert_eq!(TotalLimit::force::<f64>(true, 1.5, -3.0, 2.0), 1.5);
        assert_eq!(SpringLimit::force::<f64>(true, 1.5, -3.0, 2.0), 1.5);
        // Sticking: the total rule's trial already holds the dashpot; the spring rule adds it.
        assert_eq!(TotalLimit::trial(-3.0, 2.0), -5.0);
        assert_eq!(SpringLimit::trial(-3.0, 2.0), -3.0);
        assert_eq!(SpringLimit::force::<f64>(false, -3.0, -3.0, 2.0), -5.0);
        // Sliding, the reset spring carries the cap, or under LAMMPS' rule the cap less the
        // dashpot's force −γ_t v_t = −2.
        assert_eq!(TotalLimit::reset(1.5, 2.0), 1.5);
        assert_eq!(SpringLimit::reset(1.5, 2.0), 1.5);
        assert_eq!(TotalLessDashpotLimit::reset(1.5, 2.0), 3.5);
        assert_eq!(TotalLessDashpotLimit::trial(-3.0, 2.0), -5.0);
    }
}
