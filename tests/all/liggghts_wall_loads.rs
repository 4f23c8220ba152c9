//! Issue 3, wall loads: the force on each wall and its torque about the world origin, read back
//! from LIGGGHTS into `Trajectory.walls` at the series rate, must match the native engine's.
//! LIGGGHTS gives them through `fix mesh/surface/stress` for mesh walls and, for primitive walls
//! (which have no stress module), as minus the sum of the per-particle wall forces
//! (`store_force yes`) with the contact point on the wall surface.
//!
//! Case: a sphere thrown obliquely (vx = 1, vy = 0.5, vz = −1 m/s) at (0.02, −0.01) onto the
//! floor z = 0, linear law, μ = 0.3, e = 0.5, attraction clipped; the floor is a two-triangle mesh
//! or a primitive plane; and the same throw inside a primitive cylinder (axis x, the sphere
//! 0.1 mm from it), whose load is summed with the contact point on the cylinder. Checked: the impulse ∫F dt on the wall equals m(v_before − v_after) of
//! the sphere (momentum), and every sample of force and torque equals native's within 1e-3 of
//! the peak. Torque of a mesh: 5e-3 of the peak, because `fix mesh/surface/stress` applies each
//! contact force at the particle's nearest point on the triangle, where native (and demx's
//! primitive-wall sums) use the middle of the overlap, δ/2 further in: a difference of
//! (δ/2) n × F_t per contact, 1.5e-3 of the peak here (soft contact, short lever arm); it is
//! negligible in a drum (δ/2 ≪ the drum's radius).

use crate::common;
use crate::liggghts_common;

use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;
use demx::trajectory::WallSample;

fn square() -> Vec<u8> {
    let a = 0.05;
    let p = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    let tris = vec![
        [p(-a, -a), p(a, -a), p(a, a)],
        [p(-a, -a), p(a, a), p(-a, a)],
    ];
    let mut out = Vec::new();
    write_stl_ascii(&mut out, "square", &tris).unwrap();
    out
}

fn case(shape: &str) -> String {
    format!(
        r#"
version = 1
name = "liggghts_loads"
[simulation]
duration = 1.6e-3
dt_fraction = 1.0e-4
gravity = [0.0, 0.0, 0.0]
[contact]
law = "linear"
attraction = false
coulomb_limit = "spring"
lever_arm = "overlap_midpoint"
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "steel"]
friction = 0.3
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [0.02, -0.01, 0.0051], velocity = [1.0, 0.5, -1.0] }}]
[[wall]]
name = "floor"
material = "steel"
shape = {shape}
[output]
vtk = false
hdf5 = false
series_interval = 1.0e-5
[analysis]
kind = "impact"
particle = 1
wall = "floor"
"#
    )
}

/// Native's sample at the same time as `s` (same step), if any.
fn at(samples: &[WallSample], t: f64, dt: f64) -> Option<&WallSample> {
    samples.iter().find(|n| ((n.time - t) / dt).abs() < 0.5)
}

fn peak(samples: &[WallSample], f: impl Fn(&WallSample) -> [f64; 3]) -> f64 {
    samples
        .iter()
        .map(|s| Vec3::from(f(s)).norm())
        .fold(0.0, f64::max)
}

#[test]
fn liggghts_wall_force_and_torque_match_native() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    let files = [("square.stl", square())];
    for (label, shape, torque_tol) in [
        ("mesh", r#"{ type = "mesh", file = "square.stl" }"#, 5e-3),
        (
            "primitive plane",
            r#"{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }"#,
            1e-3,
        ),
        (
            // x-axis cylinder around the sphere, 0.1 mm beyond it: the impact is radial-oblique.
            "primitive cylinder",
            r#"{ type = "cylinder", point = [0.0, 0.0, 0.0301], axis = [1.0, 0.0, 0.0], radius = 0.03203, side = "inner" }"#,
            1e-3,
        ),
    ] {
        let toml = case(shape);
        let n = common::run_toml_with(&toml, 1, &files);
        let l = liggghts_common::run_liggghts(&toml, &files);
        let (lw, nw) = (&l.traj.walls[0].1, &n.traj.walls[0].1);
        assert_eq!(l.traj.walls[0].0, "floor");
        assert!(
            lw.len() > 100,
            "{label}: only {} LIGGGHTS wall samples",
            lw.len()
        );
        let dt = l.traj.dt;
        let (fpk, tpk) = (peak(nw, |s| s.force), peak(nw, |s| s.torque));
        let (mut df, mut dtq, mut matched) = (0.0_f64, 0.0_f64, 0);
        for s in lw {
            if let Some(m) = at(nw, s.time, dt) {
                matched += 1;
                df = df.max((Vec3::from(s.force) - Vec3::from(m.force)).norm() / fpk);
                dtq = dtq.max((Vec3::from(s.torque) - Vec3::from(m.torque)).norm() / tpk);
            }
        }
        // Impulse on the wall = −(momentum change of the sphere) = m (v_before − v_after).
        let p = &l.traj.probes[0];
        let (a, b) = (p.samples.first().unwrap(), p.samples.last().unwrap());
        let dp = (Vec3::from(a.velocity) - Vec3::from(b.velocity)) * p.mass;
        let every = lw[1].time - lw[0].time;
        let impulse = lw
            .iter()
            .fold(Vec3::zeros(), |acc, s| acc + Vec3::from(s.force) * every);
        let di = (impulse - dp).norm() / dp.norm();
        println!(
            "{label}: {} LIGGGHTS samples ({matched} matched), peak |F| {fpk:.5} N, peak |τ| {tpk:.4e} N·m; \
             max |ΔF|/peak {df:.2e}, max |Δτ|/peak {dtq:.2e}; impulse ({:.4e}, {:.4e}, {:.4e}) against m Δv ({:.4e}, {:.4e}, {:.4e}), rel {di:.2e}",
            lw.len(),
            impulse.x, impulse.y, impulse.z, dp.x, dp.y, dp.z
        );
        assert!(
            matched > 100,
            "{label}: only {matched} samples at native's times"
        );
        assert!(
            df < 1e-3,
            "{label}: force differs from native by {df:.3e} of the peak"
        );
        assert!(
            dtq < torque_tol,
            "{label}: torque differs from native by {dtq:.3e} of the peak"
        );
        // The series rate is 1e-5 s against a contact of ~1.1e-3 s: the rectangle rule is good
        // to a few 1e-3.
        assert!(
            di < 1e-2,
            "{label}: impulse {impulse:?} against m Δv {dp:?}"
        );
        assert!(
            impulse.z < 0.0,
            "{label}: the force on the floor must point down"
        );
    }
}
