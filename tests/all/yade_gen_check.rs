//! Issue 4 item 5: `yade_scripts/` holds the generated script (and data, STL) of every case in
//! `verification/cases/`, or `NOT_COMPARABLE.txt` with the reason YADE cannot express it; this
//! test (the same check as `demx gen --check`) fails when a committed file differs from what the
//! generator writes now. Regenerate with `demx gen --update`.

use std::path::Path;

#[test]
fn committed_yade_scripts_match_the_generator() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let diffs = demx::engine::yade::check_inputs(
        &root.join("verification/cases"),
        &root.join("yade_scripts"),
    )
    .unwrap();
    assert!(
        diffs.is_empty(),
        "yade_scripts/ is stale (run `demx gen --update`):\n{}",
        diffs.join("\n")
    );
}
