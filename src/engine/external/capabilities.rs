//! What an external engine can express, as data: one [`Capabilities`] table per engine, read by
//! one check ([`expressible`]) that lists every feature of a case the engine cannot express,
//! each as an [`Unsupported`] with its reason. The harness scores such a case "not comparable"
//! from this list (docs/engines.md says why each engine refuses what it refuses).

use crate::case::{Case, Integrator};
use crate::error::Error;
use crate::geometry::walls::WallGeometry;
use crate::physics::contact::{CoulombLimit, LeverArm, TangentialKind};

/// One feature of a case an engine cannot express.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Unsupported {
    /// The case key that asks for the feature (`contact.lever_arm`).
    pub feature: String,
    /// Why the engine cannot express it, and what to write instead where there is a choice
    /// (`LIGGGHTS 3.8 cannot express …`).
    pub reason: String,
}

impl Unsupported {
    /// The feature at `feature`, refused by `engine` because it cannot express `what`.
    pub fn new(engine: &str, feature: &str, what: &str) -> Unsupported {
        Unsupported {
            feature: feature.to_string(),
            reason: format!("{engine} cannot express {what}"),
        }
    }

    /// The refusal as the input error a command reports for the case's file (exit code 2).
    pub fn into_error(self, case: &Case) -> Error {
        Error::input(&case.path, self.feature, self.reason)
    }
}

impl std::fmt::Display for Unsupported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.feature, self.reason)
    }
}

