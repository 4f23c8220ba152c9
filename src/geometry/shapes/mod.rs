//! Parametric walls, generated as triangle meshes when a case loads: the seed's hopper (a
//! flat-bottomed [`bin`] with an orifice, or a conical [`funnel`], closed by a gate [`plate`]
//! while it fills) and its ball [`mill`] (a drum with semicircular lifter bars, figure 1).
//!
//! Every engine receives a wall as its resolved triangles (the native contact search, the STL
//! files of the LIGGGHTS deck, YADE's facets), so one generator gives all three the identical
//! surface.
//!
//! Tessellation. docs/engines.md measured that triangles narrower than the particles add false
//! contacts in LIGGGHTS and YADE: a sphere pressed into a finely faceted curved wall touches
//! several facets, each pushing with the full stiffness (a 64-segment cylinder gave e = 0.424 and
//! 0.387 where 16 segments gave the right 0.550 with 5 mm spheres). Each generator therefore
//! takes the finest tessellation whose triangles are all at least d wide, d the largest particle
//! diameter of the case and a triangle's width its smallest altitude
//! ([`triangle_width`]), but never fewer segments than a round outline needs to stay round
//! ([`MIN_CIRCLE_SEGMENTS`] around a circle, [`MIN_HALF_CIRCLE_SEGMENTS`] over a lifter's half
//! circle). Where the two conflict the minimum wins and the shape's description says its
//! triangles are narrower than d. Coplanar and cocylindrical neighbours are harmless: the native
//! mesh contact counts one contact per physical surface.
//!
//! Triangle normals point towards the particles. No engine depends on it (native, LIGGGHTS and
//! YADE mesh contacts are two-sided), but a reader of the STL and ParaView see which side is in.

pub mod bin;
pub mod funnel;
pub mod mill;
pub mod plate;

use std::f64::consts::{FRAC_PI_4, PI, TAU};

use serde::{Deserialize, Serialize};

use super::mesh::triangle_width;
use super::Vec3;
pub use bin::Bin;
pub use funnel::Funnel;
pub use mill::Mill;
pub use plate::Plate;

/// The fewest segments around a full circle (a drum, a bin, an orifice).
pub const MIN_CIRCLE_SEGMENTS: usize = 12;

/// The fewest segments over a lifter's half circle.
pub const MIN_HALF_CIRCLE_SEGMENTS: usize = 6;

/// The outline of a bin's section, an orifice or a plate.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Outline {
    /// A circle of diameter `width`.
    Circle,
    /// A square of side `width`, its sides along the frame's `u` and `v` (x and y for a
    /// vertical axis).
    Square,
}

impl Outline {
    /// "circle" or "square", for descriptions.
    pub fn name(self) -> &'static str {
        match self {
            Outline::Circle => "circle",
            Outline::Square => "square",
        }
    }

    /// The area of the outline of `width`.
    pub fn area(self, width: f64) -> f64 {
        match self {
            Outline::Circle => 0.25 * PI * width * width,
            Outline::Square => width * width,
        }
    }

    /// The largest distance of the outline from its centre.
    pub fn reach(self, width: f64) -> f64 {
        match self {
            Outline::Circle => 0.5 * width,
            Outline::Square => 0.5 * width * std::f64::consts::SQRT_2,
        }
    }
}

/// A generated wall: the checked parameters of its shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A flat-bottomed bin with an orifice.
    Bin(Bin),
    /// A conical funnel.
    Funnel(Funnel),
    /// A flat disc or square (a gate).
    Plate(Plate),
    /// A drum mill with lifters.
    Mill(Mill),
}

impl Shape {
    /// The triangles for particles of largest diameter `d` (`None`: no particles, the fewest
    /// segments), with a description of what was chosen.
    pub fn tessellate(&self, d: Option<f64>) -> Tessellation {
        match self {
            Shape::Bin(s) => s.tessellate(d),
            Shape::Funnel(s) => s.tessellate(d),
            Shape::Plate(s) => s.tessellate(d),
            Shape::Mill(s) => s.tessellate(d),
        }
    }

