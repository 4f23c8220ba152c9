//! The gas's k–ε model (`demx::fluid::turbulence`; issue 7), against analytic and published
//! references.

use crate::common;

use demx::fluid::grid::Grid;
use demx::fluid::solver::{GasSolver, WallKind};
use demx::fluid::turbulence::{Inflow, KEpsilon};

const RHO: f64 = 1.2;
const MU: f64 = 1.8e-5;

fn solver(h: [f64; 3], n: [usize; 3], walls: [WallKind; 2]) -> GasSolver {
    let grid = Grid {
        origin: [0.0; 3],
        h,
        n,
    };
    GasSolver::new(grid, RHO, MU, walls)
}

/// Decaying homogeneous turbulence: with u = 0 and k, ε_d uniform the model reduces to
/// dk/dt = −ε_d, dε_d/dt = −C2 ε_d²/k, whose solution is (Launder & Spalding 1974; Pope 2000,
/// *Turbulent Flows*, §10.4.2) k(t) = k0 (1 + (C2 − 1) ε0 t/k0)^(−1/(C2−1)). Each step decays k
/// and ε_d exactly with ε_d/k frozen at the old step's (first order), so the error of k after
/// t = 5 k0/ε0 is ≈ 0.4 f with f the step's fraction of k/ε_d: measured −0.20 % at f = 0.005
/// and −0.10 % at f = 0.0025 (the error halves with the step: first order; ε_d −0.39 % and
/// −0.20 %). The implicit sinks used until 2026-12-25 gave k −0.45 % and −0.22 % (ε_d −0.04 %
/// and −0.02 %). Costs < 0.1 s.
#[test]
fn homogeneous_decay_follows_the_analytic_power_law() {
    let (k0, e0): (f64, f64) = (0.02, 0.05);
    let c2: f64 = 1.92;
    let t_end = 5.0 * k0 / e0;
    let exact_k = (1.0 + (c2 - 1.0) * e0 * t_end / k0).powf(-1.0 / (c2 - 1.0));
    let exact_e = (1.0 + (c2 - 1.0) * e0 * t_end / k0).powf(-c2 / (c2 - 1.0));
    let mut errors = Vec::new();
    for f in [0.005, 0.0025] {
        let mut s = solver([0.01; 3], [3, 3, 4], [WallKind::FreeSlip; 2]);
        let inflow = Inflow {
            intensity: 0.05,
            length_scale: 0.01,
        };
        let mut t = KEpsilon::new(s.grid.cells(), inflow, f, MU);
        t.set_uniform(RHO, k0, e0);
        s.turbulence = Some(t);
        s.advance(t_end);
        let t = s.turbulence.as_ref().unwrap();
        // Every cell decays alike: free-slip walls take no flux and add no wall functions.
        let spread =
            t.k.iter()
                .fold(0.0f64, |m, k| m.max((k / t.k[0] - 1.0).abs()));
        assert!(spread < 1e-12, "k not uniform: {spread:e}");
        let ek = t.k[0] / (k0 * exact_k) - 1.0;
        let ee = t.dissipation[0] / (e0 * exact_e) - 1.0;
        println!("f = {f}: k {ek:+.3e}, ε_d {ee:+.3e} relative to the analytic decay");
        errors.push(ek);
    }
    assert!(
        errors[0].abs() < 5e-3,
        "k off by {:+.3e} at f = 0.005",
        errors[0]
    );
    let order = errors[0] / errors[1];
    assert!(
        (1.8..2.2).contains(&order),
        "halving the step divides the error by {order:.3}, not 2 (first order)"
    );
}

