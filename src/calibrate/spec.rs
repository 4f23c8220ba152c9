//! The calibration spec: which case keys are free (with bounds), which metrics must match which
//! measurements (with their uncertainty), and how the fit stops.
//!
//! ```toml
//! version = 1
//! name = "glass_on_steel"
//!
//! [cases]                                   # the cases targets are measured on (paths relative
//! normal = "normal_impact.toml"             # to the spec file)
//! oblique = "oblique_impact.toml"
//!
//! [[parameter]]
//! name = "kn"
//! min = 5.0e3
//! max = 1.0e5
//! scale = "log"                             # or "linear" (default)
//! start = 1.0e4                             # default: the middle of the range
//! keys = { normal = ["interaction.0.kn"], oblique = ["interaction.0.kn"] }
//!
//! [[target]]
//! name = "restitution"
//! case = "normal"
//! metric = "impact.restitution_normal"      # a number in the run's metrics.json
//! sweep = { key = "particles.0.spheres.0.velocity.2", values = [-0.5, -2.0], label = "v_n, m/s" }
//! measured = [0.6, 0.6]                     # one per sweep value (a number without a sweep)
//! sigma = 0.003                             # one for all points, or one per point
//! seeds = { key = "particles.0.seed", values = [1, 2, 3] }   # averaged (chaotic flows)
//!
//! [fit]
//! budget = 200        # evaluations at most
//! tolerance = 1e-6    # stop when the χ² of the simplex's vertices scatter less than this
//! accept = 2.0        # a target is reached when |model − measured| ≤ accept·σ
//! ```
//!
//! Every key is checked when the spec is read, with an error naming the file and the key; every
//! dotted path is tried on its case, so a typo fails before any simulation runs.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::choice::Choice;
use crate::error::{Error, Result};
use crate::verify::suite::{load_case_doc, number, read_case_doc, set_creating, set_key, Sweep};

/// A calibration spec file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SpecFile {
    /// Format version (1).
    pub version: u32,
    /// Name, shown in reports.
    pub name: String,
    /// What is calibrated against what.
    #[serde(default)]
    pub description: String,
    /// Case names → case files (relative to the spec file).
    pub cases: BTreeMap<String, String>,
    /// The free parameters.
    #[serde(rename = "parameter")]
    pub parameters: Vec<Parameter>,
    /// The measurements to match.
    #[serde(rename = "target")]
    pub targets: Vec<Target>,
    /// Discrete choices (a tangential model), each value fitted in turn.
    #[serde(rename = "choice", default)]
    pub choices: Vec<Choice>,
    /// How the fit runs and stops.
    #[serde(default)]
    pub fit: FitOptions,
}

/// How a parameter is searched.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Uniformly between the bounds.
    #[default]
    Linear,
    /// Uniformly in its logarithm (stiffnesses spanning decades).
    Log,
}

/// One free parameter: a value written into one or more keys of one or more cases.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Name (letters, digits, `_`), shown in reports.
    pub name: String,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
    /// Linear or logarithmic search.
    #[serde(default)]
    pub scale: Scale,
    /// Where the search starts (default: the middle of the range, geometric for `log`).
    pub start: Option<f64>,
    /// Case name → the dotted paths set to the value in that case.
    pub keys: BTreeMap<String, Vec<String>>,
}

impl Parameter {
    /// The starting value.
    pub fn start_value(&self) -> f64 {
        self.start.unwrap_or(match self.scale {
            Scale::Linear => 0.5 * (self.min + self.max),
            Scale::Log => (self.min * self.max).sqrt(),
        })
    }
}

/// One measured metric on one case, possibly at several sweep points.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Name (letters, digits, `-`, `_`).
    pub name: String,
    /// The case (a name in `[cases]`).
    pub case: String,
    /// A dotted path to a number in `metrics.json`.
    pub metric: String,
    /// One run per value of a case key (impact speed, …).
    pub sweep: Option<Sweep>,
    /// The measured values, one per sweep point.
    pub measured: Values,
    /// Their standard uncertainty σ.
    pub sigma: Values,
    /// Repeats over seeds (packings), averaged.
    pub seeds: Option<Sweep>,
}