/// Whether an engine expresses a feature: `Refused(what)` completes "ENGINE cannot express …".
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Support {
    /// The engine writes it.
    Expressed,
    /// The engine cannot: what it cannot express, and what to use instead.
    Refused(&'static str),
}

/// What one engine can express of a case, feature by feature (the features a case can ask for
/// that some engine cannot write; both laws, every wall kind and wall motions all engines
/// express, so they have no row).
#[derive(Clone, Copy, Debug)]
pub struct Capabilities {
    /// The engine and version, as the reasons name it (`LIGGGHTS 3.8`).
    pub engine: &'static str,
    /// A gas phase (`[gas]`).
    pub gas: Support,
    /// An attractive normal force (`contact.attraction = true`).
    pub attraction: Support,
    /// The explicit Euler integrator (`simulation.integrator = "euler"`).
    pub euler: Support,
    /// A Coulomb limit on the total tangential force (`contact.coulomb_limit = "total"` or
    /// `"total_less_dashpot"`).
    pub coulomb_total: Support,
    /// The lever arm r (`contact.lever_arm = "radius"`, or `contact.wall_lever_arm = "radius"`
    /// at walls).
    pub lever_arm_radius: Support,
    /// demx's settling stage (`particles.settle`), which only the native engine runs.
    pub settle: Support,
    /// A case without particles.
    pub no_particles: Support,
    /// A generated shape's exact surfaces (`surfaces = "exact"`: a mill's cylinders and planes
    /// turning about its axis, a bin's side wall and floor).
    pub exact_surfaces: Support,
    /// LAMMPS' rescaled Mindlin models (`contact.tangential.model = "mindlin_rescale"` or
    /// `"mindlin_rescale_force"`).
    pub mindlin_rescale: Support,
    /// The Mindlin–Deresiewicz partial-slip model (`contact.tangential.model =
    /// "mindlin_deresiewicz"`).
    pub mindlin_deresiewicz: Support,
    /// The lowest Hertz restitution the engine takes (exclusive) and the rule that says so.
    pub hertz_restitution_above: Option<(f64, &'static str)>,
}

/// The refusal of a generated shape's exact surfaces by an engine whose generated walls are
/// meshes (LIGGGHTS, YADE).
pub const EXACT_SURFACES_AS_MESH: Support = Support::Refused(
    "a generated shape's exact surfaces (its generated walls are triangle meshes): use surfaces = \"mesh\"",
);

/// Every feature of `case` that the engine of `caps` cannot express, in a fixed order (the
/// first is what `demx gen` reports).
pub fn expressible(caps: &Capabilities, case: &Case) -> Vec<Unsupported> {
    let asked = [
        (case.file.gas.is_some(), "gas", caps.gas),
        (case.attraction, "contact.attraction", caps.attraction),
        (
            case.integrator != Integrator::VelocityVerlet,
            "simulation.integrator",
            caps.euler,
        ),
        (
            case.file.contact.coulomb_limit != CoulombLimit::Spring,
            "contact.coulomb_limit",
            caps.coulomb_total,
        ),
        (
            case.file.contact.lever_arm != LeverArm::OverlapMidpoint,
            "contact.lever_arm",
            caps.lever_arm_radius,
        ),
        (
            case.file.contact.lever_arm == LeverArm::OverlapMidpoint
                && case.file.contact.wall_lever() != LeverArm::OverlapMidpoint,
            "contact.wall_lever_arm",
            caps.lever_arm_radius,
        ),
        (case.settle.is_some(), "particles.settle", caps.settle),
        (case.spheres.is_empty(), "particles", caps.no_particles),
        (
            case.walls
                .iter()
                .any(|w| matches!(w.geometry, WallGeometry::Exact { .. })),
            "wall.shape.surfaces",
            caps.exact_surfaces,
        ),
        (
            matches!(
                case.file.contact.tangential_model(),
                TangentialKind::MindlinRescale | TangentialKind::MindlinRescaleForce
            ),
            "contact.tangential.model",
            caps.mindlin_rescale,
        ),
        (
            case.file.contact.tangential_model() == TangentialKind::MindlinDeresiewicz,
            "contact.tangential.model",
            caps.mindlin_deresiewicz,
        ),
    ];
    let mut out: Vec<Unsupported> = asked
        .into_iter()
        .filter_map(|(asks, feature, support)| match support {
            Support::Refused(what) if asks => Some(Unsupported::new(caps.engine, feature, what)),
            _ => None,
        })
        .collect();
    out.extend(hertz_restitution(caps, case));
    out
}

/// The first resolved restitution of `case` at or below the engine's Hertz floor, as a refusal.
/// Pairs are visited in the order of LIGGGHTS' atom types (particle materials, then wall
/// materials, each ascending), row by row, so the value named is the deck's first.
pub fn hertz_restitution(caps: &Capabilities, case: &Case) -> Option<Unsupported> {
    let (floor, rule) = caps.hertz_restitution_above?;
    if case.law != crate::case::LawKind::Hertz {
        return None;
    }
    let n = case.materials.len() as u32;
    let types: Vec<(u32, bool)> = (0..n)
        .filter(|&m| case.spheres.iter().any(|s| s.material == m))
        .map(|m| (m, false))
        .chain(
            (0..n)
                .filter(|&m| case.walls.iter().any(|w| w.material == m))
                .map(|m| (m, true)),
        )
        .collect();
    let pair = |(ma, wa): (u32, bool), (mb, wb): (u32, bool)| match (wa, wb) {
        (false, false) => case.pairs.particle(ma, mb),
        (false, true) => case.pairs.wall(ma, mb),
        (true, false) => case.pairs.wall(mb, ma),
        (true, true) => None,
    };
    let e = types
        .iter()
        .flat_map(|&a| types.iter().map(move |&b| (a, b)))
        .filter_map(|(a, b)| pair(a, b))
        .filter_map(|p| p.restitution)
        .find(|&e| e <= floor)?;
    Some(Unsupported::new(
        caps.engine,
        "interaction.restitution",
        &format!("a restitution of {e} ({rule})"),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::{liggghts, yade};

    /// The linear plane impact of the verification suite (attraction on), with `edit` applied.
    fn case(edit: impl Fn(String) -> String) -> Case {
        let toml = include_str!("../../../verification/cases/impact_plane_linear.toml");
        Case::from_str(std::path::Path::new("plane.toml"), &edit(toml.to_string())).unwrap()
    }

    #[test]
    fn every_refused_feature_is_listed_in_the_tables_order() {
        let c = case(|t| {
            t.replace("lever_arm = \"overlap_midpoint\"", "lever_arm = \"radius\"")
                .replace("coulomb_limit = \"spring\"", "coulomb_limit = \"total\"")
        });
        let features = |caps: &Capabilities| -> Vec<String> {
            expressible(caps, &c)
                .into_iter()
                .map(|u| u.feature)
                .collect()
        };
        assert_eq!(
            features(&liggghts::CAPABILITIES),
            ["contact.coulomb_limit", "contact.lever_arm"]
        );
        assert_eq!(
            features(&yade::CAPABILITIES),
            [
                "contact.attraction",
                "contact.coulomb_limit",
                "contact.lever_arm"
            ]
        );
        let first = expressible(&liggghts::CAPABILITIES, &c).remove(0);
        assert!(
            first
                .reason
                .starts_with("LIGGGHTS 3.8 cannot express a Coulomb limit"),
            "{first}"
        );
    }

    #[test]
    fn an_expressible_case_has_no_refusal() {
        let c = case(|t| t.replace("attraction = true", "attraction = false"));
        assert!(expressible(&liggghts::CAPABILITIES, &c).is_empty());
        assert!(expressible(&yade::CAPABILITIES, &c).is_empty());
    }
}
