//! The gas solver: a volume-averaged incompressible gas on the staggered grid, advanced by a
//! projection method (Chorin 1968) in the form of Gidaspow's (1994) model A, laminar:
//!
//! ```text
//! ∂(ε ρ u)/∂t + ε ρ (u·∇) u = −ε ∇p + ε μ ∇²u − β (u − v)        momentum
//! ∂ε/∂t + ∇·(ε u) = 0                                              continuity
//! ```
//!
//! u is the interstitial gas velocity, ε the voidage, v the particles' velocity, β (u − v) the
//! drag of the particles per unit volume (their reaction on the gas), and p the pressure less the
//! gas's own hydrostatic part (ρ g is absorbed into it, so p measures what the bed and the flow
//! cost; the particles get the hydrostatic part back as their buoyancy).
//!
//! One step of Δt: the momentum equation is advanced with the pressure left out, explicitly in
//! advection (first-order upwind, for robustness on the coarse grids of a bed) and viscosity, and
//! implicitly in the drag (which is stiff in a packed bed): (ερ/Δt + β) û = ερ/Δt uⁿ + explicit
//! terms + β v. Then u = û − a ∇p with a = ε/(ερ/Δt + β) on each face, and continuity gives
//! Σ_faces ε a A ∂p/∂n = Σ ε A û + V ∂ε/∂t: a symmetric positive definite pressure equation,
//! solved by MIC(0)-preconditioned conjugate gradients ([`super::pcg`]).
//!
//! Boundaries: the four side faces are walls (no flow through them; tangential velocity
//! no-slip or free-slip), the bottom is the inlet (given superficial velocity U per face, no
//! tangential velocity), the top the outlet (p = 0, zero normal gradient of the velocity). The
//! inlet's flux is U times the face's area; its interstitial velocity, which the particles just
//! above the distributor feel and the first face's advection sees upstream, is U/ε of the cell
//! above it (continuity across the distributor plane: taking the plenum's U there instead cut
//! the drag on the bottom layer of a packed bed by ~40 % and the bed's total by ~2 %).
//!
//! With the k–ε option ([`super::turbulence`]) the viscous term becomes ε ∇·((μ + μ_t) ∇u), with
//! the wall functions' stress at no-slip walls, and each step ends with the step of k and ε_d in
//! the new velocities; without it (the default) the laminar step is exactly what it was.

use super::grid::Grid;
use super::pcg::{Poisson, SolveStats};
use super::turbulence::KEpsilon;

pub use crate::case::schema::WallKind;

/// What one [`GasSolver::advance`] took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AdvanceStats {
    /// Steps.
    pub steps: u64,
    /// Pressure-solve iterations, summed.
    pub iterations: u64,
    /// The most one solve took.
    pub max_iterations: usize,
    /// The largest final relative residual.
    pub max_residual: f64,
    /// Solves that stopped at the iteration limit.
    pub unconverged: u64,
}

/// The gas field and the arrays the particles set.
#[derive(Clone, Debug)]
pub struct GasSolver {
    /// The grid.
    pub grid: Grid,
    /// Density, kg/m³.
    pub rho: f64,
    /// Dynamic viscosity, Pa·s.
    pub mu: f64,
    /// Tangential condition on the walls normal to x and to y.
    pub walls: [WallKind; 2],
    /// Interstitial velocity on the faces normal to each axis, m/s.
    pub vel: [Vec<f64>; 3],
    /// Pressure less the gas's hydrostatic part, at cell centres, Pa (0 at the outlet).
    pub p: Vec<f64>,
    /// ∂p/∂x_a on the faces normal to a (for the particles' pressure-gradient force), Pa/m.
    pub grad: [Vec<f64>; 3],
    /// Voidage per cell.
    pub eps: Vec<f64>,
    /// ∂ε/∂t per cell over the coupling interval, 1/s.
    pub eps_rate: Vec<f64>,
    /// The particles' drag coefficient β per face, Σ w k / V_cell, kg/(m³·s).
    pub drag: [Vec<f64>; 3],
    /// Σ w k v_a / V_cell per face, N/m³.
    pub drag_v: [Vec<f64>; 3],
    /// Superficial velocity through each bottom face (x fastest), m/s.
    pub inlet: Vec<f64>,
    /// Relative tolerance of the pressure solve.
    pub tolerance: f64,
    /// Iteration limit of the pressure solve.
    pub max_iterations: usize,
    /// Courant number of the advective time-step limit.
    pub cfl: f64,
    /// The last pressure solve.
    pub last: SolveStats,
    /// The k–ε model ([`super::turbulence`]), or None for laminar gas.
    pub turbulence: Option<KEpsilon>,
    poisson: Poisson,
    coef: [Vec<f64>; 3],
    hat: [Vec<f64>; 3],
    rhs: Vec<f64>,
    /// Per cell, the sum of the magnitudes of the fluxes in `rhs`.
    scale: Vec<f64>,
    padded: [Vec<f64>; 3],
}

