//! A verification suite: which cases to run in which engines, and what to compare with what.
//!
//! ```toml
//! version = 1
//! name = "quick"
//!
//! [[entry]]
//! name = "plane_linear"
//! case = "cases/impact_plane_linear.toml"     # relative to the suite file
//! engines = ["native", "liggghts", "yade"]
//! # Optional: case keys set before the sweep (dotted paths; missing tables are created).
//! set = { "contact.tangential.model" = "mindlin_deresiewicz" }
//! # Optional: one run per value, the case's key set to it (a dotted path, numbers index arrays).
//! sweep = { key = "interaction.0.restitution", values = [0.1, 0.5, 0.9], label = "target e" }
//! # A sweep over values that are not numbers (a velocity vector) gives each its abscissa in
//! # plots and labels: values = [[0.34, 0.0, -3.885], …], at = [5.0, …], label = "θ (°)".
//! # Optional: repeat every run over several packings (the budget: at most these seeds). With
//! # `initial`, the first `initial` seeds run, and more are added while an equivalence check is
//! # inconclusive (see `Tolerance::Equivalence`).
//! seeds = { key = "particles.0.seed", values = [1, 2, 3, 4, 5, 6], initial = 3 }
//!
//! [[entry.check]]
//! metric = "impact.restitution_normal"        # a number in the run's metrics.json; an array
//!                                             # (mill.occupancy) against an engine compares maps
//! reference = { analytic = "restitution" }    # or { engine = "native" }, { value = 0.55 },
//!                                             # { metric = "mill.power_w" } (same run), or
//!                                             # { published = "chung_ooi_test4_rebound_spin" }
//! tolerance = { absolute = 1e-3 }             # or { relative = 0.01 }, or for seeds
//!                                             # { equivalence = { relative = 0.05 } }
//! source = "docs/verification.md §2: within 1e-3 at dt ≤ t_c/1000"
//! ```
//!
//! Every key is checked when the suite is read, with an error naming the file and the key.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::engines::Engine;
use crate::error::{Error, Result};

/// A suite file.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SuiteFile {
    /// Format version (1).
    pub version: u32,
    /// Name, shown in reports.
    pub name: String,
    /// What the suite is for.
    #[serde(default)]
    pub description: String,
    /// The entries, run in order (independent runs in parallel).
    #[serde(rename = "entry")]
    pub entries: Vec<Entry>,
}

/// One case (or sweep over a case) and its checks.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Entry {
    /// Name (letters, digits, `-`, `_`).
    pub name: String,
    /// The case file, relative to the suite file.
    pub case: String,
    /// The engines that run it.
    pub engines: Vec<Engine>,
    /// Case keys set before the sweep (dotted paths, missing tables created), to run one case
    /// under a value its file does not give: `{ "contact.tangential.model" = "mindlin_deresiewicz" }`.
    #[serde(default)]
    pub set: toml::Table,
    /// One run per value of a case key.
    pub sweep: Option<Sweep>,
    /// Repeats over packings (seeds) for chaotic flows.
    pub seeds: Option<Sweep>,
    /// What to compare.
    #[serde(rename = "check")]
    pub checks: Vec<Check>,
}

/// A case key set to each of several values.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Dotted path into the case file (`interaction.0.restitution`).
    pub key: String,
    /// The values the key takes (numbers, or any TOML value: a velocity vector).
    pub values: Vec<toml::Value>,
    /// Sweeps only: each value's abscissa in plots and report labels (as many as `values`), for
    /// values that are not numbers or read better on another scale (a velocity vector as its
    /// incidence angle). Default: the values themselves, where they are numbers.
    pub at: Option<Vec<f64>>,
    /// Axis label in plots (default: the key).
    pub label: Option<String>,
    /// Seeds only: how many of `values` run first; the rest are added while an equivalence
    /// check stays inconclusive (default: all of them at once).
    pub initial: Option<usize>,
}

impl Sweep {
    /// The abscissa of value `p` in plots: its `at`, or the value itself when it is a number.
    pub fn abscissa(&self, p: usize) -> Option<f64> {
        match &self.at {
            Some(at) => at.get(p).copied(),
            None => self.values.get(p).and_then(number),
        }
    }

