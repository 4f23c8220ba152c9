//! `--confirm`: the fitted set run in LIGGGHTS and YADE through their engines, every target point
//! and seed, each target metric measured by the same code as the native value (`verify::measure`)
//! and reported beside it, so a user sees whether the calibration carries over. An engine not
//! installed is skipped with the package to install; one that cannot express the case (YADE's
//! always-clipped normal force, …) is reported as not comparable with the writer's reason.

use std::path::Path;
use std::time::Duration;

use serde::Serialize;

use super::objective::{steady, Evaluation, Objective};
use super::spec::Spec;
use crate::verify::engines::Engine;
use crate::verify::execute::{self, Outcome, Variant};
use crate::verify::measure::{lookup, Missing};
use crate::verify::suite::number;

/// One engine's value of a target point.
#[derive(Clone, Debug, Serialize)]
pub struct EngineValue {
    /// `liggghts` or `yade`.
    pub engine: String,
    /// The mean over the seeds, when every seed gave one.
    pub value: Option<f64>,
    /// `done`, `skipped`, `not_comparable` or `failed`.
    pub status: String,
    /// Why there is no value.
    pub reason: String,
}

/// One target point: the measurement, the native fit and each engine.
#[derive(Clone, Debug, Serialize)]
pub struct ConfirmPoint {
    /// The target's name.
    pub target: String,
    /// The sweep point (`v_n = -1`), empty without a sweep.
    pub label: String,
    /// The measured value.
    pub measured: f64,
    /// Its σ.
    pub sigma: f64,
    /// The native value at the fitted set.
    pub native: Option<f64>,
    /// LIGGGHTS and YADE.
    pub engines: Vec<EngineValue>,
}

