//! Closest point on a triangle to a point, classified by the feature of the
//! triangle (face interior, edge or vertex) on which it lies.
//!
//! The feature matters as much as the point: the sphere–mesh contact routine
//! uses it to count exactly one contact per physical surface when a sphere
//! touches several triangles that share an edge or a vertex. For that to work
//! two triangles sharing an edge must agree that a point projecting onto the
//! edge lies *on the edge*, even when rounding puts the projection a hair
//! inside one of them. The classification therefore snaps points that are
//! within a small tolerance, relative to the triangle size, of an edge or a
//! vertex onto that edge or vertex.

use nalgebra::Vector3;

type Vec3 = Vector3<f64>;

/// Relative tolerance used to snap a closest point onto an edge or a vertex.
///
/// It is a fraction of the longest edge of the triangle: large enough to absorb
/// the rounding of the barycentric computation (a few ulps of the coordinates),
/// small enough that no physically meaningful position is reclassified.
const SNAP_REL_TOL: f64 = 1e-12;

/// Rounding allowance, in units of `f64::EPSILON` times the largest coordinate
/// magnitude involved, added to the snapping tolerance.
const SNAP_ABS_ULPS: f64 = 64.0;

/// The feature of a triangle on which a closest point lies.
///
/// Local vertex `k` is the `k`-th corner passed to
/// [`closest_point_on_triangle`] (`a` = 0, `b` = 1, `c` = 2); local edge `k`
/// joins local vertices `k` and `(k + 1) % 3`, i.e. edge 0 = ab, edge 1 = bc,
/// edge 2 = ca.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TriFeature {
    /// The point lies strictly inside the triangle.
    Face,
    /// The point lies on the interior of local edge `k` (vertices `k`, `(k+1)%3`).
    Edge(u8),
    /// The point is local vertex `k`.
    Vertex(u8),
}

/// Closest point on segment `[p0, p1]` to `p`, as the point and its parameter
/// `t ∈ [0, 1]` (0 at `p0`). A zero-length segment returns `p0`, `t = 0`.
fn closest_on_segment(p: &Vec3, p0: &Vec3, p1: &Vec3) -> (Vec3, f64) {
    let d = p1 - p0;
    let len2 = d.norm_squared();
    if len2.is_nan() || len2 <= 0.0 {
        return (*p0, 0.0);
    }
    let t = ((p - p0).dot(&d) / len2).clamp(0.0, 1.0);
    (p0 + d * t, t)
}

/// Turns a point at parameter `t` on local edge `k` (of length `len`) into an
/// edge or vertex result, snapping onto an end vertex when within `tol`.
///
/// Snapping is done on the distance along the edge (`t · len`), which depends
/// only on the edge itself, so two triangles sharing the edge make the same
/// decision up to rounding.
fn classify_on_edge(
    k: u8,
    t: f64,
    len: f64,
    tol: f64,
    corners: [&Vec3; 3],
    q: Vec3,
) -> (Vec3, TriFeature) {
    let k1 = (k + 1) % 3;
    if t * len <= tol {
        (*corners[usize::from(k)], TriFeature::Vertex(k))
    } else if (1.0 - t) * len <= tol {
        (*corners[usize::from(k1)], TriFeature::Vertex(k1))
    } else {
        (q, TriFeature::Edge(k))
    }
}

/// Fallback for (near-)degenerate triangles, where the barycentric method would
/// divide by a vanishing area: the closest point is then on one of the edges.
fn closest_on_degenerate(p: &Vec3, corners: [&Vec3; 3], tol: f64) -> (Vec3, TriFeature) {
    let mut best: Option<(f64, Vec3, TriFeature)> = None;
    for k in 0..3u8 {
        let p0 = corners[usize::from(k)];
        let p1 = corners[usize::from((k + 1) % 3)];
        let (q, t) = closest_on_segment(p, p0, p1);
        let len = (p1 - p0).norm();
        let (q, f) = classify_on_edge(k, t, len, tol, corners, q);
        let d2 = (p - q).norm_squared();
        // Strict comparison keeps the first (lowest-index) feature on ties, so
        // the result is deterministic.
        if best.as_ref().is_none_or(|(bd, _, _)| d2 < *bd) {
            best = Some((d2, q, f));
        }
    }
    match best {
        Some((_, q, f)) => (q, f),
        None => (*corners[0], TriFeature::Vertex(0)),
    }
}

