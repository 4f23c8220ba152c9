//! The four engines as the harness sees them: whether each is installed, and one call that runs
//! a case in it and gives back the common trajectory.

use serde::{Deserialize, Serialize};

use crate::case::Case;
use crate::engine::external::{self, Outcome, Translator};
use crate::engine::lammps::{self, Lammps};
use crate::engine::liggghts::{self, Liggghts};
use crate::engine::native;
use crate::engine::yade::{self, Yade};
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

/// An engine.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[serde(rename_all = "snake_case")]
pub enum Engine {
    /// demx's own solver.
    Native,
    /// LIGGGHTS 3.8 (Debian's `liggghts`).
    Liggghts,
    /// YADE 2023.02 (Debian's `yade`).
    Yade,
    /// LAMMPS 29 Sep 2021 with GRANULAR (Debian's `lammps`, binary `lmp`).
    Lammps,
}

/// What a finished run gives the harness.
pub struct EngineRun {
    /// The common trajectory.
    pub traj: Trajectory,
    /// The engine's own statistics (wall time, steps, …), for reports.
    pub stats: serde_json::Value,
    /// Why this run, though it ran, cannot be compared (YADE's shared facet edges, …).
    pub not_comparable: Vec<String>,
}

/// How an engine run ended, when it did not give a trajectory.
pub enum Refusal {
    /// The engine cannot express the case's physics (its translator's reasons).
    NotComparable(String),
    /// The run failed.
    Failed(String),
}

impl Engine {
    /// All engines, in report order.
    pub const ALL: [Engine; 4] = [
        Engine::Native,
        Engine::Liggghts,
        Engine::Yade,
        Engine::Lammps,
    ];

    /// The name used in suites, on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            Engine::Native => "native",
            Engine::Liggghts => "liggghts",
            Engine::Yade => "yade",
            Engine::Lammps => "lammps",
        }
    }

    /// Parses a name from the command line.
    pub fn parse(s: &str) -> Option<Engine> {
        Engine::ALL.into_iter().find(|e| e.name() == s)
    }

    /// `Err(reason)` when the engine is not installed, naming the Debian package.
    pub fn available(self) -> std::result::Result<(), String> {
        match self {
            Engine::Native => Ok(()),
            Engine::Liggghts if Liggghts.available() => Ok(()),
            Engine::Liggghts => {
                Err("`liggghts` is not on PATH: install it with `apt-get install liggghts`".into())
            }
            Engine::Yade if Yade.available() => Ok(()),
            Engine::Yade => {
                Err("`yade` is not on PATH: install it with `apt-get install yade`".into())
            }
            Engine::Lammps if Lammps.available() => Ok(()),
            Engine::Lammps => {
                Err("`lmp` is not on PATH: install it with `apt-get install lammps`".into())
            }
        }
    }

    /// Runs a case (already settled: every engine starts from the same particles) in `folder`.
    /// `threads` is for the native engine; LIGGGHTS and LAMMPS run on one rank and YADE on one
    /// thread.
    pub fn run(
        self,
        case: &Case,
        folder: &RunFolder,
        threads: usize,
        time_limit: std::time::Duration,
    ) -> std::result::Result<EngineRun, Refusal> {
        let to_json = |v: std::result::Result<serde_json::Value, serde_json::Error>| {
            v.unwrap_or_else(|e| serde_json::Value::String(e.to_string()))
        };
        match self {
            Engine::Native => native::run(case, folder, threads)
                .map(|(traj, stats)| EngineRun {
                    traj,
                    stats: to_json(serde_json::to_value(stats)),
                    not_comparable: Vec::new(),
                })
                .map_err(|e| Refusal::Failed(e.to_string())),
            Engine::Liggghts => {
                let runner = liggghts::Runner {
                    timeout: time_limit,
                    ..liggghts::Runner::default()
                };
                external_run(&Liggghts, case, folder, &runner, |traj, stats| EngineRun {
                    traj,
                    stats: to_json(serde_json::to_value(stats)),
                    not_comparable: Vec::new(),
                })
            }
            Engine::Lammps => {
                let runner = liggghts::Runner {
                    timeout: time_limit,
                    ..lammps::runner()
                };
                external_run(&Lammps, case, folder, &runner, |traj, stats| EngineRun {
                    traj,
                    stats: to_json(serde_json::to_value(stats)),
                    not_comparable: Vec::new(),
                })
            }
            Engine::Yade => {
                let runner = yade::Runner {
                    timeout: time_limit,
                    ..yade::Runner::default()
                };
                external_run(&Yade, case, folder, &runner, |traj, report| EngineRun {
                    traj,
                    not_comparable: report.not_comparable.clone(),
                    stats: to_json(serde_json::to_value(report)),
                })
            }
        }
    }
}

/// A run of an external engine as the harness scores it: the translator's explicit list of what
/// the engine cannot express is a difference of physics (not comparable, never a pass); any
/// error is a failed run.
fn external_run<T: Translator>(
    t: &T,
    case: &Case,
    folder: &RunFolder,
    runner: &T::Runner,
    ran: impl FnOnce(Trajectory, T::Report) -> EngineRun,
) -> std::result::Result<EngineRun, Refusal> {
    match external::run(t, case, folder, runner) {
        Ok(Outcome::Ran(traj, report)) => Ok(ran(*traj, report)),
        Ok(Outcome::Unsupported(u)) => Err(Refusal::NotComparable(
            u.iter()
                .map(|u| u.to_string())
                .collect::<Vec<_>>()
                .join("; "),
        )),
        Err(e) => Err(Refusal::Failed(e.to_string())),
    }
}
