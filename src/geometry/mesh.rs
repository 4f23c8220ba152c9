//! Triangle meshes for walls: welded vertices and edge topology ([`TriMesh`]),
//! a uniform grid for finding the triangles near a point ([`TriangleGrid`]),
//! and the sphere–mesh contact routine ([`sphere_mesh_contacts`]).
//!
//! The contact routine's job is to report exactly one contact per physical
//! surface a sphere touches, even when that surface is made of several
//! triangles. Naively every triangle within reach yields a contact, so a
//! sphere resting on the shared edge of two coplanar triangles would be pushed
//! twice as hard as on the middle of a face. The topology built here (which
//! triangles share each edge and vertex) is what lets the contact routine
//! recognise such duplicates.

use std::collections::HashMap;

use nalgebra::Vector3;

use super::triangle::{closest_point_with_sizes, FaceInterior, TriFeature, TriangleSizes};

type Vec3 = Vector3<f64>;

/// Vertices closer than this fraction of the bounding-box diagonal are welded
/// into one. STL files store every triangle's corners separately, written with
/// limited precision, so coincident corners rarely compare exactly equal.
const WELD_REL_TOL: f64 = 1e-9;

/// Relative tolerance (fraction of the edge length) under which a closest
/// point on an edge is taken to be the edge's end vertex, and two closest
/// points on the same edge are taken to be the same point.
///
/// It is much larger than the snapping tolerance of
/// [`closest_point_on_triangle`](super::triangle::closest_point_on_triangle) so that triangles of different sizes sharing
/// an edge still agree on whether a point is at the vertex.
const FEATURE_REL_TOL: f64 = 1e-9;

/// Triangles with twice their area below this fraction of the squared longest
/// edge are rejected as degenerate (zero-area or collinear to rounding).
const DEGENERATE_REL_TOL: f64 = 1e-12;

/// Bound on the rounding of a face's plane distance `(centre − a)·n` for a triangle in no axis
/// plane, in units of `f64::EPSILON` × the largest coordinate magnitude M: each coordinate of
/// `centre − a` is rounded by up to ε·M, and the normal's direction by a few ε, which moves the
/// plane by that angle times |centre − a| ≤ √3·M.
const PLANE_ROUNDING_ULPS: f64 = 8.0;

/// Most grid cells along one axis of a [`TriangleGrid`].
const GRID_MAX_CELLS_PER_AXIS: usize = 256;

/// Most grid cells in total in a [`TriangleGrid`]; with the per-axis cap this
/// keeps the cell offsets table at a few tens of megabytes at most.
const GRID_MAX_CELLS_TOTAL: usize = 1 << 22;

/// Errors found while building a [`TriMesh`].
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum MeshError {
    /// The mesh has no triangles.
    #[error("the mesh has no triangles")]
    Empty,
    /// A vertex coordinate is NaN or infinite.
    #[error(
        "triangle {triangle} has a non-finite coordinate (NaN or infinity) at corner {corner}"
    )]
    NonFiniteVertex {
        /// Index of the triangle in the input.
        triangle: usize,
        /// Corner (0, 1 or 2) of that triangle.
        corner: usize,
    },
    /// A triangle has zero area (coincident or collinear corners, possibly
    /// after welding nearby vertices).
    #[error("triangle {triangle} is degenerate (zero area)")]
    DegenerateTriangle {
        /// Index of the triangle in the input.
        triangle: usize,
    },
    /// The mesh is too large to index with 32-bit ids.
    #[error("the mesh has too many triangles or vertices ({count}) for 32-bit indices")]
    TooLarge {
        /// The count that overflowed.
        count: usize,
    },
}

/// A triangle mesh with welded vertices and edge/vertex adjacency.
///
/// All indices are `u32` to halve the memory of large meshes. Triangle `t` has
/// corners `triangles[t]`; its local edge `k` joins corners `k` and
/// `(k + 1) % 3` and is global edge `triangle_edges[t][k]`, matching
/// [`TriFeature`].
#[derive(Clone, Debug)]
pub struct TriMesh {
    /// Welded vertex positions.
    pub vertices: Vec<Vec3>,
    /// Corners of each triangle (indices into `vertices`), in input order.
    pub triangles: Vec<[u32; 3]>,
    /// Unique undirected edges as vertex indices, smaller index first, in order
    /// of first appearance.
    pub edges: Vec<[u32; 2]>,
    /// Global edge id of local edge `k` of each triangle.
    pub triangle_edges: Vec<[u32; 3]>,
    /// Triangles adjacent to each edge, ascending. Two for an interior edge of
    /// a manifold mesh, one for a boundary edge, more for a non-manifold edge.
    pub edge_triangles: Vec<Vec<u32>>,
    /// Triangles using each vertex, ascending.
    pub vertex_triangles: Vec<Vec<u32>>,
    /// Unit face normal of each triangle, from its corner order (right-hand
    /// rule).
    pub normals: Vec<Vec3>,
    /// Each triangle's edge lengths, area and corner magnitude, kept so that the closest-point
    /// test (at every step, for every candidate of every sphere near the mesh) does not take
    /// four square roots anew.
    sizes: Vec<TriangleSizes>,
    /// Each triangle's shortcut for a point over the middle of its face, which settles most
    /// closest points of a sphere resting on a mesh wall.
    interiors: Vec<FaceInterior>,
}

/// Index of a welding-grid cell.
type CellKey = (i64, i64, i64);

fn cell_key(p: &Vec3, cell: f64) -> CellKey {
    // `as` saturates on overflow, so far-away points cannot panic; they just
    // share an extreme cell, which only costs time.
    (
        (p.x / cell).floor() as i64,
        (p.y / cell).floor() as i64,
        (p.z / cell).floor() as i64,
    )
}

fn to_u32(n: usize) -> Result<u32, MeshError> {
    u32::try_from(n).map_err(|_| MeshError::TooLarge { count: n })
}

/// Checks a triangle soup before welding: not empty, countable in 32 bits, every coordinate
/// finite and no triangle of zero area.
fn check_soup(tris: &[[Vec3; 3]]) -> Result<(), MeshError> {
    if tris.is_empty() {
        return Err(MeshError::Empty);
    }
    to_u32(tris.len())?;
    for (t, tri) in tris.iter().enumerate() {
        for (corner, p) in tri.iter().enumerate() {
            if !p.iter().all(|x| x.is_finite()) {
                return Err(MeshError::NonFiniteVertex {
                    triangle: t,
                    corner,
                });
            }
        }
    }
    // Reject zero-area input triangles before welding so the error names
    // the real culprit, and so a zero bounding box cannot reach the grid.
    for (t, tri) in tris.iter().enumerate() {
        if is_degenerate(&tri[0], &tri[1], &tri[2]) {
            return Err(MeshError::DegenerateTriangle { triangle: t });
        }
    }
    Ok(())
}

