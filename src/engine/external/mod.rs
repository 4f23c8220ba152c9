//! The translator layer for external engines: what every engine demx drives through its own
//! input files (LIGGGHTS, YADE) implements ([`Translator`]), and what is written once for all of
//! them: the expressibility check over each engine's [`Capabilities`] table, the committed
//! inputs `demx gen --check/--update` compares and writes ([`committed`]), and a run in a run
//! folder ([`run`]). Adding an engine is one folder under `src/engine/` implementing the trait.

pub mod capabilities;
pub mod committed;
pub mod run;

use std::path::Path;

use crate::case::Case;
use crate::error::{Error, Result};
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

pub use capabilities::{expressible, Capabilities, Support, Unsupported, EXACT_SURFACES_AS_MESH};
pub use run::{run, time, Outcome};

/// What a translation's inputs are for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Purpose {
    /// A run whose results are read back and compared: the dumps, probes, wall loads and series
    /// the reader needs (the committed inputs are these).
    #[default]
    Full,
    /// `demx bench`'s timing: the same physics (particles, walls, contact parameters, time
    /// step, neighbour settings, integration), nothing computed or written inside the timed
    /// run but a progress line every tenth of it (which the heartbeat reads), and the final
    /// state written after it, outside the engine's loop time.
    Timing,
}

/// The files one translation writes (a deck or a script with its data and STL files), all plain
/// names in one folder, the engine's main input first.
pub trait Inputs {
    /// The files and their contents.
    fn files(&self) -> &[(String, Vec<u8>)];

    /// Why a run of these inputs, though the engine can do it, cannot be compared with the other
    /// engines (a known artefact predicted from the case); empty when it can.
    fn not_comparable(&self) -> &[String] {
        &[]
    }

    /// Writes the files into `dir` (created if needed).
    fn write_to(&self, dir: &Path) -> Result<()> {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        for (name, bytes) in self.files() {
            let p = dir.join(name);
            std::fs::write(&p, bytes).map_err(|e| Error::io(&p, e))?;
        }
        Ok(())
    }
}

/// An external engine as demx drives it: a capability table, a writer of its inputs, a runner
/// and a reader of its outputs into the common trajectory.
pub trait Translator {
    /// What the writer produces.
    type Inputs: Inputs;
    /// How to start the engine (binary, time limit, ranks).
    type Runner;
    /// What the runner reports of the process.
    type Finished;
    /// What the reader measures beside the trajectory.
    type Measured;
    /// What a finished run reports (into `metrics.json`).
    type Report;

    /// The engine's name in logs and messages (`LIGGGHTS`).
    const NAME: &'static str;
    /// The folder inside a run folder that holds the engine's files.
    const SUBDIR: &'static str;
    /// The committed folder of every verification case's inputs (`liggghts_inputs`).
    const COMMITTED: &'static str;
    /// The engine's own log inside [`Translator::SUBDIR`], whose tail a failed read shows.
    const LOG: &'static str;
    /// The output files a run writes into [`Translator::SUBDIR`] (removed before a run, so an
    /// earlier run's cannot pass for this one's).
    const OUTPUTS: &'static [&'static str];
    /// The file of the committed inputs that stands for a case the engine cannot express, or
    /// whose run would not be comparable; it lists the reasons, one a line.
    const REFUSAL_FILE: &'static str;
    /// What each line of [`Translator::REFUSAL_FILE`] starts with.
    const REFUSAL_PREFIX: &'static str;

    /// What the engine can express.
    fn capabilities(&self) -> &'static Capabilities;

    /// Whether the engine's binary is on PATH.
    fn available(&self) -> bool;

    /// Every feature of `case` the engine cannot express: the table's check, plus what only the
    /// engine's own translation of the case's numbers can tell.
    fn unsupported(&self, case: &Case) -> Vec<Unsupported> {
        expressible(self.capabilities(), case)
    }

    /// The inputs of an expressible case for `purpose`, for `runner` (`None`: the committed
    /// inputs' settings).
    fn generate(
        &self,
        case: &Case,
        runner: Option<&Self::Runner>,
        purpose: Purpose,
    ) -> Result<Self::Inputs>;

    /// Logs what a run of `inputs` is about to do.
    fn log_start(
        &self,
        case: &Case,
        inputs: &Self::Inputs,
        runner: &Self::Runner,
        folder: &RunFolder,
    );

    /// Runs the engine on `inputs` in `dir`, reporting progress through `heartbeat`.
    fn launch(
        &self,
        dir: &Path,
        runner: &Self::Runner,
        heartbeat: &crate::engine::process::Heartbeat,
    ) -> Result<Self::Finished>;

    /// Logs how the process ended.
    fn log_finished(&self, finished: &Self::Finished, folder: &RunFolder);

    /// Reads the engine's outputs in `dir` back into the common trajectory.
    fn read(
        &self,
        case: &Case,
        inputs: &Self::Inputs,
        dir: &Path,
    ) -> Result<(Trajectory, Self::Measured)>;

    /// Step numbers in the engine's log, for the progress reports.
    fn step_of(line: &str) -> Option<u64>;

    /// The report of a finished run, from the inputs, the process and what the reader measured.
    fn report(
        &self,
        inputs: Self::Inputs,
        finished: Self::Finished,
        measured: Self::Measured,
        folder: &RunFolder,
    ) -> Self::Report;
}
