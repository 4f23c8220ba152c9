//! Issue 8, part 1: direct translation, `demx calibrate --from-targets`.
//!
//! - The translated parameters against the closed forms of docs/verification.md §1–2 and docs/design.md
//!   (k_n = m*(π² + ln²e)/t_c², ζ = −ln e/√(π² + ln²e), E*, Chung & Ooi's Hertz contact time), and
//!   round trips: the native parameters give back the targets.
//! - The files: the LIGGGHTS lines carry every pair's values at its types, the YADE file is valid
//!   Python whose sets give every pair's values through YADE's series rule.
//! - The corpus of bad targets files (`tests/bad_cases/targets/`, the format of
//!   tests/all/bad_input.rs): exit 2, the file, the key and the message, no panic, no output.
//! - The acceptance test: glass, steel and the seed's polystyrene against a PMMA wall
//!   (verification/calibration/seed_materials.toml), clipped linear law and Hertz, every pair's
//!   normal impact through native, the real LIGGGHTS and the real YADE: e within 1e-3 of the
//!   target and t_c within 1 % (docs/verification.md §1–2). Measured here: about 60 s wall and 15 s
//!   CPU per law (27 runs each, YADE's start-up dominating the wall time); an engine not
//!   installed is skipped, with its package named.
//!
//! `cargo test --release --test all calibrate_translate:: -- --nocapture` prints the tables.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::Command;

use demx::calibrate::translate::{self, confirm, output, Inputs};
use demx::case::LawKind;
use demx::physics::conversions as cv;

use crate::common::rel;

