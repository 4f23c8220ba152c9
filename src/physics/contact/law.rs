//! The roles a contact law is composed of, and the one kernel that runs them in order for a
//! particle–particle or a particle–wall contact (the order of the module docs, [`super`]).
//!
//! Each role is a trait over the arithmetic `T` ([`Real`]: one `f64`, or several contacts side
//! by side), implemented by the parameter struct of one model: the kernel is generic over the
//! composition, so nothing is decided per contact and the batched pair pass runs each model's own
//! code on [`Lanes`](crate::physics::real::Lanes).

use super::coulomb::{Coulomb, CoulombRule};
use super::Coefficients;
use crate::physics::real::{cross, dot, PerLane, Real, LANES};

/// What the normal model gives at one overlap.
#[derive(Clone, Copy, Debug)]
pub struct NormalPart<T> {
    /// Elastic normal force, N.
    pub elastic: T,
    /// The contact's normal stiffness dF_el/dδ, N/m (what a damping model scales with).
    pub stiffness: T,
    /// The contact radius a, m, for a model that has one (Hertz: a = √(R*δ)); 0 otherwise.
    pub radius: T,
}

/// The elastic normal force (seed eq. 1 and its Hertz counterpart, docs/design.md).
pub trait NormalModel<T: Real>: Copy {
    /// Whether it needs the effective radius R* (the kernels then compute R* and m*).
    const SIZED: bool;
    /// Whether [`NormalPart::radius`] is the contact radius (a tangential model may need it).
    const HAS_RADIUS: bool;
    /// The elastic energy stored at an overlap as a share of F_el δ: ∫F_el dδ / (F_el δ).
    const ENERGY_SHARE: f64;
    /// The elastic force and stiffness at `overlap`, with the effective radius `r_eff` (R*).
    fn elastic(&self, overlap: T, r_eff: T) -> NormalPart<T>;
}

/// The normal and tangential dashpots.
pub trait DampingModel<T: Real>: Copy {
    /// Whether it needs the effective mass m*.
    const SIZED: bool;
    /// (γ_n, γ_t), N·s/m, from the normal stiffness `s_n`, the tangential stiffness `k_t` and the
    /// effective mass `m_eff` (m*).
    fn dashpots(&self, s_n: T, k_t: T, m_eff: T) -> (T, T);
}

/// The tangential force and the history it keeps per contact.
pub trait TangentialModel<T: Real>: Copy {
    /// Reals of history per contact (the spring ξ: 3; at most [`super::MAX_HISTORY`]).
    const HISTORY: usize;
    /// Whether it needs the normal model's contact radius.
    const NEEDS_RADIUS: bool;
    /// (k_t, 1/k_t or 0 where k_t = 0) at this contact: the stiffness the dashpot is scaled with
    /// (the no-slip stiffness of the Mindlin models).
    fn stiffness(&self, normal: &NormalPart<T>) -> (T, T);
    /// The tangential force on i, advancing `history` (its [`Self::HISTORY`] reals) by the slip
    /// `v_t` over `dt` (0: kept as it is), capped at `limit` = μ|F_n| under the Coulomb rule
    /// `R`. By default the total spring with history of [`super::tangential_history`]; a model
    /// with a loading history brings its own.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn force<R: CoulombRule>(
        &self,
        c: &Coefficients<T>,
        history: &mut [T],
        n: &[T; 3],
        v_t: &[T; 3],
        limit: T,
        dt: T,
    ) -> [T; 3] {
        let spring: &mut [T; 3] = (&mut history[..3]).try_into().expect("three reals");
        super::tangential_history::spring_force::<T, R>(c, spring, n, v_t, limit, dt)
    }
    /// The energy, J, the history holds when the contact ends (lost then), or `None` where it
    /// holds none at zero overlap (a stiffness that vanishes with the overlap).
    fn released(&self, history: &[T]) -> Option<T>;
    /// The elastic energy, J, the tangential history holds at this contact (coefficients `c`):
    /// ½ k_t |ξ|² for a spring, ½ |T|²/k_t for a force history.
    #[inline(always)]
    fn stored(&self, c: &Coefficients<T>, history: &[T]) -> T {
        T::splat(0.5)
            * c.k_t
            * (history[0] * history[0] + history[1] * history[1] + history[2] * history[2])
    }
    /// The history seen from the other body (the pair's order swapped): its vectors reversed,
    /// its magnitudes kept. By default the spring, three reals.
    #[inline(always)]
    fn swapped(history: &mut [f64]) {
        for x in &mut history[..3] {
            *x = -*x;
        }
    }
}

