//! Packed and fluidised beds (docs/verification.md §6): the references a bed under a rising gas flow
//! is checked against, and what a run's record of pressure drop against superficial velocity
//! says about them.
//!
//! Below minimum fluidisation the bed is a fixed porous medium whose pressure gradient is Ergun's
//! (1952, Chem. Eng. Prog. 48, 89):
//!
//! ```text
//! ΔP/L = 150 (1−ε)² μ U / (ε³ d²) + 1.75 (1−ε) ρ U² / (ε³ d)
//! ```
//!
//! with U the superficial velocity; above it the gas carries the bed, and ΔP levels off at the
//! bed's buoyant weight per area W/A = Σ m g (1 − ρ_g/ρ_p) / A. Minimum fluidisation is where the
//! two meet; Wen & Yu (1966, AIChE J. 12, 610) correlate it as Re_mf = √(33.7² + 0.0408 Ar) − 33.7,
//! Ar = d³ ρ_g (ρ_p − ρ_g) g / μ².

use serde::Serialize;

/// Ergun's pressure gradient of a fixed bed of voidage `eps` and particle diameter `d` at
/// superficial velocity `u` (ρ, μ the gas's), Pa/m.
pub fn ergun_gradient(eps: f64, u: f64, d: f64, rho: f64, mu: f64) -> f64 {
    let e3 = eps * eps * eps;
    150.0 * (1.0 - eps).powi(2) * mu * u / (e3 * d * d)
        + 1.75 * (1.0 - eps) * rho * u * u.abs() / (e3 * d)
}

/// The pressure drop of a column of cell rows of height `h` and mean voidages `rows` at
/// superficial velocity `u` rising at `du_dt`, Pa: Σ h [Ergun(ε_k, U) + ρ U̇/ε_k]. The second
/// term is the gas's own acceleration (its interstitial velocity is U/ε), which the volume-averaged
/// momentum equation adds to the drag: small except at the start of a ramp.
pub fn column_pressure_drop(
    rows: &[f64],
    h: f64,
    u: f64,
    du_dt: f64,
    d: f64,
    rho: f64,
    mu: f64,
) -> f64 {
    rows.iter()
        .map(|&e| h * (ergun_gradient(e, u, d, rho, mu) + rho * du_dt / e))
        .sum()
}

/// Archimedes number d³ ρ_g (ρ_p − ρ_g) g / μ².
pub fn archimedes(d: f64, rho_p: f64, rho_g: f64, mu: f64, g: f64) -> f64 {
    d.powi(3) * rho_g * (rho_p - rho_g) * g / (mu * mu)
}

/// Wen & Yu's (1966) minimum fluidisation velocity, m/s.
pub fn wen_yu_umf(d: f64, rho_p: f64, rho_g: f64, mu: f64, g: f64) -> f64 {
    let ar = archimedes(d, rho_p, rho_g, mu, g);
    let re = (33.7f64 * 33.7 + 0.0408 * ar).sqrt() - 33.7;
    re * mu / (rho_g * d)
}

