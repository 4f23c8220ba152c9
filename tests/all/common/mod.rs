//! Helpers shared by the verification tests: run a case given as TOML text natively.
#![allow(dead_code)]

use std::path::{Path, PathBuf};

use demx::case::Case;
use demx::engine::native;
use demx::metrics::impact::{self, ImpactMetrics};
use demx::run_folder::RunFolder;
use demx::trajectory::Trajectory;

/// A finished native run.
pub struct Run {
    pub case: Case,
    pub traj: Trajectory,
    pub dir: tempfile::TempDir,
}

impl Run {
    /// The impact metrics of the case's `[analysis]`.
    pub fn impact(&self) -> ImpactMetrics {
        impact::measure_case(&self.case, &self.traj)
            .expect("impact metrics")
            .expect("the case has an impact analysis")
    }
}

/// Loads a case from TOML text as if it were the file `dir/case.toml` (relative paths in the case
/// resolve against `dir`).
pub fn load_in(dir: &Path, toml: &str) -> demx::Result<Case> {
    let path = dir.join("case.toml");
    std::fs::write(&path, toml).unwrap();
    Case::load(&path)
}

/// Runs a case given as TOML text natively on `threads` threads, in a fresh temporary folder.
pub fn run_toml(toml: &str, threads: usize) -> Run {
    run_toml_with(toml, threads, &[])
}

/// As [`run_toml`], with extra files (name, bytes) written beside the case first (meshes,
/// packings).
pub fn run_toml_with(toml: &str, threads: usize, files: &[(&str, Vec<u8>)]) -> Run {
    std::env::set_var("DEMX_QUIET", "1");
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let case = load_in(dir.path(), toml).unwrap_or_else(|e| panic!("case does not load: {e}"));
    let folder = RunFolder::create(&dir.path().join("run"), true).unwrap();
    let (traj, _) =
        native::run(&case, &folder, threads).unwrap_or_else(|e| panic!("run failed: {e}"));
    drop(folder);
    Run { case, traj, dir }
}

/// Where tests leave curves and plots for people to look at: target/verification/NAME.
pub fn artefact_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("target/verification")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Relative difference |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// `text` with `from` replaced by `to`; `from` must occur exactly once (a case edited for a
/// test must change what was meant, not something else that looks the same).
pub fn edit(text: &str, from: &str, to: &str) -> String {
    assert_eq!(
        text.matches(from).count(),
        1,
        "`{from}` is not once in the case"
    );
    text.replacen(from, to, 1)
}

/// What a cross-code test does when its engine is not installed: with `DEMX_REQUIRE_ENGINES=1`
/// (which `.ci/run` sets) it fails, so that a missing engine is never counted as a pass;
/// otherwise it prints why it is skipped and the caller returns early.
pub fn engine_missing(engine: &str) {
    let why = format!("{engine} not installed (apt-get install {engine})");
    if std::env::var("DEMX_REQUIRE_ENGINES").is_ok_and(|v| v == "1") {
        panic!("DEMX_REQUIRE_ENGINES=1 and {why}");
    }
    eprintln!("SKIPPED: {why}");
}

/// The `dt_fraction` (Δt/t_c) of the restitution tests that run an external code. Below e = 0.5
/// it is t_c/20000: there the dashpot's jump of η v at the end of a contact can still leave an
/// error above 1e-3 at t_c/5000 (a sphere on a plane at e = 0.1). From e = 0.5 up the jump is smaller and t_c/5000 leaves less
/// than 2e-4, a fifth of the tests' 1e-3, at four times fewer steps. Both are asserted by
/// `restitution_linear::time_step_of_the_cross_code_restitution_tests`.
pub fn impact_dt_fraction(e: f64) -> f64 {
    if e < 0.5 {
        5.0e-5
    } else {
        2.0e-4
    }
}

/// The largest difference in velocity (m/s), spin (rad/s) and position (m) between two frames of
/// the same particles.
fn frame_gap(a: &demx::io::frame::Frame, b: &demx::io::frame::Frame) -> [f64; 3] {
    assert_eq!(a.id, b.id, "the same particles in both frames");
    let far = |x: &[[f64; 3]], y: &[[f64; 3]]| {
        x.iter()
            .zip(y)
            .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max)
    };
    [
        far(&a.velocity, &b.velocity),
        far(&a.spin, &b.spin),
        far(&a.position, &b.position),
    ]
}

/// The fastest particle of a trajectory's last frame, m/s (a comparison of beds that follow each
/// other must not be one of particles at rest).
pub fn fastest_at_end(traj: &demx::trajectory::Trajectory) -> f64 {
    let last = traj.frames.last().expect("frames");
    last.velocity
        .iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .fold(0.0, f64::max)
}

/// Asserts that `other` (named `who`) follows `native` particle by particle: at least
/// `min_frames` frames at common steps, and in each every particle's velocity within 1e-9 m/s,
/// spin within 1e-6 rad/s and position within 1e-12 m (what differs is the order of sums).
pub fn assert_follows(
    native: &demx::trajectory::Trajectory,
    other: &demx::trajectory::Trajectory,
    who: &str,
    min_frames: usize,
) {
    let pairs: Vec<_> = native
        .frames
        .iter()
        .filter_map(|a| {
            other
                .frames
                .iter()
                .find(|b| b.step == a.step)
                .map(|b| (a, b))
        })
        .collect();
    assert!(
        pairs.len() >= min_frames,
        "{who}: {} frames at common steps",
        pairs.len()
    );
    for (a, b) in pairs {
        let [dv, dw, dx] = frame_gap(a, b);
        println!(
            "{who}, step {}: largest gap |Δv| {dv:.2e} m/s, |Δω| {dw:.2e} rad/s, |Δx| {dx:.2e} m",
            a.step
        );
        assert!(
            dv < 1e-9 && dw < 1e-6 && dx < 1e-12,
            "{who}, step {}: native and it part: |Δv| {dv:e} m/s, |Δω| {dw:e} rad/s, |Δx| {dx:e} m",
            a.step
        );
    }
}
