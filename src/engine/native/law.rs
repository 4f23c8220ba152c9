//! The contact law of a native run: the case's law ([`crate::physics::contact::laws`]) for every
//! material pair, particle–particle and particle–wall, and the one dispatch from the case's
//! choice of law and Coulomb rule to the kernels generic over it ([`with_law!`]).

use crate::case::{Case, LawKind, PairParams};
use crate::physics::contact::coulomb::{
    CoulombRule, SpringLimit, TotalLessDashpotLimit, TotalLimit,
};
use crate::physics::contact::laws::{
    self, HertzLaw, HertzMdLaw, HertzRescaleForceLaw, HertzRescaleLaw, LinearLaw,
};
use crate::physics::contact::tangential_md::MindlinDeresiewicz;
use crate::physics::contact::tangential_rescale::{RescaledForce, RescaledSpring};
use crate::physics::contact::{
    BadParameter, Coefficients, ContactLaw, CoulombLimit, LeverArm, TangentialKind,
};
use crate::physics::real::{dot, Lanes, PerLane};

/// A law as the pair and wall passes use it: for one contact, and for [`Lanes`] side by side.
pub(super) trait PairLaw:
    ContactLaw<f64> + PerLane<Lanes: ContactLaw<Lanes>> + Default + Send + Sync + 'static
{
}

impl<L> PairLaw for L where
    L: ContactLaw<f64> + PerLane<Lanes: ContactLaw<Lanes>> + Default + Send + Sync + 'static
{
}

/// The law of every material pair: `particle[a·n + b]` for two particles, `wall[a·n + w]` for a
/// particle of material a on a wall of material w. A pair the case never brings into contact
/// (src/case/resolve.rs, `pair_table`) holds the law's default, which no pass reads.
#[derive(Clone, Debug)]
pub(super) struct Tables<L> {
    pub particle: Vec<L>,
    pub wall: Vec<L>,
}

impl<L: PairLaw> Tables<L> {
    /// The tables of `case`, each pair's law built by `law` from its resolved parameters.
    fn of(
        case: &Case,
        law: impl Fn(&PairParams) -> Result<L, BadParameter>,
    ) -> Result<Tables<L>, String> {
        let table = |pairs: &[Option<PairParams>]| -> Result<Vec<L>, String> {
            pairs
                .iter()
                .map(|p| p.as_ref().map_or(Ok(L::default()), &law))
                .collect::<Result<_, _>>()
                .map_err(|e| e.to_string())
        };
        Ok(Tables {
            particle: table(&case.pairs.particle)?,
            wall: table(&case.pairs.wall)?,
        })
    }
}

/// The case's law, tangential model and Coulomb rule, with the tables of its pairs: one arm per
/// composition.
#[derive(Clone, Debug)]
pub(super) enum Laws {
    LinearTotal(Tables<LinearLaw<TotalLimit>>),
    LinearSpring(Tables<LinearLaw<SpringLimit>>),
    LinearLessDashpot(Tables<LinearLaw<TotalLessDashpotLimit>>),
    HertzTotal(Tables<HertzLaw<TotalLimit>>),
    HertzSpring(Tables<HertzLaw<SpringLimit>>),
    HertzLessDashpot(Tables<HertzLaw<TotalLessDashpotLimit>>),
    RescaleTotal(Tables<HertzRescaleLaw<TotalLimit>>),
    RescaleSpring(Tables<HertzRescaleLaw<SpringLimit>>),
    RescaleLessDashpot(Tables<HertzRescaleLaw<TotalLessDashpotLimit>>),
    RescaleForceTotal(Tables<HertzRescaleForceLaw<TotalLimit>>),
    RescaleForceSpring(Tables<HertzRescaleForceLaw<SpringLimit>>),
    RescaleForceLessDashpot(Tables<HertzRescaleForceLaw<TotalLessDashpotLimit>>),
    MdTotal(Tables<HertzMdLaw<TotalLimit>>),
    MdSpring(Tables<HertzMdLaw<SpringLimit>>),
    MdLessDashpot(Tables<HertzMdLaw<TotalLessDashpotLimit>>),
}

