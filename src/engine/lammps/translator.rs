//! LAMMPS as a [`Translator`]: its capability table, the refusals only the case's numbers can
//! tell ([`refusals`]), and the deck writer, the LAMMPS-family runner and the LIGGGHTS reader
//! behind the shared run and committed-input plumbing ([`crate::engine::external`]).

use std::path::Path;

use crate::case::{Case, LawKind};
use crate::engine::external::{self, Capabilities, Purpose, Support, Translator, Unsupported};
use crate::engine::liggghts::runner::{self, Finished, Runner};
use crate::error::Result;
use crate::geometry::shapes::Shape;
use crate::geometry::walls::{WallGeometry, WallMotion};
use crate::physics::contact::{CoulombLimit, LeverArm};
use crate::run_folder::RunFolder;
use crate::trajectory::Trajectory;

use super::deck::{self, Deck};

/// The engine and version, as the reasons name it.
const ENGINE: &str = "LAMMPS 29Sep2021";

/// Why a LAMMPS deck cannot have demx's Mindlin–Deresiewicz model.
pub(super) const NO_MINDLIN_DERESIEWICZ: &str = "a Mindlin–Deresiewicz partial-slip model (its tangential models are linear_history, mindlin and mindlin_rescale, each also as /force): use tangential = { model = \"mindlin_rescale_force\" }";

/// What a LAMMPS deck can say (docs/engines.md, "LAMMPS", has the measurements behind each
/// row). The Coulomb rule and the lever arm depend on the case's numbers: [`refusals`].
pub const CAPABILITIES: Capabilities = Capabilities {
    engine: ENGINE,
    gas: Support::Refused("a gas phase (demx's [gas] runs natively only)"),
    attraction: Support::Expressed,
    euler: Support::Refused(
        "the `euler` integrator (its `fix nve/sphere` is velocity Verlet): use integrator = \"velocity_verlet\"",
    ),
    coulomb_total: Support::Expressed,
    lever_arm_radius: Support::Expressed,
    settle: Support::Refused(
        "demx's settling stage in the deck: `demx run --engine lammps` settles natively first; for a deck, save the packing with `demx pack` and load it with kind = \"file\"",
    ),
    no_particles: Support::Refused("a case without particles"),
    exact_surfaces: Support::Expressed,
    mindlin_rescale: Support::Expressed,
    mindlin_deresiewicz: Support::Refused(NO_MINDLIN_DERESIEWICZ),
    hertz_restitution_above: None,
};

/// Every feature of `case` a LAMMPS deck cannot express, in a fixed order: the table's, then
/// the walls', then the contact rules' that the case's numbers decide, then the Hertz
/// restitutions out of reach of LAMMPS' Tsuji damping.
pub fn refusals(case: &Case) -> Vec<Unsupported> {
    let mut out = external::expressible(&CAPABILITIES, case);
    out.extend(walls(case));
    out.extend(rules(case));
    if case.law == LawKind::Hertz {
        let pairs = case.pairs.particle.iter().chain(&case.pairs.wall).flatten();
        out.extend(
            pairs
                .filter_map(|p| deck::hertz_coefficients(p).err())
                .take(1),
        );
    }
    out
}

/// The walls LAMMPS' deck cannot write: meshes (LAMMPS has no mesh wall), moving or removed
/// walls and other shapes (not written yet), and a Hertz contact on a drum (LAMMPS puts the
/// drum's curvature into R*, native takes the wall as flat).
fn walls(case: &Case) -> Vec<Unsupported> {
    let mut out = Vec::new();
    for w in &case.walls {
        let refuse = |what: String| Unsupported::new(ENGINE, "wall", &what);
        if w.removal_step(case.dt) == Some(0) {
            // A gate the run starts without (the packing was settled against it): not in the
            // deck at all.
            continue;
        }
        if let WallGeometry::Exact { .. } = &w.geometry {
            out.extend(exact(case, w));
        } else if let Some(shape) = w.shape() {
            out.push(refuse(generated_shape(&w.name, shape)));
        } else if matches!(w.geometry, WallGeometry::Mesh { .. }) {
            out.push(refuse(format!(
                "the triangle-mesh wall {:?} (`fix wall/gran` takes planes, a z-cylinder and regions, no mesh)",
                w.name
            )));
        } else if w.motion != WallMotion::Fixed {
            out.push(refuse(format!(
                "the moving wall {:?} (demx writes fixed LAMMPS walls only so far; LAMMPS moves a wall as a moving region)",
                w.name
            )));
        } else if w.removal_step(case.dt).is_some_and(|s| s < case.steps) {
            out.push(refuse(format!(
                "the wall {:?} removed during the run (demx's LAMMPS deck writes one run)",
                w.name
            )));
        } else if deck::wall_style(w).is_none() {
            out.push(refuse(format!(
                "the wall {:?}: demx writes only axis-aligned planes and a drum about the z axis as LAMMPS walls so far",
                w.name
            )));
        } else if case.law == LawKind::Hertz && matches!(w.geometry, WallGeometry::Cylinder { .. })
        {
            out.push(refuse(format!(
                "a Hertz contact on the drum {:?} (its `zcylinder` puts a curvature into R*, native takes the wall as flat)",
                w.name
            )));
        }
    }
    out
}

