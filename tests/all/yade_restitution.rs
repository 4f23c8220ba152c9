//! Issue 4, "What it must show", first item: normal impacts with the clipped linear law (YADE
//! always clips the normal force), sphere–plane and sphere–sphere (unequal radii and densities,
//! so the series combination of two different YADE materials is exercised), target
//! e ∈ {0.1, 0.5, 0.9}. YADE, run through demx's script, must give the native engine's e within
//! 1e-3, and the analytic clipped value within 1e-3. Δt from `common::impact_dt_fraction`
//! (t_c/20000 at e = 0.1, t_c/5000 from e = 0.5 up: tests/all/restitution_linear.rs); both
//! codes on LIGGGHTS' rules (`coulomb_limit = "spring"`, `lever_arm = "overlap_midpoint"`),
//! which are the rules YADE's ViscEl law and facets follow.

use crate::common;
use crate::yade_common;

use demx::physics::conversions::{clipped_linear_restitution, damping_ratio_from_restitution};

const KN: f64 = 1.0e4;

fn header(name: &str, duration: f64, e: f64) -> String {
    let dt_fraction = common::impact_dt_fraction(e);
    format!(
        r#"
version = 1
name = "{name}"
[simulation]
duration = {duration:e}
dt_fraction = {dt_fraction:e}
[contact]
law = "linear"
attraction = false
coulomb_limit = "spring"
lever_arm = "overlap_midpoint"
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = {KN:e}
restitution = {e}
[output]
vtk = false
hdf5 = false
"#
    )
}

pub fn plane_case(e: f64) -> String {
    header("yade_plane", 1.6e-3, e)
        + r#"
[[particles]]
kind = "list"
material = "glass"
spheres = [{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0051], velocity = [0.0, 0.0, -1.0] }]
[[wall]]
name = "floor"
material = "steel"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
[analysis]
kind = "impact"
particle = 1
wall = "floor"
"#
}

fn pair_case(e: f64) -> String {
    header("yade_pair", 1.2e-3, e)
        + r#"
[[particles]]
kind = "list"
material = "glass"
spheres = [{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0], velocity = [0.5, 0.0, 0.0] }]
[[particles]]
kind = "list"
material = "steel"
spheres = [{ id = 2, radius = 0.003, position = [0.0081, 0.0, 0.0], velocity = [-0.5, 0.0, 0.0] }]
[analysis]
kind = "impact"
particle = 1
other = 2
"#
}

fn compare(label: &str, toml: &str, e: f64) {
    let native = common::run_toml(toml, 1).impact().restitution_normal;
    let y = yade_common::run_yade(toml, &[]).impact().restitution_normal;
    let a = clipped_linear_restitution(damping_ratio_from_restitution(e)).0;
    println!(
        "{label}: native {native:.6}, YADE {y:.6}, analytic clipped {a:.6} (Δ native {:.1e}, Δ analytic {:.1e})",
        common::rel(y, native),
        common::rel(y, a)
    );
    assert!(
        common::rel(y, native) < 1e-3,
        "{label}: YADE {y} against native {native}"
    );
    assert!(
        common::rel(y, a) < 1e-3,
        "{label}: YADE {y} against analytic {a}"
    );
}

#[test]
fn yade_sphere_plane_matches_native() {
    if !yade_common::yade_or_skip() {
        return;
    }
    for e in [0.1, 0.5, 0.9] {
        compare(&format!("plane e={e}"), &plane_case(e), e);
    }
}

#[test]
fn yade_sphere_sphere_matches_native() {
    if !yade_common::yade_or_skip() {
        return;
    }
    for e in [0.1, 0.5, 0.9] {
        compare(&format!("pair e={e}"), &pair_case(e), e);
    }
}

#[test]
fn attraction_is_refused_as_not_comparable() {
    let dir = tempfile::tempdir().unwrap();
    let toml = plane_case(0.5).replace("attraction = false", "attraction = true");
    let case = common::load_in(dir.path(), &toml).unwrap();
    let e = demx::engine::yade::script::generate(&case)
        .unwrap_err()
        .to_string();
    assert!(e.contains("attraction") && e.contains("clips"), "{e}");
}
