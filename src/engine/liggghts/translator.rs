//! LIGGGHTS 3.8 as a [`Translator`]: its capability table, and the deck writer, runner and
//! reader of this folder behind the shared run and committed-input plumbing
//! ([`crate::engine::external`]).

use std::path::Path;

use crate::case::Case;
use crate::engine::external::{self, Capabilities, Purpose, Support, Translator, Unsupported};
use crate::error::Result;
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

use super::deck::{self, Deck};
use super::runner::{self, Finished, Runner};

/// What a LIGGGHTS 3.8 deck can say (docs/engines.md has the measurements behind each row).
pub const CAPABILITIES: Capabilities = Capabilities {
    engine: "LIGGGHTS 3.8",
    gas: Support::Refused("a gas phase (demx's [gas] runs natively only)"),
    attraction: Support::Expressed,
    euler: Support::Refused(
        "the `euler` integrator (its `fix nve/sphere` is velocity Verlet): use integrator = \"velocity_verlet\"",
    ),
    coulomb_total: Support::Refused(
        "a Coulomb limit on the total tangential force (its `tangential history` caps the spring alone): use coulomb_limit = \"spring\"",
    ),
    lever_arm_radius: Support::Refused(
        "the lever arm r (it puts the contact point in the middle of the overlap): use lever_arm = \"overlap_midpoint\" and no wall_lever_arm",
    ),
    settle: Support::Refused(
        "demx's settling stage in the deck: `demx run --engine liggghts` settles natively first; for a deck, save the packing with `demx pack` and load it with kind = \"file\"",
    ),
    no_particles: Support::Refused("a case without particles"),
    exact_surfaces: external::EXACT_SURFACES_AS_MESH,
    mindlin_rescale: LOADING_HISTORY,
    mindlin_deresiewicz: LOADING_HISTORY,
    hertz_restitution_above: Some((0.05, "model hertz needs 0.05 < e ≤ 1")),
};

/// The refusal of a tangential model with a loading history.
const LOADING_HISTORY: Support = Support::Refused(
    "a tangential model with a loading history (`model hertz` has one, `tangential history`: the total spring at 8G*a): use tangential = { model = \"history\" }",
);

/// The LIGGGHTS engine.
pub struct Liggghts;

impl external::Inputs for Deck {
    fn files(&self) -> &[(String, Vec<u8>)] {
        &self.files
    }
}

impl Translator for Liggghts {
    type Inputs = Deck;
    type Runner = Runner;
    type Finished = Finished;
    type Measured = ();
    type Report = Finished;

    const NAME: &'static str = "LIGGGHTS";
    const SUBDIR: &'static str = super::SUBDIR;
    const COMMITTED: &'static str = "liggghts_inputs";
    const LOG: &'static str = runner::LOG;
    const OUTPUTS: &'static [&'static str] = &[
        deck::PARTICLE_DUMP,
        deck::LAST_DUMP,
        deck::PROBE_DUMP,
        deck::LOADS,
        deck::FINAL_DUMP,
    ];
    const REFUSAL_FILE: &'static str = super::UNSUPPORTED;
    const REFUSAL_PREFIX: &'static str = "";

    fn capabilities(&self) -> &'static Capabilities {
        &CAPABILITIES
    }

    fn available(&self) -> bool {
        runner::available()
    }

    fn unsupported(&self, case: &Case) -> Vec<Unsupported> {
        let mut out = external::expressible(&CAPABILITIES, case);
        if out.is_empty() {
            out.extend(deck::untouchable(case, &deck::Layout::of(case)));
        }
        out
    }

    fn generate(&self, case: &Case, runner: Option<&Runner>, purpose: Purpose) -> Result<Deck> {
        deck::generate_for(case, runner.map_or(1, |r| r.ranks), purpose)
    }

    fn log_start(&self, case: &Case, _: &Deck, runner: &Runner, folder: &RunFolder) {
        folder.log(&format!(
            "LIGGGHTS: {} steps of {:e} s on {} MPI rank(s), deck {}",
            case.steps,
            case.dt,
            runner.ranks.max(1),
            folder.dir.join(super::SUBDIR).join(deck::DECK).display()
        ));
    }

    fn launch(
        &self,
        dir: &Path,
        runner: &Runner,
        heartbeat: &crate::engine::process::Heartbeat,
    ) -> Result<Finished> {
        runner.run(dir, deck::DECK, Some(heartbeat))
    }

    fn log_finished(&self, finished: &Finished, folder: &RunFolder) {
        runner::log_finished(Self::NAME, finished, folder);
    }

    fn read(&self, case: &Case, inputs: &Deck, dir: &Path) -> Result<(Trajectory, ())> {
        Ok((super::reader::read(case, &inputs.layout, dir)?, ()))
    }

    fn step_of(line: &str) -> Option<u64> {
        runner::step_of(line)
    }

    fn report(&self, _: Deck, finished: Finished, _: (), _: &RunFolder) -> Finished {
        finished
    }
}
