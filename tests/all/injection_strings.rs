//! Every string of a case that could reach a LIGGGHTS deck or a YADE script, given text that is
//! a command in both languages (issue 9.4). `liggghts_injection.rs` and `yade_injection.rs` run
//! the codes on a hostile mesh path; this file goes through each string field of the case
//! instead — the case's name and description, a material's name, a wall's name, a mesh path, a
//! packing path — without needing either code. Each must be refused at load with the key named
//! (names: they name files and appear in decks), or give a deck and a script in which the text
//! appears nowhere but in comments (LIGGGHTS: after `#`; YADE: after `#`, or as data in
//! `case.json`, which the script reads with `json.load`), and only files with plain names.
//! Cost: well under a second.

use std::path::Path;

use demx::case::Case;
use demx::engine::{liggghts, yade};
use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;

/// A command in LIGGGHTS (a new line, a line joined by `&`, a variable) and in Python (closing a
/// string literal), with no `/`, so that it can also be a file name.
const EVIL: &str =
    "x');import os;os.system('touch INJECTED');('&#${x};\nshell touch INJECTED\nprint INJECTED &";

/// What must not appear outside a comment.
const MARKERS: [&str; 3] = ["INJECTED", "${x}", "os.system"];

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

/// A TOML basic string holding `s`.
fn quoted(s: &str) -> String {
    format!(
        "\"{}\"",
        s.replace('\\', "\\\\")
            .replace('"', "\\\"")
            .replace('\n', "\\n")
    )
}

/// A sphere dropped on a mesh floor, clipped linear law (both writers take it); `{NAME}`,
/// `{DESCRIPTION}`, `{GLASS}`, `{FLOOR}`, `{MESH}` and `{PARTICLES}` are filled in.
const CASE: &str = r#"
version = 1
name = {NAME}
description = {DESCRIPTION}

[simulation]
duration = 2.0e-4
dt = 1.0e-6

[contact]
law = "linear"
attraction = false
coulomb_limit = "spring"
lever_arm = "overlap_midpoint"

[[material]]
name = {GLASS}
density = 2500.0

[[material]]
name = "steel"
density = 7800.0

[[interaction]]
materials = [{GLASS}, "steel"]
friction = 0.5
kn = 1.0e4
restitution = 0.5

{PARTICLES}

[[wall]]
name = {FLOOR}
material = "steel"
shape = { type = "mesh", file = {MESH} }

[analysis]
kind = "impact"
particle = 1
wall = {FLOOR}
"#;

/// The case with `field` set to [`EVIL`] (the others plain), in `dir`, with its mesh and
/// packing files written under the names it gives them.
fn case_with(dir: &Path, field: &str) -> demx::Result<Case> {
    let v = |f: &str, plain: &str| {
        if f == field {
            EVIL.to_string()
        } else {
            plain.to_string()
        }
    };
    let (name, description, glass, floor, mesh, packing) = (
        v("name", "injection"),
        v("description", "hostile text"),
        v("material", "glass"),
        v("wall", "floor"),
        v("mesh", "square.stl"),
        v("packing", "pack.csv"),
    );
    std::fs::write(dir.join(&mesh), square()).unwrap();
    std::fs::write(
        dir.join(&packing),
        "id,radius,x,y,z,vx,vy,vz,wx,wy,wz\n1,0.005,0,0,0.0051,0,0,-1,0,0,0\n",
    )
    .unwrap();
    let particles = if field == "packing" {
        format!(
            "[[particles]]\nkind = \"file\"\nmaterial = {}\npath = {}",
            quoted(&glass),
            quoted(&packing)
        )
    } else {
        format!(
            "[[particles]]\nkind = \"list\"\nmaterial = {}\nspheres = [{{ id = 1, radius = 0.005, \
             position = [0.0, 0.0, 0.0051], velocity = [0.0, 0.0, -1.0] }}]",
            quoted(&glass)
        )
    };
    let text = CASE
        .replace("{NAME}", &quoted(&name))
        .replace("{DESCRIPTION}", &quoted(&description))
        .replace("{GLASS}", &quoted(&glass))
        .replace("{FLOOR}", &quoted(&floor))
        .replace("{MESH}", &quoted(&mesh))
        .replace("{PARTICLES}", &particles);
    let path = dir.join("case.toml");
    std::fs::write(&path, text).unwrap();
    Case::load(&path)
}

