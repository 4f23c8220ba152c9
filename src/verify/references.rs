//! Closed-form references a suite can name (`reference = { analytic = "…" }`), computed from the
//! case itself so that a sweep over a parameter gets the right value for every run.
//!
//! - `restitution`: the normal restitution of the impact's contact law. Linear law: the target
//!   e = exp(−πζ/√(1−ζ²)) when the force may turn attractive, the clipped closed form
//!   ([`cv::clipped_linear_restitution`], 0.550283 for a target of 0.5) when it may not
//!   (docs/verification.md §2). Hertz law with LIGGGHTS' damping: the target e, independent of speed,
//!   when attraction is allowed (docs/verification.md §2); clipped Hertz has no closed form.
//! - `collision_time`: the linear law's overlap duration (what `metrics::impact` measures),
//!   π/√(k/m* − (η/2m*)²) unclipped; clipped, the force-zero time t* plus the time the spheres
//!   take to separate from the overlap left at t* ([`cv::linear_impact`]).

use crate::case::{Analysis, Case, LawKind, PairParams};
use crate::physics::conversions as cv;

/// The names a suite may use.
pub const NAMES: [&str; 2] = ["restitution", "collision_time"];

/// The impact's pair parameters and reduced mass.
fn impact_pair(case: &Case) -> Result<(&PairParams, f64), String> {
    let Some(Analysis::Impact {
        particle,
        wall,
        other,
    }) = &case.file.analysis
    else {
        return Err("the case has no impact analysis".into());
    };
    let sphere = |id: u64| {
        case.spheres
            .iter()
            .find(|s| s.id == id)
            .ok_or_else(|| format!("no particle {id}"))
    };
    let a = sphere(*particle)?;
    let mass = |s: &crate::case::InitialSphere| {
        cv::sphere_mass(case.materials[s.material as usize].density, s.radius)
    };
    let (pair, other_mass) = match (wall, other) {
        (Some(w), _) => {
            let w = case
                .walls
                .iter()
                .find(|x| &x.name == w)
                .ok_or_else(|| format!("no wall {w}"))?;
            (case.pairs.wall(a.material, w.material), None)
        }
        (None, Some(o)) => {
            let b = sphere(*o)?;
            (case.pairs.particle(a.material, b.material), Some(mass(b)))
        }
        (None, None) => return Err("the impact names no target".into()),
    };
    let pair = pair.ok_or("the impact's pair has no interaction")?;
    Ok((pair, cv::reduced_mass(mass(a), other_mass)))
}

/// The value of the named reference for a case, with a one-line account of how it was obtained;
/// `Err` says why there is none (the comparison is then reported as not comparable).
pub fn evaluate(name: &str, case: &Case) -> Result<(f64, String), String> {
    let (pair, m_eff) = impact_pair(case)?;
    let clipped = !case.attraction;
    match (name, case.law) {
        ("restitution", LawKind::Linear) | ("collision_time", LawKind::Linear) => {
            let p = pair.linear.ok_or("the pair has no linear parameters")?;
            let zeta = cv::damping_ratio_from_dashpot(p.eta_n, m_eff, p.k_n);
            let omega0 = (p.k_n / m_eff).sqrt();
            let (e, x) = cv::linear_impact(zeta, clipped);
            let t = x / omega0;
            let how = if clipped {
                "clipped linear closed form"
            } else {
                "linear spring–dashpot"
            };
            Ok(if name == "restitution" {
                (e, format!("{how}, ζ = {zeta:.6}"))
            } else {
                (t, format!("{how}, ζ = {zeta:.6}, ω₀ = {omega0:.6e} 1/s"))
            })
        }
        ("restitution", LawKind::Hertz) if !clipped => {
            let e = pair
                .restitution
                .ok_or("the Hertz pair was not given a restitution")?;
            Ok((e, "Hertz with LIGGGHTS' damping: e as given".into()))
        }
        ("restitution", LawKind::Hertz) => {
            Err("the Hertz law clipped at zero force has no closed-form restitution".into())
        }
        ("collision_time", LawKind::Hertz) => {
            Err("the damped Hertz law has no closed-form contact time".into())
        }
        (other, _) => Err(format!("unknown analytic reference {other:?}")),
    }
}
