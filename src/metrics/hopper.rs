//! Hopper discharge metrics from the common trajectory of any engine (docs/verification.md §4).
//!
//! - **Discharged mass against time.** A particle is discharged the first frame its centre lies
//!   more than its radius below the orifice plane (it has then wholly left the bin), and is
//!   counted once, whatever it does after (a bounce on the container floor can lift it back
//!   above the plane). A particle that was in the bin and is missing from a later frame (an
//!   engine's removal plane below the outlet took it) is discharged at the first frame it is
//!   missing. Particles already below the plane when the orifice opens are not counted: they
//!   never left through it. A particle inserted after the opening counts once it leaves.
//! - **Steady rate W**: the slope of a least-squares line through the curve's points whose mass
//!   lies in a window of the finally discharged mass, 20 %–80 % by default (docs/verification.md §4),
//!   with R² reported.
//! - **Bulk density ρ_b** of the packing before opening: the mass inside a measuring region
//!   (a box or a cylinder the caller places inside the bin, a few d from the walls and below the
//!   free surface) over the region's volume. A sphere wholly inside counts fully and one wholly
//!   outside not at all; a sphere cut by the region's boundary counts the fraction of a fixed
//!   cubic lattice of [`LATTICE`]³ sub-points in its bounding cube (those inside the sphere,
//!   about 2 200) that fall inside the region. That share is exact for a sphere halved by a
//!   face; for other cuts it is a staircase in the face's position, off by up to ±4.5 % of the
//!   sphere's volume, but the midpoint rule makes those errors average out over the hundreds
//!   of spheres a region's faces cut at all offsets (a cylinder 18 d across and 20 d long in a
//!   cubic packing reads π/6 within 6·10⁻⁴). Exact partial-sphere volumes exist for a
//!   half-space but not for a cylinder's curved face, and one method for both shapes keeps the
//!   two regions comparable.
//! - **Beverloo fit** over a series of orifice sizes D₀ (docs/verification.md §4):
//!   W = C ρ_b √g (D₀ − k d)^p with p = 5/2 for a circular orifice in a flat-bottomed 3-D bin
//!   and p = 3/2 for a slot (W then per unit slot length). Raising both sides to 1/p gives the
//!   straight line W^(1/p) = A (D₀ − k d), A = (C ρ_b √g)^(1/p), so a least-squares line
//!   through (D₀, W^(1/p)) gives k = −intercept/(slope·d) and C = slope^p/(ρ_b √g); its R² is
//!   reported. The exponent is then fitted freely as the slope of ln W against ln(D₀ − k d),
//!   which docs/verification.md §4 asks to be 2.5 ± 0.15.

use std::collections::BTreeMap;
use std::io::{self, Write};
use std::path::Path;

use nalgebra::Vector3;
use serde::Serialize;

use super::fit::{fit_line, Line};
use crate::io::atomic::write_atomic;
use crate::io::frame::Frame;
use crate::physics::conversions::sphere_mass;
use crate::plot::{line_chart, Series};
use crate::trajectory::Trajectory;

/// Sub-points per sphere diameter of the lattice that measures a cut sphere's share of a
/// region (2 176 of them fall inside the sphere).
pub const LATTICE: usize = 16;

/// Where the orifice is and what the particles weigh.
#[derive(Clone, Debug, PartialEq)]
pub struct DischargeSpec {
    /// Height of the orifice plane, up·x, m.
    pub orifice_height: f64,
    /// Direction against gravity (need not be a unit vector).
    pub up: [f64; 3],
    /// Density of each material, by material index, kg/m³.
    pub densities: Vec<f64>,
    /// Time the orifice opens, s.
    pub open_time: f64,
    /// The steady window as fractions of the finally discharged mass, (0.2, 0.8) by default.
    pub window: [f64; 2],
    /// Where to measure the bulk density before opening; `None` skips it.
    pub bulk_region: Option<Region>,
}

/// The default steady window, fractions of the finally discharged mass (docs/verification.md §4).
pub const STEADY_WINDOW: [f64; 2] = [0.2, 0.8];

/// A measuring region for the bulk density.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Region {
    /// An axis-aligned box.
    Box {
        /// Lower corner, m.
        min: [f64; 3],
        /// Upper corner, m.
        max: [f64; 3],
    },
    /// A right circular cylinder.
    Cylinder {
        /// Centre of one end face, m.
        base: [f64; 3],
        /// Direction from that face to the other (need not be a unit vector).
        axis: [f64; 3],
        /// Radius, m.
        radius: f64,
        /// Length along the axis, m.
        length: f64,
    },
}

/// Where a sphere lies with respect to a region.
enum Overlap {
    Inside,
    Outside,
    Cut,
}

