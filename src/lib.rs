//! demx — a discrete element method (DEM) solver for spheres, and a harness that runs the same
//! case in LIGGGHTS and YADE and compares the results.
//!
//! The pipeline: a [`case`] (TOML, checked and resolved) → an [`engine`] → the common
//! [`trajectory`] → [`metrics`] → [`verify`] (comparisons and reports). The particle model is the seed paper's (Yuan 1999): linear
//! spring–dashpot contacts with a tangential spring capped by Coulomb friction, rotation, and
//! walls treated as particles of infinite mass; Hertz–Mindlin with LIGGGHTS' definitions.
#![warn(missing_docs)]

pub mod bench;
pub mod calibrate;
pub mod case;
pub mod cli;
pub mod engine;
pub mod error;
pub mod fluid;
pub mod geometry;
pub mod io;
pub mod metrics;
pub mod particles;
pub mod physics;
pub mod plot;
pub mod progress;
pub mod run_folder;
pub mod trajectory;
pub mod verify;

pub use error::{Error, Result};
