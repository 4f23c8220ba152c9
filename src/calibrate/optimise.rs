//! The search: Nelder–Mead's downhill simplex (Nelder & Mead 1965, *Computer Journal* 7:308) as
//! argmin implements it, derivative-free because every cost is a simulation.
//!
//! Bounds by transformation, as MINUIT does (James & Roos, *MINUIT User's Guide*, "parameter
//! limits"): the simplex moves in an unbounded internal variable u and each parameter is
//!
//! x = a + (b − a)(1 + sin u)/2        (linear scale; in ln x between ln a and ln b for `log`),
//!
//! so every candidate lies within its bounds, and a bound itself is reached at a finite u (a
//! target out of reach ends with the parameter exactly at its bound, not creeping towards it).
//!
//! Parallel work: the n + 1 vertices of the first simplex are evaluated as one batch, and each
//! evaluation runs all of its target points and seeds in parallel (`Objective::evaluate`).
//! Nelder–Mead asks for one point at a time after that. Every evaluation is cached by its exact
//! parameter values, so argmin's bookkeeping never runs a simulation twice.
//!
//! Stopping: argmin's tolerance on the standard deviation of χ² over the simplex's vertices
//! (`fit.tolerance`), or the budget of evaluations (`fit.budget`, `--budget`), whichever first.

use std::collections::HashMap;
use std::sync::Mutex;

use argmin::core::{CostFunction, Executor, State};
use argmin::solver::neldermead::NelderMead;

use super::objective::{Evaluation, Objective};
use super::spec::{Parameter, Scale, Spec};
use crate::error::{Error, Result};

/// Where a value lies between its bounds, in its scale: 0 at the lower, 1 at the upper.
pub fn fraction(p: &Parameter, x: f64) -> f64 {
    match p.scale {
        Scale::Linear => (x - p.min) / (p.max - p.min),
        Scale::Log => (x / p.min).ln() / (p.max / p.min).ln(),
    }
}

/// The value at a fraction of the range, in the parameter's scale.
pub fn at_fraction(p: &Parameter, s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    match p.scale {
        Scale::Linear => p.min + (p.max - p.min) * s,
        Scale::Log => p.min * ((p.max / p.min).ln() * s).exp(),
    }
}

/// The physical value of internal variable u (the MINUIT sine transformation).
pub fn physical(p: &Parameter, u: f64) -> f64 {
    at_fraction(p, 0.5 * (1.0 + u.sin()))
}

/// The internal variable of a physical value (its principal branch).
pub fn internal(p: &Parameter, x: f64) -> f64 {
    (2.0 * fraction(p, x).clamp(0.0, 1.0) - 1.0).asin()
}

/// How the search ended, and everything it evaluated.
pub struct Search {
    /// Every evaluation, in order.
    pub evaluations: Vec<Evaluation>,
    /// Index (into `evaluations`) of the lowest χ².
    pub best: usize,
    /// Why it stopped, in words.
    pub termination: String,
    /// Whether it stopped on the tolerance (rather than the budget).
    pub converged: bool,
}

/// The search's record, shared with the cost function argmin calls.
struct Record {
    evaluations: Vec<Evaluation>,
    cache: HashMap<Vec<u64>, f64>,
}

/// The budget is spent: the cost function refuses to run more simulations.
#[derive(Debug)]
struct BudgetSpent(usize);

impl std::fmt::Display for BudgetSpent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "the budget of {} evaluations is spent", self.0)
    }
}

impl std::error::Error for BudgetSpent {}

struct Cost<'r, 'o, 'a> {
    objective: &'o Objective<'a>,
    parameters: &'a [Parameter],
    budget: usize,
    record: &'r Mutex<Record>,
}

fn key(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

fn best_chi2(r: &Record) -> f64 {
    r.evaluations
        .iter()
        .map(|e| e.chi2)
        .fold(f64::INFINITY, f64::min)
}

impl Cost<'_, '_, '_> {
    fn values(&self, u: &[f64]) -> Vec<f64> {
        self.parameters
            .iter()
            .zip(u)
            .map(|(p, &u)| physical(p, u))
            .collect()
    }

    /// Evaluates a batch, records and caches it.
    fn batch(&self, candidates: &[Vec<f64>], purpose: &str) {
        let done = self.objective.evaluate(candidates, purpose);
        let mut r = self.record.lock().unwrap_or_else(|p| p.into_inner());
        for e in done {
            let best = best_chi2(&r);
            self.objective.say(&e, best);
            // Only the best point's runs (and a failed one's, to see why) stay on disk.
            if e.chi2.is_finite() {
                if e.chi2 < best {
                    if let Some(old) = r
                        .evaluations
                        .iter()
                        .find(|o| best.is_finite() && o.chi2 == best)
                    {
                        self.objective.discard(old.index);
                    }
                } else {
                    self.objective.discard(e.index);
                }
            }
            r.cache.insert(key(&e.values), e.chi2);
            r.evaluations.push(e);
        }
    }
}

impl CostFunction for Cost<'_, '_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, u: &Self::Param) -> std::result::Result<f64, argmin::core::Error> {
        let x = self.values(u);
        {
            let r = self.record.lock().unwrap_or_else(|p| p.into_inner());
            if let Some(&c) = r.cache.get(&key(&x)) {
                return Ok(c);
            }
        }
        if self.objective.count() >= self.budget {
            return Err(argmin::core::Error::new(BudgetSpent(self.budget)));
        }
        self.batch(std::slice::from_ref(&x), "search");
        let r = self.record.lock().unwrap_or_else(|p| p.into_inner());
        Ok(r.cache[&key(&x)])
    }
}

