//! Every conversion between physical targets and contact-law parameters, in one place.
//!
//! The engines (native, and the LIGGGHTS and YADE writers) call these; nothing is derived twice.
//! Each formula carries its source.

use std::f64::consts::PI;

/// √(5/6), the factor in LIGGGHTS' Hertz damping (LIGGGHTS-PUBLIC `src/normal_model_hertz.h`,
/// `sqrtFiveOverSix`; Tsuji, Tanaka & Ishida 1992).
pub const SQRT_FIVE_OVER_SIX: f64 = 0.912_870_929_175_276_9;

/// Mass of a sphere, m = ρ·4/3·π·r³.
pub fn sphere_mass(density: f64, radius: f64) -> f64 {
    density * 4.0 / 3.0 * PI * radius.powi(3)
}

/// Moment of inertia of a solid sphere, I = 2/5·m·r².
pub fn sphere_inertia(mass: f64, radius: f64) -> f64 {
    0.4 * mass * radius * radius
}

/// Reduced mass m* = m_i m_j / (m_i + m_j); a wall (infinite mass) gives m* = m_i.
pub fn reduced_mass(m_i: f64, m_j: Option<f64>) -> f64 {
    match m_j {
        Some(m_j) => m_i * m_j / (m_i + m_j),
        None => m_i,
    }
}

/// Damping ratio of the linear spring–dashpot from the restitution (unclipped law):
/// ζ = −ln e / √(π² + ln² e) (docs/design.md, "Linear model reference results"; e = 1 gives 0).
pub fn damping_ratio_from_restitution(e: f64) -> f64 {
    let l = e.ln();
    -l / (PI * PI + l * l).sqrt()
}

/// Restitution of the unclipped linear spring–dashpot: e = exp(−πζ/√(1−ζ²)) (docs/design.md;
/// docs/verification.md §2). Valid for ζ < 1.
pub fn restitution_from_damping_ratio(zeta: f64) -> f64 {
    (-PI * zeta / (1.0 - zeta * zeta).sqrt()).exp()
}

/// Dashpot coefficient η = 2ζ√(m* k) (N·s/m) of a linear spring of stiffness k.
pub fn dashpot_from_damping_ratio(zeta: f64, m_eff: f64, k: f64) -> f64 {
    2.0 * zeta * (m_eff * k).sqrt()
}

/// Damping ratio ζ = η / (2√(m* k)).
pub fn damping_ratio_from_dashpot(eta: f64, m_eff: f64, k: f64) -> f64 {
    eta / (2.0 * (m_eff * k).sqrt())
}

/// Normal stiffness of the linear law that gives collision time t_c with restitution e
/// (unclipped): k_n = m*(π² + ln² e)/t_c², from t_c = π/√(k_n/m* − (η_n/2m*)²) with
/// η_n = 2ζ√(m* k_n) (docs/design.md; the same relation as YADE's ViscElMat, docs/verification.md §3).
pub fn stiffness_from_collision_time(m_eff: f64, t_c: f64, e: f64) -> f64 {
    let l = e.ln();
    m_eff * (PI * PI + l * l) / (t_c * t_c)
}

/// Collision time of the unclipped linear law, t_c = π/√(k_n/m* − (η_n/2m*)²) (docs/design.md).
/// Returns infinity for an overdamped contact.
pub fn linear_collision_time(k_n: f64, eta_n: f64, m_eff: f64) -> f64 {
    let w2 = k_n / m_eff - (eta_n / (2.0 * m_eff)).powi(2);
    if w2 > 0.0 {
        PI / w2.sqrt()
    } else {
        f64::INFINITY
    }
}

