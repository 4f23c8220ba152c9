//! Turning runs into comparisons: for every check of every entry, at every sweep point, each
//! engine's value against the check's reference, with the tolerance and its source.
//!
//! With seeds, an engine's value is its mean over the seeds, and its spread is the sample
//! standard deviation s. A `spread` tolerance allows f · √(s_a²/n_a + s_b²/n_b), the standard
//! error of the difference of two means (a reference that is a number or a formula has no
//! spread): a chaotic flow's engines are held to what the flow itself decides, measured.

use std::collections::BTreeMap;

use serde::Serialize;

use super::engines::Engine;
use super::execute::{Outcome, Runs};
use super::measure::{lookup, lookup_map, Missing};
use super::references;
use super::suite::{Reference, Suite, Tolerance};

/// The verdict of one comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Within tolerance.
    Pass,
    /// Outside tolerance, or a run failed.
    Fail,
    /// An engine is not installed (or not selected).
    Skipped,
    /// The engine cannot run the case's physics; never counted as a pass.
    NotComparable,
}

impl Status {
    /// The word used in reports.
    pub fn word(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "FAIL",
            Status::Skipped => "skipped",
            Status::NotComparable => "not comparable",
        }
    }
}

/// The tolerance as applied.
#[derive(Clone, Debug, Serialize)]
pub struct AppliedTolerance {
    /// `absolute`, `relative` or `spread`.
    pub kind: &'static str,
    /// The number given in the suite.
    pub value: f64,
    /// The largest difference allowed here, in the metric's units.
    pub allowed: Option<f64>,
    /// Where it comes from.
    pub source: String,
}

/// One comparison (one JUnit test case).
#[derive(Clone, Debug, Serialize)]
pub struct Comparison {
    /// `entry[label] metric: engine vs reference`.
    pub name: String,
    /// The entry.
    pub entry: String,
    /// The sweep label (empty without a sweep).
    pub variant: String,
    /// The sweep value.
    pub sweep_value: Option<f64>,
    /// The metric's path.
    pub metric: String,
    /// The engine compared.
    pub engine: String,
    /// The reference's label (`analytic:restitution`, `native`, `value`).
    pub reference: String,
    /// Values by engine and reference (means over seeds).
    pub values: BTreeMap<String, Option<f64>>,
    /// Spreads (sample standard deviations over seeds) by engine, where there are seeds.
    pub spreads: BTreeMap<String, f64>,
    /// |value − reference|.
    pub difference: Option<f64>,
    /// The tolerance.
    pub tolerance: AppliedTolerance,
    /// The verdict.
    pub status: Status,
    /// Why (empty for a plain pass).
    pub reason: String,
}

/// The per-seed values of one metric for one engine at one sweep point, or why there are none.
fn values_of(
    runs: &Runs,
    entry: usize,
    point: usize,
    engine: Engine,
    metric: &str,
) -> Result<Vec<f64>, (Status, String)> {
    let mut out = Vec::new();
    for (v, outcomes) in runs.variants.iter().zip(&runs.outcomes) {
        if v.entry != entry || v.point != point {
            continue;
        }
        let Some((_, o)) = outcomes.iter().find(|(e, _)| *e == engine) else {
            continue;
        };
        match o {
            Outcome::Done {
                metrics,
                not_comparable,
                ..
            } => {
                if !not_comparable.is_empty() {
                    return Err((Status::NotComparable, not_comparable.join("; ")));
                }
                out.push(lookup(metrics, metric).map_err(|e| match e {
                    Missing::NotReported(r) => (Status::NotComparable, r),
                    Missing::Error(r) => (Status::Fail, r),
                })?);
            }
            Outcome::Skipped(r) => return Err((Status::Skipped, r.clone())),
            Outcome::NotComparable(r) => return Err((Status::NotComparable, r.clone())),
            Outcome::Failed(r) => return Err((Status::Fail, format!("the run failed: {r}"))),
        }
    }
    if out.is_empty() {
        return Err((Status::Fail, "no run".into()));
    }
    Ok(out)
}

