//! Helpers of the LIGGGHTS tests: run a case given as TOML text in LIGGGHTS through demx's deck,
//! and skip (with the reason printed) where `liggghts` is not installed.
#![allow(dead_code)]

use demx::case::Case;
use demx::engine::liggghts::{self, runner};
use demx::metrics::impact::{self, ImpactMetrics};
use demx::run_folder::RunFolder;
use demx::trajectory::Trajectory;

/// Whether the real `liggghts` can run here. When not, the test fails where `DEMX_REQUIRE_ENGINES=1`
/// (CI) and is skipped with the reason printed otherwise ([`crate::common::engine_missing`]).
pub fn liggghts_or_skip() -> bool {
    if runner::available() {
        true
    } else {
        crate::common::engine_missing("liggghts");
        false
    }
}

/// A finished LIGGGHTS run.
pub struct LRun {
    pub case: Case,
    pub traj: Trajectory,
    pub dir: tempfile::TempDir,
}

impl LRun {
    /// The impact metrics of the case's `[analysis]`.
    pub fn impact(&self) -> ImpactMetrics {
        impact::measure_case(&self.case, &self.traj)
            .expect("impact metrics")
            .expect("the case has an impact analysis")
    }
}

/// Runs a case given as TOML text in LIGGGHTS, with extra files (name, bytes) beside it.
pub fn run_liggghts(toml: &str, files: &[(&str, Vec<u8>)]) -> LRun {
    std::env::set_var("DEMX_QUIET", "1");
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let path = dir.path().join("case.toml");
    std::fs::write(&path, toml).unwrap();
    let case = Case::load(&path).unwrap_or_else(|e| panic!("case does not load: {e}"));
    let folder = RunFolder::create(&dir.path().join("run"), true).unwrap();
    let (traj, _) = liggghts::run(&case, &folder, &liggghts::Runner::default())
        .unwrap_or_else(|e| panic!("LIGGGHTS run failed: {e}"));
    drop(folder);
    LRun { case, traj, dir }
}
