//! LAMMPS (Debian's `lammps`, 29 Sep 2021 update 2, GRANULAR package) as an engine: write an
//! equivalent deck ([`deck`]), run `lmp` on it (the LAMMPS-family runner of
//! [`crate::engine::liggghts::runner`]), read its dumps back into the common trajectory (the
//! LIGGGHTS reader: the two codes write the same dump and print files).
//!
//! A run goes into `RUN/lammps/` (deck, data, dumps, `lammps.log`); the trajectory feeds the
//! same metrics as a native run. docs/engines.md ("LAMMPS") says what the deck says and why, and
//! what LAMMPS refuses ([`CAPABILITIES`] and [`translator::refusals`]).

pub mod deck;
pub mod translator;

use crate::case::Case;
use crate::engine::external::{self, Inputs as _};
use crate::engine::liggghts::runner::{Code, Finished, Runner};
use crate::error::Result;
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

pub use translator::{Lammps, CAPABILITIES};

/// The folder inside the run folder that holds LAMMPS' files.
pub const SUBDIR: &str = "lammps";

/// The file that stands for a deck the generator refuses to write (its reasons).
pub const UNSUPPORTED: &str = "UNSUPPORTED.txt";

/// The log LAMMPS' screen output goes to, in the run folder.
pub const LOG: &str = "lammps.log";

/// LAMMPS as the runner starts it: `lmp -log none -in in.lammps`, its screen output (which
/// holds everything its own log would) into [`LOG`]. `-screen none` would leave demx nothing
/// to follow the run by.
pub const CODE: Code = Code {
    name: "LAMMPS",
    install: "Install LAMMPS (Debian/Ubuntu package `lammps`: apt-get install lammps)",
    log: LOG,
    args: &["-log", "none"],
};

/// How to start LAMMPS by default: `lmp` on PATH, one rank, an hour's limit.
pub fn runner() -> Runner {
    Runner {
        binary: "lmp".into(),
        ..Runner::default()
    }
}

/// Whether `lmp` can be found on PATH.
pub fn available() -> bool {
    crate::engine::process::on_path("lmp")
}

/// Generates the deck of `case` into `dir` (for `demx gen lammps`).
pub fn generate(case: &Case, dir: &std::path::Path) -> Result<deck::Deck> {
    let d = deck::generate(case)?;
    d.write_to(dir)?;
    Ok(d)
}

/// Runs a case in LAMMPS ([`external::run`]); a case LAMMPS cannot express is an input error.
pub fn run(case: &Case, folder: &RunFolder, runner: &Runner) -> Result<(Trajectory, Finished)> {
    external::run(&Lammps, case, folder, runner)?.or_error(case)
}

/// Writes `inputs/NAME/` for every `cases/NAME.toml` (what `demx gen --check` expects).
pub fn write_inputs(cases: &std::path::Path, inputs: &std::path::Path) -> Result<()> {
    external::committed::write(&Lammps, cases, inputs)
}

/// Compares `inputs/NAME/` with what the generator writes for every `cases/NAME.toml`; one line
/// per difference (empty: all match).
pub fn check_inputs(cases: &std::path::Path, inputs: &std::path::Path) -> Result<Vec<String>> {
    external::committed::check(&Lammps, cases, inputs)
}
