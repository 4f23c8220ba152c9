//! `demx calibrate` (issue 8, fitting): synthetic measurements made by native runs at hidden
//! parameter values are fitted back; a target out of reach ends in a clear statement, not a
//! false success; bad spec files are refused with the file, the key and the problem.
//!
//! The cases are the example's (`verification/calibration/`): a glass sphere (R = 5 mm,
//! m = 1.309e-3 kg) on a steel plane, linear law clipped at zero, Δt = t_c/1000.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::{edit, run_toml};

pub(crate) fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn case_text(name: &str) -> String {
    std::fs::read_to_string(repo(&format!("verification/calibration/{name}.toml"))).unwrap()
}

/// Runs `demx calibrate` and returns (exit code, stdout + stderr).
pub(crate) fn calibrate(args: &[&std::ffi::OsStr]) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_demx"))
        .arg("calibrate")
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("the demx binary runs");
    (
        out.status.code(),
        format!(
            "{}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    )
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

fn fitted(report: &serde_json::Value, name: &str) -> serde_json::Value {
    report["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .find(|p| p["name"] == name)
        .unwrap_or_else(|| panic!("no parameter {name}"))
        .clone()
}

/// Hidden values: k_n = 1.2e4 N/m, input e = 0.8, μ = 0.15, each away from the middle of its
/// range where the search starts (3e4, 0.625, 0.25). The "measurements" are native runs at these
/// values made here, independently of the calibration's own case editing: the normal impact at
/// 1 m/s gives e_n and t_c (which identify e and k_n: t_c ∝ k_n^−½ at fixed e), the 70° oblique
/// impact gives e_t = 1 − μ(1 + e_n) cot θ while it slides (μ < 0.52 at this e), which identifies μ.
///
/// Resolution: an impact is deterministic (no seeds), so the limit is numerical. e_n at
/// Δt = t_c/1000 carries a step-phase error that jumps by up to ~7e-4 as a parameter moves
/// the end of the contact across a step (6.6e-4 measured between neighbouring candidates of the
/// example fit), i.e. 0.1 % of e; t_c is interpolated at the zero crossing of the overlap and
/// smooth to ~1e-7 relative; e_t inherits e_n's error times μ cot θ (~4e-5). σ is set above
/// those (0.002 on e_n, 0.5 % on t_c, 0.001 on e_t), so the fit's own linearised uncertainty
/// (reported; measured 1.0 % for k_n — t_c ∝ k_n^−½ doubles t_c's 0.5 % —, 0.27 % for e, 1.0 %
/// for μ) resolves each parameter better than 2 %: recovery within 2 % is then a test of the
/// search, and each value must also lie within 3 of its reported σ of the hidden one.
///
/// Cost: two runs per evaluation (the normal impact serves both of its targets), about 100
/// evaluations plus 6 for the Jacobian: ~220 short runs, 10–30 s on two cores.
#[test]
fn recovers_hidden_kn_e_and_mu_from_impacts() {
    let (kn, e, mu) = (1.2e4, 0.8, 0.15);
    let hide = |text: &str| {
        let t = edit(text, "kn = 1.0e4", &format!("kn = {kn:e}"));
        let t = edit(&t, "restitution = 0.5", &format!("restitution = {e}"));
        edit(&t, "friction = 0.3", &format!("friction = {mu}"))
    };
    let normal = run_toml(&hide(&case_text("normal_impact")), 1).impact();
    let oblique = run_toml(&hide(&case_text("oblique_impact")), 1).impact();
    let dir = tempfile::tempdir().unwrap();
    let spec = format!(
        r#"version = 1
name = "hidden_impacts"

[cases]
normal = "{normal_case}"
oblique = "{oblique_case}"

[[parameter]]
name = "kn"
min = 3.0e3
max = 3.0e5
scale = "log"
keys = {{ normal = ["interaction.0.kn"], oblique = ["interaction.0.kn"] }}

[[parameter]]
name = "e"
min = 0.3
max = 0.95
keys = {{ normal = ["interaction.0.restitution"], oblique = ["interaction.0.restitution"] }}

[[parameter]]
name = "mu"
min = 0.05
max = 0.45
keys = {{ normal = ["interaction.0.friction"], oblique = ["interaction.0.friction"] }}

[[target]]
name = "restitution"
case = "normal"
metric = "impact.restitution_normal"
measured = {en:e}
sigma = 0.002

[[target]]
name = "contact_time"
case = "normal"
metric = "impact.contact_time"
measured = {tc:e}
sigma = {stc:e}

[[target]]
name = "tangential_restitution"
case = "oblique"
metric = "impact.restitution_tangential"
measured = {et:e}
sigma = 0.001

[fit]
budget = 200
tolerance = 1.0e-4
"#,
        normal_case = repo("verification/calibration/normal_impact.toml").display(),
        oblique_case = repo("verification/calibration/oblique_impact.toml").display(),
        en = normal.restitution_normal,
        tc = normal.contact_time,
        stc = 0.005 * normal.contact_time,
        et = oblique.restitution_tangential.unwrap(),
    );
    let spec_path = dir.path().join("spec.toml");
    std::fs::write(&spec_path, spec).unwrap();
    let out = dir.path().join("out");
    let t0 = std::time::Instant::now();
    let (code, text) = calibrate(&[
        spec_path.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--jobs".as_ref(),
        "2".as_ref(),
    ]);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("calibration reached"), "{text}");
    let report = read_json(&out.join("calibration.json"));
    assert_eq!(report["reached"], true);
    let n_evals = report["evaluations"].as_array().unwrap().len();
    eprintln!(
        "{n_evals} evaluations in {:.1} s, χ² = {}",
        t0.elapsed().as_secs_f64(),
        report["chi2"]
    );
    for (name, hidden) in [("kn", kn), ("e", e), ("mu", mu)] {
        let p = fitted(&report, name);
        let value = p["value"].as_f64().unwrap();
        let sigma = p["sigma"]
            .as_f64()
            .unwrap_or_else(|| panic!("{name} has no σ: {p}"));
        let rel = (value - hidden).abs() / hidden;
        eprintln!(
            "{name}: fitted {value:.6e}, hidden {hidden:e}, {:.3} %, σ = {sigma:.3e} ({:.2} %)",
            100.0 * rel,
            100.0 * sigma / hidden
        );
        assert!(rel < 0.02, "{name} = {value}, hidden {hidden}");
        assert!(
            (value - hidden).abs() < 3.0 * sigma,
            "{name} = {value} is more than 3σ = {} from {hidden}",
            3.0 * sigma
        );
        assert!(
            sigma / hidden < 0.02,
            "{name}: σ = {sigma} resolves less than 2 %"
        );
        assert_eq!(p["at_bound"], "");
    }
    // The outputs a user reads.
    for f in [
        "convergence.png",
        "target_restitution.png",
        "target_contact_time.png",
        "target_tangential_restitution.png",
        "fitted/normal.toml",
        "fitted/oblique.toml",
        "fitted/liggghts/normal/in.liggghts",
        "fitted/yade/normal/script.py",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The fitted case carries the fitted values and runs as it is.
    let fitted_case = demx::case::Case::load(&out.join("fitted/normal.toml")).unwrap();
    let kn_fit = fitted(&report, "kn")["value"].as_f64().unwrap();
    let written: toml::Value =
        toml::from_str(&std::fs::read_to_string(out.join("fitted/normal.toml")).unwrap()).unwrap();
    let kn_written = written["interaction"][0]["kn"].as_float().unwrap();
    // (serde_json's default parser may be off by an ulp.)
    assert!(
        (kn_written - kn_fit).abs() <= 1e-12 * kn_fit,
        "{kn_written} ≠ {kn_fit}"
    );
    assert_eq!(fitted_case.spheres.len(), 1);
    // Only the best evaluation's runs are kept.
    let kept: Vec<_> = std::fs::read_dir(out.join("evals")).unwrap().collect();
    assert_eq!(kept.len(), 1);
}

/// A spec with one free parameter, e ∈ [0.75, 0.95], against e_n = 0.55 ± 0.002 (the clipped
/// law's value for an input e = 0.5): out of reach.
fn unreachable_spec(dir: &Path, budget: usize) -> PathBuf {
    let spec = format!(
        r#"version = 1
name = "unreachable"

[cases]
normal = "{}"

[[parameter]]
name = "e"
min = 0.75
max = 0.95
keys = {{ normal = ["interaction.0.restitution"] }}

[[target]]
name = "restitution"
case = "normal"
metric = "impact.restitution_normal"
measured = 0.55
sigma = 0.002

[fit]
budget = {budget}
"#,
        repo("verification/calibration/normal_impact.toml").display()
    );
    let path = dir.join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    path
}

/// A target out of reach within the bounds: the search must end at e's lower bound, say that
/// the target was not reached and where the best point is, write it, and exit 1. About 20
/// one-run evaluations: 1–3 s.
#[test]
fn an_unreachable_target_is_reported_not_passed() {
    let dir = tempfile::tempdir().unwrap();
    let spec = unreachable_spec(dir.path(), 40);
    let out = dir.path().join("out");
    let (code, text) = calibrate(&[
        spec.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--quiet".as_ref(),
    ]);
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("calibration NOT reached"), "{text}");
    assert!(
        text.contains("target restitution = 5.500000e-1 ± 2.000e-3 not reached: best"),
        "{text}"
    );
    assert!(text.contains("(at its lower bound 0.75)"), "{text}");
    assert!(!text.contains("calibration reached"), "{text}");
    let report = read_json(&out.join("calibration.json"));
    assert_eq!(report["reached"], false);
    let e = fitted(&report, "e");
    assert_eq!(e["at_bound"], "lower");
    assert!((e["value"].as_f64().unwrap() - 0.75).abs() < 2e-4, "{e}");
    // The best point is written all the same.
    assert!(out.join("fitted/normal.toml").is_file());
}

/// The budget stops the search: `--budget 3` for one parameter is the two vertices of the first
/// simplex and one search step, then the budget is named. < 1 s.
#[test]
fn the_budget_stops_the_search() {
    let dir = tempfile::tempdir().unwrap();
    let spec = unreachable_spec(dir.path(), 40);
    let out = dir.path().join("out");
    let (code, text) = calibrate(&[
        spec.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--budget".as_ref(),
        "3".as_ref(),
        "--quiet".as_ref(),
    ]);
    assert_eq!(code, Some(1), "{text}");
    let report = read_json(&out.join("calibration.json"));
    let search = report["evaluations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["purpose"] != "jacobian")
        .count();
    assert_eq!(search, 3);
    assert!(
        report["termination"]
            .as_str()
            .unwrap()
            .contains("the budget of 3 evaluations is spent"),
        "{}",
        report["termination"]
    );
    assert!(text.contains("the search did not converge"), "{text}");
}

/// The corpus of bad spec files (`tests/bad_cases/calibrate/`, the format of `tests/all/bad_input.rs`:
/// `# key:` and `# expect:` lines): each must exit 2 with `demx: FILE: KEY: …` and the expected
/// fragments, without a panic, and create nothing at `--out`.
#[test]
fn bad_spec_files_are_refused_with_file_key_and_problem() {
    let corpus = repo("tests/bad_cases/calibrate");
    let scratch = tempfile::tempdir().unwrap();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 22, "the corpus shrank: {}", files.len());
    let mut problems = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let header: Vec<&str> = text
            .lines()
            .take_while(|l| l.starts_with('#'))
            .map(|l| l.trim_start_matches('#').trim())
            .collect();
        let key = header
            .iter()
            .find_map(|l| l.strip_prefix("key:"))
            .unwrap_or_else(|| panic!("{}: no `# key:` line", f.display()))
            .trim();
        let expects: Vec<&str> = header
            .iter()
            .filter_map(|l| l.strip_prefix("expect:"))
            .map(str::trim)
            .collect();
        assert!(!expects.is_empty(), "{}: no `# expect:` line", f.display());
        let out = scratch
            .path()
            .join(f.file_stem().unwrap().to_string_lossy().as_ref());
        let (code, msg) = calibrate(&[
            f.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "--quiet".as_ref(),
        ]);
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        if code != Some(2) {
            problems.push(format!("{name}: exit {code:?}, not 2"));
        }
        if msg.contains("panicked") {
            problems.push(format!("{name}: panicked"));
        }
        let head = format!("demx: {}: {key}: ", f.display());
        if !msg.contains(&head) {
            problems.push(format!("{name}: lacks {head:?}"));
        }
        for x in expects {
            if !msg.contains(x) {
                problems.push(format!("{name}: lacks {x:?}"));
            }
        }
        if out.exists() {
            problems.push(format!("{name}: --out was created"));
        }
        if !problems.is_empty() && problems.last().is_some_and(|p| p.starts_with(&name)) {
            problems.push(format!("{name}: the message was: {msg}"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// Same spec, same result for any job count (the project's determinism contract): a fit of e
/// to a restitution curve at three speeds (three parallel runs per evaluation), 12 evaluations,
/// run with `--jobs 1` and `--jobs 2`, gives bitwise the same candidates and χ². (`--jobs` is
/// capped at the free cores, so on a busy machine both may run one job: the comparison then
/// still pins that the result does not depend on scheduling.) ~70 short runs: 3–8 s.
#[test]
fn the_fit_is_the_same_for_any_job_count() {
    let dir = tempfile::tempdir().unwrap();
    let spec = format!(
        r#"version = 1
name = "jobs"

[cases]
normal = "{}"

[[parameter]]
name = "e"
min = 0.3
max = 0.95
keys = {{ normal = ["interaction.0.restitution"] }}

[[target]]
name = "restitution"
case = "normal"
metric = "impact.restitution_normal"
sweep = {{ key = "particles.0.spheres.0.velocity.2", values = [-0.5, -1.0, -2.0] }}
measured = 0.6325
sigma = 0.002

[fit]
budget = 12
"#,
        repo("verification/calibration/normal_impact.toml").display()
    );
    let path = dir.path().join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    let record = |jobs: &str| {
        let out = dir.path().join(format!("out{jobs}"));
        let (code, text) = calibrate(&[
            path.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
            "--jobs".as_ref(),
            jobs.as_ref(),
            "--quiet".as_ref(),
        ]);
        assert!(code == Some(0) || code == Some(1), "{text}");
        let r = read_json(&out.join("calibration.json"));
        let evals: Vec<(String, String)> = r["evaluations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| (e["values"].to_string(), e["chi2"].to_string()))
            .collect();
        (
            evals,
            r["parameters"].to_string(),
            r["statement"].to_string(),
        )
    };
    let one = record("1");
    let two = record("2");
    assert_eq!(one.0.len(), 14, "12 of the search and 2 of the Jacobian");
    assert_eq!(one, two);
}

/// `--confirm` carries the fitted set into the real LIGGGHTS and YADE: e fitted to e_n = 0.6325
/// at 1 m/s (the clipped linear law's value for an input e ≈ 0.6), then run in both codes; each
/// engine's e_n must equal the native value within 1e-3 (docs/verification.md §2: cross-code
/// comparisons of e at Δt ≤ t_c/1000; measured here: equal to ~1e-15). An engine that is not
/// installed must be reported as skipped with its package, never as a value. About 20 native
/// runs, one LIGGGHTS and one YADE run: 5–15 s.
#[test]
fn confirm_runs_the_fitted_set_in_liggghts_and_yade() {
    let dir = tempfile::tempdir().unwrap();
    let spec = format!(
        r#"version = 1
name = "confirm"

[cases]
normal = "{}"

[[parameter]]
name = "e"
min = 0.3
max = 0.95
keys = {{ normal = ["interaction.0.restitution"] }}

[[target]]
name = "restitution"
case = "normal"
metric = "impact.restitution_normal"
measured = 0.6325
sigma = 0.002

[fit]
budget = 30
tolerance = 1.0e-3
"#,
        repo("verification/calibration/normal_impact.toml").display()
    );
    let path = dir.path().join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    let out = dir.path().join("out");
    let (code, text) = calibrate(&[
        path.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--confirm".as_ref(),
        "--quiet".as_ref(),
    ]);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("liggghts") && text.contains("yade"), "{text}");
    let r = read_json(&out.join("calibration.json"));
    let points = r["confirmation"].as_array().expect("a confirmation");
    assert_eq!(points.len(), 1);
    let native = points[0]["native"].as_f64().unwrap();
    for e in points[0]["engines"].as_array().unwrap() {
        let engine = e["engine"].as_str().unwrap();
        let installed = demx::verify::Engine::parse(engine)
            .unwrap()
            .available()
            .is_ok();
        if installed {
            assert_eq!(e["status"], "done", "{e}");
            let v = e["value"].as_f64().unwrap();
            eprintln!(
                "{engine}: e_n = {v}, native {native}, Δ = {:.2e}",
                v - native
            );
            assert!(
                (v - native).abs() <= 1e-3,
                "{engine}: {v} against native {native}"
            );
        } else {
            crate::common::engine_missing(engine);
            assert_eq!(e["status"], "skipped", "{e}");
            assert!(e["reason"].as_str().unwrap().contains("apt-get install"));
            assert!(e["value"].is_null());
        }
    }
}

/// A bulk target: μ (particle–particle and particle–wall together) fitted to the discharge rate
/// of `hopper_quick` with its orifice at 5 d (1200 spheres; docs/verification.md §4), averaged over three
/// packings (seeds 1–3), from a "measurement" made by native runs at a hidden μ = 0.4.
///
/// Resolution: a discharge is chaotic, so any change of μ moves the rate by about its
/// seed-to-seed scatter even from the same packings (measured: 0.052, 0.056, 0.061 kg/s at
/// μ = 0.4, a standard error of 4.5 %). σ is that standard error (at least 1 % of the rate), and
/// the statistical resolution of μ is the change that moves the rate by σ: 1/|slope| of the
/// pulls against μ, fitted by least squares over the search's own evaluations (a finite
/// difference over 1 % of the range only samples the scatter: the fit must say so and give no
/// σ). The test asks for μ within 2 % or within 3 resolutions, whichever is larger, and for that
/// resolution to identify μ at all (3 resolutions under half the range). Each evaluation settles
/// and runs the three packings (counted only once the steady-window R² ≥ 0.99); about 9
/// evaluations of ~80 s on two cores: ~15–20 minutes.
///
/// Measured (2026-12-14, 2 busy cores, 13 min): this test FAILS its identifiability check. The
/// search ends at μ = 0.352 (χ² = 0.004; the fit reports no σ: the ±1 % difference is rough, as
/// it should be), the rate falls by 6.1σ per unit μ over the search's points, so the resolution
/// is ±0.16 in μ (3 resolutions = 0.49, more than half the range): three packings of this small
/// discharge do not pin μ, let alone to 2 %, which would take ~(0.16/0.008)² = 400 times the
/// packings, or a target more sensitive to μ (an angle of repose). It is kept, ignored, as the
/// statement of that limit; it passes only when a case and seed count that resolve μ are used.
#[test]
#[ignore]
fn recovers_hidden_mu_from_a_discharge_rate() {
    let hidden: f64 = 0.4;
    // hopper_quick with its orifice at 5 d, where the rates below were measured.
    let text = std::fs::read_to_string(repo("verification/cases/hopper_quick.toml"))
        .unwrap()
        .replace("width = 0.028", "width = 0.02");
    let case_dir = tempfile::tempdir().unwrap();
    let case = case_dir.path().join("hopper_5d.toml");
    std::fs::write(&case, &text).unwrap();
    let mut rates = Vec::new();
    for seed in 1..=3 {
        let t = text.replace("friction = 0.5", &format!("friction = {hidden}"));
        let t = edit(&t, "seed = 1", &format!("seed = {seed}"));
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("case.toml"), &t).unwrap();
        let out = dir.path().join("run");
        let status = Command::new(env!("CARGO_BIN_EXE_demx"))
            .args(["run".as_ref(), dir.path().join("case.toml").as_os_str()])
            .args(["--out".as_ref(), out.as_os_str(), "--quiet".as_ref()])
            .args(["--threads", "1"])
            .status()
            .unwrap();
        assert!(status.success());
        let m = read_json(&out.join("metrics.json"));
        assert!(m["hopper"]["discharge_r2"].as_f64().unwrap() >= 0.99, "{m}");
        rates.push(m["hopper"]["discharge_rate_kg_s"].as_f64().unwrap());
    }
    let mean = rates.iter().sum::<f64>() / 3.0;
    let sem = (rates.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / 2.0 / 3.0).sqrt();
    let sigma = sem.max(0.01 * mean);
    eprintln!("hidden μ = {hidden}: rates {rates:?}, mean {mean:.6e} ± {sem:.2e} (σ {sigma:.2e})");
    let dir = tempfile::tempdir().unwrap();
    let spec = format!(
        r#"version = 1
name = "hopper_mu"

[cases]
hopper = "{}"

[[parameter]]
name = "mu"
min = 0.2
max = 0.8
keys = {{ hopper = ["interaction.0.friction", "interaction.1.friction"] }}

[[target]]
name = "discharge_rate"
case = "hopper"
metric = "hopper.discharge_rate_kg_s"
measured = {mean:e}
sigma = {sigma:e}
seeds = {{ key = "particles.0.seed", values = [1, 2, 3] }}

[fit]
budget = 16
tolerance = 0.05
"#,
        case.display()
    );
    let path = dir.path().join("spec.toml");
    std::fs::write(&path, spec).unwrap();
    let out = dir.path().join("out");
    let (code, text) = calibrate(&[
        path.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
        "--jobs".as_ref(),
        "2".as_ref(),
    ]);
    eprintln!("{text}");
    assert_eq!(code, Some(0), "{text}");
    let r = read_json(&out.join("calibration.json"));
    let mu = fitted(&r, "mu");
    let value = mu["value"].as_f64().unwrap();
    // The pulls of the search against μ, and their least-squares slope.
    let pts: Vec<(f64, f64)> = r["evaluations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| e["purpose"] != "jacobian")
        .filter_map(|e| {
            Some((
                e["values"][0].as_f64()?,
                e["targets"][0][0]["pull"].as_f64()?,
            ))
        })
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let resolution = 1.0 / slope.abs();
    let allowed = (0.02 * hidden).max(3.0 * resolution);
    eprintln!(
        "μ fitted {value:.4}, hidden {hidden}; pulls {pts:?}: slope {slope:.3} per unit μ, \
         resolution {resolution:.3e}, allowed ±{allowed:.3e}; reported σ {} ({})",
        mu["sigma"], r["sensitivity"]["notes"]
    );
    assert!(
        3.0 * resolution < 0.5 * (0.8 - 0.2),
        "the rate does not identify μ: resolution {resolution}"
    );
    assert!((value - hidden).abs() <= allowed, "{mu}");
}
