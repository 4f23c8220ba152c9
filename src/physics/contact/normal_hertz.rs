//! The Hertz normal model with LIGGGHTS' `hertz` definitions (docs/design.md, "Hertz–Mindlin";
//! docs/engines.md, "Hertz law"): with the contact radius a = √(R*δ),
//! F_el = 4/3 E* a δ and the stiffness S_n = dF_el/dδ = 2E* a. E* mixes the two materials'
//! E and ν (src/physics/conversions.rs, `effective_modulus`).

use super::law::{NormalModel, NormalPart};
use super::{checked, BadParameter};
use crate::physics::real::{per_lane, Real};

/// The effective Young's modulus of one material pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HertzNormal<T = f64> {
    /// Effective Young's modulus E*, Pa.
    pub e_star: T,
}

per_lane!(HertzNormal { e_star });

impl HertzNormal {
    /// The model of effective modulus `e_star` (> 0).
    pub fn new(e_star: f64) -> Result<HertzNormal, BadParameter> {
        Ok(HertzNormal {
            e_star: checked("E*", e_star, 0.0, true)?,
        })
    }
}

impl<T: Real> NormalModel<T> for HertzNormal<T> {
    const SIZED: bool = true;
    const HAS_RADIUS: bool = true;
    /// ∫F dδ = 2/5 F δ for F ∝ δ^3/2.
    const ENERGY_SHARE: f64 = 0.4;

    #[inline(always)]
    fn elastic(&self, overlap: T, r_eff: T) -> NormalPart<T> {
        let root = (r_eff * overlap).sqrt();
        NormalPart {
            elastic: T::splat(4.0 / 3.0) * self.e_star * root * overlap,
            stiffness: T::splat(2.0) * self.e_star * root,
            radius: root,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hertz_elastic_part() {
        let m = HertzNormal::new(1e9).unwrap();
        let p = NormalModel::<f64>::elastic(&m, 1e-6, 1e-2);
        let expect = 4.0 / 3.0 * 1e9 * (1e-8f64).sqrt() * 1e-6;
        assert!((p.elastic - expect).abs() < 1e-12 * expect);
        // S_n is the derivative of F_el: a central difference agrees.
        let h = 1e-12;
        let up = NormalModel::<f64>::elastic(&m, 1e-6 + h, 1e-2).elastic;
        let down = NormalModel::<f64>::elastic(&m, 1e-6 - h, 1e-2).elastic;
        let slope = (up - down) / (2.0 * h);
        assert!(
            (slope - p.stiffness).abs() < 1e-6 * p.stiffness,
            "{slope} {}",
            p.stiffness
        );
    }

    #[test]
    fn a_zero_modulus_is_refused() {
        assert!(HertzNormal::new(0.0).is_err());
    }
}
