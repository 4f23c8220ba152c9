//! A conical funnel (the seed's figure 2: particles fall from a funnel into a container below):
//! a cone frustum about +z, open at both ends, its wall at `half_angle` from the vertical,
//! widening from the outlet (bottom) to the top: D_top = D_out + 2 H tan α.
//!
//! Mesh: the outlet is its opening polygon ([`super::opening_loop`], the n-gon of the outlet's
//! area, which a gate plate of the same diameter fills exactly); the top rim has m·n vertices on
//! its circle, on the outlet's rays; the wall is the band between them (each triangle a strip
//! along the cone's generators). m is the largest whose triangles are all at least d wide.

use super::{
    band, facing_axis, opening_loop, opening_segments, outline_loop, segments_for_chord,
    widest_enough, width_note, Frame, Outline, ShapeError, Tessellation,
};
use crate::geometry::Vec3;

/// A conical funnel.
#[derive(Clone, Debug, PartialEq)]
pub struct Funnel {
    /// Centre of the outlet, m.
    pub outlet: Vec3,
    /// Outlet diameter, m.
    pub outlet_diameter: f64,
    /// Half-angle of the cone from the vertical, degrees.
    pub half_angle_deg: f64,
    /// Height from outlet to top, m.
    pub height: f64,
    /// Top diameter, m.
    pub top_diameter: f64,
}

impl Funnel {
    /// A funnel from its outlet, half-angle and one of height or top diameter.
    pub fn new(
        outlet: Vec3,
        outlet_diameter: f64,
        half_angle_deg: f64,
        height: Option<f64>,
        top_diameter: Option<f64>,
    ) -> Result<Funnel, ShapeError> {
        if !(half_angle_deg > 0.0 && half_angle_deg < 90.0) {
            return Err(ShapeError::new(
                "half_angle_deg",
                format!("must lie in (0, 90) degrees from the vertical, got {half_angle_deg}"),
            ));
        }
        let tan = half_angle_deg.to_radians().tan();
        let (height, top_diameter) = match (height, top_diameter) {
            (Some(h), None) => (h, outlet_diameter + 2.0 * h * tan),
            (None, Some(top)) => {
                if top <= outlet_diameter {
                    return Err(ShapeError::new(
                        "top_diameter",
                        format!("must exceed the outlet diameter ({outlet_diameter} m), got {top}"),
                    ));
                }
                (0.5 * (top - outlet_diameter) / tan, top)
            }
            _ => {
                return Err(ShapeError::new(
                    "height",
                    "give the funnel's height or its top_diameter (one of them)",
                ))
            }
        };
        Ok(Funnel {
            outlet,
            outlet_diameter,
            half_angle_deg,
            height,
            top_diameter,
        })
    }

    /// The funnel's frame: origin at the outlet's centre, w = +z.
    pub fn frame(&self) -> Frame {
        Frame::new(self.outlet, Vec3::z())
    }

    /// The cone's wall.
    pub fn tessellate(&self, d: Option<f64>) -> Tessellation {
        let f = self.frame();
        let n = opening_segments(Outline::Circle, self.outlet_diameter, d);
        let outlet = opening_loop(&f, Outline::Circle, self.outlet_diameter, n, 0.0);
        let multiple = |chord: f64| (segments_for_chord(self.top_diameter, chord) / n).max(1);
        let build = |m: usize| {
            let top = outline_loop(
                &f,
                Outline::Circle,
                0.5 * self.top_diameter,
                m * n,
                self.height,
            );
            band(&outlet, &top)
                .into_iter()
                .map(|t| facing_axis(t, &f))
                .collect()
        };
        let (m, tris) = widest_enough(d, multiple, build);
        Tessellation {
            description: format!(
                "conical funnel: outlet {:.4e} m as a {n}-gon of its area, half-angle {}°, \
                 height {:.4e} m, top {:.4e} m with {} segments; {}",
                self.outlet_diameter,
                self.half_angle_deg,
                self.height,
                self.top_diameter,
                m * n,
                width_note(&tris, d)
            ),
            triangles: tris,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::narrowest;

    #[test]
    fn funnel_cone_has_its_angle_and_faces_inwards() {
        let f = Funnel::new(Vec3::zeros(), 0.03, 30.0, Some(0.1), None).expect("valid");
        assert!((f.top_diameter - (0.03 + 0.2 * 30f64.to_radians().tan())).abs() < 1e-15);
        let g = Funnel::new(Vec3::zeros(), 0.03, 30.0, None, Some(f.top_diameter)).unwrap();
        assert!((g.height - 0.1).abs() < 1e-12);
        let t = f.tessellate(Some(0.005));
        assert!(narrowest(&t.triangles) >= 0.005, "{}", t.description);
        for tri in &t.triangles {
            let n = (tri[1] - tri[0]).cross(&(tri[2] - tri[0])).normalize();
            let c = (tri[0] + tri[1] + tri[2]) / 3.0;
            // Inwards and upwards, at the cone's angle from the horizontal.
            let radial = Vec3::new(c.x, c.y, 0.0).normalize();
            assert!(n.dot(&radial) < 0.0 && n.z > 0.0, "{tri:?}");
            assert!((n.z - 30f64.to_radians().sin()).abs() < 0.02, "{n:?}");
        }
        // The top rim's vertices on the top circle.
        for v in t.triangles.iter().flatten().filter(|v| v.z > 0.05) {
            assert!(((v.x * v.x + v.y * v.y).sqrt() - 0.5 * f.top_diameter).abs() < 1e-12);
        }
    }

    #[test]
    fn funnel_needs_an_angle_and_one_size() {
        let e = Funnel::new(Vec3::zeros(), 0.03, 90.0, Some(0.1), None).unwrap_err();
        assert_eq!(e.key, "half_angle_deg");
        let e = Funnel::new(Vec3::zeros(), 0.03, 30.0, Some(0.1), Some(0.2)).unwrap_err();
        assert_eq!(e.key, "height");
        let e = Funnel::new(Vec3::zeros(), 0.03, 30.0, None, Some(0.02)).unwrap_err();
        assert_eq!(e.key, "top_diameter");
    }
}
