//! Turning runs into comparisons: for every check of every entry, at every sweep point, each
//! engine's value against the check's reference, with the tolerance and its source.
//!
//! With seeds, an engine's value is its mean over the seeds, reported with its standard error.
//! An `absolute` or `relative` tolerance then applies to the means. An `equivalence` tolerance
//! is the ensemble test of [`super::stats`]: the paired difference over the seeds both engines
//! ran, its 90 % interval against the suite's margin — equivalent (pass), different (fail) or
//! inconclusive (not a pass: more packings are needed).
//!
//! A run that ran but carries a known artefact (`not_comparable`: YADE's doubled facet
//! contacts, measured) is never scored, whatever the metric — maps included.

use std::collections::BTreeMap;

use serde::Serialize;

use super::engines::Engine;
use super::execute::{Outcome, Runs, Variant};
use super::measure::{lookup, lookup_map, Missing};
use super::references;
use super::stats::{self, Equivalence, MeanSe};
use super::suite::{Check, Entry, Margin, Reference, Suite, Tolerance};

/// The verdict of one comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Within tolerance (for an ensemble: equivalent within the margin).
    Pass,
    /// Outside tolerance (for an ensemble: different by more than the margin), or a run failed.
    Fail,
    /// An ensemble whose interval straddles the margin after the suite's seed budget: more
    /// packings are needed. Not a pass: `demx verify` exits 1.
    Inconclusive,
    /// The engine was excluded by the user (`--engines`, `--allow-missing`).
    Skipped,
    /// The engine cannot run the case's physics, or its run carries a measured artefact; never
    /// counted as a pass.
    NotComparable,
}

impl Status {
    /// The word used in reports.
    pub fn word(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "FAIL",
            Status::Inconclusive => "INCONCLUSIVE",
            Status::Skipped => "skipped",
            Status::NotComparable => "not comparable",
        }
    }

    /// The key in `summary.json` totals (the serialised name).
    pub fn key(self) -> &'static str {
        match self {
            Status::Pass => "pass",
            Status::Fail => "fail",
            Status::Inconclusive => "inconclusive",
            Status::Skipped => "skipped",
            Status::NotComparable => "not_comparable",
        }
    }

    /// Whether the verdict stops `demx verify` with exit code 1.
    pub fn fails_the_run(self) -> bool {
        matches!(self, Status::Fail | Status::Inconclusive)
    }
}

/// The tolerance as applied.
#[derive(Clone, Debug, Serialize)]
pub struct AppliedTolerance {
    /// `absolute`, `relative` or `equivalence (… margin)`.
    pub kind: &'static str,
    /// The number given in the suite.
    pub value: f64,
    /// The largest difference allowed here, in the metric's units (an equivalence test's
    /// margin Δ).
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
    /// The reference's label (`analytic:restitution`, `native`, `value`, `published:…`).
    pub reference: String,
    /// Values by engine and reference (means over seeds).
    pub values: BTreeMap<String, Option<f64>>,
    /// Means with their standard errors over the seeds, by engine, where there are seeds.
    pub ensembles: BTreeMap<String, MeanSe>,
    /// The per-seed values (seed index, value) behind them, by engine.
    pub samples: BTreeMap<String, Vec<(usize, f64)>>,
    /// The equivalence test of an ensemble check.
    pub equivalence: Option<Equivalence>,
    /// |value − reference|.
    pub difference: Option<f64>,
    /// The tolerance.
    pub tolerance: AppliedTolerance,
    /// The verdict.
    pub status: Status,
    /// Why (empty for a plain pass).
    pub reason: String,
}

/// Why an engine's values are not there: the verdict it gives and the reason.
type NoValues = (Status, String);

/// The per-seed values (seed index, value) of one metric for one engine at one sweep point, or
/// why there are none. A run with a measured artefact is not comparable, whatever the metric.
fn values_of(
    runs: &Runs,
    entry: usize,
    point: usize,
    engine: Engine,
    metric: &str,
) -> Result<Vec<(usize, f64)>, NoValues> {
    let mut out = Vec::new();
    for_each_run(runs, entry, point, engine, |seed, metrics| {
        let v = lookup(metrics, metric).map_err(|e| match e {
            Missing::NotReported(r) => (Status::NotComparable, r),
            Missing::Error(r) => (Status::Fail, r),
        })?;
        out.push((seed, v));
        Ok(())
    })?;
    Ok(out)
}

/// Calls `f(seed, metrics)` for every comparable run of `engine` at (entry, point); the first
/// run that is not comparable, skipped or failed ends it with its verdict.
fn for_each_run(
    runs: &Runs,
    entry: usize,
    point: usize,
    engine: Engine,
    mut f: impl FnMut(usize, &serde_json::Value) -> Result<(), NoValues>,
) -> Result<(), NoValues> {
    let mut any = false;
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
                f(v.seed, metrics)?;
                any = true;
            }
            Outcome::Skipped(r) => return Err((Status::Skipped, r.clone())),
            Outcome::NotComparable(r) => return Err((Status::NotComparable, r.clone())),
            Outcome::Failed(r) => return Err((Status::Fail, format!("the run failed: {r}"))),
        }
    }
    if !any {
        return Err((Status::Fail, "no run".into()));
    }
    Ok(())
}

