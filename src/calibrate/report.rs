//! What a calibration leaves in its output folder:
//!
//! - `calibration.json`: the verdict and its statement, the fitted values (with bounds, whether
//!   at a bound, σ), χ² and each target point against its model value, the sensitivity at the
//!   optimum, every evaluation, the fitted cases and their translations, the confirmation;
//! - `convergence.png`: χ² of every evaluation and the best so far, against the evaluation;
//! - `target_NAME.png`: each target's measurements (± σ) and the fitted model against the sweep;
//! - `fitted/CASE.toml`: each case with the fitted values written in (file paths made absolute,
//!   so it runs from anywhere), `fitted/liggghts/CASE/` and `fitted/yade/CASE/`: the same case
//!   translated by the deck writers `demx gen` uses (or their refusal, with the reason).

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::choice::Selection;
use super::confirm::ConfirmPoint;
use super::objective::{Evaluation, Objective};
use super::spec::Spec;
use super::uncertainty::Sensitivity;
use crate::engine::{lammps, liggghts, yade};
use crate::error::{Error, Result};
use crate::io::atomic::write_atomic;
use crate::plot::{line_chart, Series};
use crate::verify::suite::load_case_doc;

/// A fitted parameter.
#[derive(Clone, Debug, Serialize)]
pub struct Fitted {
    /// Its name.
    pub name: String,
    /// The value at the lowest χ².
    pub value: f64,
    /// Bounds.
    pub min: f64,
    /// Bounds.
    pub max: f64,
    /// Where the search started.
    pub start: f64,
    /// `lower`, `upper`, or empty.
    pub at_bound: String,
    /// √C_jj (see `uncertainty`).
    pub sigma: Option<f64>,
    /// 1/√(JᵀJ)_jj.
    pub conditional_sigma: Option<f64>,
}

/// One fitted case and its translations.
#[derive(Clone, Debug, Serialize)]
pub struct FittedCase {
    /// The case's name in the spec.
    pub case: String,
    /// The case file with the fitted values.
    pub file: PathBuf,
    /// The LIGGGHTS deck's folder, or why the writer refused.
    pub liggghts: std::result::Result<PathBuf, String>,
    /// The YADE script's folder, or why the writer refused.
    pub yade: std::result::Result<PathBuf, String>,
    /// The LAMMPS deck's folder, or why the writer refused.
    pub lammps: std::result::Result<PathBuf, String>,
}

/// What the fit under one combination of the choices' values found (`choices` in
/// calibration.json, one per combination).
#[derive(Clone, Debug, Serialize)]
pub struct ChoiceFit {
    /// Choice name → value.
    pub choice: Selection,
    /// Whether this combination has the lowest χ² (the report's fitted values are its own).
    pub chosen: bool,
    /// Whether every target point is within `accept`·σ under it.
    pub reached: bool,
    /// χ² at its best point.
    pub chi2: f64,
    /// Its fitted values.
    pub parameters: Vec<Fitted>,
    /// The target points within `accept`·σ (`name` or `name [label]`).
    pub reached_points: Vec<String>,
    /// The others.
    pub missed_points: Vec<String>,
    /// Its evaluations, search and Jacobian.
    pub evaluations: usize,
    /// Why its search stopped.
    pub termination: String,
}

/// `calibration.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The spec's name.
    pub name: String,
    /// The spec file.
    pub spec: PathBuf,
    /// Whether every target point is within `accept`·σ.
    pub reached: bool,
    /// The verdict in words.
    pub statement: String,
    /// Why the search stopped.
    pub termination: String,
    /// The chosen value of each choice (empty without choices).
    pub chosen: Selection,
    /// One fit per combination of the choices' values (empty without choices).
    pub choices: Vec<ChoiceFit>,
    /// The fitted values.
    pub parameters: Vec<Fitted>,
    /// χ² at the fitted values.
    pub chi2: f64,
    /// Target points.
    pub points: usize,
    /// χ²/(points − parameters), when there are more points than parameters.
    pub chi2_per_dof: Option<f64>,
    /// The evaluation at the fitted values (each target point, its model value and pull).
    pub best: Evaluation,
    /// The sensitivity at the fitted values (absent when the best point has no finite χ²).
    pub sensitivity: Option<Sensitivity>,
    /// Every evaluation, search and Jacobian.
    pub evaluations: Vec<Evaluation>,
    /// The fitted cases and their translations.
    pub fitted_cases: Vec<FittedCase>,
    /// `--confirm`: each target in LIGGGHTS and YADE.
    pub confirmation: Option<Vec<ConfirmPoint>>,
}

