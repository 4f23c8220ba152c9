//! Mill charge metrics from the common trajectory of any engine (docs/verification.md §5).
//!
//! **The section frame.** Everything is measured in the drum's cross-section, in a frame with
//! its origin on the axis, y up (against gravity, projected onto the section) and x horizontal
//! towards the *rising* side, i.e. the frame is viewed from the end the angular velocity
//! vector points to, so the drum always turns counter-clockwise in it. Maps of runs turning
//! either way then look alike and compare directly; the CSV and the PNG use this frame.
//!
//! **Angles** (degrees):
//! - toe and shoulder: the polar angle θ = atan2(y, x), from the horizontal through the axis on
//!   the rising side, positive in the sense of rotation (counter-clockwise). Going round with
//!   the shell, the charge's contact with the shell begins at the toe and ends at the shoulder,
//!   where the charge leaves the shell on the rising side. The toe is reported in [90°, 450°)
//!   (the falling half and the bottom, typically 200°–250°), the shoulder in (−90°, 270°]
//!   (typically 0°–90°), so neither wraps in any regime short of centrifuging.
//! - centre of mass: the angle of the charge's mean position from the vertical below the axis,
//!   positive towards the rising side, atan2(x̄, −ȳ); undefined (`None`) for a centrifuged
//!   charge, whose mean position lies near the axis, so that its angle follows the scatter of a
//!   few particles (at 1.2 ω_c mill_quick's read 68.9° for a centre of mass 8 mm from the axis).
//!
//! **Centrifuged.** The charge is centrifuged when both hold: the Froude number of a particle
//! touching the shell, Fr = ω² (D − d)/(2|g|), is at least 1 (the critical speed ω_c =
//! √(2g/(D − d)), docs/verification.md §5: below it the shell's normal force on a particle at the
//! top, m(ω² (D − d)/2 − g), is negative, so no charge can line the top of the shell), and the
//! charge lines the whole shell (every angular bin of the shell layer at least the toe's
//! threshold, so there is no toe nor shoulder). The speed alone does not make it: just above
//! ω_c the inner layers still slip and cascade; the filled shell alone does not either: an
//! overfilled drum touches all of its shell at any speed.
//! - dynamic angle of repose: the angle of the fitted free surface from the horizontal,
//!   positive where the surface rises towards the rising side.
//!
//! **Window.** Frames, series rows and wall samples within the last K revolutions of the run,
//! [t_end − 2πK/|ω|, t_end] with t_end the last frame's time.
//!
//! **Occupancy map.** A square grid of cells of about one particle diameter over the drum's
//! disc; a cell's solid fraction is the sphere volume inside its prism (the cell times the drum
//! length) over the prism's volume, averaged over the frames (each weighs the same: snapshots
//! are equally spaced). A sphere's volume inside a prism
//! is the integral over the cell of its chord length 2√(r² − ρ²) along the axis, so each sphere
//! is spread over a fixed [`STENCIL`] × [`STENCIL`] lattice of sub-points of its projected disc,
//! each weighted by its chord, the weights normalised so every sphere deposits exactly its
//! volume. Cells cut by the shell keep their full area in the denominator (they read low there).
//!
//! **Toe and shoulder** come from the solid fraction of a thin layer along the shell (2 d by
//! default) in angular bins of about one cell's arc: the charge touches the shell where that
//! fraction is at least a threshold, half (by default) of the layer's own level where the
//! charge fills it (the 90th percentile of the bins, so the charge must cover more than a tenth
//! of the shell). The layer's own level, not the bed's, because particles pack looser against
//! the shell and the lifters take room there. The toe and shoulder are the ends of the contact
//! arc through the bottom (the longest arc if none passes it), interpolated linearly between
//! bin centres. Measuring in a layer of width w biases them inwards by about w/(2R tan α) rad
//! for a chord half-angle α (0.4° for w = 2 d, R = 50 d, α = 70°).
//!
//! **Free surface.** Along the middle 60 % (by default) of the chord from toe to shoulder, at
//! stations half a cell apart, the map is sampled (bilinearly between cell centres) along the
//! normal to the chord, coming from the empty side, to the first point where the solid fraction
//! reaches half (by default) the bed's solid fraction (the 90th percentile of the map's
//! non-empty cells inside the drum); a least-squares line through those points is the free
//! surface. Away from toe and shoulder it is the bed's surface, not the shell.
//!
//! **Torque and power.** The trajectory holds the torque of the particles *on* each wall about
//! a point o; about the axis through c it is a·(τ_o + (o − c) × F). Summed over the walls that
//! turn with the drum, averaged over the window, this is τ_wall; the drive supplies the
//! opposite, τ = −τ_wall, and its power is P = τ ω (docs/verification.md §5), both about the spec's
//! +axis. The mean contact dissipation rate over the same window is reported beside it: at
//! steady state the two agree (docs/verification.md §5).

use std::f64::consts::PI;
use std::io::{self, Write};
use std::path::Path;

use nalgebra::Vector3;
use serde::Serialize;

use super::fit::fit_line;
use crate::io::atomic::write_atomic;
use crate::io::frame::Frame;
use crate::physics::conversions::sphere_mass;
use crate::trajectory::{Trajectory, WallSample};

/// Sub-points per diameter of the lattice that spreads a sphere over the map's cells (112 of
/// them fall inside its disc).
pub const STENCIL: usize = 12;

/// The most map cells across the drum (a 4096² map is 16 M cells; finer says the cell size is
/// wrong, not that the drum holds 4096 particles across).
pub const MAX_CELLS: usize = 4096;

/// The drum, as the metrics need it.
#[derive(Clone, Debug, PartialEq)]
pub struct MillSpec {
    /// The middle of the drum's axis (half way between the end walls), m.
    pub centre: [f64; 3],
    /// The axis direction (need not be a unit vector); `omega` is about it.
    pub axis: [f64; 3],
    /// The direction against gravity; its length is |g|, m/s² (the Froude number uses it).
    pub up: [f64; 3],
    /// Inner diameter of the shell, m.
    pub diameter: f64,
    /// Inner length between the end walls, m.
    pub length: f64,
    /// Angular speed about +axis (right hand), rad/s.
    pub omega: f64,
    /// The walls that turn with the drum and whose load the drive carries: shell and lifters,
    /// and the ends if they turn too. Empty: no torque or power is measured.
    pub drive_walls: Vec<String>,
    /// The point the trajectory's wall torques are taken about (the walls' rotation origin), m.
    pub torque_origin: [f64; 3],
    /// Density of each material, by material index, kg/m³.
    pub densities: Vec<f64>,
}