    /// The shape's largest dimension, m: what the triangles' count grows with (as size/d along
    /// a rim, (size/d)² over a disc) when they are kept about one particle diameter d wide.
    pub fn size(&self) -> f64 {
        match self {
            Shape::Bin(s) => s.width.max(s.height),
            Shape::Funnel(s) => s.top_diameter.max(s.height),
            Shape::Plate(s) => s.width,
            Shape::Mill(s) => s.diameter.max(s.length),
        }
    }
}

/// The largest generated shape, in particle diameters: a mill of 2,000 d is 10 m for 5 mm
/// balls, and its end walls, in rings of triangles one d wide, already take ~10⁷ triangles.
/// Anything larger is refused rather than tessellated until memory runs out (a fuzzed case with
/// a 10¹² m mill did exactly that).
pub const MAX_SIZE_IN_DIAMETERS: f64 = 2000.0;

/// A shape's triangles and a one-line account of the tessellation (for the run log).
#[derive(Clone, Debug)]
pub struct Tessellation {
    /// The triangles, normals towards the particles.
    pub triangles: Vec<[Vec3; 3]>,
    /// What was generated and why.
    pub description: String,
}

/// A parameter a shape refuses: the key under the wall's `shape`, and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeError {
    /// The key, e.g. `orifice_width`.
    pub key: &'static str,
    /// What is wrong.
    pub message: String,
}

impl ShapeError {
    fn new(key: &'static str, message: impl Into<String>) -> ShapeError {
        ShapeError {
            key,
            message: message.into(),
        }
    }
}

/// An orthonormal frame: `w` a shape's axis, `u` and `v` across it (u × v = w).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// The origin.
    pub origin: Vec3,
    /// First direction across the axis: the world axis least aligned with `w` (x before y
    /// before z on ties), made perpendicular to it; x for a vertical axis.
    pub u: Vec3,
    /// w × u.
    pub v: Vec3,
    /// The axis (unit).
    pub w: Vec3,
}

impl Frame {
    /// The frame of a unit `axis` at `origin`.
    pub fn new(origin: Vec3, axis: Vec3) -> Frame {
        let w = axis.normalize();
        let e = [Vec3::x(), Vec3::y(), Vec3::z()]
            .into_iter()
            .min_by(|a, b| a.dot(&w).abs().total_cmp(&b.dot(&w).abs()))
            .unwrap_or_else(Vec3::x);
        let u = (e - w * e.dot(&w)).normalize();
        Frame {
            origin,
            u,
            v: w.cross(&u),
            w,
        }
    }

    /// The point at (x, y, z) in the frame.
    pub fn at(&self, x: f64, y: f64, z: f64) -> Vec3 {
        self.origin + self.u * x + self.v * y + self.w * z
    }

    /// A point's coordinates in the frame.
    pub fn coords(&self, p: &Vec3) -> [f64; 3] {
        let d = p - self.origin;
        [d.dot(&self.u), d.dot(&self.v), d.dot(&self.w)]
    }
}

/// Segments of an n-gon inscribed in a circle of diameter `diameter` whose sides are at least
/// `chord` long: D sin(π/n) ≥ c, n = ⌊π / asin(c/D)⌋ (2 when c ≥ D).
fn segments_for_chord(diameter: f64, chord: f64) -> usize {
    (PI / (chord / diameter).min(1.0).asin()).floor() as usize
}

/// Vertex radius of a regular n-gon with the area of a circle of radius r:
/// n/2 ρ² sin(2π/n) = π r².
fn equal_area_radius(r: f64, n: usize) -> f64 {
    r * (TAU / (n as f64 * (TAU / n as f64).sin())).sqrt()
}

