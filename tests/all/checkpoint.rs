//! Checkpoint and resume (issue 9.1): a run killed with SIGKILL and resumed ends bitwise
//! identical to the same run never stopped, and a resume with a changed case is refused.
//!
//! The run settles 1,000 spheres in a box with friction, then the box's side wall is gone and the
//! bed collapses for 6,000 steps: contacts open and close, tangential springs on particles and
//! walls carry across neighbour rebuilds, probes and wall loads are recorded, and a checkpoint is
//! written every 500 steps. The run is killed at a random moment after a randomly chosen
//! checkpoint, resumed on another thread count, killed again, and resumed to the end. Each kill
//! waits until its checkpoint exists and the run is still going, then waits a random few
//! milliseconds more, so it always lands mid-run and the test cannot be flaky; the seed is
//! printed so that a failure can be replayed (DEMX_KILL_SEED).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

use demx::io::checkpoint;

const BED: &str = r#"
version = 1
name = "checkpoint_bed"
description = "A settled bed that collapses when its side wall goes: springs, rebuilds, walls"

[simulation]
duration = 0.024
dt = 4.0e-6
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
restitution = 0.5
reference_radius = 0.002

[[interaction]]
materials = ["glass", "wall"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
reference_radius = 0.002

[[particles]]
kind = "insert"
material = "glass"
count = 1000
seed = 7
radius = { distribution = "uniform", min = 0.0018, max = 0.0022 }
region = { shape = "box", min = [0.0, 0.0, 0.0], max = [0.03, 0.03, 0.15] }
settle = { kinetic_energy_per_particle = 1.0e-8, max_time = 0.2 }

[output]
snapshot_interval = 0.004
series_interval = 0.0004
probes = [1, 500]
checkpoint_interval = 0.002

[[wall]]
name = "floor"
material = "wall"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }

[[wall]]
name = "x0"
material = "wall"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [1.0, 0.0, 0.0] }

[[wall]]
name = "gate"
material = "wall"
shape = { type = "plane", point = [0.03, 0.0, 0.0], normal = [-1.0, 0.0, 0.0] }
remove_at = 0.0

[[wall]]
name = "x1"
material = "wall"
shape = { type = "plane", point = [0.09, 0.0, 0.0], normal = [-1.0, 0.0, 0.0] }

[[wall]]
name = "y0"
material = "wall"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 1.0, 0.0] }

[[wall]]
name = "y1"
material = "wall"
shape = { type = "plane", point = [0.0, 0.03, 0.0], normal = [0.0, -1.0, 0.0] }
"#;

/// Steps between checkpoints, and steps of the run, as the case says.
const EVERY: u64 = 500;
const STEPS: u64 = 6000;

fn demx() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_demx"));
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

fn run(args: &[&str]) -> Output {
    demx().args(args).output().expect("demx starts")
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "demx failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A small deterministic generator (splitmix64), enough to pick kill moments.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// A multiple of EVERY in [lo, hi].
    fn checkpoint(&mut self, lo: u64, hi: u64) -> u64 {
        let n = (hi - lo) / EVERY + 1;
        lo + EVERY * (self.next() % n)
    }
}

/// Waits until the run has written the checkpoint at `step` and is still going, waits a random
/// few milliseconds more, and kills it with SIGKILL.
fn kill_after(mut child: Child, dir: &Path, step: u64, rng: &mut Rng) {
    use std::os::unix::process::ExitStatusExt;
    let target = dir.join("checkpoints").join(checkpoint::file_name(step));
    let start = Instant::now();
    while !target.exists() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the run ended ({status}) before its checkpoint at step {step}");
        }
        assert!(start.elapsed() < Duration::from_secs(600), "no checkpoint");
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(rng.next() % 20));
    child.kill().unwrap();
    let status = child.wait().unwrap();
    assert_eq!(
        status.signal(),
        Some(9),
        "the run was not killed mid-way: {status}"
    );
}