/// How the charge profile is measured; [`ProfileOptions::default`] gives the values the module
/// doc describes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileOptions {
    /// K, the number of revolutions at the end of the run to average over.
    pub revolutions: f64,
    /// Map cell size, m; `None`: the mean particle diameter.
    pub cell_size: Option<f64>,
    /// Width of the layer along the shell that finds toe and shoulder, m; `None`: two mean
    /// particle diameters.
    pub shell_layer: Option<f64>,
    /// The charge's boundary, as a fraction of the bed's solid fraction (free surface) and of
    /// the shell layer's level (toe and shoulder).
    pub charge_threshold: f64,
    /// The middle fraction of the toe–shoulder chord the free surface is fitted over.
    pub surface_span: f64,
}

impl Default for ProfileOptions {
    fn default() -> Self {
        ProfileOptions {
            revolutions: 2.0,
            cell_size: None,
            shell_layer: None,
            charge_threshold: 0.5,
            surface_span: 0.6,
        }
    }
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

fn unit(a: [f64; 3], what: &str) -> Result<Vector3<f64>, String> {
    let v = v3(a);
    let n = v.norm();
    if n > 0.0 && n.is_finite() {
        Ok(v / n)
    } else {
        Err(format!("{what} {a:?} has no direction"))
    }
}

/// The section frame of the module doc.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Section {
    origin: Vector3<f64>,
    x: Vector3<f64>,
    y: Vector3<f64>,
    /// The axis the drum turns counter-clockwise about (the spec's axis, reversed for ω < 0).
    axis: Vector3<f64>,
}

impl Section {
    /// The section frame of a drum.
    pub fn new(spec: &MillSpec) -> Result<Section, String> {
        let sense = if spec.omega < 0.0 { -1.0 } else { 1.0 };
        let axis = unit(spec.axis, "the drum axis")? * sense;
        let up = unit(spec.up, "the up direction")?;
        let y = up - axis * up.dot(&axis);
        if y.norm() < 1e-9 {
            return Err("the drum axis is vertical: its section has no up".into());
        }
        let y = y.normalize();
        Ok(Section {
            origin: v3(spec.centre),
            x: y.cross(&axis),
            y,
            axis,
        })
    }

    /// Section coordinates (x, y) and the axial distance from the middle of a point.
    pub fn coordinates(&self, p: [f64; 3]) -> (f64, f64, f64) {
        let d = v3(p) - self.origin;
        (d.dot(&self.x), d.dot(&self.y), d.dot(&self.axis))
    }
}

/// The time-averaged occupancy of the cross-section.
#[derive(Clone, Debug, PartialEq)]
pub struct Occupancy {
    /// Cells along each side of the square grid.
    pub cells: usize,
    /// Side of a cell, m (the diameter over `cells`).
    pub cell_size: f64,
    /// Drum radius, m.
    pub radius: f64,
    /// Solid fraction of cell (i, j) at `j * cells + i`; i counts along x, j along y.
    pub solid_fraction: Vec<f64>,
    /// Solid fraction of the layer along the shell by angle: bin k covers θ from k to k + 1
    /// times 360°/len.
    pub shell: Vec<f64>,
    /// Width of that layer, m.
    pub shell_layer: f64,
    /// Frames averaged.
    pub frames: usize,
}

impl Occupancy {
    /// The centre of cell (i, j) in the section frame, m.
    pub fn cell_centre(&self, i: usize, j: usize) -> (f64, f64) {
        let at = |k: usize| -self.radius + (k as f64 + 0.5) * self.cell_size;
        (at(i), at(j))
    }

    /// The solid fraction at (x, y), interpolated bilinearly between cell centres (zero
    /// beyond the grid, where there are no particles).
    pub fn at(&self, x: f64, y: f64) -> f64 {
        let n = self.cells as isize;
        let fi = (x + self.radius) / self.cell_size - 0.5;
        let fj = (y + self.radius) / self.cell_size - 0.5;
        let (i0, j0) = (fi.floor(), fj.floor());
        let (ti, tj) = (fi - i0, fj - j0);
        let cell = |i: isize, j: isize| {
            if (0..n).contains(&i) && (0..n).contains(&j) {
                self.solid_fraction[(j * n + i) as usize]
            } else {
                0.0
            }
        };
        let (i0, j0) = (i0 as isize, j0 as isize);
        (1.0 - ti) * (1.0 - tj) * cell(i0, j0)
            + ti * (1.0 - tj) * cell(i0 + 1, j0)
            + (1.0 - ti) * tj * cell(i0, j0 + 1)
            + ti * tj * cell(i0 + 1, j0 + 1)
    }

    /// The solid fraction of the bed: the 90th percentile of the non-empty cells that lie
    /// wholly inside the drum. `None` for an empty map.
    pub fn bed_solid_fraction(&self) -> Option<f64> {
        let inner = self.radius - self.cell_size * std::f64::consts::FRAC_1_SQRT_2;
        let mut v: Vec<f64> = (0..self.cells)
            .flat_map(|j| (0..self.cells).map(move |i| (i, j)))
            .filter(|&(i, j)| {
                let (x, y) = self.cell_centre(i, j);
                x.hypot(y) <= inner
            })
            .map(|(i, j)| self.solid_fraction[j * self.cells + i])
            .filter(|&f| f > 0.0)
            .collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(v[((v.len() - 1) as f64 * 0.9).round() as usize])
    }
}