/// Segments of an opening (an orifice, a funnel's outlet, the gate that closes one) of this
/// outline and width: a square has its 4 corners; a circle the most segments, a multiple of 4 and
/// at least [`MIN_CIRCLE_SEGMENTS`], for which the gate's fan triangles (the centre and two
/// neighbouring vertices, width ρ sin(2π/n)) are at least d wide. The bin and its gate both use
/// this count, so the gate fills the orifice exactly.
pub fn opening_segments(outline: Outline, width: f64, d: Option<f64>) -> usize {
    match outline {
        Outline::Square => 4,
        Outline::Circle => {
            let fewest = MIN_CIRCLE_SEGMENTS;
            let Some(d) = d else { return fewest };
            let mut n = fewest;
            while equal_area_radius(0.5 * width, n + 4) * (TAU / (n + 4) as f64).sin() >= d {
                n += 4;
            }
            n
        }
    }
}

/// The vertices of an opening's outline in the frame's plane at height z: a square's corners,
/// or a circle's n-gon of equal area (the open area, which the discharge rate depends on, is the
/// circle's). Rays as [`outline_loop`].
pub fn opening_loop(frame: &Frame, outline: Outline, width: f64, n: usize, z: f64) -> Vec<Vec3> {
    let radius = match outline {
        Outline::Circle => equal_area_radius(0.5 * width, n),
        Outline::Square => 0.5 * width,
    };
    outline_loop(frame, outline, radius, n, z)
}

/// n vertices of an outline at height z, counter-clockwise about w, on the rays
/// θ_k = π/4 + 2πk/n: a circle of radius `radius`, or the square of half-side `radius` (n a
/// multiple of 4, so that its corners, at θ = π/4 + jπ/2, are vertices). Loops of n and m·n
/// vertices then share the rays of the first, which is what [`band`] needs.
fn outline_loop(frame: &Frame, outline: Outline, radius: f64, n: usize, z: f64) -> Vec<Vec3> {
    (0..n)
        .map(|k| {
            let t = FRAC_PI_4 + TAU * k as f64 / n as f64;
            let (s, c) = t.sin_cos();
            let rho = match outline {
                Outline::Circle => radius,
                Outline::Square => radius / c.abs().max(s.abs()),
            };
            frame.at(rho * c, rho * s, z)
        })
        .collect()
}

/// Triangulates the band between two closed loops, `inner` with n vertices and `outer` with m·n,
/// outer vertex m·k on the ray of inner vertex k (the floor between an orifice and a bin's wall,
/// a bin's or a drum's wall between its two rims, a funnel). Each sector between two rays is a
/// convex polygon (inner edge, m outer edges), fanned from its inner ends: the first half of its
/// outer edges to one, the rest to the other, a middle triangle joining them; for m = 1 (a quad)
/// along the shorter diagonal, which gives the wider triangles.
fn band(inner: &[Vec3], outer: &[Vec3]) -> Vec<[Vec3; 3]> {
    let n = inner.len();
    let m = outer.len() / n;
    let o = |j: usize| outer[j % outer.len()];
    let mut tris = Vec::with_capacity(outer.len() + n);
    for k in 0..n {
        let (a, b) = (inner[k], inner[(k + 1) % n]);
        let first = m * k;
        if m == 1 {
            let (p, q) = (o(first), o(first + 1));
            if (b - p).norm() <= (a - q).norm() {
                tris.push([a, p, b]);
                tris.push([b, p, q]);
            } else {
                tris.push([a, p, q]);
                tris.push([a, q, b]);
            }
            continue;
        }
        let half = m / 2;
        for j in 0..half {
            tris.push([a, o(first + j), o(first + j + 1)]);
        }
        tris.push([a, o(first + half), b]);
        for j in half..m {
            tris.push([b, o(first + j), o(first + j + 1)]);
        }
    }
    tris
}

/// Triangles of a fan from `centre` over a closed loop (a gate; the middle of a [`disc`]).
fn fan(centre: Vec3, rim: &[Vec3]) -> Vec<[Vec3; 3]> {
    (0..rim.len())
        .map(|k| [centre, rim[k], rim[(k + 1) % rim.len()]])
        .collect()
}

