//! Time-step safety: the collision time of the stiffest, lightest pair (and the Rayleigh time for
//! Hertz) bounds the step. A step above t_c/10 is refused unless the case allows it; with a step of
//! t_c/50 the linear law's restitution already carries a 0.5 % discretisation error
//! (docs/verification.md §2).

use super::check::Ctx;
use super::resolve::{PairParams, PairTable};
use super::schema::{CaseFile, LawKind};
use super::{InitialSphere, MaterialModel};
use crate::error::Result;
use crate::geometry::walls::WallBody;
use crate::physics::conversions as cv;

/// The largest step allowed without `allow_large_dt`, as a fraction of t_c.
pub const MAX_DT_FRACTION: f64 = 0.1;

/// What bounds the step, reported at the start of every run.
#[derive(Clone, Debug, PartialEq)]
pub struct TimestepReport {
    /// The chosen step, s.
    pub dt: f64,
    /// The smallest collision time, s (infinite with no particles).
    pub collision_time: f64,
    /// The pair that gives it, e.g. `glass–glass (particles)` or `glass–steel (wall floor)`.
    pub controlling: String,
    /// The smallest Rayleigh time, s (Hertz).
    pub rayleigh_time: Option<f64>,
    /// The impact speed the Hertz collision time was evaluated at, m/s.
    pub hertz_speed: Option<f64>,
}

impl TimestepReport {
    /// One line for the log.
    pub fn describe(&self) -> String {
        let mut s = format!(
            "dt = {:.6e} s = t_c/{:.1}; t_c = {:.6e} s from {}",
            self.dt,
            self.collision_time / self.dt,
            self.collision_time,
            self.controlling
        );
        if let Some(v) = self.hertz_speed {
            s.push_str(&format!(" (Hertz, at an impact speed of {v:.4} m/s)"));
        }
        if let Some(tr) = self.rayleigh_time {
            s.push_str(&format!(
                "; Rayleigh time {tr:.6e} s (dt = {:.3} T_R)",
                self.dt / tr
            ));
        }
        s
    }
}

/// Chooses and checks the step.
pub fn choose(
    ctx: &Ctx,
    f: &CaseFile,
    materials: &[MaterialModel],
    spheres: &[InitialSphere],
    walls: &[WallBody],
    pairs: &PairTable,
) -> Result<TimestepReport> {
    let bounds = particle_bounds(materials, spheres);
    let v_hertz = hertz_impact_speed(f, spheres, walls, bounds.vmax);
    let (t_c, controlling) = shortest_collision(f, materials, pairs, &bounds, v_hertz);
    let rayleigh = shortest_rayleigh_time(f, materials, &bounds);
    let dt = step(ctx, f, t_c)?;
    let report = TimestepReport {
        dt,
        collision_time: t_c,
        controlling,
        rayleigh_time: rayleigh,
        hertz_speed: (f.contact.law == LawKind::Hertz).then_some(v_hertz),
    };
    check_step(ctx, f, &report)?;
    Ok(report)
}

/// What bounds each material's contacts: its lightest and smallest particle (infinite for a
/// material no particle has), and the fastest surface speed of any particle.
struct ParticleBounds {
    /// Mass of each material's lightest particle, kg.
    lightest: Vec<f64>,
    /// Radius of each material's smallest particle, m.
    smallest: Vec<f64>,
    /// The largest |v| + |ω| r over the particles, m/s.
    vmax: f64,
}

/// The lightest and smallest particle of each material, and the fastest particle's speed.
fn particle_bounds(materials: &[MaterialModel], spheres: &[InitialSphere]) -> ParticleBounds {
    let n = materials.len();
    // The lightest and smallest particle of each material bound its contacts.
    let mut lightest = vec![f64::INFINITY; n];
    let mut smallest = vec![f64::INFINITY; n];
    let mut vmax: f64 = 0.0;
    for s in spheres {
        let m = cv::sphere_mass(materials[s.material as usize].density, s.radius);
        lightest[s.material as usize] = lightest[s.material as usize].min(m);
        smallest[s.material as usize] = smallest[s.material as usize].min(s.radius);
        let v = (s.velocity[0].powi(2) + s.velocity[1].powi(2) + s.velocity[2].powi(2)).sqrt();
        let w = (s.spin[0].powi(2) + s.spin[1].powi(2) + s.spin[2].powi(2)).sqrt() * s.radius;
        vmax = vmax.max(v + w);
    }
    ParticleBounds {
        lightest,
        smallest,
        vmax,
    }
}

/// The impact speed the Hertz collision time is evaluated at.
fn hertz_impact_speed(
    f: &CaseFile,
    spheres: &[InitialSphere],
    walls: &[WallBody],
    vmax: f64,
) -> f64 {
    // Hertz: t_c falls slowly with speed (v^-1/5); take twice the fastest particle (a head-on
    // pair), a fall through the particles' height span, and the walls' surface speed.
    let g = f.simulation.gravity;
    let gnorm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
    let (zlo, zhi) = spheres
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
            (a.min(s.position[2]), b.max(s.position[2]))
        });
    let fall = if zhi > zlo {
        (2.0 * gnorm * (zhi - zlo)).sqrt()
    } else {
        0.0
    };
    let wall_speed = walls
        .iter()
        .map(|w| w.max_surface_speed(spheres))
        .fold(0.0, f64::max);
    (2.0 * vmax).max(fall).max(vmax + wall_speed).max(1e-3)
}