/// The text of a file with its comments (from `#` on) removed, line by line: what a parser acts
/// on. (Cutting at a `#` inside a string literal can only hide less than it should, never more:
/// a marker it keeps is a marker outside a comment.)
fn code(text: &str) -> String {
    text.lines()
        .map(|l| l.split('#').next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

fn plain_file_name(name: &str) -> bool {
    name.chars()
        .all(|c| c.is_ascii_alphanumeric() || "._".contains(c))
}

fn assert_clean(what: &str, files: &[(String, Vec<u8>)]) {
    for (name, bytes) in files {
        assert!(plain_file_name(name), "{what}: unsafe file name {name:?}");
        let text = String::from_utf8_lossy(bytes);
        if name.ends_with(".json") {
            // Data: it must be JSON (which nothing executes), whatever strings it holds.
            serde_json::from_str::<serde_json::Value>(&text)
                .unwrap_or_else(|e| panic!("{what}: {name} is not JSON: {e}"));
            continue;
        }
        let c = code(&text);
        for m in MARKERS {
            assert!(
                !c.contains(m),
                "{what}: {name} holds {m:?} outside a comment:\n{text}"
            );
        }
    }
}

#[test]
fn names_with_command_syntax_are_refused_with_their_key() {
    for (field, key) in [
        ("name", "name"),
        ("material", "material[0].name"),
        ("wall", "wall[0].name"),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let e = case_with(dir.path(), field)
            .err()
            .unwrap_or_else(|| panic!("{field}: a name holding {EVIL:?} was accepted"))
            .to_string();
        assert!(e.contains(&format!(": {key}: ")), "{field}: {e}");
        // Too long (EVIL is 86 characters) or, cut to 64, holding what names may not.
        assert!(e.contains("must be 1 to 64 characters"), "{field}: {e}");
        let short: String = EVIL.chars().take(64).collect();
        let text = std::fs::read_to_string(dir.path().join("case.toml"))
            .unwrap()
            .replace(&quoted(EVIL), &quoted(&short));
        std::fs::write(dir.path().join("case.toml"), text).unwrap();
        let e = Case::load(&dir.path().join("case.toml"))
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains(&format!(": {key}: ")), "{field}: {e}");
        assert!(e.contains("names may hold only"), "{field}: {e}");
    }
}

#[test]
fn free_text_and_paths_reach_no_deck_or_script_but_as_comments() {
    // The control: the unmodified case's deck and script pass the same check, and EVIL itself
    // would not (so the check can fail).
    let dir = tempfile::tempdir().unwrap();
    let plain = case_with(dir.path(), "none").unwrap();
    assert_clean("plain", &liggghts::deck::generate(&plain).unwrap().files);
    assert_clean("plain", &yade::script::generate(&plain).unwrap().files);
    assert!(std::panic::catch_unwind(|| {
        assert_clean("control", &[("in.x".into(), EVIL.as_bytes().to_vec())])
    })
    .is_err());
    for field in ["description", "mesh", "packing"] {
        let dir = tempfile::tempdir().unwrap();
        let case = case_with(dir.path(), field)
            .unwrap_or_else(|e| panic!("{field}: the case does not load: {e}"));
        let deck = liggghts::deck::generate(&case).unwrap();
        assert_clean(&format!("{field} (LIGGGHTS)"), &deck.files);
        let script = yade::script::generate(&case).unwrap();
        assert_clean(&format!("{field} (YADE)"), &script.files);
    }
}