    /// Value `p`'s label in reports: `target e = 0.5`; with `at`, its abscissa (`θ (°) = 5`).
    pub fn point_label(&self, p: usize) -> String {
        let name = self.label.as_deref().unwrap_or(&self.key);
        match (&self.at, self.values.get(p)) {
            (Some(at), _) => at
                .get(p)
                .map_or_else(|| name.to_string(), |x| format!("{name} = {x}")),
            (None, Some(v)) => format!("{name} = {v}"),
            (None, None) => name.to_string(),
        }
    }
}

/// One metric compared with one reference.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// A dotted path to a number in `metrics.json` (`impact.restitution_normal`).
    pub metric: String,
    /// What it is compared with.
    pub reference: Reference,
    /// How close it must be.
    pub tolerance: Tolerance,
    /// Where the tolerance comes from (shown in every report).
    pub source: String,
}

/// What a metric is compared with.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Reference {
    /// A closed form computed from the case (see `references`).
    Analytic(String),
    /// Another engine's value for the same run.
    Engine(Engine),
    /// A published or stated number.
    Value(f64),
    /// Another metric of the same run (the mill's power against its dissipation rate).
    Metric(String),
    /// A published curve, read at the case's own abscissa (see `published`).
    Published(String),
}

impl Reference {
    /// The reference's name in reports (`analytic:restitution`, `native`, `value`, a metric).
    pub fn label(&self) -> String {
        match self {
            Reference::Analytic(a) => format!("analytic:{a}"),
            Reference::Engine(e) => e.name().to_string(),
            Reference::Value(_) => "value".to_string(),
            Reference::Metric(m) => m.clone(),
            Reference::Published(p) => format!("published:{p}"),
        }
    }
}

/// How close is close enough.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Tolerance {
    /// |value − reference| ≤ this.
    Absolute(f64),
    /// |value − reference| ≤ this × |reference|.
    Relative(f64),
    /// Over the entry's seeds, the 90 % interval of the paired difference lies inside ± this
    /// margin (the equivalence test of `stats`): a margin fixed by the use, never by the
    /// engines' scatter.
    Equivalence(Margin),
}

/// An equivalence margin.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Margin {
    /// Δ in the metric's units.
    Absolute(f64),
    /// Δ = this × |the reference's mean|.
    Relative(f64),
}

impl Tolerance {
    /// The number given in the suite (for an equivalence test, the margin's).
    pub fn value(self) -> f64 {
        match self {
            Tolerance::Absolute(t)
            | Tolerance::Relative(t)
            | Tolerance::Equivalence(Margin::Absolute(t) | Margin::Relative(t)) => t,
        }
    }

    /// The name in reports.
    pub fn kind(self) -> &'static str {
        match self {
            Tolerance::Absolute(_) => "absolute",
            Tolerance::Relative(_) => "relative",
            Tolerance::Equivalence(Margin::Absolute(_)) => "equivalence (absolute margin)",
            Tolerance::Equivalence(Margin::Relative(_)) => "equivalence (relative margin)",
        }
    }
}

/// A suite read and checked.
#[derive(Clone, Debug)]
pub struct Suite {
    /// The suite file.
    pub path: PathBuf,
    /// Its content.
    pub file: SuiteFile,
}

impl Suite {
    /// Reads and checks a suite file.
    pub fn load(path: &Path) -> Result<Suite> {
        let text = crate::io::limited::read_input(path, "suite")?;
        let file: SuiteFile = toml::from_str(&text).map_err(|e| Error::Parse {
            file: path.to_path_buf(),
            message: e.message().trim().to_string(),
        })?;
        let suite = Suite {
            path: path.to_path_buf(),
            file,
        };
        suite.check()?;
        Ok(suite)
    }

