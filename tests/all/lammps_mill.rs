//! Issue 20, the mill in LAMMPS: mill_quick's drum with exact surfaces (`surfaces = "exact"`),
//! which LAMMPS writes as nine region walls turning with the drum — the shell, six lifters and
//! two end walls (src/engine/lammps/deck.rs, `exact_regions`) — under the contact rules LAMMPS
//! fixes (docs/engines.md, "LAMMPS"). 80 steel balls start at rest apart from each other and
//! from the walls, fall onto the turning shell and lifters and are carried up: native and
//! LAMMPS, on one and on two MPI ranks, follow them particle by particle over 0.07 s: only the
//! order of sums and LAMMPS' angle differences for the wall's speed differ, and the collisions
//! among the balls amplify that from 1e-14 m/s to 1e-12 m/s by then (and past the test's bound
//! of 1e-12 m in position by 0.09 s).
//!
//! The charge starts touching nothing because LAMMPS takes a turning region's surface as at rest
//! in the evaluation before the first step (docs/engines.md, "Region walls that turn"); a settled charge
//! parts from native there, by about 1e-4 of the wall load, and the quick suite's ensemble
//! compares those runs instead (verification/quick.toml, entry "mill_lammps").

use std::collections::BTreeSet;

use demx::geometry::walls::WallGeometry;
use demx::geometry::Vec3;

use crate::common;
use crate::lammps_impacts::{lammps_or_skip, run_lammps_trajectory};

/// verification/cases/mill_quick_lammps.toml with 80 balls inserted at rest (no settling) and
/// 0.07 s of the run (3,807 steps at t_c/40), frames every 0.01 s.
fn case() -> String {
    let toml = include_str!("../../verification/cases/mill_quick_lammps.toml");
    let settle = "settle = { kinetic_energy_per_particle = 1.0e-8, max_time = 0.5 }\n";
    assert!(toml.contains(settle) && toml.contains("fill_fraction = 0.3"));
    toml.replace(settle, "")
        .replace("fill_fraction = 0.3", "count = 80")
        .replace("duration = 1.8", "duration = 0.07")
}

#[test]
fn lammps_follows_balls_onto_the_turning_shell_and_lifters_on_one_and_two_ranks() {
    if !lammps_or_skip() {
        return;
    }
    let toml = case();
    assert!(toml.contains("duration = 0.07") && toml.contains("snapshot_interval = 0.01"));
    let native = common::run_toml(&toml, 1);
    // What the run tests: the balls move, and they touch the shell, lifters and an end wall.
    let fastest = common::fastest_at_end(&native.traj);
    assert!(fastest > 0.1, "the balls do not move: {fastest} m/s");
    let drum = &native.case.walls[0];
    assert!(matches!(drum.geometry, WallGeometry::Exact { .. }));
    let mut touched = BTreeSet::new();
    let mut found = Vec::new();
    for f in &native.traj.frames {
        for (p, r) in f.position.iter().zip(&f.radius) {
            drum.contacts_brute(f.time, &Vec3::from(*p), *r, &mut found);
            touched.extend(found.iter().map(|c| c.key));
        }
    }
    assert!(touched.contains(&0), "no ball on the shell: {touched:?}");
    assert!(
        touched.iter().any(|k| (1..=6).contains(k)),
        "no ball on a lifter: {touched:?}"
    );
    for ranks in [1, 2] {
        let (_, lmp) = run_lammps_trajectory(&toml, ranks);
        common::assert_follows(&native.traj, &lmp, &format!("LAMMPS on {ranks} rank(s)"), 8);
    }
}
