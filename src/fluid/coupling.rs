//! The coupling between the particle loop and the gas: the native engine
//! calls [`Coupling::add_forces`] at the end of every force evaluation; a dry run uses [`Dry`],
//! which adds nothing (so a dry run is bitwise what it was before the gas existed).
//!
//! [`GasPhase`] is the gas's coupling. Every `coupling_interval` particle steps it
//! 1. takes the voidage of each cell from the particles ([`super::voidage`]);
//! 2. spreads each particle's drag coefficient k (and k v) onto the faces around it with the same
//!    trilinear weights it interpolates the gas velocity with, so the reaction on the gas is
//!    exactly the sum of the drags the particles feel (Newton's third law, cell by cell);
//! 3. advances the gas over the interval ([`super::solver`]), with ∂ε/∂t from the change of the
//!    voidage over it.
//!
//! At every particle step each particle gets (Gidaspow 1994, model A; Zhou et al. 2010, J. Fluid
//! Mech. 661, 482, "set II"), with k, u and ∇p as it found them at the last advance (`Seen`)
//! and v its velocity now:
//!
//! ```text
//! F = k(ε, |u − v|) (u − v)        drag, k from the closure ([`super::drag`])
//!   − V_p ∇p                       the pressure gradient (the flow's part of the buoyancy)
//!   − V_p ρ_g g                    the gas's hydrostatic buoyancy (p excludes it)
//! ```
//!
//! with u and ∇p interpolated at the particle's centre and ε that of its cell.

use std::time::Instant;

use super::drag::Closure;
use super::grid::{Grid, Stencil};
use super::solver::GasSolver;
use super::turbulence::{Inflow, KEpsilon, DEFAULT_STEP_FRACTION};
use super::voidage::{solid_volume, voidage_from_solid, Method, MIN_VOIDAGE};
use crate::case::schema::{Gas, GasInlet, TurbulenceModel};
use crate::particles::Particles;

/// What the particle loop calls once per force evaluation.
pub trait Coupling: Send {
    /// Adds the fluid's force on each particle (internal order) to `particles.force`, at run
    /// time `time`.
    fn add_forces(&mut self, time: f64, particles: &mut Particles);

    /// The gas phase, when there is one (for recording).
    fn gas(&self) -> Option<&GasPhase> {
        None
    }
}

/// No fluid: a dry run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Dry;

impl Coupling for Dry {
    fn add_forces(&mut self, _time: f64, _particles: &mut Particles) {}
}

/// Counters and timers of the gas, for the run log.
#[derive(Clone, Copy, Debug, Default)]
pub struct GasStats {
    /// Gas advances (one per coupling interval).
    pub advances: u64,
    /// Gas steps (advances times their CFL sub-steps).
    pub steps: u64,
    /// Pressure-solve iterations, summed over the steps.
    pub iterations: u64,
    /// The most iterations one solve took.
    pub max_iterations: usize,
    /// The largest final relative residual.
    pub max_residual: f64,
    /// Solves that stopped at the iteration limit.
    pub unconverged: u64,
    /// Wall time in the gas and the coupling, s.
    pub wall_time: f64,
}

/// The inlet's velocity as a function of time and position.
#[derive(Clone, Debug)]
struct Inlet {
    spec: GasInlet,
    /// Which bottom faces lie under the jet.
    jet: Vec<bool>,
}

impl Inlet {
    fn new(spec: &GasInlet, grid: &Grid) -> Inlet {
        let (centre, _) = grid.footprint();
        let mut jet = vec![false; grid.n[0] * grid.n[1]];
        if let Some(j) = &spec.jet {
            for jy in 0..grid.n[1] {
                for ix in 0..grid.n[0] {
                    let x = grid.origin[0] + (ix as f64 + 0.5) * grid.h[0];
                    let y = grid.origin[1] + (jy as f64 + 0.5) * grid.h[1];
                    jet[ix + grid.n[0] * jy] = (x - centre[0]).abs() < 0.5 * j.width[0]
                        && (y - centre[1]).abs() < 0.5 * j.width[1];
                }
            }
        }
        Inlet {
            spec: spec.clone(),
            jet,
        }
    }

    /// The background superficial velocity at run time t, m/s.
    fn background(&self, t: f64) -> f64 {
        match (&self.spec.ramp, self.spec.velocity) {
            (Some(r), _) => {
                if t <= r.start {
                    r.from
                } else if t >= r.end {
                    r.to
                } else {
                    r.from + (r.to - r.from) * (t - r.start) / (r.end - r.start)
                }
            }
            (None, Some(u)) => u,
            (None, None) => 0.0,
        }
    }

    /// The rate of change of the background velocity at run time t, m/s².
    fn background_rate(&self, t: f64) -> f64 {
        match &self.spec.ramp {
            Some(r) if t > r.start && t < r.end => (r.to - r.from) / (r.end - r.start),
            _ => 0.0,
        }
    }

    fn fill(&self, t: f64, out: &mut [f64]) {
        let u = self.background(t);
        let jet = self.spec.jet.map_or(u, |j| j.velocity);
        for (o, &in_jet) in out.iter_mut().zip(&self.jet) {
            *o = if in_jet { jet } else { u };
        }
    }
}