/// What one run gave: a value, or (status, reason).
type RunResult = std::result::Result<f64, (&'static str, String)>;

/// Runs every target point of the fitted set in LIGGGHTS and YADE into `out/confirm`.
pub fn confirm(
    spec: &Spec,
    objective: &Objective,
    best: &Evaluation,
    out: &Path,
    jobs: usize,
    time_limit: Duration,
) -> Vec<ConfirmPoint> {
    let engines = [Engine::Liggghts, Engine::Yade];
    let mut tasks = Vec::new();
    for (t, target) in spec.file.targets.iter().enumerate() {
        for p in 0..target.points() {
            for s in 0..target.seeds() {
                tasks.push((t, p, s));
            }
        }
    }
    let threads = if jobs > 1 { 1 } else { execute::free_cores() };
    let results: Vec<Vec<RunResult>> = execute::parallel(&tasks, jobs, |&(t, p, s)| {
        let v = match confirm_variant(spec, objective, best, out, threads, (t, p, s)) {
            Ok(v) => v,
            Err(e) => {
                return engines
                    .iter()
                    .map(|_| Err(("failed", e.to_string())))
                    .collect()
            }
        };
        engines
            .iter()
            .map(|&engine| engine_run(spec, &v, engine, threads, time_limit))
            .collect()
    });
    confirm_points(spec, best, &engines, &results)
}

/// Target `t`'s case at point `p` and seed `s` with the fitted values (settled first when the
/// case settles), as a variant run in `out/confirm/TARGET/pP_sS`.
fn confirm_variant(
    spec: &Spec,
    objective: &Objective,
    best: &Evaluation,
    out: &Path,
    threads: usize,
    (t, p, s): (usize, usize, usize),
) -> crate::error::Result<Variant> {
    let target = &spec.file.targets[t];
    let dir = out
        .join("confirm")
        .join(&target.name)
        .join(format!("p{p}_s{s}"));
    let case = objective
        .case_at(&best.values, t, p, s)
        .and_then(|c| match c.settle {
            Some(_) => execute::settle_case(&c, &dir, threads),
            None => Ok(c),
        })?;
    Ok(Variant {
        entry: t,
        point: p,
        sweep_value: target.sweep.as_ref().and_then(|sw| number(&sw.values[p])),
        label: target.label(p),
        seed: s,
        case,
        dir,
    })
}

/// One engine's run of a variant: the target's metric, once the run is done, comparable and
/// steady; else why not.
fn engine_run(
    spec: &Spec,
    v: &Variant,
    engine: Engine,
    threads: usize,
    time_limit: Duration,
) -> RunResult {
    let target = &spec.file.targets[v.entry];
    if let Err(why) = engine.available() {
        return Err(("skipped", why));
    }
    match execute::run_one(v, engine, threads, time_limit) {
        Outcome::Done {
            metrics,
            not_comparable,
            ..
        } => {
            if !not_comparable.is_empty() {
                return Err(("not_comparable", not_comparable.join("; ")));
            }
            steady(&v.case, &metrics, &target.metric, spec.file.fit.min_r2)
                .map_err(|r| ("failed", r))?;
            lookup(&metrics, &target.metric).map_err(|m| match m {
                Missing::NotReported(r) => ("not_comparable", r),
                Missing::Error(r) => ("failed", r),
            })
        }
        Outcome::Skipped(r) => Err(("skipped", r)),
        Outcome::NotComparable(r) => Err(("not_comparable", r)),
        Outcome::Failed(r) => Err(("failed", r)),
    }
}

/// The runs' results gathered per target point (in task order: targets, points, seeds), each
/// engine's value the mean over the seeds.
fn confirm_points(
    spec: &Spec,
    best: &Evaluation,
    engines: &[Engine],
    results: &[Vec<RunResult>],
) -> Vec<ConfirmPoint> {
    let mut points = Vec::new();
    let mut k = 0;
    for (t, target) in spec.file.targets.iter().enumerate() {
        for p in 0..target.points() {
            let runs = &results[k..k + target.seeds()];
            k += target.seeds();
            let pv = &best.targets[t][p];
            let engine_values = engines
                .iter()
                .enumerate()
                .map(|(e, engine)| {
                    let seeds: Vec<&RunResult> = runs.iter().map(|r| &r[e]).collect();
                    seed_mean(*engine, &seeds)
                })
                .collect();
            points.push(ConfirmPoint {
                target: target.name.clone(),
                label: pv.label.clone(),
                measured: pv.measured,
                sigma: pv.sigma,
                native: pv.model,
                engines: engine_values,
            });
        }
    }
    points
}

/// One engine's value at a target point: the mean over its seeds, or the first seed's failure.
fn seed_mean(engine: Engine, seeds: &[&RunResult]) -> EngineValue {
    match seeds.iter().find_map(|r| r.as_ref().err()) {
        Some((status, reason)) => EngineValue {
            engine: engine.name().into(),
            value: None,
            status: status.to_string(),
            reason: reason.clone(),
        },
        None => {
            let vals: Vec<f64> = seeds
                .iter()
                .filter_map(|r| r.as_ref().ok())
                .copied()
                .collect();
            EngineValue {
                engine: engine.name().into(),
                value: Some(vals.iter().sum::<f64>() / vals.len() as f64),
                status: "done".into(),
                reason: String::new(),
            }
        }
    }
}

/// The confirmation as a table: one line per target point.
pub fn table(points: &[ConfirmPoint]) -> String {
    let num = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.6e}"));
    let mut s = format!(
        "{:<28} {:>13} {:>13} {:>13} {:>13} {:>13}\n",
        "target", "measured", "σ", "native", "liggghts", "yade"
    );
    let mut notes = Vec::new();
    for p in points {
        let name = if p.label.is_empty() {
            p.target.clone()
        } else {
            format!("{} [{}]", p.target, p.label)
        };
        let cell = |e: &EngineValue| match e.value {
            Some(v) => format!("{v:.6e}"),
            None => e.status.clone(),
        };
        s.push_str(&format!(
            "{:<28} {:>13} {:>13} {:>13} {:>13} {:>13}\n",
            name,
            num(Some(p.measured)),
            num(Some(p.sigma)),
            num(p.native),
            cell(&p.engines[0]),
            cell(&p.engines[1]),
        ));
        for e in &p.engines {
            if e.value.is_none() && !notes.contains(&format!("{}: {}", e.engine, e.reason)) {
                notes.push(format!("{}: {}", e.engine, e.reason));
            }
        }
    }
    for n in notes {
        s.push_str(&format!("  {n}\n"));
    }
    s
}
