//! Calibration: contact parameters for the native solver, LIGGGHTS and YADE (docs/design.md: users
//! calibrate stiffness, damping and friction and carry the set into the code they use).
//!
//! - [`translate`]: direct translation of physical targets, `demx calibrate --from-targets FILE`.
//! - Fitting to measured targets, `demx calibrate SPEC`: the modules below.
//!
//! Pipeline: [`spec`] (free parameters as dotted paths into cases, with bounds; targets as
//! harness metrics with measured values and σ) → [`objective`] (χ² of a candidate from harness
//! runs, seeds averaged, bulk metrics only once steady) → [`optimise`] (Nelder–Mead within the
//! bounds, until a tolerance or the budget) → [`uncertainty`] (finite-difference Jacobian at the
//! optimum, (JᵀJ)⁻¹) → [`report`] (calibration.json, plots, the fitted cases and their LIGGGHTS
//! and YADE translations) → [`confirm`] (with `--confirm`: the fitted set in LIGGGHTS and YADE).
//!
//! A calibration is *reached* when every target point lies within `fit.accept`·σ of its
//! measurement at the best point found. Otherwise the command says which targets were missed,
//! by how much, and which parameters ended at a bound, writes the best point all the same, and
//! exits 1: never a false success.

pub mod choice;
pub mod confirm;
pub mod objective;
pub mod optimise;
pub mod report;
pub mod spec;
pub mod translate;
pub mod uncertainty;

use std::path::{Path, PathBuf};
use std::time::Duration;

pub use spec::Spec;

use crate::error::{Error, Result};
use objective::{Evaluation, Objective, PointValue};
use report::{ChoiceFit, Fitted, Report};

/// How to run a calibration.
#[derive(Clone, Debug)]
pub struct Options {
    /// The output folder.
    pub out: PathBuf,
    /// Simulations in parallel (capped at the free cores).
    pub jobs: usize,
    /// Evaluations at most (default: the spec's `fit.budget`).
    pub budget: Option<usize>,
    /// Run the fitted set in LIGGGHTS and YADE too.
    pub confirm: bool,
    /// Print nothing but the result.
    pub quiet: bool,
    /// Wall-clock limit of one external run (`--confirm`).
    pub time_limit: Duration,
}

/// What a calibration found (everything is also in `calibration.json`).
pub struct Calibration {
    /// The report written.
    pub report: Report,
    /// Where it is.
    pub out: PathBuf,
}

/// Fraction of the range within which a value counts as at its bound.
const AT_BOUND: f64 = 1e-3;

/// One continuous fit, under one selection of the spec's choices.
struct Fit<'a> {
    objective: Objective<'a>,
    best: Evaluation,
    evaluations: Vec<Evaluation>,
    sensitivity: Option<uncertainty::Sensitivity>,
    parameters: Vec<Fitted>,
    termination: String,
    reached: bool,
    statement: String,
}

/// Runs a calibration and writes its outputs into `opts.out`: one fit per combination of the
/// choices' values (one fit without choices), the lowest χ² chosen.
pub fn calibrate(spec_path: &Path, opts: &Options) -> Result<Calibration> {
    let spec = Spec::load(spec_path)?;
    let budget = opts.budget.unwrap_or(spec.file.fit.budget);
    let n = spec.file.parameters.len();
    if budget < n + 2 {
        return Err(Error::usage(
            "--budget",
            format!(
                "{budget} evaluations cannot build the first simplex of {n} parameters (needs {})",
                n + 2
            ),
        ));
    }
    crate::progress::silence();
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::io(&opts.out, e))?;
    let jobs = opts.jobs.min(crate::verify::execute::free_cores()).max(1);
    let selections = choice::selections(&spec.file.choices);
    if !opts.quiet {
        crate::progress::line(&format!(
            "calibrate {} ({}): {n} parameters, {} target points, budget {budget} evaluations per fit, {} fit(s), {jobs} job(s)",
            spec.file.name,
            spec.path.display(),
            spec.file.targets.iter().map(|t| t.points()).sum::<usize>(),
            selections.len(),
        ));
    }
    let mut fits = Vec::new();
    for s in selections {
        let dir = if s.0.is_empty() {
            opts.out.clone()
        } else {
            opts.out.join("choices").join(s.dir_name())
        };
        fits.push(fit(&spec, s, &dir, jobs, budget, opts.quiet)?);
    }
    let chosen = (0..fits.len())
        .min_by(|&a, &b| fits[a].best.chi2.total_cmp(&fits[b].best.chi2))
        .unwrap_or(0);
    let choices = if spec.file.choices.is_empty() {
        Vec::new()
    } else {
        fits.iter()
            .enumerate()
            .map(|(k, f)| choice_fit(&spec, f, k == chosen))
            .collect()
    };
    let fit = fits.swap_remove(chosen);
    let report = write_outputs(&spec, opts, jobs, fit, choices)?;
    Ok(Calibration {
        report,
        out: opts.out.clone(),
    })
}

