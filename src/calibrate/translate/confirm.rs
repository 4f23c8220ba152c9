//! `demx calibrate --from-targets FILE --confirm`: every pair's normal impact (sphere on plane
//! for a wall pair, head-on spheres for a particle pair; [`super::impact_case_text`]) with the
//! translated parameters, run natively and in the real LIGGGHTS, YADE and LAMMPS through demx's
//! engines,
//! measured by the one metrics code (`metrics::impact`), against the targets: e within 1e-3
//! (docs/verification.md §1 test 3 and §2: what the clipped law supports at Δt = t_c/2000) and t_c
//! within 1 % (§1). An engine that is not installed is reported as skipped with its package; a
//! pair YADE cannot express, with the reason — neither is a pass.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::{law_name, LawResult, PairResult, Translation};
use crate::case::Case;
use crate::engine::{lammps, liggghts, native, yade};
use crate::error::{Error, Result};
use crate::metrics::impact;
use crate::run_folder::RunFolder;

/// Largest |e_measured − e_target|.
pub const RESTITUTION_TOLERANCE: f64 = 1e-3;
/// Largest |t_measured/t_target − 1|.
pub const CONTACT_TIME_TOLERANCE: f64 = 1e-2;

/// The engines a confirmation runs.
pub const ENGINES: [&str; 4] = ["native", "liggghts", "yade", "lammps"];

/// How one engine did on one pair.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Both within tolerance.
    Pass,
    /// Outside a tolerance, or the run failed (the reason).
    Fail(String),
    /// The engine is not installed (the reason names the package).
    Skipped(String),
    /// The engine cannot express the pair (the reason).
    NotExpressible(String),
}

/// One engine's run of one pair.
#[derive(Clone, Debug, Serialize)]
pub struct Check {
    /// The law.
    pub law: String,
    /// The pair.
    pub pair: String,
    /// The engine.
    pub engine: String,
    /// Target rebound.
    pub restitution_target: f64,
    /// Measured rebound (NaN when not run).
    pub restitution: f64,
    /// Target contact time, s: linear, the given collision_time (else k_n's); Hertz, the one
    /// the materials' E, ν give at the impact speed.
    pub contact_time_target: f64,
    /// Measured, s.
    pub contact_time: f64,
    /// The verdict.
    pub status: Status,
    /// The run folder.
    pub run: PathBuf,
}

/// Options of a confirmation.
#[derive(Clone, Debug)]
pub struct Options {
    /// Wall-clock limit of one external run.
    pub time_limit: std::time::Duration,
    /// Engines to run (names of [`ENGINES`]).
    pub engines: Vec<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            time_limit: std::time::Duration::from_secs(600),
            engines: ENGINES.iter().map(|s| s.to_string()).collect(),
        }
    }
}

/// A folder name from a pair label (names are letters, digits, `-`, `_`, `.`).
fn folder_name(k: usize, p: &PairResult) -> String {
    let mut s = format!("{k:02}_");
    for c in p.label.chars() {
        s.push(
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            },
        );
    }
    s
}

/// The pair's impact under the contact rules LAMMPS fixes (docs/engines.md, "LAMMPS"): the
/// impact is normal, so neither the Coulomb rule nor the lever arm acts, but LAMMPS refuses the
/// LIGGGHTS rules the translation's case names wherever a pair has friction and a dashpot.
fn lammps_rules(case: &Case) -> Case {
    let mut case = case.clone();
    let contact = &mut case.file.contact;
    contact.coulomb_limit = crate::physics::contact::CoulombLimit::TotalLessDashpot;
    contact.lever_arm = crate::physics::contact::LeverArm::MidpointTorque;
    contact.wall_lever_arm = Some(crate::physics::contact::LeverArm::Radius);
    case
}

fn run_engine(
    engine: &str,
    case: &Case,
    dir: &Path,
    opts: &Options,
) -> Result<impact::ImpactMetrics> {
    let folder = RunFolder::create(dir, true)?;
    let traj = match engine {
        "native" => native::run(case, &folder, 1)?.0,
        "liggghts" => {
            let r = liggghts::Runner {
                timeout: opts.time_limit,
                ..liggghts::Runner::default()
            };
            liggghts::run(case, &folder, &r)?.0
        }
        "lammps" => {
            let r = liggghts::Runner {
                timeout: opts.time_limit,
                ..lammps::runner()
            };
            lammps::run(&lammps_rules(case), &folder, &r)?.0
        }
        _ => {
            let r = yade::Runner {
                timeout: opts.time_limit,
                ..yade::Runner::default()
            };
            yade::run(case, &folder, &r)?.0
        }
    };
    let m = impact::measure_case(case, &traj)
        .map_err(|e| Error::Run(format!("{engine}: impact metrics: {e}")))?
        .ok_or_else(|| Error::Run("the impact case has no analysis".into()))?;
    folder.write_json("metrics.json", &serde_json::json!({ "impact": m }))?;
    Ok(m)
}

