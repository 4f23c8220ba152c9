//! How well the targets pin each parameter: the Jacobian of the pulls r_i = (m_i − y_i)/σ_i with
//! respect to the parameters at the optimum, by finite differences (central where both sides lie
//! within the bounds, one-sided at a bound), and from it the linearised covariance
//!
//! C = (JᵀJ)⁻¹,
//!
//! the standard error of each parameter √C_jj (marginal: the others free to compensate) and
//! 1/√(JᵀJ)_jj (conditional: the others held at the optimum). This is the Gauss–Newton
//! approximation of the χ² surface with σ taken as known, not rescaled by χ²/dof (Press et al.,
//! *Numerical Recipes*, 3rd ed., §15.4–15.5). A singular JᵀJ means some parameter (or
//! combination) is not identified by the targets: its σ is reported as absent, never invented;
//! so is the σ of a parameter whose pulls are too noisy over the step to be linearised
//! ([`is_rough`]: a chaotic bulk metric, where the seeds' scatter, not a derivative, sets the
//! resolution).

use nalgebra::DMatrix;
use serde::Serialize;

use super::objective::{Evaluation, Objective};
use super::optimise::{at_fraction, fraction};
use super::spec::Spec;

/// The sensitivity of the fit at its optimum.
#[derive(Clone, Debug, Serialize)]
pub struct Sensitivity {
    /// ∂r_i/∂x_j: rows are target points (targets in order), columns parameters.
    pub jacobian: Vec<Vec<f64>>,
    /// The two values each column was differenced between.
    pub steps: Vec<[f64; 2]>,
    /// √C_jj, when JᵀJ can be inverted.
    pub sigma: Vec<Option<f64>>,
    /// 1/√(JᵀJ)_jj: the change of one parameter alone that raises χ² by 1.
    pub conditional_sigma: Vec<Option<f64>>,
    /// C_jk/√(C_jj C_kk), when JᵀJ can be inverted.
    pub correlation: Option<Vec<Vec<f64>>>,
    /// Why some entry is missing.
    pub notes: Vec<String>,
}

/// Differences the pulls around `best` and returns the sensitivity with the evaluations it ran.
pub fn sensitivity(
    spec: &Spec,
    objective: &Objective,
    best: &Evaluation,
) -> (Sensitivity, Vec<Evaluation>) {
    let params = &spec.file.parameters;
    let (candidates, steps) = difference_points(spec, best);
    let done = objective.evaluate(&candidates, "jacobian");
    for e in &done {
        objective.say(e, best.chi2);
        if e.chi2.is_finite() {
            objective.discard(e.index);
        }
    }
    let mut notes = Vec::new();
    let (jac, rough) = jacobian(spec, best, &done, &steps, &mut notes);
    let m = jac.len();
    let n = params.len();
    let finite = jac.iter().flatten().all(|v| v.is_finite()) && m > 0 && !rough.contains(&true);
    let jm = DMatrix::from_fn(m, n, |i, j| jac[i][j]);
    let jtj = jm.transpose() * &jm;
    let conditional_sigma = (0..n)
        .map(|j| {
            // One parameter alone needs only its own column to be smooth.
            let own = (0..m).all(|i| jac[i][j].is_finite()) && !rough[j];
            let d = jtj[(j, j)];
            (own && d > 0.0).then(|| 1.0 / d.sqrt())
        })
        .collect();
    let cov = if finite {
        covariance(&jtj, &mut notes)
    } else {
        None
    };
    let sigma = (0..n)
        .map(|j| {
            cov.as_ref()
                .map(|c| c[(j, j)])
                .filter(|v| *v > 0.0)
                .map(f64::sqrt)
        })
        .collect();
    let correlation = cov.as_ref().map(|c| {
        (0..n)
            .map(|j| {
                (0..n)
                    .map(|k| c[(j, k)] / (c[(j, j)] * c[(k, k)]).sqrt())
                    .collect()
            })
            .collect()
    });
    (
        Sensitivity {
            jacobian: jac,
            steps,
            sigma,
            conditional_sigma,
            correlation,
            notes,
        },
        done,
    )
}

/// The candidates of the finite difference, two per parameter (the others at `best`), and the
/// two values each parameter is differenced between: `fit.jacobian_step` of its range either
/// side, one-sided where that would leave the range.
fn difference_points(spec: &Spec, best: &Evaluation) -> (Vec<Vec<f64>>, Vec<[f64; 2]>) {
    let h = spec.file.fit.jacobian_step;
    let mut candidates = Vec::new();
    let mut steps = Vec::new();
    for (j, p) in spec.file.parameters.iter().enumerate() {
        let s = fraction(p, best.values[j]);
        let (lo, hi) = if s - h < 0.0 {
            (s, s + h)
        } else if s + h > 1.0 {
            (s - h, s)
        } else {
            (s - h, s + h)
        };
        let pair = [at_fraction(p, lo), at_fraction(p, hi)];
        for x in pair {
            let mut v = best.values.clone();
            v[j] = x;
            candidates.push(v);
        }
        steps.push(pair);
    }
    (candidates, steps)
}