/// The sub-points of the unit disc and their chord weights √(1 − ρ²), normalised to sum to 1.
fn chord_stencil() -> Vec<(f64, f64, f64)> {
    let h = 2.0 / STENCIL as f64;
    let at = |k: usize| -1.0 + (k as f64 + 0.5) * h;
    let mut pts: Vec<(f64, f64, f64)> = (0..STENCIL)
        .flat_map(|i| (0..STENCIL).map(move |j| (at(i), at(j))))
        .filter_map(|(u, v)| {
            let q = 1.0 - u * u - v * v;
            (q > 0.0).then(|| (u, v, q.sqrt()))
        })
        .collect();
    let total: f64 = pts.iter().map(|p| p.2).sum();
    for p in &mut pts {
        p.2 /= total;
    }
    pts
}

/// Mean particle diameter of a frame, m.
fn mean_diameter(frame: &Frame) -> Option<f64> {
    (!frame.is_empty()).then(|| 2.0 * frame.radius.iter().sum::<f64>() / frame.len() as f64)
}

/// The time-averaged occupancy of `frames` in the section (the module doc gives the method).
pub fn occupancy(
    frames: &[&Frame],
    spec: &MillSpec,
    section: &Section,
    cell_size: f64,
    shell_layer: f64,
) -> Result<Occupancy, String> {
    if frames.is_empty() {
        return Err("no frames to average".into());
    }
    let radius = 0.5 * spec.diameter;
    if !(radius > 0.0 && spec.length > 0.0) {
        return Err(format!(
            "the drum has diameter {} m and length {} m",
            spec.diameter, spec.length
        ));
    }
    let fits = |v: f64, max: f64| v > 0.0 && v < max;
    if !fits(cell_size, spec.diameter) || !fits(shell_layer, radius) {
        return Err(format!(
            "cell size {cell_size} m and shell layer {shell_layer} m do not fit a drum of diameter {} m",
            spec.diameter
        ));
    }
    let cells = (spec.diameter / cell_size).ceil() as usize;
    if cells > MAX_CELLS {
        return Err(format!(
            "a cell size of {cell_size} m gives {cells} cells across the drum, more than {MAX_CELLS}"
        ));
    }
    let cell_size = spec.diameter / cells as f64;
    let bins = ((2.0 * PI * radius / cell_size).round() as usize).max(36);
    let bin_width = 2.0 * PI / bins as f64;
    let inner = radius - shell_layer;
    let stencil = chord_stencil();
    let mut volume = vec![0.0; cells * cells];
    let mut shell = vec![0.0; bins];
    for frame in frames {
        frame.check_consistent()?;
        for k in 0..frame.len() {
            let (x, y, s) = section.coordinates(frame.position[k]);
            if s.abs() > 0.5 * spec.length {
                continue;
            }
            let r = frame.radius[k];
            let v = 4.0 / 3.0 * PI * r.powi(3);
            let near_shell = x.hypot(y) + r > inner;
            for &(u, w, weight) in &stencil {
                let (px, py) = (x + r * u, y + r * w);
                let i = ((px + radius) / cell_size).floor();
                let j = ((py + radius) / cell_size).floor();
                if i >= 0.0 && j >= 0.0 && (i as usize) < cells && (j as usize) < cells {
                    volume[j as usize * cells + i as usize] += v * weight;
                }
                if near_shell && px.hypot(py) >= inner {
                    let theta = py.atan2(px).rem_euclid(2.0 * PI);
                    shell[((theta / bin_width) as usize).min(bins - 1)] += v * weight;
                }
            }
        }
    }
    let frames_n = frames.len() as f64;
    let cell_volume = cell_size * cell_size * spec.length;
    let bin_volume = 0.5 * bin_width * (radius * radius - inner * inner) * spec.length;
    Ok(Occupancy {
        cells,
        cell_size,
        radius,
        solid_fraction: volume
            .iter()
            .map(|v| v / (cell_volume * frames_n))
            .collect(),
        shell: shell.iter().map(|v| v / (bin_volume * frames_n)).collect(),
        shell_layer,
        frames: frames.len(),
    })
}

/// The charge's shape in the section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChargeProfile {
    /// The bed's solid fraction (see [`Occupancy::bed_solid_fraction`]).
    pub bed_solid_fraction: f64,
    /// The solid fraction that bounds the charge at its free surface.
    pub threshold: f64,
    /// The shell layer's solid fraction where the charge fills it (its bins' 90th percentile).
    pub shell_level: f64,
    /// Toe angle, degrees; `None` where the charge touches all of the shell or none of it.
    pub toe_deg: Option<f64>,
    /// Shoulder angle, degrees; `None` as for the toe.
    pub shoulder_deg: Option<f64>,
    /// Dynamic angle of repose, degrees; `None` without toe and shoulder or with fewer than
    /// three surface points.
    pub repose_deg: Option<f64>,
    /// The fitted free surface over the stations used, as two points of the section frame, m.
    pub surface: Option<[(f64, f64); 2]>,
}

/// The arc where the shell layer's solid fraction reaches `threshold`: the toe and shoulder
/// angles, radians in [0, 2π), or `None` where it covers all bins or none.
fn contact_arc(shell: &[f64], threshold: f64) -> Option<(f64, f64)> {
    let n = shell.len();
    let on = |k: usize| shell[k % n] >= threshold;
    let start = (0..n).find(|&k| !on(k))?;
    // Runs of occupied bins, as (first, last) indices counted from an empty bin so none wraps.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    let mut k = start;
    while k < start + n {
        if on(k) {
            let first = k;
            while on(k + 1) {
                k += 1;
            }
            runs.push((first, k));
        }
        k += 1;
    }
    let bottom = 3 * n / 4;
    let contains = |&(a, b): &(usize, usize)| (a..=b).any(|k| k % n == bottom);
    let &(a, b) = runs
        .iter()
        .find(|r| contains(r))
        .or_else(|| runs.iter().max_by_key(|(a, b)| b - a))?;
    let width = 2.0 * PI / n as f64;
    let centre = |k: usize| (k as f64 + 0.5) * width;
    let (before, first) = (shell[(a + n - 1) % n], shell[a % n]);
    let toe = centre(a + n - 1) + width * (threshold - before) / (first - before);
    let (last, after) = (shell[b % n], shell[(b + 1) % n]);
    let shoulder = centre(b) + width * (last - threshold) / (last - after);
    Some((toe.rem_euclid(2.0 * PI), shoulder.rem_euclid(2.0 * PI)))
}

