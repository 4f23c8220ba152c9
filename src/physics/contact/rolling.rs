//! Rolling resistance: the slot a rolling model fills (none yet). It runs last, with the normal
//! force known (the order of [`super`]); its torque acts on i and, reversed, on j. A model is a
//! parameter struct implementing [`RollingModel`] in a file of its own, which declares the
//! history it keeps, put into a composition of [`super::laws`].

use super::law::{RollingModel, Touch};
use crate::physics::real::{PerLane, Real, LANES};

/// No rolling resistance: a contact's torque is c n × F_t alone (docs/design.md, "Torque").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct NoRolling;

impl<T: Real> RollingModel<T> for NoRolling {
    const HISTORY: usize = 0;
    #[inline(always)]
    fn torque(&self, _touch: &Touch<T>, _f_n: T) -> Option<[T; 3]> {
        None
    }
}

impl PerLane for NoRolling {
    type Lanes = NoRolling;
    #[inline(always)]
    fn splat(&self) -> NoRolling {
        NoRolling
    }
    #[inline(always)]
    fn gather(_each: [&Self; LANES]) -> NoRolling {
        NoRolling
    }
}
