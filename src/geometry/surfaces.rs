//! The exact surfaces a generated shape can be made of instead of triangles (`surfaces =
//! "exact"`): planes, cylinders, the inside of a cylinder over a height, and a flat ring with its
//! rim. Each is a contact of its own, as each region wall is in LAMMPS
//! (src/engine/lammps/deck.rs, `exact_regions`); where two meet, a sphere touches both.
//!
//! Every contact is found in the wall's body frame: the point on the surface nearest the sphere's
//! centre, the unit normal from the centre towards it, and the overlap r − distance.

use super::Vec3;

/// One exact surface, in the wall's body frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Surface {
    /// An infinite plane; particles on the side `normal` points to.
    Plane {
        /// A point on the plane.
        point: Vec3,
        /// Unit normal, towards the particles.
        normal: Vec3,
    },
    /// An infinite circular cylinder.
    Cylinder {
        /// A point on the axis.
        point: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// Radius.
        radius: f64,
        /// Particles inside rather than outside.
        inner: bool,
    },
    /// The inside of a cylinder between `point` and `height` along its axis, open at both ends: a
    /// centre touches it only from within (ρ < R and 0 < h < height along the axis), as LAMMPS'
    /// `cylinder … side in open 1 open 2` region (a bin's side wall).
    Band {
        /// The axis' point at the lower end.
        point: Vec3,
        /// Unit axis, from the lower end to the upper.
        axis: Vec3,
        /// Radius.
        radius: f64,
        /// Length along the axis.
        height: f64,
    },
    /// The flat ring inner ≤ ρ ≤ outer about `point` in the plane normal to `normal`, both rims
    /// its edges: a centre touches its nearest point on the ring, from either side (a bin's floor
    /// around a circular orifice).
    Annulus {
        /// The centre.
        point: Vec3,
        /// Unit normal.
        normal: Vec3,
        /// The orifice's radius.
        inner: f64,
        /// The outer radius.
        outer: f64,
    },
}

/// A contact in the body frame: the point on the surface, the unit normal from the centre
/// towards it, the overlap.
pub type Hit = (Vec3, Vec3, f64);

impl Surface {
    /// Whether a centre `c` lies within `reach` of the surface.
    #[inline]
    pub fn within(&self, c: &Vec3, reach: f64) -> bool {
        match self {
            Surface::Plane { point, normal } => (c - point).dot(normal) < reach,
            Surface::Cylinder {
                point,
                axis,
                radius,
                inner,
            } => {
                let d = c - point;
                let rho = (d - axis * axis.dot(&d)).norm();
                if *inner {
                    radius - rho < reach
                } else {
                    rho - radius < reach
                }
            }
            Surface::Band { .. } | Surface::Annulus { .. } => self.contact(c, reach).is_some(),
        }
    }

    /// The contact of a sphere of `radius` centred at `c`, if it touches.
    #[inline]
    pub fn contact(&self, c: &Vec3, radius: f64) -> Option<Hit> {
        match self {
            Surface::Plane { point, normal } => {
                let dist = (c - point).dot(normal);
                (dist < radius).then(|| (c - normal * dist, -normal, radius - dist))
            }
            Surface::Cylinder {
                point,
                axis,
                radius: rc,
                inner,
            } => {
                let d = c - point;
                let radial = d - axis * axis.dot(&d);
                let rho = radial.norm();
                if rho <= 0.0 {
                    // On the axis: no defined normal (only reachable for an outer cylinder, which
                    // the sphere then overlaps deeply; the run's overlap guard reports it).
                    return None;
                }
                let u = radial / rho;
                let (dist, n_body) = if *inner {
                    (rc - rho, u)
                } else {
                    (rho - rc, -u)
                };
                (dist < radius).then(|| (c - radial + u * *rc, n_body, radius - dist))
            }
            Surface::Band {
                point,
                axis,
                radius: rc,
                height,
            } => {
                let d = c - point;
                let h = axis.dot(&d);
                let radial = d - axis * h;
                let rho = radial.norm();
                if h <= 0.0 || h >= *height || rho <= 0.0 || rho >= *rc {
                    return None;
                }
                let u = radial / rho;
                let dist = rc - rho;
                (dist < radius).then(|| (c - radial + u * *rc, u, radius - dist))
            }
            Surface::Annulus {
                point,
                normal,
                inner,
                outer,
            } => {
                let d = c - point;
                let radial = d - normal * normal.dot(&d);
                let rho = radial.norm();
                // The nearest point of the ring: straight below within it, else on a rim.
                let q = if rho >= *inner && rho <= *outer {
                    point + radial
                } else if rho > 0.0 {
                    point + radial * (rho.clamp(*inner, *outer) / rho)
                } else {
                    // On the axis every point of the inner rim is as near: no defined normal.
                    return None;
                };
                let to = q - c;
                let dist = to.norm();
                (dist < radius && dist > 0.0).then(|| (q, to / dist, radius - dist))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn floor() -> Surface {
        Surface::Annulus {
            point: Vec3::zeros(),
            normal: Vec3::z(),
            inner: 0.014,
            outer: 0.024,
        }
    }

    #[test]
    fn an_annulus_is_flat_over_its_ring_and_an_edge_at_its_rim() {
        // Over the ring: the point below, the normal straight down.
        let (q, n, overlap) = floor()
            .contact(&Vec3::new(0.02, 0.0, 0.0015), 0.002)
            .unwrap();
        assert_eq!(q, Vec3::new(0.02, 0.0, 0.0));
        assert_eq!(n, -Vec3::z());
        assert!((overlap - 0.0005).abs() < 1e-15);
        // Over the orifice, 1.5 mm inside the rim at the floor's level: the rim pushes it inwards.
        let (q, n, overlap) = floor()
            .contact(&Vec3::new(0.0125, 0.0, 0.0), 0.002)
            .unwrap();
        assert!((q - Vec3::new(0.014, 0.0, 0.0)).norm() < 1e-15);
        assert!((n - Vec3::x()).norm() < 1e-15);
        assert!((overlap - 0.0005).abs() < 1e-15);
        // Below the rim (having fallen through), from the other side; and clear of it.
        let (_, n, _) = floor()
            .contact(&Vec3::new(0.014, 0.0, -0.0015), 0.002)
            .unwrap();
        assert!((n - Vec3::z()).norm() < 1e-15);
        assert!(floor()
            .contact(&Vec3::new(0.011, 0.0, 0.0), 0.002)
            .is_none());
        assert!(floor().within(&Vec3::new(0.0125, 0.0, 0.0), 0.002));
    }

    #[test]
    fn a_band_touches_only_centres_within_its_height() {
        let wall = Surface::Band {
            point: Vec3::zeros(),
            axis: Vec3::z(),
            radius: 0.024,
            height: 0.07,
        };
        let (q, n, overlap) = wall.contact(&Vec3::new(0.0, 0.023, 0.03), 0.002).unwrap();
        assert!((q - Vec3::new(0.0, 0.024, 0.03)).norm() < 1e-15);
        assert!((n - Vec3::y()).norm() < 1e-15);
        assert!((overlap - 0.001).abs() < 1e-15);
        // Above its top, below its foot and outside it: nothing (a LAMMPS region's inside).
        for c in [
            [0.0, 0.023, 0.071],
            [0.0, 0.023, -0.001],
            [0.0, 0.025, 0.03],
        ] {
            assert!(wall.contact(&Vec3::from(c), 0.002).is_none(), "{c:?}");
        }
    }
}
