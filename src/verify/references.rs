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
//!
//! A published curve (`reference = { published = "…" }`, [`published`]) is read at the case's
//! own abscissa the same way: the incidence angle, Ψ or x of the impact the case starts.

use super::published::{self, Approach};
use crate::case::{Analysis, Case, InitialSphere, LawKind, PairParams};
use crate::geometry::walls::WallBody;
use crate::geometry::Vec3;
use crate::physics::conversions as cv;

/// The names a suite may use.
pub const NAMES: [&str; 2] = ["restitution", "collision_time"];

/// What the impact's particle hits.
enum Target<'a> {
    Wall(&'a WallBody),
    Sphere(&'a InitialSphere),
}

/// The impact's particle, its target and their pair's parameters.
fn impact_parts(case: &Case) -> Result<(&InitialSphere, Target<'_>, &PairParams), String> {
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
    let (pair, target) = match (wall, other) {
        (Some(w), _) => {
            let w = case
                .walls
                .iter()
                .find(|x| &x.name == w)
                .ok_or_else(|| format!("no wall {w}"))?;
            (case.pairs.wall(a.material, w.material), Target::Wall(w))
        }
        (None, Some(o)) => {
            let b = sphere(*o)?;
            (
                case.pairs.particle(a.material, b.material),
                Target::Sphere(b),
            )
        }
        (None, None) => return Err("the impact names no target".into()),
    };
    let pair = pair.ok_or("the impact's pair has no interaction")?;
    Ok((a, target, pair))
}

/// The impact's pair parameters and reduced mass.
fn impact_pair(case: &Case) -> Result<(&PairParams, f64), String> {
    let (a, target, pair) = impact_parts(case)?;
    let mass =
        |s: &InitialSphere| cv::sphere_mass(case.materials[s.material as usize].density, s.radius);
    let other_mass = match target {
        Target::Wall(_) => None,
        Target::Sphere(b) => Some(mass(b)),
    };
    Ok((pair, cv::reduced_mass(mass(a), other_mass)))
}

/// The impact as the case starts it: the particle's velocity relative to its target split
/// along the normal from its centre to the target (a wall's nearest contact within three radii
/// of its surface, as `metrics::impact` finds it), its spin and radius, and the pair's friction
/// and input restitution.
fn approach(case: &Case) -> Result<Approach, String> {
    let (a, target, pair) = impact_parts(case)?;
    let centre = Vec3::from(a.position);
    let (n, target_velocity) = match target {
        Target::Wall(w) => {
            let mut contacts = Vec::new();
            w.contacts_brute(0.0, &centre, 4.0 * a.radius, &mut contacts);
            let c = contacts
                .iter()
                .max_by(|x, y| x.overlap.total_cmp(&y.overlap))
                .ok_or_else(|| {
                    format!(
                        "particle {} starts three radii or more from wall {}: no contact normal \
                         to split its approach along",
                        a.id, w.name
                    )
                })?;
            (c.normal, w.surface_velocity(&c.point))
        }
        Target::Sphere(b) => {
            let d = Vec3::from(b.position) - centre;
            if d.norm() == 0.0 {
                return Err(format!(
                    "particles {} and {} start at one point",
                    a.id, b.id
                ));
            }
            (d / d.norm(), Vec3::from(b.velocity))
        }
    };
    let v = Vec3::from(a.velocity) - target_velocity;
    let v_n = v.dot(&n);
    Ok(Approach {
        normal_speed: v_n.abs(),
        tangential_speed: (v - n * v_n).norm(),
        spin: Vec3::from(a.spin).norm(),
        radius: a.radius,
        friction: pair.mu,
        restitution: pair.restitution,
    })
}

/// The value of the published curve `name` for a case: the digitised point at the case's
/// nominal abscissa, as the number the curve's metric reports, with a one-line account; `Err`
/// says why there is none (no such point: the comparison is then not comparable, never a
/// pass).
pub fn published(name: &str, case: &Case) -> Result<(f64, String), String> {
    let curve =
        published::curve(name).ok_or_else(|| format!("unknown published curve {name:?}"))?;
    let a = approach(case)?;
    let x = curve.abscissa.of(&a)?;
    let show = |x: f64| curve.abscissa.show(x);
    let Some(y) = curve.at_nominal(x) else {
        let (lo, hi) = curve.range();
        return Err(format!(
            "no published point at {} ({}: {} digitised points from {} to {})",
            show(x),
            curve.series,
            curve.points.len(),
            show(lo),
            show(hi)
        ));
    };
    let value = curve.ordinate.to_metric(y, &a);
    let (folder, file) = curve.digitised_in;
    let mut how = format!(
        "{}: {} = {y:.4} at {} (digitised in Kratos, {folder}/{file})",
        curve.series,
        curve.ordinate.label(),
        show(x)
    );
    if value != y {
        how.push_str(&format!(", as {} = {value:.6e}", curve.ordinate.metric()));
    }
    Ok((value, how))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verify::suite::{load_case_doc, read_case_doc, set_key};

    /// A committed Chung & Ooi case with the sphere's `key` (`velocity`, `spin`) set to `value`.
    fn case_with(test: u8, key: &str, value: [f64; 3]) -> Case {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("verification/cases/chung_ooi_test{test}.toml"));
        let mut doc = read_case_doc(&path).unwrap();
        let v = toml::Value::Array(value.iter().map(|&x| toml::Value::Float(x)).collect());
        set_key(&mut doc, &format!("particles.0.spheres.0.{key}"), v).unwrap();
        load_case_doc(&path, &doc).unwrap()
    }

    fn at(name: &str, k: usize) -> f64 {
        published::curve(name).unwrap().points[k].1
    }

    /// Test 4: the case's incidence angle picks the paper's point; 45° has none.
    #[test]
    fn a_published_curve_is_read_at_the_cases_incidence_angle() {
        let th = 10f64.to_radians();
        let case = case_with(4, "velocity", [3.9 * th.sin(), 0.0, -3.9 * th.cos()]);
        let (v, how) = published("chung_ooi_test4_rebound_spin", &case).unwrap();
        assert_eq!(v, at("chung_ooi_test4_rebound_spin", 1));
        assert!(
            how.contains("θ = 10.000°") && how.contains("benchmark4_graph2_ref.dat"),
            "{how}"
        );
        let th = 45f64.to_radians();
        let case = case_with(4, "velocity", [3.9 * th.sin(), 0.0, -3.9 * th.cos()]);
        let e = published("chung_ooi_test4_rebound_angle", &case).unwrap_err();
        assert!(e.starts_with("no published point at θ = 45.000°"), "{e}");
    }

    /// Test 5: Ψ = v_t/(μ v_n) with the pair's μ = 0.3; the scaled spin is compared in rad/s,
    /// Ψ′ as the rebound angle atan(μ Ψ′).
    #[test]
    fn test5_curves_are_read_at_psi_and_converted_to_the_metrics() {
        let case = case_with(5, "velocity", [3.0, 0.0, -5.0]);
        let (w, _) = published("chung_ooi_test5_rebound_spin", &case).unwrap();
        let s = at("chung_ooi_test5_rebound_spin", 6);
        assert!((w - s * 0.3 * 5.0 / 1e-5).abs() < 1e-9 * w.abs(), "{w}");
        let (th, how) = published("chung_ooi_test5_rebound_surface_velocity", &case).unwrap();
        let p = at("chung_ooi_test5_rebound_surface_velocity", 6);
        assert!((th - (0.3 * p).atan().to_degrees()).abs() < 1e-12, "{th}");
        assert!(
            how.contains("Ψ = 2.0000") && how.contains("impact.rebound_angle_deg"),
            "{how}"
        );
    }

    /// Test 6: x = 3.5 μ (1 + e) v_n/(R ω₀) with μ = 0.4, e = 0.5, R = 0.1 m; ω₀ = 2 rad/s gives
    /// x = 2.1, the paper's point read at 2.09.
    #[test]
    fn test6_beta_is_read_at_the_cases_spin_ratio() {
        let case = case_with(6, "spin", [0.0, 2.0, 0.0]);
        let (b, how) = published("chung_ooi_test6_beta", &case).unwrap();
        assert_eq!(b, at("chung_ooi_test6_beta", 8));
        assert!(how.contains("x = 2.1000"), "{how}");
        let still = case_with(6, "spin", [0.0; 3]);
        let e = published("chung_ooi_test6_beta", &still).unwrap_err();
        assert!(e.contains("needs a spin > 0"), "{e}");
    }
}
