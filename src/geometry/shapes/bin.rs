//! A flat-bottomed bin with an orifice centred in its floor (the hopper of docs/verification.md §4:
//! Beverloo's law holds for this geometry): a vertical side wall, circular (a cylindrical bin) or
//! square (a box), of `height` above a flat floor, open at the top, with a circular or square
//! orifice. The axis is +z through the floor's centre.
//!
//! Mesh: the orifice is its opening polygon ([`super::opening_loop`]: a square, or the n-gon of
//! the circle's area, so the open area that sets the discharge rate is exact); the wall's rim
//! has m·n vertices on the orifice's rays (a cylindrical wall's vertices on its circle, a box's
//! on its sides, corners included); the floor is the band between the two rims, the wall the
//! band between its bottom and top rims. m is the largest whose triangles are all at least d
//! wide, with at least [`super::MIN_CIRCLE_SEGMENTS`] around a cylindrical wall.

use super::{
    band, facing, facing_axis, opening_loop, opening_segments, outline_loop, segments_for_chord,
    widest_enough, width_note, Frame, Outline, ShapeError, Tessellation, MIN_CIRCLE_SEGMENTS,
};
use crate::geometry::Vec3;

/// A flat-bottomed bin.
#[derive(Clone, Debug, PartialEq)]
pub struct Bin {
    /// Centre of the floor, m.
    pub floor: Vec3,
    /// The wall's section: circle (cylindrical bin) or square (box).
    pub section: Outline,
    /// Diameter or side of the section, m.
    pub width: f64,
    /// Height of the wall above the floor, m.
    pub height: f64,
    /// The orifice's outline.
    pub orifice: Outline,
    /// Diameter or side of the orifice, m.
    pub orifice_width: f64,
}

impl Bin {
    /// A bin whose orifice leaves a floor: its polygon (at most 2.3 % beyond its circle, the
    /// equal-area 12-gon) must stay inside the wall's section.
    pub fn new(
        floor: Vec3,
        section: Outline,
        width: f64,
        height: f64,
        orifice: Outline,
        orifice_width: f64,
    ) -> Result<Bin, ShapeError> {
        let reach = match orifice {
            Outline::Circle => super::equal_area_radius(0.5 * orifice_width, MIN_CIRCLE_SEGMENTS),
            Outline::Square => orifice.reach(orifice_width),
        };
        // The wall's nearest approach to the axis on the orifice's farthest rays: the side's
        // half-width for a box under a square orifice (corners on the same rays: compare
        // reaches), the circle's radius for a cylinder.
        let room = match (section, orifice) {
            (Outline::Square, Outline::Square) => section.reach(width),
            (Outline::Square, Outline::Circle) => 0.5 * width,
            (Outline::Circle, _) => 0.5 * width,
        };
        if reach >= room {
            return Err(ShapeError::new(
                "orifice_width",
                format!(
                    "the orifice ({} of {orifice_width} m) is wider than the bin ({} of {width} m): \
                     it must be narrower, to leave a floor",
                    orifice.name(),
                    section.name()
                ),
            ));
        }
        Ok(Bin {
            floor,
            section,
            width,
            height,
            orifice,
            orifice_width,
        })
    }

    /// The bin's frame: origin at the floor's centre, w = +z.
    pub fn frame(&self) -> Frame {
        Frame::new(self.floor, Vec3::z())
    }

    /// The orifice's open area, m² (its polygon's, equal to its outline's).
    pub fn orifice_area(&self) -> f64 {
        self.orifice.area(self.orifice_width)
    }