/// The particles' sink S_k,p = −2βk, with C3 (ε_d/k) S_k,p in the ε_d equation (Elghobashi &
/// Abou-Arab 1983, C3 = 1.2), in homogeneous turbulence at rest among particles: with a uniform
/// drag coefficient β and voidage ε the model reduces to dk/dt = −ε_d − a k and
/// dε_d/dt = −C2 ε_d²/k − C3 a ε_d, a = 2β/(ερ). Then ω = ε_d/k obeys the Riccati equation
/// dω/dt = −α ω² − γ ω (α = C2 − 1, γ = (C3 − 1) a), and
/// k(t) = k0 e^{−a t} [1 + (α ω0/γ)(1 − e^{−γ t})]^{−1/α}. β = 0.5 kg/(m³·s) on every face (the
/// coupling's per-face drag, averaged per cell) at ε = 0.6 makes a ≈ 1.4/s against ω0 = 2.5/s:
/// drag and dissipation both matter. The drag's e^{−aΔt} is exact at any step, and the step is
/// capped at a fraction f of k/ε_d alone: measured, at f = 0.005 and 0.0025, k −0.28 % and
/// −0.14 % off after t = 5 k0/ε0 (first order), in 331 and 660 steps. (The implicit sinks used
/// until 2026-12-25 needed the cap f/(ε_d/k + a): +0.37 % and +0.18 % in 888 and 1772 steps;
/// with that scheme and the cap on k/ε_d alone the drag's a Δt went unresolved late in the run
/// and k was +1.6 % off.) Costs < 0.1 s.
#[test]
fn particles_drain_the_turbulence_as_the_analytic_sink_gives() {
    let (k0, e0): (f64, f64) = (0.02, 0.05);
    let (c2, c3): (f64, f64) = (1.92, 1.2);
    let (voidage, beta) = (0.6, 0.5);
    let a = 2.0 * beta / (voidage * RHO);
    let (alpha, gamma, w0) = (c2 - 1.0, (c3 - 1.0) * a, e0 / k0);
    let t_end = 5.0 * k0 / e0;
    let exact = k0
        * (-a * t_end).exp()
        * (1.0 + alpha * w0 / gamma * (1.0 - (-gamma * t_end).exp())).powf(-1.0 / alpha);
    let mut errors = Vec::new();
    for f in [0.005, 0.0025] {
        let mut s = solver([0.01; 3], [3, 3, 4], [WallKind::FreeSlip; 2]);
        s.eps.iter_mut().for_each(|e| *e = voidage);
        for d in s.drag.iter_mut() {
            d.iter_mut().for_each(|b| *b = beta);
        }
        let inflow = Inflow {
            intensity: 0.05,
            length_scale: 0.01,
        };
        let mut t = KEpsilon::new(s.grid.cells(), inflow, f, MU);
        t.set_uniform(RHO, k0, e0);
        s.turbulence = Some(t);
        let steps = s.advance(t_end).steps;
        let k = s.turbulence.as_ref().unwrap().k[0];
        let err = k / exact - 1.0;
        println!("f = {f}: k = {k:.6e} against {exact:.6e} ({err:+.3e}) in {steps} steps");
        errors.push(err);
    }
    assert!(errors[0].abs() < 5e-3, "k off by {:+.3e}", errors[0]);
    let order = errors[0] / errors[1];
    assert!((1.8..2.2).contains(&order), "error ratio {order:.3}, not 2");
}

