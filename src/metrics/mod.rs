//! Metrics computed by demx's own code from the common trajectory of any engine.

pub mod impact;
