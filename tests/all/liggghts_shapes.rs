//! Issue 5 in LIGGGHTS: the generated hopper and mill walls reach the deck as STL, and
//! `remove_at` becomes a run that stops, takes the wall out and runs on.
//!
//! - Hopper: 300 spheres (d = 4 mm) settled natively in a generated cylindrical bin (W = 40 mm)
//!   on a generated gate plate closing its orifice (16 mm); the gate goes at 0.03 s, the spheres
//!   fall onto a catcher plane 20 mm below, which goes at 0.1 s, and on to the floor. Both
//!   removal steps are dump steps, where a second `run` could write a frame twice. Checked: the
//!   runs add up to the case's steps, one frame per series step, the gate's and the catcher's
//!   loads are non-zero before their removal and exactly 0 after (as native's), and the numbers
//!   discharged by native and LIGGGHTS are close (a chaotic flow: loosely).
//! - A gate removed at the run's start is not in the deck at all, and its loads read 0.
//! - Mill: a generated drum (D = 0.1 m, 6 lifters) with 250 spheres turning at 0.8 of critical
//!   for 0.3 s: the drum's axial torque in both codes resists the rotation and agrees loosely.

use crate::common;
use crate::liggghts_common;

use demx::engine::liggghts::{deck, runner};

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
series_interval = 1.0e-3
"#
    )
}

/// The hopper case, its gate removed at `gate_at` (s).
fn hopper(gate_at: f64) -> String {
    header("hopper_gate", 0.16)
        + r#"
[[particles]]
kind = "insert"
material = "glass"
count = 300
seed = 5
radius = { distribution = "constant", value = 0.002 }
region = { shape = "cylinder", base = [0.0, 0.0, 0.0005], radius = 0.02, height = 0.05 }
settle = { kinetic_energy_per_particle = 1.0e-9, max_time = 0.4 }
[[wall]]
name = "bin"
material = "steel"
shape = { type = "bin", floor = [0.0, 0.0, 0.0], section = "circle", width = 0.04, height = 0.06, orifice = "circle", orifice_width = 0.016 }
[[wall]]
name = "gate"
material = "steel"
shape = { type = "plate", centre = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0], outline = "circle", width = 0.016 }
"# + &format!("remove_at = {gate_at:e}\n")
        + r#"
[[wall]]
name = "catcher"
material = "steel"
shape = { type = "plane", point = [0.0, 0.0, -0.02], normal = [0.0, 0.0, 1.0] }
remove_at = 0.1
[[wall]]
name = "floor"
material = "steel"
shape = { type = "plane", point = [0.0, 0.0, -0.1], normal = [0.0, 0.0, 1.0] }
"#
}

/// The largest |F_z| of a wall's samples in [t0, t1).
fn peak(s: &[demx::trajectory::WallSample], t0: f64, t1: f64) -> f64 {
    s.iter()
        .filter(|x| x.time >= t0 && x.time < t1)
        .map(|x| x.force[2].abs())
        .fold(0.0, f64::max)
}

#[test]
fn liggghts_runs_on_after_removing_a_gate_and_a_plane() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    let toml = hopper(0.03);
    let n = common::run_toml(&toml, 1);
    let l = liggghts_common::run_liggghts(&toml, &[]);
    let dir = l
        .dir
        .path()
        .join("run")
        .join(demx::engine::liggghts::SUBDIR);
    let every = deck::Layout::of(&l.case).series_every;
    let (gate_step, catcher_step) = (
        l.case.walls[1].removal_step(l.case.dt).unwrap(),
        l.case.walls[2].removal_step(l.case.dt).unwrap(),
    );
    assert_eq!((gate_step % every, catcher_step % every), (0, 0));
    // Three runs that add up to the case's steps.
    let log = std::fs::read_to_string(dir.join(runner::LOG)).unwrap();
    let runs: Vec<u64> = log
        .lines()
        .filter_map(|l| l.split(" for ").nth(1))
        .filter_map(|l| l.split(" steps").next()?.parse().ok())
        .collect();
    assert_eq!(
        runs,
        vec![
            gate_step,
            catcher_step - gate_step,
            l.case.steps - catcher_step
        ]
    );
    // One series row per series step, none written twice at a stop; the frames kept are the
    // native run's snapshot steps, so both engines' metrics average the same instants.
    let rows: Vec<u64> = l
        .traj
        .series
        .iter()
        .map(|r| (r.time / l.case.dt).round() as u64)
        .collect();
    let expected: Vec<u64> = (0..=l.case.steps / every).map(|k| k * every).collect();
    assert_eq!(rows, expected);
    let steps = |t: &demx::trajectory::Trajectory| -> Vec<u64> {
        t.frames.iter().map(|f| f.step).collect()
    };
    assert_eq!(steps(&l.traj), steps(&n.traj));
    for (label, traj) in [("native", &n.traj), ("LIGGGHTS", &l.traj)] {
        let (gate, catcher) = (&traj.walls[1].1, &traj.walls[2].1);
        // LIGGGHTS prints the loads of a stop's step at the end of the run before it, with the
        // wall still in (the deck says so): from the next sample on they must be 0.
        let t_gate = (gate_step as f64 + 0.5) * l.case.dt;
        let t_catcher = (catcher_step as f64 + 0.5) * l.case.dt;
        assert!(
            peak(gate, 0.0, t_gate) > 1e-3,
            "{label}: the gate held nothing"
        );
        assert_eq!(
            peak(gate, t_gate, 1.0),
            0.0,
            "{label}: the gate pushes after it went"
        );
        assert!(
            peak(catcher, 0.0, t_catcher) > 1e-3,
            "{label}: nothing reached the catcher"
        );
        assert_eq!(
            peak(catcher, t_catcher, 1.0),
            0.0,
            "{label}: the catcher pushes after it went"
        );
    }
    let below = |f: &demx::io::frame::Frame, z: f64| f.position.iter().filter(|p| p[2] < z).count();
    let (nl, ll) = (n.traj.last().unwrap(), l.traj.last().unwrap());
    let (on, ol) = (below(nl, 0.0), below(ll, 0.0));
    let (fn_, fl) = (below(nl, -0.05), below(ll, -0.05));
    println!(
        "hopper: below the floor native {on}, LIGGGHTS {ol}; past the catcher native {fn_}, LIGGGHTS {fl} (of 300)"
    );
    assert!(
        on > 20 && ol > 20,
        "too few discharged: native {on}, LIGGGHTS {ol}"
    );
    assert!(fn_ > 0 && fl > 0, "nothing fell past the catcher");
    assert!(
        (on as f64 - ol as f64).abs() <= 0.25 * on as f64 + 5.0,
        "discharged native {on}, LIGGGHTS {ol}"
    );
}