/// A packed bed's drag: a = 2β/(ερ) = 1000/s (β = 240 kg/(m³·s) at ε = 0.4, the order of
/// Ergun's in a bed of 9 mm spheres) against the turbulence's own ε_d/k = 0.1/s. The gas step is
/// then f k/ε_d (0.5 s at f = 0.05; the transport's and the viscosity's limits, on 20 mm cells
/// at μ_t = 0.6 μ, are 2.2 s), not
/// the drag's f/(ε_d/k + a) = 50 μs that it was, and one step of 5/a = 5 ms takes k and ε_d
/// down by the sink's exact factors, to the closed-form decay of
/// `particles_drain_the_turbulence_as_the_analytic_sink_gives` within ε_d/k Δt = 5e-4 (the
/// freezing of ε_d/k over the step, the module doc of `demx::fluid::turbulence`). The implicit
/// step (1 + aΔt)⁻¹ would leave k at 1/6 of k0 against e⁻⁵ = 0.0067. Measured: k and ε_d within
/// −2.2e-5 and −5.6e-5 of the closed form.
#[test]
fn a_packed_beds_drag_neither_caps_the_step_nor_loses_accuracy() {
    let (k0, e0): (f64, f64) = (1e-5, 1e-6);
    let (c2, c3, f): (f64, f64, f64) = (1.92, 1.2, 0.05);
    let (voidage, a) = (0.4, 1000.0);
    let beta = a * voidage * RHO / 2.0;
    let mut s = solver([0.02; 3], [3, 3, 4], [WallKind::FreeSlip; 2]);
    s.eps.iter_mut().for_each(|e| *e = voidage);
    for d in s.drag.iter_mut() {
        d.iter_mut().for_each(|b| *b = beta);
    }
    let mut t = KEpsilon::new(s.grid.cells(), inflow(0.05, 0.01), f, MU);
    t.set_uniform(RHO, k0, e0);
    s.turbulence = Some(t);
    let dt = s.stable_dt();
    println!(
        "gas step {dt:.4e} s against the drag's 1/a = {:.1e} s",
        1.0 / a
    );
    assert!(
        (dt / (f * k0 / e0) - 1.0).abs() < 1e-12,
        "the step {dt} s is not f k/ε_d"
    );
    let step = 5.0 / a;
    let stats = s.advance(step);
    assert_eq!(stats.steps, 1);
    // The closed form of the test above: ω = ε_d/k obeys dω/dt = −α ω² − γ ω.
    let (alpha, gamma, w0) = (c2 - 1.0, (c3 - 1.0) * a, e0 / k0);
    let factor = 1.0 + alpha * w0 / gamma * (1.0 - (-gamma * step).exp());
    let exact_k = k0 * (-a * step).exp() * factor.powf(-1.0 / alpha);
    let exact_w = w0 * (-gamma * step).exp() / factor;
    let t = s.turbulence.as_ref().unwrap();
    let ek = t.k[0] / exact_k - 1.0;
    let ee = t.dissipation[0] / (exact_w * exact_k) - 1.0;
    println!("one step of 5/a: k {ek:+.2e}, ε_d {ee:+.2e} off the closed form");
    assert!(ek.abs() < w0 * step, "k off by {ek:+.3e}");
    assert!(ee.abs() < c2 * w0 * step, "ε_d off by {ee:+.3e}");
}

/// A plane channel `width` wide (walls at x = 0 and x = width, no-slip, with wall functions),
/// `length` long, fed with a uniform `u` carrying the turbulence `inflow` (None: laminar), run
/// for `flows` flow-through times.
fn channel(
    width: f64,
    length: f64,
    cells: [usize; 2],
    u: f64,
    inflow: Option<Inflow>,
    flows: f64,
) -> GasSolver {
    let n = [cells[0], 1, cells[1]];
    let h = [
        width / n[0] as f64,
        width / n[0] as f64,
        length / n[2] as f64,
    ];
    let mut s = solver(h, n, [WallKind::NoSlip, WallKind::FreeSlip]);
    s.tolerance = 1e-10;
    s.inlet.iter_mut().for_each(|v| *v = u);
    if let Some(inflow) = inflow {
        let mut t = KEpsilon::new(s.grid.cells(), inflow, 0.05, MU);
        t.start(&s);
        s.turbulence = Some(t);
    }
    s.advance(flows * length / u);
    s
}

fn inflow(intensity: f64, length_scale: f64) -> Inflow {
    Inflow {
        intensity,
        length_scale,
    }
}

/// The wall stress at row `k` (mean over both walls), from the wall's effective viscosity.
fn wall_stress(s: &GasSolver, k: usize) -> f64 {
    let g = &s.grid;
    let t = s.turbulence.as_ref().unwrap();
    let y_p = 0.5 * g.h[0];
    let mut sum = 0.0;
    for i in [0, g.n[0] - 1] {
        let c = g.cell(i, 0, k);
        let w = 0.5 * (s.vel[2][g.face(2, i, 0, k)] + s.vel[2][g.face(2, i, 0, k + 1)]);
        sum += t.wall_mu[0][c] * w / y_p;
    }
    0.5 * sum
}

