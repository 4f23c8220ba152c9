//! Contact laws, composed from small stateless parts run in a fixed order (as LAMMPS
//! `pair_style granular`): overlap → elastic normal force and damping → Coulomb limit →
//! tangential spring force.
//!
//! Conventions. For a contact between particle i and a body j (particle or wall), `n` is the unit
//! vector from i's centre towards the contact, δ > 0 the overlap, and `v_rel` the velocity of i's
//! surface relative to j's at the contact point (seed eq. 3):
//! v_ij = v_i − v_j + (c_i ω_i + c_j ω_j) × n, with lever arms c = r (the seed; the default) or
//! c = r − δ/2 (the contact point in the middle of the overlap, as LIGGGHTS
//! `surface_model_default.h`; [`LeverArm`]). A wall has c_j = 0 and contributes its surface
//! velocity instead. The torque on i is c_i n × F_t.
//!
//! - Normal (seed eq. 1): F_n = k_n δ + η_n v_n with v_n = v_ij·n (> 0 approaching), pushing i
//!   along −n. When attraction is not allowed the force is clipped at zero (LIGGGHTS `limitForce`).
//! - Tangential (seed eq. 2): the spring ξ accumulates v_t Δt and is kept in the current tangent
//!   plane; F_t = −k_t ξ − η_t v_t.
//! - Coulomb (seed eqs. 4–6): when |F_t| > μ|F_n| the contact slides: the force is scaled to
//!   μ|F_n| and the spring reset to match ([`CoulombLimit`]: the whole force, as the seed and
//!   LAMMPS, or the spring alone, as LIGGGHTS 3.8). The direction is the trial force's, which
//!   equals the seed's t = v_s/|v_s| whenever the slip direction is steady.

use super::conversions::SQRT_FIVE_OVER_SIX;
use super::real::Real;

/// Where the contact point lies, for the slip velocity and the torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LeverArm {
    /// At distance r from each centre (the seed's eq. 3 and torque; rigid-body impact theory).
    #[default]
    Radius,
    /// In the middle of the overlap, r − δ/2 (LIGGGHTS 3.8, YADE facets).
    OverlapMidpoint,
}

/// The coefficients a normal law gives at one overlap (per lane, for [`Lanes`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients<T = f64> {
    /// Elastic normal force, N (k_n δ for the linear law).
    pub elastic: T,
    /// Normal dashpot, N·s/m.
    pub gamma_n: T,
    /// Tangential stiffness, N/m.
    pub k_t: T,
    /// 1/k_t, m/N, or 0 where k_t = 0 ([`compliance`]): resets the spring while sliding.
    pub inv_k_t: T,
    /// Tangential dashpot, N·s/m.
    pub gamma_t: T,
}

/// Parameters of one material pair under the linear law (all absolute, SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearParams<T = f64> {
    /// Normal stiffness, N/m.
    pub k_n: T,
    /// Tangential stiffness, N/m.
    pub k_t: T,
    /// Normal dashpot, N·s/m.
    pub eta_n: T,
    /// Tangential dashpot, N·s/m.
    pub eta_t: T,
}

/// Parameters of one material pair under the Hertz law (LIGGGHTS `model hertz`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzParams<T = f64> {
    /// Effective Young's modulus E*, Pa.
    pub e_star: T,
    /// Effective shear modulus G*, Pa.
    pub g_star: T,
    /// β = ln e / √(ln² e + π²) (≤ 0).
    pub beta: T,
}

/// 1/k_t where k_t > 0, else 0 (a law without a tangential spring has nothing to reset).
#[inline(always)]
pub fn compliance<T: Real>(k_t: T) -> T {
    let zero = T::splat(0.0);
    T::select(k_t.gt(zero), T::splat(1.0) / k_t, zero)
}

/// Linear normal part (seed eq. 1): elastic force k_n δ and a constant dashpot. `inv_k_t` is
/// [`compliance`]`(p.k_t)`, a constant of the pair that the caller computes once.
#[inline(always)]
pub fn linear_coefficients<T: Real>(
    p: &LinearParams<T>,
    inv_k_t: T,
    overlap: T,
) -> Coefficients<T> {
    Coefficients {
        elastic: p.k_n * overlap,
        gamma_n: p.eta_n,
        k_t: p.k_t,
        inv_k_t,
        gamma_t: p.eta_t,
    }
}

