//! A flat plate, a disc or a square: the gate that closes a bin's orifice or a funnel's outlet
//! while the packing settles (with `remove_at = 0` it is gone when the run starts).
//!
//! A plate of the orifice's outline and width, centred in it and lying in the floor's plane,
//! gets the orifice's own polygon ([`super::opening_loop`] with [`super::opening_segments`]), so
//! it closes the orifice without a gap or an overlap. It is a separate wall, so a sphere right
//! above the orifice's rim touches the bin's rim edge and the plate's: two contacts where one
//! surface is, within about √(2rδ) of the rim and only while the gate is shut.

use super::{
    facing, fan, opening_loop, opening_segments, width_note, Frame, Outline, Tessellation,
};
use crate::geometry::Vec3;

/// A disc or square plate.
#[derive(Clone, Debug, PartialEq)]
pub struct Plate {
    /// Its centre, m.
    pub centre: Vec3,
    /// Unit normal, towards the particles.
    pub normal: Vec3,
    /// Disc or square.
    pub outline: Outline,
    /// Diameter or side, m.
    pub width: f64,
}

impl Plate {
    /// The plate's frame: origin at its centre, w its normal.
    pub fn frame(&self) -> Frame {
        Frame::new(self.centre, self.normal)
    }

    /// The triangles: a square's two halves, or a fan from a disc's centre over its equal-area
    /// polygon.
    pub fn tessellate(&self, d: Option<f64>) -> Tessellation {
        let f = self.frame();
        let n = opening_segments(self.outline, self.width, d);
        let rim = opening_loop(&f, self.outline, self.width, n, 0.0);
        let tris: Vec<[Vec3; 3]> = match self.outline {
            Outline::Square => vec![[rim[0], rim[1], rim[2]], [rim[0], rim[2], rim[3]]],
            Outline::Circle => fan(self.centre, &rim),
        };
        let tris: Vec<[Vec3; 3]> = tris.into_iter().map(|t| facing(t, &f.w)).collect();
        let what = match self.outline {
            Outline::Square => format!("square plate, side {:.4e} m", self.width),
            Outline::Circle => format!(
                "disc, diameter {:.4e} m, as a {n}-gon of the disc's area",
                self.width
            ),
        };
        Tessellation {
            description: format!("{what}; {}", width_note(&tris, d)),
            triangles: tris,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plate_has_its_area_and_faces_its_normal() {
        for outline in [Outline::Circle, Outline::Square] {
            let p = Plate {
                centre: Vec3::new(0.1, 0.2, 0.3),
                normal: Vec3::z(),
                outline,
                width: 0.03,
            };
            let t = p.tessellate(Some(0.005));
            let area: f64 = t
                .triangles
                .iter()
                .map(|t| {
                    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
                    assert!(n.z > 0.0, "{outline:?}: a triangle faces down");
                    0.5 * n.norm()
                })
                .sum();
            assert!(
                (area - outline.area(0.03)).abs() < 1e-12 * area,
                "{outline:?}"
            );
            assert!(t.triangles.iter().flatten().all(|v| v.z == 0.3));
        }
    }
}
