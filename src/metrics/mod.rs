//! Metrics computed by demx's own code from the common trajectory of any engine.

pub mod fit;
pub mod hopper;
pub mod impact;
pub mod mill;
pub mod plots;
