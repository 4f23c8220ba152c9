//! The objective: a candidate set of parameter values is written into each target's case, every
//! target point (sweep value) is run natively once per seed, and the misfit is the weighted least
//! squares
//!
//! χ² = Σ_targets Σ_points ((m̄ − y) / σ)²,
//!
//! m̄ the model's metric averaged over the point's seeds, y the measured value and σ its standard
//! uncertainty (the least-squares estimator of independent Gaussian errors; Press et al.,
//! *Numerical Recipes*, 3rd ed., §15.1). A run that fails, or a bulk metric measured before the
//! flow is steady, makes the candidate's χ² infinite and says why.
//!
//! Steady state before a bulk metric:
//! - `hopper.*`: the discharge rate is the slope over the steady window (20–80 % of the discharged
//!   mass, `metrics::hopper`); it counts only when that fit's R² reaches `fit.min_r2` (0.99,
//!   docs/verification.md §4).
//! - `mill.*`: averaged over the last `verify::measure::MILL_REVOLUTIONS` revolutions; it counts
//!   only when the run lasts at least twice that, so as many revolutions of spin-up precede the
//!   average as are averaged.
//!
//! Every run is a harness run (`verify::execute::run_one`) in
//! `OUT/evals/eNNNN/TARGET/p{point}_s{seed}/native/` with its own `metrics.json`; the runs of a
//! batch of candidates go in parallel up to the job count, and results come back in a fixed order,
//! so a spec gives the same fit for any job count.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;

use super::choice::Selection;
use super::spec::Spec;
use crate::case::Case;
use crate::error::{Error, Result};
use crate::verify::engines::Engine;
use crate::verify::execute::{self, Outcome, Variant};
use crate::verify::measure::{self, lookup, Missing, MILL_REVOLUTIONS};
use crate::verify::suite::{load_case_doc, read_case_doc, set_key};

/// One target point of one candidate.
#[derive(Clone, Debug, Serialize)]
pub struct PointValue {
    /// `v_n = -1` (empty without a sweep).
    pub label: String,
    /// The sweep value, if any.
    pub x: Option<f64>,
    /// The measured value y.
    pub measured: f64,
    /// Its uncertainty σ.
    pub sigma: f64,
    /// The model's value m̄ (mean over seeds); `None` when a run failed.
    pub model: Option<f64>,
    /// The value of each seed.
    pub seeds: Vec<Option<f64>>,
    /// The standard error of m̄ over the seeds (two seeds or more).
    pub sem: Option<f64>,
    /// (m̄ − y)/σ.
    pub pull: Option<f64>,
    /// Why there is no model value.
    pub problems: Vec<String>,
}

/// One evaluation of the objective.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// Its number (0, 1, … in the order the fit asked for them).
    pub index: usize,
    /// Why it was run: `simplex` (the first simplex), `search`, `jacobian`.
    pub purpose: String,
    /// The parameter values, in the spec's order.
    pub values: Vec<f64>,
    /// χ² (infinite when a point has no value).
    pub chi2: f64,
    /// Per target, per point.
    pub targets: Vec<Vec<PointValue>>,
    /// Wall time of the batch it ran in, s.
    pub wall_s: f64,
}

impl Evaluation {
    /// The pulls (m̄ − y)/σ of every point, targets in order; `None` if any is missing.
    pub fn pulls(&self) -> Option<Vec<f64>> {
        self.targets.iter().flatten().map(|p| p.pull).collect()
    }
}

/// A spec's cases, ready to be run at any candidate.
pub struct Objective<'a> {
    spec: &'a Spec,
    selection: Selection,
    docs: BTreeMap<String, toml::Value>,
    out: PathBuf,
    jobs: usize,
    time_limit: Duration,
    next: AtomicUsize,
    quiet: bool,
}

/// One simulation of an evaluation batch: candidate, target, point, seed.
#[derive(Clone, Copy)]
struct Task {
    candidate: usize,
    target: usize,
    point: usize,
    seed: usize,
}

/// A run of an evaluation batch: the task that first needs it, and its case document (or why
/// the document could not be made).
type PlannedRun = (Task, std::result::Result<toml::Value, String>);

