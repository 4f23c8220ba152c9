//! Guards during a run (issue 9.2): each case below is crafted to trip one guard; the run must
//! stop with exit code 1 and a message naming the particle, the step, the time and the likely
//! cause, keep what it had written, and keep the last good state as
//! `snapshots/last_good_STEP.h5`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use demx::io::snapshot::read_snapshot;

/// Materials and a linear interaction with stiffness `kn` and restitution `e`.
fn head(name: &str, sim: &str, kn: f64, e: f64) -> String {
    format!(
        r#"
version = 1
name = "{name}"
[simulation]
{sim}
[contact]
law = "linear"
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = {kn:e}
restitution = {e}
"#
    )
}

fn plane(name: &str, point: [f64; 3], normal: [f64; 3]) -> String {
    format!(
        "[[wall]]\nname = \"{name}\"\nmaterial = \"glass\"\nshape = {{ type = \"plane\", point = \
         {point:?}, normal = {normal:?} }}\n"
    )
}

fn sphere(id: u64, z: f64, vz: f64) -> String {
    format!(
        "{{ id = {id}, radius = 0.002, position = [0.0, 0.0, {z:e}], velocity = [0.0, 0.0, {vz:e}] }}"
    )
}

fn spheres(list: &[String]) -> String {
    format!(
        "[[particles]]\nkind = \"list\"\nmaterial = \"glass\"\nspheres = [{}]\n",
        list.join(", ")
    )
}

/// A stopped run: its folder, exit code and message.
struct Stopped {
    _tmp: tempfile::TempDir,
    dir: PathBuf,
    code: Option<i32>,
    message: String,
}