/// Makes the file paths of a case document (packings, meshes) absolute, from the folder of the
/// case they were written for.
fn anchor_paths(doc: &mut toml::Value, dir: &Path) {
    let anchor = |v: &mut toml::Value| {
        if let Some(s) = v.as_str() {
            let p = Path::new(s);
            if p.is_relative() {
                let abs = std::path::absolute(dir.join(p)).unwrap_or_else(|_| dir.join(p));
                *v = toml::Value::String(abs.to_string_lossy().into_owned());
            }
        }
    };
    for t in doc
        .get_mut("particles")
        .and_then(|v| v.as_array_mut())
        .into_iter()
        .flatten()
    {
        if let Some(p) = t.get_mut("path") {
            anchor(p);
        }
    }
    for w in doc
        .get_mut("wall")
        .and_then(|v| v.as_array_mut())
        .into_iter()
        .flatten()
    {
        if let Some(f) = w.get_mut("shape").and_then(|s| s.get_mut("file")) {
            anchor(f);
        }
    }
}

/// Writes each case with the fitted values into `out/fitted/` and translates it.
pub fn write_fitted(
    spec: &Spec,
    objective: &Objective,
    values: &[f64],
    out: &Path,
) -> Result<Vec<FittedCase>> {
    let dir = out.join("fitted");
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let mut all = Vec::new();
    for name in spec.file.cases.keys() {
        let path = spec.case_path(name);
        let mut doc = objective.case_doc(name, values)?;
        let case = load_case_doc(&path, &doc)?;
        anchor_paths(&mut doc, path.parent().unwrap_or(Path::new(".")));
        let text = toml::to_string(&doc).map_err(|e| Error::Run(e.to_string()))?;
        let header = format!(
            "# {name}: {} with the values fitted by `demx calibrate {}`\n",
            path.display(),
            spec.path.display()
        );
        let file = dir.join(format!("{name}.toml"));
        write_atomic(&file, |w| {
            use std::io::Write;
            w.write_all(header.as_bytes())?;
            w.write_all(text.as_bytes())
        })
        .map_err(|e| Error::io(&file, e))?;
        let ldir = dir.join("liggghts").join(name);
        let ydir = dir.join("yade").join(name);
        let mdir = dir.join("lammps").join(name);
        all.push(FittedCase {
            case: name.clone(),
            file,
            liggghts: liggghts::generate(&case, &ldir)
                .map(|_| ldir)
                .map_err(|e| e.to_string()),
            yade: yade::generate(&case, &ydir)
                .map(|_| ydir)
                .map_err(|e| e.to_string()),
            lammps: lammps::generate(&case, &mdir)
                .map(|_| mdir)
                .map_err(|e| e.to_string()),
        });
    }
    Ok(all)
}

/// The per-choice table `demx calibrate` prints: per combination χ², the target points
/// reached and the fitted values, the chosen one marked (empty without choices).
pub fn choice_table(report: &Report) -> String {
    let mut s = String::new();
    for c in &report.choices {
        let values: Vec<String> = c
            .parameters
            .iter()
            .map(|p| format!("{} = {:.6e}", p.name, p.value))
            .collect();
        s += &format!(
            "{:<40} χ² = {:<11.4e} {:>3}/{} points reached  {}{}\n",
            c.choice.label(),
            c.chi2,
            c.reached_points.len(),
            c.reached_points.len() + c.missed_points.len(),
            values.join(", "),
            if c.chosen { "  ← chosen" } else { "" }
        );
    }
    s
}

