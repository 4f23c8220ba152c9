//! The engines that run a case: demx's own solver, and (in later steps) writers and runners for
//! LIGGGHTS and YADE. Each turns a case into its own input, runs it, and reads the output back
//! into the common trajectory.

pub mod external;
pub mod lammps;
pub mod liggghts;
pub mod native;
pub mod outputs;
pub mod process;
pub mod yade;