    /// Floor and wall.
    pub fn tessellate(&self, d: Option<f64>) -> Tessellation {
        let f = self.frame();
        let n = opening_segments(self.orifice, self.orifice_width, d);
        let hole = opening_loop(&f, self.orifice, self.orifice_width, n, 0.0);
        let fewest = match self.section {
            Outline::Circle => MIN_CIRCLE_SEGMENTS.div_ceil(n),
            Outline::Square => 1,
        };
        let multiple = |chord: f64| match self.section {
            Outline::Circle => (segments_for_chord(self.width, chord) / n).max(fewest),
            Outline::Square => 1,
        };
        let build = |m: usize| {
            let rim = |z: f64| outline_loop(&f, self.section, 0.5 * self.width, m * n, z);
            let (bottom, top) = (rim(0.0), rim(self.height));
            let mut tris: Vec<[Vec3; 3]> = band(&hole, &bottom)
                .into_iter()
                .map(|t| facing(t, &f.w))
                .collect();
            tris.extend(band(&bottom, &top).into_iter().map(|t| facing_axis(t, &f)));
            tris
        };
        let (m, tris) = widest_enough(d, multiple, build);
        let orifice = match self.orifice {
            Outline::Circle => format!(
                "circular orifice {:.4e} m as a {n}-gon of its area",
                self.orifice_width
            ),
            Outline::Square => format!("square orifice {:.4e} m", self.orifice_width),
        };
        let wall = match self.section {
            Outline::Circle => format!(
                "cylindrical, diameter {:.4e} m, {} segments around",
                self.width,
                m * n
            ),
            Outline::Square => format!("box, side {:.4e} m", self.width),
        };
        Tessellation {
            description: format!(
                "flat-bottomed bin: {wall}, height {:.4e} m; {orifice}; {}",
                self.height,
                width_note(&tris, d)
            ),
            triangles: tris,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::{narrowest, Plate};
    use std::f64::consts::PI;

    fn bin(section: Outline, orifice: Outline) -> Bin {
        Bin::new(
            Vec3::new(0.01, -0.02, 0.05),
            section,
            0.1,
            0.12,
            orifice,
            0.03,
        )
        .expect("a valid bin")
    }

    /// The floor's triangles (those at z = floor), their area.
    fn floor_area(b: &Bin, tris: &[[Vec3; 3]]) -> f64 {
        tris.iter()
            .filter(|t| t.iter().all(|v| (v.z - b.floor.z).abs() < 1e-12))
            .map(|t| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm())
            .sum()
    }

    #[test]
    fn closed_orifice_has_its_area_and_the_floor_the_rest() {
        let d = 0.005;
        for section in [Outline::Circle, Outline::Square] {
            for orifice in [Outline::Circle, Outline::Square] {
                let b = bin(section, orifice);
                let t = b.tessellate(Some(d));
                let floor = floor_area(&b, &t.triangles);
                // The floor's outer rim: the section's polygon.
                let m_n = match section {
                    Outline::Square => None,
                    Outline::Circle => Some(
                        t.triangles
                            .iter()
                            .flatten()
                            .filter(|v| (v.z - b.floor.z - b.height).abs() < 1e-12)
                            .map(|v| (v.x.to_bits(), v.y.to_bits()))
                            .collect::<std::collections::HashSet<_>>()
                            .len(),
                    ),
                };
                let outer = match m_n {
                    None => 0.01,
                    Some(k) => 0.5 * k as f64 * 0.05f64.powi(2) * (2.0 * PI / k as f64).sin(),
                };
                let open = outer - floor;
                assert!(
                    (open - b.orifice_area()).abs() < 1e-12,
                    "{section:?}/{orifice:?}: open area {open}, expected {}",
                    b.orifice_area()
                );
                // The gate of the same outline fills it exactly: same area, same vertices.
                let gate = Plate {
                    centre: b.floor,
                    normal: Vec3::z(),
                    outline: orifice,
                    width: b.orifice_width,
                }
                .tessellate(Some(d));
                let rim: std::collections::HashSet<_> = t
                    .triangles
                    .iter()
                    .flatten()
                    .map(|v| [v.x, v.y, v.z].map(f64::to_bits))
                    .collect();
                let gate_rim: Vec<_> = gate
                    .triangles
                    .iter()
                    .flatten()
                    .filter(|v| (*v - b.floor).norm() > 1e-9)
                    .collect();
                assert!(gate_rim
                    .iter()
                    .all(|v| rim.contains(&[v.x, v.y, v.z].map(f64::to_bits))));
                // Wider than the particles, and the description says so.
                assert!(narrowest(&t.triangles) >= d, "{section:?}/{orifice:?}");
                assert!(t.description.contains("≥ d"), "{}", t.description);
            }
        }
    }

    #[test]
    fn circular_orifice_diameter_is_that_of_its_area() {
        let b = bin(Outline::Circle, Outline::Circle);
        let f = b.frame();
        let n = opening_segments(b.orifice, b.orifice_width, Some(0.005));
        let hole = opening_loop(&f, b.orifice, b.orifice_width, n, 0.0);
        let area: f64 = (0..n)
            .map(|k| {
                let (p, q) = (hole[k] - b.floor, hole[(k + 1) % n] - b.floor);
                0.5 * p.cross(&q).z
            })
            .sum();
        let diameter = (4.0 * area / PI).sqrt();
        assert!((diameter - 0.03).abs() < 1e-12, "{diameter}");
        // Between the inscribed and circumscribed circles of the polygon.
        let rho = (hole[0] - b.floor).norm();
        assert!(rho * (PI / n as f64).cos() < 0.015 && 0.015 < rho);
    }

    #[test]
    fn normals_point_into_the_bin() {
        let b = bin(Outline::Circle, Outline::Square);
        for t in b.tessellate(Some(0.004)).triangles {
            let n = (t[1] - t[0]).cross(&(t[2] - t[0])).normalize();
            let c = (t[0] + t[1] + t[2]) / 3.0;
            let p = c + n * 1e-4 - b.floor;
            let inside = (p.x * p.x + p.y * p.y).sqrt() < 0.05 && p.z > 0.0 && p.z < b.height;
            assert!(inside, "triangle {t:?} faces out");
        }
    }

    #[test]
    fn cylindrical_wall_has_at_least_twelve_segments_and_chords_of_d() {
        // A wide bin for small particles: many segments; a narrow one: twelve.
        let b = Bin::new(
            Vec3::zeros(),
            Outline::Circle,
            0.2,
            0.1,
            Outline::Circle,
            0.03,
        )
        .expect("valid");
        let t = b.tessellate(Some(0.004));
        assert!(narrowest(&t.triangles) >= 0.004);
        let narrow = Bin::new(
            Vec3::zeros(),
            Outline::Circle,
            0.03,
            0.1,
            Outline::Square,
            0.01,
        )
        .expect("valid");
        let t = narrow.tessellate(Some(0.008));
        assert!(
            t.description.contains("12 segments around"),
            "{}",
            t.description
        );
    }

    #[test]
    fn orifice_wider_than_the_bin_is_refused() {
        for (s, o, w0) in [
            (Outline::Circle, Outline::Circle, 0.1),
            (Outline::Circle, Outline::Square, 0.08),
            (Outline::Square, Outline::Square, 0.1),
            (Outline::Square, Outline::Circle, 0.099),
        ] {
            let e = Bin::new(Vec3::zeros(), s, 0.1, 0.1, o, w0).expect_err("too wide");
            assert_eq!(e.key, "orifice_width");
            assert!(e.message.contains("wider than the bin"), "{}", e.message);
        }
    }
}
