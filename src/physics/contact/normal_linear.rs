//! The linear normal model (seed eq. 1; docs/design.md, "Normal force"): F_el = k_n δ, of
//! constant stiffness k_n. With constant dashpots ([`super::damping_constant`]) the contact is
//! a damped harmonic oscillator, whose restitution and contact time are the closed forms of
//! docs/design.md, "Linear model reference results".

use super::law::{NormalModel, NormalPart};
use super::{checked, BadParameter};
use crate::physics::real::{per_lane, Real};

/// The normal stiffness of one material pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearNormal<T = f64> {
    /// Normal stiffness k_n, N/m.
    pub k_n: T,
}

per_lane!(LinearNormal { k_n });

impl LinearNormal {
    /// The model of stiffness `k_n` (> 0).
    pub fn new(k_n: f64) -> Result<LinearNormal, BadParameter> {
        Ok(LinearNormal {
            k_n: checked("kn", k_n, 0.0, true)?,
        })
    }
}

impl<T: Real> NormalModel<T> for LinearNormal<T> {
    const SIZED: bool = false;
    const HAS_RADIUS: bool = false;
    /// ½ k_n δ² = ½ F_el δ.
    const ENERGY_SHARE: f64 = 0.5;

    #[inline(always)]
    fn elastic(&self, overlap: T, _r_eff: T) -> NormalPart<T> {
        NormalPart {
            elastic: self.k_n * overlap,
            stiffness: self.k_n,
            radius: T::splat(0.0),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_force_is_the_stiffness_times_the_overlap() {
        let m = LinearNormal::new(2000.0).unwrap();
        let p = NormalModel::<f64>::elastic(&m, 1e-4, 0.0);
        assert_eq!(p.elastic, 0.2);
        assert_eq!(p.stiffness, 2000.0);
    }

    #[test]
    fn a_stiffness_of_zero_is_refused() {
        assert!(LinearNormal::new(0.0).is_err());
        assert!(LinearNormal::new(f64::NAN).is_err());
    }
}