impl Region {
    /// Checks the region has a positive volume.
    fn check(&self) -> Result<(), String> {
        let ok = match self {
            Region::Box { min, max } => (0..3).all(|k| max[k] > min[k]),
            Region::Cylinder {
                axis,
                radius,
                length,
                ..
            } => v3(*axis).norm() > 0.0 && *radius > 0.0 && *length > 0.0,
        };
        if ok {
            Ok(())
        } else {
            Err(format!("the measuring region {self:?} has no volume"))
        }
    }

    /// Volume, m³.
    pub fn volume(&self) -> f64 {
        match self {
            Region::Box { min, max } => (0..3).map(|k| max[k] - min[k]).product(),
            Region::Cylinder { radius, length, .. } => {
                std::f64::consts::PI * radius * radius * length
            }
        }
    }

    /// Whether a point lies inside.
    fn contains(&self, p: &Vector3<f64>) -> bool {
        match self {
            Region::Box { min, max } => (0..3).all(|k| p[k] >= min[k] && p[k] <= max[k]),
            Region::Cylinder {
                base,
                axis,
                radius,
                length,
            } => {
                let (s, rho) = cylinder_coordinates(base, axis, p);
                (0.0..=*length).contains(&s) && rho <= *radius
            }
        }
    }

    /// Whether a sphere lies wholly inside, wholly outside, or across the boundary.
    fn overlap(&self, c: &Vector3<f64>, r: f64) -> Overlap {
        match self {
            Region::Box { min, max } => {
                if (0..3).any(|k| c[k] + r < min[k] || c[k] - r > max[k]) {
                    Overlap::Outside
                } else if (0..3).all(|k| c[k] - r >= min[k] && c[k] + r <= max[k]) {
                    Overlap::Inside
                } else {
                    Overlap::Cut
                }
            }
            Region::Cylinder {
                base,
                axis,
                radius,
                length,
            } => {
                let (s, rho) = cylinder_coordinates(base, axis, c);
                if s + r < 0.0 || s - r > *length || rho - r > *radius {
                    Overlap::Outside
                } else if s - r >= 0.0 && s + r <= *length && rho + r <= *radius {
                    Overlap::Inside
                } else {
                    Overlap::Cut
                }
            }
        }
    }
}

/// Axial and radial coordinates of `p` about a cylinder's axis.
fn cylinder_coordinates(base: &[f64; 3], axis: &[f64; 3], p: &Vector3<f64>) -> (f64, f64) {
    let a = v3(*axis).normalize();
    let d = p - v3(*base);
    let s = d.dot(&a);
    (s, (d - a * s).norm())
}

fn v3(a: [f64; 3]) -> Vector3<f64> {
    Vector3::new(a[0], a[1], a[2])
}

/// The unit-sphere lattice: sub-points at cell centres of a [`LATTICE`]³ grid over [−1, 1]³,
/// those inside the unit sphere. Cell centres avoid the planes through the centre, so a sphere
/// halved by a face counts exactly half.
fn unit_ball_lattice() -> Vec<Vector3<f64>> {
    let h = 2.0 / LATTICE as f64;
    let at = |k: usize| -1.0 + (k as f64 + 0.5) * h;
    let mut pts = Vec::new();
    for i in 0..LATTICE {
        for j in 0..LATTICE {
            for k in 0..LATTICE {
                let q = Vector3::new(at(i), at(j), at(k));
                if q.norm_squared() < 1.0 {
                    pts.push(q);
                }
            }
        }
    }
    pts
}

/// Mass of particle `i` of `frame`.
fn particle_mass(frame: &Frame, i: usize, densities: &[f64]) -> Result<f64, String> {
    let m = frame.material[i] as usize;
    let rho = densities.get(m).ok_or_else(|| {
        format!(
            "particle {} has material {m} but only {} densities were given",
            frame.id[i],
            densities.len()
        )
    })?;
    Ok(sphere_mass(*rho, frame.radius[i]))
}

/// Bulk density of the particles of `frame` in `region`, kg/m³ (the module doc says how cut
/// spheres are counted).
pub fn bulk_density(frame: &Frame, densities: &[f64], region: &Region) -> Result<f64, String> {
    frame.check_consistent()?;
    region.check()?;
    let lattice = unit_ball_lattice();
    let mut mass = 0.0;
    for i in 0..frame.len() {
        let c = v3(frame.position[i]);
        let r = frame.radius[i];
        let share = match region.overlap(&c, r) {
            Overlap::Outside => continue,
            Overlap::Inside => 1.0,
            Overlap::Cut => {
                let inside = lattice
                    .iter()
                    .filter(|q| region.contains(&(c + *q * r)))
                    .count();
                inside as f64 / lattice.len() as f64
            }
        };
        mass += share * particle_mass(frame, i, densities)?;
    }
    Ok(mass / region.volume())
}

/// Discharged mass against time, from the frame at (or last before) the opening onwards.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct DischargeCurve {
    /// Time the orifice opened, s.
    pub open_time: f64,
    /// (time, discharged mass) at each frame, s and kg; the first point has zero mass.
    pub points: Vec<(f64, f64)>,
}

