//! Files: the common snapshot type, atomic writes, HDF5 snapshots and checkpoints, VTK for
//! ParaView, CSV time series and packing files.

pub mod atomic;
pub mod checkpoint;
pub mod frame;
pub mod limited;
pub mod packing;
pub mod series;
pub mod snapshot;
pub mod vtk;
