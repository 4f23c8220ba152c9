//! The laws a case chooses with `[contact] law` (docs/case-reference.md), each a composition of
//! one model per role ([`super`]), and their construction from the parameters the case
//! resolves for a material pair (src/case/resolve.rs), each part checking its own.
//!
//! | `law`    | normal          | damping           | tangential        | cohesion, rolling |
//! |----------|-----------------|-------------------|-------------------|-------------------|
//! | `linear` | [`LinearNormal`] | [`ConstantDamping`] | [`LinearSpring`]  | none              |
//! | `hertz`  | [`HertzNormal`] | [`HertzDamping`]  | by `tangential`   | none              |
//!
//! The Hertz law's tangential model is the case's `[contact] tangential` ([`TangentialKind`]):
//! [`MindlinSpring`] (`history`, the default), [`RescaledSpring`] (`mindlin_rescale`),
//! [`RescaledForce`] (`mindlin_rescale_force`) or [`MindlinDeresiewicz`]
//! (`mindlin_deresiewicz`). The Coulomb rule (`coulomb_limit`) is the type `R` of each.
//!
//! [`TangentialKind`]: super::TangentialKind

use super::cohesion::NoCohesion;
use super::coulomb::{Coulomb, CoulombRule};
use super::damping_constant::ConstantDamping;
use super::damping_hertz::HertzDamping;
use super::law::Law;
use super::normal_hertz::HertzNormal;
use super::normal_linear::LinearNormal;
use super::rolling::NoRolling;
use super::tangential_linear::LinearSpring;
use super::tangential_md::MindlinDeresiewicz;
use super::tangential_mindlin::MindlinSpring;
use super::tangential_rescale::{RescaledForce, RescaledSpring};
use super::{BadParameter, HertzParams, LinearParams};

/// The linear spring–dashpot law with a tangential spring and Coulomb limit (seed eqs. 1–6).
pub type LinearLaw<R, T = f64> =
    Law<LinearNormal<T>, ConstantDamping<T>, LinearSpring<T>, Coulomb<R, T>, NoCohesion, NoRolling>;

/// The Hertz law with LIGGGHTS' normal model and damping and the tangential model `Tg`.
pub type HertzWith<Tg, R, T = f64> =
    Law<HertzNormal<T>, HertzDamping<T>, Tg, Coulomb<R, T>, NoCohesion, NoRolling>;

/// Hertz–Mindlin with LIGGGHTS' `model hertz tangential history` definitions.
pub type HertzLaw<R, T = f64> = HertzWith<MindlinSpring<T>, R, T>;

/// Hertz with LAMMPS' `mindlin_rescale`.
pub type HertzRescaleLaw<R, T = f64> = HertzWith<RescaledSpring<T>, R, T>;

/// Hertz with LAMMPS' `mindlin_rescale/force`.
pub type HertzRescaleForceLaw<R, T = f64> = HertzWith<RescaledForce<T>, R, T>;

/// Hertz with the Mindlin–Deresiewicz partial-slip model.
pub type HertzMdLaw<R, T = f64> = HertzWith<MindlinDeresiewicz<T>, R, T>;

/// The linear law of a pair with parameters `p` and friction `mu`.
pub fn linear<R: CoulombRule>(p: &LinearParams, mu: f64) -> Result<LinearLaw<R>, BadParameter> {
    Ok(Law {
        normal: LinearNormal::new(p.k_n)?,
        damping: ConstantDamping::new(p.eta_n, p.eta_t)?,
        tangential: LinearSpring::new(p.k_t)?,
        coulomb: Coulomb::new(mu)?,
        cohesion: NoCohesion,
        rolling: NoRolling,
    })
}

/// The Hertz law of a pair with parameters `p` and friction `mu`, its tangential model built
/// from G* by `tangential`.
pub fn hertz_with<Tg, R: CoulombRule>(
    p: &HertzParams,
    mu: f64,
    tangential: impl Fn(f64) -> Result<Tg, BadParameter>,
) -> Result<HertzWith<Tg, R>, BadParameter> {
    Ok(Law {
        normal: HertzNormal::new(p.e_star)?,
        damping: HertzDamping::new(p.beta)?,
        tangential: tangential(p.g_star)?,
        coulomb: Coulomb::new(mu)?,
        cohesion: NoCohesion,
        rolling: NoRolling,
    })
}

