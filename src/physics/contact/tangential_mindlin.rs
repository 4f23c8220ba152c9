//! The Hertz law's tangential model with LIGGGHTS' `tangential history` under `model hertz`
//! (docs/design.md, "Hertz–Mindlin"; docs/engines.md, "Hertz law"): the total
//! spring with history of [`super::tangential_history`] at Mindlin's no-slip stiffness
//! S_t = 8G* a, a = √(R*δ) the normal model's contact radius. No loading history: where that
//! matters (micro-slip, docs/verification.md §1, Chung & Ooi tests 4–6) a Mindlin–Deresiewicz
//! model is the one to add, as a file of its own.

use super::law::{NormalPart, TangentialModel};
use super::{checked, compliance, BadParameter};
use crate::physics::real::{per_lane, Real};

/// The effective shear modulus of one material pair.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MindlinSpring<T = f64> {
    /// Effective shear modulus G*, Pa.
    pub g_star: T,
}

per_lane!(MindlinSpring { g_star });

impl MindlinSpring {
    /// The spring of effective shear modulus `g_star` (≥ 0).
    pub fn new(g_star: f64) -> Result<MindlinSpring, BadParameter> {
        Ok(MindlinSpring {
            g_star: checked("G*", g_star, 0.0, false)?,
        })
    }
}

/// Mindlin's no-slip stiffness S_t = 8G*a of the contact radius a and its compliance: every
/// Hertz tangential model's (the total spring's, the rescaled ones' and Mindlin–Deresiewicz's
/// before the stick zone shrinks).
#[inline(always)]
pub fn mindlin_stiffness<T: Real>(g_star: T, normal: &NormalPart<T>) -> (T, T) {
    let s_t = T::splat(8.0) * g_star * normal.radius;
    (s_t, compliance(s_t))
}

impl<T: Real> TangentialModel<T> for MindlinSpring<T> {
    /// The spring ξ.
    const HISTORY: usize = 3;
    const NEEDS_RADIUS: bool = true;

    #[inline(always)]
    fn stiffness(&self, normal: &NormalPart<T>) -> (T, T) {
        mindlin_stiffness(self.g_star, normal)
    }

    /// None: S_t vanishes with the overlap, and the spring's energy with it.
    #[inline(always)]
    fn released(&self, _history: &[T]) -> Option<T> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stiffness_grows_with_the_contact_radius() {
        let s = MindlinSpring::new(1e8).unwrap();
        let at = |a: f64| {
            s.stiffness(&NormalPart {
                elastic: 0.0,
                stiffness: 0.0,
                radius: a,
            })
        };
        assert_eq!(at(0.5), (4e8, 1.0 / 4e8));
        // No contact radius, no spring to reset.
        assert_eq!(at(0.0), (0.0, 0.0));
        assert_eq!(s.released(&[1.0; 3]), None);
    }
}
