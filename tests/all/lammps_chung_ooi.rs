//! Issue 20: Chung & Ooi (2011) tests 1–3 (docs/verification.md §1) in the real LAMMPS through
//! demx's deck, on tests/all/chung_ooi.rs's set-ups (Δt = t_c/2000, the "rigid" plane a wall
//! material with 10⁶ × the sphere's E): every metric within 1e-9 of native
//! (`lammps_impacts::compare`), and against the published values with the native tests'
//! tolerances. Test 1 runs frictionless: its impact is normal, so μ plays no part, and at
//! μ = 0.35 LAMMPS' contact point between particles would differ from the case's (its
//! docs/engines.md refusal). Tests 4–7 have friction and, at e < 1, a tangential dashpot: they
//! run under LAMMPS' contact rules (`lammps_impacts::lammps_rules`), which native renders exactly, so LAMMPS
//! equals native within 1e-9 there too; against the published closed forms tests 4, 5 and 7
//! hold with the native tests' tolerances, and test 6 shows what LAMMPS' Coulomb rule costs.
//!
//! `cargo test --release --test all lammps_chung_ooi:: -- --nocapture` prints the values.

use crate::chung_ooi::{
    e_star_plane, hertz, mass, pair_case, plane_case, AL_ALLOY, AL_OXIDE, GLASS, LIMESTONE,
    MG_ALLOY, STEEL,
};
use crate::common;
use crate::lammps_impacts::{compare, lammps_or_skip, lammps_rules, run_lammps_trajectory};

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

