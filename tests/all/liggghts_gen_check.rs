//! Issue 3 item 6: `liggghts_inputs/` holds the generated deck of every case in
//! `verification/cases/` (or `UNSUPPORTED.txt` with the reason LIGGGHTS cannot express it), and
//! this test (the same check as `demx gen --check`) fails when a committed file differs from what
//! the generator writes now. Regenerate with `demx gen --update`.

use std::path::Path;

#[test]
fn committed_liggghts_inputs_match_the_generator() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let diffs = demx::engine::liggghts::check_inputs(
        &root.join("verification/cases"),
        &root.join("liggghts_inputs"),
    )
    .unwrap();
    assert!(
        diffs.is_empty(),
        "liggghts_inputs/ is stale (run `demx gen --update`):\n{}",
        diffs.join("\n")
    );
}