impl DischargeCurve {
    /// The mass discharged by the last frame, kg (0 for an empty curve).
    pub fn final_mass(&self) -> f64 {
        self.points.last().map_or(0.0, |p| p.1)
    }
}

/// What is known of a particle while the discharge is counted.
enum Tracked {
    /// Seen in the bin, with its mass, at the frame of this index.
    InBin { mass: f64, seen: usize },
    /// Discharged already, or below the plane at the opening: never counted (again).
    Done,
}

/// The unit vector of `up`, or an error for a zero or non-finite vector.
fn unit(up: [f64; 3], what: &str) -> Result<Vector3<f64>, String> {
    let u = v3(up);
    let n = u.norm();
    if n > 0.0 && n.is_finite() {
        Ok(u / n)
    } else {
        Err(format!("{what} {up:?} has no direction"))
    }
}

/// The discharged mass against time (the module doc gives the counting rules).
///
/// Frames must be in time order, and one must lie at or before `spec.open_time`: without it
/// nothing says which particles were in the bin when the orifice opened.
pub fn discharge_curve(frames: &[Frame], spec: &DischargeSpec) -> Result<DischargeCurve, String> {
    let up = unit(spec.up, "the up direction")?;
    if frames.windows(2).any(|w| w[1].time < w[0].time) {
        return Err("the frames are not in time order".into());
    }
    let Some(start) = frames.iter().rposition(|f| f.time <= spec.open_time) else {
        return Err(format!(
            "no frame at or before the opening at t = {} s",
            spec.open_time
        ));
    };
    // Ordered by id, so masses are summed in one order whatever the engine: the result is
    // bitwise reproducible.
    let mut tracked: BTreeMap<u64, Tracked> = BTreeMap::new();
    let mut discharged = 0.0;
    let mut points = Vec::with_capacity(frames.len() - start);
    for (k, frame) in frames.iter().enumerate() {
        frame.check_consistent()?;
        for i in 0..frame.len() {
            let below = up.dot(&v3(frame.position[i])) < spec.orifice_height - frame.radius[i];
            match tracked.get_mut(&frame.id[i]) {
                // After the opening, a particle seen before either leaves now or stays.
                Some(state) if k > start => {
                    if let Tracked::InBin { mass, seen } = state {
                        if below {
                            discharged += *mass;
                            *state = Tracked::Done;
                        } else {
                            *seen = k;
                        }
                    }
                }
                // Up to the opening, and for particles inserted after it, only record who
                // is in the bin now.
                _ => {
                    let state = if below {
                        Tracked::Done
                    } else {
                        Tracked::InBin {
                            mass: particle_mass(frame, i, &spec.densities)?,
                            seen: k,
                        }
                    };
                    tracked.insert(frame.id[i], state);
                }
            }
        }
        if k < start {
            continue;
        }
        if k > start {
            // Particles in the bin at the previous frame that this frame lacks were removed
            // below the outlet.
            for state in tracked.values_mut() {
                if let Tracked::InBin { mass, seen } = *state {
                    if seen < k {
                        discharged += mass;
                        *state = Tracked::Done;
                    }
                }
            }
        }
        points.push((frame.time, discharged));
    }
    Ok(DischargeCurve {
        open_time: spec.open_time,
        points,
    })
}

/// The steady discharge rate and its fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SteadyRate {
    /// W, the slope of the fitted line, kg/s.
    pub rate: f64,
    /// The fitted line, mass against time.
    pub line: Line,
    /// The window, as masses, kg.
    pub mass_window: [f64; 2],
    /// First and last times of the points fitted, s.
    pub time_window: [f64; 2],
    /// How many points were fitted.
    pub points: usize,
}

/// W as the slope over the points whose mass lies within `window` (fractions of the finally
/// discharged mass), docs/verification.md §4.
pub fn steady_rate(curve: &DischargeCurve, window: [f64; 2]) -> Result<SteadyRate, String> {
    let [lo, hi] = window;
    if !(0.0..1.0).contains(&lo) || !(lo..=1.0).contains(&hi) || hi <= lo {
        return Err(format!(
            "the steady window {window:?} must satisfy 0 ≤ start < end ≤ 1"
        ));
    }
    let total = curve.final_mass();
    if total <= 0.0 {
        return Err("nothing was discharged".into());
    }
    let mass_window = [lo * total, hi * total];
    let pts: Vec<(f64, f64)> = curve
        .points
        .iter()
        .copied()
        .filter(|p| p.1 >= mass_window[0] && p.1 <= mass_window[1])
        .collect();
    if pts.len() < 3 {
        return Err(format!(
            "only {} frames fall in the steady window {:.0}–{:.0} % of the discharged mass; \
             write snapshots more often",
            pts.len(),
            100.0 * lo,
            100.0 * hi
        ));
    }
    let line = fit_line(&pts).ok_or("the frames in the steady window share one time")?;
    Ok(SteadyRate {
        rate: line.slope,
        line,
        mass_window,
        time_window: [pts[0].0, pts[pts.len() - 1].0],
        points: pts.len(),
    })
}