/// A number for a message: fixed notation where it reads well, scientific otherwise.
pub fn number(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.4e}")
    } else {
        format!("{v:.6}")
    }
}

/// The map of (entry, point) in an engine's run (maps are compared without seeds).
fn map_of(
    runs: &Runs,
    entry: usize,
    point: usize,
    engine: Engine,
    metric: &str,
) -> Option<Vec<f64>> {
    runs.variants
        .iter()
        .zip(&runs.outcomes)
        .filter(|(v, _)| v.entry == entry && v.point == point)
        .flat_map(|(_, o)| o.iter())
        .find_map(|(e, o)| match o {
            Outcome::Done { metrics, .. } if *e == engine => lookup_map(metrics, metric),
            _ => None,
        })
}

/// When the metric is a map (an array: the mill's occupancy), the comparison is the L1 distance
/// Σ|a − b| / Σ|b|, the share of the reference's charge found elsewhere (0 for identical maps),
/// against the tolerance as a number. `None` when the metric is not a map in both runs.
fn compare_maps(
    runs: &Runs,
    entry: usize,
    point: usize,
    engine: Engine,
    reference: Engine,
    check: &super::suite::Check,
    template: &Comparison,
) -> Option<Comparison> {
    let a = map_of(runs, entry, point, engine, &check.metric)?;
    let b = map_of(runs, entry, point, reference, &check.metric)?;
    let mut c = template.clone();
    c.metric = format!("{} (L1 distance)", check.metric);
    if a.len() != b.len() {
        c.status = Status::Fail;
        c.reason = format!(
            "the maps differ in size ({} and {} cells)",
            a.len(),
            b.len()
        );
        return Some(c);
    }
    let total: f64 = b.iter().map(|x| x.abs()).sum();
    let l1 =
        a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f64>() / total.max(f64::MIN_POSITIVE);
    let allowed = match check.tolerance {
        Tolerance::Absolute(t) | Tolerance::Relative(t) | Tolerance::Spread(t) => t,
    };
    c.values.insert(engine.name().into(), Some(l1));
    c.values.insert(reference.name().into(), Some(0.0));
    c.difference = Some(l1);
    c.tolerance.allowed = Some(allowed);
    c.status = if l1 <= allowed {
        Status::Pass
    } else {
        Status::Fail
    };
    c.reason = format!(
        "L1 distance Σ|{e} − {r}| / Σ|{r}| = {} of the time-averaged solid fraction",
        number(l1),
        e = engine.name(),
        r = reference.name()
    );
    Some(c)
}