/// Welds corners closer than [`WELD_REL_TOL`] × the bounding-box diagonal into one vertex: the
/// welded vertices, and each triangle's corners as indices into them, in input order.
fn weld(tris: &[[Vec3; 3]]) -> Result<(Vec<Vec3>, Vec<[u32; 3]>), MeshError> {
    let (lo, hi) = bbox(tris.iter().flatten());
    let tol = WELD_REL_TOL * (hi - lo).norm();
    // A non-degenerate triangle exists, so the diagonal and `tol` are > 0.
    // Cells of size `tol` mean any vertex within `tol` lies in one of the
    // 27 cells around the query point.
    let tol2 = tol * tol;
    let mut grid: HashMap<CellKey, Vec<u32>> = HashMap::new();
    let mut vertices: Vec<Vec3> = Vec::new();
    let mut triangles: Vec<[u32; 3]> = Vec::with_capacity(tris.len());
    for (t, tri) in tris.iter().enumerate() {
        let mut ids = [0u32; 3];
        for (k, p) in tri.iter().enumerate() {
            let key = cell_key(p, tol);
            ids[k] = match weld_target(&grid, &vertices, key, p, tol2) {
                Some(vi) => vi,
                None => {
                    let vi = to_u32(vertices.len())?;
                    vertices.push(*p);
                    grid.entry(key).or_default().push(vi);
                    vi
                }
            };
        }
        if ids[0] == ids[1] || ids[1] == ids[2] || ids[2] == ids[0] {
            // Two corners closer than the weld tolerance: a sliver that
            // would otherwise become a zero-area triangle in the mesh.
            return Err(MeshError::DegenerateTriangle { triangle: t });
        }
        triangles.push(ids);
    }
    Ok((vertices, triangles))
}

/// The vertex that corner `p` (in welding cell `key`) is welded onto: the first earlier vertex
/// within the weld tolerance (`tol2` its square) in the 27 cells around `key`, if any.
fn weld_target(
    grid: &HashMap<CellKey, Vec<u32>>,
    vertices: &[Vec3],
    key: CellKey,
    p: &Vec3,
    tol2: f64,
) -> Option<u32> {
    // Greedy welding onto the first earlier vertex within `tol`:
    // deterministic, and the nearest match is irrelevant at this
    // tolerance.
    for dx in -1..=1i64 {
        for dy in -1..=1i64 {
            for dz in -1..=1i64 {
                let nk = (
                    key.0.saturating_add(dx),
                    key.1.saturating_add(dy),
                    key.2.saturating_add(dz),
                );
                if let Some(list) = grid.get(&nk) {
                    for &vi in list {
                        if (vertices[vi as usize] - p).norm_squared() <= tol2 {
                            return Some(vi);
                        }
                    }
                }
            }
        }
    }
    None
}

impl TriMesh {
    /// Builds a mesh from a triangle soup (for example the output of
    /// [`super::stl::read_stl`]).
    ///
    /// Corners closer than `1e-9 ×` the bounding-box diagonal are welded into
    /// one vertex (a hash grid keeps this linear in the number of corners),
    /// then the edge and vertex adjacency is built.
    ///
    /// # Errors
    /// [`MeshError::Empty`] for no triangles, [`MeshError::NonFiniteVertex`] for
    /// a NaN/infinite coordinate, [`MeshError::DegenerateTriangle`] for a
    /// zero-area triangle (also after welding), [`MeshError::TooLarge`] beyond
    /// 32-bit indices.
    pub fn from_triangles(tris: &[[Vec3; 3]]) -> Result<TriMesh, MeshError> {
        check_soup(tris)?;
        let (vertices, triangles) = weld(tris)?;
        TriMesh::with_topology(vertices, triangles)
    }

