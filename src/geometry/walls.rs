//! Walls: bodies of infinite mass (the seed: "replace the other particle by the wall") with a
//! shape and a prescribed motion. A moving wall contributes its surface velocity at the contact
//! point.
//!
//! Each wall is described in its own body frame (its position at t = 0). A contact is found by
//! taking the sphere's centre into the body frame, testing it against the fixed shape, and taking
//! the contact back; a mesh's triangle grid therefore never has to be rebuilt as it moves.

use std::path::PathBuf;
use std::sync::Arc;

use super::mesh::{sphere_mesh_contacts, Feature, MeshContact, MeshError, TriMesh, TriangleGrid};
use super::shapes::{Bin, Mill, Outline, Shape};
use super::surfaces::{Hit, Surface};
use super::Vec3;
use crate::particles::InitialSphere;

/// A wall's shape in its body frame.
#[derive(Clone, Debug)]
pub enum WallGeometry {
    /// Infinite plane; particles on the side `normal` points to.
    Plane {
        /// A point on the plane.
        point: Vec3,
        /// Unit normal towards the particles.
        normal: Vec3,
    },
    /// Infinite circular cylinder.
    Cylinder {
        /// A point on the axis.
        point: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// Radius.
        radius: f64,
        /// Particles inside (a drum) rather than outside.
        inner: bool,
    },
    /// Triangle mesh.
    Mesh {
        /// The mesh with its topology.
        mesh: Arc<TriMesh>,
        /// Its triangle grid.
        grid: Arc<TriangleGrid>,
        /// Where its triangles came from.
        source: MeshSource,
    },
    /// A generated shape as its exact surfaces (`surfaces = "exact"`; src/geometry/surfaces.rs):
    /// each a contact of its own, keyed by its index in `parts`. Where two surfaces meet (a
    /// lifter's foot on a drum's shell, a bin's wall on its floor) a sphere touches both, as it
    /// touches two faces of a mesh at a concave edge.
    Exact {
        /// The surfaces: a mill's shell, lifters and end walls; a bin's side wall and floor.
        parts: Arc<[Surface]>,
        /// The shape they bound.
        shape: Shape,
    },
}

/// Where a mesh wall's triangles came from.
#[derive(Clone, Debug)]
pub enum MeshSource {
    /// An STL file.
    File(PathBuf),
    /// Generated from a parametric shape of the case.
    Generated {
        /// The shape's checked parameters.
        shape: Shape,
        /// What was generated and why (segment counts, triangle widths; a mill's speed).
        description: String,
    },
}

impl WallGeometry {
    /// A mesh wall from triangles, with its contact grid.
    pub fn mesh(triangles: &[[Vec3; 3]], source: MeshSource) -> Result<WallGeometry, MeshError> {
        let mesh = TriMesh::from_triangles(triangles)?;
        let (lo, hi) = mesh.bounding_box();
        let cell = ((hi - lo).norm() / 64.0).max(1e-9);
        let grid = TriangleGrid::new(&mesh, cell);
        Ok(WallGeometry::Mesh {
            mesh: Arc::new(mesh),
            grid: Arc::new(grid),
            source,
        })
    }

    /// A mill's drum as exact surfaces: the shell, a cylinder of radius R about the axis; each
    /// lifter, a cylinder of radius r_l whose axis is at R_c = √(R² − r_l²) (its half inside
    /// the shell is the lifter's half circle, its other half lies beyond the shell); and the end
    /// walls at ±L/2, facing each other.
    pub fn drum(mill: &Mill) -> WallGeometry {
        let f = mill.frame();
        let half = 0.5 * mill.length;
        let mut parts = vec![Surface::Cylinder {
            point: mill.centre,
            axis: f.w,
            radius: 0.5 * mill.diameter,
            inner: true,
        }];
        parts.extend(
            mill.lifter_centres()
                .into_iter()
                .map(|c| Surface::Cylinder {
                    point: f.at(c[0], c[1], 0.0),
                    axis: f.w,
                    radius: mill.lifter_radius,
                    inner: false,
                }),
        );
        if mill.end_walls {
            parts.push(Surface::Plane {
                point: f.at(0.0, 0.0, -half),
                normal: f.w,
            });
            parts.push(Surface::Plane {
                point: f.at(0.0, 0.0, half),
                normal: -f.w,
            });
        }
        WallGeometry::Exact {
            parts: parts.into(),
            shape: Shape::Mill(mill.clone()),
        }
    }

