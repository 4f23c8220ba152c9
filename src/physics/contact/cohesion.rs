//! Cohesion: the slot a cohesive model fills (none yet). It runs after the normal force is
//! clipped and before the Coulomb limit reads it (the order of [`super`]); a model is a
//! parameter struct implementing [`CohesionModel`] in a file of its own, put into a composition
//! of [`super::laws`].

use super::law::{CohesionModel, Touch};
use super::Coefficients;
use crate::physics::real::{PerLane, Real, LANES};

/// No cohesion: the normal force is the elastic force and the dashpot's.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoCohesion;

impl<T: Real> CohesionModel<T> for NoCohesion {
    const HISTORY: usize = 0;
    #[inline(always)]
    fn pull(&self, _touch: &Touch<T>, _c: &Coefficients<T>) -> Option<T> {
        None
    }
}

impl PerLane for NoCohesion {
    type Lanes = NoCohesion;
    #[inline(always)]
    fn splat(&self) -> NoCohesion {
        NoCohesion
    }
    #[inline(always)]
    fn gather(_each: [&Self; LANES]) -> NoCohesion {
        NoCohesion
    }
}