    /// The case file of an entry.
    pub fn case_path(&self, entry: &Entry) -> PathBuf {
        self.path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&entry.case)
    }

    /// Entry `k`'s case as a TOML document with its `set` keys applied (before any sweep).
    pub fn case_doc(&self, k: usize) -> Result<toml::Value> {
        let e = &self.file.entries[k];
        let mut doc = read_case_doc(&self.case_path(e))?;
        for (key, value) in set_paths(&e.set) {
            set_creating(&mut doc, &key, value)
                .map_err(|m| self.err(format!("entry[{k}].set.{key:?}"), m))?;
        }
        Ok(doc)
    }

    /// Entry `k`'s `set`: each key reachable, and the case with them set still a case (a
    /// misspelt key or a value the case file refuses is an error naming the entry, not the case).
    fn check_set(&self, k: usize, e: &Entry) -> Result<()> {
        if e.set.is_empty() {
            return Ok(());
        }
        let doc = self.case_doc(k)?;
        let path = self.case_path(e);
        load_case_doc(&path, &doc).map(|_| ()).map_err(|err| {
            self.err(
                format!("entry[{k}].set"),
                format!("{} with these keys set is refused: {err}", path.display()),
            )
        })
    }

    /// An input error at `key` of the suite file.
    fn err(&self, key: String, msg: String) -> Error {
        Error::input(&self.path, key, msg)
    }

    /// Checks the suite's version and every entry.
    fn check(&self) -> Result<()> {
        if self.file.version != 1 {
            return Err(self.err(
                "version".into(),
                format!("unsupported version {}, expected 1", self.file.version),
            ));
        }
        if self.file.entries.is_empty() {
            return Err(self.err("entry".into(), "the suite has no entries".into()));
        }
        let mut names = HashSet::new();
        for (k, e) in self.file.entries.iter().enumerate() {
            self.check_entry(k, e, &mut names)?;
        }
        Ok(())
    }

    /// Entry `k`: its name (unique among `names`, the entries before it), its case file, its
    /// engines, its sweep and seeds, and its checks.
    fn check_entry(&self, k: usize, e: &Entry, names: &mut HashSet<String>) -> Result<()> {
        let err = |key: String, msg: String| self.err(key, msg);
        let key = |s: &str| format!("entry[{k}].{s}");
        if e.name.is_empty()
            || !e
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(err(
                key("name"),
                format!("{:?}: use letters, digits, '-' and '_'", e.name),
            ));
        }
        if !names.insert(e.name.clone()) {
            return Err(err(key("name"), format!("{:?} is used twice", e.name)));
        }
        if !self.case_path(e).is_file() {
            return Err(err(
                key("case"),
                format!("{} does not exist", self.case_path(e).display()),
            ));
        }
        self.check_set(k, e)?;
        if e.engines.is_empty() {
            return Err(err(key("engines"), "names no engine".into()));
        }
        for (name, s) in [("sweep", &e.sweep), ("seeds", &e.seeds)] {
            if let Some(s) = s {
                self.check_sweep(k, name, s)?;
            }
        }
        if e.checks.is_empty() {
            return Err(err(key("check"), "the entry compares nothing".into()));
        }
        for (c, ch) in e.checks.iter().enumerate() {
            self.check_comparison(k, c, e, ch)?;
        }
        Ok(())
    }

    /// Entry `k`'s `sweep` or `seeds` (`name`): some values, an `initial` count (seeds only)
    /// within them, and a dotted key.
    fn check_sweep(&self, k: usize, name: &str, s: &Sweep) -> Result<()> {
        let err = |key: String, msg: String| self.err(key, msg);
        let key = |s: &str| format!("entry[{k}].{s}");
        if s.values.is_empty() {
            return Err(err(key(&format!("{name}.values")), "is empty".into()));
        }
        if let Some(i) = s.initial {
            if name == "sweep" {
                return Err(err(
                    key("sweep.initial"),
                    "only seeds grow while a test is inconclusive".into(),
                ));
            }
            if i < 2 || i > s.values.len() {
                return Err(err(
                    key("seeds.initial"),
                    format!(
                        "must be between 2 and the {} seeds given, got {i}",
                        s.values.len()
                    ),
                ));
            }
        }
        if s.key.split('.').any(str::is_empty) {
            return Err(err(
                key(&format!("{name}.key")),
                format!("{:?} is not a dotted path", s.key),
            ));
        }
        if let Some(at) = &s.at {
            self.check_abscissae(k, name, at, s.values.len())?;
        }
        Ok(())
    }

    /// Entry `k`'s `sweep.at` (`name` is `sweep` or `seeds`): a sweep's, one finite abscissa
    /// per value, no two alike (plots draw one point per abscissa).
    fn check_abscissae(&self, k: usize, name: &str, at: &[f64], values: usize) -> Result<()> {
        let key = format!("entry[{k}].{name}.at");
        if name != "sweep" {
            return Err(self.err(key, "only a sweep's values are plotted".into()));
        }
        if at.len() != values {
            return Err(self.err(
                key,
                format!(
                    "gives {} abscissae for {values} values: one per value",
                    at.len()
                ),
            ));
        }
        if let Some(x) = at.iter().find(|x| !x.is_finite()) {
            return Err(self.err(key, format!("{x} is not a finite number")));
        }
        if let Some((i, x)) = at.iter().enumerate().find(|(i, x)| at[..*i].contains(x)) {
            return Err(self.err(
                key,
                format!("{x} appears twice (at {i}): each value needs its own abscissa"),
            ));
        }
        Ok(())
    }

    /// Check `c` of entry `k`: a reference engine that runs the entry or a known analytic
    /// reference, a positive tolerance (an equivalence test: between two engines, over seeds),
    /// and where the tolerance comes from.
    fn check_comparison(&self, k: usize, c: usize, e: &Entry, ch: &Check) -> Result<()> {
        let err = |key: String, msg: String| self.err(key, msg);
        let key = |s: &str| format!("entry[{k}].check[{c}].{s}");
        if let Reference::Engine(r) = &ch.reference {
            if !e.engines.contains(r) {
                return Err(err(
                    key("reference"),
                    format!("engine {} does not run this entry", r.name()),
                ));
            }
        }
        if let Reference::Analytic(a) = &ch.reference {
            if !super::references::NAMES.contains(&a.as_str()) {
                return Err(err(
                    key("reference"),
                    format!(
                        "unknown analytic reference {a:?} (known: {})",
                        super::references::NAMES.join(", ")
                    ),
                ));
            }
        }
        if let Reference::Published(p) = &ch.reference {
            check_published(p, &ch.metric).map_err(|m| err(key("reference"), m))?;
        }
        let t = ch.tolerance.value();
        if !(t.is_finite() && t > 0.0) {
            return Err(err(key("tolerance"), format!("must be > 0, got {t}")));
        }
        if let Tolerance::Equivalence(_) = ch.tolerance {
            if e.seeds.as_ref().is_none_or(|s| s.values.len() < 2) {
                return Err(err(
                    key("tolerance"),
                    "an equivalence test needs `seeds` with at least two values".into(),
                ));
            }
            if !matches!(ch.reference, Reference::Engine(_)) {
                return Err(err(
                    key("tolerance"),
                    "an equivalence test compares two engines: give reference = { engine = … }"
                        .into(),
                ));
            }
        }
        if ch.source.trim().is_empty() {
            return Err(err(
                key("source"),
                "say where the tolerance comes from".into(),
            ));
        }
        Ok(())
    }
}

