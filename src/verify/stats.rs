//! Ensemble statistics of a chaotic metric: each engine's mean and standard error over its
//! packings, the paired difference between two engines with its 90 % confidence interval, and
//! the equivalence test against a margin fixed in the suite (two one-sided tests, Schuirmann
//! 1987; docs/verification.md "Ensembles").
//!
//! Every engine of an entry starts each seed from the same settled packing, so the difference is
//! taken seed by seed, d_i = a_i − b_i, and its interval is d̄ ± t(0.95, n−1) s_d/√n. The 90 %
//! two-sided interval is the one whose inclusion in (−Δ, Δ) is exactly the two one-sided tests at
//! α = 0.05 each. Three outcomes:
//! - **equivalent**: the interval lies inside (−Δ, Δ): the engines agree within the margin;
//! - **different**: the interval lies wholly outside [−Δ, Δ]: they differ by more than the margin;
//! - **inconclusive**: neither; more packings are needed. Never a pass.
//!
//! The margin is a property of the use (what a calibration can resolve), never scaled by the
//! engines' scatter: a noisier engine gets a wider interval, and so more runs or "inconclusive",
//! never an easier verdict.

use serde::Serialize;

/// The confidence of the interval (two one-sided tests at 5 % each).
pub const CONFIDENCE: f64 = 0.90;

/// Mean and standard error of a sample.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeanSe {
    /// The sample mean.
    pub mean: f64,
    /// The standard error of the mean s/√n (`None` for one value).
    pub se: Option<f64>,
    /// The sample size.
    pub n: usize,
}

/// Mean, sample standard deviation (n − 1) and standard error of `v` (not empty).
pub fn mean_se(v: &[f64]) -> MeanSe {
    let n = v.len();
    let mean = v.iter().sum::<f64>() / n as f64;
    let se = (n > 1).then(|| {
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n as f64 - 1.0);
        (var / n as f64).sqrt()
    });
    MeanSe { mean, se, n }
}

/// The verdict of an equivalence test.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// The interval lies inside the margin.
    Equivalent,
    /// The interval lies wholly outside the margin.
    Different,
    /// The interval straddles a bound of the margin: more runs needed.
    Inconclusive,
}

/// The paired difference of two engines over matched seeds and its equivalence test.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Equivalence {
    /// Mean paired difference d̄ = mean(a_i − b_i).
    pub difference: f64,
    /// Its standard error s_d/√n.
    pub se: f64,
    /// The 90 % confidence interval of the difference.
    pub interval: (f64, f64),
    /// The margin Δ, in the metric's units.
    pub margin: f64,
    /// Matched seeds.
    pub n: usize,
    /// The verdict.
    pub outcome: Outcome,
}

