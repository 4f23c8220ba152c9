//! Issue 4, "What it must show", second item (docs/engines.md, oblique impact): a sphere hits a single
//! facet (a one-triangle mesh, so no shared edge) at vx = 1, vz = −1 m/s with the linear law,
//! k_t = 2/7 k_n and the same damping ratio tangentially, μ = 0.1 (sliding throughout), 0.5 and
//! 10 (sticking). Rebound velocity and spin from YADE through demx's script must equal the native
//! engine's within 1e-3 relative, both on LIGGGHTS' contact rules (Coulomb limit on the spring
//! alone, contact point at r − δ/2, which is where a YADE facet puts it). Δt = t_c/2000.

use crate::common;
use crate::yade_common;

use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;

fn facet() -> Vec<u8> {
    let a = 0.2;
    let tris = vec![[
        Vec3::new(-a, -a, 0.0),
        Vec3::new(a, -a, 0.0),
        Vec3::new(0.0, a, 0.0),
    ]];
    let mut out = Vec::new();
    write_stl_ascii(&mut out, "tri", &tris).unwrap();
    out
}

fn case(mu: f64) -> String {
    format!(
        r#"
version = 1
name = "yade_oblique"
[simulation]
duration = 1.6e-3
dt_fraction = 5.0e-4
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
name = "facet"
material = "steel"
shape = {{ type = "mesh", file = "facet.stl" }}
[output]
vtk = false
hdf5 = false
[analysis]
kind = "impact"
particle = 1
wall = "facet"
"#
    )
}

#[test]
fn yade_oblique_rebound_and_spin_on_a_facet_match_native() {
    if !yade_common::yade_or_skip() {
        return;
    }
    for mu in [0.1, 0.5, 10.0] {
        let toml = case(mu);
        let files = [("facet.stl", facet())];
        let n = common::run_toml_with(&toml, 1, &files).impact();
        let y = yade_common::run_yade(&toml, &files).impact();
        println!(
            "mu = {mu}: vx'/vx native {:.6} YADE {:.6}; e_n native {:.6} YADE {:.6}; spin native {:.6} YADE {:.6} rad/s",
            n.restitution_tangential.unwrap(),
            y.restitution_tangential.unwrap(),
            n.restitution_normal,
            y.restitution_normal,
            n.spin_after.unwrap(),
            y.spin_after.unwrap()
        );
        for (what, a, b) in [
            (
                "tangential rebound",
                y.restitution_tangential.unwrap(),
                n.restitution_tangential.unwrap(),
            ),
            ("normal rebound", y.restitution_normal, n.restitution_normal),
            ("spin", y.spin_after.unwrap(), n.spin_after.unwrap()),
        ] {
            assert!(
                common::rel(a, b) < 1e-3,
                "mu = {mu}: {what}: YADE {a} against native {b}"
            );
        }
    }
}