    /// The mesh of welded `vertices` and `triangles` with its edges, edge and vertex adjacency
    /// and unit face normals.
    fn with_topology(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> Result<TriMesh, MeshError> {
        let mut edge_map: HashMap<(u32, u32), u32> = HashMap::new();
        let mut edges: Vec<[u32; 2]> = Vec::new();
        let mut edge_triangles: Vec<Vec<u32>> = Vec::new();
        let mut triangle_edges: Vec<[u32; 3]> = Vec::with_capacity(triangles.len());
        let mut vertex_triangles: Vec<Vec<u32>> = vec![Vec::new(); vertices.len()];
        let mut normals: Vec<Vec3> = Vec::with_capacity(triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            // `t` fits in u32: the triangle count was checked by `check_soup`.
            let tid = t as u32;
            let mut te = [0u32; 3];
            for k in 0..3 {
                let (i, j) = (tri[k], tri[(k + 1) % 3]);
                let key = (i.min(j), i.max(j));
                let e = match edge_map.get(&key) {
                    Some(&e) => e,
                    None => {
                        let e = to_u32(edges.len())?;
                        edge_map.insert(key, e);
                        edges.push([key.0, key.1]);
                        edge_triangles.push(Vec::new());
                        e
                    }
                };
                te[k] = e;
                let list = &mut edge_triangles[e as usize];
                // A triangle cannot use the same edge twice (corners are
                // distinct), but guard anyway so the lists stay sets.
                if list.last() != Some(&tid) {
                    list.push(tid);
                }
                vertex_triangles[tri[k] as usize].push(tid);
            }
            triangle_edges.push(te);
            let [a, b, c] = tri.map(|i| vertices[i as usize]);
            let n = (b - a).cross(&(c - a));
            let len = n.norm();
            if len.is_nan() || len <= 0.0 {
                return Err(MeshError::DegenerateTriangle { triangle: t });
            }
            normals.push(n / len);
        }
        let sizes: Vec<TriangleSizes> = triangles
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| vertices[i as usize]);
                TriangleSizes::of(&a, &b, &c)
            })
            .collect();
        let interiors = triangles
            .iter()
            .zip(sizes.iter().zip(&normals))
            .map(|(tri, (sizes, n))| {
                let [a, b, c] = tri.map(|i| vertices[i as usize]);
                FaceInterior::of(&a, &b, &c, n, sizes)
            })
            .collect();
        Ok(TriMesh {
            vertices,
            triangles,
            edges,
            triangle_edges,
            edge_triangles,
            vertex_triangles,
            normals,
            sizes,
            interiors,
        })
    }

    /// The mesh as a triangle soup (three positions per triangle), e.g. for
    /// [`super::stl::write_stl_ascii`].
    pub fn to_triangles(&self) -> Vec<[Vec3; 3]> {
        self.triangles
            .iter()
            .map(|t| t.map(|i| self.vertices[i as usize]))
            .collect()
    }

    /// Axis-aligned bounding box `(min, max)` of the vertices.
    pub fn bounding_box(&self) -> (Vec3, Vec3) {
        bbox(self.vertices.iter())
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Whether the mesh has no triangles (never true for a mesh built by
    /// [`TriMesh::from_triangles`]).
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// Corner positions of triangle `t`, or `None` if out of range.
    pub fn triangle(&self, t: u32) -> Option<[Vec3; 3]> {
        let tri = self.triangles.get(t as usize)?;
        Some(tri.map(|i| self.vertices[i as usize]))
    }

    /// The largest error, m, with which [`sphere_mesh_contacts`] may compute a sphere's distance
    /// to a face's plane (a sphere near the coordinates' origin). A face in an axis plane (its
    /// corners share one coordinate exactly) has an exact unit normal, so only the one
    /// subtraction of that coordinate rounds, however far its corners reach; any other face
    /// carries about [`PLANE_ROUNDING_ULPS`]·ε of its corners' magnitude: 2 mm at 1e12 m.
    pub fn face_distance_rounding(&self) -> f64 {
        self.triangles
            .iter()
            .map(|tri| {
                let [a, b, c] = tri.map(|i| self.vertices[i as usize]);
                match (0..3).find(|&k| a[k] == b[k] && b[k] == c[k]) {
                    Some(k) => f64::EPSILON * a[k].abs(),
                    None => {
                        PLANE_ROUNDING_ULPS * f64::EPSILON * a.amax().max(b.amax()).max(c.amax())
                    }
                }
            })
            .fold(0.0, f64::max)
    }

    /// Smallest altitude over all triangles.
    ///
    /// A triangle narrower than a particle can let the particle see mostly its
    /// edges, so callers warn when this is below the particle diameter.
    pub fn min_triangle_width(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| triangle_width(&t.map(|i| self.vertices[i as usize])))
            .fold(f64::INFINITY, f64::min)
    }

    /// Whether `p` is surely `reach` or more from triangle `t` because it is that far from the
    /// triangle's plane: no point of the triangle is nearer than its plane. The test costs one
    /// dot product where the closest point costs a dozen, and it settles most candidates of a
    /// sphere beside a mesh wall. The margin, twice the bound of the plane distance's rounding
    /// ([`PLANE_ROUNDING_ULPS`]), covers the rounding of the distance the closest point would
    /// give as well, so no triangle that test would have kept is dropped. `false` for an
    /// out-of-range `t` (the closest point rejects it). `pm` is `p.amax()`, taken once for
    /// all the candidates of a sphere (here and in the two functions below).
    #[inline]
    fn beyond_plane(&self, t: u32, p: &Vec3, pm: f64, reach: f64) -> bool {
        let (Some(tri), Some(sizes)) = (self.triangles.get(t as usize), self.sizes.get(t as usize))
        else {
            return false;
        };
        let a = self.vertices[tri[0] as usize];
        let s = (p - a).dot(&self.normals[t as usize]);
        let rounding = 2.0 * PLANE_ROUNDING_ULPS * f64::EPSILON * pm.max(sizes.corner_max);
        s.abs() >= reach + rounding
    }

    /// Whether `p` is surely `reach` or more from triangle `t` because its projection lies
    /// outside an edge ([`FaceInterior::beyond`]): most candidates beside a sphere that rests
    /// on a neighbouring triangle of the same surface. `false` for an out-of-range `t`.
    #[inline]
    fn beyond_edges(&self, t: u32, p: &Vec3, pm: f64, reach: f64) -> bool {
        let (Some(tri), Some(sizes)) = (self.triangles.get(t as usize), self.sizes.get(t as usize))
        else {
            return false;
        };
        let [a, b, c] = tri.map(|i| self.vertices[i as usize]);
        let (n, m) = (&self.normals[t as usize], pm.max(sizes.corner_max));
        self.interiors[t as usize].beyond(p, [&a, &b, &c], n, m, reach)
    }

    /// Closest point of triangle `t` to `p` with its feature mapped to global
    /// ids, canonicalised so that every triangle sharing an edge or vertex
    /// reports it identically: a point on an edge within
    /// [`FEATURE_REL_TOL`] of an end is that end vertex, and edge/vertex
    /// points are recomputed from the edge/vertex alone, not the triangle. A face's point
    /// is `p`'s projection on its plane where the shortcut ([`FaceInterior`]) settles it, else
    /// the region tests' (the two agree to rounding; the contact routine takes a face's point
    /// and distance from its plane either way).
    fn closest_feature(&self, t: u32, p: &Vec3, pm: f64) -> Option<(Vec3, Feature)> {
        let tri = self.triangles.get(t as usize)?;
        let te = self.triangle_edges.get(t as usize)?;
        let [a, b, c] = tri.map(|i| self.vertices[i as usize]);
        let sizes = &self.sizes[t as usize];
        let magnitude = pm.max(sizes.corner_max);
        let n = &self.normals[t as usize];
        if let Some(q) = self.interiors[t as usize].inside(p, [&a, &b, &c], n, magnitude) {
            return Some((q, Feature::Face(t)));
        }
        let (q, f) = closest_point_with_sizes(p, &a, &b, &c, sizes);
        Some(match f {
            TriFeature::Face => (q, Feature::Face(t)),
            TriFeature::Vertex(k) => {
                let v = tri[usize::from(k)];
                (self.vertices[v as usize], Feature::Vertex(v))
            }
            TriFeature::Edge(k) => self.canonical_edge_point(te[usize::from(k)], p),
        })
    }

    /// Closest point to `p` on edge `e`, computed from the edge's vertices in
    /// their stored order (so independent of which triangle asked), and
    /// reported as an end vertex when within tolerance of it.
    fn canonical_edge_point(&self, e: u32, p: &Vec3) -> (Vec3, Feature) {
        let [i, j] = self.edges[e as usize];
        let p0 = self.vertices[i as usize];
        let p1 = self.vertices[j as usize];
        let d = p1 - p0;
        let len2 = d.norm_squared();
        let t = ((p - p0).dot(&d) / len2).clamp(0.0, 1.0);
        let len = len2.sqrt();
        let tol = self.feature_tol(len, p);
        if t * len <= tol {
            (p0, Feature::Vertex(i))
        } else if (1.0 - t) * len <= tol {
            (p1, Feature::Vertex(j))
        } else {
            (p0 + d * t, Feature::Edge(e))
        }
    }

    /// Tolerance for "same point on an edge of length `len`", near point `p`:
    /// relative to the edge, plus rounding of the coordinates' magnitude.
    fn feature_tol(&self, len: f64, p: &Vec3) -> f64 {
        FEATURE_REL_TOL * len + 1024.0 * f64::EPSILON * p.amax()
    }

    /// Whether every triangle adjacent to edge `e` has its closest point to `p`
    /// on that edge: the local-minimum test of [`sphere_mesh_contacts`]. Triangle `asker`
    /// found it there, so it is not asked again.
    fn edge_is_local_minimum(&self, e: u32, q: &Vec3, p: &Vec3, asker: u32) -> bool {
        let pm = p.amax();
        let [i, j] = self.edges[e as usize];
        let tol = self.feature_tol(
            (self.vertices[j as usize] - self.vertices[i as usize]).norm(),
            p,
        );
        self.edge_triangles[e as usize]
            .iter()
            .filter(|&&t| t != asker)
            .all(|&t| match self.closest_feature(t, p, pm) {
                Some((_, Feature::Edge(e2))) => e2 == e,
                // Rounding may put a neighbour's answer on an end vertex of
                // the same edge; accept it if it is the same point.
                Some((q2, Feature::Vertex(v))) => (v == i || v == j) && (q2 - q).norm() <= tol,
                _ => false,
            })
    }

    /// Whether every triangle using vertex `v` has its closest point to `p` at
    /// that vertex (triangle `asker` found it there).
    fn vertex_is_local_minimum(&self, v: u32, p: &Vec3, asker: u32) -> bool {
        let pm = p.amax();
        self.vertex_triangles[v as usize]
            .iter()
            .filter(|&&t| t != asker)
            .all(|&t| matches!(self.closest_feature(t, p, pm), Some((_, Feature::Vertex(w))) if w == v))
    }

    /// Fallback contact normal for a sphere centre lying on the feature itself
    /// (distance zero), where the direction to the centre is undefined: the
    /// face normal, or for an edge/vertex the normalised mean of the adjacent
    /// face normals (the first adjacent face's normal if they cancel).
    fn fallback_normal(&self, f: Feature) -> Vec3 {
        let adjacent: &[u32] = match f {
            Feature::Face(t) => return self.normals[t as usize],
            Feature::Edge(e) => &self.edge_triangles[e as usize],
            Feature::Vertex(v) => &self.vertex_triangles[v as usize],
        };
        let sum: Vec3 = adjacent.iter().map(|&t| self.normals[t as usize]).sum();
        let len = sum.norm();
        if len > 1e-6 {
            sum / len
        } else {
            adjacent
                .first()
                .map_or(Vec3::z(), |&t| self.normals[t as usize])
        }
    }
}