/// The equivalence test of paired samples `a`, `b` (the same seeds, in the same order) against
/// the margin Δ > 0. `None` with fewer than two pairs (no interval can be formed).
pub fn equivalence(a: &[f64], b: &[f64], margin: f64) -> Option<Equivalence> {
    let n = a.len().min(b.len());
    if n < 2 {
        return None;
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let m = mean_se(&d);
    let se = m.se.unwrap_or(0.0);
    let half = student_t_quantile(0.5 + CONFIDENCE / 2.0, (n - 1) as f64) * se;
    let interval = (m.mean - half, m.mean + half);
    let outcome = if interval.0 > -margin && interval.1 < margin {
        Outcome::Equivalent
    } else if interval.0 > margin || interval.1 < -margin {
        Outcome::Different
    } else {
        Outcome::Inconclusive
    };
    Some(Equivalence {
        difference: m.mean,
        se,
        interval,
        margin,
        n,
        outcome,
    })
}

/// How many matched seeds in all an inconclusive test would need for its interval to fit inside
/// the margin, were the mean difference and its spread to stay as measured: the half-width
/// shrinks as 1/√n (the t quantile's fall is ignored, so the estimate is on the low side).
/// `None` when no number of seeds can help (|d̄| ≥ Δ).
pub fn seeds_needed(e: &Equivalence) -> Option<usize> {
    let room = e.margin - e.difference.abs();
    if room <= 0.0 {
        return None;
    }
    let half = (e.interval.1 - e.interval.0) / 2.0;
    let factor = (half / room).powi(2);
    Some(((e.n as f64 * factor).ceil() as usize).max(e.n + 1))
}

/// The p-quantile of Student's t distribution with `df` degrees of freedom (p in (0.5, 1)), by
/// bisection of the distribution function [`student_t_cdf`] to 1e-12.
pub fn student_t_quantile(p: f64, df: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    while student_t_cdf(hi, df) < p {
        hi *= 2.0;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if student_t_cdf(mid, df) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 * hi.max(1.0) {
            break;
        }
    }
    0.5 * (lo + hi)
}

/// Student's t distribution function: for t ≥ 0, 1 − I_x(df/2, 1/2)/2 with x = df/(df + t²)
/// (Abramowitz & Stegun 26.7.1 with 26.5.27), symmetric below 0.
pub fn student_t_cdf(t: f64, df: f64) -> f64 {
    let x = df / (df + t * t);
    let tail = 0.5 * incomplete_beta(x, 0.5 * df, 0.5);
    if t >= 0.0 {
        1.0 - tail
    } else {
        tail
    }
}

/// The regularised incomplete beta function I_x(a, b), by its continued fraction (Abramowitz &
/// Stegun 26.5.8) evaluated with the modified Lentz method, using the symmetry
/// I_x(a, b) = 1 − I_{1−x}(b, a) where the fraction converges slowly.
fn incomplete_beta(x: f64, a: f64, b: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    if x >= 1.0 {
        return 1.0;
    }
    let ln_front = ln_gamma(a + b) - ln_gamma(a) - ln_gamma(b) + a * x.ln() + b * (1.0 - x).ln();
    if x < (a + 1.0) / (a + b + 2.0) {
        ln_front.exp() * beta_fraction(x, a, b) / a
    } else {
        1.0 - ln_front.exp() * beta_fraction(1.0 - x, b, a) / b
    }
}

/// The continued fraction of I_x(a, b) (A&S 26.5.8), modified Lentz.
fn beta_fraction(x: f64, a: f64, b: f64) -> f64 {
    const TINY: f64 = 1e-300;
    let mut c = 1.0;
    let mut d = 1.0 - (a + b) * x / (a + 1.0);
    d = 1.0 / if d.abs() < TINY { TINY } else { d };
    let mut h = d;
    for m in 1..500 {
        let m = m as f64;
        // The even and the odd term of the fraction.
        for coef in [
            m * (b - m) * x / ((a + 2.0 * m - 1.0) * (a + 2.0 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2.0 * m) * (a + 2.0 * m + 1.0)),
        ] {
            d = 1.0 + coef * d;
            d = 1.0 / if d.abs() < TINY { TINY } else { d };
            c = 1.0 + coef / c;
            if c.abs() < TINY {
                c = TINY;
            }
            h *= d * c;
        }
        if (d * c - 1.0).abs() < 1e-15 {
            break;
        }
    }
    h
}

/// ln Γ(x) for x > 0 (Lanczos, g = 7, nine coefficients: relative error below 1e-15).
fn ln_gamma(x: f64) -> f64 {
    const G: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        // Reflection: Γ(x)Γ(1 − x) = π / sin(πx).
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let t = x + 7.5;
    let series = G[1..]
        .iter()
        .enumerate()
        .fold(G[0], |s, (i, g)| s + g / (x + i as f64 + 1.0));
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + series.ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn t_quantiles_match_the_tables() {
        // Student's t, one-sided 95 % (any statistics table): df 1, 2, 5, 10, 30, and the normal
        // limit 1.644854 at large df.
        for (df, t) in [
            (1.0, 6.313752),
            (2.0, 2.919986),
            (5.0, 2.015048),
            (10.0, 1.812461),
            (30.0, 1.697261),
            (1e7, 1.644854),
        ] {
            let q = student_t_quantile(0.95, df);
            assert!((q - t).abs() < 2e-6, "df {df}: {q} against {t}");
        }
        assert!((student_t_cdf(0.0, 3.0) - 0.5).abs() < 1e-15);
        assert!((student_t_cdf(-2.015048, 5.0) - 0.05).abs() < 1e-6);
    }

    #[test]
    fn mean_and_standard_error() {
        let m = mean_se(&[1.0, 2.0, 3.0]);
        assert_eq!(m.mean, 2.0);
        assert!((m.se.unwrap() - 1.0 / 3f64.sqrt()).abs() < 1e-15);
        assert_eq!(mean_se(&[4.0]).se, None);
    }

    #[test]
    fn three_outcomes() {
        let base = [1.00, 1.02, 0.98, 1.01, 0.99, 1.00];
        // Paired noise of ±1 % about a shift.
        let shifted = |s: f64| -> Vec<f64> {
            base.iter()
                .zip([0.01, -0.01, 0.005, -0.005, 0.0, 0.0])
                .map(|(b, n)| b + s + n)
                .collect()
        };
        let e = equivalence(&shifted(0.0), &base, 0.05).unwrap();
        assert_eq!(e.outcome, Outcome::Equivalent, "{e:?}");
        let e = equivalence(&shifted(-0.10), &base, 0.05).unwrap();
        assert_eq!(e.outcome, Outcome::Different, "{e:?}");
        assert!(e.interval.1 < -0.05);
        let e = equivalence(&shifted(0.05), &base, 0.05).unwrap();
        assert_eq!(e.outcome, Outcome::Inconclusive, "{e:?}");
        assert_eq!(seeds_needed(&e), None, "no run count resolves |d| = Δ");
        assert!(equivalence(&[1.0], &[1.0], 0.05).is_none());
    }

    #[test]
    fn seeds_needed_follows_one_over_root_n() {
        let e = Equivalence {
            difference: 0.0,
            se: 0.05,
            interval: (-0.1, 0.1),
            margin: 0.05,
            n: 4,
            outcome: Outcome::Inconclusive,
        };
        // Half-width 0.1 against room 0.05: four times the seeds.
        assert_eq!(seeds_needed(&e), Some(16));
    }
}