/// The discharge metrics of one run, as `metrics.json` names them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct DischargeMetrics {
    /// Steady discharge rate W, kg/s.
    pub discharge_rate_kg_s: f64,
    /// R² of the steady fit.
    pub discharge_r2: f64,
    /// Bulk density before opening, kg/m³ (`None` without a measuring region).
    pub bulk_density: Option<f64>,
    /// Mass discharged by the end of the run, kg.
    pub discharged_mass_kg: f64,
    /// Start of the steady window, s.
    pub window_start_s: f64,
    /// End of the steady window, s.
    pub window_end_s: f64,
}

/// Everything measured of one discharge: the metrics, and the curve and fit to write and plot.
#[derive(Clone, Debug, PartialEq)]
pub struct Discharge {
    /// The numbers for `metrics.json`.
    pub metrics: DischargeMetrics,
    /// Discharged mass against time.
    pub curve: DischargeCurve,
    /// The steady fit.
    pub steady: SteadyRate,
}

/// Measures a discharge from a trajectory's frames; the bulk density comes from the last frame
/// at or before the opening.
pub fn measure(traj: &Trajectory, spec: &DischargeSpec) -> Result<Discharge, String> {
    let curve = discharge_curve(&traj.frames, spec)?;
    let steady = steady_rate(&curve, spec.window)?;
    let bulk_density = match &spec.bulk_region {
        Some(region) => {
            // discharge_curve has checked such a frame exists.
            let before = traj
                .frames
                .iter()
                .rfind(|f| f.time <= spec.open_time)
                .ok_or("no frame before the opening")?;
            Some(bulk_density(before, &spec.densities, region)?)
        }
        None => None,
    };
    Ok(Discharge {
        metrics: DischargeMetrics {
            discharge_rate_kg_s: steady.rate,
            discharge_r2: steady.line.r2,
            bulk_density,
            discharged_mass_kg: curve.final_mass(),
            window_start_s: steady.time_window[0],
            window_end_s: steady.time_window[1],
        },
        curve,
        steady,
    })
}

/// The shape of the orifice, which sets the Beverloo exponent.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Orifice {
    /// A circular orifice in a flat-bottomed 3-D bin: exponent 5/2, W in kg/s.
    Circular,
    /// A slot, or a quasi-2-D bin: exponent 3/2, W per unit slot length in kg/(s·m).
    Slot,
}

impl Orifice {
    /// The exponent p of (D₀ − k d) (docs/verification.md §4).
    pub fn exponent(self) -> f64 {
        match self {
            Orifice::Circular => 2.5,
            Orifice::Slot => 1.5,
        }
    }
}

/// A Beverloo fit over a series of orifice sizes, as `metrics.json` names it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BeverlooFit {
    /// C of W = C ρ_b √g (D₀ − k d)^p.
    #[serde(rename = "beverloo_c")]
    pub c: f64,
    /// k, the empty annulus in particle diameters.
    #[serde(rename = "beverloo_k")]
    pub k: f64,
    /// The exponent fitted freely on ln W against ln(D₀ − k d).
    #[serde(rename = "beverloo_exponent")]
    pub exponent: f64,
    /// R² of the linearised fit W^(1/p) against D₀.
    #[serde(rename = "beverloo_r2")]
    pub r2: f64,
    /// R² of the free exponent's fit.
    #[serde(rename = "beverloo_exponent_r2")]
    pub exponent_r2: f64,
    /// The orifice shape fitted for (p = 5/2 or 3/2).
    #[serde(rename = "beverloo_orifice")]
    pub orifice: Orifice,
    /// The bulk density used, kg/m³.
    #[serde(skip)]
    pub bulk_density: f64,
    /// The gravitational acceleration used, m/s².
    #[serde(skip)]
    pub gravity: f64,
    /// The particle diameter used, m.
    #[serde(skip)]
    pub diameter: f64,
}

impl BeverlooFit {
    /// The fitted rate at orifice size `d0`, kg/s (0 below k d, where nothing flows).
    pub fn rate(&self, d0: f64) -> f64 {
        let gap = (d0 - self.k * self.diameter).max(0.0);
        self.c * self.bulk_density * self.gravity.sqrt() * gap.powf(self.orifice.exponent())
    }
}