/// Closest point on triangle `abc` to point `p`, with the feature it lies on.
///
/// This is the Voronoi-region method of Ericson, *Real-Time Collision
/// Detection* (2005), §5.1.5 "Closest point on triangle to point": the regions
/// of the three vertices, then of the three edges, are tested with dot
/// products, and only a point in none of them is projected onto the face.
///
/// On top of Ericson's exact region tests, a point whose closest point lies
/// within `1e-12 × (longest edge)` (plus a few ulps of the coordinates'
/// magnitude) of an edge is reported as that edge, and
/// within the same distance of a vertex (along the edge, or of two edges) as
/// that vertex. This makes two coplanar triangles that share an edge both
/// report [`TriFeature::Edge`] for a point projecting onto the edge, instead of
/// one of them reporting [`TriFeature::Face`] because of rounding. The returned
/// point is then the point on that edge (or the vertex itself), so both report
/// the same location.
///
/// Degenerate (zero-area) triangles do not panic or produce NaN: the closest
/// point over the three edges is returned instead. Non-finite inputs give
/// non-finite outputs.
pub fn closest_point_on_triangle(p: &Vec3, a: &Vec3, b: &Vec3, c: &Vec3) -> (Vec3, TriFeature) {
    closest_point_with_sizes(p, a, b, c, &TriangleSizes::of(a, b, c))
}

/// What [`closest_point_on_triangle`] needs of a triangle besides its corners and can compute
/// once for a mesh that does not change: its edge lengths (ab, bc, ca), twice its area and its
/// corners' largest coordinate magnitude. Each is the very expression the function would
/// evaluate, so a closest point from stored sizes is bitwise the one computed afresh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleSizes {
    /// Lengths of edges ab, bc and ca.
    pub len: [f64; 3],
    /// Twice the area, |ab × ac|.
    pub area2: f64,
    /// The largest |coordinate| of the three corners.
    pub corner_max: f64,
}

impl TriangleSizes {
    /// The sizes of triangle `abc`.
    pub fn of(a: &Vec3, b: &Vec3, c: &Vec3) -> TriangleSizes {
        let (ab, ac) = (b - a, c - a);
        TriangleSizes {
            len: [ab.norm(), (c - b).norm(), ac.norm()],
            area2: ab.cross(&ac).norm(),
            corner_max: a.amax().max(b.amax()).max(c.amax()),
        }
    }
}

/// The shortcut that settles most closest points of a sphere resting on a face: where `p`
/// projects well inside the triangle, [`closest_point_with_sizes`] finds [`TriFeature::Face`],
/// and three in-plane distances say so at a fraction of the region tests' cost
/// (docs/performance.md has the counts).
///
/// The margin covers the region tests' rounding with room to spare. They decide a point
/// inside the face through differences of products such as v_c = d1 d4 − d3 d2 (magnitude
/// up to L²R², L the longest edge and R the distance of `p` from the corners), which equal
/// e·|ab|·2A for a point at in-plane distance e from edge ab (2A twice the area, and
/// |ab| ≥ 2A/L). A difference of coordinates is rounded by ε of itself, so each product is
/// rounded by a few ε of its size, about 70 ε L⁴ for R ≤ 4.2 L (`p` within four longest
/// edges of the plane), which moves e by up to 70 ε L⁵/(2A)²: about 2·10⁻⁸ L with
/// 2A ≥ [`FaceInterior::MIN_SHAPE`] L². The tests also snap a point onto an edge within
/// 10⁻¹² L + 64 ε M of it (M the largest coordinate magnitude). The margin, 10⁻⁶ L + 10⁹ ε M,
/// is fifty times the first and a million times the second. A thinner triangle, or a point
/// nearer an edge or farther from the plane, takes the region tests
/// ([`FaceInterior::inside`] answers `None`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FaceInterior {
    /// Unit vectors in the plane, perpendicular to edges ab, bc and ca, pointing inside.
    inward: [Vec3; 3],
    /// The longest edge, m; 0 for a triangle thinner than [`FaceInterior::MIN_SHAPE`], which
    /// the shortcut never answers for.
    lmax: f64,
}