/// The toe, shoulder and free surface of a time-averaged charge (the module doc gives the
/// method). An error for an empty map.
pub fn charge_profile(
    occ: &Occupancy,
    charge_threshold: f64,
    surface_span: f64,
) -> Result<ChargeProfile, String> {
    let fraction = |v: f64| v > 0.0 && v <= 1.0;
    if !fraction(charge_threshold) || charge_threshold == 1.0 || !fraction(surface_span) {
        return Err(format!(
            "the charge threshold ({charge_threshold}) must lie in (0, 1) and the surface span \
             ({surface_span}) in (0, 1]"
        ));
    }
    let bed = occ
        .bed_solid_fraction()
        .ok_or("the drum holds no charge in the averaged frames")?;
    let threshold = charge_threshold * bed;
    let mut shell = occ.shell.clone();
    shell.sort_by(f64::total_cmp);
    let shell_level = shell[((shell.len() - 1) as f64 * 0.9).round() as usize];
    let mut profile = ChargeProfile {
        bed_solid_fraction: bed,
        threshold,
        shell_level,
        toe_deg: None,
        shoulder_deg: None,
        repose_deg: None,
        surface: None,
    };
    let Some((toe, shoulder)) = contact_arc(&occ.shell, charge_threshold * shell_level) else {
        return Ok(profile);
    };
    let toe_deg = (toe.to_degrees() - 90.0).rem_euclid(360.0) + 90.0;
    let mut shoulder_deg = shoulder.to_degrees();
    if shoulder_deg > 270.0 {
        shoulder_deg -= 360.0;
    }
    profile.toe_deg = Some(toe_deg);
    profile.shoulder_deg = Some(shoulder_deg);

    let Some(SurfaceFrame { chord, mid, u, n }) = surface_frame(occ, toe, shoulder) else {
        return Ok(profile);
    };
    let half = 0.5 * surface_span * chord;
    let points = surface_points(occ, threshold, half, mid, u, n);
    if points.len() < 3 {
        return Ok(profile);
    }
    let Some(line) = fit_line(&points) else {
        return Ok(profile);
    };
    let dir = (u.0 + line.slope * n.0, u.1 + line.slope * n.1);
    profile.repose_deg = Some(dir.1.atan2(dir.0).to_degrees());
    let end = |s: f64| {
        let t = line.at(s);
        (mid.0 + s * u.0 + t * n.0, mid.1 + s * u.1 + t * n.1)
    };
    profile.surface = Some([end(points[0].0), end(points[points.len() - 1].0)]);
    Ok(profile)
}

/// The frame the free surface is sought in: the chord between the toe and the shoulder on the
/// shell.
struct SurfaceFrame {
    /// The chord's length, m.
    chord: f64,
    /// Its middle, m.
    mid: (f64, f64),
    /// Its direction, from the toe to the shoulder.
    u: (f64, f64),
    /// The unit normal pointing away from the charge.
    n: (f64, f64),
}

/// The [`SurfaceFrame`] of the toe and shoulder angles (radians); `None` for a chord shorter
/// than a cell.
fn surface_frame(occ: &Occupancy, toe: f64, shoulder: f64) -> Option<SurfaceFrame> {
    let r = occ.radius;
    let on_shell = |a: f64| (r * a.cos(), r * a.sin());
    let (tx, ty) = on_shell(toe);
    let (sx, sy) = on_shell(shoulder);
    let chord = (sx - tx).hypot(sy - ty);
    if chord < occ.cell_size {
        return None;
    }
    let u = ((sx - tx) / chord, (sy - ty) / chord);
    let mid = (0.5 * (tx + sx), 0.5 * (ty + sy));
    // The normal points away from the charge: away from the middle of the contact arc.
    let arc = (shoulder - toe).rem_euclid(2.0 * PI);
    let inside = on_shell(toe + 0.5 * arc);
    let mut n = (-u.1, u.0);
    if n.0 * (inside.0 - mid.0) + n.1 * (inside.1 - mid.1) > 0.0 {
        n = (-n.0, -n.1);
    }
    Some(SurfaceFrame { chord, mid, u, n })
}

/// The free surface's points (s, τ) in the frame (`mid`, `u`, `n`): at stations s over
/// [−half, half] along the chord, walking in from the shell on the empty side along the normal,
/// where the solid fraction first reaches `threshold` (interpolated between steps). A station
/// whose line meets charge at the shell has none.
fn surface_points(
    occ: &Occupancy,
    threshold: f64,
    half: f64,
    mid: (f64, f64),
    u: (f64, f64),
    n: (f64, f64),
) -> Vec<(f64, f64)> {
    let r = occ.radius;
    let stations = ((2.0 * half / (0.5 * occ.cell_size)).floor() as usize).max(2);
    let step = 0.25 * occ.cell_size;
    let mut points = Vec::new();
    for k in 0..=stations {
        let s = -half + 2.0 * half * k as f64 / stations as f64;
        let c = (mid.0 + s * u.0, mid.1 + s * u.1);
        // Where the line c + τ n leaves the drum on the empty side: |c + τ n| = R.
        let cn = c.0 * n.0 + c.1 * n.1;
        let disc = cn * cn - (c.0 * c.0 + c.1 * c.1) + r * r;
        if disc <= 0.0 {
            continue;
        }
        let (tau_max, tau_min) = (-cn + disc.sqrt(), -cn - disc.sqrt());
        let value = |tau: f64| occ.at(c.0 + tau * n.0, c.1 + tau * n.1);
        let mut tau = tau_max;
        let mut prev = value(tau);
        if prev >= threshold {
            // Charge against the shell here: no free surface on this line.
            continue;
        }
        while tau > tau_min {
            let next = tau - step;
            let f = value(next);
            if f >= threshold {
                points.push((s, tau - step * (threshold - prev) / (f - prev)));
                break;
            }
            (tau, prev) = (next, f);
        }
    }
    points
}

