//! A spouted bed's state (Mathur & Epstein 1974, *Spouted Beds*): a central jet opens a dilute
//! channel, the spout, through the bed; particles rise in it, are thrown above the bed surface
//! (the fountain) and rain back onto the annulus, which moves down slowly towards the base and
//! feeds the spout again. Below the minimum spouting velocity the jet only opens an internal
//! cavity above the orifice and the bed above it stays put.
//!
//! Measured at every series row from the particles and the gas (`series/spout.csv`):
//! - the bed height: the 95th percentile of the tops (z + r) of the particles in the annulus
//!   (the outer half of the width, |x − x_c| ≥ W/4);
//! - the spout height: from the distributor up to where the mean voidage of the cells over the
//!   jet first falls below [`SPOUT_VOIDAGE`], capped at the bed height (it equals the bed height
//!   once the spout breaks through);
//! - the fountain height: the highest particle top over the central half of the width
//!   (|x − x_c| < W/4) above the bed height (0 if none; about one diameter for a still bed, whose
//!   highest top lies above the 95th percentile);
//! - the mean vertical velocity of the particles in the spout (over the jet, |x − x_c| < w/2,
//!   below the bed height) and in the annulus (below the bed height).

use serde::Serialize;

use super::grid::Grid;
use super::solver::GasSolver;
use crate::particles::Particles;

/// The voidage above which a row of cells over the jet counts as spout. The annulus is a loose
/// packing, ε ≈ 0.4–0.45 in a wide bed (minimum fluidisation) and 0.46–0.50 in the seed's thin bed
/// (its walls loosen it), while a spout holds 0.55–0.99 (Mathur & Epstein 1974, ch. 6: 0.7–0.95
/// in round beds; cells 1.7 d wide straddling the spout's edge read lower): 0.55 lies above any
/// packed state of these beds.
pub const SPOUT_VOIDAGE: f64 = 0.55;

/// Where the spout and the annulus are.
#[derive(Clone, Debug)]
pub struct SpoutRegions {
    /// The column's centre along x, m.
    pub centre: f64,
    /// Half the jet's width along x, m.
    pub jet_half_width: f64,
    /// Half the column's width along x, m.
    pub half_width: f64,
    /// The cell columns (i + n_x j) whose inlet face is under the jet.
    pub jet_columns: Vec<usize>,
}

/// One sample of the spout (a row of `series/spout.csv`).
#[derive(Clone, Copy, Debug, Default)]
pub struct SpoutSample {
    /// Run time, s.
    pub time: f64,
    /// Bed height, m.
    pub bed_height: f64,
    /// Spout height, m.
    pub spout_height: f64,
    /// Fountain height above the bed, m.
    pub fountain_height: f64,
    /// Mean vertical velocity of the particles in the spout, m/s (NaN when none).
    pub spout_velocity: f64,
    /// Mean vertical velocity of the particles in the annulus, m/s (NaN when none).
    pub annulus_velocity: f64,
}

/// The columns of `series/spout.csv`.
pub const COLUMNS: [&str; 6] = [
    "time",
    "bed_height",
    "spout_height",
    "fountain_height",
    "spout_velocity",
    "annulus_velocity",
];

impl SpoutSample {
    /// The sample as a row of [`COLUMNS`].
    pub fn row(&self) -> [f64; 6] {
        [
            self.time,
            self.bed_height,
            self.spout_height,
            self.fountain_height,
            self.spout_velocity,
            self.annulus_velocity,
        ]
    }
}

impl SpoutRegions {
    /// The regions of a grid with a jet `jet_width` wide along x, whose inlet faces `jet` marks.
    pub fn new(grid: &Grid, jet_width: f64, jet: &[bool]) -> SpoutRegions {
        let (centre, width) = grid.footprint();
        SpoutRegions {
            centre: centre[0],
            jet_half_width: 0.5 * jet_width,
            half_width: 0.5 * width[0],
            jet_columns: (0..jet.len()).filter(|&c| jet[c]).collect(),
        }
    }

