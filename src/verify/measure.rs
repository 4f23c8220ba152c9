//! The metrics of one run, whatever the engine: the JSON written as `metrics.json` and read by
//! the comparisons. One function, so `demx run` and `demx verify` report the same numbers.
//!
//! What is measured follows from the case: an `[analysis]` impact gives the impact metrics; a
//! generated `bin` or `funnel` wall makes the run a discharge (`hopper.*`: the orifice is the
//! bin's floor or the funnel's outlet, the opening time the removal of the gate, the bulk density
//! measured before opening in a cylinder inside the bin, 2 d from its wall and floor and 2 d below
//! the bed's top, the 90th percentile of the heights: the wall's layering fades within about 2 d); a generated `mill` wall makes it a mill (`mill.*`, over the last two revolutions,
//! the drive carrying the mill wall's load).

use std::path::Path;

use serde_json::json;

use crate::case::Case;
use crate::geometry::shapes::Shape;
use crate::geometry::walls::WallMotion;
use crate::metrics::hopper::{self, DischargeSpec, Region, STEADY_WINDOW};
use crate::metrics::mill::{self, MillSpec, ProfileOptions};
use crate::metrics::{impact, plots};
use crate::trajectory::Trajectory;

/// Revolutions a mill's profile and power are averaged over (the last ones of the run).
pub const MILL_REVOLUTIONS: f64 = 2.0;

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
        Ok(Some(i)) => m["impact"] = with_reasons(json!(i), &i.undefined()),
        Ok(None) => {}
        Err(e) => m["impact_error"] = json!(e),
    }
    if let Some(spec) = discharge_spec(case, traj) {
        match spec.and_then(|s| hopper::measure(traj, &s)) {
            Ok(d) => m["hopper"] = json!(d.metrics),
            Err(e) => m["hopper_error"] = json!(e),
        }
    }
    if let Some(spec) = mill_spec(case) {
        match mill::measure(traj, &spec, &mill_options()) {
            Ok(x) => {
                m["mill"] = with_reasons(json!(x.metrics), &x.metrics.undefined());
                // The map itself, so engines can be compared cell by cell (`mill.occupancy`).
                m["mill"]["occupancy"] = json!(x.occupancy.solid_fraction);
                m["mill"]["occupancy_cells"] = json!(x.occupancy.cells);
            }
            Err(e) => m["mill_error"] = json!(e),
        }
    }
    m
}

/// `group` with the reasons its `null` metrics have no number, as `undefined: {name: why}`
/// (what [`lookup`] reports for them).
fn with_reasons<S: AsRef<str>>(
    mut group: serde_json::Value,
    reasons: &[(&str, S)],
) -> serde_json::Value {
    if !reasons.is_empty() {
        group[UNDEFINED] = reasons
            .iter()
            .map(|(k, why)| ((*k).to_string(), json!(why.as_ref())))
            .collect::<serde_json::Map<_, _>>()
            .into();
    }
    group
}

/// The key, in a group of metrics.json, of the reasons its `null` metrics are undefined.
pub const UNDEFINED: &str = "undefined";

fn mill_options() -> ProfileOptions {
    ProfileOptions {
        revolutions: MILL_REVOLUTIONS,
        ..ProfileOptions::default()
    }
}

/// Writes the pictures and tables of a bulk run into `dir`: `discharge.csv` and `discharge.png`
/// for a hopper, `occupancy.csv` and `occupancy.png` for a mill. Returns what could not be drawn.
pub fn write_artefacts(case: &Case, traj: &Trajectory, dir: &Path) -> Vec<String> {
    let mut problems = Vec::new();
    if let Some(Ok(spec)) = discharge_spec(case, traj) {
        if let Ok(d) = hopper::measure(traj, &spec) {
            if let Err(e) = hopper::write_discharge_csv(&dir.join("discharge.csv"), &d.curve) {
                problems.push(format!("discharge.csv: {e}"));
            }
            let title = format!("{}: discharged mass ({})", case.name(), traj.engine);
            if let Err(e) =
                hopper::plot_discharge(&dir.join("discharge.png"), &title, &d.curve, &d.steady)
            {
                problems.push(format!("discharge.png: {e}"));
            }
        }
    }
    if let Some(spec) = mill_spec(case) {
        if let Ok(x) = mill::measure(traj, &spec, &mill_options()) {
            if let Err(e) = mill::write_occupancy_csv(&dir.join("occupancy.csv"), &x.occupancy) {
                problems.push(format!("occupancy.csv: {e}"));
            }
            let panel = plots::MapPanel {
                label: &traj.engine,
                occupancy: &x.occupancy,
                profile: Some(&x.profile),
            };
            let title = format!("{}: time-averaged solid fraction", case.name());
            if let Err(e) = plots::occupancy_maps(&dir.join("occupancy.png"), &title, &[panel]) {
                problems.push(format!("occupancy.png: {e}"));
            }
        }
    }
    problems
}