/// The rim count of a [`disc`] of `diameter`: the most of the form 6·2^k (k ≥ 1, so at least
/// [`MIN_CIRCLE_SEGMENTS`]) whose chords are at least `chord`.
fn disc_segments(diameter: f64, chord: f64) -> usize {
    let mut n = MIN_CIRCLE_SEGMENTS;
    while diameter * (PI / (2 * n) as f64).sin() >= chord {
        n *= 2;
    }
    n
}

/// Triangles of a flat disc of `radius` at height z (a drum's end wall), in rings from a rim of
/// n vertices inwards. A fan from the centre would be made of wedges, 2πρ/n wide at radius ρ:
/// narrower than the particles over most of the disc, where a sphere would straddle their edges
/// (YADE counts each facet it touches). Each band here is about as deep as its outer chord, and
/// the next ring inwards has half the vertices as soon as its chords would be shorter than the
/// rim's, so the triangles stay about as wide as at the rim; the last ring, a small polygon
/// about one chord across, is fanned from the centre. With a rim count of [`disc_segments`] the
/// halving ends at 6.
fn disc(frame: &Frame, radius: f64, n: usize, z: f64) -> Vec<[Vec3; 3]> {
    let chord = 2.0 * radius * (PI / n as f64).sin();
    let mut tris = Vec::new();
    let (mut rho, mut n) = (radius, n);
    let mut outer = outline_loop(frame, Outline::Circle, rho, n, z);
    loop {
        let side = 2.0 * rho * (PI / n as f64).sin();
        let inner = rho - side;
        let halve = 2.0 * inner * (PI / n as f64).sin() < chord;
        // Stop at the hexagon, or where another ring could not keep its chords: every other
        // pass either halves n or moves inwards by a chord of at least the rim's, so this ends.
        if n <= 6 || inner <= side || (halve && n % 2 == 1) {
            tris.extend(fan(frame.at(0.0, 0.0, z), &outer));
            return tris;
        }
        let n_in = if halve { n / 2 } else { n };
        let ring = outline_loop(frame, Outline::Circle, inner, n_in, z);
        tris.extend(band(&ring, &outer));
        (rho, n, outer) = (inner, n_in, ring);
    }
}

/// The triangle with its corners ordered so that its normal (right-hand rule) has a positive
/// component along `towards`.
fn facing(t: [Vec3; 3], towards: &Vec3) -> [Vec3; 3] {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
    if n.dot(towards) < 0.0 {
        [t[0], t[2], t[1]]
    } else {
        t
    }
}

/// The triangle facing the axis of `frame` (inwards, for a bin's wall or a funnel).
fn facing_axis(t: [Vec3; 3], frame: &Frame) -> [Vec3; 3] {
    let c = (t[0] + t[1] + t[2]) / 3.0 - frame.origin;
    let inwards = -(c - frame.w * c.dot(&frame.w));
    facing(t, &inwards)
}

/// The narrowest triangle's width.
pub fn narrowest(tris: &[[Vec3; 3]]) -> f64 {
    tris.iter()
        .map(triangle_width)
        .fold(f64::INFINITY, f64::min)
}

/// Tries tessellations from the finest: for target chords c = d, 1.02 d, 1.02² d, … it asks
/// `counts(c)` for the segment counts, builds each new set of counts and returns the first whose
/// triangles are all at least d wide, or, when none is, the fewest counts (`counts(∞)`). With no
/// particles (`d = None`) the fewest counts.
fn widest_enough<C: PartialEq + Copy>(
    d: Option<f64>,
    counts: impl Fn(f64) -> C,
    build: impl Fn(C) -> Vec<[Vec3; 3]>,
) -> (C, Vec<[Vec3; 3]>) {
    let fewest = counts(f64::INFINITY);
    let Some(d) = d else {
        return (fewest, build(fewest));
    };
    let mut chord = d;
    let mut last = None;
    loop {
        let c = counts(chord);
        if last != Some(c) {
            let tris = build(c);
            if c == fewest || narrowest(&tris) >= d {
                return (c, tris);
            }
            last = Some(c);
        }
        chord *= 1.02;
    }
}

