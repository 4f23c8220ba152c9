//! Issue 4, "What it must show", third item: Hertz normal impacts in YADE (`FrictMat` +
//! `Ip2_FrictMat_FrictMat_MindlinPhys` + `Law2_ScGeom_MindlinPhys_Mindlin`, through demx's script)
//! give native's restitution within 1e-3 and contact time within 1 % once the wall radius is
//! matched, for target e ∈ {0.3, 0.5, 0.9}:
//!
//! - sphere–plane (a facet in YADE, whose Hertz contact radius is 2r/3 instead of native's r): a
//!   glass sphere (E = 1e8 Pa, ν = 0.3) on a plate of another material (E = 2e8 Pa, ν = 0.25), so
//!   the wall material's E and ν that restore native's stiffness are solved, not a fixed factor;
//! - sphere–sphere of two materials, radii and densities (R* and m* of unequal partners).
//!
//! YADE clips the normal force at zero, so native runs the clipped law too (`attraction = false`),
//! with LIGGGHTS' rules (`coulomb_limit = "spring"`, `lever_arm = "overlap_midpoint"`), which are
//! YADE's. Δt = t_c/2000 (docs/verification.md §2: a 1e-3 comparison needs Δt ≤ t_c/1000).
//! A wall more than 4.45× stiffer than the particle (E/(1−ν²)) cannot be matched on a facet: such
//! a case (Chung & Ooi's "rigid" plane) is refused with the reason.
//!
//! `cargo test --release --test all yade_hertz:: -- --nocapture` prints the numbers.

use crate::common;
use crate::yade_common;

use demx::physics::conversions as cv;

/// Hertz contact time at the impact speed, for Δt and the run's length.
fn contact_time(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    cv::hertz_collision_time(m_eff, r_eff, e_star, v)
}

/// The case's head: glass and plate materials (the plate's modulus given), clipped Hertz law.
fn header(name: &str, dt: f64, duration: f64, plate_e: f64) -> String {
    format!(
        r#"
version = 1
name = "{name}"
[simulation]
duration = {duration:e}
dt = {dt:e}
[contact]
law = "hertz"
attraction = false
coulomb_limit = "spring"
lever_arm = "overlap_midpoint"
[[material]]
name = "glass"
density = 2500.0
youngs_modulus = 1.0e8
poisson_ratio = 0.3
[[material]]
name = "plate"
density = 7800.0
youngs_modulus = {plate_e:e}
poisson_ratio = 0.25
[output]
vtk = false
hdf5 = false
"#
    )
}

/// The plate's modulus, Pa (2× the glass's, with another ν: the wall material is solved).
const PLATE_E: f64 = 2.0e8;

/// The glass sphere r = 5 mm at 1 m/s onto the plate; it starts v t_c/20 above it and the run
/// lasts the approach and 2.5 t_c.
fn plane_case(e: f64, plate_e: f64) -> String {
    let (r, v) = (0.005, 1.0);
    let m = cv::sphere_mass(2500.0, r);
    let tc = contact_time(m, r, cv::effective_modulus(1e8, 0.3, plate_e, 0.25), v);
    let gap = v * tc / 20.0;
    header("yade_hertz_plane", tc / 2000.0, gap / v + 2.5 * tc, plate_e)
        + &format!(
            r#"
[[interaction]]
materials = ["glass", "plate"]
friction = 0.5
restitution = {e}
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = {r:e}, position = [0.0, 0.0, {z:e}], velocity = [0.0, 0.0, {vz:e}] }}]
[[wall]]
name = "floor"
material = "plate"
shape = {{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}
[analysis]
kind = "impact"
particle = 1
wall = "floor"
"#,
            z = r + gap,
            vz = -v
        )
}

