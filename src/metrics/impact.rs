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

/// The measured impact.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ImpactMetrics {
    /// e_n = −v′_n / v_n of the relative centre velocity.
    pub restitution_normal: f64,
    /// e_t = v′_t / v_t of the relative centre velocity (NaN for a normal impact).
    pub restitution_tangential: f64,
    /// Rebound angle of the contact-point velocity from the normal, degrees (Chung & Ooi's θ′).
    pub rebound_angle_deg: f64,
    /// Spin after the impact about n × t (t: the incoming tangential direction), rad/s.
    pub spin_after: f64,
    /// Spin vector after the impact, rad/s.
    pub spin_after_vector: [f64; 3],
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
    // Gap and contact normal (from the probe towards the target) at every sample.
    let geometry = |k: usize| -> (f64, Vec3, Vec3) {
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
    };
    if let Target::Particle(o) = target {
        if o.samples.len() != s.len() {
            return Err("the two probes have different numbers of samples".into());
        }
    }
    let gaps: Vec<(f64, Vec3, Vec3)> = (0..s.len()).map(geometry).collect();
    let Some(k_in) = (1..s.len()).find(|&k| gaps[k].0 < 0.0 && gaps[k - 1].0 >= 0.0) else {
        return Err(format!("probe {} never comes into contact", probe.id));
    };
    let Some(k_out) = (k_in + 1..s.len()).find(|&k| gaps[k].0 >= 0.0) else {
        return Err(format!(
            "probe {} is still in contact at the end of the run",
            probe.id
        ));
    };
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
    let t_dir = if vt_b.norm() > 1e-12 * vb.norm() {
        vt_b / vt_b.norm()
    } else {
        Vec3::zeros()
    };
    let restitution_tangential = if t_dir.norm() > 0.0 {
        vt_a.dot(&t_dir) / vt_b.dot(&t_dir)
    } else {
        f64::NAN
    };
    // Contact-point velocity after the impact, with the full radii (the spheres have separated).
    let (w_o, r_o) = other_spin(after);
    let w_a = v3(s[after].spin);
    let v_cp = va + (w_a * r + w_o * r_o).cross(&n);
    let rebound_angle_deg = if t_dir.norm() > 0.0 {
        v_cp.dot(&t_dir).atan2(-vn_a).to_degrees()
    } else {
        0.0
    };
    let axis = n.cross(&t_dir);
    Ok(ImpactMetrics {
        restitution_normal: -vn_a / vn_b,
        restitution_tangential,
        rebound_angle_deg,
        spin_after: w_a.dot(&axis),
        spin_after_vector: s[after].spin,
        contact_time,
        max_overlap,
        max_force,
        impact_speed_normal: vn_b,
        impact_speed_tangential: vt_b.norm(),
    })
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
