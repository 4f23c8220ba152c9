//! A drum ball mill (the seed's figure 1; docs/verification.md §5): a cylindrical shell of diameter D
//! and length L about a horizontal axis, closed by two end walls, with N_l semicircular lifter
//! bars of radius r_l evenly spaced on the inner wall, turning about its axis at a fraction of
//! the critical speed
//!
//!   ω_c = √(2g / (D − d)),
//!
//! at which a particle of diameter d (the case's largest) on the shell is just held against it at
//! the top (ω_c² (D − d)/2 = g).
//!
//! Geometry, in the mill's [`Frame`] (w the axis, lifter k at the angle 2πk/N_l from u). A lifter
//! is a half-cylinder whose flat side is the chord of the shell between its two feet: its axis
//! lies at R_c = √(R² − r_l²) from the drum's, so both feet, at R_c u ± r_l t, are on the shell's
//! circle; it stands r_l − (R − R_c) above the shell at its crest. Its solid is the half-disc plus
//! the sliver between the chord and the shell (both within r_l of its axis), so the free
//! cross-section is π R² − N_l (π r_l²/2 + R² (β − sin β cos β)), β = asin(r_l/R) the half-angle
//! a lifter's feet subtend at the axis.
//!
//! Mesh: the cross-section is one closed polygon, counter-clockwise about w: each lifter's half
//! circle in n_l segments from foot to foot, then the shell's arc to the next lifter in n_a
//! segments (vertices on the circle), extruded over the length. Each end wall is a full disc
//! (the lifters end against it) in rings of triangles about as wide as its rim's chords
//! ([`super::disc`]), its rim its own polygon on the shell's circle. n_a, n_l and the end walls'
//! rim count are each the largest whose triangles are all at least d wide, with at least
//! [`super::MIN_CIRCLE_SEGMENTS`] shell segments around the drum and
//! [`super::MIN_HALF_CIRCLE_SEGMENTS`] over each lifter.

use std::f64::consts::{PI, TAU};

use super::{
    disc, disc_segments, facing, widest_enough, width_note, Frame, ShapeError, Tessellation,
    MIN_CIRCLE_SEGMENTS, MIN_HALF_CIRCLE_SEGMENTS,
};
use crate::geometry::Vec3;

/// A drum mill.
#[derive(Clone, Debug, PartialEq)]
pub struct Mill {
    /// Centre of the drum (on its axis, halfway along), m.
    pub centre: Vec3,
    /// Unit axis; the drum turns right-handed about it.
    pub axis: Vec3,
    /// Inner diameter D of the shell, m.
    pub diameter: f64,
    /// Length L between the end walls, m.
    pub length: f64,
    /// Whether the two end walls are part of the mesh.
    pub end_walls: bool,
    /// Number of lifter bars.
    pub lifters: u32,
    /// Lifter radius r_l, m (0 without lifters).
    pub lifter_radius: f64,
    /// The speed as a fraction of critical.
    pub critical_fraction: f64,
    /// The particle diameter d the critical speed is for, m.
    pub particle_diameter: f64,
    /// |g|, m/s².
    pub gravity: f64,
    /// ω_c = √(2g/(D − d)), rad/s.
    pub critical_speed: f64,
    /// ω = critical_fraction · ω_c, rad/s.
    pub omega: f64,
}

/// Segment counts of a mill's cross-section.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Counts {
    /// A plain shell of n segments.
    Plain(usize),
    /// n_a segments per shell arc between two lifters, n_l over each lifter.
    Lifted { arc: usize, lifter: usize },
}

