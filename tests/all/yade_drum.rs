//! Issue 4, "What it must show", fourth item (part): a rotating-drum case (an inner cylinder
//! turning about its axis, tessellated into facets from demx's STL and turned by YADE's
//! `RotationEngine`) generates, runs to completion and reads back: every particle in the last
//! frame, inside the drum, series and wall loads recorded. (The hopper is tests/all/yade_hopper.rs.)
//! Also the series solver of per-material values (no YADE needed).

use crate::common;
use crate::yade_common;

use demx::engine::yade::materials::solve_series;

const DRUM: &str = r#"
version = 1
name = "yade_drum"
[simulation]
duration = 1.0e-1
dt_fraction = 2.0e-2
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
friction = 0.4
kn = 1.0e4
restitution = 0.5
[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [
  { id = 1, radius = 0.004, position = [0.0, 0.0, -0.02] },
  { id = 2, radius = 0.004, position = [0.009, 0.0, -0.018] },
  { id = 3, radius = 0.004, position = [-0.009, 0.0, -0.018] },
]
[[wall]]
name = "drum"
material = "steel"
shape = { type = "cylinder", point = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], radius = 0.03, side = "inner" }
motion = { kind = "rotate", origin = [0.0, 0.0, 0.0], axis = [0.0, 1.0, 0.0], omega = 3.0 }
[output]
vtk = false
hdf5 = false
series_interval = 1.0e-3
"#;

#[test]
fn a_rotating_drum_runs_in_yade_and_reads_back() {
    if !yade_common::yade_or_skip() {
        return;
    }
    let y = yade_common::run_yade(DRUM, &[]);
    let n = common::run_toml(DRUM, 1);
    let last = y.traj.last().expect("a last frame");
    assert_eq!(last.id, vec![1, 2, 3]);
    assert!(
        (last.time - y.case.steps as f64 * y.case.dt).abs() < 1e-12,
        "last frame at {}",
        last.time
    );
    for p in &last.position {
        let r = (p[0] * p[0] + p[2] * p[2]).sqrt();
        assert!(r < 0.03, "a particle left the drum: {p:?}");
    }
    assert_eq!(y.traj.series.len(), n.traj.series.len(), "series rows");
    assert_eq!(y.traj.walls.len(), 1);
    assert_eq!(y.traj.walls[0].1.len(), y.traj.series.len());
    assert!(
        y.traj.series.last().unwrap().wall_contacts >= 1,
        "the particles never reached the drum"
    );
    let ke = |t: &demx::trajectory::Trajectory| t.series.last().unwrap().kinetic;
    println!(
        "drum: final kinetic energy native {:.6e} J, YADE {:.6e} J (faceted drum in YADE); wall contacts at the end native {} YADE {}",
        ke(&n.traj),
        ke(&y.traj),
        n.traj.series.last().unwrap().wall_contacts,
        y.traj.series.last().unwrap().wall_contacts
    );
}

#[test]
fn series_values_meet_every_pair() {
    let comb = |a: f64, b: f64| a * b / (a + b);
    // Slots 0, 1 particles, 2 a wall: 0–0 = 1e4, 0–1 = 1.5e4, 0–2 = 1.8e4, 1–2 = 2e4 is then
    // over-determined and must be checked.
    let pairs = vec![
        (0, 0, 1.0e4, "a".to_string()),
        (0, 1, 1.5e4, "b".to_string()),
        (0, 2, 1.8e4, "c".to_string()),
    ];
    let x = solve_series(3, &pairs, "N/m").unwrap();
    assert!((x[0].0 - 2.0e4).abs() < 1e-9);
    for (a, b, t, _) in &pairs {
        assert!((comb(x[*a].0, x[*b].0) - t).abs() < 1e-9 * t, "{a}-{b}");
    }
    let mut bad = pairs.clone();
    bad.push((1, 2, 2.0e4, "d".to_string()));
    assert!(solve_series(3, &bad, "N/m").is_err());
    // A wall pair stiffer than twice the particles' own pair cannot be met.
    let stiff = vec![
        (0, 0, 1.0e4, "a".to_string()),
        (0, 1, 2.5e4, "w".to_string()),
    ];
    assert!(solve_series(2, &stiff, "N/m").is_err());
    // Zero everywhere is fine (e = 1: no dashpot).
    let zero = vec![(0, 1, 0.0, "z".to_string())];
    assert_eq!(solve_series(2, &zero, "N·s/m").unwrap()[0].0, 0.0);
}