/// The superficial velocity at which the rows' Ergun pressure drop (no acceleration) equals
/// `weight_per_area`: minimum fluidisation at the simulated voidage, m/s.
pub fn ergun_umf(rows: &[f64], h: f64, d: f64, rho: f64, mu: f64, weight_per_area: f64) -> f64 {
    let dp = |u: f64| column_pressure_drop(rows, h, u, 0.0, d, rho, mu);
    let (mut lo, mut hi) = (0.0, 1.0);
    while dp(hi) < weight_per_area && hi < 1e6 {
        hi *= 2.0;
    }
    for _ in 0..100 {
        let m = 0.5 * (lo + hi);
        if dp(m) < weight_per_area {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// One sample of a bed's record.
#[derive(Clone, Debug)]
pub struct BedSample {
    /// Run time, s.
    pub time: f64,
    /// Mean superficial inlet velocity, m/s.
    pub velocity: f64,
    /// Measured pressure drop, Pa.
    pub pressure_drop: f64,
    /// Ergun's pressure drop at this sample's row voidages ([`column_pressure_drop`]), Pa.
    pub ergun: f64,
}

/// What a velocity ramp through a bed shows (`metrics.json`: `gas.packed_bed`).
#[derive(Clone, Debug, Serialize)]
pub struct RampAnalysis {
    /// The bed's buoyant weight per area, Pa.
    pub weight_per_area: f64,
    /// The mean pressure drop while the final velocity is held after the ramp, Pa.
    pub plateau_pressure_drop: f64,
    /// (plateau − W/A) / (W/A).
    pub plateau_error: f64,
    /// The window of the plateau's mean, s.
    pub plateau_window_s: [f64; 2],
    /// The packed branch fitted as ΔP = a U + b U² with b ≥ 0 (Ergun's inertial term cannot be
    /// negative): [a, b] (Pa·s/m, Pa·s²/m²).
    pub packed_fit: [f64; 2],
    /// Whether the unconstrained fit gave b < 0, so that b = 0 and a is the line's slope.
    pub packed_fit_constrained: bool,
    /// The samples of the packed branch: before ΔP first reaches the plateau, while the bed
    /// keeps its starting voidage (its Ergun U_mf within [`PACKED_VOIDAGE_TOLERANCE`] of the
    /// first sample's).
    pub packed_samples: usize,
    /// The largest superficial velocity of the packed branch, m/s.
    pub packed_velocity_max: f64,
    /// Minimum fluidisation read from the break: where the packed branch meets the plateau, m/s.
    pub u_mf_break: f64,
    /// Wen & Yu's estimate, m/s.
    pub u_mf_wen_yu: f64,
    /// Ergun's estimate at the simulated voidage (the last packed sample's rows), m/s.
    pub u_mf_ergun: f64,
    /// The largest |ΔP/ΔP_Ergun − 1| over the samples with 0.25 U_mf ≤ U ≤ 0.9 U_mf (break).
    pub max_ergun_deviation: f64,
    /// The peak pressure drop before the plateau (the overshoot of a packed bed that the walls
    /// hold until it breaks free), Pa.
    pub peak_pressure_drop: f64,
}

/// How far the Ergun U_mf at a sample's voidage may lie from the settled bed's for the bed to
/// count as packed: 1 %, a voidage change of about 0.001 at ε ≈ 0.41 (U_mf ∝ ε³/(1 − ε) where
/// the viscous term rules), under which Ergun's ΔP differs by about 1 % too. A bed the gas has
/// begun to loosen has a higher U_mf at its voidage and a ΔP rising slower than U²: fitted
/// with it, the branch bends down (b < 0, docs/verification.md §6).
pub const PACKED_VOIDAGE_TOLERANCE: f64 = 0.01;

/// Least squares fit of y = a x + b x² (a line through the origin, plus curvature) with b ≥ 0,
/// and whether the constraint acted (then b = 0: the convex problem's optimum lies on the
/// boundary).
fn fit_through_origin(pts: &[(f64, f64)]) -> ([f64; 2], bool) {
    let (mut s2, mut s3, mut s4, mut sy1, mut sy2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y) in pts {
        s2 += x * x;
        s3 += x * x * x;
        s4 += x * x * x * x;
        sy1 += x * y;
        sy2 += x * x * y;
    }
    let det = s2 * s4 - s3 * s3;
    let b = (s2 * sy2 - s3 * sy1) / det;
    if b >= 0.0 {
        ([(sy1 * s4 - sy2 * s3) / det, b], false)
    } else {
        ([sy1 / s2, 0.0], true)
    }
}

/// Analyses a ramp of the inlet velocity that ends at `ramp_end` (s) and is held after it.
/// `ergun_rows` gives, for a sample index, the rows' voidages (for Ergun's U_mf at the last
/// packed sample). None when the record cannot show a plateau (no sample after the ramp) or no
/// packed branch.
pub fn analyse_ramp(
    samples: &[BedSample],
    ramp_end: f64,
    weight_per_area: f64,
    u_mf_wen_yu: f64,
    u_mf_ergun_at: impl Fn(usize) -> f64,
) -> Option<RampAnalysis> {
    // The plateau: the held velocity, after half a second for the bed to settle into it.
    let start = ramp_end + 0.5;
    let plateau: Vec<&BedSample> = samples.iter().filter(|s| s.time >= start).collect();
    if plateau.len() < 10 {
        return None;
    }
    let level = plateau.iter().map(|s| s.pressure_drop).sum::<f64>() / plateau.len() as f64;
    let first_reach = samples
        .iter()
        .position(|s| s.pressure_drop >= level)
        .unwrap_or(samples.len());
    let flowing: Vec<usize> = (0..first_reach)
        .filter(|&i| samples[i].velocity > 0.0)
        .collect();
    let settled = u_mf_ergun_at(*flowing.first()?);
    let packed: Vec<usize> = flowing
        .into_iter()
        .filter(|&i| (u_mf_ergun_at(i) / settled - 1.0).abs() <= PACKED_VOIDAGE_TOLERANCE)
        .collect();
    if packed.len() < 3 {
        return None;
    }
    let pts: Vec<(f64, f64)> = packed
        .iter()
        .map(|&i| (samples[i].velocity, samples[i].pressure_drop))
        .collect();
    let ([a, b], constrained) = fit_through_origin(&pts);
    let u_mf = if b > 0.0 {
        (-a + (a * a + 4.0 * b * level).sqrt()) / (2.0 * b)
    } else {
        level / a
    };
    let max_dev = samples[..first_reach]
        .iter()
        .filter(|s| s.velocity >= 0.25 * u_mf && s.velocity <= 0.9 * u_mf)
        .map(|s| (s.pressure_drop / s.ergun - 1.0).abs())
        .fold(0.0, f64::max);
    let peak = samples[..samples.iter().position(|s| s.time >= start).unwrap_or(0)]
        .iter()
        .map(|s| s.pressure_drop)
        .fold(0.0, f64::max);
    let last = *packed.last().expect("packed has samples");
    Some(RampAnalysis {
        weight_per_area,
        plateau_pressure_drop: level,
        plateau_error: level / weight_per_area - 1.0,
        plateau_window_s: [start, plateau.last().map_or(start, |s| s.time)],
        packed_fit: [a, b],
        packed_fit_constrained: constrained,
        packed_samples: packed.len(),
        packed_velocity_max: pts.iter().map(|p| p.0).fold(0.0, f64::max),
        u_mf_break: u_mf,
        u_mf_wen_yu,
        u_mf_ergun: u_mf_ergun_at(last),
        max_ergun_deviation: max_dev,
        peak_pressure_drop: peak,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// docs/verification.md §6: for the seed's polystyrene (9 mm, 1042 kg/m³) in air, Wen–Yu gives
    /// U_mf ≈ 1.7 m/s.
    #[test]
    fn wen_yu_for_the_seeds_polystyrene() {
        let u = wen_yu_umf(9e-3, 1042.0, 1.2, 1.8e-5, 9.81);
        assert!((u - 1.7125).abs() < 1e-3, "{u}");
    }

    /// A record that is exactly Ergun below the plateau and flat above gives the Ergun U_mf back.
    #[test]
    fn a_synthetic_ramp_breaks_at_the_ergun_velocity() {
        let (d, rho, mu, h) = (9e-3, 1.2, 1.8e-5, 0.018);
        let rows = [0.41; 5];
        let w = 600.0;
        let u_e = ergun_umf(&rows, h, d, rho, mu, w);
        let samples: Vec<BedSample> = (0..=400)
            .map(|k| {
                let t = k as f64 * 0.01;
                let u = t.min(3.0);
                let e = column_pressure_drop(&rows, h, u, 0.0, d, rho, mu);
                BedSample {
                    time: t,
                    velocity: u,
                    pressure_drop: e.min(w),
                    ergun: e,
                }
            })
            .collect();
        let r = analyse_ramp(&samples, 3.0, w, 1.7, |_| u_e).expect("an analysis");
        assert!(
            (r.u_mf_break / u_e - 1.0).abs() < 1e-6,
            "{} {u_e}",
            r.u_mf_break
        );
        assert!(r.max_ergun_deviation < 1e-12);
        assert!(r.plateau_error.abs() < 1e-12);
        assert!(!r.packed_fit_constrained);
        assert!(r.packed_fit[1] > 0.0);
    }

    /// A bed that breaks loose before it fluidises: Ergun at ε = 0.41 up to U = 1 m/s, then
    /// the voidage jumps to 0.43 and rises to 0.48 as ΔP approaches the plateau. The fit takes
    /// only the packed samples and gives Ergun's coefficients at 0.41 back.
    #[test]
    fn the_fit_takes_only_the_packed_bed() {
        let (d, rho, mu, h) = (9e-3, 1.2, 1.8e-5, 0.018);
        let w = 600.0;
        let eps = |u: f64| {
            if u <= 1.0 {
                0.41
            } else {
                0.43 + 0.05 * (u - 1.0).min(1.0)
            }
        };
        let rows = |u: f64| [eps(u); 5];
        let samples: Vec<BedSample> = (0..=400)
            .map(|k| {
                let t = k as f64 * 0.01;
                let u = t.min(3.0);
                let e = column_pressure_drop(&rows(u), h, u, 0.0, d, rho, mu);
                BedSample {
                    time: t,
                    velocity: u,
                    pressure_drop: e.min(w),
                    ergun: e,
                }
            })
            .collect();
        let umf = |i: usize| ergun_umf(&rows(samples[i].velocity), h, d, rho, mu, w);
        let r = analyse_ramp(&samples, 3.0, w, 1.7, umf).expect("an analysis");
        let e3 = 0.41f64.powi(3);
        let a0 = 150.0 * 0.59f64.powi(2) * mu / (e3 * d * d) * 5.0 * h;
        let b0 = 1.75 * 0.59 * rho / (e3 * d) * 5.0 * h;
        assert!(
            (r.packed_fit[0] / a0 - 1.0).abs() < 1e-9,
            "{:?} {a0}",
            r.packed_fit
        );
        assert!(
            (r.packed_fit[1] / b0 - 1.0).abs() < 1e-9,
            "{:?} {b0}",
            r.packed_fit
        );
        assert!(!r.packed_fit_constrained);
        assert!((r.packed_velocity_max - 1.0).abs() < 1e-9);
        assert_eq!(r.packed_samples, 100);
    }

    /// Points that bend down (y = x − 0.1 x²) would give b < 0: the fit holds b at 0 and
    /// fits the line through the origin.
    #[test]
    fn the_fit_keeps_b_non_negative() {
        let pts: Vec<(f64, f64)> = (1..=20)
            .map(|k| {
                let x = 0.1 * f64::from(k);
                (x, x - 0.1 * x * x)
            })
            .collect();
        let ([a, b], constrained) = fit_through_origin(&pts);
        assert!(constrained);
        assert_eq!(b, 0.0);
        let sxy: f64 = pts.iter().map(|p| p.0 * p.1).sum();
        let sxx: f64 = pts.iter().map(|p| p.0 * p.0).sum();
        assert!((a - sxy / sxx).abs() < 1e-15);
    }
}
