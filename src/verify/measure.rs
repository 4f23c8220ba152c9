//! The metrics of one run, whatever the engine: the JSON written as `metrics.json` and read by
//! the comparisons. One function, so `demx run` and `demx verify` report the same numbers.

use serde_json::json;

use crate::case::Case;
use crate::metrics::impact;
use crate::trajectory::Trajectory;

/// The metrics of `traj` (a run of `case` in `engine`), with the engine's statistics.
pub fn metrics(
    case: &Case,
    traj: &Trajectory,
    engine: &str,
    stats: serde_json::Value,
) -> serde_json::Value {
    let mut m = json!({
        "engine": engine,
        "case": case.name(),
        "dt": case.dt,
        "collision_time": case.timestep.collision_time,
        "timestep_controlled_by": case.timestep.controlling,
        "attraction": case.attraction,
        "run": stats,
    });
    match impact::measure_case(case, traj) {
        Ok(Some(i)) => m["impact"] = json!(i),
        Ok(None) => {}
        Err(e) => m["impact_error"] = json!(e),
    }
    m
}

/// The number at a dotted path (`impact.restitution_normal`) of a metrics document; `Err` says
/// what is there instead.
pub fn lookup(metrics: &serde_json::Value, path: &str) -> Result<f64, String> {
    let mut at = metrics;
    for part in path.split('.') {
        at = match at.get(part) {
            Some(v) => v,
            None => {
                let errors: Vec<String> = metrics
                    .as_object()
                    .into_iter()
                    .flatten()
                    .filter(|(k, _)| k.ends_with("_error"))
                    .map(|(k, v)| format!("{k}: {v}"))
                    .collect();
                return Err(if errors.is_empty() {
                    format!("metrics.json has no {path}")
                } else {
                    format!("metrics.json has no {path} ({})", errors.join("; "))
                });
            }
        };
    }
    at.as_f64()
        .filter(|v| v.is_finite())
        .ok_or_else(|| format!("{path} is {at}, not a finite number"))
}