/// What each particle sees of the gas since the last advance: the gas is frozen between
/// advances, and a particle moves a small fraction of a cell in a coupling interval (0.1 mm per
/// 1e-4 s step at 1 m/s, against cells of 2 d), so the drag coefficient k, the gas velocity u and
/// the pressure gradient at its centre are taken once per advance; the drag follows the
/// particle's velocity at every step, F = k (u − v). (CFDEM-coupling freezes the whole force over
/// its DEM sub-steps; with `coupling_interval = 1` this is the force at every step.) The entries
/// follow the particles through the neighbour list's reorderings by id.
#[derive(Clone, Debug, Default)]
struct Seen {
    /// The particles' ids in the order the entries are kept.
    id: Vec<u64>,
    /// Drag coefficient, kg/s.
    k: Vec<f64>,
    /// Interstitial gas velocity at the centre, m/s.
    u: Vec<[f64; 3]>,
    /// Pressure gradient at the centre, Pa/m.
    grad: Vec<[f64; 3]>,
}

impl Seen {
    /// Reorders the entries to the particles' current order `ids` (a permutation of `self.id`).
    fn follow(&mut self, ids: &[u64]) {
        let at: std::collections::HashMap<u64, usize> =
            self.id.iter().enumerate().map(|(i, &id)| (id, i)).collect();
        let order: Vec<usize> = ids.iter().map(|id| at[id]).collect();
        self.k = order.iter().map(|&j| self.k[j]).collect();
        self.u = order.iter().map(|&j| self.u[j]).collect();
        self.grad = order.iter().map(|&j| self.grad[j]).collect();
        self.id = ids.to_vec();
    }
}

/// The gas phase and its coupling to the particles.
pub struct GasPhase {
    /// The gas.
    pub solver: GasSolver,
    /// The drag closure.
    pub closure: Closure,
    /// How the voidage is computed.
    pub method: Method,
    /// Counters and timers.
    pub stats: GasStats,
    inlet: Inlet,
    /// Particle steps per gas advance.
    interval: u64,
    /// Particle time step, s.
    dt: f64,
    gravity: [f64; 3],
    solid: Vec<f64>,
    eps_new: Vec<f64>,
    /// Run time the gas has reached, s; None before the first call.
    gas_time: Option<f64>,
    /// The gas's force on all particles at the last call, less the hydrostatic buoyancy
    /// (drag and −V ∇p), N.
    pub particle_force: [f64; 3],
    seen: Seen,
}

impl GasPhase {
    /// The gas of a checked `[gas]` table, for particle steps of `dt` under `gravity`.
    pub fn new(gas: &Gas, dt: f64, gravity: [f64; 3]) -> GasPhase {
        let grid = Grid {
            origin: gas.origin,
            h: gas.cell_size,
            n: gas.cells,
        };
        let mut solver = GasSolver::new(grid, gas.density, gas.viscosity, [gas.walls; 2]);
        solver.tolerance = gas.pressure_tolerance.unwrap_or(1e-8);
        solver.max_iterations = gas.max_iterations.unwrap_or(2000);
        solver.cfl = gas.cfl.unwrap_or(0.5);
        if gas.turbulence.model == TurbulenceModel::KEpsilon {
            let t = &gas.turbulence;
            // case::check makes sure both are there for k_epsilon.
            let inflow = Inflow {
                intensity: t.intensity.unwrap_or_default(),
                length_scale: t.length_scale.unwrap_or_default(),
            };
            let fraction = t.time_step_fraction.unwrap_or(DEFAULT_STEP_FRACTION);
            let cells = solver.grid.cells();
            solver.turbulence = Some(KEpsilon::new(cells, inflow, fraction, gas.viscosity));
        }
        let inlet = Inlet::new(&gas.inlet, &solver.grid);
        let n = solver.grid.cells();
        GasPhase {
            closure: gas.drag,
            method: gas.voidage,
            stats: GasStats::default(),
            inlet,
            interval: gas.coupling_interval.unwrap_or(1),
            dt,
            gravity,
            solid: vec![0.0; n],
            eps_new: vec![1.0; n],
            gas_time: None,
            particle_force: [0.0; 3],
            seen: Seen::default(),
            solver,
        }
    }

    /// The mean superficial velocity through the inlet now, m/s.
    pub fn inlet_velocity(&self) -> f64 {
        let s = &self.solver;
        s.inlet.iter().sum::<f64>() / s.inlet.len() as f64
    }

    /// The background (outside the jet) superficial velocity at run time t, m/s.
    pub fn background_velocity(&self, t: f64) -> f64 {
        self.inlet.background(t)
    }

    /// The jet's width along x (m) and which inlet faces lie under it, when there is a jet.
    pub fn jet(&self) -> Option<(f64, &[bool])> {
        self.inlet
            .spec
            .jet
            .map(|j| (j.width[0], self.inlet.jet.as_slice()))
    }

