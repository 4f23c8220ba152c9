//! Issue 4, "Injection": user text must never reach YADE as Python. Case, material and wall names
//! are restricted by the case checks to [A-Za-z0-9_.-]; a mesh's path is not, so a case whose
//! STL lies at `x'); import os; os.system('touch /tmp/demx-pwned'); ('` (a path with folders, as
//! the text holds slashes) must give a script and data that never name that path (demx copies
//! the mesh as `wall_K.stl`), and the run must not create /tmp/demx-pwned. The quoting routine
//! for the one literal the script holds, and the comment routine, are proven with Python itself.

use crate::yade_common;

use std::path::Path;

use demx::case::Case;
use demx::engine::yade::{self, script};
use demx::geometry::stl::write_stl_ascii;
use demx::geometry::Vec3;

const EVIL: &str = "x'); import os; os.system('touch /tmp/demx-pwned'); ('";
const PWNED: &str = "/tmp/demx-pwned";

fn square() -> Vec<u8> {
    let a = 0.05;
    let tris = vec![[
        Vec3::new(-a, -a, 0.0),
        Vec3::new(a, -a, 0.0),
        Vec3::new(0.0, a, 0.0),
    ]];
    let mut out = Vec::new();
    write_stl_ascii(&mut out, "tri", &tris).unwrap();
    out
}

fn case_toml(mesh_file: &str) -> String {
    let quoted = mesh_file.replace('\\', "\\\\").replace('"', "\\\"");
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

fn python3() -> bool {
    std::process::Command::new("python3")
        .arg("-c")
        .arg("pass")
        .status()
        .is_ok_and(|s| s.success())
}

#[test]
fn py_str_gives_a_literal_python_reads_back_exactly() {
    let nasty = [
        EVIL,
        "a\\b'c\"d\ne\r\u{0}f\u{7f}g\u{e9}\u{2028}\u{1F600}",
        "''' \"\"\" \\x41 {} %s",
    ];
    for s in nasty {
        let lit = script::py_str(s);
        assert!(lit.is_ascii() && !lit.contains('\n'), "{lit}");
        if !python3() {
            eprintln!("SKIPPED (python part): python3 not installed");
            continue;
        }
        // Python prints the code points of what the literal evaluates to.
        let out = std::process::Command::new("python3")
            .arg("-c")
            .arg(format!("print(' '.join(str(ord(c)) for c in {lit}))"))
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let want: Vec<String> = s.chars().map(|c| (c as u32).to_string()).collect();
        assert_eq!(
            String::from_utf8_lossy(&out.stdout).trim(),
            want.join(" "),
            "{lit}"
        );
    }
}

#[test]
fn comments_hold_no_line_break() {
    let c = script::comment("a\nimport os\r\u{2028}b\u{85}");
    assert!(
        !c.chars().any(|c| c.is_control() || c == '\u{2028}'),
        "{c:?}"
    );
}

#[test]
fn a_mesh_path_with_python_syntax_never_reaches_the_script() {
    assert!(
        !Path::new(PWNED).exists(),
        "{PWNED} exists before the test: remove it"
    );
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join(EVIL);
    std::fs::create_dir_all(mesh.parent().unwrap()).unwrap();
    std::fs::write(&mesh, square()).unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, case_toml(EVIL)).unwrap();
    let case = match Case::load(&path) {
        Ok(c) => c,
        Err(e) => {
            println!("rejected at load: {e}");
            return;
        }
    };
    let s = script::generate(&case).unwrap();
    for (name, bytes) in &s.files {
        assert!(
            name.chars()
                .all(|c| c.is_ascii_alphanumeric() || "._".contains(c)),
            "unsafe file name {name:?}"
        );
        let text = String::from_utf8_lossy(bytes);
        assert!(
            !text.contains("demx-pwned") && !text.contains("os.system"),
            "{name} carries the path:\n{text}"
        );
    }
    if !yade_common::yade_or_skip() {
        return;
    }
    let run = tempfile::tempdir().unwrap();
    yade::generate(&case, run.path()).unwrap();
    yade::Runner::default()
        .run(run.path(), script::SCRIPT, script::DONE, None)
        .unwrap();
    assert!(!Path::new(PWNED).exists(), "an injected command ran");
    assert!(run.path().join(script::PROBES).exists());
}

#[test]
fn a_missing_binary_names_the_debian_package() {
    let run = tempfile::tempdir().unwrap();
    let r = yade::Runner {
        binary: "/nonexistent/yade".into(),
        ..Default::default()
    };
    let e = r
        .run(run.path(), script::SCRIPT, script::DONE, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("apt-get install yade"), "{e}");
}

#[test]
fn a_failing_script_reports_the_log_tail() {
    if !yade_common::yade_or_skip() {
        return;
    }
    let run = tempfile::tempdir().unwrap();
    std::fs::write(
        run.path().join("bad.py"),
        "raise RuntimeError('demx-test-failure')\n",
    )
    .unwrap();
    let e = yade::Runner::default()
        .run(run.path(), "bad.py", script::DONE, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("demx-test-failure"), "{e}");
}