/// Every file under `dir` (relative path, bytes), except the ones a resume legitimately
/// changes: the log, metrics.json (its `run` entry holds timings; compared separately) and the
/// checkpoints (they name the partial files of the process that wrote them).
fn files(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(root: &Path, at: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for e in std::fs::read_dir(at).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            if p.is_dir() {
                if rel != Path::new("checkpoints") {
                    walk(root, &p, out);
                }
            } else if rel != Path::new("run.log") && rel != Path::new("metrics.json") {
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// metrics.json without the `run` entry (wall times, speeds, where it resumed from).
fn metrics(dir: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join("metrics.json")).unwrap();
    let mut m: serde_json::Value = serde_json::from_str(&text).unwrap();
    let run = m.as_object_mut().unwrap().remove("run").unwrap();
    // The counters that are physics, not timing, must agree too.
    let builds = run["neighbour_builds"].clone();
    m["neighbour_builds"] = builds;
    m
}

#[test]
fn a_run_killed_twice_and_resumed_ends_bitwise_identical_to_the_uninterrupted_run() {
    let seed = std::env::var("DEMX_KILL_SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| {
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .unwrap()
                .as_nanos() as u64
        });
    println!("kill seed {seed} (replay with DEMX_KILL_SEED={seed})");
    let mut rng = Rng(seed);
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("bed.toml");
    std::fs::write(&case, BED).unwrap();
    let case = case.to_str().unwrap();
    let reference = tmp.path().join("reference");
    let resumed = tmp.path().join("resumed");
    let (r, s) = (reference.to_str().unwrap(), resumed.to_str().unwrap());

    ok(&run(&[
        "run",
        case,
        "--out",
        r,
        "--threads",
        "1",
        "--quiet",
    ]));

    let first = rng.checkpoint(EVERY, STEPS / 2);
    let second = rng.checkpoint(first + EVERY, STEPS - 2 * EVERY);
    println!("killed after the checkpoints at steps {first} and {second}");
    let child = demx()
        .args(["run", case, "--out", s, "--threads", "1", "--quiet"])
        .spawn()
        .unwrap();
    kill_after(child, &resumed, first, &mut rng);
    assert!(
        resumed.join(".demx.lock").exists(),
        "a killed run leaves its lock file (the next run takes it over)"
    );
    // Resumed on two threads (the result does not depend on the count), and killed again.
    let child = demx()
        .args(["run", case, "--resume", s, "--threads", "2", "--quiet"])
        .spawn()
        .unwrap();
    kill_after(child, &resumed, second, &mut rng);
    // The case is found from the checkpoint.
    ok(&run(&["run", "--resume", s, "--threads", "1", "--quiet"]));

    let log = std::fs::read_to_string(resumed.join("run.log")).unwrap();
    assert_eq!(log.matches("resuming from").count(), 2, "{log}");
    let (a, b) = (files(&reference), files(&resumed));
    let names = |v: &[(PathBuf, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "the run folders hold different files");
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{} differs after the resume", name.display());
    }
    assert!(b
        .iter()
        .any(|f| f.0.ends_with("snapshots/snap_000006000.h5")));
    assert!(b.iter().any(|f| f.0.ends_with("series/energy.csv")));
    assert_eq!(metrics(&reference), metrics(&resumed));
    let kept = checkpoint::list(&resumed.join("checkpoints")).unwrap();
    let steps: Vec<u64> = kept.iter().map(|k| k.0).collect();
    assert_eq!(
        steps,
        [STEPS - 2 * EVERY, STEPS - EVERY],
        "the newest two are kept"
    );
}

/// A case that needs no settling and checkpoints every 100 of its 400 steps.
const DROP: &str = r#"
version = 1
name = "checkpoint_drop"
[simulation]
duration = 4.0e-4
dt = 1.0e-6
gravity = [0.0, 0.0, -9.81]
[contact]
law = "linear"
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [
  { id = 1, radius = 0.002, position = [0.0, 0.0, 0.002], velocity = [0.0, 0.0, -0.5] },
  { id = 2, radius = 0.002, position = [0.0, 0.0, -0.0021], velocity = [0.0, 0.0, 0.5] },
]
[output]
checkpoint_interval = 1.0e-4
vtk = false
"#;

#[test]
fn a_resume_with_a_changed_case_is_refused_and_leaves_the_run_alone() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("drop.toml");
    std::fs::write(&case, DROP).unwrap();
    let dir = tmp.path().join("run");
    let (c, d) = (case.to_str().unwrap(), dir.to_str().unwrap());
    ok(&run(&["run", c, "--out", d, "--quiet"]));
    let before = files(&dir);
    let metrics_before = std::fs::read(dir.join("metrics.json")).unwrap();

    std::fs::write(&case, DROP.replace("friction = 0.5", "friction = 0.3")).unwrap();
    let line = DROP
        .lines()
        .position(|l| l.starts_with("friction"))
        .unwrap()
        + 1;
    for args in [vec!["run", c, "--resume", d], vec!["run", "--resume", d]] {
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("is not the case the run in"), "{err}");
        assert!(
            err.contains(&format!("differing from line {line}")),
            "{err}"
        );
        assert!(err.contains(&checkpoint::fingerprint(DROP)), "{err}");
    }
    assert!(
        before == files(&dir),
        "a refused resume changed the run folder"
    );
    assert_eq!(
        metrics_before,
        std::fs::read(dir.join("metrics.json")).unwrap()
    );

    // With the case put back, the resume goes through.
    std::fs::write(&case, DROP).unwrap();
    ok(&run(&["run", "--resume", d, "--quiet"]));
    assert!(before == files(&dir));
}