/// Restitution and duration of the linear law when the normal force is clipped at zero (no
/// attraction): the contact ends when k δ + η δ̇ first reaches zero, before the overlap does.
/// With δ(t) = (v₀/ω_d) e^{−ζω₀t} sin(ω_d t), the force vanishes where
/// tan(ω_d t*) = 2ζ√(1−ζ²)/(2ζ² − 1) (the first zero, ω_d t* in (0, π)), and e = −δ̇(t*)/v₀. Derived
/// here; docs/verification.md §2 quotes e = 0.550283 for a target of 0.5.
pub fn clipped_linear_restitution(zeta: f64) -> (f64, f64) {
    // Time in units of 1/ω₀; returns (e, t* ω₀).
    if zeta <= 0.0 {
        return (1.0, PI);
    }
    let s = (1.0 - zeta * zeta).sqrt();
    // The first force zero ω_d t* in (0, π): sin x ∝ 2ζs, cos x ∝ 2ζ² − 1.
    let x = (2.0 * zeta * s).atan2(2.0 * zeta * zeta - 1.0);
    let t = x / s;
    let vel = (-zeta * t).exp() * (x.cos() - zeta / s * x.sin());
    (-vel, t)
}

/// Effective Young's modulus E* = 1/((1−ν₁²)/E₁ + (1−ν₂²)/E₂) (Hertz; docs/verification.md §1;
/// LIGGGHTS `Yeff` in `src/contact_model_constants.h`/`global_properties.cpp`).
pub fn effective_modulus(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    1.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)
}

/// Effective shear modulus G* = 1/(2(2−ν₁)(1+ν₁)/E₁ + 2(2−ν₂)(1+ν₂)/E₂) (Mindlin; LIGGGHTS
/// `Geff` in `src/global_properties.cpp`).
pub fn effective_shear_modulus(e1: f64, nu1: f64, e2: f64, nu2: f64) -> f64 {
    1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / e1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / e2)
}

/// LIGGGHTS' Hertz damping factor β = ln e / √(ln² e + π²) (negative; LIGGGHTS-PUBLIC
/// `src/global_properties.cpp`, `betaeff`; docs/verification.md §2).
pub fn hertz_beta(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + PI * PI).sqrt()
}

/// Hertz contact time at impact speed v: t_c = 2.868 (m*² / (R* E*² v))^(1/5)
/// (docs/verification.md §1, Chung & Ooi 2011).
pub fn hertz_collision_time(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

/// Hertz peak overlap δ_max = (15 m* v² / (16 E* √R*))^(2/5) (docs/verification.md §1).
pub fn hertz_max_overlap(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4)
}

/// Hertz peak force F_max = 4/3 E* √R* δ_max^(3/2) (docs/verification.md §1).
pub fn hertz_max_force(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    4.0 / 3.0 * e_star * r_eff.sqrt() * hertz_max_overlap(m_eff, r_eff, e_star, v).powf(1.5)
}

/// Rayleigh time T_R = πR√(ρ/G) / (0.1631ν + 0.8766), G = E/(2(1+ν)) (Li, Xu & Thornton 2005;
/// the usual DEM time-step bound for Hertz contacts).
pub fn rayleigh_time(radius: f64, density: f64, youngs: f64, poisson: f64) -> f64 {
    let g = youngs / (2.0 * (1.0 + poisson));
    PI * radius * (density / g).sqrt() / (0.1631 * poisson + 0.8766)
}

/// YADE 2023.02's Hertz contact radius against a facet, as a fraction of the sphere's radius r:
/// `Ig2_Facet_Sphere_ScGeom` gives the facet the radius 2r and the sphere r
/// (yade `pkg/dem/Ig2_Facet_Sphere_ScGeom.cpp`, `radius1 = 2 * sphereRadius`), and
/// `Ip2_FrictMat_FrictMat_MindlinPhys` takes R = D_a D_b/(D_a + D_b) (`pkg/dem/HertzMindlin.cpp`):
/// 2r·r/3r = 2r/3. LIGGGHTS and native use R* = r against any wall. (`utils.wall`,
/// `Ig2_Wall_Sphere_ScGeom`, gives both the radius r: R = r/2.)
pub const YADE_FACET_RADIUS_RATIO: f64 = 2.0 / 3.0;

