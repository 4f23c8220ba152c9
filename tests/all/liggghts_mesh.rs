//! Issue 3, first item, mesh walls; docs/verification.md §2 last item: a sphere dropped normally on a
//! two-triangle square mesh, on a face and on the shared diagonal edge, linear law, target
//! e ∈ {0.1, 0.5, 0.9}, attraction allowed and clipped. LIGGGHTS (through `mesh/surface` with the
//! STL demx writes) must give native's e within 1e-3 and the analytic value within 1e-3
//! (relative): the shared edge is one contact in both codes. Δt from `common::impact_dt_fraction`
//! (see liggghts_restitution.rs).

use crate::common;
use crate::liggghts_common;

use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;
use demx::physics::conversions::{clipped_linear_restitution, damping_ratio_from_restitution};

fn square() -> Vec<u8> {
    let a = 0.05;
    let p = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    let tris = vec![
        [p(-a, -a), p(a, -a), p(a, a)],
        [p(-a, -a), p(a, a), p(-a, a)],
    ];
    let mut out = Vec::new();
    write_stl_ascii(&mut out, "square", &tris).unwrap();
    out
}

fn case(e: f64, attraction: bool, x: f64, y: f64) -> String {
    let dt_fraction = common::impact_dt_fraction(e);
    format!(
        r#"
version = 1
name = "liggghts_mesh"
[simulation]
duration = 1.6e-3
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
kn = 1.0e4
restitution = {e}
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [{x:e}, {y:e}, 0.0051], velocity = [0.0, 0.0, -1.0] }}]
[[wall]]
name = "floor"
material = "steel"
shape = {{ type = "mesh", file = "square.stl" }}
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
fn liggghts_mesh_face_and_shared_edge_match_native_and_analytic() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    let files = [("square.stl", square())];
    for (place, x, y) in [("face", 0.02, -0.02), ("shared edge", 0.0, 0.0)] {
        for attraction in [true, false] {
            for e in [0.1, 0.5, 0.9] {
                let toml = case(e, attraction, x, y);
                let native = common::run_toml_with(&toml, 1, &files)
                    .impact()
                    .restitution_normal;
                let lig = liggghts_common::run_liggghts(&toml, &files)
                    .impact()
                    .restitution_normal;
                let a = if attraction {
                    e
                } else {
                    clipped_linear_restitution(damping_ratio_from_restitution(e)).0
                };
                println!(
                    "mesh {place} e={e} attraction={attraction}: native {native:.6}, LIGGGHTS {lig:.6}, analytic {a:.6}"
                );
                assert!(
                    common::rel(lig, native) < 1e-3,
                    "{place} e={e} attraction={attraction}: LIGGGHTS {lig} against native {native}"
                );
                assert!(
                    common::rel(lig, a) < 1e-3,
                    "{place} e={e} attraction={attraction}: LIGGGHTS {lig} against analytic {a}"
                );
            }
        }
    }
}
