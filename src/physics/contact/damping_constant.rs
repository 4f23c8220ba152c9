//! Constant dashpots, the linear law's (seed eqs. 1–2; docs/design.md, "Linear model reference
//! results"): γ_n = η_n and γ_t = η_t whatever the overlap, the case giving them or deriving
//! them from a restitution, η_n = 2ζ√(m* k_n) (src/case/resolve.rs).

use super::law::DampingModel;
use super::{checked, BadParameter};
use crate::physics::real::{per_lane, Real};

/// The dashpots of one material pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConstantDamping<T = f64> {
    /// Normal dashpot η_n, N·s/m.
    pub eta_n: T,
    /// Tangential dashpot η_t, N·s/m.
    pub eta_t: T,
}

per_lane!(ConstantDamping { eta_n, eta_t });

impl ConstantDamping {
    /// The dashpots `eta_n`, `eta_t` (≥ 0).
    pub fn new(eta_n: f64, eta_t: f64) -> Result<ConstantDamping, BadParameter> {
        Ok(ConstantDamping {
            eta_n: checked("damping_n", eta_n, 0.0, false)?,
            eta_t: checked("damping_t", eta_t, 0.0, false)?,
        })
    }
}

impl<T: Real> DampingModel<T> for ConstantDamping<T> {
    const SIZED: bool = false;
    #[inline(always)]
    fn dashpots(&self, _s_n: T, _k_t: T, _m_eff: T) -> (T, T) {
        (self.eta_n, self.eta_t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_dashpots_do_not_depend_on_the_contact() {
        let d = ConstantDamping::new(0.3, 0.1).unwrap();
        assert_eq!(d.dashpots(1.0, 2.0, 3.0), (0.3, 0.1));
        assert_eq!(d.dashpots(5.0, 0.0, 0.0), (0.3, 0.1));
        assert!(ConstantDamping::new(-1.0, 0.0).is_err());
    }
}