/// YADE 2023.02's Hertz normal coefficient kno = 4/3 E* √R, F_n = kno δ^{3/2}, with
/// E* = E_a E_b/((1−ν_a²)E_b + (1−ν_b²)E_a) — the standard E* ([`effective_modulus`]) — and R YADE's
/// contact radius (`Ip2_FrictMat_FrictMat_MindlinPhys::go`, yade `pkg/dem/HertzMindlin.cpp`).
pub fn yade_mindlin_kno(e_a: f64, nu_a: f64, e_b: f64, nu_b: f64, r: f64) -> f64 {
    4.0 / 3.0 * effective_modulus(e_a, nu_a, e_b, nu_b) * r.sqrt()
}

/// YADE 2023.02's Mindlin shear coefficient kso = 2√(4R) Ḡ/(2 − ν̄), k_s = kso √δ, with the
/// *mean* shear modulus Ḡ = (G_a + G_b)/2, G = E/(2(1+ν)), and mean Poisson ratio
/// ν̄ = (ν_a + ν_b)/2 (`Ip2_FrictMat_FrictMat_MindlinPhys::go`, yade `pkg/dem/HertzMindlin.cpp`).
/// LIGGGHTS' k_t = 8G*√(R*δ) ([`effective_shear_modulus`]) is the same for two equal materials
/// (G* = G/(2(2−ν))), not for different ones.
pub fn yade_mindlin_kso(e_a: f64, nu_a: f64, e_b: f64, nu_b: f64, r: f64) -> f64 {
    let g = 0.5 * (e_a / (2.0 * (1.0 + nu_a)) + e_b / (2.0 * (1.0 + nu_b)));
    let nu = 0.5 * (nu_a + nu_b);
    2.0 * (4.0 * r).sqrt() * g / (2.0 - nu)
}

/// YADE's `betan`, `betas` (`Ip2_FrictMat_FrictMat_MindlinPhys`) that give LIGGGHTS' Hertz
/// damping. YADE: c_n = 2β_n√(m̄ k_n), k_n = 3/2 kno √δ = 2E*√(Rδ) (`Law2_ScGeom_MindlinPhys_Mindlin::go`,
/// `Cn_crit = 2 sqrt(mbar kn)`, `cn = Cn_crit betan`; the same with k_s, β_s for the shear dashpot;
/// m̄ the moving body's mass against a fixed one, else m₁m₂/(m₁+m₂)). LIGGGHTS:
/// γ_n = −2√(5/6)β√(S_n m*), S_n = 2E*√(R*δ) (`src/normal_model_hertz.h`). With YADE's k_n equal to
/// S_n (same E*√R) the two agree for β_n = −√(5/6)β, `beta` = ln e/√(ln²e + π²) ([`hertz_beta`]):
/// 0.196681 for e = 0.5.
pub fn yade_mindlin_damping(beta: f64) -> f64 {
    -SQRT_FIVE_OVER_SIX * beta
}

/// The compliance c_w = (1−ν_w²)/E_w a YADE wall material must have so that YADE's kno against
/// that wall, whose contact radius is `radius_ratio`·r, equals native's 4/3 E*√r (R* = r).
///
/// Derivation: 4/3 E*_Y √(ρr) = 4/3 E* √r gives E*_Y = E*/√ρ, and YADE's
/// 1/E*_Y = (1−ν_p²)/E_p + c_w, so c_w = √ρ/E* − (1−ν_p²)/E_p, with E_p, ν_p the particle's
/// material and E* native's pair modulus. For a wall of the particle's own material
/// (E* = E′/2, E′ = E/(1−ν²)) and ν_w = ν: E_w/E = 1/(2√ρ − 1) = 1.57980 for facets (ρ = 2/3)
/// and 2.41421 = 1 + √2 for `utils.wall` (ρ = 1/2), the factors docs/engines.md measured. c_w ≤ 0 means
/// no wall material can do it: native's wall is more than 1/(1/√ρ − 1) = 4.45× (facets) stiffer
/// than the particle in E/(1−ν²).
pub fn yade_wall_compliance(e_p: f64, nu_p: f64, e_star: f64, radius_ratio: f64) -> f64 {
    radius_ratio.sqrt() / e_star - (1.0 - nu_p * nu_p) / e_p
}