/// A number for a message: fixed notation where it reads well, scientific otherwise.
pub fn number(v: f64) -> String {
    if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.4e}")
    } else {
        format!("{v:.6}")
    }
}

/// A map averaged over seeds, and the seeds it averages.
type SeedAveragedMap = (Vec<f64>, Vec<usize>);

/// The seed-averaged map of (entry, point) in an engine's runs, over the given seeds (all when
/// `None`); `Ok(None)` when the metric is not a map. Not-comparable, skipped and failed runs give
/// their verdict, as for numbers.
fn mean_map(
    runs: &Runs,
    entry: usize,
    point: usize,
    engine: Engine,
    metric: &str,
    seeds: Option<&[usize]>,
) -> Result<Option<SeedAveragedMap>, NoValues> {
    let mut sum: Option<Vec<f64>> = None;
    let mut used = Vec::new();
    let mut not_a_map = false;
    for_each_run(runs, entry, point, engine, |seed, metrics| {
        if seeds.is_some_and(|s| !s.contains(&seed)) {
            return Ok(());
        }
        let Some(m) = lookup_map(metrics, metric) else {
            not_a_map = true;
            return Ok(());
        };
        match &mut sum {
            None => sum = Some(m),
            Some(acc) if acc.len() == m.len() => acc.iter_mut().zip(&m).for_each(|(a, b)| *a += b),
            Some(acc) => {
                return Err((
                    Status::Fail,
                    format!(
                        "{}'s maps differ in size ({} and {} cells)",
                        engine.name(),
                        acc.len(),
                        m.len()
                    ),
                ))
            }
        }
        used.push(seed);
        Ok(())
    })?;
    if not_a_map {
        return Ok(None);
    }
    Ok(sum.map(|s| {
        let n = used.len() as f64;
        (s.into_iter().map(|x| x / n).collect(), used)
    }))
}

/// When the metric is a map (an array: the mill's occupancy), the comparison is the L1 distance
/// Σ|a − b| / Σ|b| between the two engines' seed-averaged maps over the seeds both ran (the
/// share of the reference's charge found elsewhere, 0 for identical maps), against the
/// tolerance as a number. `None` when the metric is not a map in both engines' runs.
fn compare_maps(
    runs: &Runs,
    entry: usize,
    point: usize,
    engine: Engine,
    reference: Engine,
    check: &Check,
    template: &Comparison,
) -> Option<Comparison> {
    let mut c = template.clone();
    c.metric = format!("{} (L1 distance)", check.metric);
    let maps = mean_map(runs, entry, point, reference, &check.metric, None).and_then(|b| {
        let Some((b, seeds)) = b else {
            return Ok(None);
        };
        Ok(mean_map(runs, entry, point, engine, &check.metric, Some(&seeds))?.map(|a| (a, b)))
    });
    let ((a, used), b) = match maps {
        Ok(Some(m)) => m,
        Ok(None) => return None,
        Err((status, why)) => {
            c.status = status;
            c.reason = why;
            return Some(c);
        }
    };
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
    let allowed = check.tolerance.value();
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
        "L1 distance Σ|{e} − {r}| / Σ|{r}| = {} of the time-averaged solid fraction, maps averaged over {} seed(s)",
        number(l1),
        used.len(),
        e = engine.name(),
        r = reference.name()
    );
    Some(c)
}

/// The engine's and the reference's per-seed values paired by seed (the seeds both have).
fn paired(a: &[(usize, f64)], b: &[(usize, f64)]) -> (Vec<f64>, Vec<f64>) {
    a.iter()
        .filter_map(|&(s, x)| b.iter().find(|(t, _)| *t == s).map(|&(_, y)| (x, y)))
        .unzip()
}

fn just_values(v: &[(usize, f64)]) -> Vec<f64> {
    v.iter().map(|&(_, x)| x).collect()
}

