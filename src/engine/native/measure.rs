//! What a force evaluation that measures the dissipation rate leaves besides the rate: the
//! elastic part of the contact forces on each particle, for the correction of the rate to the
//! full-step velocities ([`full_step_correction`]). A step asks for it explicitly
//! ([`super::sim::Simulation::step`]): the pair and wall stages take an
//! `Option<&mut Measurement>`.

use crate::particles::Particles;
use crate::physics::real::{dot, sub};

/// The elastic part of the contact forces on each particle, N (pairs, then walls).
#[derive(Clone, Debug, Default)]
pub(super) struct Measurement {
    pub elastic: Vec<[f64; 3]>,
}

/// The dissipation rate is taken with the half-step velocities the forces were computed
/// with. In velocity Verlet the force F_k does its work with the full-step velocity v_k, the
/// mean of the half steps around it (ΔKE summed over steps is Σ dt F_k·v_k exactly), and the
/// elastic energy ½kδ² changes by Σ dt F_el,k v_n,k likewise. So the rate belongs with the
/// velocities after the closing half kick, Δv = h·F/m: it changes by −Σ_c (f_c − e_c)·Δv_rel,c
/// (e_c the elastic part), which sums by particle to −Σ_i (F_i − E_i)·Δv_i + T_i·Δω_i (a
/// wall's velocity does not change). Returns that sum, the amount to take off the rate; without
/// it the rate is too high by O(dt), which the mill's power balance (docs/verification.md §5,
/// to 2 %) does not allow.
pub(super) fn full_step_correction(
    p: &Particles,
    elastic: &[[f64; 3]],
    g: [f64; 3],
    h: f64,
) -> f64 {
    p.force
        .iter()
        .zip(&p.torque)
        .zip(p.inv_mass.iter().zip(&p.inv_inertia))
        .zip(elastic)
        .map(|(((f, t), (im, ii)), e)| {
            let dv = [
                h * (f[0] * im + g[0]),
                h * (f[1] * im + g[1]),
                h * (f[2] * im + g[2]),
            ];
            dot(&sub(f, e), &dv) + h * ii * dot(t, t)
        })
        .sum()
}