impl FaceInterior {
    /// Twice the area over the squared longest edge below which the shortcut stays out (an
    /// angle within 0.06° of 180°, or an edge below 1/1000 of the longest).
    pub const MIN_SHAPE: f64 = 1e-3;

    /// The shortcut of triangle `abc` with its `sizes` and unit normal (ab × ac)/|ab × ac|,
    /// which the tests take again from their caller (a mesh keeps it already).
    pub fn of(a: &Vec3, b: &Vec3, c: &Vec3, normal: &Vec3, sizes: &TriangleSizes) -> FaceInterior {
        let inward = [(a, b), (b, c), (c, a)].map(|(p0, p1)| {
            let m = normal.cross(&(p1 - p0));
            m / m.norm()
        });
        let [l0, l1, l2] = sizes.len;
        let lmax = l0.max(l1).max(l2);
        let shaped =
            sizes.area2 >= Self::MIN_SHAPE * lmax * lmax && normal.iter().all(|x| x.is_finite());
        FaceInterior {
            inward,
            lmax: if shaped { lmax } else { 0.0 },
        }
    }

    /// The projection of `p` on the face when it surely is the closest point
    /// ([`closest_point_with_sizes`] would classify it [`TriFeature::Face`]); `None` when the
    /// region tests must decide. `corners` and `normal` are the triangle's (the normal it was
    /// made with); `magnitude` is M, the largest |coordinate| of `p` and the corners
    /// (`p.amax()` and [`TriangleSizes::corner_max`]).
    #[inline]
    pub fn inside(
        &self,
        p: &Vec3,
        corners: [&Vec3; 3],
        normal: &Vec3,
        magnitude: f64,
    ) -> Option<Vec3> {
        let [a, b, c] = corners;
        let l = self.lmax;
        let s = (p - a).dot(normal);
        let margin = 1e-6 * l + 1e9 * f64::EPSILON * magnitude;
        let inside = l > 0.0
            && s.abs() <= 4.0 * l
            && (p - a).dot(&self.inward[0]) > margin
            && (p - b).dot(&self.inward[1]) > margin
            && (p - c).dot(&self.inward[2]) > margin;
        inside.then(|| p - normal * s)
    }

    /// Whether `p` is surely `reach` or more from every point of the triangle, by the
    /// half-plane bound: the triangle lies inside each edge's line, so a point whose projection
    /// lies e outside an edge, at s from the plane, is at least √(s² + e²) away. With the
    /// margin of [`FaceInterior::inside`] (the region tests' distance is rounded far less), a
    /// triangle this rejects is one they would have found `reach` or farther. `false` for a
    /// triangle the shortcut stays out of. `normal` and `magnitude` as for
    /// [`FaceInterior::inside`].
    #[inline]
    pub fn beyond(
        &self,
        p: &Vec3,
        corners: [&Vec3; 3],
        normal: &Vec3,
        magnitude: f64,
        reach: f64,
    ) -> bool {
        let [a, b, c] = corners;
        let l = self.lmax;
        let s = (p - a).dot(normal);
        let outside = (-(p - a).dot(&self.inward[0]))
            .max(-(p - b).dot(&self.inward[1]))
            .max(-(p - c).dot(&self.inward[2]))
            .max(0.0);
        let r = reach + 1e-6 * l + 1e9 * f64::EPSILON * magnitude;
        l > 0.0 && s * s + outside * outside >= r * r
    }
}

