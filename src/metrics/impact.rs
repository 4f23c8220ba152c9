//! Metrics of a single impact, from the common trajectory of any engine (docs/verification.md §1–2).
//!
//! The contact is located from the gap between the surfaces (centre distance minus radii, or the
//! distance to the wall minus the radius): it starts and ends where the gap crosses zero, found by
//! linear interpolation between samples (docs/verification.md §2: "interpolating the zero crossing of
//! the overlap, not counting steps"). Velocities before and after are the last sample before and
//! the first sample after the contact. For a law whose force is clipped at zero the particle leaves
//! the force before the overlap closes, moving freely, so the velocities are the same either way
//! and `contact_time` is the duration of the overlap.

use serde::Serialize;

use crate::case::Case;
use crate::geometry::walls::WallBody;
use crate::geometry::Vec3;
use crate::trajectory::{Probe, Trajectory};

/// Where the impact's tangential direction t comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Tangent {
    /// The incoming tangential velocity of the centre (relative to the target).
    CentreVelocity,
    /// The centre has none: the incoming slip of the contact point, v_cp = v + (ω r + ω_o r_o)
    /// × n, which is what friction opposes (a spinning sphere dropped normally, Chung & Ooi
    /// test 6, docs/verification.md §1).
    ContactPointSlip,
    /// Neither has one (a normal impact without spin): no tangential direction.
    Undefined,
}

/// The measured impact. A metric that needs a tangential direction or divides by the incoming
/// tangential velocity is `None` where that is missing (`null` in metrics.json, with the reason
/// of [`ImpactMetrics::undefined`]), never a number standing for "undefined".
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImpactMetrics {
    /// e_n = −v′_n / v_n of the relative centre velocity.
    pub restitution_normal: f64,
    /// e_t = v′_t / v_t of the relative centre velocity along t; `None` where the centre has no
    /// incoming tangential velocity (v_t = 0).
    pub restitution_tangential: Option<f64>,
    /// Rebound angle of the contact-point velocity from the normal, signed along t, degrees
    /// (Chung & Ooi's θ′); `None` without a tangential direction.
    pub rebound_angle_deg: Option<f64>,
    /// Spin after the impact about n × t, rad/s; `None` without a tangential direction (the
    /// spin itself is in `spin_after_vector`).
    pub spin_after: Option<f64>,
    /// β = −v′_cp·t / v_cp·t, the tangential restitution of the contact point (Chung & Ooi's
    /// test 6 β, docs/verification.md §1: −1 for a slip that goes on unchanged, 0 for one that
    /// stops, 1 for one that reverses fully); `None` where the contact point comes in without
    /// slip along t.
    pub restitution_contact_point: Option<f64>,
    /// Spin vector after the impact, rad/s.
    pub spin_after_vector: [f64; 3],
    /// Where t comes from.
    pub tangent: Tangent,
    /// Duration of the overlap, s.
    pub contact_time: f64,
    /// Largest overlap, m.
    pub max_overlap: f64,
    /// Largest contact force on the particle, N.
    pub max_force: f64,
    /// Normal approach speed before the impact, m/s.
    pub impact_speed_normal: f64,
    /// Tangential speed before the impact, m/s.
    pub impact_speed_tangential: f64,
}

/// Why the centre has no e_t.
const NO_CENTRE_TANGENT: &str = "the centre has no incoming tangential velocity (v_t = 0): \
     e_t = v′_t/v_t is undefined";
/// Why the contact point has no β.
const NO_SLIP: &str = "the contact point has no incoming slip along t (v_cp·t = 0): \
     β = −v′_cp·t/v_cp·t is undefined";
/// Why the direction-dependent metrics have no number.
const NO_TANGENT: &str = "neither the centre nor the contact point has an incoming tangential \
     velocity (a normal impact without spin): there is no tangential direction to sign it along";

