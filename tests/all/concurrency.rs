//! Concurrency (issue 9.5): two demx processes never share a run folder, and parallel runs of
//! `demx verify --jobs 2` each write into their own folder, losing and mixing nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn demx() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_demx"));
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "demx failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every file under `dir` (relative path, bytes), without the ones that hold wall-clock
/// times: each metrics.json is read as JSON without its `run` entry, run.log and the reports'
/// run-time lines are left out.
fn contents(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    fn walk(root: &Path, at: &Path, out: &mut Vec<(PathBuf, Vec<u8>)>) {
        for e in std::fs::read_dir(at).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(root).unwrap().to_path_buf();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            if p.is_dir() {
                walk(root, &p, out);
            } else if name == "metrics.json" {
                let mut m: serde_json::Value =
                    serde_json::from_slice(&std::fs::read(&p).unwrap()).unwrap();
                m.as_object_mut().unwrap().remove("run");
                out.push((rel, m.to_string().into_bytes()));
            } else if name == "report.md" || name == "report.html" {
                // The wall times (the totals line's "…; T s in all.", the "Run times" line of
                // report.md and the rows classed wall-clock in report.html) differ between
                // any two runs; everything else must not.
                let text = std::fs::read_to_string(&p).unwrap();
                let kept: Vec<&str> = text
                    .lines()
                    .filter(|l| {
                        !l.starts_with("Run times")
                            && !l.contains(" s in all.")
                            && !l.contains("class=\"wall-clock\"")
                    })
                    .collect();
                out.push((rel, kept.join("\n").into_bytes()));
            } else if name != "run.log" && name != "summary.json" {
                out.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// Asserts two folders hold the same files with the same contents, and no temporary, partial
/// or lock file.
fn same(a: &Path, b: &Path) {
    let (x, y) = (contents(a), contents(b));
    let names = |v: &[(PathBuf, Vec<u8>)]| v.iter().map(|f| f.0.clone()).collect::<Vec<_>>();
    assert_eq!(
        names(&x),
        names(&y),
        "{} and {} differ",
        a.display(),
        b.display()
    );
    for ((name, p), (_, q)) in x.iter().zip(&y) {
        assert!(
            p == q,
            "{} differs between {} and {}",
            name.display(),
            a.display(),
            b.display()
        );
        let n = name.file_name().unwrap().to_string_lossy();
        assert!(!n.starts_with('.'), "{} left behind", name.display());
    }
}

/// 1,000 spheres poured into a box, 20,000 steps: a few seconds on one thread.
const POUR: &str = r#"
version = 1
name = "pour"
[simulation]
duration = 0.08
dt = 4.0e-6
gravity = [0.0, 0.0, -9.81]
[contact]
law = "linear"
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "insert"
material = "glass"
count = 1000
seed = 3
radius = { distribution = "constant", value = 0.002 }
region = { shape = "box", min = [0.0, 0.0, 0.0], max = [0.04, 0.04, 0.1] }
[output]
snapshot_interval = 0.02
series_interval = 0.001
[[wall]]
name = "floor"
material = "glass"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
"#;

#[test]
fn a_second_run_into_a_busy_folder_fails_cleanly_and_the_first_is_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let case = tmp.path().join("pour.toml");
    std::fs::write(&case, POUR).unwrap();
    let c = case.to_str().unwrap();
    let busy = tmp.path().join("busy");
    let alone = tmp.path().join("alone");
    let (b, a) = (busy.to_str().unwrap(), alone.to_str().unwrap());

    let mut first = demx()
        .args(["run", c, "--out", b, "--threads", "1", "--quiet"])
        .spawn()
        .unwrap();
    // The first holds the folder once its log says it runs.
    let start = Instant::now();
    while !std::fs::read_to_string(busy.join("run.log")).is_ok_and(|l| l.contains("running")) {
        assert!(
            first.try_wait().unwrap().is_none(),
            "the first run ended early"
        );
        assert!(start.elapsed() < Duration::from_secs(120));
        std::thread::sleep(Duration::from_millis(5));
    }
    let pid = first.id().to_string();
    for args in [
        vec!["run", c, "--out", b, "--quiet"],
        vec!["run", c, "--resume", b, "--quiet"],
        vec!["run", c, "--out", b, "--engine", "liggghts", "--quiet"],
    ] {
        let out = demx().args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains("is in use by another demx process"), "{err}");
        assert!(err.contains(&pid), "names the owner: {err}");
    }
    assert!(
        first.try_wait().unwrap().is_none(),
        "the first run must still be going for this test to mean anything"
    );
    let status = first.wait().unwrap();
    assert!(status.success(), "the first run failed: {status}");

    // Its files are what the same run writes alone, and its log is its own.
    ok(&demx()
        .args(["run", c, "--out", a, "--threads", "1", "--quiet"])
        .output()
        .unwrap());
    same(&busy, &alone);
    let log = std::fs::read_to_string(busy.join("run.log")).unwrap();
    assert!(log.contains("done:") && !log.contains("in use"), "{log}");
    assert!(!busy.join(".demx.lock").exists());
}

#[test]
fn verify_with_two_jobs_writes_every_run_whole_into_its_own_folder() {
    let cases = Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases");
    let entry = |name: &str, file: &str| {
        format!(
            r#"
[[entry]]
name = "{name}"
case = "{}"
engines = ["native"]
sweep = {{ key = "interaction.0.restitution", values = [0.1, 0.5, 0.9], label = "target e" }}

[[entry.check]]
metric = "impact.restitution_normal"
reference = {{ analytic = "restitution" }}
tolerance = {{ absolute = 1.0e-3 }}
source = "docs/verification.md §2"
"#,
            cases.join(file).display()
        )
    };
    let suite = format!(
        "version = 1\nname = \"concurrency\"\ndescription = \"three impacts, native\"\n{}{}{}",
        entry("plane_clipped", "impact_plane_clipped.toml"),
        entry("pair_clipped", "impact_pair_clipped.toml"),
        entry("plane_linear", "impact_plane_linear.toml"),
    );
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("suite.toml");
    std::fs::write(&file, suite).unwrap();
    let (one, two) = (tmp.path().join("jobs1"), tmp.path().join("jobs2"));
    for (dir, jobs) in [(&one, "1"), (&two, "2")] {
        let out = demx()
            .args(["verify", file.to_str().unwrap(), "--engines", "native"])
            .args(["--jobs", jobs, "--out", dir.to_str().unwrap(), "--quiet"])
            .output()
            .unwrap();
        ok(&out);
    }
    let runs: Vec<PathBuf> = contents(&two)
        .into_iter()
        .map(|f| f.0)
        .filter(|p| p.ends_with("metrics.json"))
        .collect();
    assert_eq!(runs.len(), 9, "every run has its metrics: {runs:?}");
    same(&one, &two);
}
