//! A mesh contact keeps its precision on a triangle of any size, or the mesh is refused (issue 17,
//! item 4). The face impact of `verification/cases/impact_mesh_face.toml` (a 5 mm sphere at 1 m/s,
//! 0.028 m from the origin) is repeated on one triangle whose corners reach 1e12, 1e13 and 1e15 m
//! in the plane z = 0: the restitution must be a 0.05 m triangle's to 1e-9. Before the fix
//! (commit 4976e40) this triangle gave e = 0.55411 at 1e12 m and 0.58324 at 1e13 m instead of
//! 0.55023, both with exit 0, and at 1e15 m the sphere fell through it with no contact (the impact
//! analysis then failed the run). A triangle in no axis plane with corners at 1e12 m cannot give
//! the distance to better than ~2 mm in f64: it is refused, naming the file and the extent.

use std::path::Path;

use demx::geometry::Vec3;

use crate::common::{edit, load_in, rel, run_toml_with};
use crate::meshes::stl;

fn face_case() -> String {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/impact_mesh_face.toml");
    let text = std::fs::read_to_string(path).unwrap();
    edit(&text, "meshes/square.stl", "triangle.stl")
}

/// One triangle in z = 0 around the sphere, its corners `l` m out.
fn flat_triangle(l: f64) -> [Vec3; 3] {
    [
        Vec3::new(-l, -l, 0.0),
        Vec3::new(l, -l, 0.0),
        Vec3::new(0.0, l, 0.0),
    ]
}

fn restitution_on(triangles: &[[Vec3; 3]]) -> f64 {
    let files = [("triangle.stl", stl("triangle", triangles))];
    let run = run_toml_with(&face_case(), 1, &files);
    run.impact().restitution_normal
}

#[test]
fn a_huge_triangle_in_an_axis_plane_bounces_as_a_small_one() {
    let small = restitution_on(&[flat_triangle(0.05)]);
    assert!((small - 0.5503).abs() < 1e-4, "e = {small}");
    for l in [1e12, 1e13, 1e15] {
        let e = restitution_on(&[flat_triangle(l)]);
        assert!(
            rel(e, small) < 1e-9,
            "corners at {l:e} m: e = {e}, on a 0.05 m triangle {small}"
        );
    }
}

#[test]
fn a_huge_triangle_in_no_axis_plane_is_refused_naming_the_file_and_the_extent() {
    // The plane z = 0.001·x through the origin: the sphere (at x = 0.02, z = 0.0051) is 5.08 mm
    // above it, clear of it.
    let tilted = |l: f64| -> [Vec3; 3] {
        let p = |x: f64, y: f64| Vec3::new(x, y, 1e-3 * x);
        [p(-l, -l), p(l, -l), p(0.0, l)]
    };
    let dir = tempfile::tempdir().unwrap();
    let load = |l: f64| {
        std::fs::write(dir.path().join("triangle.stl"), stl("t", &[tilted(l)])).unwrap();
        load_in(dir.path(), &face_case())
    };
    // The limit for 5 mm spheres (docs/case-reference.md): 8ε·M ≤ 5e-9 m, M ≤ 2.8e6 m.
    load(1e6).expect("a tilted triangle reaching 1e6 m is precise enough");
    assert!(load(1e7).is_err());
    let e = load(1e12).unwrap_err().to_string();
    let file = dir.path().join("triangle.stl");
    for fragment in [
        "wall[0].shape.file: ".to_string(),
        format!(
            "{}: its corners reach 1.000e12 m from the origin",
            file.display()
        ),
        "rounded by up to 1.78e-3 m".to_string(),
        "more than 0.000001 of the smallest particle radius (0.005 m)".to_string(),
    ] {
        assert!(e.contains(&fragment), "{e}\nlacks {fragment:?}");
    }
}
