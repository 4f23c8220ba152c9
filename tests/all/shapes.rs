//! Issue 5: the generated hopper and mill walls hold their particles (docs/verification.md §4–5).
//!
//! Small cases, settled and run natively for a fraction of a second:
//! - a cylindrical bin with a circular orifice, a box with a square one, and a conical funnel,
//!   each settled on a gate plate that is gone when the run starts: every particle stays inside
//!   the bin (or the cone) or leaves it through the orifice, and some do leave;
//! - a drum mill with lifters, filled to J = 0.3 and turned at 0.75 of critical: the wall turns at
//!   0.75 × √(2g/(D − d)) and the run log says so, the insertion count is J·V·φ/v, every particle
//!   starts in the free space and stays in the drum, and the charge is carried up the rising
//!   side.

use crate::common;

use std::f64::consts::PI;

use demx::geometry::shapes::Shape;
use demx::geometry::walls::WallMotion;
use demx::io::frame::Frame;

const D: f64 = 0.004;

/// How far a sphere may press into a wall: 5 % of d (the contacts' overlaps stay well under it;
/// an escaped sphere would be far beyond).
const PRESS: f64 = 0.05 * D;

fn header(name: &str, duration: f64) -> String {
    format!(
        r#"
version = 1
name = "{name}"
[simulation]
duration = {duration:e}
dt = 2.0e-5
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
materials = ["glass", "glass"]
friction = 0.5
kn = 2.0e3
restitution = 0.5
[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = 2.0e3
restitution = 0.5
[output]
vtk = false
hdf5 = false
snapshot_interval = 2.0e-3
series_interval = 1.0e-3
"#
    )
}

/// Particles inserted in a cylinder above z = 0.5 mm and settled.
fn fill(count: usize, radius: f64, height: f64) -> String {
    format!(
        r#"
[[particles]]
kind = "insert"
material = "glass"
count = {count}
seed = 11
radius = {{ distribution = "constant", value = {r:e} }}
region = {{ shape = "cylinder", base = [0.0, 0.0, 0.0005], radius = {radius:e}, height = {height:e} }}
settle = {{ kinetic_energy_per_particle = 1.0e-9, max_time = 0.4 }}
"#,
        r = 0.5 * D
    )
}

/// A wall of `shape`, removed at the run's start when `gate`.
fn wall(name: &str, shape: &str, gate: bool) -> String {
    format!(
        "[[wall]]\nname = \"{name}\"\nmaterial = \"steel\"\nshape = {shape}\n{}",
        if gate { "remove_at = 0.0\n" } else { "" }
    )
}

const FLOOR: &str = "{ type = \"plane\", point = [0.0, 0.0, -0.1], normal = [0.0, 0.0, 1.0] }";

/// Checks every frame: a particle above the floor plane z = 0 is within `inside(ρ, z)` of the
/// axis (the container's radius there, less the particle's radius); one just below it has left
/// through the orifice (within `orifice` of the axis, where `reach` is the orifice's and one
/// frame's sideways drift). Returns how many are below z = 0 at the end.
fn held(label: &str, frames: &[Frame], inside: impl Fn(f64, f64) -> bool, reach: f64) -> usize {
    assert!(frames.len() > 10, "{label}: {} frames", frames.len());
    for f in frames {
        for (p, id) in f.position.iter().zip(&f.id) {
            let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
            if p[2] >= 0.0 {
                assert!(
                    inside(rho, p[2]),
                    "{label}: particle {id} outside the container at {p:?}, t = {}",
                    f.time
                );
            } else if p[2] > -D {
                assert!(
                    rho < reach,
                    "{label}: particle {id} left through the floor {rho} m from the axis, t = {}",
                    f.time
                );
            }
        }
    }
    let last = frames.last().unwrap();
    last.position.iter().filter(|p| p[2] < 0.0).count()
}

#[test]
fn bins_hold_their_particles_except_through_the_orifice() {
    // (bin section, orifice, the orifice's farthest reach from the axis)
    for (section, orifice, reach) in [
        ("circle", "circle", 0.008 * 1.03),
        ("square", "square", 0.008 * 2f64.sqrt()),
    ] {
        let label = format!("{section} bin, {orifice} orifice");
        let toml = header("bin", 0.1)
            + &fill(300, 0.019, 0.05)
            + &wall(
                "bin",
                &format!(
                    "{{ type = \"bin\", floor = [0.0, 0.0, 0.0], section = \"{section}\", width = 0.04, \
                     height = 0.06, orifice = \"{orifice}\", orifice_width = 0.016 }}"
                ),
                false,
            )
            + &wall(
                "gate",
                &format!(
                    "{{ type = \"plate\", centre = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0], \
                     outline = \"{orifice}\", width = 0.016 }}"
                ),
                true,
            )
            + &wall("floor", FLOOR, false);
        let run = common::run_toml(&toml, 1);
        let Some(Shape::Bin(bin)) = run.case.walls[0].shape() else {
            panic!("{label}: the bin is not a generated bin");
        };
        let half = 0.5 * bin.width;
        let square = section == "square";
        let inside = |rho: f64, z: f64| {
            // A box's wall is farthest from the axis in its corners; the test is radial, so
            // allow the corner's distance there and rely on the bin's own check per side below.
            let room = if square { half * 2f64.sqrt() } else { half };
            rho + 0.5 * D <= room + PRESS && z < bin.height
        };
        let out = held(&label, &run.traj.frames, inside, reach + D);
        if square {
            for f in &run.traj.frames {
                for p in f.position.iter().filter(|p| p[2] >= 0.0) {
                    assert!(
                        p[0].abs().max(p[1].abs()) + 0.5 * D <= half + PRESS,
                        "{p:?}"
                    );
                }
            }
        }
        println!("{label}: {out} of 300 discharged in 0.1 s");
        assert!(out > 10, "{label}: only {out} discharged");
    }
}

#[test]
fn funnel_holds_its_particles_except_through_the_outlet() {
    let (outlet, angle) = (0.016, 30.0f64);
    let toml = header("funnel", 0.1)
        // Above z = 25 mm the cone is wider than the 20 mm region: the spheres start inside it.
        + &fill(300, 0.02, 0.04).replace("base = [0.0, 0.0, 0.0005]", "base = [0.0, 0.0, 0.025]")
        + &wall(
            "funnel",
            &format!(
                "{{ type = \"funnel\", outlet = [0.0, 0.0, 0.0], outlet_diameter = {outlet}, \
                 half_angle_deg = {angle}, height = 0.07 }}"
            ),
            false,
        )
        + &wall(
            "gate",
            &format!(
                "{{ type = \"plate\", centre = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0], \
                 outline = \"circle\", width = {outlet} }}"
            ),
            true,
        )
        + &wall("floor", FLOOR, false);
    let run = common::run_toml(&toml, 1);
    let tan = angle.to_radians().tan();
    // Inside the cone: the wall is at 0.5 D_out + z tan α from the axis (its polygon's vertices
    // up to 3 % further); a sphere touching its face has its centre r/cos α in from it, one
    // touching the outlet's rim at least r.
    let inside = |rho: f64, z: f64| rho + 0.5 * D <= 0.5 * outlet * 1.03 + z * tan + PRESS;
    let out = held("funnel", &run.traj.frames, inside, 0.5 * outlet * 1.03 + D);
    println!("funnel: {out} of 300 discharged in 0.1 s");
    assert!(out > 10, "funnel: only {out} discharged");
}

#[test]
fn mill_turns_at_its_fraction_of_critical_and_keeps_its_charge() {
    let toml = header("mill", 0.3)
        + r#"
[[particles]]
kind = "insert"
material = "glass"
fill_fraction = 0.3
seed = 3
radius = { distribution = "constant", value = 0.002 }
region = { shape = "mill", wall = "mill" }
settle = { kinetic_energy_per_particle = 1.0e-9, max_time = 0.3 }
[[wall]]
name = "mill"
material = "steel"
shape = { type = "mill", centre = [0.0, 0.0, 0.0], diameter = 0.1, length = 0.02, lifters = 6, lifter_radius = 0.006, critical_fraction = 0.75 }
"#;
    let run = common::run_toml(&toml, 1);
    let case = &run.case;
    let Some(Shape::Mill(mill)) = case.walls[0].shape() else {
        panic!("the mill is not a generated mill");
    };
    // ω = 0.75 ω_c, ω_c = √(2g/(D − d)), d the particles' diameter.
    let omega = 0.75 * (2.0 * 9.81 / (0.1 - D)).sqrt();
    let WallMotion::Rotate {
        origin,
        axis,
        omega: w,
    } = &case.walls[0].motion
    else {
        panic!("the mill does not turn");
    };
    assert!(
        (w - omega).abs() < 1e-12 * omega,
        "ω = {w}, expected {omega}"
    );
    assert_eq!((*origin, *axis), (mill.centre, mill.axis));
    let log = std::fs::read_to_string(run.dir.path().join("run/run.log")).unwrap();
    assert!(
        log.contains(&format!("turning at ω = 0.75 × ω_c = {omega:.6e} rad/s")),
        "{log}"
    );
    // N = J·V·φ / v.
    let v = 4.0 / 3.0 * PI * (0.5 * D).powi(3);
    let n = (0.3 * mill.free_volume() * 0.6 / v).round() as usize;
    assert_eq!(case.spheres.len(), n);
    assert!(log.contains(&format!("{n} particles fill 0.3 of the region")));
    for s in &case.spheres {
        assert!(
            mill.contains(&s.position.into(), s.radius),
            "particle {} starts outside",
            s.id
        );
    }
    // In the drum all along (a sphere touching the polygon's chords is a little further in than
    // the circle).
    for f in &run.traj.frames {
        for (p, r) in f.position.iter().zip(&f.radius) {
            let rho = (p[0] * p[0] + p[2] * p[2]).sqrt();
            assert!(rho + r <= 0.05 + PRESS, "a particle left the drum at {p:?}");
            assert!(
                p[1].abs() + r <= 0.01 + PRESS,
                "a particle passed an end wall at {p:?}"
            );
        }
    }
    // Turning right-handed about +y, the drum's bottom moves towards −x: the charge rides up
    // that side, so its centre of mass moves there.
    let com_x = |f: &Frame| f.position.iter().map(|p| p[0]).sum::<f64>() / f.position.len() as f64;
    let (first, last) = (&run.traj.frames[0], run.traj.frames.last().unwrap());
    println!(
        "mill: {n} particles, ω = {omega:.4} rad/s; centre of mass x from {:.4e} to {:.4e} m",
        com_x(first),
        com_x(last)
    );
    assert!(
        com_x(last) < com_x(first) - 0.005,
        "the charge was not lifted"
    );
}