fn up(case: &Case) -> [f64; 3] {
    let g = case.gravity;
    [-g[0], -g[1], -g[2]]
}

fn densities(case: &Case) -> Vec<f64> {
    case.materials.iter().map(|m| m.density).collect()
}

/// The discharge of a case with a generated bin or funnel: `None` when it has neither.
pub fn discharge_spec(case: &Case, traj: &Trajectory) -> Option<Result<DischargeSpec, String>> {
    let shape = case.walls.iter().find_map(|w| match w.shape() {
        Some(shape @ (Shape::Bin(_) | Shape::Funnel(_))) => Some(shape.clone()),
        _ => None,
    })?;
    let up = up(case);
    let norm = (up[0] * up[0] + up[1] * up[1] + up[2] * up[2]).sqrt();
    if norm == 0.0 {
        return Some(Err("a discharge needs gravity".into()));
    }
    let u = [up[0] / norm, up[1] / norm, up[2] / norm];
    let dot = |p: [f64; 3]| p[0] * u[0] + p[1] * u[1] + p[2] * u[2];
    let (outlet, bin) = match &shape {
        Shape::Bin(b) => ([b.floor.x, b.floor.y, b.floor.z], Some(b)),
        Shape::Funnel(f) => ([f.outlet.x, f.outlet.y, f.outlet.z], None),
        _ => unreachable!("filtered above"),
    };
    // The orifice opens when its gate goes (at the start when no wall is removed).
    let open_time = case
        .walls
        .iter()
        .filter_map(|w| w.removed_at)
        .fold(0.0, f64::max);
    // The bulk density: a cylinder about the bin's axis, 2 d inside its wall, from 2 d above the
    // floor to 2 d below the bed's top.
    let bulk_region = bin.and_then(|b| {
        let d = case
            .spheres
            .iter()
            .map(|s| 2.0 * s.radius)
            .fold(0.0, f64::max);
        let frame = traj.frames.iter().rfind(|f| f.time <= open_time + 1e-12)?;
        let floor = dot(outlet);
        // The 90th percentile of the heights in the bin: a few particles resting on the top
        // layer do not count as bed.
        let mut heights: Vec<f64> = frame
            .position
            .iter()
            .map(|p| dot(*p))
            .filter(|&h| h > floor)
            .collect();
        heights.sort_by(f64::total_cmp);
        let top = *heights.get(heights.len() * 9 / 10)?;
        let radius = 0.5 * b.width - 2.0 * d;
        let length = top - floor - 4.0 * d;
        (radius > d && length > d).then(|| Region::Cylinder {
            base: [
                outlet[0] + 2.0 * d * u[0],
                outlet[1] + 2.0 * d * u[1],
                outlet[2] + 2.0 * d * u[2],
            ],
            axis: u,
            radius,
            length,
        })
    });
    Some(Ok(DischargeSpec {
        orifice_height: dot(outlet),
        up: u,
        densities: densities(case),
        open_time,
        window: STEADY_WINDOW,
        bulk_region,
    }))
}