/// One number, or one per sweep point.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(untagged)]
pub enum Values {
    /// The same for every point.
    One(f64),
    /// One per point.
    Each(Vec<f64>),
}

impl Values {
    /// The value at point k of n, if there is one.
    pub fn at(&self, k: usize, n: usize) -> Option<f64> {
        match self {
            Values::One(v) => Some(*v),
            Values::Each(v) if v.len() == n => v.get(k).copied(),
            Values::Each(_) => None,
        }
    }
}

impl Target {
    /// The number of points (sweep values; 1 without a sweep).
    pub fn points(&self) -> usize {
        self.sweep.as_ref().map_or(1, |s| s.values.len())
    }

    /// The number of seeds (1 without seeds).
    pub fn seeds(&self) -> usize {
        self.seeds.as_ref().map_or(1, |s| s.values.len())
    }

    /// The label of point k (`v_n = -1`; with the sweep's `at`, its abscissa), empty without
    /// a sweep.
    pub fn label(&self, k: usize) -> String {
        self.sweep
            .as_ref()
            .map_or(String::new(), |s| s.point_label(k))
    }

    /// The abscissa of point k: the sweep's `at`, or its value when that is a number.
    pub fn abscissa(&self, k: usize) -> Option<f64> {
        self.sweep.as_ref().and_then(|s| s.abscissa(k))
    }
}

/// How the fit runs and when it stops.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct FitOptions {
    /// Objective evaluations (each one run per target point and seed) at most.
    pub budget: usize,
    /// Nelder–Mead stops when the standard deviation of χ² over the simplex falls below this.
    pub tolerance: f64,
    /// A target point is reached when |model − measured| ≤ accept·σ.
    pub accept: f64,
    /// The first simplex's edge, as a fraction of each parameter's range (in its scale).
    pub initial_step: f64,
    /// Step of the finite-difference Jacobian at the optimum, as a fraction of each parameter's
    /// range in its scale.
    pub jacobian_step: f64,
    /// A hopper metric counts only when the discharge was steady: the fit of discharged mass
    /// against time over the steady window has R² at least this.
    pub min_r2: f64,
    /// Keep the run folders of every evaluation (default: only the best point's, and those of
    /// evaluations that failed, are kept; every value stays in calibration.json).
    pub keep_runs: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            budget: 200,
            tolerance: 1e-6,
            accept: 2.0,
            initial_step: 0.2,
            jacobian_step: 0.01,
            min_r2: 0.99,
            keep_runs: false,
        }
    }
}

/// A spec read and checked.
#[derive(Clone, Debug)]
pub struct Spec {
    /// The spec file.
    pub path: PathBuf,
    /// Its content.
    pub file: SpecFile,
}

/// The value at a dotted path of a case document, walked as [`set_key`] walks it.
fn value_at<'a>(doc: &'a toml::Value, path: &str) -> Option<&'a toml::Value> {
    path.split('.').try_fold(doc, |at, part| match at {
        toml::Value::Table(t) => t.get(part),
        toml::Value::Array(a) => part.parse::<usize>().ok().and_then(|i| a.get(i)),
        _ => None,
    })
}

/// The top-level entries of `case`'s metrics.json (src/verify/measure.rs writes them): the
/// common ones, and `impact`, `hopper`, `mill` or `gas` when the case measures them.
fn metric_heads(case: &crate::case::Case) -> Vec<&'static str> {
    use crate::geometry::shapes::Shape;
    let mut heads = vec![
        "engine",
        "case",
        "dt",
        "collision_time",
        "timestep_controlled_by",
        "attraction",
        "run",
    ];
    if case.file.analysis.is_some() {
        heads.push("impact");
    }
    for w in &case.walls {
        match w.shape() {
            Some(Shape::Bin(_) | Shape::Funnel(_)) if !heads.contains(&"hopper") => {
                heads.push("hopper")
            }
            Some(Shape::Mill(_)) if !heads.contains(&"mill") => heads.push("mill"),
            _ => {}
        }
    }
    if case.file.gas.is_some() {
        heads.push("gas");
    }
    heads
}