/// A triangle's width: its smallest altitude, the one onto its longest edge.
pub fn triangle_width(t: &[Vec3; 3]) -> f64 {
    let [a, b, c] = *t;
    let area2 = (b - a).cross(&(c - a)).norm();
    let lmax = (b - a).norm().max((c - b).norm()).max((a - c).norm());
    area2 / lmax
}

/// Whether triangle `abc` has (numerically) zero area.
fn is_degenerate(a: &Vec3, b: &Vec3, c: &Vec3) -> bool {
    let lmax = (b - a).norm().max((c - b).norm()).max((a - c).norm());
    let area2 = (b - a).cross(&(c - a)).norm();
    area2.is_nan() || area2 <= DEGENERATE_REL_TOL * lmax * lmax
}

fn bbox<'a>(points: impl Iterator<Item = &'a Vec3>) -> (Vec3, Vec3) {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for p in points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    (lo, hi)
}

/// A feature of a [`TriMesh`] with its global id.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Feature {
    /// Interior of triangle `t`.
    Face(u32),
    /// Interior of global edge `e` (see [`TriMesh::edges`]).
    Edge(u32),
    /// Global vertex `v` (see [`TriMesh::vertices`]).
    Vertex(u32),
}

/// One contact between a sphere and a mesh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MeshContact {
    /// Closest point of the mesh feature to the sphere centre.
    pub point: Vec3,
    /// Unit vector from `point` towards the sphere centre (the face normal, or
    /// the mean normal of the adjacent faces, when the centre lies on the
    /// surface).
    pub normal: Vec3,
    /// `|centre − point|`; the overlap is `radius − distance`.
    pub distance: f64,
    /// The mesh feature touched.
    pub feature: Feature,
}

/// Contacts (distance `< radius`) between a sphere and the `candidates`
/// triangles of `mesh`, one per physical surface, written into `out` (which is
/// cleared first) sorted by feature.
///
/// For each candidate the closest point and its feature are found; then the
/// local-minimum rule decides which to keep, so that triangles sharing an edge
/// or vertex do not each push the sphere:
/// - a [`Feature::Face`] contact is always kept;
/// - a [`Feature::Edge`] contact is kept (once) only if every triangle adjacent
///   to the edge (all of [`TriMesh::edge_triangles`], in `candidates` or not)
///   also has its closest point on that edge — otherwise one of them has a
///   face or another feature strictly closer, which represents the surface;
/// - a [`Feature::Vertex`] contact is kept (once) only if every triangle using
///   the vertex has its closest point at the vertex.
///
/// Hence a sphere on the shared edge of coplanar triangles gets one edge
/// contact, over a face near such an edge only that face's contact, outside a
/// convex edge one edge contact, and in a concave corner one face contact per
/// face. Boundary edges and vertices count normally.
///
/// `candidates` should contain every triangle within `radius` of `centre`
/// (e.g. from [`TriangleGrid::query`]); duplicate or out-of-range ids are
/// harmless. Edge and vertex contact points are computed from the edge or
/// vertex itself, so the result does not depend on the candidates' order.
pub fn sphere_mesh_contacts(
    mesh: &TriMesh,
    centre: &Vec3,
    radius: f64,
    candidates: &[u32],
    out: &mut Vec<MeshContact>,
) {
    out.clear();
    if radius.is_nan() || radius <= 0.0 || !centre.iter().all(|x| x.is_finite()) {
        return;
    }
    // The centre's largest |coordinate|, which every test's rounding margin reads.
    let pm = centre.amax();
    for &t in candidates {
        if mesh.beyond_plane(t, centre, pm, radius) || mesh.beyond_edges(t, centre, pm, radius) {
            continue;
        }
        let Some((q, f)) = mesh.closest_feature(t, centre, pm) else {
            continue;
        };
        // A face's distance is its plane's: `centre − q` also carries the rounding of q's
        // in-plane coordinates, ~1e-16 of the corners' (0.1 mm for corners at 1e12 m), which
        // would start and end a contact on a huge triangle early or late, or never.
        let distance = match f {
            Feature::Face(ft) => face_plane_distance(mesh, ft, centre).abs(),
            _ => (centre - q).norm(),
        };
        if distance.is_nan() || distance >= radius {
            continue;
        }
        let keep = match f {
            Feature::Face(_) => true,
            Feature::Edge(e) => mesh.edge_is_local_minimum(e, &q, centre, t),
            Feature::Vertex(v) => mesh.vertex_is_local_minimum(v, centre, t),
        };
        if !keep {
            continue;
        }
        let (point, normal, distance) = match f {
            Feature::Face(ft) => {
                // Inside the face the closest point is the orthogonal
                // projection, so the plane's signed distance gives the normal
                // exactly ±n even when the centre is (almost) on the plane,
                // where `centre − q` would be rounding noise of any direction.
                let n = mesh.normals[ft as usize];
                let s = face_plane_distance(mesh, ft, centre);
                let normal = if s < 0.0 { -n } else { n };
                (centre - n * s, normal, s.abs())
            }
            _ => {
                // Below this the direction `centre − q` is dominated by the
                // rounding of the coordinates (~1e-16 of their magnitude).
                let tiny = 1e-12 * radius.max(centre.amax());
                let normal = if distance > tiny {
                    (centre - q) / distance
                } else {
                    mesh.fallback_normal(f)
                };
                (q, normal, distance)
            }
        };
        out.push(MeshContact {
            point,
            normal,
            distance,
            feature: f,
        });
    }
    // Each shared edge/vertex was found once per adjacent candidate, with an
    // identical (canonical) point; keep one.
    out.sort_by_key(|c| c.feature);
    out.dedup_by(|x, y| x.feature == y.feature);
}

/// The signed distance of `centre` from the plane of face `t` (positive on its normal's side).
#[inline]
fn face_plane_distance(mesh: &TriMesh, t: u32, centre: &Vec3) -> f64 {
    let a = mesh.vertices[mesh.triangles[t as usize][0] as usize];
    (centre - a).dot(&mesh.normals[t as usize])
}

/// A uniform grid over a mesh's bounding box listing, per cell, the triangles
/// whose bounding boxes overlap the cell; used to find the triangles near a
/// sphere without testing them all.
#[derive(Clone, Debug)]
pub struct TriangleGrid {
    /// Lower corner of the grid.
    origin: Vec3,
    /// Edge length of the (cubic) cells actually used.
    cell: f64,
    /// Number of cells along x, y, z.
    dims: [usize; 3],
    /// Start of each cell's slice in `cell_tris` (compressed rows, one extra
    /// entry at the end).
    cell_start: Vec<usize>,
    /// Triangle ids, grouped by cell.
    cell_tris: Vec<u32>,
    /// The first cell (lowest x, y, z indices) each triangle is listed in.
    first_cell: Vec<[u32; 3]>,
}