/// The continuous fit under `selection`: the search, the sensitivity at its best point, the
/// fitted values and the verdict; its runs go into `dir/evals`.
fn fit<'a>(
    spec: &'a Spec,
    selection: choice::Selection,
    dir: &Path,
    jobs: usize,
    budget: usize,
    quiet: bool,
) -> Result<Fit<'a>> {
    let objective = Objective::new(spec, selection, dir, jobs, quiet)?;
    let search = optimise::search(spec, &objective, budget)?;
    let best = search.evaluations[search.best].clone();
    let mut evaluations = search.evaluations;
    let sensitivity = if best.chi2.is_finite() {
        let (s, runs) = uncertainty::sensitivity(spec, &objective, &best);
        evaluations.extend(runs);
        Some(s)
    } else {
        None
    };
    let parameters = fitted_parameters(spec, &best, sensitivity.as_ref());
    let (reached, statement) = verdict(
        spec,
        &best,
        &parameters,
        &search.termination,
        search.converged,
    );
    Ok(Fit {
        objective,
        best,
        evaluations,
        sensitivity,
        parameters,
        termination: search.termination,
        reached,
        statement,
    })
}

/// One line of the per-choice table: what the fit under a selection found.
fn choice_fit(spec: &Spec, f: &Fit, chosen: bool) -> ChoiceFit {
    let accept = spec.file.fit.accept;
    let (reached_points, missed_points): (Vec<_>, Vec<_>) = spec
        .file
        .targets
        .iter()
        .zip(&f.best.targets)
        .flat_map(|(t, points)| {
            points
                .iter()
                .map(move |p| (point_name(t, p), within(p, accept)))
        })
        .partition(|(_, ok)| *ok);
    ChoiceFit {
        choice: f.objective.selection().clone(),
        chosen,
        reached: f.reached,
        chi2: f.best.chi2,
        parameters: f.parameters.clone(),
        reached_points: reached_points.into_iter().map(|(n, _)| n).collect(),
        missed_points: missed_points.into_iter().map(|(n, _)| n).collect(),
        evaluations: f.evaluations.len(),
        termination: f.termination.clone(),
    }
}

/// Writes the chosen fit's cases, translations, plots and calibration.json (with `--confirm`,
/// after running the fitted set in LIGGGHTS and YADE).
fn write_outputs(
    spec: &Spec,
    opts: &Options,
    jobs: usize,
    fit: Fit,
    choices: Vec<ChoiceFit>,
) -> Result<Report> {
    let n = spec.file.parameters.len();
    let chosen = fit.objective.selection().clone();
    let statement = if choices.is_empty() {
        fit.statement
    } else {
        format!(
            "{} chosen (the lowest χ² of {} fits): {}",
            chosen.label(),
            choices.len(),
            fit.statement
        )
    };
    let fitted_cases = report::write_fitted(spec, &fit.objective, &fit.best.values, &opts.out)?;
    let confirmation = opts.confirm.then(|| {
        confirm::confirm(
            spec,
            &fit.objective,
            &fit.best,
            &opts.out,
            jobs,
            opts.time_limit,
        )
    });
    let points = fit.best.targets.iter().map(Vec::len).sum::<usize>();
    let report = Report {
        name: spec.file.name.clone(),
        spec: spec.path.clone(),
        reached: fit.reached,
        statement,
        termination: fit.termination,
        chosen,
        choices,
        parameters: fit.parameters,
        chi2: fit.best.chi2,
        points,
        chi2_per_dof: (points > n).then(|| fit.best.chi2 / (points - n) as f64),
        best: fit.best,
        sensitivity: fit.sensitivity,
        evaluations: fit.evaluations,
        fitted_cases,
        confirmation,
    };
    for p in report::write_plots(&opts.out, spec, &report.evaluations, &report.best) {
        crate::progress::line(&format!("not drawn: {p}"));
    }
    report::write_json(&opts.out.join("calibration.json"), &report)?;
    Ok(report)
}