/// [`closest_point_on_triangle`] with the triangle's `sizes` given.
pub fn closest_point_with_sizes(
    p: &Vec3,
    a: &Vec3,
    b: &Vec3,
    c: &Vec3,
    sizes: &TriangleSizes,
) -> (Vec3, TriFeature) {
    let corners = [a, b, c];
    let ab = b - a;
    let ac = c - a;
    let bc = c - b;
    let [len_ab, len_bc, len_ca] = sizes.len;
    let lmax = len_ab.max(len_bc).max(len_ca);
    // The distance within which the closest point is snapped onto an edge or a vertex. The
    // second term covers meshes far from the origin (or points far from the triangle), where
    // the rounding of the differences `p - a` etc. exceeds the size-relative term.
    let scale = p.amax().max(sizes.corner_max);
    let tol = SNAP_REL_TOL * lmax + SNAP_ABS_ULPS * f64::EPSILON * scale;

    // Twice the area; the barycentric denominators below are its square.
    let area2 = sizes.area2;
    if area2.is_nan() || area2 <= SNAP_REL_TOL * lmax * lmax {
        return closest_on_degenerate(p, corners, tol);
    }

    // Vertex region of a.
    let ap = p - a;
    let d1 = ab.dot(&ap);
    let d2 = ac.dot(&ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (*a, TriFeature::Vertex(0));
    }

    // Vertex region of b.
    let bp = p - b;
    let d3 = ab.dot(&bp);
    let d4 = ac.dot(&bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (*b, TriFeature::Vertex(1));
    }

    // Edge region of ab.
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let t = d1 / (d1 - d3);
        return classify_on_edge(0, t, len_ab, tol, corners, a + ab * t);
    }

    // Vertex region of c.
    let cp = p - c;
    let d5 = ab.dot(&cp);
    let d6 = ac.dot(&cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (*c, TriFeature::Vertex(2));
    }

    // Edge region of ca (Ericson's "ac"; parameterised from c to a here so the
    // parameter runs along local edge 2 = c → a).
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return classify_on_edge(2, 1.0 - w, len_ca, tol, corners, a + ac * w);
    }

    // Edge region of bc.
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return classify_on_edge(1, w, len_bc, tol, corners, b + bc * w);
    }

    // Inside the face: barycentric coordinates (v, w) of b and c.
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    inside_face(p, corners, sizes, (v, w), tol)
}

/// The closest point inside the face at barycentric coordinates `(v, w)` of b and c, snapped
/// onto the edges within `tol` of it ([`snap_face_point`]).
#[inline]
fn inside_face(
    p: &Vec3,
    corners: [&Vec3; 3],
    sizes: &TriangleSizes,
    (v, w): (f64, f64),
    tol: f64,
) -> (Vec3, TriFeature) {
    let [a, b, c] = corners;
    let u = 1.0 - v - w;
    let q = a + (b - a) * v + (c - a) * w;
    // Distance from the projection to each edge: the barycentric coordinate of
    // the opposite vertex times the altitude onto that edge (= area2 / len).
    let [len_ab, len_bc, len_ca] = sizes.len;
    let dist_ab = w * sizes.area2 / len_ab;
    let dist_bc = u * sizes.area2 / len_bc;
    let dist_ca = v * sizes.area2 / len_ca;
    let near = [dist_ab <= tol, dist_bc <= tol, dist_ca <= tol];
    snap_face_point(p, corners, q, near, tol)
}

