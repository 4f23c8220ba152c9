//! Mesh walls of many triangles cost what the triangles near the particles cost (issue 17, item
//! 9; the figures are in docs/performance.md "Mesh walls"): a particle's candidate triangles do
//! not grow with the mesh, and a mesh that does not move is written to VTK once, not at every
//! snapshot (the cost that grew with the mesh: 225 MB a frame for a million triangles).

use std::path::Path;

use demx::geometry::walls::{MeshSource, WallBody, WallGeometry, WallMotion};
use demx::geometry::Vec3;

use crate::common::{edit, run_toml_with};
use crate::meshes::{quad, stl};

/// A flat floor `side` m square in z = 0 of squares `h` m across, two triangles each.
fn floor(side: f64, h: f64) -> Vec<[Vec3; 3]> {
    let k = (side / h).round() as usize;
    let mut t = Vec::new();
    for i in 0..k {
        for j in 0..k {
            let (x, y) = (-0.5 * side + i as f64 * h, -0.5 * side + j as f64 * h);
            let p = |dx: f64, dy: f64| Vec3::new(x + dx, y + dy, 0.0);
            quad(&mut t, [p(0.0, 0.0), p(h, 0.0), p(h, h), p(0.0, h)]);
        }
    }
    t
}

#[test]
fn candidate_triangles_do_not_grow_with_the_mesh() {
    let centre = Vec3::new(0.0123, 0.0456, 0.004);
    let mut counts = Vec::new();
    for side in [0.2, 0.8, 3.2] {
        let tris = floor(side, 0.01);
        let geometry = WallGeometry::mesh(&tris, MeshSource::File("floor.stl".into())).unwrap();
        let wall = WallBody::new("floor".into(), 0, geometry, WallMotion::Fixed);
        let mut found = Vec::new();
        assert!(wall.candidates(0.0, &centre, 0.0055, &mut found));
        counts.push((tris.len(), found.len()));
    }
    // 800, 12,800 and 204,800 triangles: the same 3 within reach of the sphere (5 mm and the
    // 0.5 mm skin, 4 mm above the floor) at every size.
    assert!(counts.iter().all(|&(_, c)| c == 3), "{counts:?}");
}

const CASE: &str = "version = 1
name = \"drop\"

[simulation]
duration = 0.02
dt_fraction = 0.05
gravity = [0.0, 0.0, -9.81]

[output]
snapshot_interval = 0.005

[contact]
law = \"linear\"
attraction = false

[[material]]
name = \"glass\"
density = 2500.0

[[material]]
name = \"steel\"
density = 7800.0

[[interaction]]
materials = [\"glass\", \"steel\"]
friction = 0.5
kn = 1.0e4
restitution = 0.5

[[particles]]
kind = \"list\"
material = \"glass\"
spheres = [{ id = 1, radius = 0.005, position = [0.001, 0.002, 0.006], velocity = [0.0, 0.0, 0.0] }]

[[wall]]
name = \"floor\"
material = \"steel\"
shape = { type = \"mesh\", file = \"floor.stl\" }
";

/// The walls' VTK files of a run, and the files `vtk/walls.pvd` lists (one per snapshot).
fn wall_frames(dir: &Path) -> (Vec<String>, Vec<String>) {
    let mut files: Vec<String> = std::fs::read_dir(dir.join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("walls_"))
        .collect();
    files.sort();
    let pvd = std::fs::read_to_string(dir.join("vtk/walls.pvd")).unwrap();
    let listed = pvd
        .split("file=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap().to_string())
        .collect();
    (files, listed)
}

#[test]
fn a_fixed_mesh_is_written_once_a_moving_one_at_every_snapshot() {
    let mesh = [("floor.stl", stl("floor", &floor(0.2, 0.01)))];
    let fixed = run_toml_with(CASE, 1, &mesh);
    let (files, listed) = wall_frames(&fixed.dir.path().join("run"));
    assert_eq!(files, ["walls_000000000.vtu"]);
    assert!(listed.len() >= 4, "{listed:?}");
    assert!(listed.iter().all(|f| *f == files[0]), "{listed:?}");

    let moving = edit(
        CASE,
        "file = \"floor.stl\" }",
        "file = \"floor.stl\" }\nmotion = { kind = \"translate\", velocity = [0.1, 0.0, 0.0] }",
    );
    let moving = run_toml_with(&moving, 1, &mesh);
    let (files, listed) = wall_frames(&moving.dir.path().join("run"));
    assert!(files.len() >= 4, "{files:?}");
    assert_eq!(listed, files);
}
