//! The integration and verification tests, one test crate (one link of the library instead of one
//! per file). Each module is one file of this folder; `cargo test --release --test all NAME::`
//! runs one of them. The cross-code modules run the real `liggghts` and `yade`: where one is missing
//! they fail when `DEMX_REQUIRE_ENGINES=1` (CI) and are skipped with the reason printed otherwise.

mod common;
mod liggghts_common;
mod meshes;
mod yade_common;

// The quick suite end to end, the longest test by far: libtest starts tests in the order of
// their names, and this one's sorts first so that it runs beside all the others instead of
// alone at the end.
mod acceptance;
mod architecture;
mod bad_input;
mod bench;
mod calibrate_choice;
mod calibrate_fit;
mod calibrate_translate;
mod checkpoint;
mod chung_ooi;
mod chung_ooi_micro_slip;
mod concurrency;
mod determinism;
mod energy;
mod engine_run_folders;
mod external_faults;
mod fuzz_readers;
mod gas_k_epsilon;
mod gas_packed_bed;
mod gas_settling;
mod gas_spouted_bed;
mod guards;
mod hopper;
mod injection_strings;
mod lammps_bed;
mod lammps_chung_ooi;
mod lammps_hopper;
mod lammps_impacts;
mod lammps_mill;
mod lammps_mindlin;
mod lammps_regions;
mod liggghts_chung_ooi;
mod liggghts_drum_hopper;
mod liggghts_gen_check;
mod liggghts_injection;
mod liggghts_mesh;
mod liggghts_mpi;
mod liggghts_oblique;
mod liggghts_restitution;
mod liggghts_shapes;
mod liggghts_wall_loads;
mod mesh_precision;
mod mesh_scale;
mod mill;
mod readme_commands;
mod restitution_linear;
mod shapes;
mod verify_report;
mod wall_kinds;
mod yade_drum;
mod yade_gen_check;
mod yade_gravity;
mod yade_hertz;
mod yade_hopper;
mod yade_injection;
mod yade_oblique;
mod yade_restitution;
