//! The Hertz law's dashpots with LIGGGHTS' definitions (docs/design.md, "Hertz–Mindlin";
//! docs/engines.md, "Hertz law"): γ_n = −2√(5/6) β √(S_n m*) and
//! γ_t = −2√(5/6) β √(S_t m*), S_n and S_t the normal and tangential stiffnesses at this
//! overlap, β = ln e/√(ln²e + π²) from the pair's restitution e (src/physics/conversions.rs,
//! `hertz_beta`).

use super::law::DampingModel;
use super::BadParameter;
use crate::physics::conversions::SQRT_FIVE_OVER_SIX;
use crate::physics::real::{per_lane, Real};

/// The damping of one material pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HertzDamping<T = f64> {
    /// β = ln e / √(ln² e + π²) (≤ 0; 0 for e = 1).
    pub beta: T,
}

per_lane!(HertzDamping { beta });

impl HertzDamping {
    /// The damping of `beta` (finite, ≤ 0).
    pub fn new(beta: f64) -> Result<HertzDamping, BadParameter> {
        if beta.is_finite() && beta <= 0.0 {
            Ok(HertzDamping { beta })
        } else {
            Err(BadParameter {
                name: "β",
                problem: format!("must be finite and ≤ 0, got {beta}"),
            })
        }
    }
}

impl<T: Real> DampingModel<T> for HertzDamping<T> {
    const SIZED: bool = true;
    #[inline(always)]
    fn dashpots(&self, s_n: T, k_t: T, m_eff: T) -> (T, T) {
        let damping = T::splat(-2.0 * SQRT_FIVE_OVER_SIX) * self.beta;
        (
            damping * (s_n * m_eff).sqrt(),
            damping * (k_t * m_eff).sqrt(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_elastic_pair_has_no_dashpot_and_a_lossy_one_a_positive_one() {
        let elastic = HertzDamping::new(0.0).unwrap();
        assert_eq!(elastic.dashpots(4.0, 9.0, 1.0), (0.0, 0.0));
        let lossy = HertzDamping::new(crate::physics::conversions::hertz_beta(0.5)).unwrap();
        let (g_n, g_t) = lossy.dashpots(4.0, 9.0, 1.0);
        assert!(g_n > 0.0 && g_t > g_n);
        assert!(HertzDamping::new(0.1).is_err());
    }
}
