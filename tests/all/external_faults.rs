//! External codes that misbehave (issue 9.3). Stand-in `liggghts` and `yade` executables, shell
//! scripts written into a folder that is the whole of PATH, produce each fault: missing binary,
//! exit 1 with a message on stderr, SIGSEGV, a hang past `--time-limit`, output cut short (a
//! file that stops at a frame's or a row's end, or in the middle of one), and malformed output
//! (NaN, wrong column count, garbage). For each, `demx run --engine liggghts|yade` must exit 1
//! with a first line naming the code and the cause (the exit status, the signal, the limit, the
//! file and line), never panic, and keep every file: the deck or script, the code's log, what it
//! wrote, and the error in `run.log`. A `demx verify` of a one-entry suite must then mark only
//! that engine's comparison failed (or skipped when it is missing), with the reason, while the
//! native comparison still passes and report.md, summary.json and junit.xml are written.
//!
//! The real codes are never started here: these tests need neither. A run of the case natively
//! takes ~0.05 s; the whole file costs ~10 s, most of it the hang tests' time limits (1 s each)
//! and the kill's grace.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use demx::case::Case;
use demx::engine::{liggghts, yade};

/// The impact of a sphere on a plane with the normal force clipped (all three codes can run
/// it), at dt = t_c/1000: ~1,700 steps (native e = 0.54983 against 0.550283), every one recorded (series_interval 0).
fn case_text() -> String {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/impact_plane_clipped.toml");
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains("dt_fraction = 2.5e-4"));
    text.replace("dt_fraction = 2.5e-4", "dt_fraction = 1.0e-3")
}

/// The faults a stand-in produces.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Fault {
    /// Exit 1 after a message on stderr.
    Exit1,
    /// Killed by SIGSEGV.
    Segv,
    /// Sleeps (in a child process) far past the time limit.
    Hang,
    /// Exits 0 with well-formed output that stops early (at a frame's or a row's end).
    Truncated,
    /// Exits 0 with output cut in the middle of a frame or a line.
    CutMidway,
    /// Exits 0 with a NaN velocity in the last frame.
    NaN,
    /// Exits 0 with one value missing from a row.
    Columns,
    /// Exits 0 with text that is no dump or CSV at all.
    Garbage,
    /// YADE only: exits 0 without writing the completion file (an exception in a `-x` script).
    NoDone,
}

/// A scratch world: the case file, the stand-ins' folder (PATH) and their prepared outputs.
struct World {
    dir: tempfile::TempDir,
    case: Case,
}

impl World {
    fn new() -> World {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("case.toml");
        std::fs::write(&path, case_text()).unwrap();
        let case = Case::load(&path).unwrap();
        std::fs::create_dir(dir.path().join("bin")).unwrap();
        std::fs::create_dir(dir.path().join("fixture")).unwrap();
        World { dir, case }
    }

    fn path(&self, rel: &str) -> PathBuf {
        self.dir.path().join(rel)
    }

