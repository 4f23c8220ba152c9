//! The Coulomb limit (seed eqs. 4–6; docs/design.md, "Coulomb limit"): where the tangential
//! trial force exceeds F_crit = μ|F_n| the contact slides, the force is scaled to F_crit along
//! the trial force's direction, and the spring is reset to carry it
//! ([`super::tangential_history`]). Which force is compared with F_crit is the rule:
//! [`TotalLimit`] (spring and dashpot, the seed; `coulomb_limit = "total"`) or [`SpringLimit`]
//! (the spring alone, the dashpot added uncapped while sticking; LIGGGHTS 3.8,
//! `coulomb_limit = "spring"`). The rule is a type, so the kernels decide it once, not per contact.

use std::marker::PhantomData;

use super::{checked, BadParameter, CoulombLimit};
use crate::physics::real::{Lanes, PerLane, Real, LANES};

/// What the Coulomb limit compares with μ|F_n|, and what a sticking contact's force is.
pub trait CoulombRule: Copy + Default + Send + Sync + 'static {
    /// The case's name for the rule.
    const LIMIT: CoulombLimit;
    /// The trial force's component from the spring's −k_t ξ and the dashpot's γ_t v_t.
    fn trial<T: Real>(spring: T, dashpot: T) -> T;
    /// The force's component: `capped`, the trial scaled to the limit (by 1 while sticking),
    /// or what the rule adds to it while the contact sticks.
    fn force<T: Real>(sliding: T::Mask, capped: T, spring: T, dashpot: T) -> T;
}

/// The whole tangential force, spring and dashpot, capped at μ|F_n| (the seed's eqs. 4–6).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TotalLimit;

/// Only the spring force compared with μ|F_n|; the dashpot added, uncapped, while sticking
/// (LIGGGHTS 3.8 and YADE ViscElPhys; docs/engines.md, "Linear law").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SpringLimit;

impl CoulombRule for TotalLimit {
    const LIMIT: CoulombLimit = CoulombLimit::Total;
    #[inline(always)]
    fn trial<T: Real>(spring: T, dashpot: T) -> T {
        spring - dashpot
    }
    #[inline(always)]
    fn force<T: Real>(_sliding: T::Mask, capped: T, _spring: T, _dashpot: T) -> T {
        capped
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
    }
}
