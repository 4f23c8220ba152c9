//! The gas's k–ε turbulence model (issue 7; the seed's reference [4]): the standard two-equation
//! model of Launder & Spalding (1974, Comput. Methods Appl. Mech. Eng. 3, 269) in volume-averaged
//! form, with the particles' source terms of Elghobashi & Abou-Arab (1983, Phys. Fluids 26, 931).
//! k and ε_d (the dissipation rate, written `dissipation` to keep it apart from the voidage ε) live
//! at cell centres:
//!
//! ```text
//! ∂(ε ρ k)/∂t   + ∇·(ε ρ u k)   = ∇·(ε (μ + μ_t/σ_k) ∇k)   + ε (P_k − ρ ε_d)                + S_k,p
//! ∂(ε ρ ε_d)/∂t + ∇·(ε ρ u ε_d) = ∇·(ε (μ + μ_t/σ_ε) ∇ε_d) + ε (ε_d/k)(C1 P_k − C2 ρ ε_d) + C3 (ε_d/k) S_k,p
//! μ_t = ρ C_μ k²/ε_d,   P_k = μ_t 2 S_ij S_ij,   S_ij = ½ (∂u_i/∂x_j + ∂u_j/∂x_i)
//! ```
//!
//! with Launder & Spalding's constants C_μ = 0.09, C1 = 1.44, C2 = 1.92, σ_k = 1.0, σ_ε = 1.3 and
//! Elghobashi & Abou-Arab's C3 = 1.2.
//!
//! **The particles' source.** The particles' drag on the gas's fluctuations does work
//! −β ⟨u′·(u′ − v′)⟩ = −β (2k − ⟨u′·v′⟩) per unit volume (β the drag coefficient per volume of
//! the momentum equation). Elghobashi & Abou-Arab model ⟨u′·v′⟩ and add terms from the
//! fluctuations of the voidage; demx uses the commonly used simplified form that keeps the leading
//! term, S_k,p = −2 β k: the limit of Chen & Wood's (1985, Can. J. Chem. Eng. 63, 349)
//! S_k = −2 β k [1 − exp(−B τ_p/τ_e)] for particles whose response time τ_p is long against the
//! eddies' τ_e (9 mm polystyrene in air: τ_p ~ 1 s against τ_e = k/ε_d ~ 10 ms), which then do not
//! follow the fluctuations (v′ ≈ 0). β per cell is the mean of the coupling's per-face β over the
//! cell's six faces. It is a sink in both equations, integrated exactly over each step (below).
//!
//! **Discretisation.** Each gas step, after the projection, advances k and ε_d in first-order
//! upwind advection (with the projected face fluxes, in the form that subtracts continuity:
//! Σ_in F (φ_N − φ_P)) and diffusion, explicit, and in the sinks exactly for coefficients frozen
//! over the step. Divided by the cell's gas mass ερV, each cell's k then obeys
//!
//! ```text
//! dk/dt = S − λ k,   S = [Σ w (φ_N − φ_P) + V ε P_k]/(ερV),   λ = ε_d/k + a,   a = 2β/(ερ)
//! ```
//!
//! (w the advection and diffusion coefficients of each face, φ_N the neighbour's value; ε_d's
//! equation alike, with S = [Σ w (φ_N − φ_P) + V ε C1 (ε_d/k) P_k]/(ερV) and
//! λ = C2 ε_d/k + C3 a), with S, ε_d/k and β taken from the old step. Its exact solution over Δt is the exponential Euler step
//! (ETD1 of Cox & Matthews 2002, J. Comput. Phys. 176, 430; Hochbruck & Ostermann 2010, Acta
//! Numerica 19, 209): kⁿ⁺¹ = k∞ + (kⁿ − k∞) e^{−λΔt}, k∞ = S/λ. Where S < 0 (the transport takes
//! more than inflow and production bring) it is a sink in k, Patankar's rule (1980, §7.2):
//! S → 0 and λ → λ − S/kⁿ, so that kⁿ⁺¹ > 0 at any step. A steady state is the discrete balance
//! Σ w (φ_N − k) + V ε P_k = V (ερ ε_d/k + 2β) k whatever the step (k∞ is its solution).
//!
//! **Why the drag does not cap the step.** In a packed bed a = 2β/(ερ) reaches ~10³/s (the
//! Ergun branch of Gidaspow's β, 150 μ (1 − ε)²/(ε d²) + 1.75 ρ (1 − ε) |u − v|/d, is
//! 170 kg/(m³·s) for 9 mm spheres at ε = 0.4 and 1 m/s of slip: a = 710/s), far above the
//! turbulence's own rate ε_d/k and the flow's. The step above integrates −a k exactly, because
//! β is constant over the step: the coupling sets it once per gas advance, from the particles as
//! they are then, for all the advance's steps ([`super::coupling`]). So e^{−aΔt} is the sink's
//! exact factor at any aΔt, and the fast relaxation of k to its local balance S/λ is resolved
//! whatever the step. What is not exact is the freezing of ω = ε_d/k within the step: with no
//! source, ln kⁿ⁺¹ − ln k_exact = −∫₀^Δt (ωⁿ − ω(t)) dt. The drag changes ω too,
//! dω/dt = −(C2 − 1) ω² − (C3 − 1) a ω (homogeneous), so at aΔt ≫ 1 ω falls steeply within the
//! step; but as it falls and stays positive, 0 < ω(t) ≤ ωⁿ, the error is below ωⁿ Δt, which the
//! cap Δt ≤ f k/ε_d ([`KEpsilon::step_fraction`]) holds at f. The cap is therefore on the
//! turbulence's own time scale k/ε_d only, and the integration is first order in f: in decaying
//! homogeneous turbulence k after 5 k0/ε0 is ≈ 0.4 f low; among particles whose a is comparable
//! with ε_d/k, ≈ 0.55 f low (`tests/all/gas_k_epsilon.rs`; the implicit step
//! kⁿ⁺¹ = (kⁿ + S Δt)/(1 + λΔt) used before had 0.9 f and needed the cap f/(ε_d/k + a), which
//! took ten times the laminar gas steps in a spouted bed). The explicit transport keeps its own
//! limit, 0.8 of the upwind scheme's (Σ w Δt ≤ 0.8 ερV cell by cell: the transport then makes
//! no new extrema).
//!
//! **Boundaries.** The inlet brings k = 3/2 (I u)² and ε_d = C_μ^¾ k^{3/2}/ℓ (I the intensity, ℓ
//! the length scale, u the interstitial inflow velocity of each face), by advection; the outlet is
//! zero-gradient; walls take no flux of k or ε_d. At a no-slip wall the first cell gets the wall
//! functions of Launder & Spalding (1974): with u* = C_μ^¼ k^½ and y+ = ρ u* y_P/μ (y_P half a cell),
//! in the log layer (y+ above y+_lam, where the log law u+ = ln(E y+)/κ, E = e^{κB}, κ = 0.41,
//! B = 5.2, meets u+ = y+: 11.06) the wall stress is τ_w = ρ κ u* U_P/ln(E y+), k's production
//! there τ_w u*/(κ y_P), and ε_d = u*³/(κ y_P); in the viscous sublayer τ_w = μ U_P/y_P, no
//! production, and ε_d = 2 μ k/(ρ y_P²), the wall limit of ε_d (Pope 2000, *Turbulent Flows*, §7.3).
//! The momentum equation takes τ_w through the wall's effective viscosity τ_w y_P/U_P
//! ([`KEpsilon::wall_mu`]). Free-slip walls have no wall functions.