impl GasSolver {
    /// Gas at rest, ε = 1, on `grid`.
    pub fn new(grid: Grid, rho: f64, mu: f64, walls: [WallKind; 2]) -> GasSolver {
        let faces = |a| vec![0.0; grid.faces(a)];
        let n = grid.cells();
        GasSolver {
            rho,
            mu,
            walls,
            vel: [faces(0), faces(1), faces(2)],
            p: vec![0.0; n],
            grad: [faces(0), faces(1), faces(2)],
            eps: vec![1.0; n],
            eps_rate: vec![0.0; n],
            drag: [faces(0), faces(1), faces(2)],
            drag_v: [faces(0), faces(1), faces(2)],
            inlet: vec![0.0; grid.n[0] * grid.n[1]],
            tolerance: 1e-8,
            max_iterations: 2000,
            cfl: 0.5,
            last: SolveStats::default(),
            turbulence: None,
            poisson: Poisson::new(&grid),
            coef: [faces(0), faces(1), faces(2)],
            hat: [faces(0), faces(1), faces(2)],
            rhs: vec![0.0; n],
            scale: vec![0.0; n],
            padded: [Vec::new(), Vec::new(), Vec::new()],
            grid,
        }
    }

    /// Component `a` at face `idx` of `vel`, with ghost values past the boundaries: mirrored
    /// with a sign flip across a no-slip wall and the inlet, mirrored across a free-slip wall
    /// and the outlet; along its own axis the last face's value.
    #[inline(always)]
    fn get(&self, vel: &[f64], a: usize, idx: [isize; 3]) -> f64 {
        let dims = self.grid.face_dims(a);
        let mut ix = [0usize; 3];
        let mut sign = 1.0;
        for d in 0..3 {
            let m = dims[d] as isize;
            let i = idx[d];
            ix[d] = if i < 0 || i >= m {
                let flip = d != a
                    && match d {
                        2 => i < 0,
                        _ => self.walls[d] == WallKind::NoSlip,
                    };
                if flip {
                    sign = -sign;
                }
                i.clamp(0, m - 1) as usize
            } else {
                i as usize
            };
        }
        sign * vel[ix[0] + dims[0] * (ix[1] + dims[1] * ix[2])]
    }

    /// The largest stable step for the current velocities: advection at the Courant number
    /// [`GasSolver::cfl`] and explicit viscosity, s.
    pub fn stable_dt(&self) -> f64 {
        let mut rate = 0.0;
        for a in 0..3 {
            let mut umax = self.vel[a].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if a == 2 {
                // The inlet's velocity enters at this step even when the gas is still at rest.
                umax = self.inlet.iter().fold(umax, |m, v| m.max(v.abs()));
            }
            rate += umax / self.grid.h[a];
        }
        let nu = match &self.turbulence {
            None => self.mu / self.rho,
            Some(t) => (self.mu + t.max_viscosity()) / self.rho,
        };
        let visc: f64 = self.grid.h.iter().map(|h| 1.0 / (h * h)).sum();
        let dt_adv = if rate > 0.0 {
            self.cfl / rate
        } else {
            f64::INFINITY
        };
        let dt = dt_adv.min(0.5 / (nu * visc));
        match &self.turbulence {
            None => dt,
            Some(t) => dt.min(t.stable_dt(self)),
        }
    }