fn write_targets(dir: &Path, text: &str) -> PathBuf {
    let p = dir.join("targets.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// One glass material against a plate, the linear law, the given clipping.
fn glass_targets(attraction: bool, laws: &str) -> String {
    format!(
        r#"
version = 1
name = "glass"
laws = {laws}
attraction = {attraction}
impact_speed = 2.0

[[material]]
name = "glass"
density = 2500.0
radius = 5.0e-3
radius_range = [4.0e-3, 6.0e-3]
youngs_modulus = 1.0e8
poisson_ratio = 0.3

[[wall_material]]
name = "plate"
youngs_modulus = 2.0e8
poisson_ratio = 0.25

[[pair]]
materials = ["glass", "glass"]
restitution = 0.5
friction = 0.4
collision_time = 1.0e-3

[[pair]]
materials = ["plate", "glass"]
restitution = 0.550283
friction = 0.3
kn = 1.0e4
"#
    )
}

#[test]
fn linear_unclipped_is_the_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_targets(dir.path(), &glass_targets(true, r#"["linear"]"#));
    let tr = translate::translate_file(&p).unwrap();
    let law = &tr.laws[0];
    let pp = &law.pairs[0];
    assert_eq!(pp.label, "glass–glass");
    // docs/design.md: m* = m/2; k_n = m*(π² + ln²e)/t_c²; η_n = 2ζ√(m* k_n), ζ = −ln e/√(π² + ln²e).
    let m = 2500.0 * 4.0 / 3.0 * PI * 5.0e-3f64.powi(3);
    let (me, e, tc) = (m / 2.0, 0.5f64, 1.0e-3);
    let kn = me * (PI * PI + e.ln().powi(2)) / (tc * tc);
    let zeta = -e.ln() / (PI * PI + e.ln().powi(2)).sqrt();
    let l = pp.native.linear.unwrap();
    assert!(rel(pp.m_eff, me) < 1e-15);
    assert!(rel(l.k_n, kn) < 1e-12, "{} {kn}", l.k_n);
    assert!(rel(l.eta_n, 2.0 * zeta * (me * kn).sqrt()) < 1e-12);
    assert!(rel(l.k_t, 2.0 / 7.0 * kn) < 1e-12);
    assert!(rel(l.eta_t, l.eta_n * (2.0f64 / 7.0).sqrt()) < 1e-12);
    assert_eq!(pp.native.mu, 0.4);
    // docs/engines.md: ζ(0.5) = 0.215454.
    assert!((zeta - 0.215_454).abs() < 1e-6);
    // Round trip: the native parameters give the targets back.
    assert!((pp.predicted.restitution - e).abs() < 1e-12);
    assert!(rel(pp.predicted.contact_time, tc) < 1e-12);
    assert!(rel(cv::linear_collision_time(l.k_n, l.eta_n, me), tc) < 1e-12);
    // The wall pair, from kn: m* = m, t_c = π/√(k/m − (η/2m)²).
    let w = &law.pairs[1];
    assert!(w.pair.wall && w.label == "glass–plate (wall)");
    let lw = w.native.linear.unwrap();
    assert_eq!(lw.k_n, 1.0e4);
    assert!(rel(w.m_eff, m) < 1e-15);
    assert!(
        rel(
            w.predicted.contact_time,
            cv::linear_collision_time(1.0e4, lw.eta_n, m)
        ) < 1e-12
    );
    // The step: the shortest contact at the smallest radius (m ∝ r³, t_c ∝ √m for fixed k, ζ).
    let shortest = law
        .pairs
        .iter()
        .map(|p| p.range.unwrap()[0].contact_time)
        .fold(f64::INFINITY, f64::min);
    assert_eq!(law.timestep.collision_time, shortest);
    assert!(rel(law.timestep.dt_max, shortest / 10.0) < 1e-15);
    // A fixed dashpot: a smaller sphere is more damped (ζ ∝ m^{-1/2}).
    let [lo, hi] = pp.range.unwrap();
    assert!(lo.restitution < e && hi.restitution > e);
    assert!(rel(lo.contact_time, tc * (0.8f64).powf(1.5)) < 0.05);
}

#[test]
fn linear_clipped_inverts_the_clipped_closed_form() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_targets(dir.path(), &glass_targets(false, r#"["linear"]"#));
    let tr = translate::translate_file(&p).unwrap();
    let w = &tr.laws[0].pairs[1];
    // docs/verification.md §2: ζ(0.5) clipped rebounds at 0.550283, so that target needs ζ(0.5).
    match w.inputs {
        Inputs::Linear { zeta, .. } => {
            assert!(
                (zeta - cv::damping_ratio_from_restitution(0.5)).abs() < 1e-5,
                "{zeta}"
            )
        }
        _ => panic!("linear inputs"),
    }
    for pp in &tr.laws[0].pairs {
        let l = pp.native.linear.unwrap();
        let z = cv::damping_ratio_from_dashpot(l.eta_n, pp.m_eff, l.k_n);
        let (e, x) = cv::clipped_linear_restitution(z);
        assert!(
            (e - pp.pair.target.restitution).abs() < 1e-9,
            "{}",
            pp.label
        );
        // The overlap outlasts the force: t* < t_c.
        assert!(x / (l.k_n / pp.m_eff).sqrt() < pp.predicted.contact_time);
    }
    let gg = &tr.laws[0].pairs[0];
    assert!(rel(gg.predicted.contact_time, 1.0e-3) < 1e-12);
}

#[test]
fn hertz_is_chung_ooi_and_liggghts_restitution() {
    // docs/verification.md §1 test 1: two glass spheres R = 10 mm at ±10 m/s, E = 48 GPa, ν = 0.2,
    // ρ = 2800, e = 1: t_c = 40.34 µs (attraction allowed: LIGGGHTS' unclipped law).
    let text = r#"
version = 1
name = "chung_ooi_1"
laws = ["hertz"]
attraction = true
impact_speed = 20.0

[[material]]
name = "glass"
density = 2800.0
radius = 0.01
youngs_modulus = 4.8e10
poisson_ratio = 0.2

[[pair]]
materials = ["glass", "glass"]
restitution = 1.0
friction = 0.35
"#;
    let dir = tempfile::tempdir().unwrap();
    let tr = translate::translate_file(&write_targets(dir.path(), text)).unwrap();
    let pp = &tr.laws[0].pairs[0];
    let h = pp.native.hertz.unwrap();
    assert!(rel(h.e_star, 4.8e10 / (2.0 * 0.96)) < 1e-12);
    assert!(rel(pp.r_eff, 0.005) < 1e-15);
    assert!(
        (pp.predicted.contact_time - 40.34e-6).abs() < 0.05e-6,
        "{}",
        pp.predicted.contact_time
    );
    // The Rayleigh time bounds the step too (Li, Xu & Thornton 2005).
    let (tr_r, m) = tr.laws[0].timestep.rayleigh.clone().unwrap();
    assert_eq!(m, "glass");
    assert!(rel(tr_r, cv::rayleigh_time(0.01, 2800.0, 4.8e10, 0.2)) < 1e-15);

    // A damped pair: LIGGGHTS' input e_in gives the target rebound (within 1e-3 of it
    // unclipped, docs/verification.md §2; 0.5 clipped rebounds at 0.550).
    for (attraction, e, near) in [(true, 0.5, 0.5), (false, 0.550, 0.5)] {
        let t = glass_targets(attraction, r#"["hertz"]"#)
            .replace("collision_time = 1.0e-3\n", "")
            .replace("kn = 1.0e4\n", "")
            .replace("restitution = 0.550283", &format!("restitution = {e}"));
        let d = tempfile::tempdir().unwrap();
        let tr = translate::translate_file(&write_targets(d.path(), &t)).unwrap();
        let w = &tr.laws[0].pairs[1];
        let Inputs::Hertz { e_in } = w.inputs else {
            panic!("hertz inputs")
        };
        assert!((e_in - near).abs() < 1e-3, "{attraction}: {e_in}");
        let (back, _) = cv::hertz_impact(cv::hertz_beta(e_in), !attraction);
        assert!((back - e).abs() < 1e-9);
        assert!((w.predicted.restitution - e).abs() < 1e-9);
    }
}

#[test]
fn files_carry_every_pair() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_targets(
        dir.path(),
        &glass_targets(false, r#"["linear", "hertz"]"#)
            .replace("restitution = 0.550283", "restitution = 0.6"),
    );
    let out = dir.path().join("out");
    let run = Command::new(env!("CARGO_BIN_EXE_demx"))
        .args(["calibrate", "--from-targets"])
        .arg(&p)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(stdout.contains("| glass–plate (wall) |"), "{stdout}");
    let tr = translate::translate_file(&p).unwrap();
    for law in &tr.laws {
        let lig = std::fs::read_to_string(out.join(output::liggghts_file(law))).unwrap();
        let limit = "limitForce on";
        assert!(
            lig.contains(limit) && lig.contains("pair_coeff * *"),
            "{lig}"
        );
        let nt = law.liggghts_types.len();
        assert_eq!(nt, 2);
        // The matrix row-major, type 1 first: each pair's value at its (i, j) and (j, i).
        let (key, value): (&str, fn(&translate::PairResult) -> f64) = match law.law {
            LawKind::Linear => ("kn peratomtypepair", |p| p.native.linear.unwrap().k_n),
            LawKind::Hertz => ("coefficientRestitution peratomtypepair", |p| {
                match p.inputs {
                    Inputs::Hertz { e_in } => e_in,
                    _ => f64::NAN,
                }
            }),
        };
        let line = lig.lines().find(|l| l.contains(key)).unwrap();
        let vals: Vec<f64> = line
            .split_whitespace()
            .skip(7)
            .map(|x| x.parse().unwrap())
            .collect();
        assert_eq!(vals.len(), nt * nt, "{line}");
        for pp in &law.pairs {
            let (i, j) = (pp.liggghts_types.0 - 1, pp.liggghts_types.1 - 1);
            assert_eq!(vals[i * nt + j], value(pp), "{}", pp.label);
            assert_eq!(vals[j * nt + i], value(pp), "{}", pp.label);
        }
        // The LAMMPS file: a `pair_coeff` per particle pair and the `wall/gran` keywords per
        // wall pair, each with the pair's stiffness, and the real `lmp` reads it.
        let lmp_lines = std::fs::read_to_string(out.join(output::lammps_file(law))).unwrap();
        for pp in &law.pairs {
            let stiffness = match law.law {
                LawKind::Linear => format!("hooke {:e} ", pp.native.linear.unwrap().k_n),
                LawKind::Hertz => {
                    format!(
                        "hertz/material {:e} ",
                        2.0 * pp.native.hertz.unwrap().e_star
                    )
                }
            };
            let (i, j) = (pp.liggghts_types.0, pp.liggghts_types.1);
            let head = if pp.pair.wall {
                format!("# fix ID t{i} wall/gran granular {stiffness}")
            } else {
                format!("pair_coeff {} {} {stiffness}", i.min(j), i.max(j))
            };
            assert!(
                lmp_lines
                    .lines()
                    .any(|l| l.starts_with(&head) && l.contains("limit_damping")),
                "{}: no line `{head}…` in\n{lmp_lines}",
                pp.label
            );
        }
        lammps_reads(&out.join(output::lammps_file(law)), law, dir.path());
        // The YADE file is Python, and each pair's set gives its values through YADE's rules.
        let py = out.join(output::yade_file(law));
        let ok = Command::new("python3")
            .args(["-c", "import ast, sys; ast.parse(open(sys.argv[1]).read())"])
            .arg(&py)
            .status();
        if let Ok(s) = ok {
            assert!(s.success(), "{} is not valid Python", py.display());
        }
        yade_execs(&py, dir.path());
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("translation.json")).unwrap())
                .unwrap();
        let jl = json["laws"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| {
                l["law"]
                    == if law.law == LawKind::Linear {
                        "linear"
                    } else {
                        "hertz"
                    }
            })
            .unwrap();
        for (pp, jp) in law.pairs.iter().zip(jl["pairs"].as_array().unwrap()) {
            let set = &jp["yade_pair_set"]["set"];
            let mats = set["materials"].as_array().unwrap();
            match law.law {
                LawKind::Linear => {
                    // Two slots in series: kn₁kn₂/(kn₁ + kn₂) = the pair's k_n.
                    let k: Vec<f64> = mats.iter().map(|m| m["kn"].as_f64().unwrap()).collect();
                    let k = if k.len() == 1 {
                        k[0] / 2.0
                    } else {
                        k[0] * k[1] / (k[0] + k[1])
                    };
                    assert!(
                        rel(k, pp.native.linear.unwrap().k_n) < 1e-12,
                        "{}",
                        pp.label
                    );
                }
                LawKind::Hertz => {
                    let beta = set["damping"][0][2].as_f64().unwrap();
                    assert!(
                        rel(
                            beta,
                            cv::yade_mindlin_damping(pp.native.hertz.unwrap().beta)
                        ) < 1e-12
                    );
                }
            }
        }
    }
}

/// The real LAMMPS reads a `lammps_params_LAW.in` into a box with its particle types (skipped,
/// with the reason, where `lmp` is not installed).
fn lammps_reads(params: &Path, law: &translate::LawResult, scratch: &Path) {
    if !crate::lammps_impacts::lammps_or_skip() {
        return;
    }
    let types = law.liggghts_types.iter().filter(|(_, w)| !w).count();
    let deck = scratch.join("in.params");
    std::fs::write(
        &deck,
        format!(
            "units si\natom_style sphere\nregion box block 0 1 0 1 0 1\ncreate_box {types} box\n\
             comm_modify vel yes\ninclude {}\nrun 0\n",
            params.display()
        ),
    )
    .unwrap();
    let out = Command::new("lmp")
        .args(["-log", "none", "-in"])
        .arg(&deck)
        .current_dir(scratch)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "lmp does not read {}:\n{}",
        params.display(),
        String::from_utf8_lossy(&out.stdout)
    );
}

/// The real YADE execs a `yade_materials_LAW.py` and builds every set in it (skipped, with the
/// reason, where `yade` is not installed). One YADE start, about 3 s.
fn yade_execs(py: &Path, scratch: &Path) {
    if !crate::yade_common::yade_or_skip() {
        return;
    }
    let script = scratch.join("exec_sets.py");
    std::fs::write(
        &script,
        format!(
            "import os, sys\nexec(open({:?}).read())\nfor k in sorted(DEMX_SETS):\n    mats, physics, law = demx_materials(k)\n    print('DEMX_SET', k, len(mats), type(physics).__name__, type(law).__name__)\nsys.stdout.flush()\nos._exit(0)\n",
            py.display().to_string()
        ),
    )
    .unwrap();
    let out = Command::new("yade")
        .args(["-n", "-x"])
        .arg(&script)
        .env("OMP_WAIT_POLICY", "PASSIVE")
        .current_dir(scratch)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    let sets = text.lines().filter(|l| l.starts_with("DEMX_SET ")).count();
    assert!(
        out.status.success() && sets >= 3,
        "YADE could not build the sets of {}: {text}{}",
        py.display(),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn utils_wall_factor_from_engines_md() {
    // docs/engines.md: a wall of the particles' own material needs E × 2.41421 as a YADE utils.wall
    // (contact radius r/2) to give native's (LIGGGHTS') Hertz stiffness.
    let t = glass_targets(false, r#"["hertz"]"#)
        .replace("collision_time = 1.0e-3\n", "")
        .replace("kn = 1.0e4\n", "")
        .replace(
            "youngs_modulus = 2.0e8\npoisson_ratio = 0.25",
            "youngs_modulus = 1.0e8\npoisson_ratio = 0.3",
        );
    let dir = tempfile::tempdir().unwrap();
    let tr = translate::translate_file(&write_targets(dir.path(), &t)).unwrap();
    let w = &tr.laws[0].pairs[1];
    let (e, nu, shear) = w.yade_utils_wall.clone().unwrap().unwrap();
    // The wall's compliance (1 − ν_w²)/E_w is that of E × 2.41421 at the particle's ν …
    let c = (1.0 - nu * nu) / e;
    assert!(rel(c, (1.0 - 0.09) / (2.414_21 * 1.0e8)) < 1e-5, "{e} {nu}");
    // … and YADE's own coefficients at its radius r/2 are native's 4/3 E*√r and, where the
    // Poisson solve succeeded, 8G*√r.
    let h = w.native.hertz.unwrap();
    let r = 5.0e-3;
    let kno = cv::yade_mindlin_kno(1.0e8, 0.3, e, nu, r / 2.0);
    assert!(rel(kno, 4.0 / 3.0 * h.e_star * r.sqrt()) < 1e-12);
    if shear {
        let kso = cv::yade_mindlin_kso(1.0e8, 0.3, e, nu, r / 2.0);
        assert!(rel(kso, 8.0 * h.g_star * r.sqrt()) < 1e-12);
    }
    assert!(tr.laws[0].pairs[0].yade_utils_wall.is_none());
}

/// What a bad targets file's leading comments ask for (tests/all/bad_input.rs' format).
fn expectation(text: &str) -> (String, Vec<String>) {
    let mut key = None;
    let mut fragments = Vec::new();
    for line in text.lines().take_while(|l| l.starts_with('#')) {
        let body = line.trim_start_matches('#').trim();
        if let Some(k) = body.strip_prefix("key:") {
            key = Some(k.trim().to_string());
        } else if let Some(e) = body.strip_prefix("expect:") {
            fragments.push(e.trim().to_string());
        }
    }
    (key.expect("a `# key:` line"), fragments)
}

#[test]
fn bad_targets_are_refused_with_their_message() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_cases/targets");
    let scratch = tempfile::tempdir().unwrap();
    let mut files: Vec<PathBuf> = std::fs::read_dir(&corpus)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 15, "the corpus has {} files", files.len());
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let (key, fragments) = expectation(&text);
        let out = scratch.path().join(f.file_stem().unwrap());
        let run = Command::new(env!("CARGO_BIN_EXE_demx"))
            .args(["calibrate", "--from-targets"])
            .arg(f)
            .arg("--out")
            .arg(&out)
            .env("RUST_BACKTRACE", "0")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        let mut problems = Vec::new();
        if run.status.code() != Some(2) {
            problems.push(format!("exit {:?}, not 2", run.status.code()));
        }
        if stderr.contains("panicked") {
            problems.push("a panic".into());
        }
        let head = format!("demx: {}: {key}: ", f.display());
        if !stderr.contains(&head) {
            problems.push(format!("no {head:?}"));
        }
        for fr in &fragments {
            if !stderr.contains(fr.as_str()) {
                problems.push(format!("no {fr:?}"));
            }
        }
        if out.exists() {
            problems.push("an output folder was written".into());
        }
        if !problems.is_empty() {
            failures.push(format!(
                "{}: {} (stderr: {stderr})",
                f.display(),
                problems.join(", ")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The seed file's translation for one law, confirmed in every engine.
fn acceptance(law: LawKind) {
    let seed =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/calibration/seed_materials.toml");
    let mut tr = translate::translate_file(&seed).unwrap();
    tr.laws.retain(|l| l.law == law);
    let dir = tempfile::tempdir().unwrap();
    let checks = confirm::confirm(&tr, dir.path(), &confirm::Options::default()).unwrap();
    println!("{}", confirm::markdown(&checks));
    assert_eq!(checks.len(), 9 * 4, "9 pairs × 4 engines");
    let mut ran = 0;
    for c in &checks {
        match &c.status {
            confirm::Status::Pass => ran += 1,
            confirm::Status::Skipped(why) => {
                // A missing engine: a failure where CI requires every engine.
                crate::common::engine_missing(&c.engine);
                eprintln!("SKIPPED: {} {}: {why}", c.engine, c.pair);
            }
            other => panic!("{} {} {}: {other:?}", c.law, c.pair, c.engine),
        }
    }
    // Native always runs.
    assert!(ran >= 9);
}

#[test]
fn seed_materials_clipped_linear_in_every_engine() {
    acceptance(LawKind::Linear);
}

#[test]
fn seed_materials_hertz_in_every_engine() {
    acceptance(LawKind::Hertz);
}