/// Why an engine cannot run here: its executable is not installed.
fn missing(engine: &str) -> Option<&'static str> {
    match engine {
        "liggghts" if !liggghts::runner::available() => {
            Some("liggghts not installed (apt-get install liggghts)")
        }
        "yade" if !yade::runner::available() => Some("yade not installed (apt-get install yade)"),
        "lammps" if !lammps::available() => Some("lmp not installed (apt-get install lammps)"),
        _ => None,
    }
}

/// Records a run's measured impact in `check` and fails it where e or t_c is off its target by
/// more than the tolerance (or is NaN).
fn judge(check: &mut Check, m: &impact::ImpactMetrics) {
    let (e_t, t_t) = (check.restitution_target, check.contact_time_target);
    check.restitution = m.restitution_normal;
    check.contact_time = m.contact_time;
    let de = m.restitution_normal - e_t;
    let dt = m.contact_time / t_t - 1.0;
    let mut why = Vec::new();
    if de.is_nan() || de.abs() > RESTITUTION_TOLERANCE {
        why.push(format!(
            "e off by {de:+.2e} (tolerance {RESTITUTION_TOLERANCE:e})"
        ));
    }
    if dt.is_nan() || dt.abs() > CONTACT_TIME_TOLERANCE {
        why.push(format!("t_c off by {:+.3} % (tolerance 1 %)", 100.0 * dt));
    }
    if !why.is_empty() {
        check.status = Status::Fail(why.join("; "));
    }
}

fn confirm_pair(
    law: &LawResult,
    k: usize,
    p: &PairResult,
    dir: &Path,
    opts: &Options,
) -> Result<Vec<Check>> {
    let dir = dir.join(law_name(law.law)).join(folder_name(k, p));
    std::fs::create_dir_all(&dir).map_err(|e| Error::io(&dir, e))?;
    let path = dir.join("case.toml");
    crate::io::atomic::write_atomic(&path, |w| {
        std::io::Write::write_all(w, p.impact_case.as_bytes())
    })
    .map_err(|e| Error::io(&path, e))?;
    let case = Case::load(&path)?;
    let e_t = p.pair.target.restitution;
    // Linear: the given collision time (else the one k_n gives); Hertz: the one E, ν give at
    // the impact speed (the file's collision_time is the linear law's).
    let t_t = match law.law {
        crate::case::LawKind::Linear => p
            .pair
            .target
            .collision_time
            .unwrap_or(p.predicted.contact_time),
        crate::case::LawKind::Hertz => p.predicted.contact_time,
    };
    let mut out = Vec::new();
    for engine in &opts.engines {
        let run = dir.join(engine);
        let mut check = Check {
            law: law_name(law.law).into(),
            pair: p.label.clone(),
            engine: engine.clone(),
            restitution_target: e_t,
            restitution: f64::NAN,
            contact_time_target: t_t,
            contact_time: f64::NAN,
            status: Status::Pass,
            run: run.clone(),
        };
        if let Some(why) = missing(engine) {
            check.status = Status::Skipped(why.into());
        } else if let (true, Err(why)) = (engine == "yade", &p.yade) {
            check.status = Status::NotExpressible(why.clone());
        } else if let (true, Some(why)) = (
            engine == "lammps",
            lammps::translator::refusals(&lammps_rules(&case)).first(),
        ) {
            check.status = Status::NotExpressible(why.to_string());
        } else {
            match run_engine(engine, &case, &run, opts) {
                Ok(m) => judge(&mut check, &m),
                Err(e) => check.status = Status::Fail(e.to_string()),
            }
        }
        out.push(check);
    }
    Ok(out)
}

/// Runs every pair of every law in every engine into `dir/LAW/KK_PAIR/ENGINE/`.
pub fn confirm(tr: &Translation, dir: &Path, opts: &Options) -> Result<Vec<Check>> {
    let mut out = Vec::new();
    for law in &tr.laws {
        for (k, p) in law.pairs.iter().enumerate() {
            out.extend(confirm_pair(law, k, p, dir, opts)?);
        }
    }
    Ok(out)
}

/// The confirmation table.
pub fn markdown(checks: &[Check]) -> String {
    let mut s = String::from("| law | pair | engine | e target | e measured | Δe | t_c target (s) | t_c measured (s) | Δt_c | status |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for c in checks {
        let status = match &c.status {
            Status::Pass => "pass".to_string(),
            Status::Fail(w) => format!("FAIL: {w}"),
            Status::Skipped(w) => format!("skipped: {w}"),
            Status::NotExpressible(w) => format!("not expressible: {w}"),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {:.6} | {:+.2e} | {:.6e} | {:.6e} | {:+.3} % | {} |",
            c.law,
            c.pair,
            c.engine,
            c.restitution_target,
            c.restitution,
            c.restitution - c.restitution_target,
            c.contact_time_target,
            c.contact_time,
            100.0 * (c.contact_time / c.contact_time_target - 1.0),
            status
        );
    }
    s
}