/// Fully developed turbulent flow in a plane channel: the wall stress against Dean's (1978,
/// J. Fluids Eng. 100, 215) correlation c_f = τ_w/(½ ρ U_m²) = 0.073 Re_m^(−1/4), Re_m = U_m H/ν
/// (H the channel's height, U_m the bulk velocity). The solver has no periodic boundaries, so the
/// channel is long (60 H) with a uniform inflow at 5 % intensity; rows 48–55 H downstream are
/// developed (their c_f differ by < 1 %). Walls at x = 0 and H = 0.1 m with wall functions, 10
/// cells across (first cell at y+ ≈ 52 and 220: in the log layer), free slip along y.
///
/// Measured (c_f against Dean): −7.5 % at Re_m = 2·10⁴ and −2.3 % at 10⁵; at 2·10⁴ −8.7 %, −7.5 %,
/// −7.3 % with 6, 10 and 20 cells across (grid-converged: the gap is the model's, the standard
/// k–ε with wall functions, whose c_f is usually within 5–10 % of the correlations — hence the
/// tolerance of 10 %). The momentum balance of the developed flow, −dp/dz H/2 = τ_w, holds within
/// 1 %. A separate 1-D solution of the fully developed channel with the same model and wall
/// functions (time-marched to steady state at a fixed bulk velocity, 10 cells across; a check
/// made once, 2026-12-14, in Python) gives c_f 7.57 % below Dean's, the first cell's velocity
/// 2.4238 m/s (here 2.4236) and k 0.08149 m²/s² (here 0.08160): the gap is the model's, not this
/// solver's. Costs about 7 s (two runs of 1200 cells, three flow-through times each).
#[test]
fn channel_wall_stress_follows_dean() {
    let (width, length) = (0.1, 6.0);
    for (u, re_want) in [(3.0, 2e4), (15.0, 1e5)] {
        let s = channel(width, length, [10, 120], u, Some(inflow(0.05, 0.01)), 3.0);
        let re = u * width * RHO / MU;
        assert!((re / re_want - 1.0).abs() < 0.01);
        let dean = 0.073 * re.powf(-0.25);
        let g = &s.grid;
        let t = s.turbulence.as_ref().unwrap();
        let cf = |k: usize| wall_stress(&s, k) / (0.5 * RHO * u * u);
        let (k1, k2) = (96, 110);
        let y_plus = RHO * 0.09f64.powf(0.25) * t.k[g.cell(0, 0, k2)].sqrt() * 0.5 * g.h[0] / MU;
        let dpdz = (s.row_pressure(k2 - 5) - s.row_pressure(k2 + 5)) / (10.0 * g.h[2]);
        let balance = dpdz * 0.5 * width / wall_stress(&s, k2) - 1.0;
        println!(
            "Re_m = {re:.0}: c_f = {:.5} against Dean's {dean:.5} ({:+.2} %), y+ = {y_plus:.0}, \
             developed to {:+.2} %, −dp/dz H/2 = τ_w {:+.2} %",
            cf(k2),
            100.0 * (cf(k2) / dean - 1.0),
            100.0 * (cf(k2) / cf(k1) - 1.0),
            100.0 * balance
        );
        assert!(
            (30.0..300.0).contains(&y_plus),
            "first cell at y+ = {y_plus}"
        );
        assert!((cf(k2) / cf(k1) - 1.0).abs() < 0.01, "not developed");
        assert!(
            balance.abs() < 0.01,
            "momentum balance off by {balance:+.3e}"
        );
        assert!(
            (cf(k2) / dean - 1.0).abs() < 0.10,
            "c_f = {} against Dean's {dean} at Re_m = {re}",
            cf(k2)
        );
    }
}