#[test]
fn gate_removed_at_the_start_is_not_in_the_deck() {
    std::env::set_var("DEMX_QUIET", "1");
    let dir = tempfile::tempdir().unwrap();
    // Settled natively first, as `demx run --engine liggghts` does; a deck needs the packing.
    let case = common::load_in(dir.path(), &hopper(0.0)).unwrap();
    let folder = demx::run_folder::RunFolder::create(&dir.path().join("run"), true).unwrap();
    let settled = demx::engine::native::settle(&case, &folder).unwrap();
    let d = deck::generate(&settled).unwrap();
    let text = String::from_utf8(d.files[0].1.clone()).unwrap();
    assert!(text.contains("removed at the run's start (remove_at = 0): not in the deck"));
    assert!(!text.contains("fix w1 "), "the gate's fix is in the deck");
    assert!(text.contains("meshes w0 "), "{text}");
    assert!(!d.files.iter().any(|(f, _)| f == "wall_1.stl"));
    // The loads line keeps nine zeros in the gate's place, so the reader sees every wall.
    let print = text.lines().find(|l| l.starts_with("fix loads")).unwrap();
    assert!(
        print.contains("${L0_9} 0 0 0 0 0 0 0 0 0 ${L2_1}"),
        "{print}"
    );
    if liggghts_common::liggghts_or_skip() {
        let l = liggghts_common::run_liggghts(&hopper(0.0), &[]);
        assert!(l.traj.walls[1].1.iter().all(|s| s.force == [0.0; 3]));
        assert!(l.traj.walls[0].1.len() + 1 >= l.traj.series.len());
    }
}

#[test]
fn liggghts_turns_a_generated_mill_like_native() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    let toml = header("mill_turn", 0.3)
        + r#"
[[particles]]
kind = "insert"
material = "glass"
count = 250
seed = 3
radius = { distribution = "constant", value = 0.002 }
region = { shape = "mill", wall = "mill" }
settle = { kinetic_energy_per_particle = 1.0e-9, max_time = 0.3 }
[[wall]]
name = "mill"
material = "steel"
shape = { type = "mill", centre = [0.0, 0.0, 0.0], diameter = 0.1, length = 0.02, lifters = 6, lifter_radius = 0.006, critical_fraction = 0.8 }
"#;
    let n = common::run_toml(&toml, 1);
    let l = liggghts_common::run_liggghts(&toml, &[]);
    let last = l.traj.last().unwrap();
    assert_eq!(last.id.len(), 250, "particles lost");
    let late = |s: &[demx::trajectory::WallSample]| {
        let v: Vec<f64> = s
            .iter()
            .filter(|x| x.time > 0.15)
            .map(|x| x.torque[1])
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let (tn, tl) = (late(&n.traj.walls[0].1), late(&l.traj.walls[0].1));
    println!("mill, last half: torque about the axis native {tn:.4e}, LIGGGHTS {tl:.4e} N·m");
    // The charge is lifted against gravity: the torque on the drum resists its rotation.
    assert!(tn < 0.0 && tl < 0.0, "native {tn}, LIGGGHTS {tl}");
    assert!(common::rel(tl, tn) < 0.3, "native {tn}, LIGGGHTS {tl}");
}