fn is_name(s: &str, extra: &[char]) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || extra.contains(&c))
}

impl Spec {
    /// Reads and checks a spec file, trying every dotted path on its case.
    pub fn load(path: &Path) -> Result<Spec> {
        let text = crate::io::limited::read_input(path, "calibration spec")?;
        let file: SpecFile =
            toml::from_str(&text).map_err(|e| crate::case::toml_error(path, &text, e))?;
        let spec = Spec {
            path: path.to_path_buf(),
            file,
        };
        spec.check()?;
        Ok(spec)
    }

    /// Every target's case at the start values (and at each sweep point) must be a valid case
    /// whose metrics.json can hold the target's metric: found now, not after evaluations have
    /// run.
    fn check_cases(&self, docs: &BTreeMap<String, toml::Value>) -> Result<()> {
        let f = &self.file;
        for (k, t) in f.targets.iter().enumerate() {
            let mut doc = docs[&t.case].clone();
            for p in &f.parameters {
                for path in p.keys.get(&t.case).into_iter().flatten() {
                    // Checked above: the path exists.
                    let _ = set_key(&mut doc, path, toml::Value::Float(p.start_value()));
                }
            }
            if let Some(sw) = &t.seeds {
                let _ = set_key(&mut doc, &sw.key, sw.values[0].clone());
            }
            let points: Vec<(String, toml::Value)> = match &t.sweep {
                Some(sw) => sw
                    .values
                    .iter()
                    .map(|v| {
                        let mut d = doc.clone();
                        let _ = set_key(&mut d, &sw.key, v.clone());
                        (format!("target[{k}].sweep.values"), d)
                    })
                    .collect(),
                None => vec![(format!("cases.{}", t.case), doc)],
            };
            let path = self.case_path(&t.case);
            for (key, d) in points {
                let case = load_case_doc(&path, &d).map_err(|e| {
                    Error::input(
                        &self.path,
                        key.clone(),
                        format!("the case at the start values is refused: {e}"),
                    )
                })?;
                let head = t.metric.split('.').next().unwrap_or_default();
                let offered = metric_heads(&case);
                if !offered.contains(&head) {
                    return Err(Error::input(
                        &self.path,
                        format!("target[{k}].metric"),
                        format!(
                            "{:?}: case {:?} reports no {head:?} (its metrics.json holds {})",
                            t.metric,
                            t.case,
                            offered.join(", ")
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The file of a named case.
    pub fn case_path(&self, name: &str) -> PathBuf {
        let rel = self.file.cases.get(name).map_or("", String::as_str);
        self.path.parent().unwrap_or(Path::new(".")).join(rel)
    }

    fn check(&self) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let f = &self.file;
        if f.version != 1 {
            return Err(err(
                "version".into(),
                format!("unsupported version {}, expected 1", f.version),
            ));
        }
        let docs = self.read_cases()?;
        self.check_parameters(&docs)?;
        self.check_targets(&docs)?;
        self.check_choices(&docs)?;
        self.check_cases(&docs)?;
        self.check_fit()
    }

    /// Every discrete choice: a name no parameter or other choice uses, distinct non-empty
    /// values, and keys in the spec's cases (each set by one choice only).
    fn check_choices(&self, docs: &BTreeMap<String, toml::Value>) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let f = &self.file;
        let mut names: HashSet<&str> = f.parameters.iter().map(|p| p.name.as_str()).collect();
        let mut taken = HashSet::new();
        for (k, c) in f.choices.iter().enumerate() {
            let key = |s: &str| format!("choice[{k}].{s}");
            if !is_name(&c.name, &[]) {
                return Err(err(
                    key("name"),
                    format!("{:?}: use letters, digits and '_'", c.name),
                ));
            }
            if !names.insert(&c.name) {
                return Err(err(
                    key("name"),
                    format!("{:?} is used twice (by a parameter or a choice)", c.name),
                ));
            }
            if c.values.is_empty() {
                return Err(err(
                    key("values"),
                    "is empty: name the values to try".into(),
                ));
            }
            let mut seen = HashSet::new();
            if let Some(v) = c.values.iter().find(|v| v.is_empty() || !seen.insert(*v)) {
                return Err(err(key("values"), format!("{v:?} is empty or given twice")));
            }
            if c.keys.values().all(Vec::is_empty) {
                return Err(err(key("keys"), "sets no case key".into()));
            }
            for (case, paths) in &c.keys {
                let Some(doc) = docs.get(case) else {
                    return Err(err(
                        key(&format!("keys.{case}")),
                        format!("no case {case:?} in [cases]"),
                    ));
                };
                for path in paths {
                    if !taken.insert((case, path)) {
                        return Err(err(
                            key(&format!("keys.{case}")),
                            format!("{path:?} is set by another choice too"),
                        ));
                    }
                    self.check_choice_key(k, c, case, path, doc)?;
                }
            }
        }
        Ok(())
    }

    /// One key of the `k`th choice in `case` (its document `doc`): it holds a string or nothing
    /// yet (the case's default), no parameter or target sweep sets it, and the case accepts
    /// every value there.
    fn check_choice_key(
        &self,
        k: usize,
        c: &Choice,
        case: &str,
        path: &str,
        doc: &toml::Value,
    ) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let key = format!("choice[{k}].keys.{case}");
        if let Some(v) = value_at(doc, path).filter(|v| !v.is_str()) {
            return Err(err(
                key,
                format!(
                    "{path:?} holds {v}, not a string: a choice sets a named value (a number is a [[parameter]]'s)"
                ),
            ));
        }
        let f = &self.file;
        if let Some(p) = f.parameters.iter().find(|p| {
            p.keys
                .get(case)
                .is_some_and(|ps| ps.iter().any(|q| q == path))
        }) {
            return Err(err(
                key,
                format!(
                    "{path:?} is also parameter {:?}'s key: a key is fitted or chosen, not both",
                    p.name
                ),
            ));
        }
        if let Some(t) = f.targets.iter().find(|t| {
            t.case == case
                && [&t.sweep, &t.seeds]
                    .iter()
                    .any(|s| s.as_ref().is_some_and(|s| s.key == path))
        }) {
            return Err(err(
                key,
                format!("{path:?} is also target {:?}'s sweep or seeds key", t.name),
            ));
        }
        for v in &c.values {
            let mut d = doc.clone();
            set_creating(&mut d, path, toml::Value::String(v.clone()))
                .map_err(|m| err(key.clone(), m))?;
            load_case_doc(&self.case_path(case), &d).map_err(|e| {
                err(
                    format!("choice[{k}].values"),
                    format!("{v:?} at {path:?} of case {case:?} is refused: {e}"),
                )
            })?;
        }
        Ok(())
    }

    /// Every named case: its name, its file, read as a TOML document (name → document).
    fn read_cases(&self) -> Result<BTreeMap<String, toml::Value>> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let f = &self.file;
        if f.cases.is_empty() {
            return Err(err("cases".into(), "names no case".into()));
        }
        let mut docs = BTreeMap::new();
        for (name, rel) in &f.cases {
            if !is_name(name, &['-']) {
                return Err(err(
                    format!("cases.{name}"),
                    "a case name uses letters, digits, '-' and '_'".into(),
                ));
            }
            let p = self.case_path(name);
            if !p.is_file() {
                return Err(err(
                    format!("cases.{name}"),
                    format!("{rel:?}: {} does not exist", p.display()),
                ));
            }
            docs.insert(name.clone(), read_case_doc(&p)?);
        }
        Ok(docs)
    }

    /// Every free parameter: a distinct name, finite bounds, a start inside them, and keys
    /// that name numbers in the spec's cases.
    fn check_parameters(&self, docs: &BTreeMap<String, toml::Value>) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let f = &self.file;
        if f.parameters.is_empty() {
            return Err(err(
                "parameter".into(),
                "the spec has no free parameter".into(),
            ));
        }
        let mut names = HashSet::new();
        for (k, p) in f.parameters.iter().enumerate() {
            let key = |s: &str| format!("parameter[{k}].{s}");
            if !is_name(&p.name, &[]) {
                return Err(err(
                    key("name"),
                    format!("{:?}: use letters, digits and '_'", p.name),
                ));
            }
            if !names.insert(p.name.clone()) {
                return Err(err(key("name"), format!("{:?} is used twice", p.name)));
            }
            if !(p.min.is_finite() && p.max.is_finite() && p.min < p.max) {
                return Err(err(
                    key("max"),
                    format!(
                        "the bounds must be finite with min < max, got [{}, {}]",
                        p.min, p.max
                    ),
                ));
            }
            if p.scale == Scale::Log && p.min <= 0.0 {
                return Err(err(
                    key("min"),
                    format!("a log-scale parameter needs min > 0, got {}", p.min),
                ));
            }
            let s = p.start_value();
            if !(s.is_finite() && s >= p.min && s <= p.max) {
                return Err(err(
                    key("start"),
                    format!("{s} lies outside [{}, {}]", p.min, p.max),
                ));
            }
            self.check_parameter_keys(k, p, s, docs)?;
        }
        Ok(())
    }

    /// The `k`th parameter's keys: each case is in `[cases]`, and each path there holds a
    /// number that the start value `s` can replace.
    fn check_parameter_keys(
        &self,
        k: usize,
        p: &Parameter,
        s: f64,
        docs: &BTreeMap<String, toml::Value>,
    ) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let key = |s: &str| format!("parameter[{k}].{s}");
        if p.keys.is_empty() || p.keys.values().all(Vec::is_empty) {
            return Err(err(key("keys"), "sets no case key".into()));
        }
        for (case, paths) in &p.keys {
            let Some(doc) = docs.get(case) else {
                return Err(err(
                    key(&format!("keys.{case}")),
                    format!("no case {case:?} in [cases]"),
                ));
            };
            for path in paths {
                let mut d = doc.clone();
                set_key(&mut d, path, toml::Value::Float(s))
                    .map_err(|m| err(key(&format!("keys.{case}")), m))?;
                match value_at(doc, path) {
                    Some(toml::Value::Float(_) | toml::Value::Integer(_)) => {}
                    v => {
                        return Err(err(
                            key(&format!("keys.{case}")),
                            format!(
                                "{path:?} holds {}, not a number: a parameter sets a number",
                                v.map_or("nothing".to_string(), toml::Value::to_string)
                            ),
                        ))
                    }
                }
            }
        }
        Ok(())
    }

    /// Every target: a distinct name, a case in `[cases]`, a dotted metric, its sweep and
    /// seeds, and one measured value and sigma per sweep point.
    fn check_targets(&self, docs: &BTreeMap<String, toml::Value>) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let f = &self.file;
        if f.targets.is_empty() {
            return Err(err("target".into(), "the spec has no target".into()));
        }
        let mut names = HashSet::new();
        for (k, t) in f.targets.iter().enumerate() {
            let key = |s: &str| format!("target[{k}].{s}");
            if !is_name(&t.name, &['-']) {
                return Err(err(
                    key("name"),
                    format!("{:?}: use letters, digits, '-' and '_'", t.name),
                ));
            }
            if !names.insert(t.name.clone()) {
                return Err(err(key("name"), format!("{:?} is used twice", t.name)));
            }
            let Some(doc) = docs.get(&t.case) else {
                return Err(err(key("case"), format!("no case {:?} in [cases]", t.case)));
            };
            if t.metric.split('.').any(str::is_empty) {
                return Err(err(
                    key("metric"),
                    format!("{:?} is not a dotted path into metrics.json", t.metric),
                ));
            }
            self.check_target_sweeps(k, t, doc)?;
            self.check_target_values(k, t)?;
        }
        Ok(())
    }

