//! A run of an external engine in a run folder, the same steps for every engine: settle
//! natively (so every engine starts from the same packing), refuse what the engine cannot
//! express, write the inputs into `RUN/ENGINE/`, remove stale outputs, run with progress
//! reports, read the outputs back and write the same series, snapshots and VTK files as a
//! native run folder. A timing of `demx bench` ([`time`]) writes the engine's timing inputs
//! instead, launches them the same way, and reads nothing back.

use crate::case::Case;
use crate::error::{Error, Result};
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

use super::{Inputs, Purpose, Translator, Unsupported};

/// How a run of an external engine ended, when it did not fail.
pub enum Outcome<R> {
    /// It ran: the trajectory (boxed, so that an outcome is as small as a refusal) and the
    /// engine's report.
    Ran(Box<Trajectory>, R),
    /// The engine cannot express the case (after native settling): nothing was run.
    Unsupported(Vec<Unsupported>),
}

impl<R> Outcome<R> {
    /// The run, or the first refusal as the input error a command reports.
    pub fn or_error(self, case: &Case) -> Result<(Trajectory, R)> {
        match self {
            Outcome::Ran(traj, report) => Ok((*traj, report)),
            Outcome::Unsupported(u) => Err(u
                .into_iter()
                .next()
                .expect("a refusal lists at least one feature")
                .into_error(case)),
        }
    }
}

/// Runs `case` in the engine of `t` into `folder`.
pub fn run<T: Translator>(
    t: &T,
    case: &Case,
    folder: &RunFolder,
    runner: &T::Runner,
) -> Result<Outcome<T::Report>> {
    folder.write("case.toml", case.source.as_bytes())?;
    // What the engine cannot express does not depend on where settling leaves the particles:
    // refuse before spending a native settle on a run that will not happen.
    let mut unsettled = case.clone();
    unsettled.settle = None;
    let unsupported = t.unsupported(&unsettled);
    if !unsupported.is_empty() {
        return Ok(Outcome::Unsupported(unsupported));
    }
    drop(unsettled);
    let mut case = crate::engine::native::settle(case, folder)?;
    case.settle = None;
    let (inputs, finished) = launch(t, &case, folder, runner, Purpose::Full)?;
    let dir = folder.dir.join(T::SUBDIR);
    let (traj, measured) = t.read(&case, &inputs, &dir).map_err(|e| {
        let log = dir.join(T::LOG);
        Error::Run(format!(
            "{} ended without an error, but its output cannot be read: {}; last lines of \
             {}:\n{}",
            T::NAME,
            crate::engine::process::reason(&e),
            log.display(),
            crate::engine::process::tail(&log, 20)
        ))
    })?;
    // The same series, snapshots and VTK files as a native run folder, from what was read.
    crate::engine::outputs::write_trajectory(&case, folder, &traj)?;
    let report = t.report(inputs, finished, measured, folder);
    Ok(Outcome::Ran(Box::new(traj), report))
}

/// Times `case` in the engine of `t` in `folder` (`demx bench`): the engine's timing inputs
/// ([`Purpose::Timing`]) written into `RUN/ENGINE/` and run with progress reports; nothing is
/// read back, since they write nothing but the final state, and the engine's report of the
/// process (its loop time, the steps it logged, its memory) is the result. `case` must start
/// from its settled packing already: bench settles once for every engine, so that all of them
/// step the identical particles. A case the engine cannot express is an input error.
pub fn time<T: Translator>(
    t: &T,
    case: &Case,
    folder: &RunFolder,
    runner: &T::Runner,
) -> Result<T::Finished> {
    if case.settle.is_some() {
        return Err(Error::Run(format!(
            "{}: a timing starts from a settled packing, but the case asks to settle",
            T::NAME
        )));
    }
    if let Some(u) = t.unsupported(case).into_iter().next() {
        return Err(u.into_error(case));
    }
    folder.write("case.toml", case.source.as_bytes())?;
    launch(t, case, folder, runner, Purpose::Timing).map(|(_, finished)| finished)
}

/// Writes the inputs for `purpose` into `RUN/ENGINE/`, removes stale outputs and runs the
/// engine with progress reports: the inputs and the engine's report of the process.
fn launch<T: Translator>(
    t: &T,
    case: &Case,
    folder: &RunFolder,
    runner: &T::Runner,
    purpose: Purpose,
) -> Result<(T::Inputs, T::Finished)> {
    let dir = folder.dir.join(T::SUBDIR);
    let inputs = t.generate(case, Some(runner), purpose)?;
    inputs.write_to(&dir)?;
    t.log_start(case, &inputs, runner, folder);
    // Outputs of an earlier run in this folder must not pass for this run's, should the engine
    // end without writing its own.
    for f in T::OUTPUTS {
        crate::engine::process::remove_stale(&dir.join(f))?;
    }
    let heartbeat = crate::engine::process::Heartbeat {
        engine: T::NAME,
        log: dir.join(T::LOG),
        step_of: T::step_of,
        steps: case.steps,
        folder,
        every: crate::engine::process::BEAT,
    };
    let finished = t.launch(&dir, runner, &heartbeat)?;
    t.log_finished(&finished, folder);
    Ok((inputs, finished))
}
