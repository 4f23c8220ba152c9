//! The gas phase (the seed's section 2; docs/design.md "The gas phase"; issue 7): an Eulerian,
//! volume-averaged incompressible gas on a uniform Cartesian grid, coupled both ways to the
//! particles. Native engine only: neither LIGGGHTS nor YADE (as Debian ships them) has one.
//!
//! - [`bed`]: packed and fluidised beds: Ergun, Wen–Yu, the analysis of a velocity ramp;
//! - [`grid`]: the staggered grid and its trilinear stencils;
//! - [`solver`]: the gas's momentum and continuity equations, a projection method;
//! - [`pcg`]: the pressure equation's preconditioned conjugate gradients;
//! - [`voidage`]: ε per cell from the particles (by volume, or by counting centres as the seed);
//! - [`drag`]: the named drag closures;
//! - [`coupling`]: the trait the particle loop calls, its dry no-op, and the gas phase;
//! - [`turbulence`]: the k–ε model of the gas's turbulence (an option; laminar by default);
//! - [`spout`]: a spouted bed's spout, fountain and annulus;
//! - [`picture`]: a true-to-scale picture of a bed at one instant;
//! - [`record`]: the gas's time series and VTK fields in a run folder.

pub mod bed;
pub mod coupling;
pub mod drag;
pub mod grid;
pub mod pcg;
pub mod picture;
pub mod record;
pub mod solver;
pub mod spout;
pub mod turbulence;
pub mod voidage;

pub use coupling::{Coupling, Dry, GasPhase};