/// Hertz–Mindlin part with LIGGGHTS' definitions (LIGGGHTS-PUBLIC `src/normal_model_hertz.h`):
/// S_n = 2E*√(R*δ), S_t = 8G*√(R*δ), F_el = 4/3 E*√(R*δ) δ, k_t = S_t,
/// γ_n = −2√(5/6) β √(S_n m*), γ_t = −2√(5/6) β √(S_t m*).
#[inline(always)]
pub fn hertz_coefficients<T: Real>(
    p: &HertzParams<T>,
    overlap: T,
    r_eff: T,
    m_eff: T,
) -> Coefficients<T> {
    let root = (r_eff * overlap).sqrt();
    let s_n = T::splat(2.0) * p.e_star * root;
    let s_t = T::splat(8.0) * p.g_star * root;
    let damping = T::splat(-2.0 * SQRT_FIVE_OVER_SIX) * p.beta;
    Coefficients {
        elastic: T::splat(4.0 / 3.0) * p.e_star * root * overlap,
        gamma_n: damping * (s_n * m_eff).sqrt(),
        k_t: s_t,
        inv_k_t: compliance(s_t),
        gamma_t: damping * (s_t * m_eff).sqrt(),
    }
}

/// Normal force magnitude F_n = elastic + γ_n v_n (positive = repulsive), clipped at zero when
/// attraction is not allowed.
#[inline(always)]
pub fn normal_force<T: Real>(c: &Coefficients<T>, v_n: T, attraction: bool) -> T {
    let f = c.elastic + c.gamma_n * v_n;
    if attraction {
        f
    } else {
        let zero = T::splat(0.0);
        T::select(f.gt(zero), f, zero)
    }
}

/// How the Coulomb limit caps the tangential force.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CoulombLimit {
    /// The whole tangential force, spring and dashpot, is capped at μ|F_n| (the seed's eqs. 4–6;
    /// as LAMMPS `gran/hooke/history`, but with the spring reset to carry the capped force). The
    /// default.
    #[default]
    Total,
    /// Only the spring force k_t|ξ| is compared with μ|F_n|; the dashpot is added, uncapped, while
    /// the contact sticks (LIGGGHTS 3.8 `tangential_model_history.h`, YADE ViscElPhys).
    Spring,
}

