//! The linear law's tangential model (seed eq. 2; docs/design.md, "Tangential force"): the
//! total spring with history of [`super::tangential_history`] at a constant stiffness k_t
//! (by default 2/7 k_n, src/case/resolve.rs).

use super::law::{NormalPart, TangentialModel};
use super::{checked, compliance, BadParameter};
use crate::physics::real::{per_lane, Real};

/// The tangential stiffness of one material pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearSpring<T = f64> {
    /// Tangential stiffness k_t, N/m.
    pub k_t: T,
    /// [`compliance`]`(k_t)`, computed once per pair rather than once per contact.
    pub inv_k_t: T,
}

per_lane!(LinearSpring { k_t, inv_k_t });

impl LinearSpring {
    /// The spring of stiffness `k_t` (≥ 0; 0 has no spring).
    pub fn new(k_t: f64) -> Result<LinearSpring, BadParameter> {
        let k_t = checked("kt", k_t, 0.0, false)?;
        Ok(LinearSpring {
            k_t,
            inv_k_t: compliance(k_t),
        })
    }
}

impl<T: Real> TangentialModel<T> for LinearSpring<T> {
    /// The spring ξ.
    const HISTORY: usize = 3;
    const NEEDS_RADIUS: bool = false;

    #[inline(always)]
    fn stiffness(&self, _normal: &NormalPart<T>) -> (T, T) {
        (self.k_t, self.inv_k_t)
    }

    /// ½ k_t |ξ|²: the stiffness stays when the overlap ends.
    #[inline(always)]
    fn released(&self, history: &[T]) -> Option<T> {
        Some(
            T::splat(0.5)
                * self.k_t
                * (history[0] * history[0] + history[1] * history[1] + history[2] * history[2]),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stiffness_is_constant_and_its_energy_is_released() {
        let s = LinearSpring::new(4.0).unwrap();
        let normal = NormalPart {
            elastic: 1.0,
            stiffness: 9.0,
            radius: 0.0,
        };
        assert_eq!(s.stiffness(&normal), (4.0, 0.25));
        assert_eq!(s.released(&[1.0, 0.0, 1.0]), Some(4.0));
        assert_eq!(LinearSpring::new(0.0).unwrap().inv_k_t, 0.0);
    }
}