use super::grid::Grid;
use super::solver::{GasSolver, WallKind};

/// The model's constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Constants {
    /// C_μ of the eddy viscosity.
    pub c_mu: f64,
    /// C1 of the production in the ε_d equation.
    pub c1: f64,
    /// C2 of the destruction in the ε_d equation.
    pub c2: f64,
    /// C3 of the particles' source in the ε_d equation.
    pub c3: f64,
    /// Prandtl number of k.
    pub sigma_k: f64,
    /// Prandtl number of ε_d.
    pub sigma_eps: f64,
    /// Von Kármán's constant of the log law.
    pub kappa: f64,
    /// The log law's additive constant B (u+ = ln y+/κ + B).
    pub b: f64,
}

impl Constants {
    /// Launder & Spalding's (1974) constants, Elghobashi & Abou-Arab's (1983) C3 = 1.2, and the
    /// log law with κ = 0.41, B = 5.2.
    pub const STANDARD: Constants = Constants {
        c_mu: 0.09,
        c1: 1.44,
        c2: 1.92,
        c3: 1.2,
        sigma_k: 1.0,
        sigma_eps: 1.3,
        kappa: 0.41,
        b: 5.2,
    };

    /// E = e^{κB} of the log law u+ = ln(E y+)/κ.
    pub fn e(&self) -> f64 {
        (self.kappa * self.b).exp()
    }

