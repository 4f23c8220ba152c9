//! Drag closures: the force of the gas on one sphere, F_d = k (u − v), u the interstitial gas
//! velocity at the sphere, v the sphere's, as a coefficient k (kg/s) of the local voidage ε, the
//! diameter d, the slip speed |u − v| and the gas's ρ and μ. V = π d³/6 is the sphere's volume.
//!
//! All three reduce to an isolated sphere's drag at ε → 1; they differ in how a dense
//! neighbourhood raises it.

pub use crate::case::schema::Closure;

/// The Schiller & Naumann (1933) drag coefficient of a sphere at Reynolds number `re`:
/// C_d = 24/Re (1 + 0.15 Re^0.687) for Re < 1000, 0.44 above (docs/verification.md §6).
pub fn schiller_naumann(re: f64) -> f64 {
    if re < 1000.0 {
        24.0 / re * (1.0 + 0.15 * re.powf(0.687))
    } else {
        0.44
    }
}

/// A Reynolds number too small to divide by (the slip speed vanishes; the coefficient then
/// tends to its Stokes limit, which every branch below reaches with this floor).
const RE_FLOOR: f64 = 1e-12;

impl Closure {
    /// The coefficient k (kg/s) of F_d = k (u − v).
    pub fn coefficient(self, eps: f64, d: f64, slip: f64, rho: f64, mu: f64) -> f64 {
        let v = std::f64::consts::PI * d * d * d / 6.0;
        let area = 0.25 * std::f64::consts::PI * d * d;
        match self {
            Closure::Gidaspow => {
                if eps <= 0.8 {
                    // Ergun (1952) as Gidaspow's interphase coefficient
                    // β = 150 (1−ε)² μ/(ε d²) + 1.75 (1−ε) ρ |u−v|/d, with k = β V/(1−ε).
                    v * (150.0 * (1.0 - eps) * mu / (eps * d * d) + 1.75 * rho * slip / d)
                } else {
                    // Wen & Yu (1966): β = ¾ C_d ε (1−ε) ρ |u−v|/d ε^−2.65, C_d of Re = ε ρ d |u−v|/μ.
                    let re = (eps * rho * d * slip / mu).max(RE_FLOOR);
                    // C_d |u−v| = C_d Re μ/(ε ρ d) stays finite as the slip vanishes.
                    let cd_slip = schiller_naumann(re) * re * mu / (eps * rho * d);
                    v * 0.75 * cd_slip * rho / d * eps.powf(-1.65)
                }
            }
            Closure::DiFelice => {
                // F = ½ C_d ρ A ε² |u−v| (u−v) ε^−χ, C_d = (0.63 + 4.8/√Re)² (Dallavalle),
                // Re = ε ρ d |u−v|/μ, χ = 3.7 − 0.65 exp(−(1.5 − log₁₀ Re)²/2).
                let re = (eps * rho * d * slip / mu).max(RE_FLOOR);
                let cd_slip = (0.63 * re.sqrt() + 4.8).powi(2) * mu / (eps * rho * d);
                let chi = 3.7 - 0.65 * (-0.5 * (1.5 - re.log10()).powi(2)).exp();
                0.5 * cd_slip * rho * area * eps * eps * eps.powf(-chi)
            }
            Closure::Beetstra => {
                // F = 3π μ d ε (u−v) F_B, φ = 1 − ε, Re = ε ρ d |u−v|/μ:
                // F_B = 10φ/ε² + ε²(1 + 1.5√φ)
                //     + 0.413 Re/(24ε²) (1/ε + 3εφ + 8.4 Re^−0.343) / (1 + 10^(3φ) Re^−(1+4φ)/2).
                let phi = 1.0 - eps;
                let re = (eps * rho * d * slip / mu).max(RE_FLOOR);
                let f = 10.0 * phi / (eps * eps)
                    + eps * eps * (1.0 + 1.5 * phi.sqrt())
                    + 0.413 * re / (24.0 * eps * eps)
                        * (1.0 / eps + 3.0 * eps * phi + 8.4 * re.powf(-0.343))
                        / (1.0 + 10f64.powf(3.0 * phi) * re.powf(-0.5 * (1.0 + 4.0 * phi)));
                3.0 * std::f64::consts::PI * mu * d * eps * f
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RHO: f64 = 1.2;
    const MU: f64 = 1.8e-5;

    /// At ε = 1, Gidaspow's closure is the isolated sphere's ½ C_d ρ A |w|.
    #[test]
    fn gidaspow_is_schiller_naumann_for_one_sphere() {
        let (d, w) = (9e-3, 15.0);
        let re = RHO * d * w / MU;
        let want = 0.5 * schiller_naumann(re) * RHO * 0.25 * std::f64::consts::PI * d * d * w;
        let k = Closure::Gidaspow.coefficient(1.0, d, w, RHO, MU);
        assert!((k / want - 1.0).abs() < 1e-12);
    }

    /// Ergun's pressure drop follows from k: N k u / V_bed = ΔP/L · ε with u = U/ε, for N/V_bed =
    /// (1−ε)/V (Gidaspow's ε ∇p = β (u − v)).
    #[test]
    fn gidaspow_dense_branch_is_ergun() {
        let (d, eps, u_sup) = (9e-3, 0.4, 1.0);
        let v = std::f64::consts::PI * d * d * d / 6.0;
        let u = u_sup / eps;
        let k = Closure::Gidaspow.coefficient(eps, d, u, RHO, MU);
        let dp_dl = (1.0 - eps) / v * k * u / eps;
        let ergun = 150.0 * (1.0 - eps).powi(2) * MU * u_sup / (eps.powi(3) * d * d)
            + 1.75 * (1.0 - eps) * RHO * u_sup * u_sup / (eps.powi(3) * d);
        assert!((dp_dl / ergun - 1.0).abs() < 1e-12);
    }

    /// Every closure has a finite Stokes limit as the slip vanishes, and Beetstra's is 3πμd.
    #[test]
    fn closures_stay_finite_at_zero_slip() {
        for c in [Closure::Gidaspow, Closure::DiFelice, Closure::Beetstra] {
            for eps in [0.4, 0.9, 1.0] {
                let k = c.coefficient(eps, 1e-3, 0.0, RHO, MU);
                assert!(k.is_finite() && k > 0.0, "{c:?} at ε = {eps}: {k}");
            }
        }
        let k = Closure::Beetstra.coefficient(1.0, 1e-3, 0.0, RHO, MU);
        assert!((k / (3.0 * std::f64::consts::PI * MU * 1e-3) - 1.0).abs() < 1e-9);
    }
}
