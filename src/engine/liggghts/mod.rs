//! The LIGGGHTS 3.8 engine: write an equivalent deck ([`deck`]), run Debian's `liggghts` on it
//! ([`runner`]), read its dumps back into the common trajectory ([`reader`]).
//!
//! What the deck says, and why (docs/engines.md has the measurements behind it):
//!
//! - linear law → `model hooke/stiffness tangential history absolute_damping on`, with per type
//!   pair `kn`, `kt`, `gamman_abs`, `gammat_abs` taken from the resolved pair table (LIGGGHTS:
//!   F_n = k_n δ − γ_n v_n, F_t = −k_t ξ − γ_t v_t while sticking);
//! - Hertz law → `model hertz tangential history` with per-type `youngsModulus`,
//!   `poissonsRatio` and per-pair `coefficientRestitution` (LIGGGHTS derives E*, G*, β itself
//!   with the same formulas as `physics::conversions`);
//! - `limitForce on` when the case forbids attraction;
//! - the Coulomb limit on the spring alone and the contact point at r − δ/2 are LIGGGHTS' only
//!   rules: a case asking for anything else is refused, as is the Euler integrator;
//! - axis-aligned fixed planes and cylinders → `wall/gran … primitive`; everything else → an STL
//!   demx writes (`mesh/surface`, `move/mesh linear|rotate`).
//!
//! A run goes into `RUN/liggghts/` (deck, data, STL, dumps, `liggghts.log`); the trajectory
//! feeds the same metrics as a native run.

pub mod deck;
pub mod reader;
pub mod runner;
pub mod translator;

use crate::case::Case;
use crate::engine::external::{self, Inputs as _};
use crate::error::Result;
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

pub use runner::{Finished, Runner};
pub use translator::{Liggghts, CAPABILITIES};

/// The folder inside the run folder that holds LIGGGHTS' files.
pub const SUBDIR: &str = "liggghts";

/// The file that stands for a deck the generator refuses to write (its reasons).
pub const UNSUPPORTED: &str = "UNSUPPORTED.txt";

/// Generates the deck of `case` into `dir` (for `demx gen liggghts`).
pub fn generate(case: &Case, dir: &std::path::Path) -> Result<deck::Deck> {
    let d = deck::generate(case)?;
    d.write_to(dir)?;
    Ok(d)
}

/// Runs a case in LIGGGHTS: settles its particles natively first when the case asks (so both
/// engines start from the same packing), writes the deck into `RUN/liggghts/`, runs it and reads
/// the trajectory back ([`external::run`]); a case LIGGGHTS cannot express is an input error.
pub fn run(case: &Case, folder: &RunFolder, runner: &Runner) -> Result<(Trajectory, Finished)> {
    external::run(&Liggghts, case, folder, runner)?.or_error(case)
}

/// Writes `inputs/NAME/` for every `cases/NAME.toml` (what `demx gen --check` expects).
pub fn write_inputs(cases: &std::path::Path, inputs: &std::path::Path) -> Result<()> {
    external::committed::write(&Liggghts, cases, inputs)
}

/// Compares `inputs/NAME/` with what the generator writes for every `cases/NAME.toml`; returns
/// one line per difference (empty: all match).
pub fn check_inputs(cases: &std::path::Path, inputs: &std::path::Path) -> Result<Vec<String>> {
    external::committed::check(&Liggghts, cases, inputs)
}