    /// A cylindrical bin with a circular orifice as exact surfaces: its side wall, the inside of
    /// a cylinder of the bin's radius from the floor to its height, and its floor, the ring
    /// between the orifice's radius and the bin's. `None` for a square section or orifice (no
    /// exact surfaces are written for them).
    pub fn bin(bin: &Bin) -> Option<WallGeometry> {
        if bin.section != Outline::Circle || bin.orifice != Outline::Circle {
            return None;
        }
        let parts = vec![
            Surface::Band {
                point: bin.floor,
                axis: Vec3::z(),
                radius: 0.5 * bin.width,
                height: bin.height,
            },
            Surface::Annulus {
                point: bin.floor,
                normal: Vec3::z(),
                inner: 0.5 * bin.orifice_width,
                outer: 0.5 * bin.width,
            },
        ];
        Some(WallGeometry::Exact {
            parts: parts.into(),
            shape: Shape::Bin(bin.clone()),
        })
    }

    /// A plane or cylinder wall as the surface it is; `None` for the other geometries.
    #[inline]
    fn as_surface(&self) -> Option<Surface> {
        match *self {
            WallGeometry::Plane { point, normal } => Some(Surface::Plane { point, normal }),
            WallGeometry::Cylinder {
                point,
                axis,
                radius,
                inner,
            } => Some(Surface::Cylinder {
                point,
                axis,
                radius,
                inner,
            }),
            _ => None,
        }
    }
}

/// A wall's prescribed motion.
#[derive(Clone, Debug, PartialEq)]
pub enum WallMotion {
    /// Fixed.
    Fixed,
    /// Constant velocity.
    Translate {
        /// m/s.
        velocity: Vec3,
    },
    /// Rotation about the axis through `origin` (unit `axis`) at `omega` rad/s.
    Rotate {
        /// A point on the axis.
        origin: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// rad/s.
        omega: f64,
    },
}

/// Where a wall stands at one time: what [`WallBody::to_body`], [`WallBody::to_world`] and
/// [`WallBody::direction_to_world`] need, computed once. A turning wall's sine and cosine are
/// then taken once a step, not three times for each sphere near it (docs/performance.md, "The
/// mesh walls made cheaper"); each transform is the very arithmetic of [`rotate`], so the
/// results are bitwise the same.
#[derive(Clone, Copy, Debug)]
pub enum Pose {
    /// Where it started.
    Fixed,
    /// Moved by `offset`.
    Moved {
        /// velocity · t, m.
        offset: Vec3,
    },
    /// Turned about the axis through `origin`: by ωt (`forward`, sine and cosine) to the
    /// world, by −ωt (`back`) to the body.
    Turned {
        /// A point on the axis.
        origin: Vec3,
        /// Unit axis.
        axis: Vec3,
        /// sin and cos of ωt.
        forward: (f64, f64),
        /// sin and cos of −ωt.
        back: (f64, f64),
    },
}

/// Rodrigues' formula with the angle's sine and cosine given.
#[inline]
fn rotate_by(v: &Vec3, axis: &Vec3, (s, c): (f64, f64)) -> Vec3 {
    v * c + axis.cross(v) * s + axis * (axis.dot(v) * (1.0 - c))
}

impl Pose {
    /// World point → body frame.
    #[inline]
    pub fn to_body(&self, p: &Vec3) -> Vec3 {
        match self {
            Pose::Fixed => *p,
            Pose::Moved { offset } => p - offset,
            Pose::Turned {
                origin, axis, back, ..
            } => rotate_by(&(p - origin), axis, *back) + origin,
        }
    }

    /// Body-frame point → world.
    #[inline]
    pub fn to_world(&self, p: &Vec3) -> Vec3 {
        match self {
            Pose::Fixed => *p,
            Pose::Moved { offset } => p + offset,
            Pose::Turned {
                origin,
                axis,
                forward,
                ..
            } => rotate_by(&(p - origin), axis, *forward) + origin,
        }
    }

    /// Body-frame direction → world.
    #[inline]
    pub fn direction_to_world(&self, d: &Vec3) -> Vec3 {
        match self {
            Pose::Turned { axis, forward, .. } => rotate_by(d, axis, *forward),
            _ => *d,
        }
    }
}