/// The Jacobian of the pulls (rows target points, columns parameters; NaN where a run failed)
/// from the evaluations `done` at `steps`, and which columns are rough; a note for each column
/// without a usable derivative.
fn jacobian(
    spec: &Spec,
    best: &Evaluation,
    done: &[Evaluation],
    steps: &[[f64; 2]],
    notes: &mut Vec<String>,
) -> (Vec<Vec<f64>>, Vec<bool>) {
    let params = &spec.file.parameters;
    let h = spec.file.fit.jacobian_step;
    let base = best.pulls();
    let m = base.as_ref().map_or(0, Vec::len);
    let n = params.len();
    let mut jac = vec![vec![f64::NAN; n]; m];
    let mut rough = vec![false; n];
    for j in 0..n {
        let (a, b) = (&done[2 * j], &done[2 * j + 1]);
        match (a.pulls(), b.pulls()) {
            (Some(ra), Some(rb)) => {
                let dx = steps[j][1] - steps[j][0];
                for i in 0..m {
                    jac[i][j] = (rb[i] - ra[i]) / dx;
                }
                if let Some(r0) = &base {
                    rough[j] = is_rough(r0, &ra, &rb, best.values[j], steps[j]);
                }
                if rough[j] {
                    notes.push(format!(
                        "{}: the pulls are not linear over ±{} of its range (the one-sided \
                         derivatives differ by more than half): the metric is noisy at this \
                         scale (a chaotic flow: more seeds, or a wider fit.jacobian_step), so no \
                         σ is given for it",
                        params[j].name, h
                    ));
                }
            }
            _ => notes.push(format!(
                "{}: a run of the finite difference failed, no derivative",
                params[j].name
            )),
        }
    }
    (jac, rough)
}

/// The covariance (JᵀJ)⁻¹, or None (with a note) when JᵀJ is numerically singular.
fn covariance(jtj: &DMatrix<f64>, notes: &mut Vec<String>) -> Option<DMatrix<f64>> {
    // A relative pivot threshold: a JᵀJ whose smallest eigenvalue is 1e-12 of its largest
    // is numerically singular, whatever try_inverse says.
    let eig = jtj.clone().symmetric_eigen().eigenvalues;
    let (lo, hi) = eig.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| {
        (a.min(v), b.max(v.abs()))
    });
    if lo > 1e-12 * hi {
        jtj.clone().try_inverse()
    } else {
        notes.push(format!(
            "JᵀJ is singular (eigenvalues from {lo:.3e} to {hi:.3e}): the targets do not \
             identify every parameter independently"
        ));
        None
    }
}

/// Whether a column's pulls bend over the difference step: the backward and forward one-sided
/// derivatives (‖·‖ over the target points) differ by more than half their mean size. A smooth
/// metric differenced over 1 % of its range agrees to a few per cent; a chaotic one, whose value
/// jumps by about its scatter for any change of the parameter, does not, and a central difference
/// there would report a resolution the metric does not have.
pub fn is_rough(r0: &[f64], ra: &[f64], rb: &[f64], x0: f64, step: [f64; 2]) -> bool {
    let (xa, xb) = (step[0], step[1]);
    if !(xa < x0 && x0 < xb) {
        // One-sided at a bound: nothing to compare.
        return false;
    }
    let norm = |v: &mut dyn Iterator<Item = f64>| v.map(|x| x * x).sum::<f64>().sqrt();
    let back = |i: usize| (r0[i] - ra[i]) / (x0 - xa);
    let fwd = |i: usize| (rb[i] - r0[i]) / (xb - x0);
    let k = r0.len();
    let diff = norm(&mut (0..k).map(|i| fwd(i) - back(i)));
    let mean = norm(&mut (0..k).map(|i| 0.5 * (fwd(i) + back(i))));
    diff > 0.5 * mean
}

#[cfg(test)]
mod tests {
    use super::is_rough;

    #[test]
    fn a_smooth_column_is_not_rough_and_a_noisy_one_is() {
        // r = 3x − 1 + 0.2x² around x0 = 0.5, step 0.01.
        let r = |x: f64| 3.0 * x - 1.0 + 0.2 * x * x;
        let step = [0.49, 0.51];
        assert!(!is_rough(&[r(0.5)], &[r(0.49)], &[r(0.51)], 0.5, step));
        // A value that jumps by its scatter either side.
        assert!(is_rough(&[0.06], &[-0.6], &[2.0], 0.5, step));
        // At a bound (one-sided) there is nothing to compare.
        assert!(!is_rough(&[0.0], &[0.0], &[5.0], 0.49, step));
    }
}
