//! Issue 3, "What it must show", second item (docs/engines.md, oblique impact): a sphere hits a plane
//! at vx = 1, vz = −1 m/s with the linear law, k_t = 2/7 k_n and the same damping ratio
//! tangentially, μ = 0.1 (sliding throughout), 0.5 and 10 (sticking, the tangential spring
//! reverses the slip). Rebound velocity and spin from LIGGGHTS through demx's deck must equal the
//! native engine's within 1e-3 relative, with both codes on LIGGGHTS' contact rules (Coulomb
//! limit on the spring alone, contact point at r − δ/2). Δt = t_c/10000.

use crate::common;
use crate::liggghts_common;

fn case(mu: f64) -> String {
    format!(
        r#"
version = 1
name = "liggghts_oblique"
[simulation]
duration = 1.6e-3
dt_fraction = 1.0e-4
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
friction = {mu:e}
kn = 1.0e4
kt_ratio = 0.2857142857142857
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0051], velocity = [1.0, 0.0, -1.0] }}]
[[wall]]
name = "floor"
material = "steel"
shape = {{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}
[output]
vtk = false
hdf5 = false
[analysis]
kind = "impact"
particle = 1
wall = "floor"
"#
    )
}

#[test]
fn liggghts_oblique_rebound_and_spin_match_native() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    for mu in [0.1, 0.5, 10.0] {
        let toml = case(mu);
        let n = common::run_toml(&toml, 1).impact();
        let l = liggghts_common::run_liggghts(&toml, &[]).impact();
        println!(
            "mu = {mu}: vx' native {:.6} LIGGGHTS {:.6}; e_n native {:.6} LIGGGHTS {:.6}; spin native {:.6} LIGGGHTS {:.6} rad/s",
            n.restitution_tangential.unwrap(),
            l.restitution_tangential.unwrap(),
            n.restitution_normal,
            l.restitution_normal,
            n.spin_after.unwrap(),
            l.spin_after.unwrap()
        );
        for (what, a, b) in [
            (
                "tangential rebound",
                l.restitution_tangential.unwrap(),
                n.restitution_tangential.unwrap(),
            ),
            ("normal rebound", l.restitution_normal, n.restitution_normal),
            ("spin", l.spin_after.unwrap(), n.spin_after.unwrap()),
        ] {
            assert!(
                common::rel(a, b) < 1e-3,
                "mu = {mu}: {what}: LIGGGHTS {a} against native {b}"
            );
        }
    }
}
