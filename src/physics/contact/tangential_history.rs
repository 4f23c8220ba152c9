//! The total tangential spring with history (seed eqs. 2 and 4–6; docs/design.md, "Tangential
//! force" and "Coulomb limit"): the spring ξ, the contact's history, accumulates v_t Δt and is
//! kept in the current tangent plane; F_t = −k_t ξ − γ_t v_t; where the rule's trial force
//! exceeds F_crit = μ|F_n| the force is scaled to F_crit and the spring reset as the rule says.
//! The tangential models whose history is this spring ([`super::tangential_linear`],
//! [`super::tangential_mindlin`]) differ only in their stiffness; one with a loading history
//! (Mindlin–Deresiewicz) brings its own [`TangentialModel::force`].
//!
//! [`TangentialModel::force`]: super::TangentialModel::force

use super::coulomb::CoulombRule;
use super::Coefficients;
use crate::physics::real::Real;

/// Advances the spring `shear` (m) by the slip `v_t` over `dt`, keeps it in the tangent plane of
/// `n`, and returns the tangential force on i, capped at `limit` = μ|F_n| under the rule `R`.
/// While sliding the spring is reset to the force the rule has it carry (seed eq. 5: the capped
/// force).
#[inline(always)]
pub fn spring_force<T: Real, R: CoulombRule>(
    c: &Coefficients<T>,
    shear: &mut [T; 3],
    n: &[T; 3],
    v_t: &[T; 3],
    limit: T,
    dt: T,
) -> [T; 3] {
    R::advance(shear, n, v_t, dt, c.k_t, limit);
    // Written without data-dependent branches: in a dense packing sticking and sliding contacts
    // alternate at random, and a mispredicted branch here costs more than the division; it is
    // also what lets four contacts go through it side by side.
    let spring = [-c.k_t * shear[0], -c.k_t * shear[1], -c.k_t * shear[2]];
    let dashpot = [c.gamma_t * v_t[0], c.gamma_t * v_t[1], c.gamma_t * v_t[2]];
    let trial = [0, 1, 2].map(|k| R::trial(spring[k], dashpot[k]));
    let size = (trial[0] * trial[0] + trial[1] * trial[1] + trial[2] * trial[2]).sqrt();
    let sliding = size.gt(limit);
    // Sliding (seed eqs. 4–6): scale to μ|F_n| and reset the spring to what the rule has it
    // carry (docs/design.md, "Coulomb limit").
    let ratio = T::select(sliding, limit / size, T::splat(1.0));
    let mut f = [T::splat(0.0); 3];
    for k in 0..3 {
        let capped = trial[k] * ratio;
        shear[k] = T::select(sliding, -R::reset(capped, dashpot[k]) * c.inv_k_t, shear[k]);
        f[k] = R::force(sliding, capped, spring[k], dashpot[k]);
    }
    if R::UNSPRUNG_SLIDES_FREE {
        // A contact sliding on its dashpot alone, with no spring yet (the evaluation before the
        // first step, where springs do not advance), gets no tangential force and keeps no
        // spring under this rule.
        let stretch = spring[0] * spring[0] + spring[1] * spring[1] + spring[2] * spring[2];
        let sprung = stretch.gt(T::splat(0.0));
        for k in 0..3 {
            f[k] = T::select(sprung, f[k], T::select(sliding, T::splat(0.0), f[k]));
            shear[k] = T::select(
                sprung,
                shear[k],
                T::select(sliding, T::splat(0.0), shear[k]),
            );
        }
    }
    f
}

#[cfg(test)]
mod tests {
    use super::super::compliance;
    use super::super::coulomb::{SpringLimit, TotalLessDashpotLimit, TotalLimit};
    use super::*;

    fn coefficients(elastic: f64, k_t: f64, gamma_t: f64) -> Coefficients {
        Coefficients {
            elastic,
            gamma_n: 0.0,
            k_t,
            inv_k_t: compliance(k_t),
            gamma_t,
            radius: 0.0,
        }
    }

