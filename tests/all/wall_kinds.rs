//! docs/verification.md §2, last item: a sphere against a plane, against a cylinder, and against a
//! triangle mesh hit on a face, on an edge shared by two triangles and on a vertex shared by a fan
//! of triangles must all give the same restitution (within 1e-3), and the shared edge must count
//! exactly one contact (docs/engines.md: YADE counts it twice and gets e = 0.445 instead of 0.550).

use crate::common;

use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;

const R: f64 = 0.005;

fn case(wall: &str, start: [f64; 3], velocity: [f64; 3]) -> String {
    format!(
        r#"
version = 1
name = "wall_kind"
[simulation]
duration = 1.6e-3
dt_fraction = 1.0e-4
[contact]
law = "linear"
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "steel"]
friction = 0.3
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = {R:e}, position = [{:e}, {:e}, {:e}], velocity = [{:e}, {:e}, {:e}] }}]
[[wall]]
name = "target"
material = "steel"
shape = {wall}
[output]
vtk = false
hdf5 = false
[analysis]
kind = "impact"
particle = 1
wall = "target"
"#,
        start[0], start[1], start[2], velocity[0], velocity[1], velocity[2]
    )
}

/// A flat square z = 0 of side 2a around the origin, as two triangles (diagonal through the
/// origin) or as a fan of `n` triangles around the origin.
fn square(a: f64, fan: Option<usize>) -> Vec<u8> {
    let v = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    let tris = match fan {
        None => vec![
            [v(-a, -a), v(a, -a), v(a, a)],
            [v(-a, -a), v(a, a), v(-a, a)],
        ],
        Some(n) => (0..n)
            .map(|k| {
                let t0 = k as f64 / n as f64 * std::f64::consts::TAU;
                let t1 = (k + 1) as f64 / n as f64 * std::f64::consts::TAU;
                [
                    v(0.0, 0.0),
                    v(a * t0.cos(), a * t0.sin()),
                    v(a * t1.cos(), a * t1.sin()),
                ]
            })
            .collect(),
    };
    let mut out = Vec::new();
    write_stl_ascii(&mut out, "square", &tris).unwrap();
    out
}

/// Runs a normal impact and returns (e, the largest number of wall contacts at any step).
fn impact(toml: &str, files: &[(&str, Vec<u8>)]) -> (f64, u64) {
    let run = common::run_toml_with(toml, 1, files);
    let e = run.impact().restitution_normal;
    let most = run
        .traj
        .series
        .iter()
        .map(|r| r.wall_contacts)
        .max()
        .unwrap_or(0);
    (e, most)
}

const MESH: &str = r#"{ type = "mesh", file = "square.stl" }"#;

fn down(x: f64, y: f64) -> ([f64; 3], [f64; 3]) {
    ([x, y, R + 1e-4], [0.0, 0.0, -1.0])
}

#[test]
fn plane_cylinder_and_mesh_features_give_the_same_restitution() {
    let (s, v) = down(0.0, 0.0);
    let (plane, n_plane) = impact(
        &case(
            r#"{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }"#,
            s,
            v,
        ),
        &[],
    );
    // The clipped law's analytic value (docs/verification.md §2).
    assert!(
        (plane - 0.550_283).abs() < 1e-3 * 0.550_283,
        "plane e = {plane}"
    );
    assert_eq!(n_plane, 1);

    // Inside a drum of radius 0.1 m, moving radially outwards.
    let (cyl, n_cyl) = impact(
        &case(
            r#"{ type = "cylinder", point = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 1.0], radius = 0.1, side = "inner" }"#,
            [0.1 - R - 1e-4, 0.0, 0.0],
            [1.0, 0.0, 0.0],
        ),
        &[],
    );
    let sq = square(0.05, None);
    let fan = square(0.05, Some(6));
    // Face: above the middle of one triangle; edge: exactly above the shared diagonal; vertex:
    // above the centre of a fan of six triangles.
    let (s_face, v_face) = down(0.02, -0.01);
    let (face, n_face) = impact(&case(MESH, s_face, v_face), &[("square.stl", sq.clone())]);
    let (s_edge, v_edge) = down(0.01, 0.01);
    let (edge, n_edge) = impact(&case(MESH, s_edge, v_edge), &[("square.stl", sq)]);
    let (s_vertex, v_vertex) = down(0.0, 0.0);
    let (vertex, n_vertex) = impact(&case(MESH, s_vertex, v_vertex), &[("square.stl", fan)]);
    println!(
        "e: plane {plane:.6}, cylinder {cyl:.6}, mesh face {face:.6}, edge {edge:.6}, vertex {vertex:.6}"
    );
    for (name, e, n) in [
        ("cylinder", cyl, n_cyl),
        ("mesh face", face, n_face),
        ("mesh shared edge", edge, n_edge),
        ("mesh shared vertex", vertex, n_vertex),
    ] {
        assert!(
            common::rel(e, plane) < 1e-3,
            "{name}: e = {e}, plane {plane}"
        );
        assert_eq!(
            n, 1,
            "{name}: {n} simultaneous contacts, expected exactly one"
        );
    }
}

#[test]
fn oblique_impact_across_a_shared_edge_matches_the_plane() {
    // A sphere sliding and spinning over the diagonal of the square: the tangential spring must
    // carry over from face to edge to face, so the rebound equals the plane's.
    let start = [0.0006, 0.0, R + 1e-4];
    let vel = [-1.0, 0.0, -1.0];
    let plane = common::run_toml(
        &case(
            r#"{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }"#,
            start,
            vel,
        ),
        1,
    )
    .impact();
    let mesh = common::run_toml_with(
        &case(MESH, start, vel),
        1,
        &[("square.stl", square(0.05, None))],
    )
    .impact();
    println!("plane {plane:?}\nmesh {mesh:?}");
    assert!(
        common::rel(
            mesh.restitution_tangential.unwrap(),
            plane.restitution_tangential.unwrap()
        ) < 1e-3
    );
    assert!(common::rel(mesh.spin_after.unwrap(), plane.spin_after.unwrap()) < 1e-3);
    assert!(common::rel(mesh.restitution_normal, plane.restitution_normal) < 1e-3);
}
