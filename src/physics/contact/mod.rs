//! Contact laws composed from parts, one per role, run in a fixed order (the shape of LAMMPS
//! `pair_style granular`, its `GranSubMod` models): each part is one file holding its formula,
//! its parameters of one material pair with their validation, and the history it keeps.
//!
//! Conventions. For a contact between particle i and a body j (particle or wall), `n` is the unit
//! vector from i's centre towards the contact, δ > 0 the overlap, and `v_rel` the velocity of i's
//! surface relative to j's at the contact point (seed eq. 3):
//! v_ij = v_i − v_j + (c_i ω_i + c_j ω_j) × n, with lever arms c = r (the seed; the default) or
//! c = r − δ/2 (the contact point in the middle of the overlap, as LIGGGHTS and YADE's
//! facets; docs/engines.md, "How demx drives them"; [`LeverArm`]). A wall has c_j = 0 and
//! contributes its surface velocity instead. The torque on i is c_i n × F_t (docs/design.md,
//! "The particle model").
//!
//! The order, one kernel for particle–particle and particle–wall contacts ([`ContactLaw::forces`]):
//!
//! 1. normal model: the elastic force and the contact's stiffness at this overlap
//!    ([`normal_linear`], [`normal_hertz`]);
//! 2. tangential model: its stiffness at this overlap ([`tangential_linear`],
//!    [`tangential_mindlin`]);
//! 3. damping model: the normal and tangential dashpots ([`damping_constant`],
//!    [`damping_hertz`]);
//! 4. the normal force F_n = F_el + γ_n v_n, clipped at zero unless the case allows attraction
//!    ([`normal_force`]), then cohesion ([`cohesion`]: a slot, no model yet);
//! 5. the Coulomb limit μ|F_n| and its rule ([`coulomb`]);
//! 6. the tangential force, advancing the contact's history ([`tangential_history`] for the
//!    total springs; [`tangential_rescale`] and [`tangential_md`], the Mindlin models with a
//!    loading history, [`TangentialKind`]);
//! 7. rolling resistance ([`rolling`]: a slot, no model yet).
//!
//! [`laws`] names the compositions a case chooses with `[contact] law`. A composition that
//! cannot work (a tangential model that needs a contact radius over a normal model that has
//! none) fails to compile, and each part's constructor refuses parameters it cannot use, so a
//! law's parameters are always the ones its parts read.

pub mod cohesion;
pub mod coulomb;
pub mod damping_constant;
pub mod damping_hertz;
mod law;
pub mod laws;
pub mod normal_hertz;
pub mod normal_linear;
pub mod rolling;
pub mod tangential_history;
pub mod tangential_linear;
pub mod tangential_md;
pub mod tangential_mindlin;
pub mod tangential_rescale;

pub use law::{
    normal_force, CohesionModel, ContactLaw, DampingModel, Forces, Law, NormalModel, NormalPart,
    RollingModel, TangentialModel, Touch,
};

/// Where the contact point lies, for the slip velocity and the torque.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LeverArm {
    /// At distance r from each centre (the seed's eq. 3 and torque; rigid-body impact theory).
    #[default]
    Radius,
    /// In the middle of the overlap, r − δ/2 (LIGGGHTS 3.8, YADE facets).
    OverlapMidpoint,
    /// The torque at r − δ/2, the slip velocity taken at r (LAMMPS 2021 `pair granular`;
    /// docs/engines.md, "LAMMPS").
    MidpointTorque,
}

/// The tangential model of a Hertz law (the case's `[contact] tangential = { model = "…" }`;
/// docs/case-reference.md). Each is one file of this module with its equations and sources.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TangentialKind {
    /// LIGGGHTS' `tangential history`: the total spring at Mindlin's no-slip stiffness 8G*a
    /// ([`tangential_mindlin`]). The default: the law every engine shares.
    #[default]
    History,
    /// LAMMPS' `mindlin_rescale`: the same spring, its displacement scaled by a/a_prev while the
    /// contact radius shrinks ([`tangential_rescale`]).
    MindlinRescale,
    /// LAMMPS' `mindlin_rescale/force` (Thornton et al. 2013, eq. 18): the incremental force
    /// dT = −8G*a dδ_t, scaled by a/a_prev while the contact radius shrinks
    /// ([`tangential_rescale`]).
    MindlinRescaleForce,
    /// Mindlin & Deresiewicz with partial slip: loading, unloading and reloading stiffnesses
    /// 8G*aθ (Thornton 1991; Thornton & Yin 1991) ([`tangential_md`]).
    MindlinDeresiewicz,
}

