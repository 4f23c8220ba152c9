//! Issue 3, "Injection": user text must never reach LIGGGHTS as a command. Case, material and wall
//! names are restricted by the case checks; a mesh's path is not, so a case whose STL file is
//! called `m&#${x};` + newline + `shell touch INJECTED` … must give a deck that never names that
//! path (demx copies the mesh as `wall_K.stl`). And the comments demx writes from user text
//! (names, derivations) must stay comments even when that text holds a newline or ends in `&`
//! (LIGGGHTS joins a line ending in `&` to the next one, comments included). Both are proven by
//! running LIGGGHTS and checking that the injected `shell touch` created nothing.

use crate::liggghts_common;

use demx::case::Case;
use demx::engine::liggghts::{self, deck};
use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;

const EVIL: &str = "m&#${x};\nshell touch INJECTED\nprint INJECTED &";

fn square() -> Vec<u8> {
    let a = 0.05;
    let p = |x: f64, y: f64| Vec3::new(x, y, 0.0);
    let tris = vec![
        [p(-a, -a), p(a, -a), p(a, a)],
        [p(-a, -a), p(a, a), p(-a, a)],
    ];
    let mut out = Vec::new();
    write_stl_ascii(&mut out, "square", &tris).unwrap();
    out
}

fn case_toml(mesh_file: &str) -> String {
    // TOML basic string: escape the backslash-free text's quotes, `$` and `#` are literal.
    let quoted = mesh_file
        .replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n");
    format!(
        r#"
version = 1
name = "injection"
[simulation]
duration = 2.0e-4
dt = 1.0e-6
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
materials = ["glass", "steel"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0051], velocity = [0.0, 0.0, -1.0] }}]
[[wall]]
name = "floor"
material = "steel"
shape = {{ type = "mesh", file = "{quoted}" }}
[output]
vtk = false
hdf5 = false
"#
    )
}

#[test]
fn comments_neutralise_newlines_and_trailing_ampersands() {
    let c = deck::comment(EVIL);
    assert!(!c.contains('\n') && !c.contains('&'), "{c:?}");
}

#[test]
fn a_mesh_path_with_liggghts_syntax_never_reaches_the_deck() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join(EVIL), square()).unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, case_toml(EVIL)).unwrap();
    let case = match Case::load(&path) {
        Ok(c) => c,
        // Rejecting such a path with a clear error would satisfy the issue as well.
        Err(e) => {
            println!("rejected at load: {e}");
            return;
        }
    };
    let d = deck::generate(&case).unwrap();
    for (name, bytes) in &d.files {
        assert!(
            name.chars()
                .all(|c| c.is_ascii_alphanumeric() || "._".contains(c)),
            "unsafe file name {name:?}"
        );
        let text = String::from_utf8_lossy(bytes);
        assert!(
            !text.contains("INJECTED") && !text.contains("${x}"),
            "{name} carries the path:\n{text}"
        );
    }
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    let run = tempfile::tempdir().unwrap();
    liggghts::generate(&case, run.path()).unwrap();
    liggghts::Runner::default()
        .run(run.path(), deck::DECK, None)
        .unwrap();
    assert!(
        !run.path().join("INJECTED").exists(),
        "an injected command ran"
    );
    let log = std::fs::read_to_string(run.path().join(liggghts::runner::LOG)).unwrap();
    assert!(
        log.contains("Loop time"),
        "the deck did not run to the end:\n{log}"
    );
}

#[test]
fn liggghts_reads_demx_comments_as_comments() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    let run = tempfile::tempdir().unwrap();
    // A deck of nothing but a comment of the hostile text and one harmless command after it.
    let text = format!("# {}\nprint DECK_END\n", deck::comment(EVIL));
    std::fs::write(run.path().join("in.test"), text).unwrap();
    liggghts::Runner::default()
        .run(run.path(), "in.test", None)
        .unwrap();
    assert!(
        !run.path().join("INJECTED").exists(),
        "an injected command ran"
    );
    let log = std::fs::read_to_string(run.path().join(liggghts::runner::LOG)).unwrap();
    assert!(
        log.contains("DECK_END"),
        "the command after the comment was swallowed:\n{log}"
    );
    assert!(
        !log.lines().any(|l| l.trim() == "INJECTED"),
        "an injected print ran:\n{log}"
    );
    // The control: the raw text as a comment does run the injected command, so the test can fail.
    let raw = tempfile::tempdir().unwrap();
    std::fs::write(
        raw.path().join("in.test"),
        format!("# {EVIL}\nprint DECK_END\n"),
    )
    .unwrap();
    let _ = liggghts::Runner::default().run(raw.path(), "in.test", None);
    assert!(
        raw.path().join("INJECTED").exists(),
        "control: the raw text should have injected"
    );
}

#[test]
fn a_missing_binary_names_the_debian_package() {
    let run = tempfile::tempdir().unwrap();
    let r = liggghts::Runner {
        binary: "/nonexistent/liggghts".into(),
        ..Default::default()
    };
    let e = r.run(run.path(), deck::DECK, None).unwrap_err().to_string();
    assert!(e.contains("apt-get install liggghts"), "{e}");
}