/// A glass sphere r = 5 mm and a plate-material sphere r = 3 mm approaching at ±0.5 m/s.
fn pair_case(e: f64) -> String {
    let (r1, r2, v) = (0.005, 0.003, 0.5);
    let (m1, m2) = (cv::sphere_mass(2500.0, r1), cv::sphere_mass(7800.0, r2));
    let tc = contact_time(
        cv::reduced_mass(m1, Some(m2)),
        r1 * r2 / (r1 + r2),
        cv::effective_modulus(1e8, 0.3, PLATE_E, 0.25),
        2.0 * v,
    );
    let gap = 2.0 * v * tc / 20.0;
    header(
        "yade_hertz_pair",
        tc / 2000.0,
        gap / (2.0 * v) + 2.5 * tc,
        PLATE_E,
    ) + &format!(
        r#"
[[interaction]]
materials = ["glass", "plate"]
friction = 0.5
restitution = {e}
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = {r1:e}, position = [0.0, 0.0, 0.0], velocity = [{v:e}, 0.0, 0.0] }}]
[[particles]]
kind = "list"
material = "plate"
spheres = [{{ id = 2, radius = {r2:e}, position = [{x2:e}, 0.0, 0.0], velocity = [{mv:e}, 0.0, 0.0] }}]
[analysis]
kind = "impact"
particle = 1
other = 2
"#,
        x2 = r1 + r2 + gap,
        mv = -v
    )
}

fn compare(label: &str, toml: &str) {
    let n = common::run_toml(toml, 1).impact();
    let y = yade_common::run_yade(toml, &[]).impact();
    let (de, dt) = (
        (y.restitution_normal - n.restitution_normal).abs(),
        common::rel(y.contact_time, n.contact_time),
    );
    println!(
        "{label}: e native {:.6}, YADE {:.6} (|Δ| {de:.1e}); contact time native {:.6e} s, YADE {:.6e} s (Δ {:.1e} relative)",
        n.restitution_normal, y.restitution_normal, n.contact_time, y.contact_time, dt
    );
    assert!(
        de < 1e-3,
        "{label}: e YADE {} against native {}",
        y.restitution_normal,
        n.restitution_normal
    );
    assert!(
        dt < 0.01,
        "{label}: contact time YADE {} against native {}",
        y.contact_time,
        n.contact_time
    );
}

#[test]
fn yade_hertz_sphere_plane_matches_native() {
    if !yade_common::yade_or_skip() {
        return;
    }
    for e in [0.3, 0.5, 0.9] {
        compare(&format!("plane e={e}"), &plane_case(e, PLATE_E));
    }
}

#[test]
fn yade_hertz_sphere_sphere_matches_native() {
    if !yade_common::yade_or_skip() {
        return;
    }
    for e in [0.3, 0.5, 0.9] {
        compare(&format!("pair e={e}"), &pair_case(e));
    }
}

#[test]
fn a_wall_too_stiff_for_a_facet_is_refused() {
    // A plate of E = 5e8 Pa is 4.85× the sphere's E/(1−ν²), beyond 4.45×: no YADE wall material
    // gives native's stiffness with YADE's facet radius 2r/3.
    let dir = tempfile::tempdir().unwrap();
    let case = common::load_in(dir.path(), &plane_case(0.5, 5.0e8)).unwrap();
    let e = demx::engine::yade::script::generate(&case)
        .unwrap_err()
        .to_string();
    assert!(e.contains("4.45") && e.contains("facet"), "{e}");
}

#[test]
fn hertz_script_carries_the_derived_damping() {
    // docs/engines.md: e = 0.5 → betan = betas = √(5/6)|β| = 0.196681, in the data and the header.
    let dir = tempfile::tempdir().unwrap();
    let case = common::load_in(dir.path(), &plane_case(0.5, PLATE_E)).unwrap();
    let s = demx::engine::yade::script::generate(&case).unwrap();
    let data: serde_json::Value = serde_json::from_slice(&s.files[1].1).unwrap();
    let beta = data["damping"][0][2].as_f64().unwrap();
    assert!((beta - 0.196_681).abs() < 1e-6, "{beta}");
    let script = String::from_utf8(s.files[0].1.clone()).unwrap();
    assert!(script.contains("betan = betas = −√(5/6) β = 1.9668"));
}