    /// y+ where the log law meets the viscous sublayer's u+ = y+ (11.06 for κ = 0.41, B = 5.2).
    pub fn y_plus_lam(&self) -> f64 {
        // The fixed point y = ln(E y)/κ, attracting from above (its slope 1/(κ y) < 1).
        let mut y = 11.0;
        for _ in 0..50 {
            y = (self.e() * y).ln() / self.kappa;
        }
        y
    }
}

/// What the inlet brings: k = 3/2 (I u)², ε_d = C_μ^¾ k^{3/2}/ℓ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inflow {
    /// Turbulence intensity I, u′/u.
    pub intensity: f64,
    /// Turbulence length scale ℓ, m.
    pub length_scale: f64,
}

impl Inflow {
    /// k for inflow at speed `u`, m²/s².
    pub fn k(&self, u: f64) -> f64 {
        1.5 * (self.intensity * u).powi(2)
    }

    /// ε_d for turbulent kinetic energy `k`, m²/s³.
    pub fn dissipation(&self, c: &Constants, k: f64) -> f64 {
        c.c_mu.powf(0.75) * k.powf(1.5) / self.length_scale
    }
}

/// The default of [`KEpsilon::step_fraction`]: a decaying transient's k is then ≈ 2 % low
/// after 5 k/ε_d (the error is first order); steady states do not depend on it.
pub const DEFAULT_STEP_FRACTION: f64 = 0.05;

/// The smallest k (m²/s²) the field starts with, where the inlet is still: k and ε_d stay positive
/// from a positive start, and ε_d/k needs them so.
pub const K_START_MIN: f64 = 1e-12;

/// The particles' drag coefficient β of cell `idx`: the mean of its six faces', kg/(m³·s).
fn cell_drag(s: &GasSolver, idx: [usize; 3]) -> f64 {
    let g = &s.grid;
    let mut beta = 0.0;
    for a in 0..3 {
        let mut hi = idx;
        hi[a] += 1;
        beta += s.drag[a][g.face(a, idx[0], idx[1], idx[2])]
            + s.drag[a][g.face(a, hi[0], hi[1], hi[2])];
    }
    beta / 6.0
}

/// φ after `dt` of dφ/dt = S − λφ from `phi` > 0, with the source S (`source`) and the rate
/// λ ≥ 0 (`rate`) constant: the exact φ∞ + (φ − φ∞) e^{−λΔt}, φ∞ = S/λ, written as
/// φ e^{−λΔt} + S Δt (1 − e^{−λΔt})/(λΔt) so that λ → 0 is the explicit step. A negative S is
/// taken as the sink −(S/φ) φ (Patankar 1980, §7.2), so the result is positive at any `dt`.
fn relax(phi: f64, source: f64, rate: f64, dt: f64) -> f64 {
    let (source, rate) = if source < 0.0 {
        (0.0, rate - source / phi)
    } else {
        (source, rate)
    };
    let x = rate * dt;
    // (1 − e^{−x})/x, 1 at x = 0 (no dissipation nor drag nor outflow).
    let growth = if x > 0.0 { -(-x).exp_m1() / x } else { 1.0 };
    phi * (-x).exp() + source * dt * growth
}

