//! The corpus of bad inputs (after lumol's corpus, docs/design.md "Bad input"): every `tests/bad_cases/*.toml` is a case
//! that demx must refuse, and its first comment lines say how:
//!
//! ```toml
//! # Bad input: restitution 1.5 (would create energy).
//! # key: interaction[0].restitution
//! # expect: must lie in (0, 1], got 1.5
//! ```
//!
//! `# key:` is what must follow the file in `demx: FILE: KEY: MESSAGE` (for a file the TOML parser
//! rejects, the line: `line 14`); each `# expect:` is a fragment the message must contain. For every
//! case, `demx run CASE --out DIR --quiet` must exit with 2, print that message without panicking,
//! and leave DIR holding nothing but `run.log` with the error in it; `demx check CASE` must refuse it
//! the same way.
//!
//! The corpus is copied into a scratch folder first, and the binary STL files the mesh cases need
//! are written there by [`binary_stl`], so that the repository holds no binary blobs and each broken
//! file is described by the code that breaks it. Text inputs (ASCII STL, packing CSV) sit in the
//! corpus beside the cases that read them.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The corpus must not shrink below this.
const MIN_CASES: usize = 107;

/// Cases the corpus must keep (each pins a check someone asked for).
const REQUIRED: &[&str] = &[
    "unknown_key_top",
    "unknown_key_nested",
    "negative_radius",
    "restitution_zero",
    "restitution_above_one",
    "negative_friction",
    "mesh_missing",
    "mesh_truncated_binary",
    "mesh_count_mismatch",
    "dt_above_limit",
    "overlap_two_spheres",
    "overlap_sphere_wall",
    "position_nan",
    "position_inf",
    "density_nan",
    "density_inf",
    "wrong_version",
    "duplicate_particle_id",
    "unknown_material",
    "missing_interaction",
    "packing_bad_row",
    "toml_syntax",
    "mill_too_large",
    "packing_header_only",
    "packing_nan_radius",
    "mesh_empty",
    "interaction_three_materials",
    "dt_tiny_steps_uncountable",
    "kn_huge_steps_uncountable",
    "duration_too_long",
    "output_too_large",
    "packing_device",
    "mesh_device",
    "mesh_directory",
];

/// A binary STL with `declared` triangles in its header and `present` triangles after it
/// (84 + 50·present bytes): `declared > present` is a truncated file, `declared < present` one whose
/// count disagrees with its size.
fn binary_stl(declared: u32, present: u32) -> Vec<u8> {
    let mut b = Vec::new();
    // 80 header bytes that do not start with `solid` (else it could pass for ASCII).
    let mut header = [b' '; 80];
    let text = b"demx bad-input corpus: binary STL";
    header[..text.len()].copy_from_slice(text);
    b.extend_from_slice(&header);
    b.extend_from_slice(&declared.to_le_bytes());
    for t in 0..present {
        let x = t as f32;
        let floats: [f32; 12] = [
            0.0,
            0.0,
            1.0, // normal
            x,
            0.0,
            0.0, // vertex 1
            x + 1.0,
            0.0,
            0.0, // vertex 2
            x,
            1.0,
            0.0, // vertex 3
        ];
        for f in floats {
            b.extend_from_slice(&f.to_le_bytes());
        }
        b.extend_from_slice(&0u16.to_le_bytes());
    }
    assert_eq!(b.len(), 84 + 50 * present as usize);
    b
}

/// The generated files: name in the scratch corpus, contents.
fn generated_files() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        // 12 declared (684 bytes needed), 3 present (234 bytes).
        ("truncated_binary.stl", binary_stl(12, 3)),
        // 2 declared (184 bytes), 4 present (284 bytes).
        ("count_mismatch_binary.stl", binary_stl(2, 4)),
        // A well-formed header declaring no triangle.
        ("no_triangles_binary.stl", binary_stl(0, 0)),
        // A packing that is not text: `id`, then bytes no UTF-8 text holds.
        (
            "binary.csv",
            vec![
                0x69, 0x64, 0xff, 0xfe, 0x00, 0x01, 0x80, 0x0a, 0x31, 0xc3, 0x28, 0x0a,
            ],
        ),
    ]
}

/// What a case's header comments ask for.
struct Expectation {
    key: String,
    fragments: Vec<String>,
}

