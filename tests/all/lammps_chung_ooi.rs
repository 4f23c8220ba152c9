//! Issue 20: Chung & Ooi (2011) tests 1–3 (docs/verification.md §1) in the real LAMMPS through
//! demx's deck, on tests/all/chung_ooi.rs's set-ups (Δt = t_c/2000, the "rigid" plane a wall
//! material with 10⁶ × the sphere's E): every metric within 1e-9 of native
//! (`lammps_impacts::compare`), and against the published values with the native tests'
//! tolerances. Test 1 runs frictionless: its impact is normal, so μ plays no part, and at
//! μ = 0.35 LAMMPS' contact point between particles would differ from the case's (its
//! docs/engines.md refusal). Tests 4–7 are oblique or rolling with friction at e < 1: LAMMPS'
//! Coulomb rule folds the tangential dashpot into the reset spring, which native's rules do
//! not, so LAMMPS refuses them (`lammps_impacts::lammps_refuses_what_its_rules_would_change`).
//!
//! `cargo test --release --test all lammps_chung_ooi:: -- --nocapture` prints the values.

use crate::chung_ooi::{
    e_star_plane, hertz, mass, pair_case, plane_case, AL_ALLOY, AL_OXIDE, GLASS, LIMESTONE,
    MG_ALLOY,
};
use crate::common;
use crate::lammps_impacts::{compare, lammps_or_skip};

/// Peak overlap, force and contact time within 1 % of the published table (the native tests'
/// tolerance).
fn against_table(label: &str, m: &demx::metrics::impact::ImpactMetrics, table: (f64, f64, f64)) {
    println!(
        "{label}: δ_max {:.5e} (table {:.4e}), F_max {:.5e} (table {:.4e}), t_c {:.5e} (table {:.4e})",
        m.max_overlap, table.0, m.max_force, table.1, m.contact_time, table.2
    );
    assert!(
        common::rel(m.max_overlap, table.0) <= 0.01,
        "{label}: δ_max"
    );
    assert!(common::rel(m.max_force, table.1) <= 0.01, "{label}: F_max");
    assert!(common::rel(m.contact_time, table.2) <= 0.01, "{label}: t_c");
}

/// Test 1: two identical spheres R = 10 mm at ±10 m/s, e = 1 (glass 274.1 µm, 10.70 kN,
/// 40.34 µs; limestone 368.3 µm, 7.108 kN, 54.20 µs).
#[test]
fn lammps_chung_ooi_test1_sphere_sphere_normal_elastic() {
    if !lammps_or_skip() {
        return;
    }
    for (name, m, table) in [
        ("glass", GLASS, (274.1e-6, 10.70e3, 40.34e-6)),
        ("limestone", LIMESTONE, (368.3e-6, 7.108e3, 54.20e-6)),
    ] {
        let toml = pair_case("lco1", &m, 0.010, 10.0, [0.0; 3], [0.0; 3], 0.0, 1.0);
        let (_, lmp) = compare(&format!("test 1 {name}"), &toml, 1);
        against_table(&format!("test 1 {name} LAMMPS"), &lmp, table);
    }
}

/// Test 2: a sphere R = 0.1 m on the rigid plane at 0.2 m/s, e = 1 (Al 49.72 µm, 11.37 kN,
/// 731.7 µs; Mg 52.12 µm, 7.233 kN, 767.1 µs).
#[test]
fn lammps_chung_ooi_test2_sphere_plane_normal_elastic() {
    if !lammps_or_skip() {
        return;
    }
    for (name, m, table) in [
        ("Al alloy", AL_ALLOY, (49.72e-6, 11.37e3, 731.7e-6)),
        ("Mg alloy", MG_ALLOY, (52.12e-6, 7.233e3, 767.1e-6)),
    ] {
        // The set-up's closed form reproduces the table (checks the inputs).
        let (d, ..) = hertz(mass(&m, 0.1), 0.1, e_star_plane(&m), 0.2);
        assert!(common::rel(d, table.0) < 1e-3);
        let toml = plane_case("lco2", &m, 0.1, [0.0, 0.0, -0.2], [0.0; 3], 0.0, 1.0, true);
        let (_, lmp) = compare(&format!("test 2 {name}"), &toml, 1);
        against_table(&format!("test 2 {name} LAMMPS"), &lmp, table);
    }
}

/// Test 3: an aluminium-oxide sphere R = 2.5 mm on the rigid plane at 3.9 m/s, μ = 0, attraction
/// allowed: e_out = e_in within 1e-3 for e_in = 0.2 … 1.0 (e = 1 as a dashpot of 0, the rest
/// through Tsuji's damping with α(e′) = √5|β(e)|).
#[test]
fn lammps_chung_ooi_test3_restitution() {
    if !lammps_or_skip() {
        return;
    }
    for e_in in [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0] {
        let toml = plane_case(
            "lco3",
            &AL_OXIDE,
            2.5e-3,
            [0.0, 0.0, -3.9],
            [0.0; 3],
            0.0,
            e_in,
            true,
        );
        let (_, lmp) = compare(&format!("test 3 e_in {e_in}"), &toml, 1);
        assert!(
            (lmp.restitution_normal - e_in).abs() <= 1e-3,
            "e_in {e_in}: LAMMPS e_out {}",
            lmp.restitution_normal
        );
    }
}
