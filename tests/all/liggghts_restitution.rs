//! Issue 3, "What it must show", first item; docs/verification.md §2 (linear spring–dashpot): normal
//! impacts with the linear law, sphere–plane and sphere–sphere (unequal radii and densities),
//! target e ∈ {0.1, 0.5, 0.9}, with the attractive tail allowed and clipped (`limitForce`).
//! LIGGGHTS, run through demx's deck, must give the native engine's e within 1e-3 and the
//! analytic value within 1e-3 (relative). Δt from `common::impact_dt_fraction`: t_c/20000 at
//! e = 0.1, where the dashpot's jump at the end of contact still costs more than 1e-3 at
//! t_c/5000, and t_c/5000 from e = 0.5 up (tests/all/restitution_linear.rs). Both codes use the LIGGGHTS contact rules
//! (`coulomb_limit = "spring"`, `lever_arm = "overlap_midpoint"`), irrelevant in a normal impact
//! but required for the deck.

use crate::common;
use crate::liggghts_common;

use demx::physics::conversions::{clipped_linear_restitution, damping_ratio_from_restitution};

const KN: f64 = 1.0e4;

fn header(name: &str, duration: f64, attraction: bool, e: f64) -> String {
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
attraction = {attraction}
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

fn plane_case(e: f64, attraction: bool) -> String {
    header("liggghts_plane", 1.6e-3, attraction, e)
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

fn pair_case(e: f64, attraction: bool) -> String {
    header("liggghts_pair", 1.2e-3, attraction, e)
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

/// The analytic e: the target when attraction is allowed, the clipped closed form otherwise.
fn analytic(e: f64, attraction: bool) -> f64 {
    if attraction {
        e
    } else {
        clipped_linear_restitution(damping_ratio_from_restitution(e)).0
    }
}

fn compare(label: &str, toml: &str, e: f64, attraction: bool) -> (f64, f64, f64) {
    let native = common::run_toml(toml, 1).impact().restitution_normal;
    let lig = liggghts_common::run_liggghts(toml, &[])
        .impact()
        .restitution_normal;
    let a = analytic(e, attraction);
    println!(
        "{label}: native {native:.6}, LIGGGHTS {lig:.6}, analytic {a:.6} (Δ native {:.1e}, Δ analytic {:.1e})",
        common::rel(lig, native),
        common::rel(lig, a)
    );
    assert!(
        common::rel(lig, native) < 1e-3,
        "{label}: LIGGGHTS {lig} against native {native}"
    );
    assert!(
        common::rel(lig, a) < 1e-3,
        "{label}: LIGGGHTS {lig} against analytic {a}"
    );
    (native, lig, a)
}

#[test]
fn liggghts_sphere_plane_matches_native_and_analytic() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    for attraction in [true, false] {
        for e in [0.1, 0.5, 0.9] {
            compare(
                &format!("plane e={e} attraction={attraction}"),
                &plane_case(e, attraction),
                e,
                attraction,
            );
        }
    }
}

#[test]
fn liggghts_sphere_sphere_matches_native_and_analytic() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    for attraction in [true, false] {
        for e in [0.1, 0.5, 0.9] {
            compare(
                &format!("pair e={e} attraction={attraction}"),
                &pair_case(e, attraction),
                e,
                attraction,
            );
        }
    }
}