/// The Hertz law of a pair with parameters `p` and friction `mu` (LIGGGHTS' `tangential
/// history`).
pub fn hertz<R: CoulombRule>(p: &HertzParams, mu: f64) -> Result<HertzLaw<R>, BadParameter> {
    hertz_with(p, mu, MindlinSpring::new)
}

#[cfg(test)]
mod tests {
    use super::super::coulomb::{SpringLimit, TotalLimit};
    use super::super::law::{ContactLaw, Touch};
    use super::super::tangential_md::MindlinDeresiewicz;
    use super::super::tangential_rescale::{RescaledForce, RescaledSpring};
    use super::*;
    use crate::physics::conversions as cv;

    fn linear_params() -> LinearParams {
        LinearParams {
            k_n: 1e4,
            k_t: 2e3,
            eta_n: 0.3,
            eta_t: 0.1,
        }
    }

    #[test]
    fn zeroed_hertz_parameters_are_refused() {
        let zero = HertzParams {
            e_star: 0.0,
            g_star: 0.0,
            beta: 0.0,
        };
        assert_eq!(hertz::<TotalLimit>(&zero, 0.5).unwrap_err().name, "E*");
    }

    #[test]
    fn a_normal_impact_follows_seed_equation_one() {
        // Head on, no spin: F_n = k_n δ + η_n v_n, along −n; no tangential force.
        let law = linear::<SpringLimit>(&linear_params(), 0.5).unwrap();
        let touch = Touch {
            n: [0.0, 0.0, -1.0],
            overlap: 1e-5,
            v_rel: [0.0, 0.0, -2.0],
            r_eff: 0.0,
            m_eff: 0.0,
        };
        let mut shear = [0.0; 3];
        let out = law.forces(&touch, &mut shear[..], 1e-6, true);
        let f_n = 1e4 * 1e-5 + 0.3 * 2.0;
        assert!((out.f_n - f_n).abs() < 1e-15);
        assert_eq!(out.f, [0.0, 0.0, f_n]);
        assert_eq!(shear, [0.0; 3]);
        assert!(out.rolling.is_none());
    }

    #[test]
    fn the_hertz_coefficients_are_liggghts_definitions() {
        let p = HertzParams {
            e_star: cv::effective_modulus(1e8, 0.3, 1e8, 0.3),
            g_star: cv::effective_shear_modulus(1e8, 0.3, 1e8, 0.3),
            beta: cv::hertz_beta(0.5),
        };
        let law = hertz::<TotalLimit>(&p, 0.5).unwrap();
        let (delta, r, m) = (1e-6, 1e-3, 1e-4);
        let c = law.coefficients(delta, r, m);
        let a = (r * delta).sqrt();
        let (s_n, s_t) = (2.0 * p.e_star * a, 8.0 * p.g_star * a);
        let g = -2.0 * cv::SQRT_FIVE_OVER_SIX * p.beta;
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-12 * y.abs();
        assert!(close(c.elastic, 4.0 / 3.0 * p.e_star * a * delta));
        assert!(close(c.k_t, s_t) && close(c.inv_k_t, 1.0 / s_t));
        assert!(close(c.gamma_n, g * (s_n * m).sqrt()));
        assert!(close(c.gamma_t, g * (s_t * m).sqrt()));
    }

    #[test]
    fn each_composition_keeps_its_tangential_models_history() {
        assert_eq!(<LinearLaw<TotalLimit> as ContactLaw<f64>>::HISTORY, 3);
        assert_eq!(<HertzLaw<SpringLimit> as ContactLaw<f64>>::HISTORY, 3);
        assert_eq!(
            <HertzRescaleLaw<SpringLimit> as ContactLaw<f64>>::HISTORY,
            4
        );
        assert_eq!(
            <HertzRescaleForceLaw<TotalLimit> as ContactLaw<f64>>::HISTORY,
            4
        );
        assert_eq!(<HertzMdLaw<TotalLimit> as ContactLaw<f64>>::HISTORY, 9);
    }