    /// Writes a stand-in executable `bin/NAME` running `body` (POSIX sh).
    fn stand_in(&self, name: &str, body: &str) {
        let p = self.path("bin").join(name);
        std::fs::write(&p, format!("#!/bin/sh\n{body}\n")).unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o755)).unwrap();
    }

    /// Prepares `name` for a stand-in to copy into its working folder.
    fn fixture(&self, name: &str, text: &str) {
        std::fs::write(self.path("fixture").join(name), text).unwrap();
    }

    /// The stand-in of `engine` for `fault`; returns the files it writes (kept afterwards).
    fn install(&self, engine: &str, fault: Fault) -> Vec<String> {
        let fixture = self.path("fixture");
        let copy = format!("/bin/cp {}/* .", fixture.display());
        let banner = format!("echo \"{engine} stand-in ($*) in $(/bin/pwd)\"");
        let (body, wrote): (String, Vec<String>) = match fault {
            Fault::Exit1 => (
                format!("{banner}\necho 'ERROR: stand-in failure for the test' >&2\nexit 1"),
                vec![],
            ),
            Fault::Segv => (format!("{banner}\nkill -SEGV $$"), vec![]),
            Fault::Hang => (
                format!("{banner}\n/bin/sleep 600 &\necho $! > sleeper.pid\nwait"),
                vec!["sleeper.pid".into()],
            ),
            _ => {
                let files = match engine {
                    "liggghts" => self.liggghts_outputs(fault),
                    _ => self.yade_outputs(fault),
                };
                for (name, text) in &files {
                    self.fixture(name, text);
                }
                (
                    format!("{banner}\n{copy}\nexit 0"),
                    files.into_iter().map(|(n, _)| n).collect(),
                )
            }
        };
        self.stand_in(engine, &body);
        wrote
    }

    /// LIGGGHTS outputs for `fault`: the probe dump (every series step), the loads (every
    /// series step but 0) and the particle dump (every snapshot step), the one sphere at rest.
    fn liggghts_outputs(&self, fault: Fault) -> Vec<(String, String)> {
        let layout = liggghts::deck::generate(&self.case).unwrap().layout;
        assert!(!layout.last_dump, "the fixture writes no last-step dump");
        let at = |every: u64| -> Vec<u64> {
            let last = liggghts::reader::last_dump_step(self.case.steps, every);
            (0..=last).step_by(every as usize).collect()
        };
        let steps = at(layout.series_every);
        let snapshots = at(layout.particle_every);
        let frame = |step: u64, cols: &str, row: &str| {
            format!(
                "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n\
                 -1 1\n-1 1\n-1 1\nITEM: ATOMS {cols}\n{row}\n"
            )
        };
        let zeros = " 0".repeat(9 * self.case.walls.len() + 4);
        let loads: String = steps[1..].iter().map(|s| format!("{s}{zeros}\n")).collect();
        let probe_cols = "id x y z vx vy vz omegax omegay omegaz fx fy fz";
        let probes: String = steps
            .iter()
            .map(|&s| frame(s, probe_cols, "1 0 0 0.0051 0 0 -1 0 0 0 0 0 0"))
            .collect();
        let cols = "id type radius x y z vx vy vz omegax omegay omegaz";
        let good = "1 1 0.005 0 0 0.0051 0 0 -1 0 0 0";
        let mut particles: String = snapshots.iter().map(|&s| frame(s, cols, good)).collect();
        match fault {
            Fault::Truncated => {
                particles = frame(0, cols, good);
            }
            Fault::CutMidway => {
                // The last frame's header without its atom row.
                let cut = particles.rfind(good).unwrap();
                particles.truncate(cut);
            }
            Fault::NaN => {
                let at = particles.rfind(good).unwrap();
                particles.replace_range(at.., "1 1 0.005 0 0 0.0051 0 0 nan 0 0 0\n");
            }
            Fault::Columns => {
                let at = particles.rfind(good).unwrap();
                particles.replace_range(at.., "1 1 0.005 0 0 0.0051 0 0 -1 0 0\n");
            }
            Fault::Garbage => {
                particles = "Segmentation fault (core dumped)\n\u{1}\u{2}xyz\n".into()
            }
            _ => unreachable!("{fault:?} writes no output"),
        }
        let mut out = vec![
            (liggghts::deck::PARTICLE_DUMP.to_string(), particles),
            (liggghts::deck::LOADS.to_string(), loads),
        ];
        if !layout.probe_ids.is_empty() {
            out.push((liggghts::deck::PROBE_DUMP.to_string(), probes));
        }
        out
    }

    /// YADE's CSV files for `fault` (and the completion file, but for `NoDone`).
    fn yade_outputs(&self, fault: Fault) -> Vec<(String, String)> {
        let layout = yade::script::generate(&self.case).unwrap().layout;
        let at = |every: u64| -> Vec<u64> {
            let mut steps: Vec<u64> = (0..=self.case.steps).step_by(every as usize).collect();
            if steps.last() != Some(&self.case.steps) {
                steps.push(self.case.steps);
            }
            steps
        };
        let (steps, snapshots) = (at(layout.series_every), at(layout.snapshot_every));
        let table = |header: &str, row: &dyn Fn(u64) -> String, steps: &[u64]| {
            let mut s = format!("{header}\n");
            for &k in steps {
                s += &row(k);
                s += "\n";
            }
            s
        };
        let good = "1,0,0.005,0.0,0.0,0.0051,0.0,0.0,-1.0,0.0,0.0,0.0";
        let probes = table(
            "step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz",
            &|k| format!("{k},1,0.0,0.0,0.0051,0.0,0.0,-1.0,0.0,0.0,0.0,0.0,0.0,0.0"),
            &steps,
        );
        let header = "step,id,material,radius,x,y,z,vx,vy,vz,wx,wy,wz";
        let mut particles = table(header, &|k| format!("{k},{good}"), &snapshots);
        let contacts = table(
            "step,particle_contacts,wall_contacts,kinetic,rotational,potential",
            &|k| format!("{k},0,0,0.0,0.0,0.0"),
            &steps,
        );
        let walls = table(
            "step,wall,fx,fy,fz,tx,ty,tz,doubled",
            &|k| format!("{k},0,0.0,0.0,0.0,0.0,0.0,0.0,0"),
            &steps,
        );
        let last_row = |p: &str| p.trim_end().rfind('\n').unwrap() + 1;
        match fault {
            Fault::Truncated => {
                particles = table(header, &|k| format!("{k},{good}"), &snapshots[..1]);
            }
            Fault::CutMidway => {
                let at = last_row(&particles);
                particles.truncate(at + 12);
            }
            Fault::NaN => {
                let at = last_row(&particles);
                particles.replace_range(
                    at..,
                    &format!(
                        "{},1,0,0.005,0.0,0.0,0.0051,0.0,0.0,nan,0.0,0.0,0.0\n",
                        self.case.steps
                    ),
                );
            }
            Fault::Columns => {
                let at = last_row(&particles);
                particles.replace_range(
                    at..,
                    &format!(
                        "{},1,0,0.005,0.0,0.0,0.0051,0.0,0.0,-1.0,0.0,0.0\n",
                        self.case.steps
                    ),
                );
            }
            Fault::Garbage => particles = "Traceback (most recent call last):\n\u{1}xyz\n".into(),
            Fault::NoDone => {}
            _ => unreachable!("{fault:?} writes no output"),
        }
        let mut out = vec![
            (yade::script::PROBES.to_string(), probes),
            (yade::script::PARTICLES.to_string(), particles),
            (yade::script::CONTACTS.to_string(), contacts),
            (yade::script::WALLS.to_string(), walls),
        ];
        if fault != Fault::NoDone {
            out.push((
                yade::script::DONE.to_string(),
                "{\"steps\": 1, \"iterations\": 1, \"realtime\": 0.1}".into(),
            ));
        }
        out
    }

    /// `demx ARGS` with PATH = the stand-ins' folder only (so the real codes are never found).
    fn demx(&self, args: &[&str]) -> (Output, Duration) {
        let t = Instant::now();
        let out = Command::new(env!("CARGO_BIN_EXE_demx"))
            .args(args)
            .current_dir(self.dir.path())
            .env("PATH", self.path("bin"))
            .stdin(Stdio::null())
            .output()
            .unwrap();
        (out, t.elapsed())
    }
}