/// Cohesion: a pull subtracted from the normal force after the clip (a slot: no model yet).
pub trait CohesionModel<T: Real>: Copy {
    /// Reals of history per contact.
    const HISTORY: usize;
    /// The pull, N, at this contact, or `None` for no cohesion.
    fn pull(&self, touch: &Touch<T>, c: &Coefficients<T>) -> Option<T>;
}

/// Rolling resistance: a torque on i against the relative rolling (a slot: no model yet; the
/// first one adds the relative spin to [`Touch`]).
pub trait RollingModel<T: Real>: Copy {
    /// Reals of history per contact.
    const HISTORY: usize;
    /// The torque on i, N·m (−it on j), or `None` for no rolling resistance.
    fn torque(&self, touch: &Touch<T>, f_n: T) -> Option<[T; 3]>;
}

/// How a contact stands, whichever the body it touches: the normal n (from i towards the
/// contact), the overlap δ, the slip velocity v_rel of i's surface against the other's, and
/// the effective radius and mass (R*, m*; against a wall R* = r_i, m* = m_i; zero where the law
/// reads neither, [`ContactLaw::SIZED`]).
#[derive(Clone, Copy, Debug)]
pub struct Touch<T> {
    /// Unit normal from i towards the contact.
    pub n: [T; 3],
    /// Overlap, m.
    pub overlap: T,
    /// Velocity of i's surface relative to the other body's at the contact, m/s.
    pub v_rel: [T; 3],
    /// Effective radius R*, m.
    pub r_eff: T,
    /// Effective mass m*, kg.
    pub m_eff: T,
}

/// What one contact gives.
#[derive(Clone, Copy, Debug)]
pub struct Forces<T> {
    /// Force on i, N.
    pub f: [T; 3],
    /// n × F_t (the torque on i over its lever arm), N.
    pub nft: [T; 3],
    /// Normal force, N (positive = repulsive).
    pub f_n: T,
    /// The law's coefficients at this overlap.
    pub c: Coefficients<T>,
    /// The rolling torque on i ([`RollingModel`]), N·m.
    pub rolling: Option<[T; 3]>,
}

/// A contact law composed of one model per role (the order of [`super`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Law<N, D, Tg, C, Co, Ro> {
    /// The elastic normal force.
    pub normal: N,
    /// The dashpots.
    pub damping: D,
    /// The tangential force and its history.
    pub tangential: Tg,
    /// The Coulomb limit.
    pub coulomb: C,
    /// Cohesion.
    pub cohesion: Co,
    /// Rolling resistance.
    pub rolling: Ro,
}

/// A composed law as the kernels use it.
pub trait ContactLaw<T: Real>: Copy {
    /// Whether a contact needs R* and m* ([`Touch`]): two divisions per particle pair.
    const SIZED: bool;
    /// The normal elastic energy as a share of F_el δ ([`NormalModel::ENERGY_SHARE`]).
    const ENERGY_SHARE: f64;
    /// Reals of history per contact, all roles together.
    const HISTORY: usize;
    /// The coefficients at one overlap (normal, tangential stiffness, damping, in that order).
    fn coefficients(&self, overlap: T, r_eff: T, m_eff: T) -> Coefficients<T>;
    /// The forces of one contact, advancing its history (its [`Self::HISTORY`] reals) by `dt`
    /// (0: kept as it is).
    fn forces(&self, touch: &Touch<T>, history: &mut [T], dt: T, attraction: bool) -> Forces<T>;
    /// The energy the history holds when the contact ends ([`TangentialModel::released`]).
    fn released(&self, history: &[T]) -> Option<T>;
    /// The elastic energy the tangential history holds ([`TangentialModel::stored`]).
    fn stored(&self, c: &Coefficients<T>, history: &[T]) -> T;
    /// The history seen from the other body ([`TangentialModel::swapped`]).
    fn swapped(history: &mut [f64]);
}

