//! Small STL meshes the cross-code hopper tests share: a square bin with a square orifice and
//! its gate (the LIGGGHTS and YADE hopper tests must run the same surfaces as native).
#![allow(dead_code)]

use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;

/// Half the bin's side, m.
pub const H_HALF: f64 = 0.03;
/// Half the orifice's side, m.
pub const ORIFICE_HALF: f64 = 0.01;
/// Height of the bin's walls, m.
pub const H_TOP: f64 = 0.08;

/// Triangles as ASCII STL.
pub fn stl(name: &str, tris: &[[Vec3; 3]]) -> Vec<u8> {
    let mut out = Vec::new();
    write_stl_ascii(&mut out, name, tris).unwrap();
    out
}

/// A quadrilateral as two triangles.
pub fn quad(t: &mut Vec<[Vec3; 3]>, p: [Vec3; 4]) {
    t.push([p[0], p[1], p[2]]);
    t.push([p[0], p[2], p[3]]);
}

/// The hopper: four side walls, and (with `with_floor`) a floor at z = 0 around a square
/// orifice — four trapezoids between the outer square and the orifice.
pub fn hopper_mesh(with_floor: bool) -> Vec<u8> {
    let (a, b) = (H_HALF, ORIFICE_HALF);
    let v = Vec3::new;
    let o = [v(-a, -a, 0.0), v(a, -a, 0.0), v(a, a, 0.0), v(-a, a, 0.0)];
    let i = [v(-b, -b, 0.0), v(b, -b, 0.0), v(b, b, 0.0), v(-b, b, 0.0)];
    let up = v(0.0, 0.0, H_TOP);
    let mut t = Vec::new();
    for k in 0..4 {
        let k1 = (k + 1) % 4;
        quad(&mut t, [o[k], o[k1], o[k1] + up, o[k] + up]);
    }
    if with_floor {
        for k in 0..4 {
            let k1 = (k + 1) % 4;
            quad(&mut t, [o[k], o[k1], i[k1], i[k]]);
        }
    }
    stl("hopper", &t)
}

/// The gate: the orifice's square, in the floor's plane.
pub fn gate_mesh() -> Vec<u8> {
    let b = ORIFICE_HALF;
    let v = Vec3::new;
    let mut t = Vec::new();
    quad(
        &mut t,
        [v(-b, -b, 0.0), v(b, -b, 0.0), v(b, b, 0.0), v(-b, b, 0.0)],
    );
    stl("gate", &t)
}
