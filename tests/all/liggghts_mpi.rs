//! Issue 3, `--np N`: LIGGGHTS under `mpirun --allow-run-as-root -np 2 liggghts -in DECK`, with
//! `processors * * *` in the deck, runs a small case to completion and agrees with one rank.
//! Case: 60 spheres dropped in a heap onto a plane (linear law, friction, a short contact-rich
//! run). Domain decomposition may change the order of force sums, so the test allows round-off
//! grown through the collisions (measured here: none, the runs are identical): 1e-6 m in positions
//! after the run (the particles are 2 mm) and the same wall force within 1e-6 of the weight.
//! Skipped where `liggghts` or `mpirun` is missing.

use crate::liggghts_common;

use demx::case::Case;
use demx::engine::liggghts::{self, deck, runner};
use demx::run_folder::RunFolder;

const CASE: &str = r#"
version = 1
name = "liggghts_mpi"
[simulation]
duration = 0.15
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
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "insert"
material = "glass"
count = 60
seed = 3
radius = { distribution = "constant", value = 0.002 }
region = { shape = "box", min = [-0.02, -0.01, 0.002], max = [0.02, 0.01, 0.02] }
[[wall]]
name = "floor"
material = "glass"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
[output]
vtk = false
hdf5 = false
series_interval = 1.0e-3
"#;

fn run(ranks: usize) -> (demx::trajectory::Trajectory, String) {
    std::env::set_var("DEMX_QUIET", "1");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, CASE).unwrap();
    let case = Case::load(&path).unwrap();
    let folder = RunFolder::create(&dir.path().join("run"), true).unwrap();
    let r = liggghts::Runner {
        ranks,
        ..Default::default()
    };
    let (traj, fin) = liggghts::run(&case, &folder, &r)
        .unwrap_or_else(|e| panic!("{ranks} rank(s): LIGGGHTS run failed: {e}"));
    let log = std::fs::read_to_string(
        dir.path()
            .join("run")
            .join(liggghts::SUBDIR)
            .join(runner::LOG),
    )
    .unwrap();
    let deck = std::fs::read_to_string(
        dir.path()
            .join("run")
            .join(liggghts::SUBDIR)
            .join(deck::DECK),
    )
    .unwrap();
    println!(
        "{ranks} rank(s): {:.2} s (loop {:?} s)",
        fin.wall_time_s, fin.loop_time_s
    );
    (traj, log + "\n" + &deck)
}

#[test]
fn liggghts_two_ranks_agree_with_one() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    if !runner::on_path("mpirun") {
        eprintln!("SKIPPED: mpirun not installed (apt-get install openmpi-bin)");
        return;
    }
    let (a, log1) = run(1);
    let (b, log2) = run(2);
    assert!(
        !log1.contains("processors * * *"),
        "one rank needs no processors line"
    );
    assert!(log2.contains("processors * * *"));
    assert!(
        log2.contains("on 2 procs"),
        "the 2-rank log does not say 2 procs"
    );
    let (fa, fb) = (a.last().unwrap(), b.last().unwrap());
    assert_eq!(fa.id, fb.id);
    let dx = fa
        .position
        .iter()
        .zip(&fb.position)
        .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).abs()).fold(0.0, f64::max))
        .fold(0.0, f64::max);
    let (wa, wb) = (&a.walls[0].1, &b.walls[0].1);
    assert_eq!(wa.len(), wb.len());
    let weight = 60.0 * 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * 0.002f64.powi(3) * 9.81;
    let df = wa
        .iter()
        .zip(wb)
        .map(|(p, q)| (p.force[2] - q.force[2]).abs())
        .fold(0.0, f64::max);
    let (ea, eb) = (
        a.series.last().unwrap().kinetic,
        b.series.last().unwrap().kinetic,
    );
    println!(
        "1 vs 2 ranks: max |Δx| {dx:.2e} m, max |ΔF_z| on the floor {df:.2e} N (weight {weight:.3e} N), \
         final kinetic energy {ea:.6e} / {eb:.6e} J, particle contacts {} / {}",
        a.series.last().unwrap().particle_contacts,
        b.series.last().unwrap().particle_contacts
    );
    assert!(dx < 1e-6, "positions differ by {dx} m");
    assert!(df < 1e-6 * weight, "floor force differs by {df} N");
}