    /// Voidage on face `f` (index `idx`) normal to `a`: the mean of its two cells, the one cell
    /// at the outlet.
    #[inline(always)]
    pub(super) fn face_eps(&self, a: usize, idx: [usize; 3]) -> f64 {
        let g = &self.grid;
        let c = g.cell(
            idx[0].min(g.n[0] - 1),
            idx[1].min(g.n[1] - 1),
            idx[2].min(g.n[2] - 1),
        );
        if idx[a] == g.n[a] {
            return self.eps[c];
        }
        let mut lo = idx;
        lo[a] -= 1;
        0.5 * (self.eps[c] + self.eps[g.cell(lo[0], lo[1], lo[2])])
    }

    /// Advances the gas by `dt` in equal steps no longer than [`GasSolver::stable_dt`].
    pub fn advance(&mut self, dt: f64) -> AdvanceStats {
        let mut left = dt;
        let mut out = AdvanceStats::default();
        while left > 1e-12 * dt {
            let m = (left / self.stable_dt()).ceil().max(1.0);
            let h = left / m;
            self.step(h);
            left -= h;
            out.steps += 1;
            out.iterations += self.last.iterations as u64;
            out.max_iterations = out.max_iterations.max(self.last.iterations);
            out.max_residual = out.max_residual.max(self.last.residual);
            out.unconverged += u64::from(!self.last.converged);
        }
        out
    }

    /// Starts the turbulence (if any) at what the inlet brings now ([`KEpsilon::start`]).
    pub fn start_turbulence(&mut self) {
        if let Some(mut t) = self.turbulence.take() {
            t.start(self);
            self.turbulence = Some(t);
        }
    }

    /// One projection step of `dt`, then the turbulence's step in the new velocities.
    pub fn step(&mut self, dt: f64) {
        self.predict(dt);
        self.pressure();
        self.correct();
        if let Some(mut t) = self.turbulence.take() {
            t.advance(self, dt);
            self.turbulence = Some(t);
        }
    }

    /// Each velocity component with one layer of ghost faces around it (the boundary values of
    /// [`GasSolver::get`]), so that the predictor's stencils index it directly.
    fn fill_padded(&mut self) {
        for a in 0..3 {
            let d = self.grid.face_dims(a);
            let p = [d[0] + 2, d[1] + 2, d[2] + 2];
            let mut pad = std::mem::take(&mut self.padded[a]);
            pad.resize(p[0] * p[1] * p[2], 0.0);
            for k in 0..p[2] {
                for j in 0..p[1] {
                    for i in 0..p[0] {
                        let at = [i as isize - 1, j as isize - 1, k as isize - 1];
                        pad[i + p[0] * (j + p[1] * k)] = self.get(&self.vel[a], a, at);
                    }
                }
            }
            self.padded[a] = pad;
        }
    }