/// The cell size and the number of cells along each axis for a grid over a box of `extent`:
/// the requested `cell`, enlarged to keep within the caps on cells per axis and in total.
fn grid_cells(extent: &Vec3, cell: f64) -> (f64, [usize; 3]) {
    let max_extent = extent.max();

    let mut h = if cell.is_finite() && cell > 0.0 {
        cell
    } else {
        max_extent
    };
    h = h.max(max_extent / GRID_MAX_CELLS_PER_AXIS as f64);
    let mut dims = [0usize; 3];
    loop {
        for (d, e) in dims.iter_mut().zip(extent.iter()) {
            // Finite, positive, bounded by the per-axis cap (+1 for
            // rounding), so the cast is exact.
            *d = ((e / h).ceil() as usize).clamp(1, GRID_MAX_CELLS_PER_AXIS);
        }
        let total = dims[0].saturating_mul(dims[1]).saturating_mul(dims[2]);
        if total <= GRID_MAX_CELLS_TOTAL {
            break;
        }
        h *= 1.25;
    }
    // The clamp to the cap can leave a cell range shorter than the extent
    // if `h` was rounded down; recompute `h` so that the grid covers it.
    for (d, e) in dims.iter().zip(extent.iter()) {
        h = h.max(e / *d as f64);
    }
    (h, dims)
}

impl TriangleGrid {
    /// Bins every triangle of `mesh` into each cell its bounding box overlaps.
    ///
    /// `cell` is the requested cell size (typically about the particle
    /// diameter). It is enlarged when needed so that there are at most 256
    /// cells along any axis and about four million in total, keeping memory
    /// bounded; a non-finite or non-positive `cell` is treated as "as large as
    /// needed" (the grid then has one cell along the longest axis).
    pub fn new(mesh: &TriMesh, cell: f64) -> TriangleGrid {
        let (lo, hi) = mesh.bounding_box();
        if mesh.is_empty() || !lo.iter().chain(hi.iter()).all(|x| x.is_finite()) {
            return TriangleGrid {
                origin: Vec3::zeros(),
                cell: 1.0,
                dims: [1, 1, 1],
                cell_start: vec![0, 0],
                cell_tris: Vec::new(),
                first_cell: Vec::new(),
            };
        }
        // A small margin so that triangles on the boundary faces of the box
        // (and flat meshes, with zero extent on one axis) sit strictly inside.
        let diag = (hi - lo).norm();
        let margin = 1e-6 * diag.max(f64::MIN_POSITIVE);
        let origin = lo - Vec3::repeat(margin);
        let extent = (hi - lo) + Vec3::repeat(2.0 * margin);
        let (h, dims) = grid_cells(&extent, cell);
        let mut grid = TriangleGrid {
            origin,
            cell: h,
            dims,
            cell_start: Vec::new(),
            cell_tris: Vec::new(),
            first_cell: Vec::new(),
        };
        grid.bin_triangles(mesh);
        grid
    }

    /// Lists every triangle of `mesh` in each cell its bounding box (slightly widened) overlaps,
    /// as compressed rows.
    fn bin_triangles(&mut self, mesh: &TriMesh) {
        let h = self.cell;
        let dims = self.dims;
        let ncells = dims[0] * dims[1] * dims[2];

        // Two passes (count, then fill) build compressed rows without a Vec
        // per cell.
        let mut counts = vec![0usize; ncells + 1];
        // Every triangle lies inside the grid; `None` (impossible) would just
        // leave it unbinned.
        let ranges: Vec<Option<[std::ops::RangeInclusive<usize>; 3]>> = mesh
            .triangles
            .iter()
            .map(|tri| {
                let (tlo, thi) = bbox(tri.iter().map(|&i| &mesh.vertices[i as usize]));
                // Widen by more than the rounding of a computed closest point
                // (which can fall a few ulps outside the triangle's box), so
                // a query box containing that point always finds the cell.
                let scale = tlo.amax().max(thi.amax());
                let pad = Vec3::repeat(1e-9 * h + 8.0 * f64::EPSILON * scale);
                self.cell_range(&(tlo - pad), &(thi + pad))
            })
            .collect();
        for r in ranges.iter().flatten() {
            self.for_each_cell(r, |c| counts[c + 1] += 1);
        }
        for c in 0..ncells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut cell_tris = vec![0u32; counts[ncells]];
        for (t, r) in ranges.iter().enumerate() {
            let Some(r) = r else { continue };
            self.for_each_cell(r, |c| {
                // `t` fits in u32: TriMesh indices are u32.
                cell_tris[fill[c]] = t as u32;
                fill[c] += 1;
            });
        }
        self.cell_start = counts;
        self.cell_tris = cell_tris;
        self.first_cell = ranges
            .iter()
            .map(|r| {
                r.as_ref()
                    .map_or([u32::MAX; 3], |r| r.clone().map(|a| *a.start() as u32))
            })
            .collect();
    }