impl<'a> Objective<'a> {
    /// The objective of `spec` under one value of each of its choices, running into
    /// `out/evals` on up to `jobs` parallel runs.
    pub fn new(
        spec: &'a Spec,
        selection: Selection,
        out: &Path,
        jobs: usize,
        quiet: bool,
    ) -> Result<Objective<'a>> {
        let mut docs = BTreeMap::new();
        for name in spec.file.cases.keys() {
            docs.insert(name.clone(), read_case_doc(&spec.case_path(name))?);
        }
        Ok(Objective {
            spec,
            selection,
            docs,
            out: out.to_path_buf(),
            jobs: jobs.max(1),
            time_limit: Duration::from_secs(3600),
            next: AtomicUsize::new(0),
            quiet,
        })
    }

    /// The evaluations run so far.
    pub fn count(&self) -> usize {
        self.next.load(Ordering::SeqCst)
    }

    /// The choices' values this objective runs under.
    pub fn selection(&self) -> &Selection {
        &self.selection
    }

    /// The case document `case` with the selected choices and the candidate's values written
    /// into its keys.
    pub fn case_doc(&self, case: &str, values: &[f64]) -> Result<toml::Value> {
        let mut doc = self.docs[case].clone();
        self.selection
            .apply(&self.spec.file.choices, case, &mut doc)
            .map_err(|m| Error::input(&self.spec.path, format!("choice.keys.{case}"), m))?;
        for (k, p) in self.spec.file.parameters.iter().enumerate() {
            for path in p.keys.get(case).into_iter().flatten() {
                set_key(&mut doc, path, toml::Value::Float(values[k])).map_err(|m| {
                    Error::input(&self.spec.path, format!("parameter[{k}].keys.{case}"), m)
                })?;
            }
        }
        Ok(doc)
    }

    /// The case document of target `t` at point `p` and seed `s` for a candidate.
    fn doc_at(&self, values: &[f64], t: usize, p: usize, s: usize) -> Result<toml::Value> {
        let target = &self.spec.file.targets[t];
        let mut doc = self.case_doc(&target.case, values)?;
        if let Some(sw) = &target.sweep {
            set_key(&mut doc, &sw.key, sw.values[p].clone())
                .map_err(|m| Error::input(&self.spec.path, format!("target[{t}].sweep.key"), m))?;
        }
        if let Some(sw) = &target.seeds {
            set_key(&mut doc, &sw.key, sw.values[s].clone())
                .map_err(|m| Error::input(&self.spec.path, format!("target[{t}].seeds.key"), m))?;
        }
        Ok(doc)
    }

    /// The case of target `t` at point `p` and seed `s` for a candidate: its document edited
    /// and resolved (a candidate the case rejects — a restitution outside (0, 1] — is an error
    /// naming the key).
    pub fn case_at(&self, values: &[f64], t: usize, p: usize, s: usize) -> Result<Case> {
        let doc = self.doc_at(values, t, p, s)?;
        load_case_doc(&self.spec.case_path(&self.spec.file.targets[t].case), &doc)
    }

    /// The folder of evaluation `index`'s runs.
    fn eval_dir(&self, index: usize) -> PathBuf {
        self.out.join("evals").join(format!("e{index:04}"))
    }

    /// Removes the run folders of evaluation `index` (unless the spec keeps every run): its
    /// values stay in the record, its files would only fill the disk.
    pub fn discard(&self, index: usize) {
        if !self.spec.file.fit.keep_runs {
            // A folder that cannot be removed costs disk space, not correctness.
            let _ = std::fs::remove_dir_all(self.eval_dir(index));
        }
    }

    /// Evaluates a batch of candidates, every run of every candidate in parallel. Targets that
    /// need the same case at the same point and seed (a restitution and a contact time of one
    /// impact) share one run.
    pub fn evaluate(&self, candidates: &[Vec<f64>], purpose: &str) -> Vec<Evaluation> {
        let first = self.next.fetch_add(candidates.len(), Ordering::SeqCst);
        let targets = &self.spec.file.targets;
        let (tasks, runs) = self.plan_runs(candidates);
        let t0 = Instant::now();
        let threads = if self.jobs > 1 {
            1
        } else {
            execute::free_cores()
        };
        let results = execute::parallel(&runs, self.jobs, |(task, doc)| {
            self.run(doc, first + task.candidate, task, threads)
        });
        let wall_s = t0.elapsed().as_secs_f64();
        let mut by: BTreeMap<(usize, usize, usize), Vec<std::result::Result<f64, String>>> =
            BTreeMap::new();
        for (task, run) in &tasks {
            let metric = &targets[task.target].metric;
            let value = results[*run]
                .as_ref()
                .map_err(Clone::clone)
                .and_then(|(case, m)| {
                    steady(case, m, metric, self.spec.file.fit.min_r2)?;
                    lookup(m, metric).map_err(|m| match m {
                        Missing::NotReported(r) | Missing::Error(r) => r,
                    })
                });
            by.entry((task.candidate, task.target, task.point))
                .or_default()
                .push(value);
        }
        candidates
            .iter()
            .enumerate()
            .map(|(c, values)| {
                let targets: Vec<Vec<PointValue>> = targets
                    .iter()
                    .enumerate()
                    .map(|(t, target)| {
                        (0..target.points())
                            .map(|p| point_value(target, p, &by[&(c, t, p)]))
                            .collect()
                    })
                    .collect();
                let chi2 = targets
                    .iter()
                    .flatten()
                    .map(|p| p.pull.map_or(f64::INFINITY, |r| r * r))
                    .sum();
                Evaluation {
                    index: first + c,
                    purpose: purpose.to_string(),
                    values: values.clone(),
                    chi2,
                    targets,
                    wall_s,
                }
            })
            .collect()
    }

    /// Every task of a batch (candidate, target, point, seed) with the index of the run it
    /// reads, and the runs: one per distinct case document of a candidate, each with the task
    /// that first needed it and the document (or why it could not be made).
    fn plan_runs(&self, candidates: &[Vec<f64>]) -> (Vec<(Task, usize)>, Vec<PlannedRun>) {
        let targets = &self.spec.file.targets;
        let mut tasks = Vec::new();
        let mut runs: Vec<PlannedRun> = Vec::new();
        let mut seen: BTreeMap<(usize, String), usize> = BTreeMap::new();
        for (c, values) in candidates.iter().enumerate() {
            for (t, target) in targets.iter().enumerate() {
                for point in 0..target.points() {
                    for seed in 0..target.seeds() {
                        let task = Task {
                            candidate: c,
                            target: t,
                            point,
                            seed,
                        };
                        let doc = self
                            .doc_at(values, t, point, seed)
                            .map_err(|e| e.to_string());
                        let text = match &doc {
                            Ok(d) => format!("{}\n{d}", target.case),
                            // Never shared: each keeps its own reason.
                            Err(_) => format!("error {t} {point} {seed}"),
                        };
                        let run = *seen.entry((c, text)).or_insert_with(|| {
                            runs.push((task, doc));
                            runs.len() - 1
                        });
                        tasks.push((task, run));
                    }
                }
            }
        }
        (tasks, runs)
    }

    /// Says one line about an evaluation (unless quiet).
    pub fn say(&self, e: &Evaluation, best: f64) {
        if self.quiet {
            return;
        }
        let values: Vec<String> = self
            .spec
            .file
            .parameters
            .iter()
            .zip(&e.values)
            .map(|(p, v)| format!("{} = {v:.6e}", p.name))
            .collect();
        let problems: Vec<&String> = e
            .targets
            .iter()
            .flatten()
            .flat_map(|p| &p.problems)
            .collect();
        let why = problems
            .first()
            .map_or(String::new(), |p| format!(" — {p}"));
        let under = if self.selection.0.is_empty() {
            String::new()
        } else {
            format!(" [{}]", self.selection.label())
        };
        crate::progress::line(&format!(
            "calibrate{under}: evaluation {} ({}): {}: χ² = {:.4e} (best {:.4e}), {:.1} s{why}",
            e.index,
            e.purpose,
            values.join(", "),
            e.chi2,
            best.min(e.chi2),
            e.wall_s
        ));
    }

    /// Runs one case document natively; its resolved case (settled) and metrics.
    fn run(
        &self,
        doc: &std::result::Result<toml::Value, String>,
        index: usize,
        task: &Task,
        threads: usize,
    ) -> std::result::Result<(Case, serde_json::Value), String> {
        let target = &self.spec.file.targets[task.target];
        let doc = doc.as_ref().map_err(Clone::clone)?;
        let case = load_case_doc(&self.spec.case_path(&target.case), doc)
            .map_err(|e| format!("the candidate is not a valid case: {e}"))?;
        let dir = self
            .eval_dir(index)
            .join(&target.name)
            .join(format!("p{}_s{}", task.point, task.seed));
        let case = if case.settle.is_some() {
            execute::settle_case(&case, &dir, threads).map_err(|e| format!("settling: {e}"))?
        } else {
            case
        };
        let v = Variant {
            entry: task.target,
            point: task.point,
            sweep_value: target.abscissa(task.point),
            label: target.label(task.point),
            seed: task.seed,
            case,
            dir,
        };
        match execute::run_one(&v, Engine::Native, threads, self.time_limit) {
            Outcome::Done { metrics, .. } => Ok((v.case, metrics)),
            Outcome::Failed(r) | Outcome::Skipped(r) | Outcome::NotComparable(r) => Err(r),
        }
    }
}

