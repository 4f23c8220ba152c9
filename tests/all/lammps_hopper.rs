//! Issue 20, the hopper in LAMMPS: hopper_quick's cylindrical bin with exact surfaces
//! (`surfaces = "exact"`), which LAMMPS writes as two region walls — the side wall a `cylinder`
//! from the floor to the top, the floor a `cone` ring 1e-15 m high whose lower rim is the
//! orifice's edge (src/engine/lammps/deck.rs, `exact_regions`) — under the contact rules LAMMPS
//! fixes (docs/engines.md, "LAMMPS"). A settled packing starts to discharge when the gate is gone:
//! native and LAMMPS, on one and on two MPI ranks, follow it particle by particle over the first
//! 0.02 s (measured: within 8e-11 m/s), the spheres over the orifice sliding off its rim into it.

use demx::geometry::walls::WallGeometry;
use demx::geometry::Vec3;

use crate::common;
use crate::lammps_impacts::{lammps_or_skip, run_lammps_trajectory};

/// verification/cases/hopper_quick_lammps.toml with 400 spheres and the first 0.02 s of the
/// discharge (1,718 steps at t_c/40), frames every 2.5 ms.
fn case() -> String {
    let toml = include_str!("../../verification/cases/hopper_quick_lammps.toml");
    for part in ["count = 1200", "duration = 0.3", "snapshot_interval = 0.01"] {
        assert!(toml.contains(part), "{part}");
    }
    toml.replace("count = 1200", "count = 400")
        .replace("duration = 0.3", "duration = 0.02")
        .replace("snapshot_interval = 0.01", "snapshot_interval = 0.0025")
}

#[test]
fn lammps_follows_a_discharging_bin_particle_by_particle_on_one_and_two_ranks() {
    if !lammps_or_skip() {
        return;
    }
    let toml = case();
    let native = common::run_toml(&toml, 1);
    let fastest = common::fastest_at_end(&native.traj);
    assert!(fastest > 0.05, "the packing does not flow: {fastest} m/s");
    // What the run tests: spheres on the side wall (part 0), on the floor (part 1) and on the
    // orifice's rim (part 1 touched at ρ = 14 mm).
    let bin = &native.case.walls[0];
    assert!(matches!(bin.geometry, WallGeometry::Exact { .. }));
    let (mut wall, mut floor, mut rim) = (0, 0, 0);
    let mut found = Vec::new();
    for f in &native.traj.frames {
        for (p, r) in f.position.iter().zip(&f.radius) {
            bin.contacts_brute(f.time, &Vec3::from(*p), *r, &mut found);
            for c in &found {
                let rho = (c.point.x * c.point.x + c.point.y * c.point.y).sqrt();
                match c.key {
                    0 => wall += 1,
                    _ if (rho - 0.014).abs() < 1e-12 => rim += 1,
                    _ => floor += 1,
                }
            }
        }
    }
    println!("contacts over the frames: side wall {wall}, floor {floor}, rim {rim}");
    assert!(wall > 0 && floor > 0 && rim > 0, "{wall} {floor} {rim}");
    for ranks in [1, 2] {
        let (_, lmp) = run_lammps_trajectory(&toml, ranks);
        common::assert_follows(&native.traj, &lmp, &format!("LAMMPS on {ranks} rank(s)"), 8);
    }
}