    /// The `k`th target's sweep and seeds: non-empty, no `initial`, numeric sweep values, and
    /// a key that can be set in the target's case `doc`.
    fn check_target_sweeps(&self, k: usize, t: &Target, doc: &toml::Value) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let key = |s: &str| format!("target[{k}].{s}");
        for (what, sw) in [("sweep", &t.sweep), ("seeds", &t.seeds)] {
            let Some(sw) = sw else { continue };
            if sw.values.is_empty() {
                return Err(err(key(&format!("{what}.values")), "is empty".into()));
            }
            // The suite's seeds share this type; a fit averages every seed at every
            // evaluation, so a start-small-and-grow count would be silently ignored.
            if sw.initial.is_some() {
                return Err(err(
                    key(&format!("{what}.initial")),
                    "is a verification suite's key (seeds added while an equivalence test is \
                     inconclusive); a calibration averages all of its seeds: remove it"
                        .into(),
                ));
            }
            if let Some(at) = sw.at.as_ref().filter(|_| what == "sweep") {
                if at.len() != sw.values.len() || at.iter().any(|x| !x.is_finite()) {
                    return Err(err(
                        key("sweep.at"),
                        format!(
                            "needs one finite abscissa per value ({} values, {} given)",
                            sw.values.len(),
                            at.len()
                        ),
                    ));
                }
            } else if what == "sweep" && sw.values.iter().any(|v| number(v).is_none()) {
                return Err(err(
                    key("sweep.values"),
                    "sweep values must be numbers, or give each its abscissa in `at`".into(),
                ));
            } else if what == "seeds" && sw.at.is_some() {
                return Err(err(key("seeds.at"), "is a sweep's key".into()));
            }
            let mut d = doc.clone();
            set_key(&mut d, &sw.key, sw.values[0].clone())
                .map_err(|m| err(key(&format!("{what}.key")), m))?;
        }
        Ok(())
    }

    /// The `k`th target's measured values and sigmas: one per sweep point (or one for all),
    /// finite, sigmas > 0.
    fn check_target_values(&self, k: usize, t: &Target) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let key = |s: &str| format!("target[{k}].{s}");
        let n = t.points();
        for (what, v) in [("measured", &t.measured), ("sigma", &t.sigma)] {
            if let Values::Each(list) = v {
                if list.len() != n {
                    return Err(err(
                        key(what),
                        format!("has {} values for {n} sweep point(s)", list.len()),
                    ));
                }
            }
            for p in 0..n {
                let x = v.at(p, n).unwrap_or(f64::NAN);
                if !x.is_finite() || (what == "sigma" && x <= 0.0) {
                    return Err(err(
                        key(what),
                        format!(
                            "must be {}, got {x}",
                            if what == "sigma" { "> 0" } else { "finite" }
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The fit's options: a budget that can build the first simplex, and each step and
    /// threshold in its range.
    fn check_fit(&self) -> Result<()> {
        let err = |key: String, msg: String| Error::input(&self.path, key, msg);
        let f = &self.file;
        let o = &f.fit;
        if o.budget < f.parameters.len() + 2 {
            return Err(err(
                "fit.budget".into(),
                format!(
                    "{} evaluations cannot even build the first simplex of {} parameters (needs {})",
                    o.budget,
                    f.parameters.len(),
                    f.parameters.len() + 2
                ),
            ));
        }
        for (name, v, ok) in [
            ("tolerance", o.tolerance, o.tolerance >= 0.0),
            ("accept", o.accept, o.accept > 0.0),
            (
                "initial_step",
                o.initial_step,
                o.initial_step > 0.0 && o.initial_step <= 0.5,
            ),
            (
                "jacobian_step",
                o.jacobian_step,
                o.jacobian_step > 0.0 && o.jacobian_step <= 0.1,
            ),
            ("min_r2", o.min_r2, (0.0..=1.0).contains(&o.min_r2)),
        ] {
            if !(v.is_finite() && ok) {
                let range = match name {
                    "tolerance" => "≥ 0",
                    "accept" => "> 0",
                    "initial_step" => "in (0, 0.5]",
                    "jacobian_step" => "in (0, 0.1]",
                    _ => "in [0, 1]",
                };
                return Err(err(
                    format!("fit.{name}"),
                    format!("must be {range}, got {v}"),
                ));
            }
        }
        Ok(())
    }
}