/// A target point's name in reports: `restitution` or `restitution [v_n = -1]`.
fn point_name(target: &spec::Target, p: &PointValue) -> String {
    if p.label.is_empty() {
        target.name.clone()
    } else {
        format!("{} [{}]", target.name, p.label)
    }
}

/// Whether a target point is reached: its model value within `accept`·σ of the measurement.
fn within(p: &PointValue, accept: f64) -> bool {
    p.model.is_some() && p.pull.is_some_and(|r| r.abs() <= accept)
}

/// Each parameter's fitted value with its bounds, start, whether it sits at a bound, and its
/// σ when the sensitivity gives one.
fn fitted_parameters(
    spec: &Spec,
    best: &Evaluation,
    sensitivity: Option<&uncertainty::Sensitivity>,
) -> Vec<Fitted> {
    spec.file
        .parameters
        .iter()
        .enumerate()
        .map(|(j, p)| {
            let s = optimise::fraction(p, best.values[j]);
            Fitted {
                name: p.name.clone(),
                value: best.values[j],
                min: p.min,
                max: p.max,
                start: p.start_value(),
                at_bound: if s <= AT_BOUND {
                    "lower".into()
                } else if s >= 1.0 - AT_BOUND {
                    "upper".into()
                } else {
                    String::new()
                },
                sigma: sensitivity.and_then(|x| x.sigma[j]),
                conditional_sigma: sensitivity.and_then(|x| x.conditional_sigma[j]),
            }
        })
        .collect()
}

/// Whether every target point is within `accept`·σ, and the verdict in words.
fn verdict(
    spec: &Spec,
    best: &Evaluation,
    params: &[Fitted],
    termination: &str,
    converged: bool,
) -> (bool, String) {
    let accept = spec.file.fit.accept;
    let mut missed = Vec::new();
    for (t, target) in spec.file.targets.iter().enumerate() {
        for p in &best.targets[t] {
            let name = point_name(target, p);
            match (p.model, p.pull) {
                (Some(m), Some(r)) if r.abs() > accept => missed.push(format!(
                    "target {name} = {:.6e} ± {:.3e} not reached: best {m:.6e} ({r:+.2}σ, more than {accept}σ)",
                    p.measured, p.sigma
                )),
                (None, _) | (_, None) => missed.push(format!(
                    "target {name} = {:.6e} ± {:.3e} not reached: no value at the best point ({})",
                    p.measured,
                    p.sigma,
                    p.problems.join("; ")
                )),
                _ => {}
            }
        }
    }
    let values: Vec<String> = params
        .iter()
        .map(|p| {
            let bound = match p.at_bound.as_str() {
                "lower" => format!(" (at its lower bound {})", p.min),
                "upper" => format!(" (at its upper bound {})", p.max),
                _ => String::new(),
            };
            format!("{} = {:.6e}{bound}", p.name, p.value)
        })
        .collect();
    let stop = if converged {
        String::new()
    } else {
        format!("; the search did not converge ({termination})")
    };
    if missed.is_empty() {
        (
            true,
            format!(
                "calibration reached: every target point within {accept}σ, χ² = {:.4e}; best {}{stop}",
                best.chi2,
                values.join(", ")
            ),
        )
    } else {
        (
            false,
            format!(
                "calibration NOT reached: {}; best point found: {} (χ² = {:.4e}){stop}",
                missed.join("; "),
                values.join(", "),
                best.chi2
            ),
        )
    }
}