/// The end of a description: the triangle count and the narrowest against d.
fn width_note(tris: &[[Vec3; 3]], d: Option<f64>) -> String {
    let w = narrowest(tris);
    match d {
        Some(d) if w >= d => format!(
            "{} triangles, the narrowest {:.4e} m wide (≥ d = {:.4e} m)",
            tris.len(),
            w,
            d
        ),
        Some(d) => format!(
            "{} triangles, the narrowest {:.4e} m wide: narrower than d = {:.4e} m, the fewest \
             segments the shape allows",
            tris.len(),
            w,
            d
        ),
        None => format!(
            "{} triangles (no particles: the fewest segments)",
            tris.len()
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_of_a_vertical_axis_is_the_world_frame() {
        let f = Frame::new(Vec3::zeros(), Vec3::z());
        assert_eq!((f.u, f.v, f.w), (Vec3::x(), Vec3::y(), Vec3::z()));
        let f = Frame::new(Vec3::zeros(), Vec3::y());
        assert_eq!((f.u, f.v), (Vec3::x(), -Vec3::z()));
        let f = Frame::new(
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(1.0, 1.0, 1.0).normalize(),
        );
        assert!(f.u.dot(&f.w).abs() < 1e-15 && (f.u.cross(&f.v) - f.w).norm() < 1e-15);
        let p = f.at(0.3, -0.2, 0.7);
        let c = f.coords(&p);
        assert!((c[0] - 0.3).abs() < 1e-15 && (c[1] + 0.2).abs() < 1e-15);
    }

    #[test]
    fn opening_polygon_has_the_circle_area_and_wide_gate_triangles() {
        let f = Frame::new(Vec3::zeros(), Vec3::z());
        let (width, d) = (0.03, 0.005);
        let n = opening_segments(Outline::Circle, width, Some(d));
        assert_eq!(n % 4, 0);
        assert!(n >= MIN_CIRCLE_SEGMENTS);
        let ring = opening_loop(&f, Outline::Circle, width, n, 0.0);
        let gate = fan(Vec3::zeros(), &ring);
        let area: f64 = gate
            .iter()
            .map(|t| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).norm())
            .sum();
        assert!((area - Outline::Circle.area(width)).abs() < 1e-12 * area);
        assert!(narrowest(&gate) >= d);
        // Four more segments would make them narrower than d.
        let finer = fan(
            Vec3::zeros(),
            &opening_loop(&f, Outline::Circle, width, n + 4, 0.0),
        );
        assert!(narrowest(&finer) < d);
        // Too small for d: the fewest segments.
        assert_eq!(
            opening_segments(Outline::Circle, 0.01, Some(0.005)),
            MIN_CIRCLE_SEGMENTS
        );
        assert_eq!(opening_segments(Outline::Square, 0.01, Some(0.001)), 4);
    }

    #[test]
    fn band_covers_the_annulus_once() {
        let f = Frame::new(Vec3::zeros(), Vec3::z());
        for (n, m) in [(12, 1), (12, 3), (4, 4), (16, 2)] {
            let inner = outline_loop(&f, Outline::Circle, 0.3, n, 0.0);
            let outer = outline_loop(&f, Outline::Square, 1.0, m * n, 0.0);
            let tris: Vec<_> = band(&inner, &outer)
                .into_iter()
                .map(|t| facing(t, &Vec3::z()))
                .collect();
            let area: f64 = tris
                .iter()
                .map(|t| 0.5 * (t[1] - t[0]).cross(&(t[2] - t[0])).z)
                .sum();
            let hole = 0.5 * n as f64 * 0.09 * (TAU / n as f64).sin();
            // Every triangle kept its orientation after facing +z: no fold-over, and the areas
            // add up to the square less the inner polygon.
            assert!((area - (4.0 - hole)).abs() < 1e-12, "n {n}, m {m}: {area}");
            assert!(tris
                .iter()
                .all(|t| (t[1] - t[0]).cross(&(t[2] - t[0])).z > 0.0));
        }
    }
}