/// The Poisson ratio ν_w of a YADE wall material of compliance `compliance` = (1−ν_w²)/E_w
/// ([`yade_wall_compliance`]) that makes YADE's kso against that wall (contact radius ρr) equal to
/// native's 8G*√r.
///
/// Derivation: [`yade_mindlin_kso`] = 4√(ρr) Ḡ/(2 − ν̄) = 8G*√r gives Ḡ/(2 − ν̄) = T = 2G*/√ρ.
/// With E_w = (1−ν_w²)/c_w, G_w = E_w/(2(1+ν_w)) = (1−ν_w)/(2c_w), so
/// (G_p + (1−ν_w)/(2c_w))/2 = T(2 − (ν_p + ν_w)/2), linear in ν_w:
/// ν_w = (4T − Tν_p − G_p − 1/(2c_w)) / (T − 1/(2c_w)), G_p = E_p/(2(1+ν_p)). A material needs
/// ν_w in (−1, 1) (E_w > 0, G_w > 0); the caller checks.
pub fn yade_wall_poisson(
    e_p: f64,
    nu_p: f64,
    g_star: f64,
    compliance: f64,
    radius_ratio: f64,
) -> f64 {
    let t = 2.0 * g_star / radius_ratio.sqrt();
    let g_p = e_p / (2.0 * (1.0 + nu_p));
    let h = 0.5 / compliance;
    (4.0 * t - t * nu_p - g_p - h) / (t - h)
}

/// A normal impact of the linear spring–dashpot in units of 1/ω₀, ω₀ = √(k_n/m*): the
/// restitution and ω₀ × the duration of the overlap (what `metrics::impact` measures: the gap's
/// zero crossings). Unclipped: e = exp(−πζ/√(1−ζ²)), ω₀t_c = π/√(1−ζ²) (docs/design.md). Clipped
/// ([`clipped_linear_restitution`]): the force reaches zero at ω₀t* while the spheres still
/// overlap by δ(t*), and they separate at the constant speed e v₀, so the overlap lasts
/// ω₀t* + ω₀δ(t*)/(e v₀), with ω₀δ(t*)/v₀ = e^{−ζω₀t*} sin(ω_d t*)/√(1−ζ²). Derived here.
pub fn linear_impact(zeta: f64, clipped: bool) -> (f64, f64) {
    let s = (1.0 - zeta * zeta).sqrt();
    if !clipped {
        return (restitution_from_damping_ratio(zeta), PI / s);
    }
    let (e, t) = clipped_linear_restitution(zeta);
    let overlap = (-zeta * t).exp() * (s * t).sin() / s;
    (e, t + overlap / e)
}

/// The damping ratio ζ whose [`linear_impact`] restitution is `e` (bisection; e in (0, 1]).
/// Unclipped this is [`damping_ratio_from_restitution`]; clipped, the inverse of the clipped
/// closed form (docs/verification.md §2: 0.550283 for ζ of 0.5, so a target 0.550283 gives ζ(0.5)).
/// `None` when no ζ < 1 gives so low a clipped restitution.
pub fn linear_damping_ratio_for(e: f64, clipped: bool) -> Option<f64> {
    if !clipped {
        return Some(damping_ratio_from_restitution(e));
    }
    let hi = 1.0 - 1e-9;
    if e >= 1.0 {
        return Some(0.0);
    }
    if linear_impact(hi, true).0 > e {
        return None;
    }
    // e(ζ) falls monotonically from 1 at ζ = 0.
    Some(bisect(0.0, hi, |z| linear_impact(z, true).0 - e))
}

/// The time unit T = δ_s/v of a Hertz impact at speed v, δ_s = (m* v²/K)^(2/5), K = 4/3 E*√R*
/// (the elastic force K δ^{3/2}): in these units the impact of [`hertz_impact`] is the same for
/// every mass, radius, modulus and speed.
pub fn hertz_time_scale(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    let k = 4.0 / 3.0 * e_star * r_eff.sqrt();
    (m_eff * v * v / k).powf(0.4) / v
}

/// Steps per unit of dimensionless time in [`hertz_impact`] (halving it moves e and the duration by
/// under 5e-7, the x^{1/4} of the damping at the ends limiting RK4's order; the unit test checks it).
const HERTZ_STEPS_PER_UNIT: f64 = 4000.0;