/// The k–ε fields and their step.
#[derive(Clone, Debug)]
pub struct KEpsilon {
    /// The constants.
    pub constants: Constants,
    /// What the inlet brings.
    pub inflow: Inflow,
    /// The largest step as a fraction of the turbulence's shortest time scale k/ε_d (the time
    /// integration's accuracy; the particles' sink is exact at any step, see the module doc).
    pub step_fraction: f64,
    /// Turbulent kinetic energy per cell, m²/s².
    pub k: Vec<f64>,
    /// Its dissipation rate ε_d per cell, m²/s³.
    pub dissipation: Vec<f64>,
    /// Eddy viscosity per cell, Pa·s.
    pub mu_t: Vec<f64>,
    /// Per cell beside a no-slip wall normal to x (0) or y (1): the wall's effective viscosity
    /// τ_w y_P/U_P, Pa·s (the laminar μ elsewhere and on free-slip walls).
    pub wall_mu: [Vec<f64>; 2],
    velocity: Vec<[f64; 3]>,
    production: Vec<f64>,
    beta: Vec<f64>,
    wall_production: Vec<f64>,
    wall_dissipation: Vec<f64>,
    wall_count: Vec<u32>,
    k_new: Vec<f64>,
    dissipation_new: Vec<f64>,
}

impl KEpsilon {
    /// The model on `cells` cells, with the field still unset (see [`KEpsilon::start`]).
    pub fn new(cells: usize, inflow: Inflow, step_fraction: f64, mu: f64) -> KEpsilon {
        let z = vec![0.0; cells];
        KEpsilon {
            constants: Constants::STANDARD,
            inflow,
            step_fraction,
            k: z.clone(),
            dissipation: z.clone(),
            mu_t: z.clone(),
            wall_mu: [vec![mu; cells], vec![mu; cells]],
            velocity: vec![[0.0; 3]; cells],
            production: z.clone(),
            beta: z.clone(),
            wall_production: z.clone(),
            wall_dissipation: z.clone(),
            wall_count: vec![0; cells],
            k_new: z.clone(),
            dissipation_new: z,
        }
    }

    /// Sets k and ε_d uniform, and μ_t from them.
    pub fn set_uniform(&mut self, rho: f64, k: f64, dissipation: f64) {
        self.k.iter_mut().for_each(|v| *v = k);
        self.dissipation.iter_mut().for_each(|v| *v = dissipation);
        self.update_viscosity(rho);
    }