/// The drum of a case with a generated mill: `None` when it has none.
pub fn mill_spec(case: &Case) -> Option<MillSpec> {
    case.walls.iter().find_map(|w| match w.shape() {
        Some(Shape::Mill(m)) => {
            let (origin, omega) = match &w.motion {
                WallMotion::Rotate {
                    origin,
                    axis,
                    omega,
                } => (*origin, omega * axis.dot(&m.axis).signum()),
                _ => (m.centre, 0.0),
            };
            Some(MillSpec {
                centre: [m.centre.x, m.centre.y, m.centre.z],
                axis: [m.axis.x, m.axis.y, m.axis.z],
                up: up(case),
                diameter: m.diameter,
                length: m.length,
                omega,
                drive_walls: vec![w.name.clone()],
                torque_origin: [origin.x, origin.y, origin.z],
                densities: densities(case),
            })
        }
        _ => None,
    })
}

/// Why a metric has no number.
#[derive(Clone, Debug, PartialEq)]
pub enum Missing {
    /// The engine ran but does not report it, or the metric is undefined for this run (`null`
    /// in metrics.json: YADE and LIGGGHTS have no contact dissipation rate; a centrifuged
    /// charge has no toe nor centre-of-mass angle; a normal impact has no e_t). The reason is
    /// the group's `undefined` entry where it has one.
    NotReported(String),
    /// It is not there at all, or not a number: a failure of the run or of the metric.
    Error(String),
}

fn at_path<'a>(
    metrics: &'a serde_json::Value,
    path: &str,
) -> Result<&'a serde_json::Value, Missing> {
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
                return Err(Missing::Error(if errors.is_empty() {
                    format!("metrics.json has no {path}")
                } else {
                    format!("metrics.json has no {path} ({})", errors.join("; "))
                }));
            }
        };
    }
    Ok(at)
}

/// The number at a dotted path (`impact.restitution_normal`) of a metrics document.
pub fn lookup(metrics: &serde_json::Value, path: &str) -> Result<f64, Missing> {
    let at = at_path(metrics, path)?;
    if at.is_null() {
        let (group, name) = path.rsplit_once('.').unwrap_or(("", path));
        let group = if group.is_empty() {
            Ok(metrics)
        } else {
            at_path(metrics, group)
        };
        if let Some(why) = group
            .ok()
            .and_then(|g| g.get(UNDEFINED)?.get(name)?.as_str())
        {
            return Err(Missing::NotReported(format!("{path} is undefined: {why}")));
        }
        let engine = metrics["engine"].as_str().unwrap_or("the engine");
        return Err(Missing::NotReported(format!(
            "{engine} does not report {path}"
        )));
    }
    at.as_f64()
        .filter(|v| v.is_finite())
        .ok_or_else(|| Missing::Error(format!("{path} is {at}, not a finite number")))
}

/// The numbers at a dotted path holding an array (an occupancy map), or `None` when it is not
/// an array of numbers.
pub fn lookup_map(metrics: &serde_json::Value, path: &str) -> Option<Vec<f64>> {
    at_path(metrics, path)
        .ok()?
        .as_array()?
        .iter()
        .map(serde_json::Value::as_f64)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `null` metric with a reason in its group's `undefined` is not comparable for that
    /// reason; one without is not reported by the engine; a missing one is an error.
    #[test]
    fn null_metrics_carry_their_reason() {
        let m = json!({
            "engine": "native",
            "impact": with_reasons(
                json!({"restitution_normal": 0.9, "restitution_tangential": null}),
                &[("restitution_tangential", "v_t = 0")],
            ),
            "mill": {"dissipation_w": null},
        });
        assert_eq!(lookup(&m, "impact.restitution_normal"), Ok(0.9));
        assert_eq!(
            lookup(&m, "impact.restitution_tangential"),
            Err(Missing::NotReported(
                "impact.restitution_tangential is undefined: v_t = 0".into()
            ))
        );
        assert_eq!(
            lookup(&m, "mill.dissipation_w"),
            Err(Missing::NotReported(
                "native does not report mill.dissipation_w".into()
            ))
        );
        assert!(matches!(
            lookup(&m, "impact.spin_after"),
            Err(Missing::Error(_))
        ));
        // No reasons, no `undefined` key.
        assert!(with_reasons(json!({"a": 1.0}), &[] as &[(&str, &str)])
            .get(UNDEFINED)
            .is_none());
    }
}
