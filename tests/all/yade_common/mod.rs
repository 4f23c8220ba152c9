//! Helpers of the YADE tests: run a case given as TOML text in YADE through demx's script, and
//! skip (with the reason printed) where `yade` is not installed.
#![allow(dead_code)]

use demx::case::Case;
use demx::engine::yade::{self, runner};
use demx::metrics::impact::{self, ImpactMetrics};
use demx::run_folder::RunFolder;
use demx::trajectory::Trajectory;

/// Whether the real `yade` can run here. When not, the test fails where `DEMX_REQUIRE_ENGINES=1`
/// (CI) and is skipped with the reason printed otherwise ([`crate::common::engine_missing`]).
pub fn yade_or_skip() -> bool {
    if runner::available() {
        true
    } else {
        crate::common::engine_missing("yade");
        false
    }
}

/// A finished YADE run.
pub struct YRun {
    pub case: Case,
    pub traj: Trajectory,
    /// What the runner said about the run (caveats, why it is not comparable).
    pub report: yade::RunReport,
    pub dir: tempfile::TempDir,
}

impl YRun {
    /// The impact metrics of the case's `[analysis]`.
    pub fn impact(&self) -> ImpactMetrics {
        impact::measure_case(&self.case, &self.traj)
            .expect("impact metrics")
            .expect("the case has an impact analysis")
    }
}

/// Runs a case given as TOML text in YADE, with extra files (name, bytes) beside it.
pub fn run_yade(toml: &str, files: &[(&str, Vec<u8>)]) -> YRun {
    std::env::set_var("DEMX_QUIET", "1");
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes) in files {
        std::fs::write(dir.path().join(name), bytes).unwrap();
    }
    let path = dir.path().join("case.toml");
    std::fs::write(&path, toml).unwrap();
    let case = Case::load(&path).unwrap_or_else(|e| panic!("case does not load: {e}"));
    let folder = RunFolder::create(&dir.path().join("run"), true).unwrap();
    let (traj, report) = yade::run(&case, &folder, &yade::Runner::default())
        .unwrap_or_else(|e| panic!("YADE run failed: {e}"));
    drop(folder);
    YRun {
        case,
        traj,
        report,
        dir,
    }
}
