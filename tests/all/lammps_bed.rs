//! Issue 20, "2 MPI ranks = 1 rank", on a bed rather than one impact: a settled packing of 400
//! spheres in a box whose gate is gone when the run starts, so that the bed slumps, under the
//! contact rules LAMMPS fixes (docs/engines.md, "LAMMPS": `coulomb_limit =
//! "total_less_dashpot"` with a tangential dashpot, `lever_arm = "midpoint_torque"`,
//! `wall_lever_arm = "radius"`). Native and LAMMPS on one and on two MPI ranks follow it
//! particle by particle: hundreds of contacts sticking, sliding and turning, and the five walls,
//! with only the order of sums differing (≈1e-16 relative) over 1,000 steps.

use crate::common;
use crate::lammps_impacts::{lammps_or_skip, run_lammps_trajectory};

/// The slumping bed: glass spheres r = 2 mm settled in x < 42 mm against a gate, the box 0.1 m
/// long; linear law k_n = 1e4 N/m, e = 0.5, μ = 0.5, the tangential dashpot at the normal
/// one's damping ratio (the default); Δt = t_c/50, 1,000 steps (4 ms), frames every 0.5 ms.
const BED: &str = r#"
version = 1
name = "lammps_bed"
[simulation]
duration = 4.0e-3
dt = 4.0e-6
gravity = [0.0, 0.0, -9.81]
[contact]
law = "linear"
coulomb_limit = "total_less_dashpot"
lever_arm = "midpoint_torque"
wall_lever_arm = "radius"
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "box"
density = 2500.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[interaction]]
materials = ["glass", "box"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "insert"
material = "glass"
count = 400
seed = 3
radius = { distribution = "constant", value = 0.002 }
region = { shape = "box", min = [0.0021, 0.0021, 0.0021], max = [0.0399, 0.0379, 0.08] }
settle = { kinetic_energy_per_particle = 1.0e-9, max_time = 0.5 }
[[wall]]
name = "floor"
material = "box"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
[[wall]]
name = "x0"
material = "box"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [1.0, 0.0, 0.0] }
[[wall]]
name = "x1"
material = "box"
shape = { type = "plane", point = [0.1, 0.0, 0.0], normal = [-1.0, 0.0, 0.0] }
[[wall]]
name = "y0"
material = "box"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0] }
[[wall]]
name = "y1"
material = "box"
shape = { type = "plane", point = [0.0, 0.04, 0.0], normal = [0.0, -1.0, 0.0] }
[[wall]]
name = "gate"
material = "box"
shape = { type = "plane", point = [0.042, 0.0, 0.0], normal = [-1.0, 0.0, 0.0] }
remove_at = 0.0
[output]
vtk = false
hdf5 = false
series_interval = 5.0e-4
snapshot_interval = 5.0e-4
"#;

#[test]
fn lammps_follows_a_slumping_bed_particle_by_particle_on_one_and_two_ranks() {
    if !lammps_or_skip() {
        return;
    }
    let native = common::run_toml(BED, 1);
    let fastest = common::fastest_at_end(&native.traj);
    assert!(fastest > 0.05, "the bed does not move: {fastest} m/s");
    for ranks in [1, 2] {
        let (_, lmp) = run_lammps_trajectory(BED, ranks);
        common::assert_follows(&native.traj, &lmp, &format!("LAMMPS on {ranks} rank(s)"), 8);
    }
}