#[test]
fn a_resume_without_a_checkpoint_says_so() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("drop.toml");
    std::fs::write(&case, DROP.replace("checkpoint_interval = 1.0e-4", "")).unwrap();
    let dir = tmp.path().join("run");
    let (c, d) = (case.to_str().unwrap(), dir.to_str().unwrap());
    ok(&run(&["run", c, "--out", d, "--quiet"]));
    let out = run(&["run", c, "--resume", d]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("cannot resume") && err.contains("holds no checkpoint"),
        "{err}"
    );
    let out = run(&["run", "--resume", d]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("holds no checkpoint"));
}

/// The particles and springs of a state as bits (`==` would call -0.0 and 0.0 equal).
fn state_bits(s: &demx::io::checkpoint::SimState) -> Vec<u64> {
    let p = &s.particles;
    let mut v = vec![s.step, s.time.to_bits(), s.neighbour_builds];
    v.extend(&p.id);
    for a in [
        &p.pos,
        &p.vel,
        &p.omega,
        &p.force,
        &p.torque,
        &s.position_at_build,
    ] {
        v.extend(a.as_flattened().iter().map(|x| x.to_bits()));
    }
    for sp in &s.pair_springs {
        v.extend(sp.ids);
        v.extend(sp.shear.map(f64::to_bits));
    }
    for w in &s.wall_springs {
        v.extend([w.id, u64::from(w.wall), w.feature]);
        v.extend(w.shear.map(f64::to_bits));
    }
    v
}

/// The engine's own restore, for what the killed run above does not use: the seed's Euler
/// scheme, the Hertz law, and a rotating mesh wall (a drum mill with lifters, whose contacts
/// roll across edges and vertices). A simulation restored from another's state at step 1,500
/// steps on bitwise as the original does.
#[test]
fn a_restored_simulation_steps_on_bitwise_with_euler_hertz_and_a_rotating_mesh() {
    use demx::engine::native::Simulation;
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases");
    let mill = std::fs::read_to_string(dir.join("mill_quick.toml")).unwrap();
    let euler = mill.replace("[simulation]\n", "[simulation]\nintegrator = \"euler\"\n");
    let hertz = mill
        .replace("law = \"linear\"", "law = \"hertz\"")
        .replace(
            "density = 7800.0\n",
            "density = 7800.0\nyoungs_modulus = 1.0e8\npoisson_ratio = 0.3\n",
        )
        .replace("kn = 2.0e4\n", "");
    for (name, text) in [("linear", &mill), ("euler", &euler), ("hertz", &hertz)] {
        let case = demx::case::Case::from_str(&dir.join("mill_quick.toml"), text)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut a = Simulation::new(&case);
        a.prepare();
        for _ in 0..1500 {
            a.step();
        }
        let mut b = Simulation::new(&case);
        b.restore(&a.state()).unwrap();
        assert_eq!(state_bits(&a.state()), state_bits(&b.state()), "{name}");
        for _ in 0..1500 {
            a.step();
            b.step();
        }
        let (sa, sb) = (a.state(), b.state());
        assert!(!sa.wall_springs.is_empty(), "{name}: the drum is touched");
        assert!(!sa.pair_springs.is_empty(), "{name}: particles touch");
        assert_eq!(state_bits(&sa), state_bits(&sb), "{name}: the runs part");
    }
}

/// The run folder's case.toml is the run's: a resume puts back a hand-edited one (issue 17).
#[test]
fn a_resume_restores_a_hand_edited_case_toml() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("drop.toml");
    std::fs::write(&case, DROP).unwrap();
    let dir = tmp.path().join("run");
    let (c, d) = (case.to_str().unwrap(), dir.to_str().unwrap());
    ok(&run(&["run", c, "--out", d, "--quiet"]));
    std::fs::write(
        dir.join("case.toml"),
        DROP.replace("friction = 0.5", "friction = 0.3"),
    )
    .unwrap();
    ok(&run(&["run", "--resume", d, "--quiet"]));
    assert_eq!(
        std::fs::read_to_string(dir.join("case.toml")).unwrap(),
        DROP
    );
    assert_eq!(std::fs::read_to_string(dir.join("status")).unwrap(), "ok\n");
}