/// What a faulty run must produce.
struct Expect<'a> {
    /// Fragments of the error's first line.
    first_line: &'a [&'a str],
}

/// The stand-in folder's name for an engine, the deck or script it must have been given, and
/// its log.
fn engine_files(engine: &str) -> (&'static str, &'static str, &'static str) {
    match engine {
        "liggghts" => (
            liggghts::SUBDIR,
            liggghts::deck::DECK,
            liggghts::runner::LOG,
        ),
        _ => (yade::SUBDIR, yade::script::SCRIPT, yade::runner::LOG),
    }
}

/// Runs the case in `engine` under `fault` and checks the outcome; returns the run folder.
fn run_fault(engine: &str, fault: Option<Fault>, expect: Expect) -> (World, PathBuf) {
    let w = World::new();
    let wrote = fault.map_or(vec![], |f| w.install(engine, f));
    let (out, took) = w.demx(&[
        "run",
        "case.toml",
        "--engine",
        engine,
        "--out",
        "run",
        "--quiet",
        "--time-limit",
        "1",
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let what = format!("{engine} {fault:?}: stderr:\n{stderr}");
    assert_eq!(out.status.code(), Some(1), "{what}");
    assert!(!stderr.contains("panicked"), "{what}");
    let first = stderr.lines().next().unwrap_or_default();
    for f in expect.first_line {
        assert!(first.contains(f), "first line lacks {f:?}: {what}");
    }
    assert!(took < Duration::from_secs(30), "{what}: took {took:?}");
    // Every file is kept: the case, the log with the error, the deck or script, the code's log
    // and whatever it wrote, byte for byte.
    let run = w.path("run");
    let log = std::fs::read_to_string(run.join("run.log")).unwrap();
    assert!(
        log.contains(first),
        "run.log lacks the error: {log}\n{what}"
    );
    assert!(run.join("case.toml").is_file(), "{what}");
    assert!(!run.join("metrics.json").exists(), "{what}");
    let (sub, input, engine_log) = engine_files(engine);
    assert!(run.join(sub).join(input).is_file(), "{what}: no {input}");
    if fault.is_some() {
        let log = run.join(sub).join(engine_log);
        let text = std::fs::read_to_string(&log).unwrap();
        assert!(text.contains("stand-in"), "{}: {text}", log.display());
    }
    for f in &wrote {
        let kept = std::fs::read(run.join(sub).join(f));
        if let Ok(want) = std::fs::read(w.path("fixture").join(f)) {
            assert_eq!(kept.ok(), Some(want), "{what}: {f} not kept whole");
        } else {
            assert!(kept.is_ok(), "{what}: {f} not kept");
        }
    }
    (w, run)
}

#[test]
fn missing_binaries_name_the_package() {
    for (engine, package) in [
        ("liggghts", "apt-get install liggghts"),
        ("yade", "apt-get install yade"),
    ] {
        run_fault(
            engine,
            None,
            Expect {
                first_line: &["cannot start", engine, "not found", package],
            },
        );
    }
}

#[test]
fn a_failing_code_reports_its_exit_status_and_log() {
    for engine in ["liggghts", "yade"] {
        let (w, run) = run_fault(
            engine,
            Some(Fault::Exit1),
            Expect {
                first_line: &["exited with status 1", "files kept in", "last lines of"],
            },
        );
        // The message then shows the log's tail, stderr included.
        let (out, _) = w.demx(&[
            "run",
            "case.toml",
            "--engine",
            engine,
            "--out",
            "run",
            "--quiet",
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains("ERROR: stand-in failure"), "{stderr}");
        let (sub, _, log) = engine_files(engine);
        assert!(stderr.contains(&format!("run/{sub}/{log}")), "{stderr}");
        assert!(run.join(sub).join(log).is_file());
    }
}

#[test]
fn a_crash_names_the_signal() {
    for engine in ["liggghts", "yade"] {
        run_fault(
            engine,
            Some(Fault::Segv),
            Expect {
                first_line: &["killed by signal 11", "SIGSEGV", "files kept in"],
            },
        );
    }
}

/// The stand-in sleeps in a child process: stopping only the stand-in would leave the sleeper
/// running, so the time limit must stop the whole process group.
#[test]
fn a_hang_is_stopped_at_the_time_limit_with_its_children() {
    for engine in ["liggghts", "yade"] {
        let (_w, run) = run_fault(
            engine,
            Some(Fault::Hang),
            Expect {
                first_line: &[
                    "ran past its time limit of 1 s",
                    "--time-limit",
                    "process group",
                ],
            },
        );
        let pid =
            std::fs::read_to_string(run.join(engine_files(engine).0).join("sleeper.pid")).unwrap();
        let stat = std::fs::read_to_string(format!("/proc/{}/stat", pid.trim()));
        // Gone, or a zombie waiting for a reaper (in a container without one).
        let alive = stat.is_ok_and(|s| {
            let state = s.rsplit(')').next().unwrap_or("").split_whitespace().next();
            state != Some("Z")
        });
        assert!(
            !alive,
            "{engine}: the stand-in's child {} outlived the limit",
            pid.trim()
        );
    }
}

#[test]
fn truncated_output_is_caught() {
    for (engine, fault, fragment) in [
        (
            "liggghts",
            Fault::Truncated,
            "ends at step 0, before the run's last dump at step",
        ),
        ("liggghts", Fault::CutMidway, "ends before an atom row"),
        (
            "yade",
            Fault::Truncated,
            "ends at step 0, before the run's last step",
        ),
        ("yade", Fault::CutMidway, "values for 13 columns"),
        (
            "yade",
            Fault::NoDone,
            "exited with status 0, but the script did not reach its end",
        ),
    ] {
        let file = match (engine, fault) {
            ("yade", Fault::NoDone) => yade::runner::LOG,
            ("liggghts", _) => liggghts::deck::PARTICLE_DUMP,
            _ => yade::script::PARTICLES,
        };
        run_fault(
            engine,
            Some(fault),
            Expect {
                first_line: &[fragment, file],
            },
        );
    }
}

#[test]
fn malformed_output_is_caught() {
    for (engine, fault, fragment) in [
        ("liggghts", Fault::NaN, "vz = NaN is not finite"),
        ("liggghts", Fault::Columns, "11 values for 12 columns"),
        ("liggghts", Fault::Garbage, "expected ITEM: TIMESTEP"),
        ("yade", Fault::NaN, "vz = NaN is not finite"),
        ("yade", Fault::Columns, "12 values for 13 columns"),
        ("yade", Fault::Garbage, "expected header"),
    ] {
        let file = match engine {
            "liggghts" => liggghts::deck::PARTICLE_DUMP,
            _ => yade::script::PARTICLES,
        };
        run_fault(
            engine,
            Some(fault),
            Expect {
                first_line: &[fragment, file, "line "],
            },
        );
    }
}

/// A one-entry suite: the case in all three engines against the clipped closed form.
const SUITE: &str = r#"
version = 1
name = "faults"
description = "One impact in three engines, for the fault tests"

[[entry]]
name = "plane"
case = "case.toml"
engines = ["native", "liggghts", "yade"]

[[entry.check]]
metric = "impact.restitution_normal"
reference = { analytic = "restitution" }
tolerance = { absolute = 1.0e-3 }
source = "docs/verification.md §2 (clipped closed form, 0.550283 for 0.5)"
"#;

/// `demx verify` with the stand-ins installed: the statuses by engine, and the reasons.
fn verify(w: &World) -> (i32, Vec<(String, String, String)>) {
    verify_with(w, &[])
}

/// `demx verify` with extra options.
fn verify_with(w: &World, extra: &[&str]) -> (i32, Vec<(String, String, String)>) {
    std::fs::write(w.path("suite.toml"), SUITE).unwrap();
    let mut args = vec![
        "verify",
        "suite.toml",
        "--out",
        "v",
        "--quiet",
        "--time-limit",
        "1",
    ];
    args.extend_from_slice(extra);
    let (out, took) = w.demx(&args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(took < Duration::from_secs(60), "took {took:?}");
    for f in ["report.md", "summary.json", "junit.xml"] {
        assert!(w.path("v").join(f).is_file(), "no {f}: {stderr}");
    }
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(w.path("v/summary.json")).unwrap()).unwrap();
    let rows = summary["comparisons"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["engine"].as_str().unwrap().to_string(),
                c["status"].as_str().unwrap().to_string(),
                c["reason"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let junit = std::fs::read_to_string(w.path("v/junit.xml")).unwrap();
    assert!(junit.contains("<testsuite"), "{junit}");
    (out.status.code().unwrap_or(-1), rows)
}

fn status_of<'a>(rows: &'a [(String, String, String)], engine: &str) -> (&'a str, &'a str) {
    let r = rows
        .iter()
        .find(|r| r.0 == engine)
        .unwrap_or_else(|| panic!("no comparison for {engine}: {rows:?}"));
    (&r.1, &r.2)
}

/// Issue 16, fail closed: with no `liggghts` or `yade` on PATH, `demx verify` exits 1 naming
/// both packages before it runs anything, rather than passing on native alone.
#[test]
fn verify_fails_when_an_engine_is_missing() {
    let w = World::new();
    std::fs::write(w.path("suite.toml"), SUITE).unwrap();
    let (out, _) = w.demx(&["verify", "suite.toml", "--out", "v", "--quiet"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    for package in ["apt-get install liggghts", "apt-get install yade"] {
        assert!(stderr.contains(package), "{stderr}");
    }
    assert!(stderr.contains("--allow-missing"), "{stderr}");
    assert!(
        !w.path("v/summary.json").exists(),
        "a report for a run that did not start"
    );
}

/// Excluded by name, a missing engine is reported as skipped — with who excluded it and, where
/// allowed missing, the package — and native alone decides the exit code.
#[test]
fn verify_skips_engines_excluded_by_name() {
    for (extra, why) in [
        (["--engines", "native"], "excluded by --engines"),
        (
            ["--allow-missing", "liggghts,yade"],
            "allowed by --allow-missing",
        ),
    ] {
        let w = World::new();
        let (code, rows) = verify_with(&w, &extra);
        assert_eq!(status_of(&rows, "native").0, "pass", "{rows:?}");
        for engine in ["liggghts", "yade"] {
            let (status, reason) = status_of(&rows, engine);
            assert_eq!(status, "skipped", "{rows:?}");
            assert!(reason.contains(why), "{reason}");
            if extra[0] == "--allow-missing" {
                assert!(
                    reason.contains(&format!("apt-get install {engine}")),
                    "{reason}"
                );
            }
        }
        assert_eq!(code, 0, "{rows:?}");
        let report = std::fs::read_to_string(w.path("v/report.md")).unwrap();
        assert!(
            report.contains(why),
            "the report does not say what was excluded"
        );
    }
}

#[test]
fn verify_fails_only_the_faulty_engines() {
    for (lf, yf, lwhy, ywhy) in [
        (
            Fault::Exit1,
            Fault::Hang,
            "exited with status 1",
            "ran past its time limit",
        ),
        (
            Fault::Segv,
            Fault::NaN,
            "killed by signal 11",
            "vz = NaN is not finite",
        ),
        (
            Fault::Truncated,
            Fault::Garbage,
            "ends at step 0",
            "expected header",
        ),
    ] {
        let w = World::new();
        w.install("liggghts", lf);
        w.install("yade", yf);
        let (code, rows) = verify(&w);
        assert_eq!(status_of(&rows, "native").0, "pass", "{rows:?}");
        for (engine, why) in [("liggghts", lwhy), ("yade", ywhy)] {
            let (status, reason) = status_of(&rows, engine);
            assert_eq!(status, "fail", "{engine}: {rows:?}");
            assert!(
                reason.contains("the run failed") && reason.contains(why),
                "{engine}: {reason}"
            );
            assert!(reason.contains("run.log"), "{engine}: {reason}");
        }
        assert_eq!(code, 1, "{rows:?}");
        // The engine's run folder keeps its files.
        let sub = w.path("v/runs/plane/p0_s0");
        for engine in ["liggghts", "yade"] {
            let (dir, input, log) = engine_files(engine);
            assert!(sub.join(engine).join(dir).join(input).is_file());
            assert!(sub.join(engine).join(dir).join(log).is_file());
        }
        assert!(sub.join("native/metrics.json").is_file());
    }
}

/// A code that exits 0 and writes nothing, run into the folder of an earlier native run: the
/// error names the code and shows its log's tail, and nothing of the earlier run is left to pass
/// for this one's (issue 17, items 1 and 8).
#[test]
fn a_code_that_exits_0_and_writes_nothing_is_named_with_its_log_and_leaves_no_old_result() {
    let w = World::new();
    let (out, _) = w.demx(&["run", "case.toml", "--out", "run", "--quiet"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = w.path("run");
    assert!(run.join("metrics.json").is_file());
    w.stand_in(
        "liggghts",
        "echo 'liggghts stand-in: the last line of the log'\nexit 0",
    );
    let (out, _) = w.demx(&[
        "run",
        "case.toml",
        "--engine",
        "liggghts",
        "--out",
        "run",
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    let first = err.lines().next().unwrap_or_default();
    assert!(
        first.contains("LIGGGHTS ended without an error, but its output cannot be read"),
        "{err}"
    );
    assert!(
        err.contains("liggghts stand-in: the last line of the log"),
        "{err}"
    );
    assert!(
        !run.join("metrics.json").exists(),
        "the native run's metrics survived"
    );
    assert!(
        !run.join("snapshots").exists(),
        "the native run's snapshots survived"
    );
    let status = std::fs::read_to_string(run.join("status")).unwrap();
    assert!(status.starts_with("failed: LIGGGHTS ended"), "{status}");
}