/// The mill metrics of one run, as `metrics.json` names them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MillMetrics {
    /// Drive power P = τ ω averaged over the window, W; `None` without drive walls.
    pub power_w: Option<f64>,
    /// Drive torque about +axis averaged over the window, N·m; `None` without drive walls.
    pub torque_nm: Option<f64>,
    /// Shoulder angle, degrees.
    pub shoulder_angle_deg: Option<f64>,
    /// Toe angle, degrees.
    pub toe_angle_deg: Option<f64>,
    /// Centre-of-mass angle, degrees; `None` when the charge is centrifuged.
    pub com_angle_deg: Option<f64>,
    /// Distance of the time-averaged centre of mass from the axis, m.
    pub com_radius_m: f64,
    /// Froude number ω² (D − d)/(2|g|) of a particle touching the shell (d the mean diameter):
    /// 1 at the critical speed.
    pub froude: f64,
    /// Whether the charge is centrifuged (the module doc gives the criterion).
    pub centrifuged: bool,
    /// Dynamic angle of repose, degrees.
    pub dynamic_repose_deg: Option<f64>,
    /// Mean contact dissipation rate over the window, W; `None` where the engine does not
    /// report it.
    pub dissipation_w: Option<f64>,
    /// The bed's solid fraction in the map.
    pub bed_solid_fraction: f64,
    /// Revolutions averaged over.
    pub revolutions: f64,
    /// Start of the window, s.
    pub window_start_s: f64,
    /// End of the window, s.
    pub window_end_s: f64,
    /// Frames averaged in the map.
    pub frames_averaged: usize,
}

/// Everything measured of one mill run.
#[derive(Clone, Debug, PartialEq)]
pub struct Mill {
    /// The numbers for `metrics.json`.
    pub metrics: MillMetrics,
    /// The occupancy map, to write and plot.
    pub occupancy: Occupancy,
    /// The charge profile drawn on the map.
    pub profile: ChargeProfile,
}

/// The window [t_end − 2πK/|ω|, t_end], or an error when the run is shorter.
fn window(traj: &Trajectory, spec: &MillSpec, revolutions: f64) -> Result<(f64, f64), String> {
    if spec.omega == 0.0 || !spec.omega.is_finite() {
        return Err(format!(
            "a drum turning at ω = {} rad/s has no revolutions to average over",
            spec.omega
        ));
    }
    if revolutions.is_nan() || revolutions <= 0.0 {
        return Err(format!("cannot average over {revolutions} revolutions"));
    }
    let (Some(first), Some(last)) = (traj.frames.first(), traj.frames.last()) else {
        return Err("the trajectory has no frames".into());
    };
    let period = 2.0 * PI / spec.omega.abs();
    let start = last.time - revolutions * period;
    if first.time > start + 1e-9 * period {
        return Err(format!(
            "the run covers {:.2} revolutions, fewer than the {revolutions} to average over",
            (last.time - first.time) / period
        ));
    }
    Ok((start, last.time))
}

/// Mass-weighted mean section position of the particles in the drum, or `None` for none.
fn mean_position(
    frame: &Frame,
    spec: &MillSpec,
    section: &Section,
) -> Result<Option<(f64, f64)>, String> {
    let (mut m, mut mx, mut my) = (0.0, 0.0, 0.0);
    for k in 0..frame.len() {
        let (x, y, s) = section.coordinates(frame.position[k]);
        if s.abs() > 0.5 * spec.length {
            continue;
        }
        let material = frame.material[k] as usize;
        let rho = spec.densities.get(material).ok_or_else(|| {
            format!(
                "particle {} has material {material} but only {} densities were given",
                frame.id[k],
                spec.densities.len()
            )
        })?;
        let mass = sphere_mass(*rho, frame.radius[k]);
        (m, mx, my) = (m + mass, mx + mass * x, my + mass * y);
    }
    Ok((m > 0.0).then(|| (mx / m, my / m)))
}

/// The mean drive torque about +axis over the window (the module doc gives the formula).
fn drive_torque(traj: &Trajectory, spec: &MillSpec, t0: f64, t1: f64) -> Result<f64, String> {
    let axis = unit(spec.axis, "the drum axis")?;
    let arm = v3(spec.torque_origin) - v3(spec.centre);
    let axial = |s: &WallSample| axis.dot(&(v3(s.torque) + arm.cross(&v3(s.force))));
    let mut on_walls = 0.0;
    for name in &spec.drive_walls {
        let (_, samples) = traj
            .walls
            .iter()
            .find(|(n, _)| n == name)
            .ok_or_else(|| format!("the trajectory has no loads of wall `{name}`"))?;
        let inside: Vec<f64> = samples
            .iter()
            .filter(|s| s.time >= t0 && s.time <= t1)
            .map(axial)
            .collect();
        if inside.is_empty() {
            return Err(format!("wall `{name}` has no load samples in the window"));
        }
        on_walls += inside.iter().sum::<f64>() / inside.len() as f64;
    }
    Ok(-on_walls)
}

/// Measures a mill run over its last `options.revolutions` revolutions.
pub fn measure(
    traj: &Trajectory,
    spec: &MillSpec,
    options: &ProfileOptions,
) -> Result<Mill, String> {
    let section = Section::new(spec)?;
    let (t0, t1) = window(traj, spec, options.revolutions)?;
    let tolerance = 1e-9 * (t1 - t0);
    let frames: Vec<&Frame> = traj
        .frames
        .iter()
        .filter(|f| f.time >= t0 - tolerance)
        .collect();
    let d = frames
        .iter()
        .find_map(|f| mean_diameter(f))
        .ok_or("the frames in the window hold no particles")?;
    let occ = occupancy(
        &frames,
        spec,
        &section,
        options.cell_size.unwrap_or(d),
        options.shell_layer.unwrap_or(2.0 * d),
    )?;
    let profile = charge_profile(&occ, options.charge_threshold, options.surface_span)?;
    let (mut sx, mut sy, mut counted) = (0.0, 0.0, 0);
    for f in &frames {
        if let Some((x, y)) = mean_position(f, spec, &section)? {
            (sx, sy, counted) = (sx + x, sy + y, counted + 1);
        }
    }
    if counted == 0 {
        return Err("the drum holds no particles in the window".into());
    }
    let (cx, cy) = (sx / counted as f64, sy / counted as f64);
    let g = v3(spec.up).norm();
    let froude = spec.omega * spec.omega * (spec.diameter - d) / (2.0 * g);
    let lined = lines_whole_shell(&occ, &profile, options.charge_threshold);
    let centrifuged = froude >= 1.0 && lined;
    let com_angle_deg = (!centrifuged).then(|| cx.atan2(-cy).to_degrees());
    let torque = if spec.drive_walls.is_empty() {
        None
    } else {
        Some(drive_torque(traj, spec, t0 - tolerance, t1 + tolerance)?)
    };
    let rates: Vec<f64> = traj
        .series
        .iter()
        .filter(|r| r.time >= t0 - tolerance && r.time <= t1 + tolerance)
        .filter_map(|r| r.dissipation)
        .collect();
    let dissipation_w = (!rates.is_empty()).then(|| rates.iter().sum::<f64>() / rates.len() as f64);
    Ok(Mill {
        metrics: MillMetrics {
            power_w: torque.map(|t| t * spec.omega),
            torque_nm: torque,
            shoulder_angle_deg: profile.shoulder_deg,
            toe_angle_deg: profile.toe_deg,
            com_angle_deg,
            com_radius_m: cx.hypot(cy),
            froude,
            centrifuged,
            dynamic_repose_deg: profile.repose_deg,
            dissipation_w,
            bed_solid_fraction: profile.bed_solid_fraction,
            revolutions: options.revolutions,
            window_start_s: t0,
            window_end_s: t1,
            frames_averaged: frames.len(),
        },
        occupancy: occ,
        profile,
    })
}