/// A contact between a sphere and a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WallContact {
    /// Contact point on the wall surface (world frame).
    pub point: Vec3,
    /// Unit vector from the sphere's centre towards the wall (the contact normal `n`).
    pub normal: Vec3,
    /// Overlap δ = r − distance > 0.
    pub overlap: f64,
    /// Which feature of the wall (0 for planes and cylinders; an encoded mesh feature otherwise),
    /// used to carry the tangential spring from step to step.
    pub key: u64,
}

/// A wall of the case.
#[derive(Clone, Debug)]
pub struct WallBody {
    /// Name.
    pub name: String,
    /// Material index.
    pub material: u32,
    /// Shape in the body frame.
    pub geometry: WallGeometry,
    /// Motion.
    pub motion: WallMotion,
    /// The run time from which the wall is gone (a hopper's gate that opens the orifice); it
    /// always takes part in settling.
    pub removed_at: Option<f64>,
}

/// Centroid of spheres (centre, radius) and the largest distance from it to a sphere's far side
/// plus one radius (at least 1 mm): the patch over which planes and cylinders are tessellated for
/// output and for the engines that need them as meshes. One definition, so every engine gets the
/// same surfaces.
pub fn particle_spread<I>(spheres: I) -> (Vec3, f64)
where
    I: Iterator<Item = ([f64; 3], f64)> + Clone,
{
    let n = spheres.clone().count().max(1) as f64;
    let c = spheres
        .clone()
        .fold(Vec3::zeros(), |a, (p, _)| a + Vec3::from(p) / n);
    let e = spheres
        .map(|(p, r)| (Vec3::from(p) - c).norm() + 2.0 * r)
        .fold(0.0, f64::max)
        .max(1e-3);
    (c, e)
}

/// Rotates `v` about the unit `axis` by `angle` (Rodrigues' formula).
pub fn rotate(v: &Vec3, axis: &Vec3, angle: f64) -> Vec3 {
    rotate_by(v, axis, angle.sin_cos())
}

/// A contact found in the body frame (point, normal, overlap), taken to the world at `pose`.
fn world_contact(pose: &Pose, (point, normal, overlap): Hit, key: u64) -> WallContact {
    WallContact {
        point: pose.to_world(&point),
        normal: pose.direction_to_world(&normal),
        overlap,
        key,
    }
}

/// Encodes a mesh feature as a history key.
fn feature_key(f: Feature) -> u64 {
    match f {
        Feature::Face(t) => t as u64,
        Feature::Edge(e) => (1u64 << 32) | e as u64,
        Feature::Vertex(v) => (2u64 << 32) | v as u64,
    }
}

impl WallBody {
    /// A wall.
    pub fn new(name: String, material: u32, geometry: WallGeometry, motion: WallMotion) -> Self {
        WallBody {
            name,
            material,
            geometry,
            motion,
            removed_at: None,
        }
    }

    /// The wall with a mesh's contact grid coarsened, where it is finer, to cells of 2·`reach`,
    /// `reach` being that of the spheres that will query it (radius and skin). The grid made
    /// with the mesh knows nothing of the spheres; a query spans 2·reach, so on cells that
    /// wide it visits at most 2 cells along each axis, 8 in all, where cells of a 64th of the
    /// mesh's diagonal made it visit 64 or more for each sphere at each neighbour build (the
    /// hopper bin: 1.5 mm cells against a 2.4 mm reach), and cells of `reach` 27, most holding
    /// the same few long triangles. The candidates found are the same on any grid.
    pub fn gridded_for(&self, reach: f64) -> WallBody {
        let mut wall = self.clone();
        if let WallGeometry::Mesh { mesh, grid, .. } = &mut wall.geometry {
            if reach.is_finite() && grid.cell_size() < 2.0 * reach {
                *grid = Arc::new(TriangleGrid::new(mesh, 2.0 * reach));
            }
        }
        wall
    }

    /// Whether the wall is gone at run time t.
    pub fn removed_by(&self, t: f64) -> bool {
        self.removed_at.is_some_and(|r| t >= r)
    }