/// The laminar limit: a channel at Re_m = 67 (H = 10 mm, 0.1 m/s) fed with little turbulence
/// (1 % intensity, ℓ = 1 mm: μ_t/μ = C_μ^¼ k^½ ℓ ρ/μ = 0.045 at the inlet) stays laminar: the eddy
/// viscosity decays downstream (the wall cells, in the viscous sublayer, dissipate k at
/// 2 μ k/(ρ y_P²), and nothing produces it) and the velocity is the laminar solver's. Measured:
/// the largest μ_t/μ of each 5 H of the channel falls from 1.1e-2 to 3.1e-4 at its end, and the
/// velocity lies within 2.4e-4 U of the laminar run's. Costs < 0.5 s.
#[test]
fn little_inflow_turbulence_in_a_laminar_channel_stays_laminar() {
    let (width, length, u) = (0.01, 0.2, 0.1);
    let laminar = channel(width, length, [10, 40], u, None, 2.0);
    let s = channel(width, length, [10, 40], u, Some(inflow(0.01, 0.001)), 2.0);
    let t = s.turbulence.as_ref().unwrap();
    let g = &s.grid;
    let row = g.n[0] * g.n[1];
    // The largest μ_t/μ in each stretch of 5 H (10 rows).
    let bands: Vec<f64> = t
        .mu_t
        .chunks(10 * row)
        .map(|b| b.iter().fold(0.0f64, |m, v| m.max(v / MU)))
        .collect();
    let dv = s.vel[2]
        .iter()
        .zip(&laminar.vel[2])
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
        / u;
    let shown: Vec<String> = bands.iter().map(|b| format!("{b:.2e}")).collect();
    println!("largest μ_t/μ per 5 H: {shown:?}; velocity within {dv:.2e} U of the laminar run");
    assert!(
        bands.windows(2).all(|w| w[1] < w[0]),
        "μ_t grows: {bands:?}"
    );
    assert!(bands[0] < 0.05 && bands[3] < 2e-3, "μ_t/μ: {bands:?}");
    assert!(
        dv < 1e-3,
        "velocity differs from the laminar run's by {dv} U"
    );
}

/// `[gas] turbulence = { model = "k_epsilon", … }` turns the model on in a run, and its fields go
/// into the gas VTK files; without the key the gas is laminar and they do not. Two runs of the
/// settling-sphere case cut to 0.02 s on 20 rows of cells with a 0.5 m/s inflow: < 1 s.
#[test]
fn the_case_option_turns_the_model_on_and_records_its_fields() {
    let case = include_str!("../../verification/cases/gas_settling_sphere.toml");
    let mut toml = case.to_string();
    for (from, to) in [
        ("duration = 5.0", "duration = 0.02"),
        ("cells = [3, 3, 1900]", "cells = [3, 3, 20]"),
        (
            "position = [0.054, 0.054, 68.0]",
            "position = [0.054, 0.054, 0.3]",
        ),
        ("vtk = false", "vtk = true"),
        ("inlet = { velocity = 0.0 }", "inlet = { velocity = 0.5 }"),
    ] {
        toml = common::edit(&toml, from, to);
    }
    let turbulent = common::edit(
        &toml,
        "coupling_interval = 10",
        "coupling_interval = 10\nturbulence = { model = \"k_epsilon\", intensity = 0.05, length_scale = 0.01 }",
    );
    for (text, on) in [(toml, false), (turbulent, true)] {
        let run = common::run_toml(&text, 1);
        let gas = run.case.file.gas.as_ref().unwrap();
        assert_eq!(gas.turbulence.intensity.is_some(), on);
        let vtk = run.dir.path().join("run/vtk");
        let last = std::fs::read_dir(&vtk)
            .unwrap()
            .flatten()
            .map(|e| e.path())
            .filter(|p| p.extension().is_some_and(|x| x == "vti"))
            .max()
            .expect("a gas VTK file");
        let body = std::fs::read_to_string(&last).unwrap();
        for name in [
            "turbulent_kinetic_energy",
            "turbulent_dissipation",
            "turbulent_viscosity",
        ] {
            assert_eq!(
                body.contains(&format!("Name=\"{name}\"")),
                on,
                "{name} in {}",
                last.display()
            );
        }
        if on {
            // k at the inlet's 3/2 (0.05 · 0.5 m/s)² = 9.4e-4 m²/s², positive and finite throughout.
            let k = field(&body, "turbulent_kinetic_energy");
            assert_eq!(k.len(), 180);
            assert!(k.iter().all(|v| v.is_finite() && *v > 0.0), "{k:?}");
            assert!(k.iter().any(|v| (v / 9.375e-4 - 1.0).abs() < 0.05), "{k:?}");
        }
    }
}

/// The values of the VTK data array `name` in `body`.
fn field(body: &str, name: &str) -> Vec<f64> {
    let start = body.find(&format!("Name=\"{name}\"")).unwrap();
    let rest = &body[start..];
    let open = rest.find('>').unwrap() + 1;
    let close = rest.find("</DataArray>").unwrap();
    rest[open..close]
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect()
}