/// Advances the tangential spring and returns the tangential force on i.
///
/// `shear` is the spring (m), `n` the contact normal, `v_t` the tangential slip velocity,
/// `f_n` the normal force magnitude, `mu` the friction coefficient. While sliding the spring is
/// reset so that the force it gives (with the dashpot, for [`CoulombLimit::Total`]) is the capped
/// force (seed eq. 5).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn tangential_force<T: Real>(
    c: &Coefficients<T>,
    shear: &mut [T; 3],
    n: &[T; 3],
    v_t: &[T; 3],
    f_n: T,
    mu: T,
    dt: T,
    limit_rule: CoulombLimit,
) -> [T; 3] {
    for k in 0..3 {
        shear[k] = shear[k] + v_t[k] * dt;
    }
    // Keep the spring in the current tangent plane (LIGGGHTS projects without rescaling).
    let along = shear[0] * n[0] + shear[1] * n[1] + shear[2] * n[2];
    for k in 0..3 {
        shear[k] = shear[k] - along * n[k];
    }
    let limit = mu * f_n.abs();
    // Written without data-dependent branches: in a dense packing sticking and sliding contacts
    // alternate at random, and a mispredicted branch here cost more than the division; it is
    // also what lets four contacts go through it side by side.
    let spring = [-c.k_t * shear[0], -c.k_t * shear[1], -c.k_t * shear[2]];
    let trial = match limit_rule {
        CoulombLimit::Total => [
            spring[0] - c.gamma_t * v_t[0],
            spring[1] - c.gamma_t * v_t[1],
            spring[2] - c.gamma_t * v_t[2],
        ],
        CoulombLimit::Spring => spring,
    };
    let size = (trial[0] * trial[0] + trial[1] * trial[1] + trial[2] * trial[2]).sqrt();
    let sliding = size.gt(limit);
    // Sliding (seed eqs. 4–6): scale to μ|F_n|; the spring alone then carries the limited force
    // (docs/design.md: "the spring is reset to match the limited force"). Folding the dashpot into the
    // reset spring as well (LAMMPS, Luding 2008) leaves a spring pulling along the slip whenever
    // γ_t|v_t| > μ|F_n| — the first steps of every Hertz contact — and the next step then sticks
    // below the limit, losing 16 % of the friction impulse in Chung & Ooi's test 6.
    let ratio = T::select(sliding, limit / size, T::splat(1.0));
    let mut f = [T::splat(0.0); 3];
    for k in 0..3 {
        let capped = trial[k] * ratio;
        shear[k] = T::select(sliding, -capped * c.inv_k_t, shear[k]);
        // Sticking under LIGGGHTS' rule: the dashpot is added to the spring, uncapped.
        f[k] = match limit_rule {
            CoulombLimit::Spring => T::select(sliding, capped, spring[k] - c.gamma_t * v_t[k]),
            CoulombLimit::Total => capped,
        };
    }
    f
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping_only_when_asked() {
        let c = Coefficients {
            elastic: 1.0,
            gamma_n: 2.0,
            k_t: 0.0,
            inv_k_t: compliance(0.0),
            gamma_t: 0.0,
        };
        assert_eq!(normal_force(&c, -1.0, true), -1.0);
        assert_eq!(normal_force(&c, -1.0, false), 0.0);
        assert_eq!(normal_force(&c, 1.0, false), 3.0);
    }

    #[test]
    fn coulomb_cap_and_reset() {
        let c = Coefficients {
            elastic: 10.0,
            gamma_n: 0.0,
            k_t: 100.0,
            inv_k_t: compliance(100.0),
            gamma_t: 1.0,
        };
        for rule in [CoulombLimit::Total, CoulombLimit::Spring] {
            let mut shear = [0.5, 0.0, 0.0];
            let n = [0.0, 0.0, 1.0];
            let f = tangential_force(&c, &mut shear, &n, &[0.0; 3], 10.0, 0.5, 1e-3, rule);
            // |F_t| = μ F_n = 5 along −ξ; spring reset to 0.05.
            assert!((f[0] + 5.0).abs() < 1e-12);
            assert!((shear[0] - 0.05).abs() < 1e-12);
        }
    }

    #[test]
    fn total_rule_caps_the_dashpot_too() {
        // A fresh contact (no spring) slipping fast: the dashpot alone exceeds μ F_n.
        let c = Coefficients {
            elastic: 1.0,
            gamma_n: 0.0,
            k_t: 100.0,
            inv_k_t: compliance(100.0),
            gamma_t: 10.0,
        };
        let v_t = [1.0, 0.0, 0.0];
        let n = [0.0, 0.0, 1.0];
        let mut s1 = [0.0; 3];
        let total = tangential_force(&c, &mut s1, &n, &v_t, 1.0, 0.5, 1e-6, CoulombLimit::Total);
        assert!((total[0] + 0.5).abs() < 1e-12, "{total:?}");
        // The reset spring alone carries the capped force.
        assert!((-c.k_t * s1[0] - total[0]).abs() < 1e-12);
        let mut s2 = [0.0; 3];
        let spring = tangential_force(&c, &mut s2, &n, &v_t, 1.0, 0.5, 1e-6, CoulombLimit::Spring);
        assert!(
            spring[0] < -9.0,
            "LIGGGHTS' rule leaves the dashpot uncapped: {spring:?}"
        );
    }

    #[test]
    fn spring_stays_in_tangent_plane() {
        let c = Coefficients {
            elastic: 10.0,
            gamma_n: 0.0,
            k_t: 1.0,
            inv_k_t: compliance(1.0),
            gamma_t: 0.0,
        };
        let mut shear = [0.0, 0.0, 0.3];
        let n = [0.0, 0.0, 1.0];
        tangential_force(
            &c,
            &mut shear,
            &n,
            &[1.0, 0.0, 0.0],
            10.0,
            1.0,
            0.1,
            CoulombLimit::Total,
        );
        assert_eq!(shear, [0.1, 0.0, 0.0]);
    }

    #[test]
    fn hertz_elastic_part() {
        let p = HertzParams {
            e_star: 1e9,
            g_star: 4e8,
            beta: 0.0,
        };
        let c = hertz_coefficients(&p, 1e-6, 1e-2, 1.0);
        let expect = 4.0 / 3.0 * 1e9 * (1e-8f64).sqrt() * 1e-6;
        assert!((c.elastic - expect).abs() < 1e-12 * expect);
        assert_eq!(c.gamma_n, 0.0);
    }
}