/// Runs `$body` with `$t` bound to the [`Tables`] of the case's law: the one place the
/// compositions are listed, each arm compiling `$body` for its law.
macro_rules! with_law {
    ($laws:expr, $t:ident => $body:expr) => {{
        use $crate::engine::native::law::Laws as L;
        match $laws {
            L::LinearTotal($t) => $body,
            L::LinearSpring($t) => $body,
            L::LinearLessDashpot($t) => $body,
            L::HertzTotal($t) => $body,
            L::HertzSpring($t) => $body,
            L::HertzLessDashpot($t) => $body,
            L::RescaleTotal($t) => $body,
            L::RescaleSpring($t) => $body,
            L::RescaleLessDashpot($t) => $body,
            L::RescaleForceTotal($t) => $body,
            L::RescaleForceSpring($t) => $body,
            L::RescaleForceLessDashpot($t) => $body,
            L::MdTotal($t) => $body,
            L::MdSpring($t) => $body,
            L::MdLessDashpot($t) => $body,
        }
    }};
}
pub(super) use with_law;

/// One arm of [`Laws`] per Coulomb rule for a law built by `$build::<R>`.
macro_rules! by_rule {
    ($case:expr, $coulomb:expr, $build:ident, $total:ident, $spring:ident, $less:ident) => {
        match $coulomb {
            CoulombLimit::Total => Laws::$total(Tables::of($case, $build::<TotalLimit>)?),
            CoulombLimit::Spring => Laws::$spring(Tables::of($case, $build::<SpringLimit>)?),
            CoulombLimit::TotalLessDashpot => {
                Laws::$less(Tables::of($case, $build::<TotalLessDashpotLimit>)?)
            }
        }
    };
}

impl Laws {
    /// The case's law for every pair; an error names the parameter a part refuses (the case's
    /// checks refuse it first, src/case/resolve.rs).
    pub fn of(case: &Case) -> Result<Laws, String> {
        fn linear<R: CoulombRule>(p: &PairParams) -> Result<LinearLaw<R>, BadParameter> {
            let l = p.linear.as_ref().ok_or_else(|| missing("linear"))?;
            laws::linear(l, p.mu)
        }
        fn hertz_params(
            p: &PairParams,
        ) -> Result<&crate::physics::contact::HertzParams, BadParameter> {
            p.hertz.as_ref().ok_or_else(|| missing("hertz"))
        }
        fn hertz<R: CoulombRule>(p: &PairParams) -> Result<HertzLaw<R>, BadParameter> {
            laws::hertz(hertz_params(p)?, p.mu)
        }
        fn rescale<R: CoulombRule>(p: &PairParams) -> Result<HertzRescaleLaw<R>, BadParameter> {
            laws::hertz_with(hertz_params(p)?, p.mu, RescaledSpring::new)
        }
        fn rescale_force<R: CoulombRule>(
            p: &PairParams,
        ) -> Result<HertzRescaleForceLaw<R>, BadParameter> {
            laws::hertz_with(hertz_params(p)?, p.mu, RescaledForce::new)
        }
        fn md<R: CoulombRule>(p: &PairParams) -> Result<HertzMdLaw<R>, BadParameter> {
            laws::hertz_with(hertz_params(p)?, p.mu, MindlinDeresiewicz::new)
        }
        let coulomb = case.file.contact.coulomb_limit;
        Ok(match (case.law, case.file.contact.tangential_model()) {
            (LawKind::Linear, _) => {
                by_rule!(
                    case,
                    coulomb,
                    linear,
                    LinearTotal,
                    LinearSpring,
                    LinearLessDashpot
                )
            }
            (LawKind::Hertz, TangentialKind::History) => {
                by_rule!(
                    case,
                    coulomb,
                    hertz,
                    HertzTotal,
                    HertzSpring,
                    HertzLessDashpot
                )
            }
            (LawKind::Hertz, TangentialKind::MindlinRescale) => {
                by_rule!(
                    case,
                    coulomb,
                    rescale,
                    RescaleTotal,
                    RescaleSpring,
                    RescaleLessDashpot
                )
            }
            (LawKind::Hertz, TangentialKind::MindlinRescaleForce) => by_rule!(
                case,
                coulomb,
                rescale_force,
                RescaleForceTotal,
                RescaleForceSpring,
                RescaleForceLessDashpot
            ),
            (LawKind::Hertz, TangentialKind::MindlinDeresiewicz) => {
                by_rule!(case, coulomb, md, MdTotal, MdSpring, MdLessDashpot)
            }
        })
    }