/// Test 4 (tests/all/chung_ooi.rs's set-up): the aluminium-oxide sphere at 3.9 m/s and θ = 5° …
/// 85°, μ = 0.092, e = 0.98. LAMMPS = native at every angle; in gross sliding (θ > 32.5°)
/// e_t = 1 − μ(1+e) cot θ, ω′ = −2.5 μ(1+e) V cos θ / R and tan θ′ = (tan θ − 3.5 μ(1+e))/e
/// within 2 %, as natively: at e = 0.98 the tangential dashpot is too weak for the rule to
/// show.
#[test]
fn lammps_chung_ooi_test4_oblique_impacts() {
    if !lammps_or_skip() {
        return;
    }
    let (r, speed, mu, e): (f64, f64, f64, f64) = (2.5e-3, 3.9, 0.092, 0.98);
    let k = mu * (1.0 + e);
    let mut failures = Vec::new();
    for deg in (1..=17).map(|k| 5.0 * k as f64) {
        let th = deg.to_radians();
        let vel = [speed * th.sin(), 0.0, -speed * th.cos()];
        let toml = lammps_rules(&plane_case(
            "lco4", &AL_OXIDE, r, vel, [0.0; 3], mu, e, true,
        ));
        let (_, lmp) = compare(&format!("test 4 θ {deg}°"), &toml, 1);
        if th.tan() <= 3.5 * k {
            continue;
        }
        for (what, m, rf) in [
            (
                "e_t",
                lmp.restitution_tangential.unwrap(),
                1.0 - k / th.tan(),
            ),
            (
                "ω′",
                lmp.spin_after.unwrap(),
                -2.5 * k * speed * th.cos() / r,
            ),
            (
                "θ′",
                lmp.rebound_angle_deg.unwrap(),
                ((th.tan() - 3.5 * k) / e).atan().to_degrees(),
            ),
        ] {
            println!("test 4 θ {deg}°: LAMMPS {what} {m:.6}, sliding limit {rf:.6}");
            if common::rel(m, rf) > 0.02 {
                failures.push(format!("θ = {deg}°: {what} = {m:.6} against {rf:.6}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Test 5 (tests/all/chung_ooi.rs's set-up): the steel sphere R = 10 µm at v_n = 5 m/s and
/// v_t = 0.1 … 21 m/s, μ = 0.3, e = 1 (no dashpot: every Coulomb rule is the same one). LAMMPS
/// = native; in gross sliding (Ψ = v_t/(μ v_n) > 7) Ψ′ = Ψ − 7 and Rω′/(μ v_n) = −5 within
/// 2 %, with Ψ′ = tan θ′/μ from the rebound angle of the contact point.
#[test]
fn lammps_chung_ooi_test5_tangential_speed_sweep() {
    if !lammps_or_skip() {
        return;
    }
    let (r, v_n, mu, e) = (10e-6, 5.0, 0.3, 1.0);
    let mut failures = Vec::new();
    for v_t in [0.1, 1.0, 3.0, 6.0, 9.0, 12.0, 15.0, 18.0, 21.0] {
        let toml = lammps_rules(&plane_case(
            "lco5",
            &STEEL,
            r,
            [v_t, 0.0, -v_n],
            [0.0; 3],
            mu,
            e,
            true,
        ));
        let (_, lmp) = compare(&format!("test 5 v_t {v_t}"), &toml, 1);
        let psi = v_t / (mu * v_n);
        if psi <= 3.5 * (1.0 + e) {
            continue;
        }
        let psi_after = lmp.rebound_angle_deg.unwrap().to_radians().tan() / mu;
        let spin = r * lmp.spin_after.unwrap() / (mu * v_n);
        for (what, m, rf) in [
            ("Ψ′", psi_after, psi - 3.5 * (1.0 + e)),
            ("Rω′/μv_n", spin, -2.5 * (1.0 + e)),
        ] {
            println!("test 5 Ψ {psi:.3}: LAMMPS {what} {m:.5}, sliding limit {rf:.5}");
            if common::rel(m, rf) > 0.02 {
                failures.push(format!("Ψ = {psi:.4}: {what} = {m:.6} against {rf:.6}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// Test 6 (tests/all/chung_ooi.rs's set-up): the Al-alloy sphere R = 0.1 m at v_n = 0.2 m/s
/// spinning at ω₀, μ = 0.4, e = 0.5, attraction off. LAMMPS = native under LAMMPS' rule at every
/// spin. Against the closed form of gross sliding, β = x − 1 (β = −v′_cp·t₀/(Rω₀), x = 3.5 μ
/// (v_n + v′_n)/(Rω₀)), LAMMPS' rule falls short: resetting the spring to carry the cap less
/// the dashpot's force leaves it short of the cap while the dashpot is large, early in the
/// contact, and friction impulse is lost. Every sliding point misses by more than the native
/// test's 2 %, and the friction impulse, 1 + β against the closed form's x, is 8–18 % short
/// (measured: 9.0 %, 11.8 % and 16.5 % at ω₀ = 21, 10 and 5 rad/s; docs/engines.md,
/// "LAMMPS").
#[test]
fn lammps_chung_ooi_test6_spinning_sphere_on_plane() {
    if !lammps_or_skip() {
        return;
    }
    let (r, v_n, mu, e) = (0.1, 0.2, 0.4, 0.5);
    let mut sliding_points = 0;
    for w0 in [0.7, 2.0, 5.0, 10.0, 21.0] {
        let toml = lammps_rules(&plane_case(
            "lco6",
            &AL_ALLOY,
            r,
            [0.0, 0.0, -v_n],
            [0.0, w0, 0.0],
            mu,
            e,
            false,
        ));
        let (_, lmp) = compare(&format!("test 6 ω₀ {w0}"), &toml, 1);
        let v_after = lmp.restitution_normal * v_n;
        let slip = r * w0;
        let beta = -lmp.rebound_angle_deg.unwrap().to_radians().tan() * v_after / slip;
        let x = 3.5 * mu * (v_n + v_after) / slip;
        if x >= 1.0 {
            continue;
        }
        sliding_points += 1;
        let beta_ref = x - 1.0;
        // The contact point's slip is reduced by friction impulse: 1 + β against x.
        let short = 1.0 - (1.0 + beta) / x;
        println!(
            "test 6 ω₀ {w0}: x {x:.4}, LAMMPS β {beta:.5}, sliding limit {beta_ref:.5}, \
             friction impulse {:.1} % short",
            100.0 * short
        );
        assert!(
            common::rel(beta, beta_ref) > 0.02 && (0.08..=0.18).contains(&short),
            "ω₀ {w0}: β = {beta} against {beta_ref}, {:.1} % short: LAMMPS' Coulomb rule changed?",
            100.0 * short
        );
    }
    assert!(sliding_points >= 3, "too few sliding points");
}

/// Test 7 (tests/all/chung_ooi.rs's set-up): two Al-alloy spheres R = 0.1 m at ±0.2 m/s rolling
/// together (spins ±ω ẑ), μ = 0.4, e = 0.5: no slip, so no tangential force whatever the
/// Coulomb rule. LAMMPS = native; in LAMMPS' trajectory ω′ = ω and v′_t = 0 within 1e-6
/// relative and e_n within 1e-3 of e, as natively.
#[test]
fn lammps_chung_ooi_test7_spheres_rolling_together() {
    if !lammps_or_skip() {
        return;
    }
    let (r, v, mu, e) = (0.1, 0.2, 0.4, 0.5);
    for w in [0.5, 5.0, 20.0] {
        let toml = lammps_rules(&pair_case(
            "lco7",
            &AL_ALLOY,
            r,
            v,
            [0.0, 0.0, w],
            [0.0, 0.0, -w],
            mu,
            e,
        ));
        let (_, lmp) = compare(&format!("test 7 ω {w}"), &toml, 1);
        let (_, traj) = run_lammps_trajectory(&toml, 1);
        for (id, spin) in [(1, w), (-1, -w)] {
            let p = traj.probe(if id > 0 { 1 } else { 2 }).expect("probe");
            let last = p.samples.last().expect("samples");
            let dw = common::rel(last.spin[2], spin).max(last.spin[0].hypot(last.spin[1]) / w);
            let vt = last.velocity[1].hypot(last.velocity[2]) / v;
            println!("test 7 ω {w}: LAMMPS |ω′−ω|/ω {dw:.2e}, |v′_t|/v {vt:.2e}");
            assert!(
                dw <= 1e-6 && vt <= 1e-6,
                "ω {w}: spin or tangential velocity changed"
            );
        }
        assert!(
            (lmp.restitution_normal - e).abs() <= 1e-3,
            "ω {w}: e_n {}",
            lmp.restitution_normal
        );
    }
}