/// A published reference: a known curve, compared as the metric its ordinate is.
fn check_published(name: &str, metric: &str) -> std::result::Result<(), String> {
    let Some(c) = super::published::curve(name) else {
        return Err(format!(
            "unknown published curve {name:?} (known: {})",
            super::published::NAMES.join(", ")
        ));
    };
    let expected = c.ordinate.metric();
    if metric != expected {
        return Err(format!(
            "{name} is {}'s {}, compared as {expected}, not {metric}",
            c.series,
            c.ordinate.label()
        ));
    }
    Ok(())
}

/// A number in a case or suite document (a float, or an integer).
pub fn number(v: &toml::Value) -> Option<f64> {
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// A case file as a TOML document, for setting keys (a sweep's, a seed's) before it is loaded
/// with [`load_case_doc`].
pub fn read_case_doc(path: &Path) -> Result<toml::Value> {
    let source = crate::io::limited::read_input(path, "case file")?;
    toml::from_str(&source).map_err(|e| Error::Parse {
        file: path.to_path_buf(),
        message: e.message().trim().to_string(),
    })
}

/// Checks and resolves an edited case document as the case file `path` (relative paths in the
/// case — meshes, packings — stay anchored at its folder).
pub fn load_case_doc(path: &Path, doc: &toml::Value) -> Result<crate::case::Case> {
    let text = toml::to_string(doc).map_err(|e| Error::Run(e.to_string()))?;
    crate::case::Case::from_str(path, &text)
}

/// Sets `key` (a dotted path; numbers index arrays, `interaction.0.restitution`) in a parsed case
/// file to `value`. The key must exist already, so a typo is an error rather than a new key the
/// case file would reject anyway.
pub fn set_key(
    doc: &mut toml::Value,
    key: &str,
    value: toml::Value,
) -> std::result::Result<(), String> {
    let mut at = doc;
    let parts: Vec<&str> = key.split('.').collect();
    for (n, part) in parts.iter().enumerate() {
        let next = match at {
            toml::Value::Table(t) => t.get_mut(*part),
            toml::Value::Array(a) => part.parse::<usize>().ok().and_then(|i| a.get_mut(i)),
            _ => None,
        };
        let Some(next) = next else {
            return Err(format!(
                "the case has no {:?} (at {:?})",
                key,
                parts[..=n].join(".")
            ));
        };
        at = next;
    }
    *at = value;
    Ok(())
}

/// The keys `set` gives, as (dotted path, value): a table value sets its keys one by one, so
/// `{ contact.tangential.model = … }` (TOML's nested tables) and
/// `{ "contact.tangential.model" = … }` are the same.
pub fn set_paths(set: &toml::Table) -> Vec<(String, toml::Value)> {
    let mut out = Vec::new();
    for (key, value) in set {
        match value {
            toml::Value::Table(t) => out.extend(
                set_paths(t)
                    .into_iter()
                    .map(|(k, v)| (format!("{key}.{k}"), v)),
            ),
            v => out.push((key.clone(), v.clone())),
        }
    }
    out
}

/// Sets `key` (a dotted path; numbers index arrays) in a parsed case file to `value`, creating
/// the tables it names that the case lacks (`contact.tangential` for `contact.tangential.model`:
/// the case file still checks every key when loaded). It refuses to create array elements or
/// to walk through a value that is not a table, which would change what the case means.
pub fn set_creating(
    doc: &mut toml::Value,
    key: &str,
    value: toml::Value,
) -> std::result::Result<(), String> {
    let parts: Vec<&str> = key.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("{key:?} is not a dotted path"));
    }
    let mut at = doc;
    for (n, part) in parts.iter().enumerate() {
        let here = parts[..n].join(".");
        let last = n + 1 == parts.len();
        at = match at {
            toml::Value::Table(t) if last => {
                t.insert(part.to_string(), value);
                return Ok(());
            }
            toml::Value::Table(t) => t
                .entry(part.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            toml::Value::Array(a) => {
                let len = a.len();
                part.parse::<usize>()
                    .ok()
                    .and_then(|i| a.get_mut(i))
                    .ok_or_else(|| {
                        format!(
                            "the case's {here} is an array of {len}: it has no element {part:?}"
                        )
                    })?
            }
            v => {
                return Err(format!(
                    "the case's {here} is a {}, not a table: it has no {part:?}",
                    v.type_str()
                ))
            }
        };
        if last {
            *at = value;
            return Ok(());
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A suite of one entry over the committed Chung & Ooi test 4 case, `sweep` and `check` as
    /// TOML, loaded from a temporary folder (kept alive by the returned guard).
    fn test4_suite(sweep: &str, check: &str) -> (tempfile::TempDir, Result<Suite>) {
        let dir = tempfile::tempdir().unwrap();
        let case = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("verification/cases/chung_ooi_test4.toml")
            .display()
            .to_string();
        let text = format!(
            "version = 1\nname = \"t\"\n[[entry]]\nname = \"e\"\ncase = {case:?}\n\
             engines = [\"native\"]\n{sweep}\n[[entry.check]]\n{check}\n\
             tolerance = {{ relative = 0.025 }}\nsource = \"docs/verification.md §1\"\n"
        );
        let path = dir.path().join("suite.toml");
        std::fs::write(&path, text).unwrap();
        let suite = Suite::load(&path);
        (dir, suite)
    }

    const SPIN_CHECK: &str =
        "metric = \"impact.spin_after\"\nreference = { published = \"chung_ooi_test4_rebound_spin\" }";
    const VELOCITIES: &str =
        "values = [[0.339907397, 0.0, -3.885159323], [0.677227893, 0.0, -3.840750237]]";

    /// A sweep over the sphere's velocity vector sets the whole vector in each variant's case,
    /// and with `at` each point is plotted and labelled at its incidence angle.
    #[test]
    fn a_vector_sweep_runs_at_its_abscissae() {
        let sweep = format!(
            "sweep = {{ key = \"particles.0.spheres.0.velocity\", {VELOCITIES}, at = [5, 10.0], label = \"θ (°)\" }}"
        );
        let (dir, suite) = test4_suite(&sweep, SPIN_CHECK);
        let suite = suite.unwrap();
        let plan = super::super::execute::Plan::initial(&suite);
        let variants = super::super::execute::variants(&suite, dir.path(), &plan).unwrap();
        let got: Vec<(Option<f64>, &str, f64)> = variants
            .iter()
            .map(|(v, _)| {
                (
                    v.sweep_value,
                    v.label.as_str(),
                    v.case.spheres[0].velocity[0],
                )
            })
            .collect();
        assert_eq!(
            got,
            vec![
                (Some(5.0), "θ (°) = 5", 0.339907397),
                (Some(10.0), "θ (°) = 10", 0.677227893)
            ]
        );
        assert_eq!(
            suite.file.entries[0].checks[0].reference.label(),
            "published:chung_ooi_test4_rebound_spin"
        );
    }

    /// Without `at`, a value that is not a number has no abscissa (it is not plotted) and is
    /// labelled as TOML writes it; a number is its own abscissa.
    #[test]
    fn a_sweep_value_is_its_own_abscissa_only_when_a_number() {
        let sweep = Sweep {
            key: "particles.0.spheres.0.velocity".into(),
            values: vec![
                toml::Value::Array(vec![toml::Value::Float(0.5)]),
                toml::Value::Float(2.0),
            ],
            at: None,
            label: None,
            initial: None,
        };
        assert_eq!((sweep.abscissa(0), sweep.abscissa(1)), (None, Some(2.0)));
        assert_eq!(
            sweep.point_label(0),
            "particles.0.spheres.0.velocity = [0.5]"
        );
    }

    #[test]
    fn sweep_abscissae_are_one_per_value_and_distinct() {
        for (at, says) in [
            ("[5.0]", "gives 1 abscissae for 2 values"),
            ("[5.0, 5.0]", "5 appears twice"),
        ] {
            let sweep = format!(
                "sweep = {{ key = \"particles.0.spheres.0.velocity\", {VELOCITIES}, at = {at} }}"
            );
            let e = test4_suite(&sweep, SPIN_CHECK).1.unwrap_err().to_string();
            assert!(e.contains("entry[0].sweep.at") && e.contains(says), "{e}");
        }
        let seeds =
            "seeds = { key = \"particles.0.spheres.0.id\", values = [1, 2], at = [1.0, 2.0] }";
        let e = test4_suite(seeds, SPIN_CHECK).1.unwrap_err().to_string();
        assert!(e.contains("entry[0].seeds.at"), "{e}");
    }

    /// A published reference names a known curve and is compared as the metric its ordinate
    /// is: the spin curve against e_t would compare rad/s with a ratio.
    #[test]
    fn published_references_are_known_curves_of_their_metric() {
        let unknown =
            "metric = \"impact.spin_after\"\nreference = { published = \"chung_ooi_test9\" }";
        let e = test4_suite("", unknown).1.unwrap_err().to_string();
        assert!(
            e.contains("entry[0].check[0].reference")
                && e.contains("unknown published curve \"chung_ooi_test9\"")
                && e.contains("chung_ooi_test4_rebound_spin"),
            "{e}"
        );
        let wrong = SPIN_CHECK.replace("impact.spin_after", "impact.restitution_tangential");
        let e = test4_suite("", &wrong).1.unwrap_err().to_string();
        assert!(
            e.contains("entry[0].check[0].reference")
                && e.contains("compared as impact.spin_after, not impact.restitution_tangential"),
            "{e}"
        );
        assert!(test4_suite("", SPIN_CHECK).1.is_ok());
    }

    /// `set` creates the tables the case lacks, and is applied before the sweep, so each
    /// point of the sweep runs under the model set.
    #[test]
    fn set_runs_the_case_under_a_key_it_does_not_give() {
        let sweep = format!("set = {{ \"contact.tangential.model\" = \"mindlin_deresiewicz\" }}\nsweep = {{ key = \"particles.0.spheres.0.velocity\", {VELOCITIES}, at = [5, 10] }}");
        let (dir, suite) = test4_suite(&sweep, SPIN_CHECK);
        let suite = suite.unwrap();
        let doc = suite.case_doc(0).unwrap();
        assert_eq!(
            doc["contact"]["tangential"]["model"].as_str(),
            Some("mindlin_deresiewicz")
        );
        assert_eq!(doc["contact"]["law"].as_str(), Some("hertz"));
        let plan = super::super::execute::Plan::initial(&suite);
        let variants = super::super::execute::variants(&suite, dir.path(), &plan).unwrap();
        assert_eq!(variants.len(), 2);
        let nested = "set = { contact.tangential.model = \"mindlin_rescale\" }";
        let suite = test4_suite(nested, SPIN_CHECK).1.unwrap();
        assert_eq!(
            set_paths(&suite.file.entries[0].set),
            vec![(
                "contact.tangential.model".to_string(),
                toml::Value::String("mindlin_rescale".into())
            )]
        );
    }

    /// A `set` path through a missing array element or a value that is not a table, or a
    /// value the case file refuses, is an error naming the suite file and the entry's key.
    #[test]
    fn set_refuses_paths_and_values_the_case_cannot_take() {
        for (set, key, says) in [
            (
                "\"particles.3.radius\" = 1.0",
                "entry[0].set.\"particles.3.radius\"",
                "particles is an array of 1: it has no element \"3\"",
            ),
            (
                "\"contact.law.kind\" = 1.0",
                "entry[0].set.\"contact.law.kind\"",
                "contact.law is a string, not a table",
            ),
            (
                "\"contact.tangential.model\" = \"mindlin\"",
                "entry[0].set",
                "chung_ooi_test4.toml with these keys set is refused",
            ),
            (
                "\"contact.tangentail.model\" = \"history\"",
                "entry[0].set",
                "with these keys set is refused",
            ),
        ] {
            let (dir, suite) = test4_suite(&format!("set = {{ {set} }}"), SPIN_CHECK);
            let e = suite.unwrap_err().to_string();
            let file = dir.path().join("suite.toml").display().to_string();
            assert!(
                e.contains(&file) && e.contains(key) && e.contains(says),
                "{e}"
            );
        }
    }

    #[test]
    fn set_key_walks_tables_and_arrays() {
        let mut doc: toml::Value =
            toml::from_str("[[interaction]]\nrestitution = 0.5\n[simulation]\ndt = 1.0\n").unwrap();
        set_key(
            &mut doc,
            "interaction.0.restitution",
            toml::Value::Float(0.9),
        )
        .unwrap();
        assert_eq!(doc["interaction"][0]["restitution"].as_float(), Some(0.9));
        let e = set_key(
            &mut doc,
            "interaction.1.restitution",
            toml::Value::Float(0.9),
        )
        .unwrap_err();
        assert!(e.contains("interaction.1"), "{e}");
        assert!(set_key(&mut doc, "simulation.dtt", toml::Value::Float(1.0)).is_err());
    }
}
