//! Determinism is a contract (docs/design.md "Determinism"): the same case on 1 and on 2 threads gives bitwise the
//! same snapshots. The case settles 2,000 spheres into a dense bed in a box (insertion from a
//! seed, then settling under gravity, which exercises neighbour rebuilds, the spatial reordering,
//! tangential springs carried across rebuilds, and wall contacts), then runs 1,000 steps.
//!
//! The pair pass has two kernels with the same arithmetic (src/engine/native/pair_pass.rs): a
//! step that records the dissipation computes each contact alone, the others four side by
//! side. Recording every step or only every 250th must then give the same snapshots, bit for
//! bit, for the linear law and for Hertz, over 1,000 steps from the settled bed.
//!
//! The bed is settled twice (on 1 and on 2 threads); the kernel runs start from the 2-thread
//! run's packing rather than settling again.

use std::sync::OnceLock;

use crate::common;

use demx::io::snapshot::read_snapshot;

fn bed(steps: u64) -> String {
    let dt = 4.0e-6;
    let walls: String = [
        ("x0", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ("x1", [0.04, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ("y0", [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ("y1", [0.0, 0.04, 0.0], [0.0, -1.0, 0.0]),
        ("floor", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
    ]
    .iter()
    .map(|(n, p, q)| {
        format!(
            "[[wall]]\nname = \"{n}\"\nmaterial = \"wall\"\nshape = {{ type = \"plane\", point = {p:?}, normal = {q:?} }}\n"
        )
    })
    .collect();
    format!(
        r#"
version = 1
name = "dense_bed_determinism"
[simulation]
duration = {duration:e}
dt = {dt:e}
gravity = [0.0, 0.0, -9.81]
skin = 0.0004
[contact]
law = "linear"
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "wall"
density = 2500.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
damping_n = 0.33040503
damping_t = 0.17660892
[[interaction]]
materials = ["glass", "wall"]
friction = 0.5
kn = 1.0e4
damping_n = 0.33040503
damping_t = 0.17660892
[[particles]]
kind = "insert"
material = "glass"
count = 2000
seed = 2024
radius = {{ distribution = "uniform", min = 0.0018, max = 0.0022 }}
region = {{ shape = "box", min = [0.0, 0.0, 0.0], max = [0.04, 0.04, 0.2] }}
velocity = [0.0, 0.0, -1.0]
settle = {{ kinetic_energy_per_particle = 1.0e-9, max_time = 0.25 }}
[output]
vtk = false
series_interval = 1.0e-3
{walls}
"#,
        duration = steps as f64 * dt
    )
}

/// The last snapshot of a run.
fn last(r: &common::Run) -> demx::io::frame::Frame {
    let dir = r.dir.path().join("run/snapshots");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    read_snapshot(files.last().unwrap()).unwrap()
}

fn bits(v: &[[f64; 3]]) -> Vec<u64> {
    v.iter().flat_map(|x| x.map(f64::to_bits)).collect()
}

/// The bed settled and run on 2 threads, shared by the tests.
fn on_two_threads() -> &'static common::Run {
    static RUN: OnceLock<common::Run> = OnceLock::new();
    RUN.get_or_init(|| common::run_toml(&bed(1000), 2))
}

/// The settling block of [`bed`].
const INSERTED: &str = r#"kind = "insert"
material = "glass"
count = 2000
seed = 2024
radius = { distribution = "uniform", min = 0.0018, max = 0.0022 }
region = { shape = "box", min = [0.0, 0.0, 0.0], max = [0.04, 0.04, 0.2] }
velocity = [0.0, 0.0, -1.0]
settle = { kinetic_energy_per_particle = 1.0e-9, max_time = 0.25 }"#;

/// A case that starts from the shared run's settled packing (`packing.csv`) instead.
fn from_packing(toml: &str) -> String {
    common::edit(
        toml,
        INSERTED,
        "kind = \"file\"\nmaterial = \"glass\"\npath = \"packing.csv\"",
    )
}

#[test]
fn one_and_two_threads_give_bitwise_identical_snapshots() {
    let toml = bed(1000);
    let a = common::run_toml(&toml, 1);
    let b = on_two_threads();
    let (fa, fb) = (last(&a), last(b));
    assert_eq!(fa.len(), 2000);
    assert_eq!(fa.id, fb.id);
    assert_eq!(
        bits(&fa.position),
        bits(&fb.position),
        "positions differ between 1 and 2 threads"
    );
    assert_eq!(bits(&fa.velocity), bits(&fb.velocity), "velocities differ");
    assert_eq!(bits(&fa.spin), bits(&fb.spin), "spins differ");
    // The packings the runs started from are identical too.
    let pa = std::fs::read(a.dir.path().join("run/packing.csv")).unwrap();
    let pb = std::fs::read(b.dir.path().join("run/packing.csv")).unwrap();
    assert_eq!(pa, pb);
    // And the bed is a bed: most particles in contact.
    let row = a.traj.series.last().unwrap();
    println!(
        "contacts at the end: {} particle–particle, {} particle–wall",
        row.particle_contacts, row.wall_contacts
    );
    assert!(
        row.particle_contacts > 2000,
        "the bed did not settle into contact"
    );
}

/// The bed with the Hertz law (LIGGGHTS' Coulomb rule and contact point, no attraction).
fn hertz_bed(steps: u64) -> String {
    let toml = common::edit(
        &bed(steps),
        "law = \"linear\"\nattraction = false",
        "law = \"hertz\"\nattraction = false\ncoulomb_limit = \"spring\"\nlever_arm = \"overlap_midpoint\"",
    );
    let linear = "friction = 0.5\nkn = 1.0e4\ndamping_n = 0.33040503\ndamping_t = 0.17660892";
    let toml = toml.replace(linear, "friction = 0.5\nrestitution = 0.5");
    toml.replace(
        "density = 2500.0",
        "density = 2500.0\nyoungs_modulus = 5.0e6\npoisson_ratio = 0.25",
    )
}

#[test]
fn single_and_batched_contacts_give_bitwise_identical_snapshots() {
    let packing = std::fs::read(on_two_threads().dir.path().join("run/packing.csv")).unwrap();
    let files = [("packing.csv", packing)];
    for (law, toml) in [("linear", bed(1000)), ("hertz", hertz_bed(1000))] {
        let toml = from_packing(&toml);
        // Every step records (and so measures the dissipation) against every 250th.
        let every = common::edit(
            &toml,
            "series_interval = 1.0e-3",
            "series_interval = 4.0e-6",
        );
        let a = common::run_toml_with(&toml, 2, &files);
        let b = common::run_toml_with(&every, 2, &files);
        let (fa, fb) = (last(&a), last(&b));
        assert_eq!(fa.len(), 2000);
        assert_eq!(fa.id, fb.id, "{law}");
        assert_eq!(
            bits(&fa.position),
            bits(&fb.position),
            "{law}: positions differ"
        );
        assert_eq!(
            bits(&fa.velocity),
            bits(&fb.velocity),
            "{law}: velocities differ"
        );
        assert_eq!(bits(&fa.spin), bits(&fb.spin), "{law}: spins differ");
        let rows = b.traj.series.len();
        assert!(rows >= 1000, "{law}: not every step recorded ({rows} rows)");
        let contacts = b.traj.series.last().unwrap().particle_contacts;
        assert!(
            contacts > 2000,
            "{law}: the bed did not settle into contact ({contacts})"
        );
    }
}