/// Fits Beverloo's law to `(D₀, W)` pairs, m and kg/s (the module doc gives the method).
///
/// At least three orifice sizes are needed (two always lie on a line); every W must be
/// positive and every D₀ larger than the fitted k d.
pub fn beverloo_fit(
    points: &[(f64, f64)],
    bulk_density: f64,
    gravity: f64,
    diameter: f64,
    orifice: Orifice,
) -> Result<BeverlooFit, String> {
    if points.len() < 3 {
        return Err(format!(
            "a Beverloo fit needs at least 3 orifice sizes, got {}",
            points.len()
        ));
    }
    for (name, v) in [
        ("bulk density", bulk_density),
        ("gravity", gravity),
        ("particle diameter", diameter),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(format!("the {name} must be positive, got {v}"));
        }
    }
    if let Some(p) = points.iter().find(|p| !(p.1 > 0.0 && p.0.is_finite())) {
        return Err(format!("orifice D0 = {} m has a rate of {} kg/s", p.0, p.1));
    }
    let p = orifice.exponent();
    let linear: Vec<(f64, f64)> = points
        .iter()
        .map(|&(d0, w)| (d0, w.powf(1.0 / p)))
        .collect();
    let line = fit_line(&linear).ok_or("all orifices have the same size")?;
    if line.slope <= 0.0 {
        return Err("the rate does not grow with the orifice size".into());
    }
    let k = -line.intercept / (line.slope * diameter);
    let c = line.slope.powf(p) / (bulk_density * gravity.sqrt());
    if let Some(q) = points.iter().find(|q| q.0 <= k * diameter) {
        return Err(format!(
            "orifice D0 = {} m is not larger than the fitted k d = {} m",
            q.0,
            k * diameter
        ));
    }
    let logs: Vec<(f64, f64)> = points
        .iter()
        .map(|&(d0, w)| ((d0 - k * diameter).ln(), w.ln()))
        .collect();
    let free = fit_line(&logs).ok_or("the orifice sizes give one value of D0 − k d")?;
    Ok(BeverlooFit {
        c,
        k,
        exponent: free.slope,
        r2: line.r2,
        exponent_r2: free.r2,
        orifice,
        bulk_density,
        gravity,
        diameter,
    })
}

/// Writes the discharge curve as CSV (`time,discharged_mass_kg`), atomically.
pub fn write_discharge_csv(path: &Path, curve: &DischargeCurve) -> io::Result<()> {
    write_atomic(path, |w| {
        writeln!(w, "time,discharged_mass_kg")?;
        for (t, m) in &curve.points {
            writeln!(w, "{t},{m}")?;
        }
        Ok(())
    })
}

/// `v` with `digits` significant digits, in plain notation (a rate of 0.003142 kg/s, not 0.0031).
fn significant(v: f64, digits: i32) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (digits - 1 - v.abs().log10().floor() as i32).max(0);
    format!("{v:.*}", decimals as usize)
}

/// The steady window drawn as a rectangle: the fitted times by the window's masses.
fn window_outline(steady: &SteadyRate) -> Vec<(f64, f64)> {
    let [t0, t1] = steady.time_window;
    let [m0, m1] = steady.mass_window;
    vec![(t0, m0), (t0, m1), (t1, m1), (t1, m0), (t0, m0)]
}

/// Plots a discharge curve with the fitted steady line and the window, as a PNG.
pub fn plot_discharge(
    path: &Path,
    title: &str,
    curve: &DischargeCurve,
    steady: &SteadyRate,
) -> io::Result<()> {
    let [t0, t1] = steady.time_window;
    // The fitted line a little beyond the window on both sides, so it reads as a line.
    let pad = 0.15 * (t1 - t0);
    let fit = vec![
        (t0 - pad, steady.line.at(t0 - pad)),
        (t1 + pad, steady.line.at(t1 + pad)),
    ];
    let lo = 100.0 * steady.mass_window[0] / curve.final_mass();
    let hi = 100.0 * steady.mass_window[1] / curve.final_mass();
    line_chart(
        path,
        title,
        "time, s",
        "discharged mass, kg",
        &[
            Series::line("discharged mass", curve.points.clone()),
            Series::line(
                format!(
                    "steady fit W = {} kg/s, R² = {:.4}",
                    significant(steady.rate, 4),
                    steady.line.r2
                ),
                fit,
            ),
            Series::line(
                format!("steady window {lo:.0}–{hi:.0} % of the mass"),
                window_outline(steady),
            ),
        ],
    )
}

/// Plots the discharge curves of an orifice series against the time since each opened.
pub fn plot_discharge_series(
    path: &Path,
    title: &str,
    runs: &[(String, &DischargeCurve)],
) -> io::Result<()> {
    let series: Vec<Series> = runs
        .iter()
        .map(|(label, c)| {
            Series::line(
                label.clone(),
                c.points
                    .iter()
                    .map(|&(t, m)| (t - c.open_time, m))
                    .collect(),
            )
        })
        .collect();
    line_chart(
        path,
        title,
        "time since opening, s",
        "discharged mass, kg",
        &series,
    )
}