/// The verdict of an ensemble check of `engine` (values `mine`) against `reference` (`theirs`).
fn judge_ensemble(
    c: &mut Comparison,
    margin: Margin,
    mine: &[(usize, f64)],
    theirs: &[(usize, f64)],
    source: &str,
) {
    let (a, b) = paired(mine, theirs);
    let reference_mean = stats::mean_se(&just_values(theirs)).mean;
    let delta = match margin {
        Margin::Absolute(d) => d,
        Margin::Relative(r) => r * reference_mean.abs(),
    };
    c.tolerance.allowed = Some(delta);
    let Some(e) = stats::equivalence(&a, &b, delta) else {
        c.status = Status::Inconclusive;
        c.reason = format!(
            "{} seed(s) ran in both {} and {}: an interval needs two",
            a.len(),
            c.engine,
            c.reference
        );
        return;
    };
    c.difference = Some(e.difference.abs());
    let (lo, hi) = e.interval;
    let what = format!(
        "paired difference {} − {} = {} ± {} (SE, {} seeds), 90 % interval [{}, {}] against the margin ±{} ({source})",
        c.engine,
        c.reference,
        number(e.difference),
        number(e.se),
        e.n,
        number(lo),
        number(hi),
        number(delta)
    );
    let (status, verdict) = match e.outcome {
        stats::Outcome::Equivalent => (Status::Pass, "equivalent"),
        stats::Outcome::Different => (Status::Fail, "different"),
        stats::Outcome::Inconclusive => (
            Status::Inconclusive,
            "inconclusive (the interval straddles the margin: more packings are needed)",
        ),
    };
    c.status = status;
    c.reason = format!("{verdict}: {what}");
    c.equivalence = Some(e);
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
                let common = reference_values(runs, k, point, check, first);
                for &engine in &entry.engines {
                    if check.reference == Reference::Engine(engine) {
                        continue;
                    }
                    let mut c = new_comparison(entry, first, check, engine);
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
                    record_means(&mut c, entry.seeds.is_some(), &mine, &reference);
                    match (&mine, &reference) {
                        (Err((s, r)), _) | (_, Err((s, r))) => {
                            c.status = *s;
                            c.reason = r.clone();
                        }
                        (Ok(v), Ok((rv, how))) => {
                            judge(&mut c, check, v, rv, how);
                        }
                    }
                    out.push(c);
                }
            }
        }
    }
    out
}

/// A reference's per-seed values and how they were obtained, or why there are none.
type ReferenceValues = Result<(Vec<(usize, f64)>, String), NoValues>;

/// The reference of a check at sweep point `point` of entry `k` (whose first variant is
/// `first`), the same for every engine; a metric reference is each engine's own, so it is
/// empty here.
fn reference_values(
    runs: &Runs,
    k: usize,
    point: usize,
    check: &Check,
    first: &Variant,
) -> ReferenceValues {
    // The reference: (per-seed values, how it was obtained) or why there is none.
    match &check.reference {
        Reference::Analytic(a) => references::evaluate(a, &first.case)
            .map(|(v, how)| (vec![(0, v)], how))
            .map_err(|r| (Status::NotComparable, r)),
        Reference::Published(p) => references::published(p, &first.case)
            .map(|(v, how)| (vec![(0, v)], how))
            .map_err(|r| (Status::NotComparable, r)),
        Reference::Value(v) => Ok((vec![(0, *v)], check.source.clone())),
        Reference::Engine(e) => values_of(runs, k, point, *e, &check.metric)
            .map(|v| (v, String::new()))
            .map_err(|(s, r)| (s, format!("reference {}: {r}", e.name()))),
        // Per engine, in `compare`.
        Reference::Metric(_) => Ok((Vec::new(), String::new())),
    }
}

/// The comparison of `engine` under a check at the sweep point of variant `first`, before any
/// value is in: failing, with no reason yet.
fn new_comparison(entry: &Entry, first: &Variant, check: &Check, engine: Engine) -> Comparison {
    let reference_label = check.reference.label();
    Comparison {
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
        ensembles: BTreeMap::new(),
        samples: BTreeMap::new(),
        equivalence: None,
        difference: None,
        tolerance: AppliedTolerance {
            kind: check.tolerance.kind(),
            value: check.tolerance.value(),
            allowed: None,
            source: check.source.clone(),
        },
        status: Status::Fail,
        reason: String::new(),
    }
}

/// The engine's and the reference's mean over the seeds, where each has values; over several
/// seeds of a seeded entry, also the mean's standard error and the per-seed samples.
fn record_means(
    c: &mut Comparison,
    seeded: bool,
    mine: &Result<Vec<(usize, f64)>, NoValues>,
    reference: &ReferenceValues,
) {
    for (label, v) in [
        (c.engine.clone(), mine.as_ref().ok()),
        (c.reference.clone(), reference.as_ref().ok().map(|r| &r.0)),
    ] {
        if let Some(v) = v {
            let m = stats::mean_se(&just_values(v));
            c.values.insert(label.clone(), Some(m.mean));
            if seeded && v.len() > 1 {
                c.ensembles.insert(label.clone(), m);
                c.samples.insert(label, v.clone());
            }
        }
    }
}

/// The verdict of a check with both sides' values.
fn judge(
    c: &mut Comparison,
    check: &Check,
    mine: &[(usize, f64)],
    theirs: &[(usize, f64)],
    how: &str,
) {
    let m = stats::mean_se(&just_values(mine)).mean;
    let rm = stats::mean_se(&just_values(theirs)).mean;
    let allowed = match check.tolerance {
        Tolerance::Absolute(t) => t,
        Tolerance::Relative(t) => t * rm.abs(),
        Tolerance::Equivalence(margin) => {
            return judge_ensemble(c, margin, mine, theirs, &check.source);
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
            "{} = {} differs from {} = {} by {}, more than the {} allowed ({} {}: {})",
            c.engine,
            number(m),
            c.reference,
            number(rm),
            number(d),
            number(allowed),
            c.tolerance.kind,
            c.tolerance.value,
            check.source
        )
    } else {
        how.to_string()
    };
}
