//! The leapfrog offset (docs/engines.md): YADE takes a body's initial velocity as v(−Δt/2), velocity
//! Verlet as v(0). demx's script gives YADE v0 − g Δt/2 and records v + (F/m + g) Δt/2 before
//! NewtonIntegrator, so a sphere falling under gravity onto a plane, bouncing and flying on must
//! follow the native trajectory sample by sample (positions and velocities within 1e-9 of the
//! largest value); without the shift the fall runs ahead by ½ g Δt t.

use crate::common;
use crate::yade_common;

const CASE: &str = r#"
version = 1
name = "yade_gravity"
[simulation]
duration = 3.0e-2
dt_fraction = 5.0e-4
gravity = [0.0, 0.0, -9.81]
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
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.006], velocity = [0.1, 0.0, 0.0], spin = [0.0, 20.0, 0.0] }]
[[wall]]
name = "floor"
material = "steel"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
[output]
vtk = false
hdf5 = false
series_interval = 1.0e-4
probes = [1]
"#;

#[test]
fn yade_follows_the_native_trajectory_under_gravity() {
    if !yade_common::yade_or_skip() {
        return;
    }
    let n = common::run_toml(CASE, 1);
    let y = yade_common::run_yade(CASE, &[]);
    let (pn, py) = (n.traj.probe(1).unwrap(), y.traj.probe(1).unwrap());
    assert_eq!(pn.samples.len(), py.samples.len(), "sample counts");
    let mut worst = [0.0f64; 3];
    for (a, b) in pn.samples.iter().zip(&py.samples) {
        assert!(
            (a.time - b.time).abs() < 1e-12,
            "times {} {}",
            a.time,
            b.time
        );
        for k in 0..3 {
            worst[0] = worst[0].max((a.position[k] - b.position[k]).abs());
            worst[1] = worst[1].max((a.velocity[k] - b.velocity[k]).abs());
            worst[2] = worst[2].max((a.spin[k] - b.spin[k]).abs());
        }
    }
    let last = pn.samples.last().unwrap();
    println!(
        "{} samples; largest differences: position {:.2e} m, velocity {:.2e} m/s, spin {:.2e} rad/s; native end z = {:.9}, vz = {:.9}",
        pn.samples.len(), worst[0], worst[1], worst[2], last.position[2], last.velocity[2]
    );
    assert!(worst[0] < 1e-9 * 0.006, "position differs by {}", worst[0]);
    assert!(worst[1] < 1e-9 * 0.3, "velocity differs by {}", worst[1]);
    assert!(worst[2] < 1e-9 * 100.0, "spin differs by {}", worst[2]);
}