/// Whether the charge lines the whole shell: every bin of the shell layer reaches the toe's
/// threshold, `charge_threshold` of the layer's level.
fn lines_whole_shell(occ: &Occupancy, profile: &ChargeProfile, charge_threshold: f64) -> bool {
    let threshold = charge_threshold * profile.shell_level;
    occ.shell.iter().all(|&f| f >= threshold)
}

impl MillMetrics {
    /// The metrics that are `None` because the charge gives them no meaning, by their name in
    /// metrics.json, each with why (a missing drive or dissipation rate is not reported, not
    /// undefined, and is left out).
    pub fn undefined(&self) -> Vec<(&'static str, String)> {
        let mut out = Vec::new();
        if self.com_angle_deg.is_none() {
            out.push((
                "com_angle_deg",
                format!(
                    "the charge is centrifuged (Froude number {:.3} ≥ 1 and it lines the whole \
                     shell): its centre of mass lies {:.4} m from the axis, so its angle has no \
                     meaning",
                    self.froude, self.com_radius_m
                ),
            ));
        }
        let why = if self.centrifuged {
            "the charge is centrifuged: it lines the whole shell"
        } else {
            "the charge touches all of the shell or none of it"
        };
        if self.toe_angle_deg.is_none() {
            out.push(("toe_angle_deg", format!("{why}, so it has no toe")));
        }
        if self.shoulder_angle_deg.is_none() {
            out.push((
                "shoulder_angle_deg",
                format!("{why}, so it has no shoulder"),
            ));
        }
        if self.dynamic_repose_deg.is_none() {
            out.push((
                "dynamic_repose_deg",
                if self.toe_angle_deg.is_none() {
                    format!("{why}, so it has no free surface between toe and shoulder")
                } else {
                    "no free surface could be fitted between toe and shoulder (fewer than three \
                     points of it, or a chord shorter than a cell)"
                        .to_string()
                },
            ));
        }
        out
    }
}

