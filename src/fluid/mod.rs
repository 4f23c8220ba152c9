//! The gas phase (the seed's section 2; DESIGN.md "The gas phase"; issue 7): an Eulerian,
//! volume-averaged incompressible gas on a uniform Cartesian grid, coupled both ways to the
//! particles. Native engine only: neither LIGGGHTS nor YADE (as Debian ships them) has one.
//!
//! - [`grid`]: the staggered grid and its trilinear stencils;
//! - [`solver`]: the gas's momentum and continuity equations, a projection method;
//! - [`pcg`]: the pressure equation's preconditioned conjugate gradients;
//! - [`voidage`]: ε per cell from the particles (by volume, or by counting centres as the seed);
//! - [`drag`]: the named drag closures;
//! - [`coupling`]: the trait the particle loop calls, its dry no-op, and the gas phase;
//! - [`record`]: the gas's time series and VTK fields in a run folder.

pub mod coupling;
pub mod drag;
pub mod grid;
pub mod pcg;
pub mod record;
pub mod solver;
pub mod voidage;

pub use coupling::{Coupling, Dry, GasPhase};
