//! YADE 2023.02 as a [`Translator`]: its capability table, and the script writer, runner and
//! reader of this folder behind the shared run and committed-input plumbing
//! ([`crate::engine::external`]).

use std::path::Path;

use crate::case::Case;
use crate::engine::external::{self, Capabilities, Purpose, Support, Translator, Unsupported};
use crate::error::{Error, Result};
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

use super::reader::{self, DoubledContacts};
use super::runner::{self, Finished, Runner};
use super::script::{self, Script};
use super::RunReport;

/// What this writer's YADE 2023.02 script can say (docs/engines.md has the measurements behind
/// each row).
pub const CAPABILITIES: Capabilities = Capabilities {
    engine: "YADE 2023.02",
    gas: Support::Refused("a gas phase (demx's [gas] runs natively only)"),
    attraction: Support::Refused(
        "an attractive normal force: each of its contact laws (Law2_ScGeom_ViscElPhys_Basic, Law2_ScGeom_MindlinPhys_Mindlin) clips F_n at zero, so a case with attraction = true is not comparable (use attraction = false)",
    ),
    euler: Support::Refused(
        "the `euler` integrator (NewtonIntegrator is a leapfrog, equivalent to velocity Verlet): use integrator = \"velocity_verlet\"",
    ),
    coulomb_total: Support::Refused(
        "a Coulomb limit on the total tangential force (its ViscEl and Mindlin laws cap the shear spring alone): use coulomb_limit = \"spring\"",
    ),
    lever_arm_radius: Support::Refused(
        "the lever arm r (facets put the contact point in the middle of the overlap, r − δ/2, utils.wall on the plane, r − δ; neither is r): use lever_arm = \"overlap_midpoint\" and no wall_lever_arm",
    ),
    settle: Support::Refused(
        "demx's settling stage in the script: `demx run --engine yade` settles natively first; for a script, save the packing with `demx pack` and load it with kind = \"file\"",
    ),
    no_particles: Support::Refused("a case without particles"),
    exact_surfaces: external::EXACT_SURFACES_AS_MESH,
    mindlin_rescale: LOADING_HISTORY,
    mindlin_deresiewicz: LOADING_HISTORY,
    hertz_restitution_above: None,
};

/// The refusal of a tangential model with a loading history.
const LOADING_HISTORY: Support = Support::Refused(
    "a tangential model with a loading history (Law2_ScGeom_MindlinPhys_Mindlin's incremental spring is never rescaled, and Law2_ScGeom_MindlinPhys_MindlinDeresiewitz computes no shear force in 2023.02: its Coulomb block is compiled out): use tangential = { model = \"history\" }",
);

/// The YADE engine.
pub struct Yade;

impl external::Inputs for Script {
    fn files(&self) -> &[(String, Vec<u8>)] {
        &self.files
    }

    fn not_comparable(&self) -> &[String] {
        &self.not_comparable
    }
}

impl Translator for Yade {
    type Inputs = Script;
    type Runner = Runner;
    type Finished = Finished;
    type Measured = Vec<DoubledContacts>;
    type Report = RunReport;

    const NAME: &'static str = "YADE";
    const SUBDIR: &'static str = super::SUBDIR;
    const COMMITTED: &'static str = "yade_scripts";
    const LOG: &'static str = runner::LOG;
    const OUTPUTS: &'static [&'static str] = &[
        script::PARTICLES,
        script::PROBES,
        script::CONTACTS,
        script::WALLS,
    ];
    const REFUSAL_FILE: &'static str = super::NOT_COMPARABLE;
    const REFUSAL_PREFIX: &'static str = "not comparable: ";

    fn capabilities(&self) -> &'static Capabilities {
        &CAPABILITIES
    }

    fn available(&self) -> bool {
        runner::available()
    }

    /// The table's refusals, then the pairs' numbers: YADE's per-material parameters must
    /// combine into every pair's values ([`super::materials`]), which only solving them tells.
    fn unsupported(&self, case: &Case) -> Vec<Unsupported> {
        let mut out = external::expressible(&CAPABILITIES, case);
        if !out.is_empty() {
            return out;
        }
        let layout = script::Layout::of(case);
        let pairs = script::slot_pairs(case, &layout);
        if let Some(u) = script::untouchable(&pairs) {
            out.push(u);
        } else if let Err(Error::Input { key, message, .. }) =
            super::materials::translate(case, &layout, &pairs)
        {
            // The translation's input errors are its refusals (`materials::refuse`).
            out.push(Unsupported {
                feature: key,
                reason: message,
            });
        }
        out
    }

    fn generate(&self, case: &Case, _: Option<&Runner>, purpose: Purpose) -> Result<Script> {
        script::generate_for(case, purpose)
    }

    fn log_start(&self, case: &Case, s: &Script, _: &Runner, folder: &RunFolder) {
        folder.log(&format!(
            "YADE: {} steps of {:e} s, script {}",
            case.steps,
            case.dt,
            folder
                .dir
                .join(super::SUBDIR)
                .join(script::SCRIPT)
                .display()
        ));
        for c in &s.caveats {
            folder.log(&format!("caveat: {c}"));
        }
        for c in &s.not_comparable {
            folder.log(&format!("not comparable: {c}"));
        }
    }

    fn launch(
        &self,
        dir: &Path,
        runner: &Runner,
        heartbeat: &crate::engine::process::Heartbeat,
    ) -> Result<Finished> {
        runner.run(dir, script::SCRIPT, script::DONE, Some(heartbeat))
    }

    fn log_finished(&self, finished: &Finished, folder: &RunFolder) {
        folder.log(&format!(
            "YADE finished in {:.2} s ({})",
            finished.wall_time_s,
            finished
                .realtime_s
                .map_or("no O.realtime reported".to_string(), |t| format!(
                    "O.realtime {t:.3} s"
                ))
        ));
    }

    fn read(
        &self,
        case: &Case,
        s: &Script,
        dir: &Path,
    ) -> Result<(Trajectory, Vec<DoubledContacts>)> {
        reader::read_all(case, &s.layout, dir)
    }

    fn step_of(line: &str) -> Option<u64> {
        runner::step_of(line)
    }

    /// Measured, not predicted: whatever the geometry, a run in which YADE touched one surface
    /// twice is not scored.
    fn report(
        &self,
        s: Script,
        finished: Finished,
        doubled_contacts: Vec<DoubledContacts>,
        folder: &RunFolder,
    ) -> RunReport {
        let mut not_comparable = s.not_comparable;
        for reason in doubled_contacts.iter().filter_map(DoubledContacts::reason) {
            folder.log(&format!("not comparable: {reason}"));
            not_comparable.push(reason);
        }
        RunReport {
            finished,
            caveats: s.caveats,
            not_comparable,
            doubled_contacts,
        }
    }
}
