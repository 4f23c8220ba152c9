//! Calibration: from physical targets to contact parameters, for the native solver, LIGGGHTS
//! and YADE (DESIGN.md, "Its users … calibrate contact stiffness, damping and friction and carry
//! the calibrated set into the code they use in production").
//!
//! - [`translate`]: direct translation, `demx calibrate --from-targets FILE`.

pub mod translate;