    /// The first step k whose time k·dt the wall is gone at ([`WallBody::removed_by`]): forces
    /// at the end of step k and later are without it. `None` for a wall that stays.
    pub fn removal_step(&self, dt: f64) -> Option<u64> {
        let r = self.removed_at?;
        let mut k = (r / dt).ceil().max(0.0) as u64;
        // The same product k·dt the native engine compares, whatever the division rounded to.
        while k > 0 && self.removed_by((k - 1) as f64 * dt) {
            k -= 1;
        }
        while !self.removed_by(k as f64 * dt) {
            k += 1;
        }
        Some(k)
    }

    /// The parametric shape the wall was generated from (a bin, funnel, plate or mill), if any.
    pub fn shape(&self) -> Option<&Shape> {
        match &self.geometry {
            WallGeometry::Mesh {
                source: MeshSource::Generated { shape, .. },
                ..
            } => Some(shape),
            WallGeometry::Exact { shape, .. } => Some(shape),
            _ => None,
        }
    }

    /// Whether a particle that slides off one feature of this wall onto its neighbour keeps
    /// its spring (a mesh's faces, edges and vertices are one surface); exact surfaces are each
    /// a contact of their own.
    pub fn carries_springs_across_features(&self) -> bool {
        matches!(self.geometry, WallGeometry::Mesh { .. })
    }

    /// Where the wall stands at time t.
    pub fn pose(&self, t: f64) -> Pose {
        match &self.motion {
            WallMotion::Fixed => Pose::Fixed,
            WallMotion::Translate { velocity } => Pose::Moved {
                offset: velocity * t,
            },
            WallMotion::Rotate {
                origin,
                axis,
                omega,
            } => Pose::Turned {
                origin: *origin,
                axis: *axis,
                forward: (omega * t).sin_cos(),
                back: (-omega * t).sin_cos(),
            },
        }
    }

    /// World point → body frame at time t.
    pub fn to_body(&self, t: f64, p: &Vec3) -> Vec3 {
        self.pose(t).to_body(p)
    }

    /// Body-frame point → world at time t.
    pub fn to_world(&self, t: f64, p: &Vec3) -> Vec3 {
        self.pose(t).to_world(p)
    }

    /// Body-frame direction → world at time t.
    pub fn direction_to_world(&self, t: f64, d: &Vec3) -> Vec3 {
        self.pose(t).direction_to_world(d)
    }

    /// Velocity of the wall's surface at world point p.
    pub fn surface_velocity(&self, p: &Vec3) -> Vec3 {
        match &self.motion {
            WallMotion::Fixed => Vec3::zeros(),
            WallMotion::Translate { velocity } => *velocity,
            WallMotion::Rotate {
                origin,
                axis,
                omega,
            } => (axis * *omega).cross(&(p - origin)),
        }
    }