fn run(toml: &str, extra: &[&str]) -> Stopped {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("case.toml");
    std::fs::write(&case, toml).unwrap();
    let dir = tmp.path().join("run");
    let out: Output = Command::new(env!("CARGO_BIN_EXE_demx"))
        .args([
            "run",
            case.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ])
        .args(["--quiet", "--threads", "1"])
        .args(extra)
        .output()
        .unwrap();
    Stopped {
        _tmp: tmp,
        dir,
        code: out.status.code(),
        message: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

impl Stopped {
    /// The run failed (exit 1) with a message holding every one of `parts`, which the log
    /// keeps too; the last good state was kept and reads back; nothing written was lost.
    fn check(&self, parts: &[&str]) -> demx::io::frame::Frame {
        assert_eq!(self.code, Some(1), "{}", self.message);
        for p in parts {
            assert!(self.message.contains(p), "no {p:?} in: {}", self.message);
        }
        let log = std::fs::read_to_string(self.dir.join("run.log")).unwrap();
        assert!(log.contains(parts[0]), "the log lacks the message: {log}");
        let snaps = self.dir.join("snapshots");
        let kept: Vec<PathBuf> = std::fs::read_dir(&snaps)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| name(p).starts_with("last_good_"))
            .collect();
        assert_eq!(kept.len(), 1, "one last good state");
        assert!(self.message.contains(&kept[0].display().to_string()));
        // What the run had written is there under its final names.
        assert!(snaps.join("snap_000000000.h5").exists());
        assert!(self.dir.join("series/energy.csv").exists());
        assert!(self.dir.join("vtk/particles.pvd").exists());
        assert!(!self.dir.join("metrics.json").exists());
        read_snapshot(&kept[0]).unwrap()
    }
}

fn name(p: &Path) -> String {
    p.file_name().unwrap().to_string_lossy().into_owned()
}

/// The step the message names.
fn step_of(message: &str) -> u64 {
    let at = message.find("at step ").expect("a step") + "at step ".len();
    message[at..]
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn a_time_step_ten_times_the_collision_time_stops_at_the_first_deep_overlap() {
    // Two spheres closing at 1 m/s; with dt = 10 t_c (t_c = 2.03e-4 s) the first step in
    // contact overlaps them by half a radius.
    let toml = head(
        "guard_large_dt",
        "duration = 0.2\ndt = 2.0e-3\nallow_large_dt = true",
        1.0e4,
        0.5,
    ) + &spheres(&[sphere(1, 0.0025, -0.5), sphere(2, -0.0025, 0.5)]);
    let r = run(&toml, &[]);
    let good = r.check(&[
        "overlap by 50.00 % of the smaller radius at step 1 (t = 2e-3 s)",
        "(t = ",
        "more than the 25.00 % allowed",
        "the time step is too large for the stiffness",
        "= t_c/0.1",
    ]);
    assert!(r.message.contains("particles 1 and 2") || r.message.contains("particles 2 and 1"));
    assert!(good.step < step_of(&r.message));
}

#[test]
fn a_contact_too_soft_for_the_impact_overlaps_beyond_the_limit() {
    // δ_max ≈ v √(m/k) = 0.8 mm, 40 % of the radius, at a time step of t_c/50.
    let toml = head(
        "guard_soft",
        "duration = 0.02\ndt_fraction = 0.02",
        131.0,
        0.9,
    ) + &spheres(&[sphere(1, 0.0021, -1.0)])
        + &plane("floor", [0.0; 3], [0.0, 0.0, 1.0]);
    let r = run(&toml, &[]);
    r.check(&[
        "particle 1 overlaps wall \"floor\" by",
        "at step",
        "the stiffness is too low for the load or the impact speed",
        "not the time step (dt = 5.0274e-5 s = t_c/50.000",
    ]);
    // The limit is the user's: half the radius lets the same run finish.
    let r = run(&toml, &["--max-overlap", "0.5"]);
    assert_eq!(r.code, Some(0), "{}", r.message);
}

#[test]
fn a_particle_shot_out_of_an_open_box_leaves_the_domain() {
    // Pressed 5 % of its radius into the floor of a box open at the top, a sphere is shot up at
    // about 3 m/s and leaves the box (2 cm across, so the domain reaches 4 cm above it).
    let walls = plane("floor", [0.0; 3], [0.0, 0.0, 1.0])
        + &plane("x0", [-0.01, 0.0, 0.0], [1.0, 0.0, 0.0])
        + &plane("x1", [0.01, 0.0, 0.0], [-1.0, 0.0, 0.0])
        + &plane("y0", [0.0, -0.01, 0.0], [0.0, 1.0, 0.0])
        + &plane("y1", [0.0, 0.01, 0.0], [0.0, -1.0, 0.0]);
    let toml = head(
        "guard_escape",
        "duration = 0.1\ndt_fraction = 0.05\nmax_initial_overlap = 0.06",
        1.0e5,
        1.0,
    ) + &spheres(&[sphere(1, 0.0019, 0.0)])
        + &walls;
    let r = run(&toml, &[]);
    r.check(&[
        "particle 1 left the domain at step",
        "(t = ",
        "its centre is at",
        "a particle escaping the walls (an open side",
        "not the time step (dt = 4.5465e-6 s = t_c/20.000",
    ]);
}

#[test]
fn kinetic_energy_growing_without_a_source_stops_the_run() {
    // With dt ≈ 7 t_c the first step into the floor overlaps the sphere by a quarter of its
    // radius and the closing half kick throws it back at 60 m/s: 15,000 times the energy it came
    // with. The overlap guard is relaxed, so the energy guard is the one that sees it.
    let toml = head(
        "guard_energy",
        "duration = 0.02\ndt = 2.0e-3\nallow_large_dt = true",
        1.0e4,
        1.0,
    ) + &spheres(&[sphere(1, 0.0025, -0.5)])
        + &plane("floor", [0.0; 3], [0.0, 0.0, 1.0])
        + "[output]\nseries_interval = 0.0\n";
    let r = run(&toml, &["--max-overlap", "100"]);
    r.check(&[
        "the kinetic energy, ",
        "at step 1 (t = 2e-3 s)",
        "exceeds 10 × the energy the particles can have been given",
        "the fastest particle is 1, at 5.9",
        "the time step is too large for the stiffness",
    ]);
}

#[test]
fn a_non_finite_force_is_named_with_its_particle() {
    // Two spheres at the same centre have no contact normal: the force is NaN from the start.
    let toml = head(
        "guard_nan",
        "duration = 0.001\ndt_fraction = 0.05\nmax_initial_overlap = 3.0",
        1.0e4,
        0.5,
    ) + &spheres(&[sphere(1, 0.0, 0.0), sphere(2, 0.0, 0.0)]);
    let r = run(&toml, &["--max-overlap", "10"]);
    assert_eq!(r.code, Some(1), "{}", r.message);
    for part in [
        "has a non-finite force at step 0 (t = 0e0 s)",
        "such as two particles at one centre",
    ] {
        assert!(r.message.contains(part), "no {part:?} in {}", r.message);
    }
    assert!(r.message.contains("particle 1 ") || r.message.contains("particle 2 "));
    let kept = r.dir.join("snapshots/last_good_000000000.h5");
    let good = read_snapshot(&kept).unwrap();
    assert!(good.position.iter().flatten().all(|x| x.is_finite()));
}

// The run folder holds one run's outputs (issue 17, item 1), and the options that would run away
// are refused (items 6 and 8).

/// `demx ARGS`: exit code and stderr.
fn demx_in(dir: &Path, args: &[&str]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_demx"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Every file under `dir`, relative, sorted.
fn tree(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, at: &Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(at).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(root, &p, out);
            } else {
                out.push(p.strip_prefix(root).unwrap().to_string_lossy().into_owned());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// A sphere bouncing on a plane for 200 steps, a snapshot every `every` s (0: first and last).
fn bounce(every: f64) -> String {
    head("bounce", "duration = 2.0e-3\ndt = 1.0e-5", 1.0e4, 0.5)
        + &spheres(&[sphere(1, 0.0021, -0.5)])
        + &plane("floor", [0.0; 3], [0.0, 0.0, 1.0])
        + &format!("[output]\nsnapshot_interval = {every:e}\n")
}

#[test]
fn a_rerun_into_a_run_folder_keeps_nothing_of_the_earlier_run() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let write = |name: &str, text: &str| std::fs::write(t.join(name), text).unwrap();
    write("many.toml", &bounce(1.0e-4));
    write("few.toml", &bounce(0.0));
    let tripping = head(
        "guard_large_dt",
        "duration = 0.2\ndt = 2.0e-3\nallow_large_dt = true",
        1.0e4,
        0.5,
    ) + &spheres(&[sphere(1, 0.0025, -0.5), sphere(2, -0.0025, 0.5)]);
    write("trip.toml", &tripping);
    write(
        "bad.toml",
        &bounce(0.0).replace("restitution = 0.5", "restitution = 1.5"),
    );
    let run = t.join("run");
    let args =
        |case: &str| ["run", case, "--out", "run", "--quiet", "--threads", "1"].map(String::from);
    let go = |case: &str| {
        let a = args(case);
        demx_in(t, &a.iter().map(String::as_str).collect::<Vec<_>>())
    };

    let (code, err) = go("many.toml");
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(std::fs::read_to_string(run.join("status")).unwrap(), "ok\n");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("metrics.json")).unwrap()).unwrap();
    assert_eq!(m["status"], "ok");
    let many = tree(&run)
        .iter()
        .filter(|f| f.starts_with("snapshots/"))
        .count();
    assert!(many > 10, "{many} snapshots");

    // Fewer snapshots: only the new run's two.
    let (code, err) = go("few.toml");
    assert_eq!(code, Some(0), "{err}");
    let snaps: Vec<String> = tree(&run)
        .into_iter()
        .filter(|f| f.starts_with("snapshots/"))
        .collect();
    assert_eq!(
        snaps,
        ["snapshots/snap_000000000.h5", "snapshots/snap_000000200.h5"]
    );

    // A failed run: its own files, a status that says so, no metrics.
    let (code, err) = go("trip.toml");
    assert_eq!(code, Some(1), "{err}");
    let files = tree(&run);
    assert!(
        !files
            .iter()
            .any(|f| f == "metrics.json" || f.starts_with("walls/")),
        "{files:?}"
    );
    assert!(
        !files.iter().any(|f| f.ends_with("000000200.h5")),
        "{files:?}"
    );
    let status = std::fs::read_to_string(run.join("status")).unwrap();
    assert!(status.starts_with("failed: particles"), "{status}");
    assert_eq!(
        std::fs::read_to_string(run.join("case.toml")).unwrap(),
        tripping
    );

    // Bad input: the folder then holds only run.log, with the error.
    let (code, err) = go("bad.toml");
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(tree(&run), ["run.log"]);

    // A folder demx did not write is refused and left alone; so is a file.
    std::fs::create_dir(t.join("mine")).unwrap();
    write("mine/notes.txt", "mine");
    let (code, err) = demx_in(t, &["run", "few.toml", "--out", "mine", "--quiet"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("mine: --out: is not empty and is not a demx run folder"),
        "{err}"
    );
    assert_eq!(tree(&t.join("mine")), ["notes.txt"]);
    for verb in [vec!["run", "few.toml"], vec!["gen", "liggghts", "few.toml"]] {
        let mut a = verb.clone();
        a.extend(["--out", "few.toml"]);
        let (code, err) = demx_in(t, &a);
        assert_eq!(code, Some(2), "{verb:?}: {err}");
        assert!(
            err.contains("few.toml: --out: exists and is not a folder"),
            "{verb:?}: {err}"
        );
    }
}

#[test]
fn an_impact_that_never_happens_fails_with_the_reason() {
    let tmp = tempfile::tempdir().unwrap();
    let toml = bounce(0.0).replace(
        "velocity = [0.0, 0.0, -5e-1]",
        "velocity = [0.0, 0.0, 5e-1]",
    ) + "[analysis]\nkind = \"impact\"\nparticle = 1\nwall = \"floor\"\n";
    assert!(toml.contains("5e-1]"), "{toml}");
    std::fs::write(tmp.path().join("away.toml"), toml).unwrap();
    let (code, err) = demx_in(tmp.path(), &["run", "away.toml", "--out", "run", "--quiet"]);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("no impact to measure"), "{err}");
    let run = tmp.path().join("run");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("metrics.json")).unwrap()).unwrap();
    assert!(
        m["status"]
            .as_str()
            .unwrap()
            .starts_with("failed: no impact"),
        "{m}"
    );
    let status = std::fs::read_to_string(run.join("status")).unwrap();
    assert!(status.starts_with("failed: no impact"), "{status}");
}

#[test]
fn quiet_prints_nothing_and_runaway_options_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    // 20,000 steps: enough for the progress lines a run prints off a terminal.
    std::fs::write(
        tmp.path().join("long.toml"),
        bounce(0.0).replace("duration = 2.0e-3", "duration = 0.2"),
    )
    .unwrap();
    let (code, err) = demx_in(tmp.path(), &["run", "long.toml", "--out", "run", "--quiet"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(err, "", "--quiet printed");
    for (args, expect) in [
        (
            vec!["--threads", "100000"],
            "demx: --threads: 100000 is more than 4 × the",
        ),
        (
            vec!["--np", "2"],
            "demx: --np: MPI ranks are for --engine liggghts",
        ),
        (vec!["--max-overlap=-1"], "demx: --max-overlap: must be > 0"),
    ] {
        let mut a = vec!["run", "long.toml", "--out", "run2"];
        a.extend(&args);
        let (code, err) = demx_in(tmp.path(), &a);
        assert_eq!(code, Some(2), "{args:?}: {err}");
        assert!(err.starts_with(expect), "{args:?}: {err}");
    }
}