    /// û and a on every face that is not a wall or the inlet.
    fn predict(&mut self, dt: f64) {
        self.fill_padded();
        let g = &self.grid;
        let (rho, mu) = (self.rho, self.mu);
        // Strides of each component's padded array.
        let strides: [[usize; 3]; 3] = std::array::from_fn(|a| {
            let d = g.face_dims(a);
            [1, d[0] + 2, (d[0] + 2) * (d[1] + 2)]
        });
        for a in 0..3 {
            let dims = g.face_dims(a);
            let pa = &self.padded[a];
            let sa = strides[a];
            for k in 0..dims[2] {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        let idx = [i, j, k];
                        let f = g.face(a, i, j, k);
                        // Walls and the inlet keep their given velocity.
                        if idx[a] == 0 || (a < 2 && idx[a] == g.n[a]) {
                            self.hat[a][f] = self.vel[a][f];
                            self.coef[a][f] = 0.0;
                            continue;
                        }
                        let at = |s: &[usize; 3]| (i + 1) * s[0] + (j + 1) * s[1] + (k + 1) * s[2];
                        let pi = at(&sa);
                        let u = pa[pi];
                        let mut conv = 0.0;
                        let mut lap = 0.0;
                        let (mut up, mut down) = ([0.0; 3], [0.0; 3]);
                        for b in 0..3 {
                            let c = if b == a {
                                u
                            } else {
                                // The b-velocity at this face: its four neighbouring b-faces,
                                // at (idx − e_a or idx) × (idx or idx + e_b).
                                let (pb, sb) = (&self.padded[b], strides[b]);
                                let q = at(&sb);
                                let q0 = q - sb[a];
                                0.25 * (pb[q0] + pb[q0 + sb[b]] + pb[q] + pb[q + sb[b]])
                            };
                            let (uu, ud) = (pa[pi + sa[b]], pa[pi - sa[b]]);
                            let hb = g.h[b];
                            conv += if c > 0.0 {
                                c * (u - ud) / hb
                            } else {
                                c * (uu - u) / hb
                            };
                            lap += (uu - 2.0 * u + ud) / (hb * hb);
                            (up[b], down[b]) = (uu, ud);
                        }
                        let e = self.face_eps(a, idx);
                        let viscous = match &self.turbulence {
                            None => e * mu * lap,
                            Some(t) => e * t.viscous(g, &self.walls, mu, a, idx, u, up, down),
                        };
                        let den = e * rho / dt + self.drag[a][f];
                        let num = e * rho / dt * u - e * rho * conv + viscous + self.drag_v[a][f];
                        self.hat[a][f] = num / den;
                        self.coef[a][f] = e / den;
                    }
                }
            }
        }
    }

    /// Builds and solves the pressure equation.
    fn pressure(&mut self) {
        let g = &self.grid;
        let n = g.n;
        let mut m = std::mem::take(&mut self.poisson);
        m.diag.iter_mut().for_each(|v| *v = 0.0);
        for o in m.off.iter_mut() {
            o.iter_mut().for_each(|v| *v = 0.0);
        }
        let vol = g.cell_volume();
        for ((r, a), s) in self.rhs.iter_mut().zip(&mut self.scale).zip(&self.eps_rate) {
            *r = -vol * s;
            *a = (vol * s).abs();
        }
        let st = [1, n[0], n[0] * n[1]];
        for a in 0..3 {
            let area = g.face_area(a);
            let dims = g.face_dims(a);
            for k in 0..dims[2] {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        let idx = [i, j, k];
                        let f = g.face(a, i, j, k);
                        let ia = idx[a];
                        if a < 2 && (ia == 0 || ia == n[a]) {
                            continue;
                        }
                        if a == 2 && ia == 0 {
                            // The inlet: a given flux into the bottom cell.
                            let q = area * self.inlet[i + n[0] * j];
                            self.rhs[g.cell(i, j, 0)] += q;
                            self.scale[g.cell(i, j, 0)] += q.abs();
                            continue;
                        }
                        let e = self.face_eps(a, idx);
                        let flux = e * area * self.hat[a][f];
                        if a == 2 && ia == n[2] {
                            // The outlet: p = 0 on the face, half a cell above the last centre.
                            let c = g.cell(i, j, n[2] - 1);
                            m.diag[c] += e * self.coef[a][f] * area / (0.5 * g.h[a]);
                            self.rhs[c] -= flux;
                            self.scale[c] += flux.abs();
                            continue;
                        }
                        let mut lo = idx;
                        lo[a] -= 1;
                        let cl = g.cell(lo[0], lo[1], lo[2]);
                        let w = e * self.coef[a][f] * area / g.h[a];
                        m.off[a][cl] = w;
                        m.diag[cl] += w;
                        m.diag[cl + st[a]] += w;
                        self.rhs[cl] -= flux;
                        self.rhs[cl + st[a]] += flux;
                        self.scale[cl] += flux.abs();
                        self.scale[cl + st[a]] += flux.abs();
                    }
                }
            }
        }
        // The residual is a volume flux out of balance: small against the fluxes through the cells.
        let scale = self.scale.iter().map(|v| v * v).sum::<f64>().sqrt();
        self.last = m.solve(
            g,
            &self.rhs,
            &mut self.p,
            self.tolerance,
            scale,
            self.max_iterations,
        );
        self.poisson = m;
    }

    /// u = û − a ∇p, the inlet's velocity, and the pressure gradient for the particles.
    fn correct(&mut self) {
        let g = &self.grid;
        let n = g.n;
        for a in 0..3 {
            let dims = g.face_dims(a);
            for k in 0..dims[2] {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        let idx = [i, j, k];
                        let f = g.face(a, i, j, k);
                        let ia = idx[a];
                        let wall = a < 2 && (ia == 0 || ia == n[a]);
                        if wall || (a == 2 && ia == 0) {
                            continue;
                        }
                        let hi = g.cell(i.min(n[0] - 1), j.min(n[1] - 1), k.min(n[2] - 1));
                        let gradient = if a == 2 && ia == n[2] {
                            (0.0 - self.p[hi]) / (0.5 * g.h[a])
                        } else {
                            let mut lo = idx;
                            lo[a] -= 1;
                            (self.p[hi] - self.p[g.cell(lo[0], lo[1], lo[2])]) / g.h[a]
                        };
                        self.grad[a][f] = gradient;
                        self.vel[a][f] = self.hat[a][f] - self.coef[a][f] * gradient;
                    }
                }
            }
            // Boundary faces carry the gradient of their inner neighbour (for particles there).
            for k in 0..dims[2] {
                for j in 0..dims[1] {
                    for i in 0..dims[0] {
                        let idx = [i, j, k];
                        let ia = idx[a];
                        let first = ia == 0;
                        let last = a < 2 && ia == n[a];
                        if !(first || last) {
                            continue;
                        }
                        let mut inner = idx;
                        inner[a] = if first { 1 } else { n[a] - 1 };
                        let f = g.face(a, i, j, k);
                        self.grad[a][f] = if n[a] >= 2 {
                            self.grad[a][g.face(a, inner[0], inner[1], inner[2])]
                        } else {
                            0.0
                        };
                    }
                }
            }
        }
        for j in 0..n[1] {
            for i in 0..n[0] {
                let e = self.eps[g.cell(i, j, 0)];
                self.vel[2][g.face(2, i, j, 0)] = self.inlet[i + n[0] * j] / e;
            }
        }
    }

    /// The pressure at the inlet plane, averaged over the bottom cells and extrapolated from the
    /// two lowest rows to the plane, less the outlet's (0): the pressure drop across the column, Pa.
    pub fn pressure_drop(&self) -> f64 {
        let g = &self.grid;
        let mut s = 0.0;
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                let p0 = self.p[g.cell(i, j, 0)];
                s += if g.n[2] >= 2 {
                    1.5 * p0 - 0.5 * self.p[g.cell(i, j, 1)]
                } else {
                    p0
                };
            }
        }
        s / (g.n[0] * g.n[1]) as f64
    }

    /// The vertical momentum the gas brings in through the inlet less what it takes out at the
    /// outlet, per unit of the column's cross-section, Pa: Σ ρ U u_in A_f over the inlet faces
    /// (U the superficial velocity of a face, u_in = U/ε its interstitial one) less Σ ρ ε u² A_f
    /// over the outlet faces, over the column's area.
    ///
    /// Why it matters: over the whole column the gas's momentum balance in a steady state is
    /// ΔP·A + (in − out) = the force of the gas on the particles. The gas enters a bed at U/ε
    /// and leaves it above at U, so it gives the bed ρU²(1/ε − 1) per area more than ΔP: 1.3 %
    /// of a fluidised bed of 9 mm spheres at 2.4 m/s, where ρU² is 7 Pa.
    pub fn momentum_flux_difference(&self) -> f64 {
        let g = &self.grid;
        let top = g.n[2] - 1;
        let mut s = 0.0;
        for j in 0..g.n[1] {
            for i in 0..g.n[0] {
                let u_in = self.vel[2][g.face(2, i, j, 0)];
                let u_out = self.vel[2][g.face(2, i, j, g.n[2])];
                s +=
                    self.inlet[i + g.n[0] * j] * u_in - self.eps[g.cell(i, j, top)] * u_out * u_out;
            }
        }
        self.rho * s / (g.n[0] * g.n[1]) as f64
    }

    /// The mean pressure of cell row `k`, Pa.
    pub fn row_pressure(&self, k: usize) -> f64 {
        let g = &self.grid;
        let row = g.n[0] * g.n[1];
        self.p[k * row..(k + 1) * row].iter().sum::<f64>() / row as f64
    }

    /// The mean voidage of cell row `k`.
    pub fn row_voidage(&self, k: usize) -> f64 {
        let g = &self.grid;
        let row = g.n[0] * g.n[1];
        self.eps[k * row..(k + 1) * row].iter().sum::<f64>() / row as f64
    }

    /// The velocity at cell centres (the mean of each cell's two faces per axis), m/s.
    pub fn cell_velocity(&self) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.grid.cells()];
        self.cell_velocity_into(&mut out);
        out
    }

    /// [`GasSolver::cell_velocity`] into `out` (one entry per cell), without allocating.
    pub fn cell_velocity_into(&self, out: &mut [[f64; 3]]) {
        let g = &self.grid;
        for k in 0..g.n[2] {
            for j in 0..g.n[1] {
                for i in 0..g.n[0] {
                    let c = g.cell(i, j, k);
                    for a in 0..3 {
                        let mut hi = [i, j, k];
                        hi[a] += 1;
                        out[c][a] = 0.5
                            * (self.vel[a][g.face(a, i, j, k)]
                                + self.vel[a][g.face(a, hi[0], hi[1], hi[2])]);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn column(n: [usize; 3]) -> GasSolver {
        let grid = Grid {
            origin: [0.0; 3],
            h: [0.01; 3],
            n,
        };
        GasSolver::new(grid, 1.2, 1.8e-5, [WallKind::FreeSlip; 2])
    }

    /// A uniform inflow through an empty column leaves uniformly, with no pressure drop.
    #[test]
    fn plug_flow_through_an_empty_column() {
        let mut s = column([3, 2, 10]);
        s.tolerance = 1e-12;
        s.inlet.iter_mut().for_each(|u| *u = 1.5);
        s.advance(0.05);
        for k in 0..=10 {
            let w = s.vel[2][s.grid.face(2, 1, 1, k)];
            assert!((w - 1.5).abs() < 1e-9, "w = {w} at k = {k}");
        }
        assert!(s.pressure_drop().abs() < 1e-6, "{}", s.pressure_drop());
    }

    /// A uniform drag coefficient β on a column at rest particles gives ∂p/∂z = −β u/ε:
    /// ΔP = β U H / ε² with U = ε u the superficial velocity (Gidaspow's ε ∇p = −β u).
    #[test]
    fn uniform_drag_gives_the_darcy_pressure_drop() {
        let mut s = column([2, 1, 20]);
        let (eps, beta, u_sup) = (0.5, 400.0, 0.8);
        s.eps.iter_mut().for_each(|e| *e = eps);
        for a in 0..3 {
            s.drag[a].iter_mut().for_each(|b| *b = beta);
        }
        s.inlet.iter_mut().for_each(|u| *u = u_sup);
        s.advance(0.2);
        // The inlet face enters at ε = 1, so the bottom half cell sees ε from the cell.
        let h = 0.01;
        let want = beta * (u_sup / eps) / eps * (20.0 * h);
        let got = s.pressure_drop();
        assert!((got / want - 1.0).abs() < 0.02, "ΔP = {got}, want {want}");
        let per_row = (s.row_pressure(5) - s.row_pressure(15)) / (10.0 * h);
        assert!(
            (per_row / (want / (20.0 * h)) - 1.0).abs() < 1e-6,
            "{per_row}"
        );
    }
}
