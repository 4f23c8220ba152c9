//! The README's tour runs as written. Every `sh` block of README.md after the quick start is run,
//! line by line in one `bash`, in a scratch folder that sees the repository's `verification/`
//! and the built `target/release/demx`, as a user who pasted it would. Each command must exit 0,
//! or the status the README gives right after its block ("exits N"). A line that opens a GUI
//! (`paraview …`) is not run; the files it names must exist. The restitution the README quotes
//! for the tour's four engines is checked against what they printed.
//!
//! The quick start's two commands (set-up and `cargo test`) are what CI runs itself (`.ci/run`).

use std::path::{Path, PathBuf};
use std::process::Command;

/// One `sh` block of the README, and the exit status its commands must end with.
struct Block {
    lines: Vec<String>,
    status: i32,
}

/// The `sh` blocks of `text` with the status each expects: the paragraph after a block that
/// begins "exits N" sets N, otherwise 0.
fn blocks(text: &str) -> Vec<Block> {
    let mut out = Vec::new();
    let mut rest = text;
    while let Some(start) = rest.find("```sh\n") {
        let body = &rest[start + 6..];
        let end = body.find("```").expect("a closed code block");
        let lines = body[..end]
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(String::from)
            .collect();
        rest = &body[end + 3..];
        let status = rest
            .trim_start()
            .strip_prefix("exits ")
            .and_then(|s| s.split(|c: char| !c.is_ascii_digit()).next())
            .and_then(|n| n.parse().ok())
            .unwrap_or(0);
        out.push(Block { lines, status });
    }
    out
}

fn repo() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A scratch folder laid out as the repository is for the tour: `verification/` and
/// `target/release/demx`.
fn scratch() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(repo().join("verification"), dir.path().join("verification"))
        .unwrap();
    std::fs::create_dir(dir.path().join("target")).unwrap();
    let bin_dir = PathBuf::from(env!("CARGO_BIN_EXE_demx"))
        .parent()
        .unwrap()
        .to_path_buf();
    std::os::unix::fs::symlink(bin_dir, dir.path().join("target/release")).unwrap();
    dir
}

#[test]
fn the_readme_tour_runs_as_written() {
    for (binary, package) in [
        ("liggghts", "liggghts"),
        ("yade", "yade"),
        ("lmp", "lammps"),
    ] {
        if !demx::engine::process::on_path(binary) {
            crate::common::engine_missing(package);
            return;
        }
    }
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let all = blocks(&readme);
    assert!(
        all[0].lines.iter().any(|l| l.contains("scripts/setup.sh"))
            && all[0].lines.iter().any(|l| l == "cargo test --release"),
        "the first block is the quick start: {:?}",
        all[0].lines
    );
    let tour = &all[1..];
    assert!(tour.len() >= 4, "{} blocks in the tour", tour.len());
    let dir = scratch();
    // One bash for the whole tour (an `export` carries to the next lines); each command's status
    // and output are marked so that they can be told apart.
    let mut script = String::new();
    let mut expected = Vec::new();
    let mut opened = Vec::new();
    for b in tour {
        for l in &b.lines {
            if let Some(files) = l.strip_prefix("paraview ") {
                opened.extend(files.split_whitespace().map(String::from));
                continue;
            }
            let k = expected.len();
            script += &format!("echo '@@ {k} start'\n{l}\necho \"@@ {k} status $?\"\n");
            expected.push((l.clone(), b.status));
        }
    }
    let out = Command::new("bash")
        .args(["--noprofile", "--norc", "-c", &script])
        .current_dir(dir.path())
        .env("DEMX_QUIET", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    for (k, (line, status)) in expected.iter().enumerate() {
        let got = stdout
            .lines()
            .find_map(|l| l.strip_prefix(&format!("@@ {k} status ")))
            .unwrap_or_else(|| panic!("`{line}` did not finish:\n{stdout}\n{stderr}"));
        assert_eq!(
            got.parse::<i32>().unwrap(),
            *status,
            "`{line}` exit status:\n{stdout}\n{stderr}"
        );
    }
    for f in &opened {
        assert!(
            dir.path().join(f).is_file(),
            "the tour opens {f}, not written"
        );
    }
    // "All four rebound within 1e-3 of the closed form, 0.550283 (… the four give 0.550229 on
    // this case)": what the grep line printed.
    assert!(readme.contains("0.550283") && readme.contains("give 0.550229"));
    let grep_at = expected
        .iter()
        .position(|(l, _)| l.starts_with("grep -h restitution_normal"))
        .expect("the tour greps the restitutions");
    let printed = stdout
        .split(&format!("@@ {grep_at} start\n"))
        .nth(1)
        .and_then(|s| s.split("@@ ").next())
        .unwrap();
    let values: Vec<f64> = printed
        .lines()
        .map(|l| {
            l.split(':')
                .nth(1)
                .unwrap()
                .trim()
                .trim_end_matches(',')
                .parse()
                .unwrap()
        })
        .collect();
    assert_eq!(values.len(), 4, "{printed}");
    for e in &values {
        assert!((e / 0.550283 - 1.0).abs() < 1e-3, "{printed}");
        assert!((e - 0.550229).abs() < 5e-7, "{printed}");
    }
}

/// The block parser: the status after a block, and none where the text says nothing.
#[test]
fn blocks_take_their_status_from_the_text_after_them() {
    let text = "a\n```sh\nx --y\n\nz\n```\n\nexits 2, because\n```sh\nw\n```\nthen\n";
    let b = blocks(text);
    assert_eq!(b.len(), 2);
    assert_eq!(b[0].lines, ["x --y", "z"]);
    assert_eq!((b[0].status, b[1].status), (2, 0));
}