    /// The reals of history the law keeps per contact ([`ContactLaw::HISTORY`]).
    pub fn history(&self) -> usize {
        with_law!(self, t => history_of(t))
    }

    /// How the law sees a history from the other body ([`ContactLaw::swapped`]).
    pub fn swap(&self) -> fn(&mut [f64]) {
        with_law!(self, t => swap_of(t))
    }
}

/// [`Laws::history`] for the law of `_tables`.
fn history_of<L: PairLaw>(_tables: &Tables<L>) -> usize {
    <L as ContactLaw<f64>>::HISTORY
}

/// [`Laws::swap`] for the law of `_tables`.
fn swap_of<L: PairLaw>(_tables: &Tables<L>) -> fn(&mut [f64]) {
    <L as ContactLaw<f64>>::swapped
}

/// The case's contact law and the settings every contact shares.
pub(super) struct LawState {
    /// The law of every material pair.
    pub laws: Laws,
    /// Whether the normal force may pull ([`crate::physics::contact::normal_force`]).
    pub attraction: bool,
    /// A particle pair's lever arms (`contact.lever_arm`).
    pub lever: Levers,
    /// The same for a particle–wall contact (`contact.wall_lever_arm`).
    pub wall_lever: Levers,
    /// Materials of the case (the tables are n × n).
    pub n_materials: usize,
    /// The reals of history the law keeps per contact ([`ContactLaw::HISTORY`]).
    pub history: usize,
    /// The history seen from the other body ([`ContactLaw::swapped`]).
    pub swap: fn(&mut [f64]),
}

impl LawState {
    /// The law and settings of `case`.
    pub fn of(case: &Case) -> LawState {
        // The case's checks (src/case/resolve.rs) refuse whatever a law's parts would.
        let laws = Laws::of(case).unwrap_or_else(|e| panic!("a checked case has a bad law: {e}"));
        LawState {
            history: laws.history(),
            swap: laws.swap(),
            laws,
            attraction: case.attraction,
            lever: lever(case.file.contact.lever_arm),
            wall_lever: lever(case.file.contact.wall_lever()),
            n_materials: case.materials.len(),
        }
    }
}

/// The fractions of the overlap the lever arms take off the radius, c = r − fraction·δ: the
/// torque's and the slip velocity's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Levers {
    /// The torque's lever arm: 0.5 at the overlap's middle (c = r − δ/2), 0 for c = r.
    pub torque: f64,
    /// Where the slip velocity is taken.
    pub slip: f64,
}

/// The lever arms a case's `arm` names.
fn lever(arm: LeverArm) -> Levers {
    let (torque, slip) = match arm {
        LeverArm::Radius => (0.0, 0.0),
        LeverArm::OverlapMidpoint => (0.5, 0.5),
        LeverArm::MidpointTorque => (0.5, 0.0),
    };
    Levers { torque, slip }
}

/// The refusal of a pair resolved for another law than the case's.
fn missing(law: &str) -> BadParameter {
    BadParameter {
        name: "law",
        problem: format!("the pair has no {law} parameters"),
    }
}

/// The rate at which one contact dissipates energy, W: the power the contact force takes out of
/// the relative motion, less what goes into its springs. Normal: (F_n − F_elastic)·δ̇ (the dashpot,
/// or the spring energy lost while the force is clipped at zero); tangential: −F_t·v_t less the
/// change of the energy the tangential history holds over the step, `stored` before and after
/// ([`ContactLaw::stored`]: ½k_t|ξ|² for a spring; the dashpot while sticking, Coulomb sliding
/// when the spring is reset). At steady state in a mill their sum over all contacts balances the
/// drive power τω (docs/verification.md §5), a check that the contact bookkeeping loses nothing.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn dissipation_rate(
    f: &[f64; 3],
    f_n: f64,
    c: &Coefficients,
    n: &[f64; 3],
    v_rel: &[f64; 3],
    stored: [f64; 2],
    dt: f64,
) -> f64 {
    let v_n = dot(v_rel, n);
    // −F·v_rel over the contact: the normal part of F on i is −F_n n, so −F·v_rel = F_n v_n − F_t·v_t.
    let work = -dot(f, v_rel);
    let spring = stored[1] - stored[0];
    debug_assert!(f_n.is_finite());
    work - c.elastic * v_n - spring / dt
}
