//! Issue 4, "What it must show", fourth item (the hopper; the drum is tests/all/yade_drum.rs), and
//! walls removed during a run (`remove_at`) in YADE.
//!
//! - Hopper: the LIGGGHTS hopper of tests/all/liggghts_drum_hopper.rs — a flat-bottomed box
//!   60 × 60 mm with a 20 × 20 mm orifice in the middle of its floor (one mesh) — with the orifice
//!   closed by a gate (a square mesh) that has `remove_at = 0`: 250 glass spheres r = 2 mm settle
//!   natively on the closed floor, then the run starts with the gate gone and they fall out for
//!   0.12 s. `demx run --engine yade` settles natively and writes a script without the gate. YADE
//!   must start from native's packing exactly, run to the end, keep every particle, record the
//!   walls' loads, and discharge about as many particles as native (a chaotic flow: compared
//!   loosely, as the LIGGGHTS test does; YADE also counts contacts on the mesh's shared edges
//!   twice).
//! - Gate opened mid-run: a sphere resting on a plane that is removed at t = 20 ms falls freely. The
//!   script erases the plane's facet before the step at which native drops it: the final fall
//!   velocity agrees to a tenth of one step's g Δt (removing it a step early or late changes it by
//!   a whole g Δt), and the plane's load is zero from that step on.

use crate::common;
use crate::yade_common;

use demx::io::packing::read_packing;

use crate::meshes;
use meshes::{gate_mesh, hopper_mesh};

fn header(name: &str, duration: f64) -> String {
    format!(
        r#"
version = 1
name = "{name}"
[simulation]
duration = {duration:e}
dt_fraction = 0.02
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
kn = 1.0e4
restitution = 0.5
[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[output]
vtk = false
hdf5 = false
series_interval = 1.0e-3
"#
    )
}

const HOPPER: &str = r#"
[[particles]]
material = "glass"
kind = "insert"
count = 250
seed = 11
radius = { distribution = "constant", value = 0.002 }
region = { shape = "box", min = [-0.027, -0.027, 0.003], max = [0.027, 0.027, 0.03] }
settle = { kinetic_energy_per_particle = 1.0e-8, max_time = 0.4 }
[[wall]]
name = "hopper"
material = "steel"
shape = { type = "mesh", file = "hopper.stl" }
[[wall]]
name = "gate"
material = "steel"
shape = { type = "mesh", file = "gate.stl" }
remove_at = 0.0
"#;

#[test]
fn yade_hopper_discharges_from_the_native_packing() {
    if !yade_common::yade_or_skip() {
        return;
    }
    let toml = header("yade_hopper", 0.12) + HOPPER;
    let files = [("hopper.stl", hopper_mesh(true)), ("gate.stl", gate_mesh())];
    let t0 = std::time::Instant::now();
    let y = yade_common::run_yade(&toml, &files);
    let yade_s = t0.elapsed().as_secs_f64();
    let n = common::run_toml_with(&toml, 1, &files);
    // The script has no gate, and starts from the packing settled with it, bit for bit.
    let dir = y.dir.path().join("run");
    let script =
        std::fs::read_to_string(dir.join("yade").join(demx::engine::yade::script::SCRIPT)).unwrap();
    assert!(
        script.contains("wall 1 (gate): remove_at = 0e0 s, gone before the first step: not built")
    );
    let packing = read_packing(&dir.join("packing.csv")).unwrap();
    let first = &y.traj.frames[0];
    assert_eq!(first.step, 0);
    assert_eq!(first.id.len(), packing.len(), "particle count");
    for (k, s) in packing.iter().enumerate() {
        assert_eq!(first.id[k], s.id);
        assert_eq!(first.radius[k], s.radius, "particle {} radius", s.id);
        assert_eq!(first.position[k], s.position, "particle {} position", s.id);
    }
    // Native settled the same packing (determinism) and started from it too.
    assert_eq!(
        n.traj.frames[0].position, first.position,
        "native's packing"
    );
    let last = y.traj.last().expect("a last frame");
    assert_eq!(last.id.len(), packing.len(), "particles lost");
    assert!(
        (last.time - y.case.steps as f64 * y.case.dt).abs() < 1e-12,
        "YADE stopped at {} s",
        last.time
    );
    assert_eq!(y.traj.series.len(), n.traj.series.len(), "series rows");
    assert_eq!(y.traj.walls.len(), 2);
    for (name, samples) in &y.traj.walls {
        assert_eq!(samples.len(), y.traj.series.len(), "{name}: wall samples");
    }
    assert!(
        y.traj.walls[1].1.iter().all(|s| s.force == [0.0; 3]),
        "the gate carries a load in YADE"
    );
    let out = |f: &demx::io::frame::Frame| f.position.iter().filter(|p| p[2] < 0.0).count();
    let (on, oy) = (out(n.traj.last().unwrap()), out(last));
    println!(
        "hopper: {} particles, {} steps of {:.3e} s, YADE run (native settling included) {yade_s:.1} s; discharged after 0.12 s: native {on}, YADE {oy} of 250",
        packing.len(),
        y.case.steps,
        y.case.dt
    );
    assert!(
        oy > 10 && on > 10,
        "hopper: too few discharged (native {on}, YADE {oy})"
    );
    assert!(
        (oy as f64 - on as f64).abs() <= 0.25 * on as f64 + 5.0,
        "hopper: discharged native {on}, YADE {oy}"
    );
    // The flow slides spheres over the mesh's shared edges and vertices, where YADE gives one
    // sphere a contact with each facet: measured in the run, and the run is not comparable
    // (docs/engines.md "Shared edges"). This is the quick suite's hopper artefact at a tenth of
    // its cost; the full suite runs that hopper in YADE.
    let hopper = &y.report.doubled_contacts[0];
    println!("hopper: doubled contacts {hopper:?}");
    assert_eq!(hopper.wall, "hopper");
    assert!(
        hopper.max > 0,
        "no doubled contact on the hopper mesh: {hopper:?}"
    );
    assert!(
        y.report
            .not_comparable
            .iter()
            .any(|r| r.contains("two or more contacts with one surface of wall hopper")),
        "not comparable: {:?}",
        y.report.not_comparable
    );
}

const GATE_AT: f64 = 0.02;

/// A sphere placed on the plane (touching, at rest) settles onto it; the plane goes at GATE_AT,
/// with the sphere still resting on it.
fn gate_case() -> String {
    // The header ends in [output]: the probe goes there.
    header("yade_gate", 0.05)
        + &format!(
            r#"probes = [1]
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.005] }}]
[[wall]]
name = "floor"
material = "steel"
shape = {{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}
remove_at = {GATE_AT:e}
"#
        )
}