    /// The rate of change of the mean superficial inlet velocity at run time t, m/s² (the jet
    /// holds its velocity; the background may ramp).
    pub fn inlet_rate(&self, t: f64) -> f64 {
        let outside = self.inlet.jet.iter().filter(|j| !**j).count();
        self.inlet.background_rate(t) * outside as f64 / self.inlet.jet.len() as f64
    }

    /// The voidage per cell from the particles, into `eps_new`.
    fn voidage(&mut self, p: &Particles) {
        let g = &self.solver.grid;
        solid_volume(g, self.method, &p.pos, &p.radius, &mut self.solid);
        voidage_from_solid(g, &self.solid, &mut self.eps_new);
    }

    /// The drag coefficient k of particle i in the current gas, the gas velocity there, and
    /// the stencils over each axis's faces at its centre (for the pressure gradient and for
    /// spreading its drag onto the gas).
    #[inline(always)]
    fn drag_at(&self, p: &Particles, i: usize) -> (f64, [f64; 3], [Stencil; 3]) {
        let s = &self.solver;
        let x = &p.pos[i];
        let st: [Stencil; 3] = std::array::from_fn(|a| s.grid.stencil(Some(a), x));
        let u: [f64; 3] = std::array::from_fn(|a| st[a].apply(&s.vel[a]));
        let w = [u[0] - p.vel[i][0], u[1] - p.vel[i][1], u[2] - p.vel[i][2]];
        let slip = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        let eps = s.eps[s.grid.cell_of(x)].max(MIN_VOIDAGE);
        let k = self
            .closure
            .coefficient(eps, 2.0 * p.radius[i], slip, s.rho, s.mu);
        (k, u, st)
    }

    /// What each particle sees of the gas as it is now ([`Seen`]).
    fn refresh(&mut self, p: &Particles) {
        let n = p.len();
        let mut c = std::mem::take(&mut self.seen);
        c.id.clone_from(&p.id);
        c.k.resize(n, 0.0);
        c.u.resize(n, [0.0; 3]);
        c.grad.resize(n, [0.0; 3]);
        for i in 0..n {
            let (k, u, st) = self.drag_at(p, i);
            c.k[i] = k;
            c.u[i] = u;
            c.grad[i] = std::array::from_fn(|a| st[a].apply(&self.solver.grad[a]));
        }
        self.seen = c;
    }

    /// Advances the gas from its time to `time` with the particles as they are now.
    fn advance(&mut self, time: f64, p: &Particles, from: f64) {
        self.voidage(p);
        let span = time - from;
        let s = &mut self.solver;
        for ((r, e_new), e_old) in s.eps_rate.iter_mut().zip(&self.eps_new).zip(&s.eps) {
            *r = (e_new - e_old) / span;
        }
        s.eps.copy_from_slice(&self.eps_new);
        for a in 0..3 {
            s.drag[a].iter_mut().for_each(|v| *v = 0.0);
            s.drag_v[a].iter_mut().for_each(|v| *v = 0.0);
        }
        let inv_v = 1.0 / self.solver.grid.cell_volume();
        for i in 0..p.len() {
            let (k, _, st) = self.drag_at(p, i);
            let s = &mut self.solver;
            for (a, st) in st.iter().enumerate() {
                st.spread(&mut s.drag[a], k * inv_v);
                st.spread(&mut s.drag_v[a], k * p.vel[i][a] * inv_v);
            }
        }
        let s = &mut self.solver;
        self.inlet.fill(time, &mut s.inlet);
        let a = s.advance(span);
        let st = &mut self.stats;
        st.steps += a.steps;
        st.iterations += a.iterations;
        st.max_iterations = st.max_iterations.max(a.max_iterations);
        st.max_residual = st.max_residual.max(a.max_residual);
        st.unconverged += a.unconverged;
        st.advances += 1;
    }
}

impl Coupling for GasPhase {
    fn add_forces(&mut self, time: f64, p: &mut Particles) {
        let t0 = Instant::now();
        match self.gas_time {
            None => {
                // The gas starts at rest in the voidage of the initial packing.
                self.voidage(p);
                self.solver.eps.copy_from_slice(&self.eps_new);
                self.inlet.fill(time, &mut self.solver.inlet);
                self.solver.start_turbulence();
                self.gas_time = Some(time);
                self.refresh(p);
            }
            Some(from) => {
                if time - from >= (self.interval as f64 - 0.5) * self.dt {
                    self.advance(time, p, from);
                    self.gas_time = Some(time);
                    self.refresh(p);
                } else if self.seen.id != p.id {
                    self.seen.follow(&p.id);
                }
            }
        }
        let rho = self.solver.rho;
        let g = self.gravity;
        let c = &self.seen;
        let mut total = [0.0; 3];
        for i in 0..p.len() {
            let r = p.radius[i];
            let vol = 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
            for a in 0..3 {
                let f = c.k[i] * (c.u[i][a] - p.vel[i][a]) - vol * c.grad[i][a];
                total[a] += f;
                p.force[i][a] += f - vol * rho * g[a];
            }
        }
        self.particle_force = total;
        self.stats.wall_time += t0.elapsed().as_secs_f64();
    }

    fn gas(&self) -> Option<&GasPhase> {
        Some(self)
    }
}