/// Classifies the projection `q` of `p` inside the face by which edges it lies within `tol`
/// of (`near`, for edges ab, bc, ca): the face itself, the vertex two near edges share, or the
/// point on the one near edge.
#[inline]
fn snap_face_point(
    p: &Vec3,
    corners: [&Vec3; 3],
    q: Vec3,
    near: [bool; 3],
    tol: f64,
) -> (Vec3, TriFeature) {
    let [a, b, c] = corners;
    match near {
        [false, false, false] => (q, TriFeature::Face),
        // Near two edges: the vertex they share.
        [true, false, true] => (*a, TriFeature::Vertex(0)),
        [true, true, false] => (*b, TriFeature::Vertex(1)),
        [false, true, true] => (*c, TriFeature::Vertex(2)),
        // Only possible for slivers, which were sent to the degenerate path;
        // the nearest vertex is still the right answer.
        [true, true, true] => closest_on_degenerate(p, corners, tol),
        _ => {
            let k: u8 = if near[0] {
                0
            } else if near[1] {
                1
            } else {
                2
            };
            let p0 = corners[usize::from(k)];
            let p1 = corners[usize::from((k + 1) % 3)];
            let (qe, t) = closest_on_segment(p, p0, p1);
            let len = (p1 - p0).norm();
            classify_on_edge(k, t, len, tol, corners, qe)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vec3 {
        Vec3::new(x, y, z)
    }

    fn tri() -> [Vec3; 3] {
        [v(0.0, 0.0, 0.0), v(1.0, 0.0, 0.0), v(0.0, 1.0, 0.0)]
    }

    #[test]
    fn face_region() {
        let [a, b, c] = tri();
        let (q, f) = closest_point_on_triangle(&v(0.25, 0.25, 2.0), &a, &b, &c);
        assert_eq!(f, TriFeature::Face);
        assert!((q - v(0.25, 0.25, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn vertex_regions() {
        let [a, b, c] = tri();
        let cases = [
            (v(-1.0, -1.0, 0.5), 0u8, a),
            (v(2.0, -0.5, 0.0), 1, b),
            (v(-0.5, 2.0, -1.0), 2, c),
        ];
        for (p, k, corner) in cases {
            let (q, f) = closest_point_on_triangle(&p, &a, &b, &c);
            assert_eq!(f, TriFeature::Vertex(k));
            assert_eq!(q, corner);
        }
    }

    #[test]
    fn edge_regions() {
        let [a, b, c] = tri();
        let (q, f) = closest_point_on_triangle(&v(0.5, -1.0, 1.0), &a, &b, &c);
        assert_eq!(f, TriFeature::Edge(0));
        assert!((q - v(0.5, 0.0, 0.0)).norm() < 1e-15);
        let (q, f) = closest_point_on_triangle(&v(1.0, 1.0, 0.0), &a, &b, &c);
        assert_eq!(f, TriFeature::Edge(1));
        assert!((q - v(0.5, 0.5, 0.0)).norm() < 1e-15);
        let (q, f) = closest_point_on_triangle(&v(-1.0, 0.3, 0.0), &a, &b, &c);
        assert_eq!(f, TriFeature::Edge(2));
        assert!((q - v(0.0, 0.3, 0.0)).norm() < 1e-15);
    }

    #[test]
    fn projection_on_edge_is_edge_for_both_neighbours() {
        // Two coplanar triangles sharing the diagonal (1,0)-(0,1) of the unit
        // square; a point above the diagonal must be Edge for both.
        let a = v(0.0, 0.0, 0.0);
        let b = v(1.0, 0.0, 0.0);
        let c = v(0.0, 1.0, 0.0);
        let d = v(1.0, 1.0, 0.0);
        for s in [0.1, 0.3, 0.5, 0.7, 0.9] {
            let p = v(1.0 - s, s, 0.7);
            let (q1, f1) = closest_point_on_triangle(&p, &a, &b, &c);
            let (q2, f2) = closest_point_on_triangle(&p, &b, &d, &c);
            assert_eq!(f1, TriFeature::Edge(1), "s = {s}");
            assert_eq!(f2, TriFeature::Edge(2), "s = {s}");
            assert!((q1 - q2).norm() < 1e-15);
        }
        // A projection 1e-14 inside the first triangle is still the edge.
        let p = v(0.5 - 1e-14, 0.5 - 1e-14, 0.3);
        let (_, f) = closest_point_on_triangle(&p, &a, &b, &c);
        assert_eq!(f, TriFeature::Edge(1));
        // But 1e-9 inside it is the face.
        let p = v(0.5 - 1e-9, 0.5 - 1e-9, 0.3);
        let (_, f) = closest_point_on_triangle(&p, &a, &b, &c);
        assert_eq!(f, TriFeature::Face);
    }

    #[test]
    fn near_vertex_snaps_to_vertex() {
        let [a, b, c] = tri();
        let (q, f) = closest_point_on_triangle(&v(1e-14, 1e-14, 1.0), &a, &b, &c);
        assert_eq!(f, TriFeature::Vertex(0));
        assert_eq!(q, a);
        let (q, f) = closest_point_on_triangle(&v(1.0 - 1e-14, -0.5, 1.0), &a, &b, &c);
        assert_eq!(f, TriFeature::Vertex(1));
        assert_eq!(q, b);
    }

    #[test]
    fn degenerate_triangle_does_not_produce_nan() {
        let a = v(0.0, 0.0, 0.0);
        let b = v(1.0, 0.0, 0.0);
        let c = v(2.0, 0.0, 0.0);
        let (q, _) = closest_point_on_triangle(&v(0.5, 1.0, 0.0), &a, &b, &c);
        assert!((q - v(0.5, 0.0, 0.0)).norm() < 1e-15);
        let (q, f) = closest_point_on_triangle(&v(0.5, 1.0, 0.0), &a, &a, &a);
        assert_eq!(q, a);
        assert!(matches!(f, TriFeature::Vertex(_)));
    }

    /// Deterministic uniform numbers in [0, 1) from `seed` (a 64-bit LCG's top 53 bits).
    fn uniform(mut s: u64) -> impl FnMut() -> f64 {
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64)
        }
    }

    /// A random triangle for [`face_interior_shortcut_agrees_with_the_region_tests`]: its
    /// corners, its size (|ab|, 10⁻⁴ to 10 m) and its distance scale from the origin (0 for
    /// every fourth, else up to 10⁴ m); the apex from 1.01 × the thinnest accepted to about
    /// equilateral.
    fn random_triangle(rnd: &mut impl FnMut() -> f64, k: usize) -> ([Vec3; 3], f64, f64) {
        let size = 10f64.powf(-4.0 + 5.0 * rnd());
        let offset = if k.is_multiple_of(4) {
            0.0
        } else {
            10f64.powf(4.0 * rnd())
        };
        let o = v(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 2.0 * offset;
        let (e1, e2) = (
            v(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
            v(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5),
        );
        let u = e1.normalize();
        let w = u.cross(&e2).normalize();
        let h = size * 10f64.powf(-3.0 * rnd()).max(1.01 * FaceInterior::MIN_SHAPE);
        let c = o + u * (size * (1.5 * rnd() - 0.25)) + w * h;
        ([o, o + u * size, c], size, offset)
    }

    /// Sample `j` of a triangle: barycentric (v, w) pulled towards an edge for every second
    /// sample, beside the face (near its plane) for every tenth, and up to four sizes off the
    /// plane otherwise. Returns the point and (v, w).
    fn random_point(
        rnd: &mut impl FnMut() -> f64,
        j: usize,
        t: &[Vec3; 3],
        size: f64,
    ) -> (Vec3, f64, f64) {
        let [a, b, c] = t;
        let (mut bv, mut bw) = (rnd(), rnd());
        if bv + bw > 1.0 {
            (bv, bw) = (1.0 - bv, 1.0 - bw);
        }
        if j % 10 == 9 {
            (bv, bw) = (3.0 * bv - 1.0, 3.0 * bw - 1.0);
        } else if j.is_multiple_of(2) {
            let squeeze = 10f64.powf(-9.0 * rnd());
            match j % 6 {
                0 => bw *= squeeze,
                2 => bv *= squeeze,
                _ => {
                    let u0 = 1.0 - bv - bw;
                    bv += u0 * (1.0 - squeeze) * 0.5;
                    bw += u0 * (1.0 - squeeze) * 0.5;
                }
            }
        }
        let n = (b - a).cross(&(c - a)).normalize();
        let off = (rnd() - 0.5) * if j % 10 == 9 { 0.1 } else { 8.0 } * size;
        (a + (b - a) * bv + (c - a) * bw + n * off, bv, bw)
    }

    /// The shortcuts answer only where the region tests agree: `inside` where they find the
    /// face, with the same point to rounding, and `beyond` where their distance is no less
    /// than the reach ([`random_triangle`], [`random_point`]; reaches within 10⁻¹² to 10⁻² of
    /// the distance).
    #[test]
    fn face_interior_shortcut_agrees_with_the_region_tests() {
        let mut rnd = uniform(0x9e37_79b9_7f4a_7c15);
        let (mut answered, mut central, mut central_answered) = (0, 0, 0);
        let (mut beyond, mut off_face, mut off_face_beyond) = (0, 0, 0);
        for k in 0..4000 {
            let (t, size, offset) = random_triangle(&mut rnd, k);
            let [a, b, c] = t;
            let sizes = TriangleSizes::of(&a, &b, &c);
            let n = (b - a).cross(&(c - a)).normalize();
            let fast = FaceInterior::of(&a, &b, &c, &n, &sizes);
            let lmax = sizes.len.iter().cloned().fold(0.0, f64::max);
            let shaped = sizes.area2 >= FaceInterior::MIN_SHAPE * lmax * lmax;
            for j in 0..50 {
                let (p, bv, bw) = random_point(&mut rnd, j, &t, size);
                let (q, f) = closest_point_with_sizes(&p, &a, &b, &c, &sizes);
                let is_central =
                    shaped && j % 2 == 1 && bv.min(bw).min(1.0 - bv - bw) > 0.1 && offset == 0.0;
                central += usize::from(is_central);
                // Reaches about the region tests' distance, to probe the bound's edge, and
                // half of it, where it must answer for a point off the face.
                let d = (p - q).norm();
                let magnitude = p.amax().max(sizes.corner_max);
                for reach in [
                    d * (1.0 - 10f64.powf(-2.0 - 10.0 * rnd())),
                    d * (1.0 + 10f64.powf(-2.0 - 10.0 * rnd())),
                    0.5 * d,
                ] {
                    if fast.beyond(&p, [&a, &b, &c], &n, magnitude, reach) {
                        beyond += 1;
                        assert!(d >= reach, "{d} < {reach}: {a} {b} {c}, point {p}");
                    }
                }
                let is_off = shaped && offset == 0.0 && j % 10 == 9 && f != TriFeature::Face;
                off_face += usize::from(is_off);
                off_face_beyond +=
                    usize::from(is_off && fast.beyond(&p, [&a, &b, &c], &n, magnitude, 0.5 * d));
                if let Some(qf) = fast.inside(&p, [&a, &b, &c], &n, magnitude) {
                    answered += 1;
                    central_answered += usize::from(is_central);
                    assert_eq!(f, TriFeature::Face, "triangle {a} {b} {c}, point {p}");
                    // The region tests' point a + v·ab + w·ac carries the rounding of (v, w),
                    // amplified up to (L²/2A)² ≤ 10⁶ times on the thinnest triangles.
                    let scale = magnitude.max(size);
                    assert!((q - qf).norm() <= 1e-8 * scale, "{q} against {qf}");
                }
            }
        }
        // Not a test that passes by never answering: the shortcut settles the middle of every
        // face it accepts near the origin, whatever its height above it.
        assert!(answered > 10_000, "answered {answered}");
        assert_eq!(central_answered, central, "{central_answered} of {central}");
        assert!(beyond > 10_000, "beyond {beyond}");
        assert!(
            2 * off_face_beyond > off_face,
            "{off_face_beyond} of {off_face}"
        );
    }

    #[test]
    fn matches_brute_force_distance() {
        // Deterministic LCG; compares the distance with a dense sampling of
        // the triangle, which can only be farther than the true minimum.
        let mut unit = uniform(12345);
        let mut rnd = || unit() * 4.0 - 2.0;
        let a = v(0.1, -0.2, 0.3);
        let b = v(1.2, 0.1, -0.4);
        let c = v(-0.3, 0.9, 0.2);
        for _ in 0..200 {
            let p = v(rnd(), rnd(), rnd());
            let (q, _) = closest_point_on_triangle(&p, &a, &b, &c);
            let d = (p - q).norm();
            let n = 60;
            let mut best = f64::INFINITY;
            for i in 0..=n {
                for j in 0..=(n - i) {
                    let (s1, s2) = (i as f64 / n as f64, j as f64 / n as f64);
                    let x = a + (b - a) * s1 + (c - a) * s2;
                    best = best.min((p - x).norm());
                }
            }
            assert!(d <= best + 1e-12);
            assert!(best - d < 0.05);
        }
    }
}