fn mean_spread(v: &[f64]) -> (f64, Option<f64>) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    let spread = (v.len() > 1)
        .then(|| (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (mean, spread)
}

/// Every comparison of the suite, in entry, check, point, engine order.
pub fn compare(suite: &Suite, runs: &Runs) -> Vec<Comparison> {
    let mut out = Vec::new();
    for (k, entry) in suite.file.entries.iter().enumerate() {
        let points = entry.sweep.as_ref().map_or(1, |s| s.values.len());
        for check in &entry.checks {
            for point in 0..points {
                let Some(first) = runs
                    .variants
                    .iter()
                    .find(|v| v.entry == k && v.point == point)
                else {
                    continue;
                };
                let reference_label = check.reference.label();
                // The reference: (per-seed values, how it was obtained) or why there is none.
                let common: Result<(Vec<f64>, String), (Status, String)> = match &check.reference {
                    Reference::Analytic(a) => references::evaluate(a, &first.case)
                        .map(|(v, how)| (vec![v], how))
                        .map_err(|r| (Status::NotComparable, r)),
                    Reference::Value(v) => Ok((vec![*v], check.source.clone())),
                    Reference::Engine(e) => values_of(runs, k, point, *e, &check.metric)
                        .map(|v| (v, String::new()))
                        .map_err(|(s, r)| (s, format!("reference {}: {r}", e.name()))),
                    // Per engine, below.
                    Reference::Metric(_) => Ok((Vec::new(), String::new())),
                };
                for &engine in &entry.engines {
                    if check.reference == Reference::Engine(engine) {
                        continue;
                    }
                    let (kind, value) = match check.tolerance {
                        Tolerance::Absolute(t) => ("absolute", t),
                        Tolerance::Relative(t) => ("relative", t),
                        Tolerance::Spread(t) => ("spread", t),
                    };
                    let mut c = Comparison {
                        name: format!(
                            "{}{} {}: {} vs {}",
                            entry.name,
                            if first.label.is_empty() {
                                String::new()
                            } else {
                                format!("[{}]", first.label)
                            },
                            check.metric,
                            engine.name(),
                            reference_label
                        ),
                        entry: entry.name.clone(),
                        variant: first.label.clone(),
                        sweep_value: first.sweep_value,
                        metric: check.metric.clone(),
                        engine: engine.name().to_string(),
                        reference: reference_label.clone(),
                        values: BTreeMap::new(),
                        spreads: BTreeMap::new(),
                        difference: None,
                        tolerance: AppliedTolerance {
                            kind,
                            value,
                            allowed: None,
                            source: check.source.clone(),
                        },
                        status: Status::Fail,
                        reason: String::new(),
                    };
                    if let Reference::Engine(r) = &check.reference {
                        if let Some(m) = compare_maps(runs, k, point, engine, *r, check, &c) {
                            out.push(m);
                            continue;
                        }
                    }
                    let reference = match &check.reference {
                        Reference::Metric(m) => {
                            values_of(runs, k, point, engine, m).map(|v| (v, String::new()))
                        }
                        _ => common.clone(),
                    };
                    let mine = values_of(runs, k, point, engine, &check.metric);
                    if let Ok(v) = &mine {
                        let (m, s) = mean_spread(v);
                        c.values.insert(engine.name().into(), Some(m));
                        if let Some(s) = s {
                            c.spreads.insert(engine.name().into(), s);
                        }
                    }
                    if let Ok((v, _)) = &reference {
                        let (m, s) = mean_spread(v);
                        c.values.insert(reference_label.clone(), Some(m));
                        if let Some(s) = s {
                            c.spreads.insert(reference_label.clone(), s);
                        }
                    }
                    match (&mine, &reference) {
                        (Err((s, r)), _) => {
                            c.status = *s;
                            c.reason = r.clone();
                        }
                        (_, Err((s, r))) => {
                            c.status = *s;
                            c.reason = r.clone();
                        }
                        (Ok(v), Ok((rv, how))) => {
                            let (m, s) = mean_spread(v);
                            let (rm, rs) = mean_spread(rv);
                            let allowed = match check.tolerance {
                                Tolerance::Absolute(t) => t,
                                Tolerance::Relative(t) => t * rm.abs(),
                                Tolerance::Spread(f) => {
                                    let se = |s: Option<f64>, n: usize| {
                                        s.map_or(0.0, |s| s * s / n as f64)
                                    };
                                    f * (se(s, v.len()) + se(rs, rv.len())).sqrt()
                                }
                            };
                            let d = (m - rm).abs();
                            c.difference = Some(d);
                            c.tolerance.allowed = Some(allowed);
                            c.status = if d <= allowed {
                                Status::Pass
                            } else {
                                Status::Fail
                            };
                            c.reason = if c.status == Status::Fail {
                                format!(
                                    "{} = {} differs from {} = {} by {}, more than the {} allowed ({kind} {value}: {})",
                                    engine.name(),
                                    number(m),
                                    reference_label,
                                    number(rm),
                                    number(d),
                                    number(allowed),
                                    check.source
                                )
                            } else {
                                how.clone()
                            };
                        }
                    }
                    out.push(c);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_is_the_sample_standard_deviation() {
        let (m, s) = mean_spread(&[1.0, 2.0, 3.0]);
        assert_eq!(m, 2.0);
        assert_eq!(s, Some(1.0));
        assert_eq!(mean_spread(&[4.0]).1, None);
    }
}