impl<T, N, D, Tg, R, Co, Ro> ContactLaw<T> for Law<N, D, Tg, Coulomb<R, T>, Co, Ro>
where
    T: Real,
    N: NormalModel<T>,
    D: DampingModel<T>,
    Tg: TangentialModel<T>,
    R: CoulombRule,
    Co: CohesionModel<T>,
    Ro: RollingModel<T>,
{
    const SIZED: bool = N::SIZED || D::SIZED;
    const ENERGY_SHARE: f64 = N::ENERGY_SHARE;
    const HISTORY: usize = {
        let h = Tg::HISTORY + Co::HISTORY + Ro::HISTORY;
        assert!(h <= super::MAX_HISTORY, "more history than MAX_HISTORY");
        h
    };

    #[inline(always)]
    fn coefficients(&self, overlap: T, r_eff: T, m_eff: T) -> Coefficients<T> {
        const {
            assert!(
                !Tg::NEEDS_RADIUS || N::HAS_RADIUS,
                "this tangential model needs a normal model with a contact radius"
            )
        };
        let normal = self.normal.elastic(overlap, r_eff);
        let (k_t, inv_k_t) = self.tangential.stiffness(&normal);
        let (gamma_n, gamma_t) = self.damping.dashpots(normal.stiffness, k_t, m_eff);
        Coefficients {
            elastic: normal.elastic,
            gamma_n,
            k_t,
            inv_k_t,
            gamma_t,
            radius: normal.radius,
        }
    }

    /// The relative velocity split along the normal and in the tangent plane, the normal force,
    /// the Coulomb limit, the tangential force advancing the history, and the force on i.
    #[inline(always)]
    fn forces(&self, touch: &Touch<T>, history: &mut [T], dt: T, attraction: bool) -> Forces<T> {
        let c = self.coefficients(touch.overlap, touch.r_eff, touch.m_eff);
        let (n, v_rel) = (&touch.n, &touch.v_rel);
        let v_n = dot(v_rel, n);
        let v_t = [
            v_rel[0] - v_n * n[0],
            v_rel[1] - v_n * n[1],
            v_rel[2] - v_n * n[2],
        ];
        let mut f_n = normal_force(&c, v_n, attraction);
        if let Some(pull) = self.cohesion.pull(touch, &c) {
            f_n = f_n - pull;
        }
        let limit = self.coulomb.critical(f_n);
        let f_t = self.tangential.force::<R>(&c, history, n, &v_t, limit, dt);
        let f = [
            -f_n * n[0] + f_t[0],
            -f_n * n[1] + f_t[1],
            -f_n * n[2] + f_t[2],
        ];
        Forces {
            f,
            nft: cross(n, &f_t),
            f_n,
            c,
            rolling: self.rolling.torque(touch, f_n),
        }
    }

    #[inline(always)]
    fn released(&self, history: &[T]) -> Option<T> {
        self.tangential.released(history)
    }

    #[inline(always)]
    fn stored(&self, c: &Coefficients<T>, history: &[T]) -> T {
        self.tangential.stored(c, history)
    }

    #[inline(always)]
    fn swapped(history: &mut [f64]) {
        Tg::swapped(history)
    }
}

impl<N, D, Tg, C, Co, Ro> PerLane for Law<N, D, Tg, C, Co, Ro>
where
    N: PerLane,
    D: PerLane,
    Tg: PerLane,
    C: PerLane,
    Co: PerLane,
    Ro: PerLane,
{
    type Lanes = Law<N::Lanes, D::Lanes, Tg::Lanes, C::Lanes, Co::Lanes, Ro::Lanes>;

    #[inline(always)]
    fn splat(&self) -> Self::Lanes {
        Law {
            normal: self.normal.splat(),
            damping: self.damping.splat(),
            tangential: self.tangential.splat(),
            coulomb: self.coulomb.splat(),
            cohesion: self.cohesion.splat(),
            rolling: self.rolling.splat(),
        }
    }

    #[inline(always)]
    fn gather(each: [&Self; LANES]) -> Self::Lanes {
        Law {
            normal: N::gather(each.map(|l| &l.normal)),
            damping: D::gather(each.map(|l| &l.damping)),
            tangential: Tg::gather(each.map(|l| &l.tangential)),
            coulomb: C::gather(each.map(|l| &l.coulomb)),
            cohesion: Co::gather(each.map(|l| &l.cohesion)),
            rolling: Ro::gather(each.map(|l| &l.rolling)),
        }
    }
}

/// Normal force magnitude F_n = F_el + γ_n v_n (positive = repulsive; seed eq. 1), clipped at
/// zero when attraction is not allowed (LIGGGHTS `limitForce`; docs/design.md, "Normal force").
#[inline(always)]
pub fn normal_force<T: Real>(c: &Coefficients<T>, v_n: T, attraction: bool) -> T {
    let f = c.elastic + c.gamma_n * v_n;
    if attraction {
        f
    } else {
        let zero = T::splat(0.0);
        T::select(f.gt(zero), f, zero)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::contact::compliance;

    #[test]
    fn clipping_only_when_asked() {
        let c = Coefficients {
            elastic: 1.0,
            gamma_n: 2.0,
            k_t: 0.0,
            inv_k_t: compliance(0.0),
            gamma_t: 0.0,
            radius: 0.0,
        };
        assert_eq!(normal_force(&c, -1.0, true), -1.0);
        assert_eq!(normal_force(&c, -1.0, false), 0.0);
        assert_eq!(normal_force(&c, 1.0, false), 3.0);
    }
}