/// What LAMMPS cannot write of a wall of exact surfaces: a surface or a turning axis off x, y
/// and z (its `cylinder`, `cone` and rotation regions are written axis-aligned), a bin floor so
/// far from the origin that its cone's rise of `FLOOR_RISE` is lost to rounding, and a Hertz
/// contact (its region walls put the surface's curvature into R*, native takes every wall as
/// flat).
fn exact(case: &Case, w: &crate::geometry::walls::WallBody) -> Option<Unsupported> {
    use crate::engine::liggghts::deck::axis_index;
    use crate::geometry::surfaces::Surface;
    let refuse = |what: String| Some(Unsupported::new(ENGINE, "wall", &what));
    let WallGeometry::Exact { parts, .. } = &w.geometry else {
        return None;
    };
    let turning_off_axis =
        matches!(&w.motion, WallMotion::Rotate { axis, .. } if axis_index(axis).is_none());
    let off_axis = parts.iter().any(|p| match p {
        Surface::Cylinder { axis, .. } | Surface::Band { axis, .. } => axis_index(axis).is_none(),
        Surface::Annulus { normal, .. } => axis_index(normal).is_none(),
        Surface::Plane { .. } => false,
    });
    if turning_off_axis || off_axis {
        return refuse(format!(
            "the wall {:?} of exact surfaces along an axis off x, y and z (LAMMPS' cylinder and cone regions are axis-aligned)",
            w.name
        ));
    }
    let lost_rise = parts.iter().any(|p| match p {
        Surface::Annulus { point, normal, .. } => {
            let z = point[axis_index(normal).unwrap_or(2)];
            z + deck::FLOOR_RISE == z
        }
        _ => false,
    });
    if lost_rise {
        return refuse(format!(
            "the bin {:?} with its floor so far from the origin that the floor's cone region, {} m high, rounds to flat (move the case nearer the origin)",
            w.name,
            deck::FLOOR_RISE
        ));
    }
    if case.law == LawKind::Hertz {
        return refuse(format!(
            "a Hertz contact on the exact surfaces of {:?} (its region walls put the surface's curvature into R*, native takes the wall as flat)",
            w.name
        ));
    }
    None
}

/// Why a generated shape made of triangles has no LAMMPS wall (a bin's and a mill's exact
/// surfaces have: [`exact`]); as compositions of regions, what LAMMPS 2021 does with those was
/// measured (docs/engines.md, "LAMMPS": "Region walls at edges").
fn generated_shape(name: &str, shape: &Shape) -> String {
    let (kind, why) = match shape {
        Shape::Bin(_) => (
            "bin",
            "as a mesh it has no LAMMPS wall (`surfaces = \"exact\"` writes a cylindrical bin with \
             a circular orifice as regions); as an intersection of regions its floor with an orifice \
             would lose its rim: LAMMPS' \
             intersections have no contact at the edge where their surfaces meet: a sphere \
             overhanging the orifice's rim falls through it and is then kicked sideways by the \
             throat (tests/all/lammps_regions.rs)",
        ),
        Shape::Funnel(_) => (
            "funnel",
            "one `cone` region would be it (a single region keeps its edges), not written yet",
        ),
        Shape::Plate(_) => (
            "plate",
            "written only as a gate the run starts without; a plate that stays is not written yet",
        ),
        Shape::Mill(_) => (
            "mill",
            "its triangle mesh has no LAMMPS wall; `surfaces = \"exact\"` gives the drum as its \
             exact shell, lifters and end walls, which LAMMPS writes as turning regions",
        ),
    };
    format!("the generated {kind} {name:?}: {why}")
}