/// Reads the leading comment block of a case.
fn expectation(text: &str) -> Result<Expectation, String> {
    let mut key = Vec::new();
    let mut fragments = Vec::new();
    for line in text.lines().take_while(|l| l.trim_start().starts_with('#')) {
        let body = line.trim_start().trim_start_matches('#').trim();
        if let Some(k) = body.strip_prefix("key:") {
            key.push(k.trim().to_string());
        } else if let Some(e) = body.strip_prefix("expect:") {
            let e = e.trim();
            if e.is_empty() {
                return Err("an empty `# expect:` line".into());
            }
            fragments.push(e.to_string());
        }
    }
    if fragments.is_empty() {
        return Err("no `# expect:` line in the leading comments".into());
    }
    match key.len() {
        1 if !key[0].is_empty() => Ok(Expectation {
            key: key.remove(0),
            fragments,
        }),
        _ => Err(format!(
            "needs exactly one non-empty `# key:` line in the leading comments, has {}",
            key.len()
        )),
    }
}

fn corpus_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_cases")
}

/// Copies the corpus into `dir` and writes the generated files beside it; returns the cases.
fn scratch_corpus(dir: &Path) -> Vec<PathBuf> {
    let mut cases = Vec::new();
    for entry in std::fs::read_dir(corpus_dir()).expect("tests/bad_cases exists") {
        let p = entry.unwrap().path();
        if p.is_file() {
            let to = dir.join(p.file_name().unwrap());
            std::fs::copy(&p, &to).unwrap();
            if p.extension().is_some_and(|e| e == "toml") {
                cases.push(to);
            }
        }
    }
    for (name, bytes) in generated_files() {
        assert!(
            !corpus_dir().join(name).exists(),
            "{name} is generated by the test; remove the copy from tests/bad_cases"
        );
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    cases.sort();
    cases
}

/// Runs demx and returns (exit code, stderr).
fn demx(args: &[&std::ffi::OsStr], cwd: &Path) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_demx"))
        .args(args)
        .current_dir(cwd)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("the demx binary runs");
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// What is wrong with stderr (or run.log) `text` for `case`, if anything.
fn check_message(
    what: &str,
    text: &str,
    case: &Path,
    exp: &Expectation,
    problems: &mut Vec<String>,
) {
    if text.contains("panicked") {
        problems.push(format!("{what} shows a panic"));
    }
    let head = format!("demx: {}: {}: ", case.display(), exp.key);
    if !text.contains(&head) {
        problems.push(format!("{what} lacks {head:?} (the file, then the key)"));
    }
    for f in &exp.fragments {
        if !text.contains(f.as_str()) {
            problems.push(format!("{what} lacks {f:?}"));
        }
    }
}

/// Checks one case; returns what is wrong, empty when it behaves.
fn check_case(case: &Path, scratch: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(case).unwrap();
    let exp = match expectation(&text) {
        Ok(e) => e,
        Err(e) => return vec![e],
    };
    let mut problems = Vec::new();
    let stem = case.file_stem().unwrap().to_string_lossy().into_owned();

    // demx run, into a folder of its own.
    let out = scratch.join("out").join(&stem);
    let (code, stderr) = demx(
        &[
            "run".as_ref(),
            case.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "--quiet".as_ref(),
        ],
        scratch,
    );
    if code != Some(2) {
        problems.push(format!("`demx run` exited with {code:?}, not 2"));
    }
    check_message("`demx run` stderr", &stderr, case, &exp, &mut problems);
    match std::fs::read_dir(&out) {
        Err(e) => problems.push(format!("--out {} was not created: {e}", out.display())),
        Ok(entries) => {
            let mut names: Vec<String> = entries
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            if names != ["run.log"] {
                problems.push(format!("--out holds {names:?}, not only run.log"));
            }
            if let Ok(log) = std::fs::read_to_string(out.join("run.log")) {
                check_message("run.log", &log, case, &exp, &mut problems);
            }
        }
    }

    // demx check reads the case the same way.
    let (code, stderr) = demx(&["check".as_ref(), case.as_os_str()], scratch);
    if code != Some(2) {
        problems.push(format!("`demx check` exited with {code:?}, not 2"));
    }
    check_message("`demx check` stderr", &stderr, case, &exp, &mut problems);

    if !problems.is_empty() {
        problems.push(format!("stderr of `demx run` was:\n{stderr}"));
    }
    problems
}

#[test]
fn every_bad_case_is_refused_with_its_message() {
    let scratch = tempfile::tempdir().unwrap();
    let corpus = scratch.path().join("bad_cases");
    std::fs::create_dir(&corpus).unwrap();
    let cases = scratch_corpus(&corpus);
    assert!(
        cases.len() >= MIN_CASES,
        "the corpus has {} cases, fewer than {MIN_CASES}",
        cases.len()
    );
    let stems: Vec<String> = cases
        .iter()
        .map(|c| c.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let missing: Vec<&&str> = REQUIRED
        .iter()
        .filter(|r| !stems.iter().any(|s| s == **r))
        .collect();
    assert!(missing.is_empty(), "required cases missing: {missing:?}");

    let mut failures = Vec::new();
    for case in &cases {
        let problems = check_case(case, scratch.path());
        if !problems.is_empty() {
            failures.push(format!(
                "{}:\n  {}",
                case.file_name().unwrap().to_string_lossy(),
                problems.join("\n  ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} bad cases misbehave:\n\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n\n")
    );
}

/// Every auxiliary file in the corpus is read by some case (no orphans), and every file a case
/// names is in the corpus or generated.
#[test]
fn auxiliary_files_and_cases_match() {
    let mut cases = String::new();
    let mut aux = Vec::new();
    for entry in std::fs::read_dir(corpus_dir()).unwrap() {
        let p = entry.unwrap().path();
        // A corpus of its own: targets/ (bad targets files, tests/all/calibrate_translate.rs) and
        // calibrate/ (bad calibration specs, tests/all/calibrate_fit.rs).
        if p.is_dir() {
            continue;
        }
        let name = p.file_name().unwrap().to_string_lossy().into_owned();
        if name.ends_with(".toml") {
            cases.push_str(&std::fs::read_to_string(&p).unwrap());
        } else {
            aux.push(name);
        }
    }
    for name in &aux {
        assert!(
            cases.contains(&format!("\"{name}\"")),
            "tests/bad_cases/{name} is read by no case"
        );
    }
    for (name, _) in generated_files() {
        assert!(
            cases.contains(&format!("\"{name}\"")),
            "the generated {name} is read by no case"
        );
    }
}

#[test]
fn expectation_header_is_parsed() {
    let e = expectation(
        "# Bad.\n# key: version\n# expect: got 2\n# expect: reads\nversion = 2\n# expect: no\n",
    )
    .unwrap();
    assert_eq!(e.key, "version");
    assert_eq!(e.fragments, ["got 2", "reads"]);
    assert!(expectation("# key: version\nversion = 2\n").is_err());
    assert!(expectation("# expect: x\nversion = 2\n").is_err());
}

/// What no case file, calibration spec, suite or targets file can be: a device that never ends,
/// a folder, a pipe, a file above the size limit (src/io/limited.rs). Each is refused at once,
/// exit 2, naming the file (issue 17, item 2).
#[test]
fn special_and_oversized_files_are_refused() {
    let scratch = tempfile::tempdir().unwrap();
    let big = scratch.path().join("big.toml");
    let line = format!("# {}\n", "x".repeat(1000));
    std::fs::write(&big, line.repeat(17 * 1024 + 1)).unwrap();
    let fifo = scratch.path().join("pipe.toml");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let out = scratch.path().join("out");
    for (file, reason) in [
        (Path::new("/dev/zero"), "is not a regular file"),
        (Path::new("/dev/urandom"), "is not a regular file"),
        (fifo.as_path(), "is not a regular file"),
        (scratch.path(), "is a folder, not a file"),
        (big.as_path(), "more than the 16777216 bytes (16 MiB)"),
    ] {
        for verb in [
            &["check"][..],
            &["calibrate"],
            &["verify", "--out", out.to_str().unwrap()],
            &["calibrate", "--from-targets"],
        ] {
            let t = std::time::Instant::now();
            let mut args: Vec<&std::ffi::OsStr> = verb.iter().map(|a| a.as_ref()).collect();
            args.push(file.as_os_str());
            let (code, stderr) = demx(&args, scratch.path());
            assert_eq!(code, Some(2), "{verb:?} {}: {stderr}", file.display());
            assert!(
                stderr.starts_with(&format!("demx: {}: ", file.display()))
                    && stderr.contains(reason),
                "{verb:?} {}: {stderr}",
                file.display()
            );
            assert!(t.elapsed() < std::time::Duration::from_secs(10));
            assert!(
                !out.exists(),
                "{verb:?} {}: wrote {}",
                file.display(),
                out.display()
            );
        }
    }
}
