//! docs/verification.md §6, single sphere settling: a sphere released at rest in still air reaches the
//! Schiller & Naumann (1933) terminal velocity within 2 %, with cells ≥ 3 d.
//!
//! u_t solves (ρ_p − ρ_g) g π d³/6 = ½ C_d(Re) ρ_g (π d²/4) u_t², C_d = 24/Re (1 + 0.15 Re^0.687)
//! (Re < 1000; 0.44 above): 9 mm polystyrene (ρ_p = 1042) in air (ρ_g = 1.2, μ = 1.8e-5)
//! 15.233 m/s, 1 mm glass (2500) 6.839 m/s. The sphere approaches u_t like tanh(g' t/u_t), so each
//! run lasts 3.2 to 3.4 u_t/g, where the analytic approach is within 0.4 % of u_t: the column is
//! tens of metres tall.

use std::path::Path;

use demx::case::Case;
use demx::engine::native::Simulation;
use demx::fluid::drag::schiller_naumann;
use demx::fluid::GasPhase;

/// The Schiller–Naumann terminal velocity, by bisection of the force balance.
fn terminal_velocity(d: f64, rho_p: f64, rho_g: f64, mu: f64, g: f64) -> f64 {
    let net = |u: f64| {
        let re = rho_g * d * u / mu;
        (rho_p - rho_g) * g * std::f64::consts::PI * d.powi(3) / 6.0
            - 0.5 * schiller_naumann(re) * rho_g * 0.25 * std::f64::consts::PI * d * d * u * u
    };
    let (mut lo, mut hi) = (1e-9, 1e3);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if net(m) > 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    lo
}

/// Runs the case to its end and returns the sphere's final settling speed, m/s.
fn settle(case: &Case) -> f64 {
    let gas = case.file.gas.as_ref().expect("a gas case");
    let mut sim = Simulation::new(case);
    sim.coupling = Box::new(GasPhase::new(gas, case.dt, case.gravity));
    sim.prepare();
    for _ in 0..case.steps {
        sim.step();
    }
    let g = sim.coupling.gas().expect("the gas phase");
    eprintln!(
        "{} gas steps, {:.1} pressure iterations per step, {:.1} s in the gas",
        g.stats.steps,
        g.stats.iterations as f64 / g.stats.steps as f64,
        g.stats.wall_time
    );
    assert_eq!(g.stats.unconverged, 0);
    -sim.particles.vel[0][2]
}

fn case() -> Case {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/gas_settling_sphere.toml");
    Case::load(&path).expect("the settling case loads")
}

#[test]
fn polystyrene_sphere_reaches_schiller_naumann_terminal_velocity() {
    let case = case();
    let u_t = terminal_velocity(9e-3, 1042.0, 1.2, 1.8e-5, 9.81);
    assert!((u_t - 15.2).abs() < 0.05, "u_t = {u_t}");
    let v = settle(&case);
    let err = v / u_t - 1.0;
    eprintln!(
        "polystyrene: v = {v:.4} m/s, u_t = {u_t:.4} m/s, {:+.2} %",
        100.0 * err
    );
    assert!(err.abs() < 0.02, "v = {v}, u_t = {u_t}");
}