#[test]
fn yade_removes_a_wall_on_natives_step() {
    if !yade_common::yade_or_skip() {
        return;
    }
    let toml = gate_case();
    let y = yade_common::run_yade(&toml, &[]);
    let n = common::run_toml(&toml, 1);
    let dt = y.case.dt;
    let vz = |t: &demx::trajectory::Trajectory| t.probes[0].samples.last().unwrap().velocity[2];
    let (vn, vy) = (vz(&n.traj), vz(&y.traj));
    let g_dt = 9.81 * dt;
    println!(
        "gate at {GATE_AT} s: final v_z native {vn:.9} m/s, YADE {vy:.9} m/s (|Δ| {:.2e}, one step's g Δt = {g_dt:.2e})",
        (vy - vn).abs()
    );
    assert!(
        (vy - vn).abs() < 0.1 * g_dt,
        "final v_z native {vn}, YADE {vy}"
    );
    // The sphere rested on the plane before, and the plane carries nothing from its step on.
    let step = demx::engine::yade::script::removal_step(GATE_AT, dt);
    let loads = &y.traj.walls[0].1;
    let before = loads
        .iter()
        .rev()
        .find(|s| s.time < step as f64 * dt - 0.5 * dt)
        .unwrap();
    assert!(before.force[2] < 0.0, "no load before the removal");
    assert!(loads
        .iter()
        .filter(|s| s.time > step as f64 * dt - 0.5 * dt)
        .all(|s| s.force == [0.0; 3]));
}
