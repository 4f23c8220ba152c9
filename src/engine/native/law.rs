//! The contact law of one material pair as the force passes use it: the parameters flattened
//! once per pair, and the forces of one contact from its normal, overlap and relative velocity,
//! written once for one contact (`f64`) and for several side by side ([`Lanes`]).
//!
//! [`Lanes`]: crate::physics::real::Lanes

use crate::case::PairParams;
use crate::physics::contact::{
    compliance, hertz_coefficients, linear_coefficients, normal_force, tangential_force,
    Coefficients, CoulombLimit, HertzParams, LinearParams,
};
use crate::physics::real::{cross, dot, Real};

/// The parameters of one material pair, flattened for the force loops (per lane, for the
/// batched pair pass).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct LawParams<T = f64> {
    pub k_n: T,
    pub k_t: T,
    /// [`compliance`]`(k_t)`, computed once per pair rather than once per contact.
    pub inv_k_t: T,
    pub eta_n: T,
    pub eta_t: T,
    pub e_star: T,
    pub g_star: T,
    pub beta: T,
    pub mu: T,
}

impl LawParams {
    /// The flattened law of a resolved pair; all zero for a pair the case never brings into
    /// contact.
    pub fn of(p: Option<&PairParams>) -> LawParams {
        let Some(p) = p else {
            return LawParams::default();
        };
        let mut out = LawParams {
            mu: p.mu,
            ..LawParams::default()
        };
        if let Some(l) = p.linear {
            out.k_n = l.k_n;
            out.k_t = l.k_t;
            out.inv_k_t = compliance(l.k_t);
            out.eta_n = l.eta_n;
            out.eta_t = l.eta_t;
        }
        if let Some(h) = p.hertz {
            out.e_star = h.e_star;
            out.g_star = h.g_star;
            out.beta = h.beta;
        }
        out
    }
}

impl<T: Real> LawParams<T> {
    /// The coefficients at one overlap, for the Hertz law (with R* and m*) or the linear one.
    #[inline(always)]
    pub fn coefficients(&self, hertz: bool, overlap: T, r_eff: T, m_eff: T) -> Coefficients<T> {
        if hertz {
            let p = HertzParams {
                e_star: self.e_star,
                g_star: self.g_star,
                beta: self.beta,
            };
            hertz_coefficients(&p, overlap, r_eff, m_eff)
        } else {
            let p = LinearParams {
                k_n: self.k_n,
                k_t: self.k_t,
                eta_n: self.eta_n,
                eta_t: self.eta_t,
            };
            linear_coefficients(&p, self.inv_k_t, overlap)
        }
    }
}

/// The forces of one contact, given its coefficients: the relative velocity split along the
/// normal and in the tangent plane, the normal force, the tangential spring advanced.
/// Returns (force on i, n × F_t, F_n).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn contact_forces<T: Real>(
    c: &Coefficients<T>,
    mu: T,
    attraction: bool,
    n: &[T; 3],
    v_rel: &[T; 3],
    shear: &mut [T; 3],
    dt: T,
    coulomb: CoulombLimit,
) -> ([T; 3], [T; 3], T) {
    let v_n = dot(v_rel, n);
    let v_t = [
        v_rel[0] - v_n * n[0],
        v_rel[1] - v_n * n[1],
        v_rel[2] - v_n * n[2],
    ];
    let f_n = normal_force(c, v_n, attraction);
    let f_t = tangential_force(c, shear, n, &v_t, f_n, mu, dt, coulomb);
    let f = [
        -f_n * n[0] + f_t[0],
        -f_n * n[1] + f_t[1],
        -f_n * n[2] + f_t[2],
    ];
    (f, cross(n, &f_t), f_n)
}

/// The coefficients and forces of one contact under `law`.
/// Returns (force on i, n × F_t, F_n, the law's coefficients at this overlap).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn contact(
    law: &LawParams,
    hertz: bool,
    attraction: bool,
    n: &[f64; 3],
    overlap: f64,
    v_rel: &[f64; 3],
    r_eff: f64,
    m_eff: f64,
    shear: &mut [f64; 3],
    dt: f64,
    coulomb: CoulombLimit,
) -> ([f64; 3], [f64; 3], f64, Coefficients) {
    let c = law.coefficients(hertz, overlap, r_eff, m_eff);
    let (f, nft, f_n) = contact_forces(&c, law.mu, attraction, n, v_rel, shear, dt, coulomb);
    (f, nft, f_n, c)
}

/// The rate at which one contact dissipates energy, W: the power the contact force takes out of
/// the relative motion, less what goes into its springs. Normal: (F_n − F_elastic)·δ̇ (the dashpot,
/// or the spring energy lost while the force is clipped at zero); tangential: −F_t·v_t less the
/// change of the spring energy ½k_t|ξ|² over the step (the dashpot while sticking, Coulomb sliding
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
    shear_before: &[f64; 3],
    shear_after: &[f64; 3],
    dt: f64,
) -> f64 {
    let v_n = dot(v_rel, n);
    // −F·v_rel over the contact: the normal part of F on i is −F_n n, so −F·v_rel = F_n v_n − F_t·v_t.
    let work = -dot(f, v_rel);
    let spring = 0.5 * c.k_t * (dot(shear_after, shear_after) - dot(shear_before, shear_before));
    debug_assert!(f_n.is_finite());
    work - c.elastic * v_n - spring / dt
}