    #[test]
    fn coulomb_cap_and_reset() {
        let c = coefficients(10.0, 100.0, 1.0);
        let n = [0.0, 0.0, 1.0];
        // μ F_n = 0.5 × 10.
        let mut shear = [0.5, 0.0, 0.0];
        let f = spring_force::<f64, TotalLimit>(&c, &mut shear, &n, &[0.0; 3], 5.0, 1e-3);
        let mut shear2 = [0.5, 0.0, 0.0];
        let g = spring_force::<f64, SpringLimit>(&c, &mut shear2, &n, &[0.0; 3], 5.0, 1e-3);
        for (f, shear) in [(f, shear), (g, shear2)] {
            // |F_t| = μ F_n = 5 along −ξ; spring reset to 0.05.
            assert!((f[0] + 5.0).abs() < 1e-12);
            assert!((shear[0] - 0.05).abs() < 1e-12);
        }
    }

    #[test]
    fn total_rule_caps_the_dashpot_too() {
        // A fresh contact (no spring) slipping fast: the dashpot alone exceeds μ F_n.
        let c = coefficients(1.0, 100.0, 10.0);
        let v_t = [1.0, 0.0, 0.0];
        let n = [0.0, 0.0, 1.0];
        let mut s1 = [0.0; 3];
        let total = spring_force::<f64, TotalLimit>(&c, &mut s1, &n, &v_t, 0.5, 1e-6);
        assert!((total[0] + 0.5).abs() < 1e-12, "{total:?}");
        // The reset spring alone carries the capped force.
        assert!((-c.k_t * s1[0] - total[0]).abs() < 1e-12);
        let mut s2 = [0.0; 3];
        let spring = spring_force::<f64, SpringLimit>(&c, &mut s2, &n, &v_t, 0.5, 1e-6);
        assert!(
            spring[0] < -9.0,
            "LIGGGHTS' rule leaves the dashpot uncapped: {spring:?}"
        );
        // LAMMPS' rule caps the same total, but the spring is reset to the cap less the
        // dashpot's force: −k_t ξ = −0.5 + 10, so that with the slip unchanged the next trial
        // force is the cap again.
        let mut s3 = [0.0; 3];
        let lammps = spring_force::<f64, TotalLessDashpotLimit>(&c, &mut s3, &n, &v_t, 0.5, 1e-6);
        assert!((lammps[0] + 0.5).abs() < 1e-12, "{lammps:?}");
        assert!((-c.k_t * s3[0] - 9.5).abs() < 1e-12, "{s3:?}");
    }

    #[test]
    fn lammps_rule_gives_no_force_to_a_contact_sliding_without_a_spring() {
        // The evaluation before the first step (dt = 0): a fresh contact whose dashpot alone
        // (10 N) exceeds the cap (0.5 N).
        let c = coefficients(1.0, 100.0, 10.0);
        let (n, v_t) = ([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]);
        let mut s = [0.0; 3];
        let f = spring_force::<f64, TotalLessDashpotLimit>(&c, &mut s, &n, &v_t, 0.5, 0.0);
        assert_eq!((f, s), ([0.0; 3], [0.0; 3]));
        // The seed's rule caps it.
        let f = spring_force::<f64, TotalLimit>(&c, &mut s, &n, &v_t, 0.5, 0.0);
        assert!((f[0] + 0.5).abs() < 1e-12, "{f:?}");
        // Once the spring has advanced, LAMMPS' rule caps it too.
        let mut s = [0.0; 3];
        let f = spring_force::<f64, TotalLessDashpotLimit>(&c, &mut s, &n, &v_t, 0.5, 1e-6);
        assert!((f[0] + 0.5).abs() < 1e-12, "{f:?}");
    }

    #[test]
    fn spring_stays_in_tangent_plane() {
        let c = coefficients(10.0, 1.0, 0.0);
        let mut shear = [0.0, 0.0, 0.3];
        let n = [0.0, 0.0, 1.0];
        spring_force::<f64, TotalLimit>(&c, &mut shear, &n, &[1.0, 0.0, 0.0], 10.0, 0.1);
        assert_eq!(shear, [0.1, 0.0, 0.0]);
    }

    #[test]
    fn a_held_spring_does_not_advance() {
        // dt = 0 (the evaluation before the first step): the spring stays as it was.
        let c = coefficients(10.0, 100.0, 1.0);
        let mut shear = [1e-4, 0.0, 0.0];
        spring_force::<f64, TotalLimit>(
            &c,
            &mut shear,
            &[0.0, 0.0, 1.0],
            &[3.0, 0.0, 0.0],
            5.0,
            0.0,
        );
        assert_eq!(shear, [1e-4, 0.0, 0.0]);
    }
}
