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
/// ζ = −ln e / √(π² + ln² e) (DESIGN.md, "Linear model reference results"; e = 1 gives 0).
pub fn damping_ratio_from_restitution(e: f64) -> f64 {
    let l = e.ln();
    -l / (PI * PI + l * l).sqrt()
}

/// Restitution of the unclipped linear spring–dashpot: e = exp(−πζ/√(1−ζ²)) (DESIGN.md;
/// VERIFICATION.md §2). Valid for ζ < 1.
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
/// η_n = 2ζ√(m* k_n) (DESIGN.md; the same relation as YADE's ViscElMat, VERIFICATION.md §3).
pub fn stiffness_from_collision_time(m_eff: f64, t_c: f64, e: f64) -> f64 {
    let l = e.ln();
    m_eff * (PI * PI + l * l) / (t_c * t_c)
}

/// Collision time of the unclipped linear law, t_c = π/√(k_n/m* − (η_n/2m*)²) (DESIGN.md).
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
/// here; VERIFICATION.md §2 quotes e = 0.550283 for a target of 0.5.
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

/// Effective Young's modulus E* = 1/((1−ν₁²)/E₁ + (1−ν₂²)/E₂) (Hertz; VERIFICATION.md §1;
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
/// `src/global_properties.cpp`, `betaeff`; VERIFICATION.md §2).
pub fn hertz_beta(e: f64) -> f64 {
    let l = e.ln();
    l / (l * l + PI * PI).sqrt()
}

/// Hertz contact time at impact speed v: t_c = 2.868 (m*² / (R* E*² v))^(1/5)
/// (VERIFICATION.md §1, Chung & Ooi 2011).
pub fn hertz_collision_time(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

/// Hertz peak overlap δ_max = (15 m* v² / (16 E* √R*))^(2/5) (VERIFICATION.md §1).
pub fn hertz_max_overlap(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4)
}

/// Hertz peak force F_max = 4/3 E* √R* δ_max^(3/2) (VERIFICATION.md §1).
pub fn hertz_max_force(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    4.0 / 3.0 * e_star * r_eff.sqrt() * hertz_max_overlap(m_eff, r_eff, e_star, v).powf(1.5)
}

/// Rayleigh time T_R = πR√(ρ/G) / (0.1631ν + 0.8766), G = E/(2(1+ν)) (Li, Xu & Thornton 2005;
/// the usual DEM time-step bound for Hertz contacts).
pub fn rayleigh_time(radius: f64, density: f64, youngs: f64, poisson: f64) -> f64 {
    let g = youngs / (2.0 * (1.0 + poisson));
    PI * radius * (density / g).sqrt() / (0.1631 * poisson + 0.8766)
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
        // ENGINES.md: e = 0.5 → ζ = 0.215454.
        assert!((damping_ratio_from_restitution(0.5) - 0.215_454).abs() < 1e-6);
    }

    #[test]
    fn clipped_value_from_verification_md() {
        // VERIFICATION.md §2: target 0.5, clipped law → 0.550283.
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
        // VERIFICATION.md §1 test 1: glass δ_max = 274.1 µm, F_max = 10.70 kN, t_c = 40.34 µs.
        let r = 0.01;
        let m = sphere_mass(2800.0, r);
        let es = effective_modulus(4.8e10, 0.2, 4.8e10, 0.2);
        let (me, re) = (m / 2.0, r / 2.0);
        let v = 20.0;
        assert!((hertz_max_overlap(me, re, es, v) - 274.1e-6).abs() < 0.2e-6);
        assert!((hertz_max_force(me, re, es, v) - 10.70e3).abs() < 10.0);
        assert!((hertz_collision_time(me, re, es, v) - 40.34e-6).abs() < 0.05e-6);
    }
}