/// One line per fitted case and engine whose writer refused the fitted set (an engine that
/// cannot express a chosen model), so the refusal is read, not found missing.
pub fn refusals(report: &Report) -> Vec<String> {
    let mut out = Vec::new();
    for f in &report.fitted_cases {
        for (engine, r) in [
            ("LIGGGHTS", &f.liggghts),
            ("YADE", &f.yade),
            ("LAMMPS", &f.lammps),
        ] {
            if let Err(why) = r {
                out.push(format!(
                    "fitted case {}: no {engine} translation: {why}",
                    f.case
                ));
            }
        }
    }
    out
}

/// Writes `calibration.json`.
pub fn write_json(path: &Path, report: &Report) -> Result<()> {
    let mut v = serde_json::to_value(report).map_err(|e| Error::Run(e.to_string()))?;
    // serde_json writes a non-finite χ² as null: say so in words instead.
    sanitise(&mut v);
    let text = serde_json::to_string_pretty(&v).map_err(|e| Error::Run(e.to_string()))?;
    write_atomic(path, |w| {
        use std::io::Write;
        w.write_all(text.as_bytes())?;
        w.write_all(b"\n")
    })
    .map_err(|e| Error::io(path, e))
}

fn sanitise(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Array(a) => a.iter_mut().for_each(sanitise),
        serde_json::Value::Object(o) => {
            if o.get("chi2").is_some_and(serde_json::Value::is_null) {
                o.insert("chi2".into(), "infinite: a run gave no value".into());
            }
            o.values_mut().for_each(sanitise);
        }
        _ => {}
    }
}

/// Draws `convergence.png` and one `target_NAME.png` per target; returns what could not be drawn.
pub fn write_plots(
    out: &Path,
    spec: &Spec,
    evaluations: &[Evaluation],
    best: &Evaluation,
) -> Vec<String> {
    let mut problems = Vec::new();
    let search: Vec<&Evaluation> = evaluations
        .iter()
        .filter(|e| e.purpose != "jacobian")
        .collect();
    let each: Vec<(f64, f64)> = search
        .iter()
        .filter(|e| e.chi2.is_finite() && e.chi2 > 0.0)
        .map(|e| (e.index as f64, e.chi2.log10()))
        .collect();
    let mut so_far = f64::INFINITY;
    let running: Vec<(f64, f64)> = search
        .iter()
        .filter_map(|e| {
            so_far = so_far.min(e.chi2);
            (so_far.is_finite() && so_far > 0.0).then(|| (e.index as f64, so_far.log10()))
        })
        .collect();
    if let Err(e) = line_chart(
        &out.join("convergence.png"),
        &format!("{}: convergence", spec.file.name),
        "evaluation",
        "log10 χ²",
        &[
            Series::line("best so far", running),
            Series::points("each evaluation", each),
        ],
    ) {
        problems.push(format!("convergence.png: {e}"));
    }
    for (t, target) in spec.file.targets.iter().enumerate() {
        let pts = &best.targets[t];
        let x = |k: usize| pts[k].x.unwrap_or(k as f64);
        let band = |sign: f64| -> Vec<(f64, f64)> {
            (0..pts.len())
                .map(|k| (x(k), pts[k].measured + sign * pts[k].sigma))
                .collect()
        };
        let measured: Vec<(f64, f64)> = (0..pts.len()).map(|k| (x(k), pts[k].measured)).collect();
        let model: Vec<(f64, f64)> = (0..pts.len())
            .filter_map(|k| pts[k].model.map(|m| (x(k), m)))
            .collect();
        let x_label = target.sweep.as_ref().map_or("point".to_string(), |s| {
            s.label.clone().unwrap_or(s.key.clone())
        });
        let file = out.join(format!("target_{}.png", target.name));
        if let Err(e) = line_chart(
            &file,
            &format!("{}: {} ({})", target.name, target.metric, target.case),
            &x_label,
            &target.metric,
            &[
                Series::line("measured + σ", band(1.0)),
                Series::line("measured − σ", band(-1.0)),
                Series::points("measured", measured),
                Series::points("fitted model", model),
            ],
        ) {
            problems.push(format!("{}: {e}", file.display()));
        }
    }
    problems
}