/// A normal impact of the Hertz law with LIGGGHTS' damping, in the units of
/// [`hertz_time_scale`]: the restitution and the duration of the overlap.
///
/// LIGGGHTS (`normal_model_hertz.h`): F = K δ^{3/2} + γ_n δ̇, K = 4/3 E*√R*,
/// γ_n = −2√(5/6) β √(S_n m*), S_n = 2E*√(R*δ) = 3/2 K √δ. With δ = δ_s x and t = T τ
/// (m* δ_s/T² = K δ_s^{3/2}, δ_s/T = v) this is x″ = −x^{3/2} − √5 |β| x^{1/4} x′, x(0) = 0,
/// x′(0) = 1: the same for every size and speed, which is why the law's e does not depend on
/// speed. `clipped`: the force is held at zero once it would pull (LIGGGHTS `limitForce on`,
/// YADE), from where the spheres separate at constant speed. Integrated by RK4 and the ends
/// interpolated linearly within a step (the overlap's zero; clipped, the force's zero, then
/// the free flight x/|x′|). Derived here; docs/verification.md §2 quotes the clipped values.
pub fn hertz_impact(beta: f64, clipped: bool) -> (f64, f64) {
    hertz_impact_with_step(beta, clipped, 1.0 / HERTZ_STEPS_PER_UNIT)
}

fn hertz_impact_with_step(beta: f64, clipped: bool, h: f64) -> (f64, f64) {
    let c = 5f64.sqrt() * beta.abs();
    let acc = |x: f64, v: f64| {
        let x = x.max(0.0);
        -x.powf(1.5) - c * x.powf(0.25) * v
    };
    // The force per K δ_s^{3/2}: positive while it pushes.
    let push = |x: f64, v: f64| {
        let x = x.max(0.0);
        x.powf(1.5) + c * x.powf(0.25) * v
    };
    let (mut x, mut v, mut t) = (0.0f64, 1.0f64, 0.0f64);
    loop {
        let (k1x, k1v) = (v, acc(x, v));
        let (k2x, k2v) = (v + 0.5 * h * k1v, acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v));
        let (k3x, k3v) = (v + 0.5 * h * k2v, acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v));
        let (k4x, k4v) = (v + h * k3v, acc(x + h * k3x, v + h * k3v));
        let xn = x + h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        let vn = v + h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        if clipped && t > 0.0 && push(xn, vn) <= 0.0 {
            // The force's zero within the step, then free flight out of the overlap.
            let (f0, f1) = (push(x, v), push(xn, vn));
            let s = f0 / (f0 - f1);
            let (xe, ve) = (x + s * (xn - x), v + s * (vn - v));
            return (-ve, t + s * h + xe / -ve);
        }
        if xn <= 0.0 && t > 0.0 {
            let s = x / (x - xn);
            return (-(v + s * (vn - v)), t + s * h);
        }
        (x, v, t) = (xn, vn, t + h);
    }
}

/// The `coefficientRestitution` e_in to give LIGGGHTS' Hertz law (β = [`hertz_beta`](e_in)) so
/// that the impact rebounds at e ([`hertz_impact`]; bisection). Unclipped the two agree to a
/// few 1e-4 (docs/verification.md §2: within 1e-3); clipped, e_in is lower (docs/verification.md §2: an
/// input of 0.5 gives 0.550). `None` when no e_in > 0 gives so low an e.
pub fn hertz_restitution_input(e: f64, clipped: bool) -> Option<f64> {
    if e >= 1.0 {
        return Some(1.0);
    }
    let lo = 1e-6;
    if hertz_impact(hertz_beta(lo), clipped).0 > e {
        return None;
    }
    // The rebound grows monotonically with e_in.
    Some(bisect(lo, 1.0, |x| {
        e - hertz_impact(hertz_beta(x), clipped).0
    }))
}