impl Mill {
    /// A mill; `d` is the case's largest particle diameter (0 without particles), `gravity` the
    /// case's. The values' signs are checked by the caller; this checks how they fit together.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        centre: Vec3,
        axis: Vec3,
        diameter: f64,
        length: f64,
        end_walls: bool,
        lifters: u32,
        lifter_radius: f64,
        critical_fraction: f64,
        gravity: Vec3,
        d: f64,
    ) -> Result<Mill, ShapeError> {
        let r = 0.5 * diameter;
        if diameter <= d {
            return Err(ShapeError::new(
                "diameter",
                format!("the drum ({diameter} m) must be wider than the largest particle ({d} m)"),
            ));
        }
        if length <= d {
            return Err(ShapeError::new(
                "length",
                format!("the drum ({length} m) must be longer than the largest particle ({d} m)"),
            ));
        }
        if lifters > 0 {
            if lifter_radius >= 0.5 * r {
                return Err(ShapeError::new(
                    "lifter_radius",
                    format!(
                        "a lifter of radius {lifter_radius} m would reach past half the drum's \
                         radius ({} m): it must be smaller",
                        0.5 * r
                    ),
                ));
            }
            let foot = 2.0 * (lifter_radius / r).asin();
            if lifters as f64 * foot >= TAU {
                return Err(ShapeError::new(
                    "lifters",
                    format!(
                        "{lifters} lifters of radius {lifter_radius} m overlap: each spans \
                         {:.2}° of the shell, {:.2}° apart",
                        foot.to_degrees(),
                        360.0 / lifters as f64
                    ),
                ));
            }
        }
        let g = gravity.norm();
        if g == 0.0 {
            return Err(ShapeError::new(
                "critical_fraction",
                "the critical speed √(2g/(D − d)) needs gravity: simulation.gravity is zero",
            ));
        }
        if (gravity / g).dot(&axis).abs() > 1e-6 {
            return Err(ShapeError::new(
                "axis",
                "must be horizontal (perpendicular to simulation.gravity): the critical speed \
                 √(2g/(D − d)) is that of a horizontal drum",
            ));
        }
        let critical_speed = (2.0 * g / (diameter - d)).sqrt();
        Ok(Mill {
            centre,
            axis,
            diameter,
            length,
            end_walls,
            lifters,
            lifter_radius: if lifters > 0 { lifter_radius } else { 0.0 },
            critical_fraction,
            particle_diameter: d,
            gravity: g,
            critical_speed,
            omega: critical_fraction * critical_speed,
        })
    }

    /// The mill's frame: origin at its centre, w its axis.
    pub fn frame(&self) -> Frame {
        Frame::new(self.centre, self.axis)
    }

    /// β = asin(r_l/R): the half-angle a lifter's feet subtend at the axis.
    fn foot_angle(&self) -> f64 {
        (2.0 * self.lifter_radius / self.diameter).asin()
    }

    /// The lifters' axes in the cross-section, as (x, y) in the frame, at R_c = √(R² − r_l²).
    pub fn lifter_centres(&self) -> Vec<[f64; 2]> {
        let r = 0.5 * self.diameter;
        let rc = (r * r - self.lifter_radius * self.lifter_radius).sqrt();
        (0..self.lifters)
            .map(|k| {
                let (s, c) = (TAU * k as f64 / self.lifters as f64).sin_cos();
                [rc * c, rc * s]
            })
            .collect()
    }

    /// The volume the charge can occupy: the drum less its lifters, m³.
    pub fn free_volume(&self) -> f64 {
        let r = 0.5 * self.diameter;
        let b = self.foot_angle();
        let lifter = 0.5 * PI * self.lifter_radius.powi(2) + r * r * (b - b.sin() * b.cos());
        self.length * (PI * r * r - self.lifters as f64 * lifter)
    }

    /// Whether a sphere of radius `radius` centred at `p` lies in the free space of the ideal
    /// drum (inside the shell's circle and the end walls, outside every lifter).
    pub fn contains(&self, p: &Vec3, radius: f64) -> bool {
        let [x, y, z] = self.frame().coords(p);
        let r = 0.5 * self.diameter;
        (x * x + y * y).sqrt() + radius <= r
            && z.abs() + radius <= 0.5 * self.length
            && self.lifter_centres().iter().all(|c| {
                ((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt() >= self.lifter_radius + radius
            })
    }

    /// The cross-section polygon for these counts, counter-clockwise about w, as ((x, y),
    /// whether the vertex lies on the shell's circle).
    fn profile(&self, counts: Counts) -> Vec<([f64; 2], bool)> {
        let r = 0.5 * self.diameter;
        let on_circle = |a: f64| ([r * a.cos(), r * a.sin()], true);
        match counts {
            Counts::Plain(n) => (0..n)
                .map(|j| on_circle(TAU * j as f64 / n as f64))
                .collect(),
            Counts::Lifted { arc, lifter } => {
                let b = self.foot_angle();
                let rl = self.lifter_radius;
                let step = TAU / self.lifters as f64;
                let mut out = Vec::new();
                for (k, c) in self.lifter_centres().into_iter().enumerate() {
                    let phi = step * k as f64;
                    let (s, co) = phi.sin_cos();
                    // From the foot behind (c − r_l t) through the crest (c − r_l u) to the foot
                    // ahead (c + r_l t); t = (−sin φ, cos φ) the shell's tangent, u = (cos φ, sin φ).
                    for j in 0..=lifter {
                        let psi = PI * j as f64 / lifter as f64;
                        let (sp, cp) = psi.sin_cos();
                        let p = [
                            c[0] - rl * (cp * -s + sp * co),
                            c[1] - rl * (cp * co + sp * s),
                        ];
                        out.push((p, j == 0 || j == lifter));
                    }
                    let (a0, a1) = (phi + b, phi + step - b);
                    for j in 1..arc {
                        out.push(on_circle(a0 + (a1 - a0) * j as f64 / arc as f64));
                    }
                }
                out
            }
        }
    }

    /// The fewest segments of the shell's arcs (n_a, so that the shell has at least
    /// [`MIN_CIRCLE_SEGMENTS`] around) and of a lifter's half circle.
    fn fewest(&self) -> (usize, usize) {
        (
            MIN_CIRCLE_SEGMENTS.div_ceil(self.lifters.max(1) as usize),
            MIN_HALF_CIRCLE_SEGMENTS,
        )
    }

    /// Segments of the shell's arcs (the whole circle without lifters) for a target chord: an
    /// arc of angle θ on a circle of radius ρ takes ⌊θ / 2 asin(c/2ρ)⌋ chords of at least c.
    fn arc_segments(&self, chord: f64) -> usize {
        let r = 0.5 * self.diameter;
        let span = TAU / self.lifters.max(1) as f64 - 2.0 * self.foot_angle();
        let n = (span / (2.0 * (chord / (2.0 * r)).min(1.0).asin())).floor() as usize;
        n.max(self.fewest().0)
    }

    /// Segments of a lifter's half circle for a target chord.
    fn lifter_segments(&self, chord: f64) -> usize {
        let n = (PI / (2.0 * (chord / (2.0 * self.lifter_radius)).min(1.0).asin())).floor();
        (n as usize).max(self.fewest().1)
    }

    /// The triangles of one part of the mesh.
    fn triangles(&self, counts: Counts, part: Part) -> Vec<[Vec3; 3]> {
        let f = self.frame();
        let half = 0.5 * self.length;
        let profile = self.profile(counts);
        let n = profile.len();
        let at = |p: [f64; 2], z: f64| f.at(p[0], p[1], z);
        let mut tris = Vec::with_capacity(4 * n);
        for k in 0..n {
            let (p, q) = (profile[k], profile[(k + 1) % n]);
            // An edge between two shell vertices is the shell's (a lifter of n_l ≥ 6 segments
            // has no edge from foot to foot); any other edge a lifter's.
            let on_shell = p.1 && q.1;
            let wanted = match part {
                Part::All => true,
                Part::Shell => on_shell,
                Part::Lifters => !on_shell,
            };
            if !wanted {
                continue;
            }
            let (a, b, c, e) = (at(p.0, -half), at(q.0, -half), at(q.0, half), at(p.0, half));
            // The free space is on the left of the edge p → q: towards w × (q − p).
            let inwards = f.w.cross(&(b - a));
            tris.push(facing([a, b, c], &inwards));
            tris.push(facing([a, c, e], &inwards));
        }
        tris
    }

    /// The two end walls: discs in rings from a rim of n vertices on the shell's circle (their
    /// own polygon: the shell's end edge lies within its sagitta of it, far less than d).
    fn ends(&self, n: usize) -> Vec<[Vec3; 3]> {
        let f = self.frame();
        let half = 0.5 * self.length;
        [(-half, f.w), (half, -f.w)]
            .into_iter()
            .flat_map(|(z, towards)| {
                disc(&f, 0.5 * self.diameter, n, z)
                    .into_iter()
                    .map(move |t| facing(t, &towards))
            })
            .collect()
    }

    /// The mesh, with the speed and the tessellation described. The shell, the lifters and the
    /// end walls are tessellated independently: each gets the finest segments whose own
    /// triangles are at least d wide.
    pub fn tessellate(&self, d: Option<f64>) -> Tessellation {
        let (counts, tris) = if self.lifters == 0 {
            let build = |n| self.triangles(Counts::Plain(n), Part::All);
            let (n, tris) = widest_enough(d, |c| self.arc_segments(c), build);
            (Counts::Plain(n), tris)
        } else {
            let (fewest_arc, fewest_lifter) = self.fewest();
            let shell = |arc| {
                let counts = Counts::Lifted {
                    arc,
                    lifter: fewest_lifter,
                };
                self.triangles(counts, Part::Shell)
            };
            let (arc, _) = widest_enough(d, |c| self.arc_segments(c), shell);
            let lifters = |lifter| {
                let counts = Counts::Lifted {
                    arc: fewest_arc,
                    lifter,
                };
                self.triangles(counts, Part::Lifters)
            };
            let (lifter, _) = widest_enough(d, |c| self.lifter_segments(c), lifters);
            let counts = Counts::Lifted { arc, lifter };
            (counts, self.triangles(counts, Part::All))
        };
        let (ends, tris) = if self.end_walls {
            let (n, ends) = widest_enough(d, |c| disc_segments(self.diameter, c), |n| self.ends(n));
            let mut all = tris;
            all.extend(ends);
            (format!("end walls in rings from {n} rim segments"), all)
        } else {
            ("no end walls".to_string(), tris)
        };
        let shell = match counts {
            Counts::Plain(n) => format!("shell in {n} segments"),
            Counts::Lifted { arc, lifter } => format!(
                "{} lifters of radius {:.4e} m in {lifter} segments each, shell arcs between \
                 them in {arc}",
                self.lifters, self.lifter_radius
            ),
        };
        Tessellation {
            description: format!(
                "mill: D = {:.4e} m, L = {:.4e} m, {shell}, {ends}; turning at ω = {} × ω_c \
                 = {:.6e} rad/s, ω_c = √(2g/(D − d)) = {:.6e} rad/s with g = {} m/s², d = {:.4e} \
                 m; {}",
                self.diameter,
                self.length,
                self.critical_fraction,
                self.omega,
                self.critical_speed,
                self.gravity,
                self.particle_diameter,
                width_note(&tris, d)
            ),
            triangles: tris,
        }
    }
}

/// A part of a mill's mesh, for tessellating each on its own.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    /// Everything.
    All,
    /// The shell's arcs.
    Shell,
    /// The lifters.
    Lifters,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::shapes::narrowest;

    fn mill(lifters: u32, lifter_radius: f64) -> Mill {
        Mill::new(
            Vec3::new(0.0, 0.01, 0.2),
            Vec3::y(),
            0.25,
            0.05,
            true,
            lifters,
            lifter_radius,
            0.75,
            Vec3::new(0.0, 0.0, -9.81),
            0.008,
        )
        .expect("a valid mill")
    }

    #[test]
    fn critical_speed_is_that_of_the_particle_at_the_shell() {
        let m = mill(8, 0.012);
        let wc = (2.0 * 9.81 / (0.25 - 0.008f64)).sqrt();
        assert!((m.critical_speed - wc).abs() < 1e-12);
        assert!((m.omega - 0.75 * wc).abs() < 1e-12);
        let t = m.tessellate(Some(0.008));
        assert!(
            t.description.contains(&format!("{:.6e}", 0.75 * wc)),
            "{}",
            t.description
        );
    }

    /// Whether a triangle lies in an end wall (all corners at one end).
    fn in_end_wall(m: &Mill, t: &[Vec3; 3]) -> bool {
        let f = m.frame();
        let z: Vec<f64> = t.iter().map(|v| f.coords(v)[2]).collect();
        z.iter().all(|&zk| (zk - z[0]).abs() < 1e-12)
    }

    #[test]
    fn drum_surface_lies_at_half_the_diameter() {
        let m = mill(0, 0.0);
        let d = 0.008;
        let t = m.tessellate(Some(d));
        let f = m.frame();
        let (ends, shell): (Vec<[Vec3; 3]>, Vec<[Vec3; 3]>) =
            t.triangles.iter().partition(|tr| in_end_wall(&m, tr));
        assert!(!ends.is_empty() && !shell.is_empty());
        for v in t.triangles.iter().flatten() {
            let [x, y, z] = f.coords(v);
            assert!((x * x + y * y).sqrt() <= 0.125 + 1e-12 && (z.abs() - 0.025).abs() < 1e-12);
        }
        for v in shell.iter().flatten() {
            let [x, y, _] = f.coords(v);
            let rho = (x * x + y * y).sqrt();
            assert!((rho - 0.125).abs() < 1e-12, "a vertex off the shell: {rho}");
        }
        // Faces within the sagitta of the circle, far less than d.
        for tri in &shell {
            let [x, y, _] = f.coords(&((tri[0] + tri[1] + tri[2]) / 3.0));
            let rho = (x * x + y * y).sqrt();
            assert!(
                0.125 - rho < 0.01 * d,
                "a face {} m inside the shell",
                0.125 - rho
            );
        }
        // Each end wall covers the disc once: its triangles, all facing in, add up to its rim
        // polygon's area, and none is narrower than d.
        for sign in [-1.0, 1.0] {
            let wall: Vec<&[Vec3; 3]> = ends
                .iter()
                .filter(|t| f.coords(&t[0])[2] * sign > 0.0)
                .collect();
            let rim = wall
                .iter()
                .flat_map(|t| t.iter())
                .filter(|v| {
                    let [x, y, _] = f.coords(v);
                    ((x * x + y * y).sqrt() - 0.125).abs() < 1e-12
                })
                .map(|v| [v.x, v.y, v.z].map(f64::to_bits))
                .collect::<std::collections::HashSet<_>>()
                .len();
            let polygon = 0.5 * rim as f64 * 0.125f64.powi(2) * (TAU / rim as f64).sin();
            let area: f64 = wall
                .iter()
                .map(|t| {
                    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
                    assert!(n.dot(&f.w) * sign < 0.0, "an end-wall triangle faces out");
                    0.5 * n.norm()
                })
                .sum();
            assert!((area - polygon).abs() < 1e-12, "{area} vs {polygon}");
        }
        assert!(narrowest(&t.triangles) >= d, "{}", t.description);
    }

    #[test]
    fn lifters_have_their_count_and_radius() {
        let (n, rl) = (8, 0.012);
        let m = mill(n, rl);
        let t = m.tessellate(Some(0.004));
        let f = m.frame();
        let centres = m.lifter_centres();
        assert_eq!(centres.len(), n as usize);
        // Every vertex of the shell and lifters off the shell's circle lies on a lifter's circle.
        let mut on = vec![0usize; n as usize];
        for v in t
            .triangles
            .iter()
            .filter(|tr| !in_end_wall(&m, tr))
            .flatten()
        {
            let [x, y, _] = f.coords(v);
            if ((x * x + y * y).sqrt() - 0.125).abs() < 1e-12 {
                continue;
            }
            let k = centres
                .iter()
                .position(|c| (((x - c[0]).powi(2) + (y - c[1]).powi(2)).sqrt() - rl).abs() < 1e-12)
                .unwrap_or_else(|| panic!("vertex at ({x}, {y}) on no lifter"));
            on[k] += 1;
        }
        assert!(on.iter().all(|&c| c > 0 && c == on[0]), "{on:?}");
        // Evenly spaced at R_c from the axis, feet on the shell.
        let rc = (0.125f64.powi(2) - rl * rl).sqrt();
        for (k, c) in centres.iter().enumerate() {
            let a = c[1].atan2(c[0]).rem_euclid(TAU);
            assert!((a - TAU * k as f64 / n as f64).abs() < 1e-12);
            assert!(((c[0] * c[0] + c[1] * c[1]).sqrt() - rc).abs() < 1e-15);
        }
        assert!(t.description.contains("8 lifters"), "{}", t.description);
        assert!(narrowest(&t.triangles) >= 0.004, "{}", t.description);
    }

    #[test]
    fn normals_point_into_the_free_space() {
        for (n, rl) in [(0, 0.0), (6, 0.015), (8, 0.012)] {
            let m = mill(n, rl);
            let f = m.frame();
            for tri in m.tessellate(Some(0.008)).triangles {
                let nrm = (tri[1] - tri[0]).cross(&(tri[2] - tri[0])).normalize();
                if in_end_wall(&m, &tri) {
                    // Towards the drum's middle (parts of the end walls lie behind lifters).
                    assert!(
                        nrm.dot(&f.w) * f.coords(&tri[0])[2] < 0.0,
                        "{tri:?} faces out"
                    );
                    continue;
                }
                let c = (tri[0] + tri[1] + tri[2]) / 3.0;
                // A step of 1 mm off a face lands in the free space (the faces lie inside the
                // ideal circle by at most their sagitta, 0.2 mm here).
                assert!(
                    m.contains(&(c + nrm * 1e-3), 0.0),
                    "{n} lifters: {tri:?} faces out"
                );
                assert!(
                    !m.contains(&(c - nrm * 1e-3), 0.0),
                    "{n} lifters: {tri:?} faces in"
                );
            }
        }
    }

    #[test]
    fn free_volume_matches_the_polygon_of_a_fine_tessellation() {
        let m = mill(8, 0.02);
        // With a tiny chord the polygon approaches the ideal section.
        let profile = m.profile(Counts::Lifted {
            arc: m.arc_segments(1e-4),
            lifter: m.lifter_segments(1e-4),
        });
        let n = profile.len();
        let area: f64 = (0..n)
            .map(|k| {
                let (p, q) = (profile[k].0, profile[(k + 1) % n].0);
                0.5 * (p[0] * q[1] - q[0] * p[1])
            })
            .sum();
        let exact = m.free_volume() / m.length;
        assert!((area - exact).abs() < 1e-5 * exact, "{area} vs {exact}");
    }

    #[test]
    fn bad_mills_are_refused() {
        let g = Vec3::new(0.0, 0.0, -9.81);
        let new = |lifters, rl, axis: Vec3, g: Vec3| {
            Mill::new(
                Vec3::zeros(),
                axis,
                0.25,
                0.05,
                true,
                lifters,
                rl,
                0.75,
                g,
                0.008,
            )
        };
        assert_eq!(new(12, 0.04, Vec3::y(), g).unwrap_err().key, "lifters");
        assert_eq!(new(2, 0.07, Vec3::y(), g).unwrap_err().key, "lifter_radius");
        assert_eq!(new(0, 0.0, Vec3::z(), g).unwrap_err().key, "axis");
        assert_eq!(
            new(0, 0.0, Vec3::y(), Vec3::zeros()).unwrap_err().key,
            "critical_fraction"
        );
    }
}