/// Plots the measured rates against orifice size with the fitted Beverloo law.
pub fn plot_beverloo(
    path: &Path,
    title: &str,
    points: &[(f64, f64)],
    fit: &BeverlooFit,
) -> io::Result<()> {
    let d_max = points.iter().map(|p| p.0).fold(0.0, f64::max) * 1.05;
    let d_min = fit.k * fit.diameter;
    let curve: Vec<(f64, f64)> = (0..=100)
        .map(|i| {
            let d0 = d_min + (d_max - d_min) * i as f64 / 100.0;
            (d0, fit.rate(d0))
        })
        .collect();
    line_chart(
        path,
        title,
        "orifice size D0, m",
        "discharge rate W, kg/s",
        &[
            Series::line(
                format!(
                    "Beverloo C = {:.3}, k = {:.2} (free exponent {:.2})",
                    fit.c, fit.k, fit.exponent
                ),
                curve,
            ),
            Series::points("measured", points.to_vec()),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const RHO: f64 = 2500.0;

    fn frame(time: f64, particles: &[(u64, [f64; 3])], radius: f64) -> Frame {
        let n = particles.len();
        Frame {
            step: (time * 1e4) as u64,
            time,
            id: particles.iter().map(|p| p.0).collect(),
            material: vec![0; n],
            radius: vec![radius; n],
            position: particles.iter().map(|p| p.1).collect(),
            velocity: vec![[0.0; 3]; n],
            spin: vec![[0.0; 3]; n],
        }
    }

    fn spec(open_time: f64) -> DischargeSpec {
        DischargeSpec {
            orifice_height: 0.0,
            up: [0.0, 0.0, 2.0],
            densities: vec![RHO],
            open_time,
            window: STEADY_WINDOW,
            bulk_region: None,
        }
    }

    /// 100 particles above the orifice; from t = 1 s three of them leave between frames, and
    /// each frame is 0.01 s: a constant rate.
    fn constant_rate() -> (Vec<Frame>, f64) {
        let r = 1e-3;
        let mut frames = Vec::new();
        for k in 0..=40 {
            let t = 1.0 + 0.01 * (k as f64 - 5.0);
            let gone = if t <= 1.0 { 0 } else { 3 * (k - 5) };
            let ps: Vec<(u64, [f64; 3])> = (0..100u64)
                .map(|id| {
                    let z = if (id as usize) < gone { -0.05 } else { 0.05 };
                    (id, [0.0, 0.0, z])
                })
                .collect();
            frames.push(frame(t, &ps, r));
        }
        (frames, 3.0 * sphere_mass(RHO, r) / 0.01)
    }

    /// docs/verification.md §4: W is the slope of discharged mass against time over the steady
    /// window; a constant-rate discharge gives it exactly, with R² = 1.
    #[test]
    fn constant_rate_gives_w_exactly() {
        let (frames, w) = constant_rate();
        let traj = Trajectory {
            frames,
            ..Trajectory::default()
        };
        let d = measure(&traj, &spec(1.0)).unwrap();
        assert!((d.metrics.discharge_rate_kg_s / w - 1.0).abs() < 1e-9);
        assert!((d.metrics.discharge_r2 - 1.0).abs() < 1e-12);
        assert_eq!(d.curve.points[0], (1.0, 0.0));
        let total = 100.0 * sphere_mass(RHO, 1e-3);
        assert!((d.metrics.discharged_mass_kg / total - 1.0).abs() < 1e-12);
        assert!(d.metrics.bulk_density.is_none());
        let json = serde_json::to_value(d.metrics).unwrap();
        for key in ["discharge_rate_kg_s", "discharge_r2", "bulk_density"] {
            assert!(json.get(key).is_some(), "{key}");
        }
    }

    /// A particle that drops below the plane, bounces back above it and falls again counts
    /// once; one that vanishes (removed below the outlet) counts at the frame it is missing;
    /// one below the plane at the opening never counts.
    #[test]
    fn each_particle_counts_once() {
        let r = 1e-3;
        let m = sphere_mass(RHO, r);
        let up = [0.0, 0.0, 0.01];
        let down = [0.0, 0.0, -0.01];
        let frames = vec![
            frame(0.0, &[(1, up), (2, up), (3, down)], r),
            frame(0.1, &[(1, down), (2, up), (3, down)], r),
            frame(0.2, &[(1, up), (2, up), (3, down)], r),
            frame(0.3, &[(1, down), (3, down)], r),
        ];
        let c = discharge_curve(&frames, &spec(0.0)).unwrap();
        assert_eq!(
            c.points,
            vec![(0.0, 0.0), (0.1, m), (0.2, m), (0.3, 2.0 * m)]
        );
    }

    /// A centre above the plane but within a radius of it is still in the orifice.
    #[test]
    fn a_particle_in_the_orifice_is_not_yet_discharged() {
        let r = 1e-3;
        let frames = vec![
            frame(0.0, &[(1, [0.0, 0.0, 0.01])], r),
            frame(0.1, &[(1, [0.0, 0.0, -0.5 * r])], r),
        ];
        let c = discharge_curve(&frames, &spec(0.0)).unwrap();
        assert_eq!(c.final_mass(), 0.0);
    }

    #[test]
    fn degenerate_discharges_are_errors() {
        let r = 1e-3;
        let still = vec![
            frame(0.0, &[(1, [0.0, 0.0, 0.01])], r),
            frame(0.1, &[(1, [0.0, 0.0, 0.01])], r),
        ];
        let e = measure(
            &Trajectory {
                frames: still.clone(),
                ..Trajectory::default()
            },
            &spec(0.0),
        )
        .unwrap_err();
        assert!(e.contains("nothing was discharged"), "{e}");
        let e = discharge_curve(&still, &spec(-1.0)).unwrap_err();
        assert!(e.contains("no frame at or before"), "{e}");
        assert!(discharge_curve(&[], &spec(0.0)).is_err());
        let mut bad = spec(0.0);
        bad.up = [0.0; 3];
        assert!(discharge_curve(&still, &bad).is_err());
        // Two frames in the window are not enough for a fit with an R².
        let c = DischargeCurve {
            open_time: 0.0,
            points: vec![(0.0, 0.0), (1.0, 0.5), (2.0, 1.0)],
        };
        let e = steady_rate(&c, STEADY_WINDOW).unwrap_err();
        assert!(e.contains("only 1 frames"), "{e}");
        assert!(steady_rate(&c, [0.8, 0.2]).is_err());
        let mut missing = still.clone();
        missing[0].material[0] = 3;
        assert!(discharge_curve(&missing, &spec(0.0)).is_err());
    }

    /// The sub-point lattice: a sphere halved by a face counts exactly half (the lattice avoids
    /// the centre planes) and a cap of height r/2 counts 5/32 of the sphere
    /// (V_cap = π h² (3r − h)/3).
    #[test]
    fn cut_spheres_count_their_share() {
        let r = 1e-3;
        let m = sphere_mass(RHO, r);
        let region = Region::Box {
            min: [0.0, -1.0, -1.0],
            max: [1.0, 1.0, 1.0],
        };
        let v = region.volume();
        let half = frame(0.0, &[(1, [0.0, 0.0, 0.0])], r);
        let rho = bulk_density(&half, &[RHO], &region).unwrap();
        assert!((rho * v / m - 0.5).abs() < 1e-12);
        let cap = frame(0.0, &[(1, [-0.5 * r, 0.0, 0.0])], r);
        let rho = bulk_density(&cap, &[RHO], &region).unwrap();
        assert!((rho * v / m - 5.0 / 32.0).abs() < 0.01, "{}", rho * v / m);
    }

    /// A simple cubic packing of spacing a = 2r has solid fraction π/6, so ρ_b = ρ π/6 in any
    /// box whose faces cut the lattice through sphere centres, and within a fraction of a
    /// percent in a cylinder well inside it.
    #[test]
    fn bulk_density_of_a_cubic_packing() {
        let r = 1e-3;
        let a = 2.0 * r;
        let mut ps = Vec::new();
        let mut id = 0;
        for i in 0..30 {
            for j in 0..30 {
                for k in 0..30 {
                    ps.push((id, [i as f64 * a, j as f64 * a, k as f64 * a]));
                    id += 1;
                }
            }
        }
        let f = frame(0.0, &ps, r);
        let expected = RHO * std::f64::consts::PI / 6.0;
        let boxed = Region::Box {
            min: [5.0 * a; 3],
            max: [25.0 * a, 20.0 * a, 15.0 * a],
        };
        let rho = bulk_density(&f, &[RHO], &boxed).unwrap();
        assert!((rho / expected - 1.0).abs() < 1e-9, "{rho} vs {expected}");
        let cyl = Region::Cylinder {
            base: [14.3 * a, 14.6 * a, 4.2 * a],
            axis: [0.0, 0.1, 1.0],
            radius: 9.0 * a,
            length: 20.0 * a,
        };
        let rho = bulk_density(&f, &[RHO], &cyl).unwrap();
        assert!((rho / expected - 1.0).abs() < 5e-3, "{rho} vs {expected}");
        let flat = Region::Box {
            min: [0.0; 3],
            max: [1.0, 0.0, 1.0],
        };
        assert!(bulk_density(&f, &[RHO], &flat).is_err());
    }

    /// docs/verification.md §4: W = C ρ_b √g (D₀ − k d)^(5/2). Synthetic rates from known C and k
    /// give them back, and the free exponent is 5/2.
    #[test]
    fn beverloo_recovers_c_and_k() {
        let (c, k, rho_b, g, d): (f64, f64, f64, f64, f64) = (0.58, 1.5, 1500.0, 9.81, 2e-3);
        let pts: Vec<(f64, f64)> = [5.0, 8.0, 11.0, 15.0, 20.0]
            .iter()
            .map(|n| {
                let d0 = n * d;
                (d0, c * rho_b * g.sqrt() * (d0 - k * d).powf(2.5))
            })
            .collect();
        let fit = beverloo_fit(&pts, rho_b, g, d, Orifice::Circular).unwrap();
        assert!((fit.c - c).abs() < 1e-6 * c, "{}", fit.c);
        assert!((fit.k - k).abs() < 1e-6 * k, "{}", fit.k);
        assert!((fit.exponent - 2.5).abs() < 1e-6, "{}", fit.exponent);
        assert!((fit.r2 - 1.0).abs() < 1e-12 && (fit.exponent_r2 - 1.0).abs() < 1e-12);
        assert!((fit.rate(pts[2].0) / pts[2].1 - 1.0).abs() < 1e-9);
        let json = serde_json::to_value(fit).unwrap();
        for key in [
            "beverloo_c",
            "beverloo_k",
            "beverloo_exponent",
            "beverloo_r2",
        ] {
            assert!(json.get(key).is_some(), "{key}");
        }
        assert!(json.get("bulk_density").is_none());
    }

    /// docs/verification.md §4: a slot discharges as (D₀ − k d)^(3/2) per unit length.
    #[test]
    fn beverloo_slot_variant() {
        let (c, k, rho_b, g, d): (f64, f64, f64, f64, f64) = (1.03, 2.0, 1600.0, 9.81, 1e-3);
        let pts: Vec<(f64, f64)> = [6.0, 9.0, 14.0, 25.0]
            .iter()
            .map(|n| {
                let d0 = n * d;
                (d0, c * rho_b * g.sqrt() * (d0 - k * d).powf(1.5))
            })
            .collect();
        let fit = beverloo_fit(&pts, rho_b, g, d, Orifice::Slot).unwrap();
        assert!((fit.c - c).abs() < 1e-6 * c && (fit.k - k).abs() < 1e-6 * k);
        assert!((fit.exponent - 1.5).abs() < 1e-6);
    }

    #[test]
    fn beverloo_degenerate_series_are_errors() {
        let e = beverloo_fit(
            &[(0.01, 1.0), (0.02, 2.0)],
            1.0,
            9.81,
            1e-3,
            Orifice::Circular,
        )
        .unwrap_err();
        assert!(e.contains("at least 3"), "{e}");
        let same = [(0.01, 1.0), (0.01, 1.1), (0.01, 0.9)];
        assert!(beverloo_fit(&same, 1.0, 9.81, 1e-3, Orifice::Circular).is_err());
        let falling = [(0.01, 3.0), (0.02, 2.0), (0.03, 1.0)];
        assert!(beverloo_fit(&falling, 1.0, 9.81, 1e-3, Orifice::Circular).is_err());
        let zero = [(0.01, 0.0), (0.02, 2.0), (0.03, 3.0)];
        assert!(beverloo_fit(&zero, 1.0, 9.81, 1e-3, Orifice::Circular).is_err());
        let ok = [(0.01, 1.0), (0.02, 5.0), (0.03, 14.0)];
        assert!(beverloo_fit(&ok, 0.0, 9.81, 1e-3, Orifice::Circular).is_err());
    }

    #[test]
    fn significant_digits() {
        assert_eq!(significant(0.0031416, 4), "0.003142");
        assert_eq!(significant(12.345, 4), "12.35");
        assert_eq!(significant(12345.6, 4), "12346");
        assert_eq!(significant(0.0, 4), "0");
    }

    #[test]
    fn writes_csv_and_plots() {
        let dir = tempfile::tempdir().unwrap();
        let (frames, _) = constant_rate();
        let traj = Trajectory {
            frames,
            ..Trajectory::default()
        };
        let d = measure(&traj, &spec(1.0)).unwrap();
        let csv = dir.path().join("discharge.csv");
        write_discharge_csv(&csv, &d.curve).unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert!(text.starts_with("time,discharged_mass_kg\n1,0\n"), "{text}");
        assert_eq!(text.lines().count(), d.curve.points.len() + 1);
        plot_discharge(
            &dir.path().join("discharge.png"),
            "discharge",
            &d.curve,
            &d.steady,
        )
        .unwrap();
        let runs = vec![("D0 = 10 d".to_string(), &d.curve)];
        plot_discharge_series(&dir.path().join("series.png"), "series", &runs).unwrap();
        let (rho_b, g, dp): (f64, f64, f64) = (1500.0, 9.81, 2e-3);
        let pts: Vec<(f64, f64)> = [5.0, 8.0, 11.0, 15.0]
            .iter()
            .map(|n| (n * dp, 0.6 * rho_b * g.sqrt() * ((n - 1.5) * dp).powf(2.5)))
            .collect();
        let fit = beverloo_fit(&pts, rho_b, g, dp, Orifice::Circular).unwrap();
        plot_beverloo(&dir.path().join("beverloo.png"), "Beverloo", &pts, &fit).unwrap();
        for name in ["discharge.png", "series.png", "beverloo.png"] {
            let bytes = std::fs::read(dir.path().join(name)).unwrap();
            assert!(bytes.starts_with(b"\x89PNG"), "{name}");
        }
    }
}