    /// An upper bound of the wall's surface speed where particles within `reach` of any of the
    /// given centres can touch it (used for the neighbour-list rebuild criterion).
    pub fn surface_speed_bound<'a>(
        &self,
        centres: impl Iterator<Item = &'a [f64; 3]>,
        reach: f64,
    ) -> f64 {
        match &self.motion {
            WallMotion::Fixed => 0.0,
            WallMotion::Translate { velocity } => velocity.norm(),
            WallMotion::Rotate {
                origin,
                axis,
                omega,
            } => {
                let rmax = centres
                    .map(|c| {
                        let d = Vec3::new(c[0], c[1], c[2]) - origin;
                        (d - axis * axis.dot(&d)).norm()
                    })
                    .fold(0.0, f64::max);
                omega.abs() * (rmax + reach)
            }
        }
    }

    /// The largest surface speed the initial particles can meet (for the time-step report).
    pub fn max_surface_speed(&self, spheres: &[InitialSphere]) -> f64 {
        let reach = spheres.iter().map(|s| s.radius).fold(0.0, f64::max);
        self.surface_speed_bound(spheres.iter().map(|s| &s.position), reach)
    }

    /// Whether a sphere centre (world) lies within `reach` of the wall at time t; for a mesh,
    /// fills `triangles` with the triangles within reach.
    pub fn candidates(&self, t: f64, centre: &Vec3, reach: f64, triangles: &mut Vec<u32>) -> bool {
        triangles.clear();
        let c = self.to_body(t, centre);
        match &self.geometry {
            WallGeometry::Mesh { mesh, grid, .. } => {
                grid.query(mesh, &c, reach, triangles);
                !triangles.is_empty()
            }
            WallGeometry::Exact { parts, .. } => parts.iter().any(|p| p.within(&c, reach)),
            primitive => primitive.as_surface().is_some_and(|s| s.within(&c, reach)),
        }
    }

    /// The contacts of a sphere with this wall at time t (world frame). For a mesh, only the
    /// `triangles` given are tested (from [`WallBody::candidates`]). `scratch` is reused storage.
    pub fn contacts(
        &self,
        t: f64,
        centre: &Vec3,
        radius: f64,
        triangles: &[u32],
        scratch: &mut Vec<MeshContact>,
        out: &mut Vec<WallContact>,
    ) {
        self.contacts_at(&self.pose(t), centre, radius, triangles, scratch, out);
    }

    /// [`WallBody::contacts`] with the wall at `pose` ([`WallBody::pose`]).
    pub fn contacts_at(
        &self,
        pose: &Pose,
        centre: &Vec3,
        radius: f64,
        triangles: &[u32],
        scratch: &mut Vec<MeshContact>,
        out: &mut Vec<WallContact>,
    ) {
        out.clear();
        let c = pose.to_body(centre);
        match &self.geometry {
            WallGeometry::Mesh { mesh, .. } => {
                sphere_mesh_contacts(mesh, &c, radius, triangles, scratch);
                for m in scratch.iter() {
                    out.push(WallContact {
                        point: pose.to_world(&m.point),
                        normal: -pose.direction_to_world(&m.normal),
                        overlap: radius - m.distance,
                        key: feature_key(m.feature),
                    });
                }
            }
            WallGeometry::Exact { parts, .. } => {
                for (k, part) in parts.iter().enumerate() {
                    if let Some(hit) = part.contact(&c, radius) {
                        out.push(world_contact(pose, hit, k as u64));
                    }
                }
            }
            primitive => {
                if let Some(hit) = primitive.as_surface().and_then(|s| s.contact(&c, radius)) {
                    out.push(world_contact(pose, hit, 0));
                }
            }
        }
    }

    /// Contacts tested against the whole wall (every triangle of a mesh): for input checks.
    pub fn contacts_brute(&self, t: f64, centre: &Vec3, radius: f64, out: &mut Vec<WallContact>) {
        let mut tris = Vec::new();
        let mut scratch = Vec::new();
        if self.candidates(t, centre, radius, &mut tris) {
            self.contacts(t, centre, radius, &tris, &mut scratch, out);
        } else {
            out.clear();
        }
    }

    /// Distance from a point to the wall surface (planes: signed, negative behind the plane),
    /// the smallest over the wall's contacts within `reach`; `None` beyond reach.
    pub fn distance(&self, t: f64, centre: &Vec3, reach: f64) -> Option<f64> {
        let mut out = Vec::new();
        self.contacts_brute(t, centre, reach, &mut out);
        out.iter().map(|c| reach - c.overlap).reduce(f64::min)
    }

    /// The wall's triangles in the world frame at time t, for output (planes and cylinders are
    /// tessellated over `extent` around `centre`).
    pub fn surface_triangles(&self, t: f64, centre: &Vec3, extent: f64) -> Vec<[Vec3; 3]> {
        let body: Vec<[Vec3; 3]> = match &self.geometry {
            WallGeometry::Mesh { mesh, .. } => mesh.to_triangles(),
            // Drawn as the mesh of `surfaces = "mesh"`.
            WallGeometry::Exact { shape, .. } => shape.tessellate(None).triangles,
            WallGeometry::Plane { point, normal } => {
                let a = if normal.x.abs() < 0.9 {
                    Vec3::x()
                } else {
                    Vec3::y()
                };
                let u = normal.cross(&a).normalize() * extent;
                let v = normal.cross(&u);
                let o = point + (self.to_body(t, centre) - point)
                    - normal * normal.dot(&(self.to_body(t, centre) - point));
                vec![
                    [o - u - v, o + u - v, o + u + v],
                    [o - u - v, o + u + v, o - u + v],
                ]
            }
            WallGeometry::Cylinder {
                point,
                axis,
                radius,
                ..
            } => {
                let a = if axis.x.abs() < 0.9 {
                    Vec3::x()
                } else {
                    Vec3::y()
                };
                let u = axis.cross(&a).normalize();
                let v = axis.cross(&u);
                let c = self.to_body(t, centre);
                let mid = point + axis * axis.dot(&(c - point));
                let segments = 48;
                let mut tris = Vec::new();
                for k in 0..segments {
                    let t0 = k as f64 / segments as f64 * std::f64::consts::TAU;
                    let t1 = (k + 1) as f64 / segments as f64 * std::f64::consts::TAU;
                    let p0 = (u * t0.cos() + v * t0.sin()) * *radius;
                    let p1 = (u * t1.cos() + v * t1.sin()) * *radius;
                    let lo = mid - axis * extent;
                    let hi = mid + axis * extent;
                    tris.push([lo + p0, lo + p1, hi + p1]);
                    tris.push([lo + p0, hi + p1, hi + p0]);
                }
                tris
            }
        };
        body.iter()
            .map(|tr| [0, 1, 2].map(|k| self.to_world(t, &tr[k])))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn plane(motion: WallMotion) -> WallBody {
        WallBody::new(
            "floor".into(),
            0,
            WallGeometry::Plane {
                point: Vec3::zeros(),
                normal: Vec3::z(),
            },
            motion,
        )
    }

    #[test]
    fn a_coarser_grid_finds_the_same_candidates() {
        // Tall strips, as a bin's side: each spans many cells of the mesh's own grid.
        let v = Vec3::new;
        let tris: Vec<[Vec3; 3]> = (0..8)
            .flat_map(|k| {
                let (x0, x1) = (k as f64 * 0.01, (k + 1) as f64 * 0.01);
                [
                    [v(x0, 0.0, 0.0), v(x1, 0.0, 0.0), v(x1, 0.0, 0.2)],
                    [v(x0, 0.0, 0.0), v(x1, 0.0, 0.2), v(x0, 0.0, 0.2)],
                ]
            })
            .collect();
        let source = MeshSource::File(PathBuf::from("strips.stl"));
        let fine = WallBody::new(
            "strips".into(),
            0,
            WallGeometry::mesh(&tris, source).expect("a valid mesh"),
            WallMotion::Fixed,
        );
        let reach = 0.012;
        let coarse = fine.gridded_for(reach);
        let cell = |w: &WallBody| match &w.geometry {
            WallGeometry::Mesh { grid, .. } => grid.cell_size(),
            _ => unreachable!("a mesh wall"),
        };
        assert!(cell(&fine) < reach && cell(&coarse) >= 2.0 * reach);
        // A grid already coarser is kept.
        assert_eq!(cell(&coarse.gridded_for(0.5 * reach)), cell(&coarse));
        let (mut a, mut b, mut hits) = (Vec::new(), Vec::new(), 0);
        for k in 0..400 {
            let f = k as f64;
            let c = v(
                0.09 * (0.37 * f).sin().abs(),
                0.02 * (0.61 * f).cos(),
                0.2 * (0.13 * f).sin().abs(),
            );
            let hit = fine.candidates(0.0, &c, reach, &mut a);
            assert_eq!(hit, coarse.candidates(0.0, &c, reach, &mut b));
            assert_eq!(a, b, "centre {c:?}");
            hits += usize::from(hit);
        }
        assert!(hits > 100, "{hits} of 400 centres within reach");
    }

    #[test]
    fn plane_contact_normal_points_into_the_wall() {
        let w = plane(WallMotion::Fixed);
        let mut out = Vec::new();
        w.contacts_brute(0.0, &Vec3::new(0.0, 0.0, 0.9), 1.0, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].overlap - 0.1).abs() < 1e-15);
        assert_eq!(out[0].normal, -Vec3::z());
    }

    #[test]
    fn inner_cylinder_contact() {
        let w = WallBody::new(
            "drum".into(),
            0,
            WallGeometry::Cylinder {
                point: Vec3::zeros(),
                axis: Vec3::z(),
                radius: 1.0,
                inner: true,
            },
            WallMotion::Fixed,
        );
        let mut out = Vec::new();
        w.contacts_brute(0.0, &Vec3::new(0.95, 0.0, 3.0), 0.1, &mut out);
        assert_eq!(out.len(), 1);
        assert!((out[0].overlap - 0.05).abs() < 1e-12);
        assert!((out[0].normal - Vec3::x()).norm() < 1e-15);
    }

    #[test]
    fn rotating_wall_round_trip_and_surface_speed() {
        let w = plane(WallMotion::Rotate {
            origin: Vec3::new(1.0, 0.0, 0.0),
            axis: Vec3::z(),
            omega: 2.0,
        });
        let p = Vec3::new(0.3, -0.2, 0.5);
        let back = w.to_world(0.7, &w.to_body(0.7, &p));
        assert!((back - p).norm() < 1e-15);
        let v = w.surface_velocity(&Vec3::new(2.0, 0.0, 0.0));
        assert!((v - Vec3::new(0.0, 2.0, 0.0)).norm() < 1e-15);
    }

    /// mill_quick's drum (D = 0.15 m, L = 0.04 m, 6 lifters of 10 mm) as exact surfaces.
    fn drum() -> WallBody {
        let mill = Mill::new(
            Vec3::zeros(),
            Vec3::y(),
            0.15,
            0.04,
            true,
            6,
            0.01,
            0.75,
            Vec3::new(0.0, 0.0, -9.81),
            0.008,
        )
        .unwrap();
        let motion = WallMotion::Rotate {
            origin: Vec3::zeros(),
            axis: Vec3::y(),
            omega: mill.omega,
        };
        WallBody::new("mill".into(), 0, WallGeometry::drum(&mill), motion)
    }

    #[test]
    fn a_drum_is_its_shell_lifters_and_end_walls() {
        let w = drum();
        let WallGeometry::Exact { parts, .. } = &w.geometry else {
            unreachable!()
        };
        assert_eq!(parts.len(), 1 + 6 + 2);
        let mut out = Vec::new();
        // Against the shell between two lifters (at 30°, halfway from lifter 0 to lifter 1;
        // the frame's u is x and v = y × x = −z), 1 mm inside its circle.
        let (s, c) = (PI / 6.0).sin_cos();
        let at = |rho: f64, y: f64| Vec3::new(rho * c, y, -rho * s);
        w.contacts_brute(0.0, &at(0.075 - 0.003, 0.0), 0.004, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].key, 0);
        assert!((out[0].overlap - 0.001).abs() < 1e-15);
        assert!((out[0].normal - at(1.0, 0.0)).norm() < 1e-15);
        // In the corner of the shell and an end wall: two contacts.
        w.contacts_brute(0.0, &at(0.075 - 0.003, 0.017), 0.004, &mut out);
        let keys: Vec<u64> = out.iter().map(|c| c.key).collect();
        assert_eq!(keys, [0, 8]);
        assert!((out[1].overlap - 0.001).abs() < 1e-15);
        // On lifter 0's crest (on u, its axis at R_c), turned with the drum by a quarter turn.
        let rc = (0.075f64.powi(2) - 0.01f64.powi(2)).sqrt();
        let crest = Vec3::new(rc - 0.01 - 0.003, 0.0, 0.0);
        let t = 0.5 * PI / drum_omega(&w);
        let p = w.to_world(t, &crest);
        w.contacts_brute(t, &p, 0.004, &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].key, 1);
        assert!((out[0].overlap - 0.001).abs() < 1e-15);
        assert!((out[0].normal - w.direction_to_world(t, &Vec3::x())).norm() < 1e-15);
        // The drum's free space is the mill's: a sphere the mill says fits touches nothing.
        let WallGeometry::Exact {
            shape: Shape::Mill(m),
            ..
        } = &w.geometry
        else {
            unreachable!()
        };
        for k in 0..400 {
            let a = 0.05 * k as f64;
            let q = at(0.03 + 0.04 * (0.37 * k as f64).sin().abs(), 0.015 * a.cos());
            let q = Vec3::new(
                q.x * a.cos() - q.z * a.sin(),
                q.y,
                q.x * a.sin() + q.z * a.cos(),
            );
            w.contacts_brute(0.0, &q, 0.004, &mut out);
            assert_eq!(m.contains(&q, 0.004), out.is_empty(), "at {q:?}: {out:?}");
        }
        assert!(!w.carries_springs_across_features());
    }

    fn drum_omega(w: &WallBody) -> f64 {
        match w.motion {
            WallMotion::Rotate { omega, .. } => omega,
            _ => unreachable!(),
        }
    }
}