/// Writes the occupancy map as CSV (`i,j,x,y,solid_fraction`, cell centres in the section
/// frame), atomically.
pub fn write_occupancy_csv(path: &Path, occ: &Occupancy) -> io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "i,j,x,y,solid_fraction")?;
        for j in 0..occ.cells {
            for i in 0..occ.cells {
                let (x, y) = occ.cell_centre(i, j);
                writeln!(
                    w,
                    "{i},{j},{x},{y},{}",
                    occ.solid_fraction[j * occ.cells + i]
                )?;
            }
        }
        Ok(())
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::plots::{occupancy_maps, MapPanel};
    use crate::trajectory::SeriesRow;

    const RHO: f64 = 7800.0;
    /// Particle radius and lattice spacing, m: a simple cubic packing, solid fraction π/6.
    const R_P: f64 = 1e-3;
    const A: f64 = 2.0 * R_P;
    /// Drum radius: 50 lattice spacings.
    const R: f64 = 50.0 * A;
    /// Half-angle of the segment's arc for a 30 % fill, (2α − sin 2α)/2π = 0.3.
    const ALPHA_DEG: f64 = 71.5;
    /// Tilt of the segment (its chord's angle from the horizontal).
    const BETA_DEG: f64 = 35.0;

    fn spec(omega: f64) -> MillSpec {
        MillSpec {
            centre: [0.0; 3],
            axis: [0.0, 0.0, 1.0],
            up: [0.0, 1.0, 0.0],
            diameter: 2.0 * R,
            length: 4.0 * A,
            omega,
            drive_walls: vec!["shell".into(), "lifters".into()],
            torque_origin: [0.1, 0.0, 0.0],
            densities: vec![RHO],
        }
    }

    /// A frame of the lattice, offset by (ox, oy) spacings, keeping the spheres whose centre is
    /// inside the drum and satisfies `keep` (section coordinates, x towards the rising side);
    /// `mirror` flips world x (the section frame of a drum turning the other way).
    fn lattice_frame(
        time: f64,
        offset: (f64, f64),
        mirror: bool,
        keep: impl Fn(f64, f64) -> bool,
    ) -> Frame {
        let mut f = Frame {
            time,
            ..Frame::default()
        };
        let n = 52;
        for i in -n..=n {
            for j in -n..=n {
                let (x, y) = ((i as f64 + offset.0) * A, (j as f64 + offset.1) * A);
                if x.hypot(y) > R - R_P || !keep(x, y) {
                    continue;
                }
                for k in 0..4 {
                    let z = (k as f64 + 0.5) * A - 2.0 * A;
                    f.id.push(f.id.len() as u64);
                    f.material.push(0);
                    f.radius.push(R_P);
                    f.position.push([if mirror { -x } else { x }, y, z]);
                }
            }
        }
        let n = f.id.len();
        f.velocity = vec![[0.0; 3]; n];
        f.spin = vec![[0.0; 3]; n];
        f
    }

    /// The circular segment of half-angle α about the direction at β from straight down
    /// towards the rising side: |p| ≤ R and p·g ≥ R cos α.
    fn in_segment(x: f64, y: f64) -> bool {
        let b = BETA_DEG.to_radians();
        let g = (b.sin(), -b.cos());
        x * g.0 + y * g.1 >= R * ALPHA_DEG.to_radians().cos()
    }

    /// Frames every 0.7 s to 12.6 s: with ω = 1 rad/s the last two revolutions start at
    /// 0.034 s, so the first frame (the charge upside down) lies outside the window.
    fn segment_trajectory(mirror: bool) -> Trajectory {
        let mut frames = vec![lattice_frame(0.0, (0.0, 0.0), mirror, |x, y| {
            in_segment(x, -y)
        })];
        for k in 1..=18 {
            let offset = ((k % 4) as f64 / 4.0, ((k / 4) % 4) as f64 / 4.0);
            frames.push(lattice_frame(0.7 * k as f64, offset, mirror, in_segment));
        }
        Trajectory {
            frames,
            ..Trajectory::default()
        }
    }

    /// A synthetic charge filling a known circular segment (docs/verification.md §5's charge
    /// profile): toe and shoulder at the chord's ends (270° + β ∓ α), the centre of mass at β
    /// from the vertical, the free surface at the chord's angle β, and the map's solid fraction
    /// π/6 inside (exact: the lattice repeats with the cell) and 0 outside.
    fn check_segment(m: &Mill) {
        let toe = 270.0 + BETA_DEG - ALPHA_DEG;
        let shoulder = 270.0 + BETA_DEG + ALPHA_DEG - 360.0;
        let got = m.metrics;
        // Within the shell layer's inward bias, w/(2R tan α) = 0.38° here, and a bin's width.
        assert!((got.toe_angle_deg.unwrap() - toe).abs() < 0.6, "{got:?}");
        assert!(
            (got.shoulder_angle_deg.unwrap() - shoulder).abs() < 0.6,
            "{got:?}"
        );
        assert!(
            (got.com_angle_deg.unwrap() - BETA_DEG).abs() < 0.3,
            "{got:?}"
        );
        assert!(
            (got.dynamic_repose_deg.unwrap() - BETA_DEG).abs() < 0.5,
            "{got:?}"
        );
        assert_eq!(got.frames_averaged, 18);
        let occ = &m.occupancy;
        let solid = std::f64::consts::PI / 6.0;
        assert!((got.bed_solid_fraction - solid).abs() < 1e-9, "{got:?}");
        let b = BETA_DEG.to_radians();
        let deep = occ.at(0.8 * R * b.sin(), -0.8 * R * b.cos());
        assert!((deep - solid).abs() < 1e-9, "{deep}");
        assert_eq!(occ.at(0.0, 0.5 * R), 0.0);
    }

    #[test]
    fn segment_charge_profile() {
        let m = measure(
            &segment_trajectory(false),
            &spec(1.0),
            &ProfileOptions::default(),
        );
        let mut spec = spec(1.0);
        spec.drive_walls.clear();
        let m2 = measure(
            &segment_trajectory(false),
            &spec,
            &ProfileOptions::default(),
        )
        .unwrap();
        assert_eq!(m2.metrics.power_w, None);
        // Without wall loads in the trajectory the named drive walls are an error.
        let e = m.unwrap_err();
        assert!(e.contains("no loads of wall `shell`"), "{e}");
        check_segment(&m2);
    }

    /// A drum turning the other way, with the charge mirrored, measures the same angles: they
    /// follow the rotation (module doc).
    #[test]
    fn angles_follow_the_rotation() {
        let mut spec = spec(-1.0);
        spec.drive_walls.clear();
        let m = measure(&segment_trajectory(true), &spec, &ProfileOptions::default()).unwrap();
        check_segment(&m);
    }

    fn sample(time: f64, force: [f64; 3], torque: [f64; 3]) -> WallSample {
        WallSample {
            time,
            force,
            torque,
        }
    }

    /// docs/verification.md §5: P = τ ω, τ the axial torque the drive supplies, the opposite of the
    /// particles' torque on shell and lifters; torques about another point are moved to the
    /// axis with (o − c) × F. Samples outside the window, and walls not driven, do not count.
    #[test]
    fn torque_and_power_signs() {
        let (tau0, f) = (3.0, 5.0);
        for omega in [1.0, -1.0] {
            let mut traj = segment_trajectory(omega < 0.0);
            let wild = sample(0.0, [0.0; 3], [0.0, 0.0, 1e6]);
            traj.walls = vec![
                (
                    "shell".into(),
                    vec![
                        wild,
                        sample(6.0, [0.0; 3], [0.0, 0.0, -omega * tau0]),
                        sample(12.6, [0.0; 3], [0.0, 0.0, -omega * tau0]),
                    ],
                ),
                (
                    "lifters".into(),
                    vec![wild, sample(7.0, [0.0, f, 0.0], [0.0; 3])],
                ),
                (
                    "end".into(),
                    vec![wild, sample(7.0, [0.0; 3], [0.0, 0.0, 1e6])],
                ),
            ];
            traj.series = [0.0, 5.0, 10.0]
                .iter()
                .map(|&t| SeriesRow {
                    time: t,
                    dissipation: Some(if t == 0.0 { 1e6 } else { t }),
                    ..SeriesRow::default()
                })
                .collect();
            let m = measure(&traj, &spec(omega), &ProfileOptions::default()).unwrap();
            // On the walls: −ω τ0 from the shell, 0.1 f from the lifters' force about o.
            let drive = omega * tau0 - 0.1 * f;
            let got = m.metrics;
            assert!((got.torque_nm.unwrap() - drive).abs() < 1e-12, "{got:?}");
            assert!(
                (got.power_w.unwrap() - drive * omega).abs() < 1e-12,
                "{got:?}"
            );
            assert_eq!(got.dissipation_w, Some(7.5));
        }
    }

    #[test]
    fn degenerate_mills_are_errors() {
        let traj = segment_trajectory(false);
        let opts = ProfileOptions::default();
        let mut s = spec(0.0);
        s.drive_walls.clear();
        assert!(measure(&traj, &s, &opts)
            .unwrap_err()
            .contains("no revolutions"));
        s.omega = 1.0;
        let long = ProfileOptions {
            revolutions: 3.0,
            ..opts
        };
        assert!(measure(&traj, &s, &long)
            .unwrap_err()
            .contains("covers 2.01"));
        let empty = Trajectory {
            frames: vec![
                Frame::default(),
                Frame {
                    time: 13.0,
                    ..Frame::default()
                },
            ],
            ..Trajectory::default()
        };
        assert!(measure(&empty, &s, &opts).is_err());
        assert!(measure(&Trajectory::default(), &s, &opts).is_err());
        let mut vertical = s.clone();
        vertical.axis = [0.0, 2.0, 0.0];
        assert!(measure(&traj, &vertical, &opts)
            .unwrap_err()
            .contains("vertical"));
        let fine = ProfileOptions {
            cell_size: Some(1e-6),
            ..opts
        };
        assert!(measure(&traj, &s, &fine).unwrap_err().contains("more than"));
        let mut light = s.clone();
        light.densities.clear();
        assert!(measure(&traj, &light, &opts).is_err());
        // A charge outside the drum's length is no charge.
        let mut short = s.clone();
        short.centre = [0.0, 0.0, 1.0];
        assert!(measure(&traj, &short, &opts).is_err());
    }

    /// A ring of charge along the shell over 16 frames, seen by a drum turning at `fraction`
    /// of its critical speed (Fr = fraction²; `spec`'s |g| is 1 m/s²).
    fn ring(fraction: f64) -> Mill {
        // ω_c = √(2g/(D − d)) with d the lattice's sphere diameter.
        let critical = (2.0 / (2.0 * R - 2.0 * R_P)).sqrt();
        let mut s = spec(fraction * critical);
        s.drive_walls.clear();
        // The frames span the two revolutions of the window.
        let period = 2.0 * PI / s.omega;
        let frames = (0..=16)
            .map(|k| {
                let offset = ((k % 4) as f64 / 4.0, ((k / 4) % 4) as f64 / 4.0);
                let time = 2.0 * period * k as f64 / 16.0;
                lattice_frame(time, offset, false, |x, y| x.hypot(y) > 0.8 * R)
            })
            .collect();
        let traj = Trajectory {
            frames,
            ..Trajectory::default()
        };
        measure(&traj, &s, &ProfileOptions::default()).unwrap()
    }

    /// A charge spread round the whole shell above the critical speed is centrifuged: no toe,
    /// shoulder, free surface nor centre-of-mass angle, each `null` with its reason; its centre
    /// of mass lies on the axis.
    #[test]
    fn centrifuged_charge_has_no_toe() {
        let m = ring(1.2);
        assert_eq!(m.metrics.toe_angle_deg, None);
        assert_eq!(m.metrics.shoulder_angle_deg, None);
        assert_eq!(m.metrics.dynamic_repose_deg, None);
        assert!(
            (m.metrics.froude - 1.44).abs() < 1e-12,
            "{}",
            m.metrics.froude
        );
        assert!(m.metrics.centrifuged);
        assert_eq!(m.metrics.com_angle_deg, None);
        // The ring is symmetric about the axis but for the lattice's offsets.
        assert!(
            m.metrics.com_radius_m < 0.02 * R,
            "{}",
            m.metrics.com_radius_m
        );
        let json = serde_json::to_value(m.metrics).unwrap();
        for key in [
            "power_w",
            "torque_nm",
            "shoulder_angle_deg",
            "toe_angle_deg",
            "com_angle_deg",
            "com_radius_m",
            "froude",
            "centrifuged",
            "dynamic_repose_deg",
            "dissipation_w",
        ] {
            assert!(json.get(key).is_some(), "{key}");
        }
        let why: Vec<&str> = m.metrics.undefined().iter().map(|(k, _)| *k).collect();
        assert_eq!(
            why,
            [
                "com_angle_deg",
                "toe_angle_deg",
                "shoulder_angle_deg",
                "dynamic_repose_deg"
            ]
        );
    }

    /// The same ring below the critical speed is not centrifuged (gravity would pull it off
    /// the top of the shell): its centre-of-mass angle is reported.
    #[test]
    fn ring_below_critical_speed_is_not_centrifuged() {
        let m = ring(0.9);
        assert!(m.metrics.froude < 1.0);
        assert!(!m.metrics.centrifuged);
        assert!(m.metrics.com_angle_deg.is_some());
        assert_eq!(
            m.metrics.undefined().len(),
            3,
            "{:?}",
            m.metrics.undefined()
        );
    }

    /// The chord stencil deposits each sphere's whole volume.
    #[test]
    fn stencil_weights_sum_to_one() {
        let s = chord_stencil();
        assert!((s.iter().map(|p| p.2).sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(s.len() > 100);
    }

    #[test]
    fn writes_csv_and_maps() {
        let dir = tempfile::tempdir().unwrap();
        let mut s = spec(1.0);
        s.drive_walls.clear();
        let m = measure(&segment_trajectory(false), &s, &ProfileOptions::default()).unwrap();
        let csv = dir.path().join("occupancy.csv");
        write_occupancy_csv(&csv, &m.occupancy).unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(
            text.starts_with("i,j,x,y,solid_fraction\n0,0,"),
            "{}",
            &text[..40]
        );
        assert_eq!(text.lines().count(), m.occupancy.cells.pow(2) + 1);
        let one = [MapPanel {
            label: "segment, J = 0.3",
            occupancy: &m.occupancy,
            profile: Some(&m.profile),
        }];
        occupancy_maps(&dir.path().join("map.png"), "occupancy", &one).unwrap();
        let three = [
            one[0],
            one[0],
            MapPanel {
                profile: None,
                ..one[0]
            },
        ];
        occupancy_maps(&dir.path().join("maps.png"), "speed series", &three).unwrap();
        assert!(occupancy_maps(&dir.path().join("none.png"), "none", &[]).is_err());
        for name in ["map.png", "maps.png"] {
            let bytes = std::fs::read(dir.path().join(name)).unwrap();
            assert!(bytes.starts_with(b"\x89PNG"), "{name}");
        }
    }
}