/// The smallest collision time over every pair that can touch, and the pair that gives it
/// (infinite, "no contact pair", without one).
fn shortest_collision(
    f: &CaseFile,
    materials: &[MaterialModel],
    pairs: &PairTable,
    bounds: &ParticleBounds,
    v_hertz: f64,
) -> (f64, String) {
    let n = materials.len();
    let lightest = &bounds.lightest;
    let mut best = (f64::INFINITY, String::from("no contact pair"));
    for a in 0..n {
        if !lightest[a].is_finite() {
            continue;
        }
        for b in 0..n {
            let candidates = [
                (
                    pairs.particle(a as u32, b as u32),
                    lightest[b].is_finite(),
                    "particles".to_string(),
                ),
                (pairs.wall(a as u32, b as u32), true, "wall".to_string()),
            ];
            for (p, present, kind) in candidates {
                let Some(p) = p else { continue };
                if !present {
                    continue;
                }
                let Some(tc) = collision_time(f.contact.law, p, &kind, a, b, bounds, v_hertz)
                else {
                    continue;
                };
                if tc < best.0 {
                    best = (
                        tc,
                        format!("{}–{} ({kind})", materials[a].name, materials[b].name),
                    );
                }
            }
        }
    }
    best
}

/// The collision time of the lightest (and, for Hertz, smallest) particles of materials a and
/// b, or of a against a wall (`kind` "wall"); `None` when the pair has no parameters of the law.
fn collision_time(
    law: LawKind,
    p: &PairParams,
    kind: &str,
    a: usize,
    b: usize,
    bounds: &ParticleBounds,
    v_hertz: f64,
) -> Option<f64> {
    let (lightest, smallest) = (&bounds.lightest, &bounds.smallest);
    let other = if kind == "particles" {
        Some(lightest[b])
    } else {
        None
    };
    let m_eff = cv::reduced_mass(lightest[a], other);
    match (law, p.linear, p.hertz) {
        (LawKind::Linear, Some(l), _) => Some(cv::linear_collision_time(l.k_n, l.eta_n, m_eff)),
        (LawKind::Hertz, _, Some(h)) => {
            let r_eff = if kind == "particles" {
                smallest[a] * smallest[b] / (smallest[a] + smallest[b])
            } else {
                smallest[a]
            };
            Some(cv::hertz_collision_time(m_eff, r_eff, h.e_star, v_hertz))
        }
        _ => None,
    }
}

/// The smallest Rayleigh time over the materials particles have (Hertz only).
fn shortest_rayleigh_time(
    f: &CaseFile,
    materials: &[MaterialModel],
    bounds: &ParticleBounds,
) -> Option<f64> {
    let mut rayleigh: Option<f64> = None;
    if f.contact.law != LawKind::Hertz {
        return rayleigh;
    }
    for (a, m) in materials.iter().enumerate() {
        if !bounds.lightest[a].is_finite() {
            continue;
        }
        let tr = cv::rayleigh_time(
            bounds.smallest[a],
            m.density,
            m.youngs_modulus.unwrap_or(1.0),
            m.poisson_ratio.unwrap_or(0.0),
        );
        rayleigh = Some(rayleigh.map_or(tr, |x: f64| x.min(tr)));
    }
    rayleigh
}

/// The step the case gives: dt in seconds, or dt_fraction of the collision time t_c.
fn step(ctx: &Ctx, f: &CaseFile, t_c: f64) -> Result<f64> {
    match (f.simulation.dt, f.simulation.dt_fraction) {
        (Some(dt), _) => Ok(dt),
        (None, Some(fr)) => {
            if !t_c.is_finite() {
                return Err(ctx.err(
                    "simulation.dt_fraction",
                    "no contact pair has a finite collision time: give dt in seconds",
                ));
            }
            Ok(fr * t_c)
        }
        (None, None) => Err(ctx.err(
            "simulation.dt",
            "missing: give dt (s) or dt_fraction (of the collision time)",
        )),
    }
}

/// The step must be finite and positive, and at most t_c/10 unless the case allows more.
fn check_step(ctx: &Ctx, f: &CaseFile, report: &TimestepReport) -> Result<()> {
    let (dt, t_c) = (report.dt, report.collision_time);
    // Name the key the user wrote: the step comes from dt or from dt_fraction.
    let dt_key = if f.simulation.dt.is_some() {
        "simulation.dt"
    } else {
        "simulation.dt_fraction"
    };
    if !(dt > 0.0 && dt.is_finite()) {
        return Err(ctx.err(
            dt_key,
            format!(
                "the time step must be finite and > 0, got {dt:e} s ({})",
                report.describe()
            ),
        ));
    }
    if dt > MAX_DT_FRACTION * t_c && !f.simulation.allow_large_dt {
        return Err(ctx.err(
            dt_key,
            format!(
                "time step {dt:e} s is above t_c/10 = {:.6e} s ({}); lower it or set \
                 simulation.allow_large_dt = true",
                MAX_DT_FRACTION * t_c,
                report.describe()
            ),
        ));
    }
    Ok(())
}
