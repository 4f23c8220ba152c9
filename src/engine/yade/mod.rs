//! The YADE 2023.02 engine: write an equivalent script and its data ([`script`]), run Debian's
//! `yade` on it ([`runner`]), read its CSV output back into the common trajectory ([`reader`]).
//!
//! What the script says, and why (docs/engines.md has the measurements behind it):
//!
//! - linear law → `ViscElMat` with explicit `kn`, `ks`, `cn`, `cs` (never the tc/en mode, which
//!   gives a wall the sphere's mass), per-material values solved so that YADE's series
//!   combination x₁x₂/(x₁+x₂) gives each pair's resolved value (2× for equal materials), and
//!   `frictionAngle` = atan(μ) (never YADE's default 0.5 rad);
//! - Hertz law → `FrictMat` + `Ip2_FrictMat_FrictMat_MindlinPhys` + `Law2_ScGeom_MindlinPhys_Mindlin`,
//!   the particles' E and ν as given, the walls' E and ν solved so that YADE's facet contact
//!   radius 2r/3 still gives native's stiffness (R* = r), and per-pair `betan = betas = −√(5/6)β`
//!   for LIGGGHTS' damping ([`materials`]);
//! - YADE always clips the normal force at zero: a case with `attraction = true` is refused as
//!   not comparable, with the reason (`demx gen --update` writes it to `NOT_COMPARABLE.txt`);
//! - both laws cap the shear spring alone (LIGGGHTS' rule) and facets put the contact point at
//!   r − δ/2: a case asking for `coulomb_limit = "total"` or `lever_arm = "radius"` is refused.
//!   Planes therefore become one large facet (not `utils.wall`, whose lever arm is r − δ and whose
//!   Hertz radius r/2 a wall modulus can compensate only up to 2.41× the particles' E/(1−ν²),
//!   against 4.45× for a facet's 2r/3; and not two triangles, whose shared diagonal YADE would
//!   count twice); meshes and cylinders become
//!   facets from the STL demx writes, moved by `TranslationEngine` / `RotationEngine`;
//! - the Euler integrator is not written (refused);
//! - a wall with `remove_at` is built only if it is there at the first step, and erased between
//!   two steps as native drops it;
//! - `NewtonIntegrator(damping=0)`, the case's gravity and fixed `O.dt`; the initial velocities
//!   are shifted by −g Δt/2 because YADE's leapfrog takes them as v(−Δt/2);
//! - recording by a `PyRunner` before `NewtonIntegrator` (see [`script`]'s header text for why it
//!   is not first), full-precision CSV.
//!
//! A run goes into `RUN/yade/` (script, data, STL, CSV, `yade.log`); the trajectory feeds the
//! same metrics as a native run, and `metrics.json` lists the script's caveats.

pub mod materials;
pub mod reader;
pub mod runner;
pub mod script;
pub mod translator;

use crate::case::Case;
use crate::engine::external::{self, Inputs as _};
use crate::error::Result;
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

pub use runner::{Finished, Runner};
pub use translator::{Yade, CAPABILITIES};

/// The folder inside the run folder that holds YADE's files.
pub const SUBDIR: &str = "yade";

/// The file that stands for a script the generator refuses to write, or whose run would not be
/// comparable (the reasons).
pub const NOT_COMPARABLE: &str = "NOT_COMPARABLE.txt";

/// Generates the script of `case` into `dir` (for `demx gen yade`).
pub fn generate(case: &Case, dir: &std::path::Path) -> Result<script::Script> {
    let s = script::generate(case)?;
    s.write_to(dir)?;
    Ok(s)
}

/// What a YADE run reports (the runner's numbers and the script's caveats).
#[derive(Clone, Debug, serde::Serialize)]
pub struct RunReport {
    /// The process.
    #[serde(flatten)]
    pub finished: Finished,
    /// Where the comparison with the other engines needs care.
    pub caveats: Vec<String>,
    /// Why this run is not comparable with the other engines (empty: it is).
    pub not_comparable: Vec<String>,
    /// Per wall, the spheres YADE gave more than one contact with one surface.
    pub doubled_contacts: Vec<reader::DoubledContacts>,
}

/// Runs a case in YADE: settles its particles natively first when the case asks, writes the
/// script into `RUN/yade/`, runs it and reads the trajectory back ([`external::run`]); a case
/// YADE cannot express is an input error.
pub fn run(case: &Case, folder: &RunFolder, runner: &Runner) -> Result<(Trajectory, RunReport)> {
    external::run(&Yade, case, folder, runner)?.or_error(case)
}

/// Writes `scripts/NAME/` for every `cases/NAME.toml` (what `demx gen --check` expects).
pub fn write_inputs(cases: &std::path::Path, scripts: &std::path::Path) -> Result<()> {
    external::committed::write(&Yade, cases, scripts)
}

/// Compares `scripts/NAME/` with what the generator writes for every `cases/NAME.toml`; one
/// line per difference (empty: all match).
pub fn check_inputs(cases: &std::path::Path, scripts: &std::path::Path) -> Result<Vec<String>> {
    external::committed::check(&Yade, cases, scripts)
}