/// A root of f in [a, b], where f(a) ≤ 0 ≤ f(b) (or the reverse), to 1e-13 of the interval.
fn bisect(mut a: f64, mut b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let fa = f(a);
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if (f(m) <= 0.0) == (fa <= 0.0) {
            a = m;
        } else {
            b = m;
        }
        if b - a < 1e-13 * b.abs().max(1e-300) {
            break;
        }
    }
    0.5 * (a + b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restitution_round_trip() {
        for e in [0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 1.0] {
            let z = damping_ratio_from_restitution(e);
            assert!((restitution_from_damping_ratio(z) - e).abs() < 1e-14);
        }
        // docs/engines.md: e = 0.5 → ζ = 0.215454.
        assert!((damping_ratio_from_restitution(0.5) - 0.215_454).abs() < 1e-6);
    }

    #[test]
    fn clipped_value_from_verification_md() {
        // docs/verification.md §2: target 0.5, clipped law → 0.550283.
        let (e, _) = clipped_linear_restitution(damping_ratio_from_restitution(0.5));
        assert!((e - 0.550_283).abs() < 1e-6, "{e}");
        assert_eq!(clipped_linear_restitution(0.0).0, 1.0);
    }

    #[test]
    fn collision_time_inverts_stiffness() {
        let m = 1.308_997e-3;
        let e = 0.5;
        let k = stiffness_from_collision_time(m, 1e-3, e);
        let eta = dashpot_from_damping_ratio(damping_ratio_from_restitution(e), m, k);
        assert!((linear_collision_time(k, eta, m) - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn hertz_chung_ooi_test1_glass() {
        // docs/verification.md §1 test 1: glass δ_max = 274.1 µm, F_max = 10.70 kN, t_c = 40.34 µs.
        let r = 0.01;
        let m = sphere_mass(2800.0, r);
        let es = effective_modulus(4.8e10, 0.2, 4.8e10, 0.2);
        let (me, re) = (m / 2.0, r / 2.0);
        let v = 20.0;
        assert!((hertz_max_overlap(me, re, es, v) - 274.1e-6).abs() < 0.2e-6);
        assert!((hertz_max_force(me, re, es, v) - 10.70e3).abs() < 10.0);
        assert!((hertz_collision_time(me, re, es, v) - 40.34e-6).abs() < 0.05e-6);
    }

    #[test]
    fn yade_wall_factors_from_engines_md() {
        // docs/engines.md: a wall of the particles' own material needs E × 2.41421 as `utils.wall`
        // (R = r/2) and × 1.57980 as a facet (R = 2r/3), whatever ν.
        for nu in [0.0, 0.23, 0.3, 0.45] {
            let e = 7.0e10;
            let e_star = effective_modulus(e, nu, e, nu);
            for (ratio, factor) in [(0.5, 2.414_21), (YADE_FACET_RADIUS_RATIO, 1.579_80)] {
                let c = yade_wall_compliance(e, nu, e_star, ratio);
                let e_w = (1.0 - nu * nu) / c;
                assert!((e_w / e - factor).abs() < 1e-5, "{nu} {ratio}: {}", e_w / e);
            }
        }
        // A wall more than 4.45× stiffer than the particle cannot be matched on a facet.
        let e_star = effective_modulus(1e8, 0.3, 5e8, 0.3);
        assert!(yade_wall_compliance(1e8, 0.3, e_star, YADE_FACET_RADIUS_RATIO) < 0.0);
    }

    #[test]
    fn yade_wall_material_restores_native_stiffness() {
        // Particle E = 1e8, ν = 0.3 against a wall E = 2e8, ν = 0.25, r = 5 mm: the solved YADE
        // wall material gives kno = 4/3 E*√r and kso = 8G*√r against a facet.
        let (e_p, nu_p, e_w, nu_w, r) = (1e8, 0.3, 2e8, 0.25, 5e-3);
        let e_star = effective_modulus(e_p, nu_p, e_w, nu_w);
        let g_star = effective_shear_modulus(e_p, nu_p, e_w, nu_w);
        let rho = YADE_FACET_RADIUS_RATIO;
        let c = yade_wall_compliance(e_p, nu_p, e_star, rho);
        let nu_y = yade_wall_poisson(e_p, nu_p, g_star, c, rho);
        assert!(nu_y > -1.0 && nu_y < 1.0, "{nu_y}");
        let e_y = (1.0 - nu_y * nu_y) / c;
        let kno = yade_mindlin_kno(e_p, nu_p, e_y, nu_y, rho * r);
        let kso = yade_mindlin_kso(e_p, nu_p, e_y, nu_y, rho * r);
        assert!((kno / (4.0 / 3.0 * e_star * r.sqrt()) - 1.0).abs() < 1e-12);
        assert!((kso / (8.0 * g_star * r.sqrt()) - 1.0).abs() < 1e-12);
        // Two equal materials: YADE's mean-G rule equals LIGGGHTS' G*.
        let kso_pp = yade_mindlin_kso(e_p, nu_p, e_p, nu_p, r);
        let g_pp = effective_shear_modulus(e_p, nu_p, e_p, nu_p);
        assert!((kso_pp / (8.0 * g_pp * r.sqrt()) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn yade_damping_from_engines_md() {
        // docs/engines.md: e = 0.5 → √(5/6)|β| = 0.196681.
        assert!((yade_mindlin_damping(hertz_beta(0.5)) - 0.196_681).abs() < 1e-6);
    }

    #[test]
    fn linear_impact_inverts() {
        for clipped in [false, true] {
            for e in [0.3, 0.5, 0.9, 0.99] {
                let z = linear_damping_ratio_for(e, clipped).unwrap();
                assert!(
                    (linear_impact(z, clipped).0 - e).abs() < 1e-10,
                    "{e} {clipped}"
                );
            }
        }
        // docs/verification.md §2: ζ(0.5) clipped rebounds at 0.550283.
        let z = damping_ratio_from_restitution(0.5);
        assert!((linear_damping_ratio_for(0.550_283, true).unwrap() - z).abs() < 1e-5);
        let (_, t) = linear_impact(z, false);
        assert!((t - PI / (1.0 - z * z).sqrt()).abs() < 1e-15);
    }

    #[test]
    fn hertz_impact_against_closed_forms() {
        // Elastic: the duration is Chung & Ooi's 2.868 (m*²/(R*E*²v))^(1/5) (docs/verification.md §1),
        // whose constant is given to four digits.
        let (m, r, es, v) = (1e-3, 2e-3, 1e9, 1.5);
        let (e, tau) = hertz_impact(0.0, false);
        assert!((e - 1.0).abs() < 1e-9, "{e}");
        let t = tau * hertz_time_scale(m, r, es, v);
        assert!(
            (t / hertz_collision_time(m, r, es, v) - 1.0).abs() < 2e-4,
            "{t}"
        );
        // docs/verification.md §2: unclipped, e equals the input within 1e-3; clipped, the input
        // 0.1, 0.3, 0.5, 0.7, 0.9 gives 0.253, 0.397, 0.550, 0.718, 0.902.
        for (e_in, clipped_e) in [
            (0.1, 0.253),
            (0.3, 0.397),
            (0.5, 0.550),
            (0.7, 0.718),
            (0.9, 0.902),
        ] {
            let b = hertz_beta(e_in);
            assert!((hertz_impact(b, false).0 - e_in).abs() < 1e-3);
            assert!((hertz_impact(b, true).0 - clipped_e).abs() < 5e-4, "{e_in}");
            let back = hertz_restitution_input(hertz_impact(b, true).0, true).unwrap();
            assert!((back - e_in).abs() < 1e-9, "{e_in} {back}");
        }
    }

    #[test]
    fn hertz_impact_converged() {
        // Halving the step moves e and τ_c by < 1e-6 (measured 3.4e-7, 4.5e-7 at e_in = 0.5), a
        // thousandth of the 1e-3 the translation is held to.
        let b = hertz_beta(0.5);
        for clipped in [false, true] {
            let (e1, t1) = hertz_impact(b, clipped);
            let (e2, t2) = hertz_impact_with_step(b, clipped, 0.5 / HERTZ_STEPS_PER_UNIT);
            assert!(
                (e1 - e2).abs() < 1e-6 && (t1 - t2).abs() < 1e-6,
                "{e1} {e2} {t1} {t2}"
            );
        }
    }
}