/// The contact rules LAMMPS fixes, refused only where the case's numbers let them act.
///
/// - LAMMPS caps the total tangential force (spring and dashpot) and resets the spring to
///   carry the cap less the dashpot's force: native's `total_less_dashpot` rule. Native's
///   `spring` rule caps the spring alone, its `total` rule resets the spring to carry the whole
///   cap. They agree with LAMMPS' where a pair has no friction (μ = 0: no tangential force at
///   all) or no tangential dashpot.
/// - Its pairs apply the tangential force at r − δ/2 but take the slip velocity at r
///   (`midpoint_torque`), its walls do both at r (`radius`): a case says so with `lever_arm =
///   "midpoint_torque"` and `wall_lever_arm = "radius"`, or has no friction where its rule
///   differs.
fn rules(case: &Case) -> Vec<Unsupported> {
    let rubbing = |p: &&crate::case::PairParams| p.mu > 0.0;
    let pairs: Vec<_> = case
        .pairs
        .particle
        .iter()
        .flatten()
        .filter(rubbing)
        .collect();
    let walls: Vec<_> = case.pairs.wall.iter().flatten().filter(rubbing).collect();
    let mut out = Vec::new();
    let damped = |p: &&&crate::case::PairParams| match (p.linear, p.hertz) {
        (Some(l), _) => l.eta_t > 0.0,
        (None, Some(h)) => h.beta != 0.0,
        _ => false,
    };
    let rule = match case.file.contact.coulomb_limit {
        CoulombLimit::Spring => Some("the spring alone"),
        CoulombLimit::Total => Some("the total force with the spring reset to carry all of it"),
        CoulombLimit::TotalLessDashpot => None,
    };
    if let Some(rule) = rule.filter(|_| pairs.iter().chain(&walls).any(|p| damped(&p))) {
        out.push(Unsupported::new(
            ENGINE,
            "contact.coulomb_limit",
            &format!(
                "a Coulomb limit on {rule} with friction and a tangential dashpot (it caps spring and dashpot together and resets the spring to carry the cap less the dashpot): use coulomb_limit = \"total_less_dashpot\", or set friction = 0 or the tangential dashpot to 0"
            ),
        ));
    }
    let contact = &case.file.contact;
    if contact.lever_arm != LeverArm::MidpointTorque && !pairs.is_empty() {
        out.push(Unsupported::new(
            ENGINE,
            "contact.lever_arm",
            "another lever arm than its own between particles with friction (its `pair granular` applies the tangential force at r − δ/2 and takes the slip velocity at r): use lever_arm = \"midpoint_torque\"",
        ));
    }
    if contact.wall_lever() != LeverArm::Radius && !walls.is_empty() {
        out.push(Unsupported::new(
            ENGINE,
            "contact.wall_lever_arm",
            "another lever arm than r at a wall with friction (its `fix wall/gran` takes the slip velocity and applies the tangential force at r): use wall_lever_arm = \"radius\"",
        ));
    }
    out
}

/// The LAMMPS engine.
pub struct Lammps;

impl external::Inputs for Deck {
    fn files(&self) -> &[(String, Vec<u8>)] {
        &self.files
    }
}

impl Translator for Lammps {
    type Inputs = Deck;
    type Runner = Runner;
    type Finished = Finished;
    type Measured = ();
    type Report = Finished;

    const NAME: &'static str = "LAMMPS";
    const SUBDIR: &'static str = super::SUBDIR;
    const COMMITTED: &'static str = "lammps_inputs";
    const LOG: &'static str = super::LOG;
    // The LIGGGHTS deck's output files: the LAMMPS deck writes the same ones.
    const OUTPUTS: &'static [&'static str] =
        <crate::engine::liggghts::Liggghts as Translator>::OUTPUTS;
    const REFUSAL_FILE: &'static str = super::UNSUPPORTED;
    const REFUSAL_PREFIX: &'static str = "";

    fn capabilities(&self) -> &'static Capabilities {
        &CAPABILITIES
    }

    fn available(&self) -> bool {
        super::available()
    }

    fn unsupported(&self, case: &Case) -> Vec<Unsupported> {
        refusals(case)
    }

    fn generate(&self, case: &Case, runner: Option<&Runner>, purpose: Purpose) -> Result<Deck> {
        deck::generate_for(case, runner.map_or(1, |r| r.ranks), purpose)
    }

    fn log_start(&self, case: &Case, _: &Deck, runner: &Runner, folder: &RunFolder) {
        folder.log(&format!(
            "LAMMPS: {} steps of {:e} s on {} MPI rank(s), deck {}",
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
        runner.run_code(&super::CODE, dir, deck::DECK, Some(heartbeat))
    }

    fn log_finished(&self, finished: &Finished, folder: &RunFolder) {
        runner::log_finished(Self::NAME, finished, folder);
    }

    fn read(&self, case: &Case, inputs: &Deck, dir: &Path) -> Result<(Trajectory, ())> {
        let traj = crate::engine::liggghts::reader::read_as(case, &inputs.layout, dir, "lammps")?;
        Ok((traj, ()))
    }

    fn step_of(line: &str) -> Option<u64> {
        runner::step_of(line)
    }

    fn report(&self, _: Deck, finished: Finished, _: (), _: &RunFolder) -> Finished {
        finished
    }
}