impl ImpactMetrics {
    /// The metrics that are `None`, by their name in metrics.json, each with why.
    pub fn undefined(&self) -> Vec<(&'static str, &'static str)> {
        let mut out = match self.tangent {
            Tangent::CentreVelocity => Vec::new(),
            Tangent::ContactPointSlip => vec![("restitution_tangential", NO_CENTRE_TANGENT)],
            Tangent::Undefined => vec![
                ("restitution_tangential", NO_CENTRE_TANGENT),
                ("rebound_angle_deg", NO_TANGENT),
                ("spin_after", NO_TANGENT),
            ],
        };
        if self.restitution_contact_point.is_none() {
            let why = if self.tangent == Tangent::Undefined {
                NO_TANGENT
            } else {
                NO_SLIP
            };
            out.push(("restitution_contact_point", why));
        }
        out
    }
}

/// What the particle hits.
pub enum Target<'a> {
    /// A wall of the case.
    Wall(&'a WallBody),
    /// Another probe particle.
    Particle(&'a Probe),
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

/// Measures the first impact of `probe` against `target`.
pub fn measure(probe: &Probe, target: &Target) -> Result<ImpactMetrics, String> {
    let s = &probe.samples;
    if s.len() < 3 {
        return Err(format!("probe {} has only {} samples", probe.id, s.len()));
    }
    let r = probe.radius;
    if let Target::Particle(o) = target {
        if o.samples.len() != s.len() {
            return Err("the two probes have different numbers of samples".into());
        }
    }
    let gaps: Vec<(f64, Vec3, Vec3)> = (0..s.len())
        .map(|k| contact_geometry(probe, target, k))
        .collect();
    let (k_in, k_out) = contact_window(probe, &gaps)?;
    let cross_time = |k: usize| {
        let (g0, g1) = (gaps[k - 1].0, gaps[k].0);
        let (t0, t1) = (s[k - 1].time, s[k].time);
        t0 + (t1 - t0) * g0 / (g0 - g1)
    };
    let contact_time = cross_time(k_out) - cross_time(k_in);
    let (k_deep, max_overlap) =
        (k_in..k_out)
            .map(|k| (k, -gaps[k].0))
            .fold(
                (k_in, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
    let max_force = (k_in..k_out)
        .map(|k| v3(s[k].force).norm())
        .fold(0.0, f64::max);
    let n = gaps[k_deep].1;
    let (before, after) = (k_in - 1, k_out);
    let other_spin = |k: usize| match target {
        Target::Particle(o) => (v3(o.samples[k].spin), o.radius),
        Target::Wall(_) => (Vec3::zeros(), 0.0),
    };
    let v_rel = |k: usize| v3(s[k].velocity) - gaps[k].2;
    let vb = v_rel(before);
    let va = v_rel(after);
    let vn_b = vb.dot(&n);
    let vn_a = va.dot(&n);
    let vt_b = vb - n * vn_b;
    let vt_a = va - n * vn_a;
    // Contact-point velocities, with the full radii (before the contact and after it the
    // spheres are apart).
    let (w_o, r_o) = other_spin(after);
    let w_a = v3(s[after].spin);
    let v_cp = va + (w_a * r + w_o * r_o).cross(&n);
    let (w_ob, r_ob) = other_spin(before);
    let cp_b = vb + (v3(s[before].spin) * r + w_ob * r_ob).cross(&n);
    let cp_t_b = cp_b - n * cp_b.dot(&n);
    let (tangent, t_dir) = tangent_direction(vb, vt_b, cp_b, cp_t_b);
    let along = tangent != Tangent::Undefined;
    let restitution_tangential =
        (tangent == Tangent::CentreVelocity).then(|| vt_a.dot(&t_dir) / vt_b.dot(&t_dir));
    let rebound_angle_deg = along.then(|| v_cp.dot(&t_dir).atan2(-vn_a).to_degrees());
    let slip_in = cp_t_b.dot(&t_dir);
    let restitution_contact_point =
        (along && slip_in.abs() > 1e-12 * cp_b.norm()).then(|| -v_cp.dot(&t_dir) / slip_in);
    let axis = n.cross(&t_dir);
    Ok(ImpactMetrics {
        restitution_normal: -vn_a / vn_b,
        restitution_tangential,
        rebound_angle_deg,
        spin_after: along.then(|| w_a.dot(&axis)),
        restitution_contact_point,
        spin_after_vector: s[after].spin,
        tangent,
        contact_time,
        max_overlap,
        max_force,
        impact_speed_normal: vn_b,
        impact_speed_tangential: vt_b.norm(),
    })
}

/// The gap (m), the contact normal (from the probe towards the target) and the target's
/// velocity where it is touched (m/s), at sample `k` of `probe`.
fn contact_geometry(probe: &Probe, target: &Target, k: usize) -> (f64, Vec3, Vec3) {
    let s = &probe.samples;
    let r = probe.radius;
    let c = v3(s[k].position);
    match target {
        Target::Wall(w) => {
            let reach = 4.0 * r;
            let mut out = Vec::new();
            w.contacts_brute(s[k].time, &c, reach, &mut out);
            match out.iter().max_by(|a, b| a.overlap.total_cmp(&b.overlap)) {
                Some(ct) => (
                    reach - ct.overlap - r,
                    ct.normal,
                    w.surface_velocity(&ct.point),
                ),
                None => (f64::INFINITY, Vec3::zeros(), Vec3::zeros()),
            }
        }
        Target::Particle(o) => {
            let d = v3(o.samples[k].position) - c;
            let dist = d.norm();
            (dist - r - o.radius, d / dist, v3(o.samples[k].velocity))
        }
    }
}

/// The first contact in the samples' `gaps`: the first sample in contact and the first after it
/// apart again.
fn contact_window(probe: &Probe, gaps: &[(f64, Vec3, Vec3)]) -> Result<(usize, usize), String> {
    let n = gaps.len();
    let Some(k_in) = (1..n).find(|&k| gaps[k].0 < 0.0 && gaps[k - 1].0 >= 0.0) else {
        return Err(format!("probe {} never comes into contact", probe.id));
    };
    let Some(k_out) = (k_in + 1..n).find(|&k| gaps[k].0 >= 0.0) else {
        return Err(format!(
            "probe {} is still in contact at the end of the run",
            probe.id
        ));
    };
    Ok((k_in, k_out))
}

/// The direction the tangential restitution and the rebound angle are measured along: the
/// incoming centre velocity's tangential part `vt_b` (of `vb`), or where the centre comes in
/// straight, the contact point's slip `cp_t_b` (of `cp_b`); undefined when neither has one.
fn tangent_direction(vb: Vec3, vt_b: Vec3, cp_b: Vec3, cp_t_b: Vec3) -> (Tangent, Vec3) {
    if vt_b.norm() > 1e-12 * vb.norm() {
        (Tangent::CentreVelocity, vt_b / vt_b.norm())
    } else if cp_t_b.norm() > 1e-12 * cp_b.norm() {
        (Tangent::ContactPointSlip, cp_t_b / cp_t_b.norm())
    } else {
        (Tangent::Undefined, Vec3::zeros())
    }
}

/// Measures the impact the case's `[analysis]` describes.
pub fn measure_case(case: &Case, traj: &Trajectory) -> Result<Option<ImpactMetrics>, String> {
    let Some(crate::case::Analysis::Impact {
        particle,
        wall,
        other,
    }) = &case.file.analysis
    else {
        return Ok(None);
    };
    let probe = traj
        .probe(*particle)
        .ok_or_else(|| format!("particle {particle} was not recorded"))?;
    let target = match (wall, other) {
        (Some(w), _) => Target::Wall(
            case.walls
                .iter()
                .find(|x| &x.name == w)
                .ok_or_else(|| format!("no wall {w}"))?,
        ),
        (None, Some(o)) => Target::Particle(
            traj.probe(*o)
                .ok_or_else(|| format!("particle {o} was not recorded"))?,
        ),
        (None, None) => return Err("the impact names no target".into()),
    };
    measure(probe, &target).map(Some)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trajectory::ProbeSample;

    const R: f64 = 1e-3;

    /// Probe 1 (radius R) approaches probe 2 (at rest at x = 3R) along +x: apart, touching,
    /// apart, with velocity and spin `before` and `after` the contact.
    fn pair(before: ([f64; 3], [f64; 3]), after: ([f64; 3], [f64; 3])) -> (Probe, Probe) {
        let sample = |time: f64, x: f64, (velocity, spin): ([f64; 3], [f64; 3])| ProbeSample {
            time,
            position: [x, 0.0, 0.0],
            velocity,
            spin,
            force: [0.0; 3],
        };
        let at_rest = |time: f64| sample(time, 3.0 * R, ([0.0; 3], [0.0; 3]));
        let probe = |id: u64, samples: Vec<ProbeSample>| Probe {
            id,
            radius: R,
            mass: 1.0,
            samples,
        };
        let one = probe(
            1,
            vec![
                sample(0.0, 0.5 * R, before),
                sample(1.0, 0.9 * R, before),
                sample(2.0, 1.1 * R, before),
                sample(3.0, 0.9 * R, after),
                sample(4.0, 0.5 * R, after),
            ],
        );
        let two = probe(2, (0..5).map(|k| at_rest(f64::from(k))).collect());
        (one, two)
    }

    /// A sphere spinning about z hits head on (no tangential velocity of its centre, Chung &
    /// Ooi test 6's set-up): the contact point slips along +y, so the rebound angle and the
    /// spin about n × t are defined; e_t = v′_t/0 is not.
    #[test]
    fn spin_only_impact_signs_along_the_contact_point_slip() {
        let w = 20.0;
        let (one, two) = pair(
            ([1.0, 0.0, 0.0], [0.0, 0.0, w]),
            ([-0.5, 0.1, 0.0], [0.0, 0.0, 0.5 * w]),
        );
        let m = measure(&one, &Target::Particle(&two)).unwrap();
        assert_eq!(m.tangent, Tangent::ContactPointSlip);
        assert_eq!(m.restitution_tangential, None);
        assert!((m.restitution_normal - 0.5).abs() < 1e-12);
        // t = +y, n = +x: v′_cp · t = 0.1 + R ω′ = 0.11, −v′_n = 0.5.
        let theta = m.rebound_angle_deg.unwrap();
        assert!(
            (theta - (0.11f64).atan2(0.5).to_degrees()).abs() < 1e-9,
            "{theta}"
        );
        // n × t = +z: the sphere leaves spinning at +10 rad/s about it.
        assert!((m.spin_after.unwrap() - 0.5 * w).abs() < 1e-12);
        // The contact point came in slipping at R ω = 0.02 along t and leaves at 0.11.
        let beta = m.restitution_contact_point.unwrap();
        assert!((beta + 0.11 / 0.02).abs() < 1e-9, "{beta}");
        assert_eq!(
            m.undefined(),
            vec![("restitution_tangential", NO_CENTRE_TANGENT)]
        );
    }

    /// A head-on impact without spin has no tangential direction: e_t, the rebound angle and
    /// the spin about n × t are all undefined, not 0 or NaN.
    #[test]
    fn normal_impact_without_spin_has_no_tangential_metrics() {
        let (one, two) = pair(([1.0, 0.0, 0.0], [0.0; 3]), ([-0.5, 0.0, 0.0], [0.0; 3]));
        let m = measure(&one, &Target::Particle(&two)).unwrap();
        assert_eq!(m.tangent, Tangent::Undefined);
        assert_eq!(
            (
                m.restitution_tangential,
                m.rebound_angle_deg,
                m.spin_after,
                m.restitution_contact_point
            ),
            (None, None, None, None)
        );
        let json = serde_json::to_value(m).unwrap();
        for (key, _) in m.undefined() {
            assert!(json[key].is_null(), "{key}");
        }
        assert_eq!(m.undefined().len(), 4);
    }

    /// An oblique impact keeps the centre's tangential direction, and every metric.
    #[test]
    fn oblique_impact_defines_every_metric() {
        let (one, two) = pair(
            ([1.0, 0.5, 0.0], [0.0; 3]),
            ([-0.5, 0.25, 0.0], [0.0, 0.0, -100.0]),
        );
        let m = measure(&one, &Target::Particle(&two)).unwrap();
        assert_eq!(m.tangent, Tangent::CentreVelocity);
        assert!((m.restitution_tangential.unwrap() - 0.5).abs() < 1e-12);
        assert!((m.spin_after.unwrap() + 100.0).abs() < 1e-12);
        assert!(m.rebound_angle_deg.is_some());
        // Slip 0.5 in; out 0.25 − R·100 = 0.15 the same way: β = −0.3.
        assert!((m.restitution_contact_point.unwrap() + 0.3).abs() < 1e-12);
        assert!(m.undefined().is_empty());
    }
}