    /// The work a driver does on one elastic Hertz contact (e = 1: no dashpot) moved around a
    /// closed loop of overlap δ and tangential displacement u, J: ∮ −F_t·du. Negative means the
    /// contact gave back more than it was given: energy created. Forward, the loop loads u at
    /// the small overlap δ₁, raises the overlap to δ₂ at that u, unloads u at δ₂ and lowers the
    /// overlap back, `cycles` times, in 2000 steps per leg; `reverse` starts at δ₂ (Thornton,
    /// Cummins & Cleary 2011's argument against a total spring whose stiffness changes during
    /// the contact).
    fn loop_work<Tg: Copy>(law: &HertzWith<Tg, TotalLimit>, cycles: usize, reverse: bool) -> f64
    where
        HertzWith<Tg, TotalLimit>: ContactLaw<f64>,
    {
        let (d1, d2, u1, steps) = (1e-6, 4e-6, 2e-7, 2000usize);
        let dt = 1e-9;
        let n = [0.0, 0.0, -1.0];
        let mut h = [0.0; super::super::MAX_HISTORY];
        let w = <HertzWith<Tg, TotalLimit> as ContactLaw<f64>>::HISTORY;
        let mut work = 0.0;
        let step = |overlap: f64, du: f64, h: &mut [f64], work: &mut f64| {
            let touch = Touch {
                n,
                overlap,
                v_rel: [du / dt, 0.0, 0.0],
                r_eff: 1e-3,
                m_eff: 1e-5,
            };
            let f = law.forces(&touch, &mut h[..w], dt, false).f;
            *work -= f[0] * du;
        };
        let legs: [(f64, f64, f64, f64); 4] = if reverse {
            [
                (d2, d2, 0.0, u1),
                (d2, d1, u1, u1),
                (d1, d1, u1, 0.0),
                (d1, d2, 0.0, 0.0),
            ]
        } else {
            [
                (d1, d1, 0.0, u1),
                (d1, d2, u1, u1),
                (d2, d2, u1, 0.0),
                (d2, d1, 0.0, 0.0),
            ]
        };
        for _ in 0..cycles {
            for (a, b, u_from, u_to) in legs {
                for k in 0..steps {
                    let s = (k as f64 + 0.5) / steps as f64;
                    step(
                        a + (b - a) * s,
                        (u_to - u_from) / steps as f64,
                        &mut h,
                        &mut work,
                    );
                }
            }
        }
        work
    }

    #[test]
    fn only_the_incremental_laws_create_no_energy_over_a_loading_unloading_loop() {
        let p = HertzParams {
            e_star: cv::effective_modulus(7e10, 0.3, 7e10, 0.3),
            g_star: cv::effective_shear_modulus(7e10, 0.3, 7e10, 0.3),
            beta: 0.0,
        };
        // The elastic energy the tangential spring holds at the loop's far corner, for scale.
        let a2 = (1e-3f64 * 4e-6).sqrt();
        let scale = 0.5 * 8.0 * p.g_star * a2 * 2e-7f64.powi(2);
        for mu in [0.3, 10.0] {
            let history = hertz::<TotalLimit>(&p, mu).unwrap();
            let rescale = hertz_with::<_, TotalLimit>(&p, mu, RescaledSpring::new).unwrap();
            let force = hertz_with::<_, TotalLimit>(&p, mu, RescaledForce::new).unwrap();
            let md = hertz_with::<_, TotalLimit>(&p, mu, MindlinDeresiewicz::new).unwrap();
            let works = [
                (
                    "history",
                    loop_work(&history, 3, true),
                    loop_work(&history, 3, false),
                ),
                (
                    "mindlin_rescale",
                    loop_work(&rescale, 3, true),
                    loop_work(&rescale, 3, false),
                ),
                (
                    "mindlin_rescale_force",
                    loop_work(&force, 3, true),
                    loop_work(&force, 3, false),
                ),
                (
                    "mindlin_deresiewicz",
                    loop_work(&md, 3, true),
                    loop_work(&md, 3, false),
                ),
            ];
            for (name, reverse, forward) in works {
                println!(
                    "μ = {mu}: {name}: driver's work {:.4e} / {:.4e} of the spring's energy",
                    reverse / scale,
                    forward / scale
                );
                // Round-off: 24 000 steps of ~1e-3 of the scale each.
                let created = reverse.min(forward) < -1e-9 * scale;
                // A spring of total displacement takes the stiffness of the moment: raising the
                // overlap at a held displacement raises its force for nothing, and unloading
                // gives that back. LAMMPS' rescale acts while the radius shrinks only, so it
                // does the same; a force built in increments does not.
                let total = matches!(name, "history" | "mindlin_rescale");
                assert_eq!(
                    created, total,
                    "{name} at μ = {mu}: {reverse:e}, {forward:e}"
                );
            }
        }
    }
}