    /// Starts the field at what the inlet brings at its mean interstitial inflow speed (at least
    /// [`K_START_MIN`]).
    pub fn start(&mut self, s: &GasSolver) {
        let g = &s.grid;
        let mut sum = 0.0;
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                sum += s.inlet[i + g.n[0] * j].abs() / s.eps[g.cell(i, j, 0)];
            }
        }
        let u = sum / (g.n[0] * g.n[1]) as f64;
        let k = self.inflow.k(u).max(K_START_MIN);
        let e = self.inflow.dissipation(&self.constants, k);
        self.set_uniform(s.rho, k, e);
    }

    /// The largest eddy or wall viscosity, Pa·s (for the momentum equation's explicit viscosity).
    pub fn max_viscosity(&self) -> f64 {
        let m = self.mu_t.iter().fold(0.0f64, |m, v| m.max(*v));
        self.wall_mu.iter().flatten().fold(m, |m, v| m.max(*v))
    }

    /// μ + μ_t of cell (i, j, k), each index clamped to the grid.
    #[inline(always)]
    fn mu_cell(&self, g: &Grid, mu: f64, idx: [isize; 3]) -> f64 {
        let c: [usize; 3] = std::array::from_fn(|d| idx[d].clamp(0, g.n[d] as isize - 1) as usize);
        mu + self.mu_t[g.cell(c[0], c[1], c[2])]
    }

    /// The viscous force per volume on the a-face at `idx`, less the voidage's factor:
    /// Σ_b ∂/∂x_b ((μ + μ_t) ∂u_a/∂x_b), with u its velocity and `up`/`down` those of its
    /// neighbours (ghosts past the boundaries) along each axis b. The viscosity is μ + μ_t of the
    /// cells on either side along a, at the cell centres for b = a and the mean of the four
    /// cells around each edge for b ≠ a; on an edge that lies on a no-slip wall it is the wall
    /// functions' (a wall's stress in the log layer). The transposed part of the stress,
    /// ∂/∂x_b (μ_t ∂u_b/∂x_a), is left out: it vanishes in a parallel shear flow and where μ_t is
    /// uniform (for a divergence-free u), and keeps the stencil that of the laminar term.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn viscous(
        &self,
        g: &Grid,
        walls: &[WallKind; 2],
        mu: f64,
        a: usize,
        idx: [usize; 3],
        u: f64,
        up: [f64; 3],
        down: [f64; 3],
    ) -> f64 {
        let i: [isize; 3] = std::array::from_fn(|d| idx[d] as isize);
        // The two cells along a (the face lies between them).
        let mut lo = i;
        lo[a] -= 1;
        let mut out = 0.0;
        for b in 0..3 {
            let (mu_up, mu_down) = if b == a {
                (self.mu_cell(g, mu, i), self.mu_cell(g, mu, lo))
            } else {
                let edge = |side: isize| -> f64 {
                    let j = i[b] + side;
                    if j < 0 || j >= g.n[b] as isize {
                        if b < 2 && walls[b] == WallKind::NoSlip {
                            let cell = |x: [isize; 3]| {
                                let c: [usize; 3] = std::array::from_fn(|d| {
                                    x[d].clamp(0, g.n[d] as isize - 1) as usize
                                });
                                g.cell(c[0], c[1], c[2])
                            };
                            return 0.5 * (self.wall_mu[b][cell(i)] + self.wall_mu[b][cell(lo)]);
                        }
                        return 0.5 * (self.mu_cell(g, mu, i) + self.mu_cell(g, mu, lo));
                    }
                    let (mut i2, mut lo2) = (i, lo);
                    i2[b] = j;
                    lo2[b] = j;
                    0.25 * (self.mu_cell(g, mu, i)
                        + self.mu_cell(g, mu, lo)
                        + self.mu_cell(g, mu, i2)
                        + self.mu_cell(g, mu, lo2))
                };
                (edge(1), edge(-1))
            };
            let h = g.h[b];
            out += (mu_up * (up[b] - u) - mu_down * (u - down[b])) / (h * h);
        }
        out
    }

    /// The largest step that keeps the explicit transport bounded (0.8 of the explicit advection
    /// and diffusion's limit, cell by cell) and the frozen ε_d/k accurate
    /// ([`KEpsilon::step_fraction`] of the shortest k/ε_d), s. The drag's time scale ερ/(2β) does
    /// not enter: [`KEpsilon::advance`] integrates the particles' sink exactly.
    pub fn stable_dt(&self, s: &GasSolver) -> f64 {
        let g = &s.grid;
        let n = g.n;
        let mut rate = 0.0f64;
        let mut time_scale = f64::INFINITY;
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let c = g.cell(i, j, k);
                    let out = self.outflow_coefficients(s, [i, j, k]);
                    rate = rate.max(out / (s.eps[c] * s.rho * g.cell_volume()));
                    time_scale = time_scale.min(self.k[c] / self.dissipation[c]);
                }
            }
        }
        let positive = if rate > 0.0 {
            0.8 / rate
        } else {
            f64::INFINITY
        };
        positive.min(self.step_fraction * time_scale)
    }

    /// Σ of the inflow and diffusion coefficients of cell `idx` (kg/s), the larger of k's and
    /// ε_d's.
    fn outflow_coefficients(&self, s: &GasSolver, idx: [usize; 3]) -> f64 {
        let mut sum = [0.0; 2];
        self.neighbours(s, idx, |w, _| {
            sum[0] += w[0];
            sum[1] += w[1];
        });
        sum[0].max(sum[1])
    }

    /// Calls `f(w, neighbour)` for each face of cell `idx` through which k and ε_d enter it by
    /// advection or diffusion, with w (kg/s) the coefficients of φ_N − φ_P for k and for ε_d
    /// (Prandtl numbers σ_k and σ_ε) and `neighbour` the neighbouring cell (None: the inlet's
    /// value).
    fn neighbours(
        &self,
        s: &GasSolver,
        idx: [usize; 3],
        mut f: impl FnMut([f64; 2], Option<usize>),
    ) {
        let g = &s.grid;
        let n = g.n;
        let c = g.cell(idx[0], idx[1], idx[2]);
        let sigma = [self.constants.sigma_k, self.constants.sigma_eps];
        let gamma = |cell: usize, d: usize| s.mu + self.mu_t[cell] / sigma[d];
        for a in 0..3 {
            let area = g.face_area(a);
            for side in [0usize, 1] {
                let mut face = idx;
                face[a] += side;
                let f_idx = g.face(a, face[0], face[1], face[2]);
                if face[a] == 0 || face[a] == n[a] {
                    if a == 2 && face[a] == 0 {
                        // The inlet: its superficial velocity carries the inflow's k and ε_d in.
                        let q = s.inlet[idx[0] + n[0] * idx[1]] * area;
                        if q > 0.0 {
                            f([s.rho * q; 2], None);
                        }
                    }
                    // Walls take no flux; the outlet is zero-gradient.
                    continue;
                }
                let mut other = idx;
                if side == 0 {
                    other[a] -= 1;
                } else {
                    other[a] += 1;
                }
                let nb = g.cell(other[0], other[1], other[2]);
                let e = s.face_eps(a, face);
                // Flux out of the cell through this face; what enters carries the neighbour's φ.
                let out = e * s.vel[a][f_idx] * area * if side == 0 { -1.0 } else { 1.0 };
                let adv = if out < 0.0 { -s.rho * out } else { 0.0 };
                let diff = |d| e * 0.5 * (gamma(c, d) + gamma(nb, d)) * area / g.h[a];
                f([adv + diff(0), adv + diff(1)], Some(nb));
            }
        }
    }

    /// Cell-centre velocities and per-cell drag coefficients β.
    fn gather(&mut self, s: &GasSolver) {
        let g = &s.grid;
        s.cell_velocity_into(&mut self.velocity);
        for k in 0..g.n[2] {
            for j in 0..g.n[1] {
                for i in 0..g.n[0] {
                    self.beta[g.cell(i, j, k)] = cell_drag(s, [i, j, k]);
                }
            }
        }
    }

    /// ∂u_a/∂x_b at cell `idx`: from its own faces for b = a, else by central differences of the
    /// cell-centre velocities, with ghosts past the boundaries as the momentum equation's (the
    /// tangential velocity mirrored with a sign flip across a no-slip wall and the inlet).
    fn gradient(&self, s: &GasSolver, idx: [usize; 3], a: usize, b: usize) -> f64 {
        let g = &s.grid;
        if a == b {
            let mut hi = idx;
            hi[a] += 1;
            return (s.vel[a][g.face(a, hi[0], hi[1], hi[2])]
                - s.vel[a][g.face(a, idx[0], idx[1], idx[2])])
                / g.h[a];
        }
        let c = g.cell(idx[0], idx[1], idx[2]);
        let here = self.velocity[c][a];
        let at = |side: isize| -> f64 {
            let j = idx[b] as isize + side;
            if j < 0 || j >= g.n[b] as isize {
                let flip = if b < 2 {
                    s.walls[b] == WallKind::NoSlip
                } else {
                    j < 0
                };
                return if flip { -here } else { here };
            }
            let mut o = idx;
            o[b] = j as usize;
            self.velocity[g.cell(o[0], o[1], o[2])][a]
        };
        (at(1) - at(-1)) / (2.0 * g.h[b])
    }

    /// The wall functions on the cells beside no-slip walls: their production and ε_d into
    /// `wall_production` and `wall_dissipation` (summed over the walls a cell touches,
    /// `wall_count` of them), and the walls' effective viscosity into `wall_mu`.
    fn wall_functions(&mut self, s: &GasSolver) {
        let g = &s.grid;
        let c = self.constants;
        let (rho, mu) = (s.rho, s.mu);
        let (e_log, y_lam) = (c.e(), c.y_plus_lam());
        self.wall_production.iter_mut().for_each(|v| *v = 0.0);
        self.wall_dissipation.iter_mut().for_each(|v| *v = 0.0);
        self.wall_count.iter_mut().for_each(|v| *v = 0);
        for b in 0..2 {
            if s.walls[b] != WallKind::NoSlip {
                continue;
            }
            let y_p = 0.5 * g.h[b];
            for k in 0..g.n[2] {
                for j in 0..g.n[1] {
                    for i in 0..g.n[0] {
                        let idx = [i, j, k];
                        let sides = usize::from(idx[b] == 0) + usize::from(idx[b] == g.n[b] - 1);
                        if sides == 0 {
                            continue;
                        }
                        let cell = g.cell(i, j, k);
                        let v = self.velocity[cell];
                        let u_p = (0..3)
                            .filter(|&d| d != b)
                            .map(|d| v[d] * v[d])
                            .sum::<f64>()
                            .sqrt();
                        let kp = self.k[cell];
                        let u_star = c.c_mu.powf(0.25) * kp.sqrt();
                        let y_plus = rho * u_star * y_p / mu;
                        let (mu_w, production, dissipation) = if y_plus > y_lam {
                            let mu_w = rho * c.kappa * u_star * y_p / (e_log * y_plus).ln();
                            let tau = mu_w * u_p / y_p;
                            (
                                mu_w,
                                tau * u_star / (c.kappa * y_p),
                                u_star.powi(3) / (c.kappa * y_p),
                            )
                        } else {
                            (mu, 0.0, 2.0 * mu * kp / (rho * y_p * y_p))
                        };
                        self.wall_mu[b][cell] = mu_w;
                        let w = sides as f64;
                        self.wall_production[cell] += w * production;
                        self.wall_dissipation[cell] += w * dissipation;
                        self.wall_count[cell] += sides as u32;
                    }
                }
            }
        }
    }

    /// μ_t = ρ C_μ k²/ε_d.
    fn update_viscosity(&mut self, rho: f64) {
        let c_mu = self.constants.c_mu;
        for ((m, k), e) in self.mu_t.iter_mut().zip(&self.k).zip(&self.dissipation) {
            *m = rho * c_mu * k * k / e;
        }
    }

    /// Advances k and ε_d by `dt` in the velocity, voidage and drag of `s` (after its projection).
    pub fn advance(&mut self, s: &GasSolver, dt: f64) {
        let g = &s.grid;
        let n = g.n;
        let c = self.constants;
        let rho = s.rho;
        let vol = g.cell_volume();
        self.gather(s);
        self.wall_functions(s);
        // Production μ_t 2 S_ij S_ij = μ_t ½ Σ_ab (∂u_a/∂x_b + ∂u_b/∂x_a)², or the wall functions'.
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let cell = g.cell(i, j, k);
                    if self.wall_count[cell] > 0 {
                        self.production[cell] = self.wall_production[cell];
                        continue;
                    }
                    let grad: [[f64; 3]; 3] = std::array::from_fn(|a| {
                        std::array::from_fn(|b| self.gradient(s, [i, j, k], a, b))
                    });
                    let mut s2 = 0.0;
                    for (a, row) in grad.iter().enumerate() {
                        for (b, g) in row.iter().enumerate() {
                            let t = g + grad[b][a];
                            s2 += 0.5 * t * t;
                        }
                    }
                    self.production[cell] = self.mu_t[cell] * s2;
                }
            }
        }
        let inlet = |i: usize, j: usize, this: &KEpsilon| {
            let u = s.inlet[i + n[0] * j] / s.eps[g.cell(i, j, 0)];
            let k_in = this.inflow.k(u);
            (k_in, this.inflow.dissipation(&c, k_in))
        };
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let cell = g.cell(i, j, k);
                    let (kp, ep) = (self.k[cell], self.dissipation[cell]);
                    let eps = s.eps[cell];
                    let mass = eps * rho * vol;
                    let (mut tk, mut te) = (0.0, 0.0);
                    self.neighbours(s, [i, j, k], |w, nb| {
                        let (kn, en) = match nb {
                            Some(m) => (self.k[m], self.dissipation[m]),
                            None => inlet(i, j, self),
                        };
                        tk += w[0] * (kn - kp);
                        te += w[1] * (en - ep);
                    });
                    // dk/dt = S − λ k per unit gas mass (the module doc), each coefficient from
                    // the old step: ε ρ ε_d = ε ρ (ε_d/k) k and S_k,p = −2 β k in k's λ,
                    // C2 ε ρ ε_d²/k and C3 (ε_d/k) 2 β k = 2 C3 β ε_d in ε_d's.
                    let ratio = ep / kp;
                    let p = self.production[cell];
                    let a = 2.0 * self.beta[cell] / (eps * rho);
                    let sk = (tk + vol * eps * p) / mass;
                    let se = (te + vol * eps * c.c1 * ratio * p) / mass;
                    self.k_new[cell] = relax(kp, sk, ratio + a, dt);
                    self.dissipation_new[cell] = relax(ep, se, c.c2 * ratio + c.c3 * a, dt);
                }
            }
        }
        std::mem::swap(&mut self.k, &mut self.k_new);
        std::mem::swap(&mut self.dissipation, &mut self.dissipation_new);
        // Beside a no-slip wall ε_d is the wall functions' for the new k.
        self.wall_functions_dissipation(s);
        self.update_viscosity(rho);
    }

    /// Sets ε_d in the cells beside no-slip walls from their new k (the mean over the walls a
    /// cell touches).
    fn wall_functions_dissipation(&mut self, s: &GasSolver) {
        if s.walls.iter().all(|w| *w != WallKind::NoSlip) {
            return;
        }
        self.wall_functions(s);
        for ((e, w), n) in self
            .dissipation
            .iter_mut()
            .zip(&self.wall_dissipation)
            .zip(&self.wall_count)
        {
            if *n > 0 {
                *e = w / *n as f64;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_law_meets_the_viscous_sublayer_at_11_06() {
        let c = Constants::STANDARD;
        let y = c.y_plus_lam();
        assert!((y - (c.e() * y).ln() / c.kappa).abs() < 1e-12);
        assert!((y - 11.06).abs() < 0.01, "{y}");
    }

    /// [`relax`] is the exact solution of dφ/dt = S − λφ: e^{−λΔt} with no source, the balance
    /// S/λ at any step that is long against 1/λ, the explicit step as λ → 0; and with a negative
    /// source (the transport taking more than it brings) it stays positive at a step where the
    /// explicit φ + (S − λφ)Δt would be −1.7 φ and the frozen equation's exact solution, S/λ +
    /// (φ − S/λ) e^{−λt}, crosses zero (at ln 3/λ = 1.1 ms).
    #[test]
    fn relax_is_the_exact_solution_and_stays_positive() {
        let (phi, rate) = (2.0, 1000.0);
        let decay = relax(phi, 0.0, rate, 5e-3);
        assert!(
            (decay / (phi * (-5.0f64).exp()) - 1.0).abs() < 1e-14,
            "{decay}"
        );
        let balance = relax(phi, 3.0, rate, 1.0);
        assert!((balance / (3.0 / rate) - 1.0).abs() < 1e-14, "{balance}");
        let explicit = relax(phi, 3.0, 0.0, 0.1);
        assert!((explicit - (phi + 0.3)).abs() < 1e-15, "{explicit}");
        let source = -1000.0;
        assert!(phi + (source - rate * phi) * 1.8e-3 < -1.5 * phi);
        let positive = relax(phi, source, rate, 1.8e-3);
        let want = phi * (-(rate - source / phi) * 1.8e-3f64).exp();
        assert!(
            positive > 0.0 && (positive / want - 1.0).abs() < 1e-14,
            "{positive}"
        );
    }

    #[test]
    fn inflow_values_follow_intensity_and_length_scale() {
        let f = Inflow {
            intensity: 0.05,
            length_scale: 0.01,
        };
        let k = f.k(10.0);
        assert!((k - 0.375).abs() < 1e-15);
        let e = f.dissipation(&Constants::STANDARD, k);
        // μ_t/ρ = C_μ k²/ε_d = C_μ^¼ k^½ ℓ.
        let nu_t = 0.09 * k * k / e;
        assert!((nu_t - 0.09f64.powf(0.25) * k.sqrt() * 0.01).abs() < 1e-15);
    }
}