impl TangentialKind {
    /// The case's name of the model.
    pub fn name(self) -> &'static str {
        match self {
            TangentialKind::History => "history",
            TangentialKind::MindlinRescale => "mindlin_rescale",
            TangentialKind::MindlinRescaleForce => "mindlin_rescale_force",
            TangentialKind::MindlinDeresiewicz => "mindlin_deresiewicz",
        }
    }
}

/// How the Coulomb limit caps the tangential force (the case's `coulomb_limit`; the rule types
/// of [`coulomb`] carry it into the kernels).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CoulombLimit {
    /// The whole tangential force, spring and dashpot, is capped at μ|F_n| (the seed's eqs. 4–6;
    /// as LAMMPS `gran/hooke/history`, but with the spring reset to carry the capped force). The
    /// default.
    #[default]
    Total,
    /// Only the spring force k_t|ξ| is compared with μ|F_n|; the dashpot is added, uncapped, while
    /// the contact sticks (LIGGGHTS 3.8 and YADE ViscElPhys; docs/engines.md, "Linear law").
    Spring,
    /// LAMMPS' tangential history (2021 `linear_history` and `mindlin`; docs/engines.md,
    /// "LAMMPS"): the whole tangential force capped as under `Total`, the spring reset to carry
    /// the cap less the dashpot's force, so that spring and dashpot together give the cap,
    /// turned with the normal keeping its length, and no force where a contact slides with no
    /// spring yet.
    TotalLessDashpot,
}

/// The coefficients a law gives at one overlap (per lane, for [`Lanes`]): what the normal,
/// tangential and damping models hand on to the forces.
///
/// [`Lanes`]: crate::physics::real::Lanes
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients<T = f64> {
    /// Elastic normal force, N (k_n δ for the linear law).
    pub elastic: T,
    /// Normal dashpot, N·s/m.
    pub gamma_n: T,
    /// Tangential stiffness, N/m.
    pub k_t: T,
    /// 1/k_t, m/N, or 0 where k_t = 0 ([`compliance`]): resets the spring while sliding.
    pub inv_k_t: T,
    /// Tangential dashpot, N·s/m.
    pub gamma_t: T,
    /// The contact radius a, m, where the normal model has one (Hertz: √(R*δ)); 0 otherwise. The
    /// Mindlin models with a loading history scale their history by its change.
    pub radius: T,
}

/// The most reals of history any tangential model keeps per contact
/// ([`TangentialModel::HISTORY`]; [`tangential_md`]'s nine). A store that keeps each contact's
/// history in one fixed slot (the wall contacts, a checkpoint's rows) holds this many.
pub const MAX_HISTORY: usize = 9;

/// One contact's history in a fixed slot of [`MAX_HISTORY`] reals: the law's
/// [`TangentialModel::HISTORY`] first, the rest zero.
pub type History = [f64; MAX_HISTORY];

/// The linear law's parameters of one material pair as the case resolves them (all absolute,
/// SI; src/case/resolve.rs). [`laws::linear`] checks them into its parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearParams<T = f64> {
    /// Normal stiffness, N/m.
    pub k_n: T,
    /// Tangential stiffness, N/m.
    pub k_t: T,
    /// Normal dashpot, N·s/m.
    pub eta_n: T,
    /// Tangential dashpot, N·s/m.
    pub eta_t: T,
}

/// The Hertz law's parameters of one material pair as the case resolves them (LIGGGHTS `model
/// hertz`; src/case/resolve.rs). [`laws::hertz`] checks them into its parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzParams<T = f64> {
    /// Effective Young's modulus E*, Pa.
    pub e_star: T,
    /// Effective shear modulus G*, Pa.
    pub g_star: T,
    /// β = ln e / √(ln² e + π²) (≤ 0).
    pub beta: T,
}

/// 1/k_t where k_t > 0, else 0 (a law without a tangential spring has nothing to reset).
#[inline(always)]
pub fn compliance<T: crate::physics::real::Real>(k_t: T) -> T {
    let zero = T::splat(0.0);
    T::select(k_t.gt(zero), T::splat(1.0) / k_t, zero)
}

/// A parameter a part's constructor refuses: its name and the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct BadParameter {
    /// The parameter (as in docs/case-reference.md where the case names it).
    pub name: &'static str,
    /// What is wrong with it.
    pub problem: String,
}

impl std::fmt::Display for BadParameter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.name, self.problem)
    }
}

/// `x` when it is finite and at least `min` (or above it, when `strict`), else the refusal.
pub(crate) fn checked(
    name: &'static str,
    x: f64,
    min: f64,
    strict: bool,
) -> Result<f64, BadParameter> {
    let ok = x.is_finite() && if strict { x > min } else { x >= min };
    if ok {
        Ok(x)
    } else {
        let bound = if strict { ">" } else { "≥" };
        Err(BadParameter {
            name,
            problem: format!("must be finite and {bound} {min}, got {x}"),
        })
    }
}