    /// The cell size actually used (at least the requested one).
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Number of cells along x, y and z.
    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }

    /// Inclusive cell index ranges covering the box `[lo, hi]`, clamped to the
    /// grid; `None` if the box misses the grid entirely.
    fn cell_range(&self, lo: &Vec3, hi: &Vec3) -> Option<[std::ops::RangeInclusive<usize>; 3]> {
        let mut out = [0..=0, 0..=0, 0..=0];
        for axis in 0..3 {
            let n = self.dims[axis];
            let a = (lo[axis] - self.origin[axis]) / self.cell;
            let b = (hi[axis] - self.origin[axis]) / self.cell;
            // Written so that NaN fails the test and returns None.
            if !(b >= 0.0 && a < n as f64) {
                return None;
            }
            // Clamp in floating point before casting so huge values cannot
            // wrap; `as` would saturate anyway, but this states the intent.
            let ia = a.floor().clamp(0.0, (n - 1) as f64) as usize;
            let ib = b.floor().clamp(0.0, (n - 1) as f64) as usize;
            out[axis] = ia..=ib;
        }
        Some(out)
    }

    fn for_each_cell(&self, r: &[std::ops::RangeInclusive<usize>; 3], mut f: impl FnMut(usize)) {
        for z in r[2].clone() {
            for y in r[1].clone() {
                for x in r[0].clone() {
                    f((z * self.dims[1] + y) * self.dims[0] + x);
                }
            }
        }
    }

    /// Writes into `out` (cleared first), sorted and without duplicates, every
    /// triangle of `mesh` whose exact distance to `centre` is `< reach`.
    ///
    /// The grid only proposes candidates; each is confirmed with the exact
    /// closest-point distance. `mesh` must be the mesh the grid was built
    /// from. Points outside the grid work (only triangles really within reach
    /// are returned); a non-positive or non-finite `reach` returns nothing.
    pub fn query(&self, mesh: &TriMesh, centre: &Vec3, reach: f64, out: &mut Vec<u32>) {
        out.clear();
        if !(reach > 0.0 && reach.is_finite() && centre.iter().all(|x| x.is_finite())) {
            return;
        }
        let r = Vec3::repeat(reach);
        let Some(range) = self.cell_range(&(centre - r), &(centre + r)) else {
            return;
        };
        // A triangle spans many cells (a bin's side strips run its whole height), so the cells
        // list the few triangles near a sphere many times over: each is taken only in the
        // first cell it shares with the query box, the one whose indices are the larger of the
        // box's lowest and the triangle's lowest on each axis. The cell indices fit in u32:
        // at most 256 along an axis.
        let [rx, ry, rz] = range;
        let low = [*rx.start(), *ry.start(), *rz.start()].map(|a| a as u32);
        for z in rz {
            for y in ry.clone() {
                for x in rx.clone() {
                    let c = (z * self.dims[1] + y) * self.dims[0] + x;
                    let (Some(&s), Some(&e)) = (self.cell_start.get(c), self.cell_start.get(c + 1))
                    else {
                        continue;
                    };
                    let here = [x as u32, y as u32, z as u32];
                    for &t in self.cell_tris.get(s..e).unwrap_or(&[]) {
                        let first = self.first_cell[t as usize];
                        if (0..3).all(|k| here[k] == first[k].max(low[k])) {
                            out.push(t);
                        }
                    }
                }
            }
        }
        out.sort_unstable();
        out.retain(|&t| match (mesh.triangle(t), mesh.sizes.get(t as usize)) {
            (Some([a, b, c]), Some(sizes)) => {
                // Widened by the rounding of q (a few ulps of the coordinates: 0.1 m on a
                // triangle reaching 1e15 m), so that no triangle within reach is dropped; the
                // contact routine decides on the exact distance.
                let scale = centre.amax().max(sizes.corner_max);
                let r = reach + PLANE_ROUNDING_ULPS * f64::EPSILON * scale;
                if mesh.beyond_plane(t, centre, centre.amax(), r) {
                    return false;
                }
                let (q, _) = closest_point_with_sizes(centre, &a, &b, &c, sizes);
                (centre - q).norm_squared() < r * r
            }
            _ => false,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::triangle::closest_point_on_triangle;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    /// Unit square in z = 0 split along the diagonal (0,0)-(1,1), as a soup.
    fn square() -> TriMesh {
        let (a, b, c, d) = (
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.0),
            v(0.0, 1.0, 0.0),
        );
        TriMesh::from_triangles(&[[a, b, c], [a, c, d]]).expect("valid mesh")
    }

    fn contacts(mesh: &TriMesh, centre: Vec3, radius: f64) -> Vec<MeshContact> {
        let all: Vec<u32> = (0..mesh.len() as u32).collect();
        let mut out = Vec::new();
        sphere_mesh_contacts(mesh, &centre, radius, &all, &mut out);
        out
    }

    /// Axis-aligned box [0,1]^3 with outward normals, 12 triangles.
    fn unit_box() -> TriMesh {
        let p = |i: usize| v((i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64);
        // Quads as corner indices (bit 0 = x, bit 1 = y, bit 2 = z), counter-
        // clockwise seen from outside.
        let quads = [
            [0, 2, 3, 1], // z = 0
            [4, 5, 7, 6], // z = 1
            [0, 1, 5, 4], // y = 0
            [2, 6, 7, 3], // y = 1
            [0, 4, 6, 2], // x = 0
            [1, 3, 7, 5], // x = 1
        ];
        let mut tris = Vec::new();
        for q in quads {
            tris.push([p(q[0]), p(q[1]), p(q[2])]);
            tris.push([p(q[0]), p(q[2]), p(q[3])]);
        }
        TriMesh::from_triangles(&tris).expect("valid box")
    }

    #[test]
    fn box_normals_point_outwards() {
        let m = unit_box();
        let c = v(0.5, 0.5, 0.5);
        for (t, n) in m.normals.iter().enumerate() {
            let [a, _, _] = m.triangle(t as u32).expect("in range");
            assert!((a - c).dot(n) > 0.0, "triangle {t}");
        }
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.edges.len(), 18);
        assert!(m.edge_triangles.iter().all(|l| l.len() == 2));
    }

    #[test]
    fn shared_edge_of_coplanar_triangles_gives_one_edge_contact() {
        let m = square();
        let out = contacts(&m, v(0.5, 0.5, 0.3), 0.5);
        assert_eq!(out.len(), 1, "{out:?}");
        let c = out[0];
        let diag = m.triangle_edges[0][2];
        assert_eq!(c.feature, Feature::Edge(diag));
        assert!((c.normal - v(0.0, 0.0, 1.0)).norm() < 1e-12);
        assert!((c.distance - 0.3).abs() < 1e-12);
        assert!((c.point - v(0.5, 0.5, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn near_shared_edge_gives_only_the_face_contact() {
        let m = square();
        // Above triangle 0 (x > y), 0.01 from the diagonal: both triangles are
        // within reach, only the face must count.
        let centre = v(0.51, 0.49, 0.3);
        let out = contacts(&m, centre, 0.5);
        assert_eq!(out.len(), 1, "{out:?}");
        assert_eq!(out[0].feature, Feature::Face(0));
        assert!((out[0].distance - 0.3).abs() < 1e-12);
        assert!((out[0].normal - v(0.0, 0.0, 1.0)).norm() < 1e-12);
        // Same with triangle 1 missing from the candidates (it must still be
        // consulted for the edge test) or listed twice.
        let mut out = Vec::new();
        sphere_mesh_contacts(&m, &centre, 0.5, &[1, 0, 1], &mut out);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].feature, Feature::Face(0));
        sphere_mesh_contacts(&m, &centre, 0.5, &[1], &mut out);
        assert!(out.is_empty(), "{out:?}");
    }

    #[test]
    fn fan_vertex_gives_one_contact() {
        let n = 6;
        let mut tris = Vec::new();
        for k in 0..n {
            let a0 = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
            let a1 = 2.0 * std::f64::consts::PI * (k + 1) as f64 / n as f64;
            tris.push([
                v(0.0, 0.0, 0.0),
                v(a0.cos(), a0.sin(), 0.0),
                v(a1.cos(), a1.sin(), 0.0),
            ]);
        }
        let m = TriMesh::from_triangles(&tris).expect("valid fan");
        assert_eq!(m.vertices.len(), 7);
        let out = contacts(&m, v(0.0, 0.0, 0.2), 0.25);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(matches!(out[0].feature, Feature::Vertex(0)));
        assert!((out[0].distance - 0.2).abs() < 1e-12);
        assert!((out[0].normal - v(0.0, 0.0, 1.0)).norm() < 1e-12);
        // And from below: the normal points to the centre.
        let out = contacts(&m, v(0.0, 0.0, -0.2), 0.25);
        assert_eq!(out.len(), 1);
        assert!((out[0].normal - v(0.0, 0.0, -1.0)).norm() < 1e-12);
    }

    #[test]
    fn convex_box_edge_gives_one_edge_contact() {
        let m = unit_box();
        // Outside the edge x = 1, z = 1 (along y), on its bisector.
        let s = 0.1 / 2f64.sqrt();
        let centre = v(1.0 + s, 0.4, 1.0 + s);
        let out = contacts(&m, centre, 0.15);
        assert_eq!(out.len(), 1, "{out:?}");
        let Feature::Edge(e) = out[0].feature else {
            panic!("expected an edge contact, got {:?}", out[0]);
        };
        let [i, j] = m.edges[e as usize];
        let (pi, pj) = (m.vertices[i as usize], m.vertices[j as usize]);
        assert!((pi.x - 1.0).abs() < 1e-15 && (pi.z - 1.0).abs() < 1e-15);
        assert!((pj.x - 1.0).abs() < 1e-15 && (pj.z - 1.0).abs() < 1e-15);
        let expected = v(1.0, 0.0, 1.0).normalize();
        assert!((out[0].normal - expected).norm() < 1e-12);
        assert!((out[0].distance - 0.1).abs() < 1e-12);
        // Outside a corner: one vertex contact.
        let out = contacts(&m, v(1.05, 1.05, 1.05), 0.1);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(matches!(out[0].feature, Feature::Vertex(_)));
        // Above the top face but within reach of the edge: only the face.
        let out = contacts(&m, v(0.95, 0.4, 1.1), 0.15);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(matches!(out[0].feature, Feature::Face(_)));
    }

    #[test]
    fn concave_corner_gives_one_contact_per_face() {
        // Floor z = 0 and wall x = 0, each a unit square of two triangles,
        // sharing the edge along y at x = z = 0.
        let f = [
            v(0.0, 0.0, 0.0),
            v(1.0, 0.0, 0.0),
            v(1.0, 1.0, 0.0),
            v(0.0, 1.0, 0.0),
        ];
        let w = [
            v(0.0, 0.0, 0.0),
            v(0.0, 1.0, 0.0),
            v(0.0, 1.0, 1.0),
            v(0.0, 0.0, 1.0),
        ];
        let tris = [
            [f[0], f[1], f[2]],
            [f[0], f[2], f[3]],
            [w[0], w[1], w[2]],
            [w[0], w[2], w[3]],
        ];
        let m = TriMesh::from_triangles(&tris).expect("valid corner");
        assert_eq!(m.vertices.len(), 6);
        let centre = v(0.1, 0.3, 0.12);
        // Radius 0.2 also reaches both diagonals (0.162 and 0.185 away) and
        // the corner edge (0.156), none of which may count.
        let out = contacts(&m, centre, 0.2);
        assert_eq!(out.len(), 2, "{out:?}");
        assert!(out.iter().all(|c| matches!(c.feature, Feature::Face(_))));
        let mut normals: Vec<Vec3> = out.iter().map(|c| c.normal).collect();
        normals.sort_by(|a, b| a.x.total_cmp(&b.x));
        assert!((normals[0] - v(0.0, 0.0, 1.0)).norm() < 1e-12);
        assert!((normals[1] - v(1.0, 0.0, 0.0)).norm() < 1e-12);
        let mut d: Vec<f64> = out.iter().map(|c| c.distance).collect();
        d.sort_by(f64::total_cmp);
        assert!((d[0] - 0.1).abs() < 1e-12 && (d[1] - 0.12).abs() < 1e-12);
    }

    #[test]
    fn boundary_edge_counts_normally() {
        let m = square();
        let out = contacts(&m, v(0.5, -0.1, 0.0), 0.2);
        assert_eq!(out.len(), 1, "{out:?}");
        assert!(matches!(out[0].feature, Feature::Edge(_)));
        assert!((out[0].normal - v(0.0, -1.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn centre_on_surface_gives_finite_normal() {
        let m = square();
        let out = contacts(&m, v(0.7, 0.2, 0.0), 0.1);
        assert_eq!(out.len(), 1);
        assert_eq!(out[0].distance, 0.0);
        assert!((out[0].normal - v(0.0, 0.0, 1.0)).norm() < 1e-12);
        // On the shared diagonal and on a vertex too.
        for c in [v(0.5, 0.5, 0.0), v(1.0, 1.0, 0.0)] {
            let out = contacts(&m, c, 0.1);
            assert_eq!(out.len(), 1, "{out:?}");
            assert!((out[0].normal - v(0.0, 0.0, 1.0)).norm() < 1e-12);
        }
    }

    #[test]
    fn no_contact_when_out_of_reach_or_bad_input() {
        let m = square();
        assert!(contacts(&m, v(0.5, 0.5, 0.5), 0.5).is_empty());
        assert!(contacts(&m, v(0.5, 0.5, 0.1), 0.0).is_empty());
        assert!(contacts(&m, v(f64::NAN, 0.5, 0.1), 1.0).is_empty());
        let mut out = Vec::new();
        sphere_mesh_contacts(&m, &v(0.5, 0.5, 0.1), 1.0, &[7, 99], &mut out);
        assert!(out.is_empty());
    }

    /// Deterministic 64-bit LCG (Knuth's MMIX constants), uniform in [0, 1).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    #[test]
    fn grid_query_matches_brute_force() {
        let mut rng = Lcg(42);
        // A wavy surface over [0, 4] x [0, 3] plus the unit box, so there are
        // triangles of several sizes and orientations.
        let mut tris = Vec::new();
        let h = |x: f64, y: f64| 0.3 * (1.3 * x).sin() * (0.7 * y).cos();
        let (nx, ny) = (16, 12);
        for i in 0..nx {
            for j in 0..ny {
                let (x0, y0) = (i as f64 * 0.25, j as f64 * 0.25);
                let (x1, y1) = (x0 + 0.25, y0 + 0.25);
                let p00 = v(x0, y0, h(x0, y0));
                let p10 = v(x1, y0, h(x1, y0));
                let p11 = v(x1, y1, h(x1, y1));
                let p01 = v(x0, y1, h(x0, y1));
                tris.push([p00, p10, p11]);
                tris.push([p00, p11, p01]);
            }
        }
        tris.extend(unit_box().to_triangles());
        let m = TriMesh::from_triangles(&tris).expect("valid mesh");
        for cell in [0.1, 0.37, 2.0, 1e-6, f64::NAN] {
            let grid = TriangleGrid::new(&m, cell);
            assert!(grid.dims().iter().all(|&d| d <= 256));
            let mut got = Vec::new();
            for _ in 0..400 {
                // Points up to 1 beyond the mesh's bounding box on all sides.
                let c = v(
                    rng.next() * 6.0 - 1.0,
                    rng.next() * 5.0 - 1.0,
                    rng.next() * 3.0 - 1.3,
                );
                let reach = 0.02 + rng.next() * 0.6;
                grid.query(&m, &c, reach, &mut got);
                let expected: Vec<u32> = (0..m.len() as u32)
                    .filter(|&t| {
                        let [a, b, cc] = m.triangle(t).expect("in range");
                        let (q, _) = closest_point_on_triangle(&c, &a, &b, &cc);
                        (c - q).norm() < reach
                    })
                    .collect();
                assert_eq!(got, expected, "cell {cell}, centre {c:?}, reach {reach}");
            }
        }
        // Far outside the grid, and bad inputs.
        let grid = TriangleGrid::new(&m, 0.3);
        let mut got = vec![1, 2, 3];
        grid.query(&m, &v(100.0, 100.0, 100.0), 1.0, &mut got);
        assert!(got.is_empty());
        grid.query(&m, &v(1e10, -1e10, 0.0), 1e11, &mut got);
        assert_eq!(got.len(), m.len());
        grid.query(&m, &v(0.5, 0.5, 0.5), f64::NAN, &mut got);
        assert!(got.is_empty());
    }

    #[test]
    fn welding_merges_duplicated_vertices_of_a_soup() {
        // The box soup has 36 corners but 8 distinct positions; perturb each
        // copy by far less than the weld tolerance (1e-9 x diagonal).
        let mut rng = Lcg(7);
        let soup: Vec<[Vec3; 3]> = unit_box()
            .to_triangles()
            .into_iter()
            .map(|t| t.map(|p| p + v(rng.next(), rng.next(), rng.next()) * 1e-12))
            .collect();
        let m = TriMesh::from_triangles(&soup).expect("valid soup");
        assert_eq!(m.vertices.len(), 8);
        assert_eq!(m.triangles.len(), 12);
        assert_eq!(m.edges.len(), 18);
        assert!(m.edge_triangles.iter().all(|l| l.len() == 2));
        assert!(m
            .vertex_triangles
            .iter()
            .all(|l| (3..=6).contains(&l.len())));
        for (t, te) in m.triangle_edges.iter().enumerate() {
            for (k, &e) in te.iter().enumerate() {
                let [i, j] = m.edges[e as usize];
                let (a, b) = (m.triangles[t][k], m.triangles[t][(k + 1) % 3]);
                assert_eq!((i, j), (a.min(b), a.max(b)));
                assert!(m.edge_triangles[e as usize].contains(&(t as u32)));
            }
        }
        let (lo, hi) = m.bounding_box();
        assert!((lo - v(0.0, 0.0, 0.0)).norm() < 1e-11);
        assert!((hi - v(1.0, 1.0, 1.0)).norm() < 1e-11);
        assert!((m.min_triangle_width() - 0.5f64.sqrt()).abs() < 1e-9);
        // Points 1e-6 apart are distinct vertices at this scale.
        let far = [
            [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)],
            [v(1e-6, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)],
        ];
        let m = TriMesh::from_triangles(&far).expect("valid mesh");
        assert_eq!(m.vertices.len(), 4);
    }

    #[test]
    fn invalid_meshes_are_rejected() {
        let ok = [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        assert_eq!(TriMesh::from_triangles(&[]).err(), Some(MeshError::Empty));
        let collinear = [v(0.0, 0.0, 0.0), v(1.0, 1.0, 1.0), v(2.0, 2.0, 2.0)];
        assert_eq!(
            TriMesh::from_triangles(&[ok, collinear]).err(),
            Some(MeshError::DegenerateTriangle { triangle: 1 })
        );
        let repeated = [v(0.0, 0.0, 0.0), v(0.0, 0.0, 0.0), v(2.0, 2.0, 2.0)];
        assert_eq!(
            TriMesh::from_triangles(&[repeated, ok]).err(),
            Some(MeshError::DegenerateTriangle { triangle: 0 })
        );
        // Two corners within the weld tolerance of each other, 1e-11 apart.
        let sliver = [v(0.0, 0.0, 0.0), v(1e-11, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        assert!(matches!(
            TriMesh::from_triangles(&[ok, sliver]).err(),
            Some(MeshError::DegenerateTriangle { .. })
        ));
        let nan = [v(0.0, f64::NAN, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)];
        assert_eq!(
            TriMesh::from_triangles(&[ok, nan]).err(),
            Some(MeshError::NonFiniteVertex {
                triangle: 1,
                corner: 0
            })
        );
        let msg = MeshError::DegenerateTriangle { triangle: 3 }.to_string();
        assert!(msg.contains("triangle 3"));
    }

    /// A rigid motion that puts a mesh at an awkward orientation and far from
    /// the origin, so that coplanar triangles are coplanar only to rounding
    /// and projections onto shared edges land a few ulps to either side.
    fn awkward_pose() -> impl Fn(Vec3) -> Vec3 {
        let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 0.7);
        let shift = v(1234.5, -321.0, 77.7);
        move |p| r * p + shift
    }

    #[test]
    fn tiled_plane_always_gives_exactly_one_contact() {
        // 8 x 8 squares of side 0.5 with alternating diagonals, so interior
        // vertices are shared by 4 or 8 triangles.
        let pose = awkward_pose();
        let mut tris = Vec::new();
        for i in 0..8 {
            for j in 0..8 {
                let (x0, y0) = (0.5 * i as f64, 0.5 * j as f64);
                let p = |dx: f64, dy: f64| pose(v(x0 + dx, y0 + dy, 0.0));
                let (a, b, c, d) = (p(0.0, 0.0), p(0.5, 0.0), p(0.5, 0.5), p(0.0, 0.5));
                if (i + j) % 2 == 0 {
                    tris.push([a, b, c]);
                    tris.push([a, c, d]);
                } else {
                    tris.push([a, b, d]);
                    tris.push([b, c, d]);
                }
            }
        }
        let m = TriMesh::from_triangles(&tris).expect("valid plane");
        assert_eq!(m.vertices.len(), 81);
        let up = pose(v(0.0, 0.0, 1.0)) - pose(v(0.0, 0.0, 0.0));
        let grid = TriangleGrid::new(&m, 0.3);
        let mut rng = Lcg(2024);
        let (mut cand, mut out) = (Vec::new(), Vec::new());
        let mut kinds = [0usize; 3];
        for n in 0..3000 {
            // Stay 1 away from the border; snap onto grid lines, diagonals
            // and vertices often, since those are the hard cases.
            let mut x = 1.0 + 2.0 * rng.next();
            let mut y = 1.0 + 2.0 * rng.next();
            match n % 5 {
                0 => x = (x * 2.0).round() / 2.0,
                1 => y = (y * 2.0).round() / 2.0,
                2 => {
                    x = (x * 2.0).round() / 2.0;
                    y = (y * 2.0).round() / 2.0;
                }
                3 => y = (y * 2.0).floor() / 2.0 + (x - (x * 2.0).floor() / 2.0),
                _ => {}
            }
            let h = (0.01 + 0.4 * rng.next()) * if n % 7 == 0 { -1.0 } else { 1.0 };
            let centre = pose(v(x, y, h));
            let radius = h.abs() + 0.05;
            grid.query(&m, &centre, radius, &mut cand);
            sphere_mesh_contacts(&m, &centre, radius, &cand, &mut out);
            assert_eq!(out.len(), 1, "x {x}, y {y}, h {h}: {out:?}");
            let c = out[0];
            assert!((c.distance - h.abs()).abs() < 1e-9, "{c:?}");
            assert!((c.normal - up * h.signum()).norm() < 1e-9, "{c:?}");
            kinds[match c.feature {
                Feature::Face(_) => 0,
                Feature::Edge(_) => 1,
                Feature::Vertex(_) => 2,
            }] += 1;
        }
        // All three kinds of contact were exercised.
        assert!(kinds.iter().all(|&k| k > 100), "{kinds:?}");
    }

    #[test]
    fn outside_a_convex_box_gives_exactly_one_contact() {
        let pose = awkward_pose();
        let soup: Vec<[Vec3; 3]> = unit_box()
            .to_triangles()
            .into_iter()
            .map(|t| t.map(&pose))
            .collect();
        let m = TriMesh::from_triangles(&soup).expect("valid box");
        let grid = TriangleGrid::new(&m, 0.25);
        let mut rng = Lcg(99);
        let (mut cand, mut out) = (Vec::new(), Vec::new());
        let mut kinds = [0usize; 3];
        let mut tested = 0;
        while tested < 3000 {
            let mut p = v(rng.next(), rng.next(), rng.next()) * 2.0 - v(0.5, 0.5, 0.5);
            // Put coordinates exactly on the box's planes now and then, so the
            // centre lies on the boundary between Voronoi regions.
            for k in 0..3 {
                let r = rng.next();
                if r < 0.15 {
                    p[k] = 1.0;
                } else if r < 0.3 {
                    p[k] = 0.0;
                }
            }
            let outside = p.map(|x| (x - 0.5).abs() - 0.5).map(|x| x.max(0.0));
            let d = outside.norm();
            if !(0.01..0.5).contains(&d) {
                continue;
            }
            tested += 1;
            let centre = pose(p);
            let radius = d + 0.01;
            grid.query(&m, &centre, radius, &mut cand);
            sphere_mesh_contacts(&m, &centre, radius, &cand, &mut out);
            assert_eq!(out.len(), 1, "p {p:?}: {out:?}");
            let c = out[0];
            assert!((c.distance - d).abs() < 1e-9, "p {p:?}: {c:?}");
            // The normal is the outward direction from the box at p.
            let dir = pose(p) - pose(p.map(|x| x.clamp(0.0, 1.0)));
            assert!((c.normal - dir / d).norm() < 1e-9, "p {p:?}: {c:?}");
            kinds[match c.feature {
                Feature::Face(_) => 0,
                Feature::Edge(_) => 1,
                Feature::Vertex(_) => 2,
            }] += 1;
        }
        assert!(kinds.iter().all(|&k| k > 100), "{kinds:?}");
    }
}