/// Whether a bulk metric was measured on a steady flow (see the module's doc).
pub fn steady(
    case: &Case,
    metrics: &serde_json::Value,
    metric: &str,
    min_r2: f64,
) -> std::result::Result<(), String> {
    if metric.starts_with("hopper.") {
        let r2 = lookup(metrics, "hopper.discharge_r2").map_err(|m| match m {
            Missing::NotReported(r) | Missing::Error(r) => r,
        })?;
        if r2 < min_r2 {
            return Err(format!(
                "the discharge was not steady: R² = {r2:.4} of the steady-window fit < {min_r2}"
            ));
        }
    }
    if metric.starts_with("mill.") {
        if let Some(m) = measure::mill_spec(case) {
            let revolutions = case.file.simulation.duration * m.omega.abs() / std::f64::consts::TAU;
            if revolutions < 2.0 * MILL_REVOLUTIONS {
                return Err(format!(
                    "the mill turns {revolutions:.2} revolutions: a steady average over the last \
                     {MILL_REVOLUTIONS} needs at least {} (as many of spin-up before them)",
                    2.0 * MILL_REVOLUTIONS
                ));
            }
        }
    }
    Ok(())
}

fn point_value(
    target: &super::spec::Target,
    p: usize,
    seeds: &[std::result::Result<f64, String>],
) -> PointValue {
    let n = target.points();
    let measured = target.measured.at(p, n).unwrap_or(f64::NAN);
    let sigma = target.sigma.at(p, n).unwrap_or(f64::NAN);
    let problems: Vec<String> = seeds
        .iter()
        .enumerate()
        .filter_map(|(s, r)| r.as_ref().err().map(|e| format!("seed {s}: {e}")))
        .collect();
    let ok: Vec<f64> = seeds
        .iter()
        .filter_map(|r| r.as_ref().ok().copied())
        .collect();
    // Every seed must give a value: a mean over the seeds that happened to succeed would be
    // biased towards the flows that behave.
    let (model, sem) = if problems.is_empty() && !ok.is_empty() {
        let k = ok.len() as f64;
        let mean = ok.iter().sum::<f64>() / k;
        let sem = (ok.len() > 1).then(|| {
            let var = ok.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (k - 1.0);
            (var / k).sqrt()
        });
        (Some(mean), sem)
    } else {
        (None, None)
    };
    PointValue {
        label: target.label(p),
        x: target.abscissa(p),
        measured,
        sigma,
        model,
        seeds: seeds.iter().map(|r| r.as_ref().ok().copied()).collect(),
        sem,
        pull: model.map(|m| (m - measured) / sigma),
        problems,
    }
}