/// The first simplex in internal variables: the start, and one vertex per parameter moved by
/// `step` of its range (towards the middle when the start is near the upper bound).
fn first_simplex(parameters: &[Parameter], step: f64) -> Vec<Vec<f64>> {
    let start: Vec<f64> = parameters.iter().map(|p| p.start_value()).collect();
    let u0: Vec<f64> = parameters
        .iter()
        .zip(&start)
        .map(|(p, &x)| internal(p, x))
        .collect();
    let mut simplex = vec![u0.clone()];
    for (k, p) in parameters.iter().enumerate() {
        let s0 = fraction(p, start[k]);
        let s1 = if s0 + step <= 1.0 {
            s0 + step
        } else {
            s0 - step
        };
        let mut u = u0.clone();
        u[k] = (2.0 * s1 - 1.0).asin();
        simplex.push(u);
    }
    simplex
}

/// Runs the search over `spec`'s parameters with at most `budget` evaluations.
pub fn search(spec: &Spec, objective: &Objective, budget: usize) -> Result<Search> {
    let parameters = &spec.file.parameters;
    let record = Mutex::new(Record {
        evaluations: Vec::new(),
        cache: HashMap::new(),
    });
    let cost = Cost {
        objective,
        parameters,
        budget,
        record: &record,
    };
    let simplex = first_simplex(parameters, spec.file.fit.initial_step);
    let vertices: Vec<Vec<f64>> = simplex.iter().map(|u| cost.values(u)).collect();
    cost.batch(&vertices, "simplex");
    if record
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .evaluations
        .iter()
        .all(|e| !e.chi2.is_finite())
    {
        let r = record.into_inner().unwrap_or_else(|p| p.into_inner());
        let why: Vec<String> = r
            .evaluations
            .iter()
            .flat_map(|e| e.targets.iter().flatten().flat_map(|p| p.problems.clone()))
            .take(3)
            .collect();
        return Err(Error::Run(format!(
            "no vertex of the first simplex gives every target a value, so there is nothing to \
             search from: {}",
            why.join("; ")
        )));
    }
    let solver = NelderMead::new(simplex)
        .with_sd_tolerance(spec.file.fit.tolerance)
        .map_err(|e| Error::Run(format!("Nelder–Mead: {e}")))?;
    let outcome = Executor::new(cost, solver)
        .configure(|s| s.max_iters(budget as u64))
        .run();
    let (termination, converged) = match outcome {
        Ok(res) => {
            let reason = res
                .state()
                .get_termination_reason()
                .map_or("stopped".to_string(), |r| r.text().to_string());
            let converged = reason == argmin::core::TerminationReason::SolverConverged.text();
            let how = if converged {
                format!(
                    "converged: χ² of the simplex's vertices scatter less than {}",
                    spec.file.fit.tolerance
                )
            } else {
                reason
            };
            (how, converged)
        }
        Err(e) => match e.downcast_ref::<BudgetSpent>() {
            Some(b) => (b.to_string(), false),
            None => return Err(Error::Run(format!("the search failed: {e}"))),
        },
    };
    let r = record.into_inner().unwrap_or_else(|p| p.into_inner());
    let best = (0..r.evaluations.len())
        .min_by(|&a, &b| r.evaluations[a].chi2.total_cmp(&r.evaluations[b].chi2))
        .unwrap_or(0);
    Ok(Search {
        evaluations: r.evaluations,
        best,
        termination,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn param(min: f64, max: f64, scale: Scale) -> Parameter {
        Parameter {
            name: "p".into(),
            min,
            max,
            scale,
            start: None,
            keys: BTreeMap::new(),
        }
    }

    #[test]
    fn the_transformation_stays_within_bounds_and_reaches_them() {
        for p in [param(0.05, 1.0, Scale::Linear), param(5e3, 1e5, Scale::Log)] {
            for k in -100..=100 {
                let x = physical(&p, k as f64 * 0.37);
                assert!(
                    x >= p.min * (1.0 - 1e-12) && x <= p.max * (1.0 + 1e-12),
                    "{x}"
                );
            }
            let lo = physical(&p, -std::f64::consts::FRAC_PI_2);
            let hi = physical(&p, std::f64::consts::FRAC_PI_2);
            assert!((lo - p.min).abs() <= 1e-12 * p.max, "{lo}");
            assert!((hi - p.max).abs() <= 1e-12 * p.max, "{hi}");
            let x = at_fraction(&p, 0.3);
            assert!((physical(&p, internal(&p, x)) - x).abs() <= 1e-12 * x);
        }
        let p = param(5e3, 1e5, Scale::Log);
        assert!((p.start_value() - (5e3f64 * 1e5).sqrt()).abs() < 1e-6);
        assert!((fraction(&p, p.start_value()) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_first_simplex_steps_inside_the_range() {
        let mut near_top = param(0.0, 1.0, Scale::Linear);
        near_top.start = Some(0.95);
        let ps = [param(0.0, 1.0, Scale::Linear), near_top];
        let s = first_simplex(&ps, 0.2);
        assert_eq!(s.len(), 3);
        assert!((physical(&ps[0], s[1][0]) - 0.7).abs() < 1e-12);
        assert!((physical(&ps[1], s[2][1]) - 0.75).abs() < 1e-12);
    }
}