    /// The spout's state now.
    pub fn sample(&self, time: f64, gas: &GasSolver, p: &Particles) -> SpoutSample {
        let g = &gas.grid;
        let bottom = g.origin[2];
        let mut tops: Vec<f64> = (0..p.len())
            .filter(|&i| (p.pos[i][0] - self.centre).abs() >= 0.5 * self.half_width)
            .map(|i| p.pos[i][2] + p.radius[i] - bottom)
            .collect();
        let bed = if tops.is_empty() {
            0.0
        } else {
            let k = ((0.95 * tops.len() as f64) as usize).min(tops.len() - 1);
            *tops.select_nth_unstable_by(k, f64::total_cmp).1
        };
        let row = g.n[0] * g.n[1];
        let mut channel = 0.0;
        for k in 0..g.n[2] {
            let mean = self
                .jet_columns
                .iter()
                .map(|&c| gas.eps[k * row + c])
                .sum::<f64>()
                / self.jet_columns.len().max(1) as f64;
            let open = mean >= SPOUT_VOIDAGE;
            if !open {
                break;
            }
            channel = (k + 1) as f64 * g.h[2];
        }
        let highest = (0..p.len())
            .filter(|&i| (p.pos[i][0] - self.centre).abs() < 0.5 * self.half_width)
            .map(|i| p.pos[i][2] + p.radius[i] - bottom)
            .fold(0.0, f64::max);
        let mean_vz = |inside: &dyn Fn(usize) -> bool| {
            let (mut s, mut n) = (0.0, 0usize);
            for i in (0..p.len()).filter(|&i| inside(i)) {
                s += p.vel[i][2];
                n += 1;
            }
            if n > 0 {
                s / n as f64
            } else {
                f64::NAN
            }
        };
        let below = |i: usize| p.pos[i][2] - bottom < bed;
        let dx = |i: usize| (p.pos[i][0] - self.centre).abs();
        SpoutSample {
            time,
            bed_height: bed,
            spout_height: channel.min(bed),
            fountain_height: (highest - bed).max(0.0),
            spout_velocity: mean_vz(&|i| below(i) && dx(i) < self.jet_half_width),
            annulus_velocity: mean_vz(&|i| below(i) && dx(i) >= 0.5 * self.half_width),
        }
    }
}

/// What a spouted bed's record shows over a window (`metrics.json`: `gas.spout`).
#[derive(Clone, Debug, Serialize)]
pub struct SpoutMetrics {
    /// The window, s: the second half of the run.
    pub window_s: [f64; 2],
    /// The fraction of the window's samples in which the spout reaches the bed's surface.
    pub open_fraction: f64,
    /// Mean bed height, m.
    pub bed_height: f64,
    /// Mean spout height, m.
    pub spout_height: f64,
    /// Mean fountain height, m.
    pub fountain_height: f64,
    /// Mean vertical velocity of the particles in the spout, m/s.
    pub spout_velocity: f64,
    /// Mean vertical velocity of the particles in the annulus, m/s.
    pub annulus_velocity: f64,
    /// Mean pressure drop, Pa.
    pub pressure_drop: f64,
    /// The mean pressure drop over the bed's buoyant weight per area.
    pub pressure_drop_over_weight: f64,
}

/// The metrics of the second half of the record; `pressure_drop` gives the pressure drop at each
/// sample. None with fewer than 10 samples in the window.
pub fn metrics(
    samples: &[SpoutSample],
    pressure_drop: &[f64],
    weight_per_area: f64,
) -> Option<SpoutMetrics> {
    let end = samples.last()?.time;
    let start = 0.5 * end;
    let w: Vec<usize> = (0..samples.len())
        .filter(|&i| samples[i].time >= start)
        .collect();
    if w.len() < 10 {
        return None;
    }
    let mean = |f: &dyn Fn(&SpoutSample) -> f64| {
        let v: Vec<f64> = w
            .iter()
            .map(|&i| f(&samples[i]))
            .filter(|x| x.is_finite())
            .collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let open = w
        .iter()
        .filter(|&&i| samples[i].spout_height >= samples[i].bed_height - 1e-12)
        .count();
    let dp = w.iter().map(|&i| pressure_drop[i]).sum::<f64>() / w.len() as f64;
    Some(SpoutMetrics {
        window_s: [start, end],
        open_fraction: open as f64 / w.len() as f64,
        bed_height: mean(&|s| s.bed_height),
        spout_height: mean(&|s| s.spout_height),
        fountain_height: mean(&|s| s.fountain_height),
        spout_velocity: mean(&|s| s.spout_velocity),
        annulus_velocity: mean(&|s| s.annulus_velocity),
        pressure_drop: dp,
        pressure_drop_over_weight: dp / weight_per_area,
    })
}
