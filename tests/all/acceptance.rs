//! Issue 6: the harness. `demx verify` on the quick suite with every installed engine must pass
//! (restitution in native, LIGGGHTS, YADE and LAMMPS against the closed forms and each other),
//! report YADE's known limits and what LAMMPS cannot express as "not comparable" rather than as
//! passes, and write its reports; and a
//! deliberately broken translation — YADE given the contact stiffness and damping without the
//! series correction (docs/engines.md: e = 0.6457 instead of 0.5503) — must fail the comparison with a
//! message a person can read: the harness catches what it exists to catch.

use std::path::Path;
use std::process::Command;

use demx::case::Case;
use demx::engine::external::Inputs as _;
use demx::verify::compare::{compare, Status};
use demx::verify::execute::{Outcome, Runs, Variant};
use demx::verify::{Engine, Suite};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The verdicts the quick suite must give, per engine: (pass, not comparable). Nothing may fail,
/// be inconclusive or be skipped. YADE's not-comparable ones are its known limits: attraction
/// (it always clips) and the shared facet edge. Its bulk runs are in the full suite only.
/// LAMMPS' are the mesh walls (faces, vertex, edge, the oblique facet, the hopper and the mill)
/// it has no wall for.
const EXPECTED: [(&str, usize, usize); 4] = [
    ("native", 32, 0),
    ("liggghts", 49, 0),
    ("yade", 35, 10),
    ("lammps", 46, 19),
];

#[test]
fn quick_suite_passes_in_every_engine() {
    for engine in ["liggghts", "yade", "lammps"] {
        if demx::verify::Engine::parse(engine)
            .unwrap()
            .available()
            .is_err()
        {
            crate::common::engine_missing(engine);
            return;
        }
    }
    let out = root().join("target/verification/verify-quick");
    let _ = std::fs::remove_dir_all(&out);
    let status = Command::new(env!("CARGO_BIN_EXE_demx"))
        .args(["verify", "--quiet", "--out"])
        .arg(&out)
        .current_dir(root())
        .status()
        .expect("demx runs");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).expect("summary.json"))
            .unwrap();
    let comparisons = summary["comparisons"].as_array().unwrap();
    let failed: Vec<String> = comparisons
        .iter()
        .filter(|c| c["status"] == "fail")
        .map(|c| format!("{}: {}", c["name"], c["reason"]))
        .collect();
    assert!(
        failed.is_empty(),
        "failed comparisons:\n{}",
        failed.join("\n")
    );
    assert!(status.success(), "demx verify exited with {status}");
    for (engine, pass, not_comparable) in EXPECTED {
        let count = |status: &str| {
            comparisons
                .iter()
                .filter(|c| c["engine"] == engine && c["status"] == status)
                .count()
        };
        assert_eq!(
            (count("pass"), count("not_comparable")),
            (pass, not_comparable),
            "{engine}: (pass, not comparable)"
        );
        for status in ["fail", "inconclusive", "skipped"] {
            assert_eq!(count(status), 0, "{engine}: {status}");
        }
    }
    planted_bias_is_different(comparisons);
    // Every comparison that could not be made says why, and YADE's attraction and shared-edge
    // limits are among them (never silent passes).
    for c in comparisons {
        if c["status"] == "not_comparable" || c["status"] == "skipped" {
            assert!(
                !c["reason"].as_str().unwrap_or("").is_empty(),
                "{} has no reason",
                c["name"]
            );
        }
    }
    if summary["engines"]["yade"]["available"] == true {
        let nc = |entry: &str| {
            comparisons.iter().any(|c| {
                c["entry"] == entry && c["engine"] == "yade" && c["status"] == "not_comparable"
            })
        };
        assert!(nc("plane_unclipped"), "YADE's clipping not reported");
        assert!(nc("mesh_edge"), "YADE's shared edge not reported");
    }
    // LAMMPS has no mesh wall, and refuses the bin and the mill with their measured reasons.
    let lammps_nc = |why: &str| {
        comparisons
            .iter()
            .filter(|c| {
                c["engine"] == "lammps"
                    && c["status"] == "not_comparable"
                    && c["reason"].as_str().unwrap_or("").contains(why)
            })
            .count()
    };
    assert_eq!(
        lammps_nc("triangle-mesh wall"),
        15,
        "LAMMPS' missing mesh wall not reported"
    );
    assert_eq!(
        lammps_nc("the generated bin") + lammps_nc("the generated mill"),
        4,
        "LAMMPS' refusal of the bin and the mill not reported"
    );
    // The reports exist and are complete files.
    let junit = std::fs::read_to_string(out.join("junit.xml")).unwrap();
    assert!(junit.trim_end().ends_with("</testsuites>"));
    assert_eq!(junit.matches("<testcase ").count(), comparisons.len());
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for line in md.lines().filter(|l| l.starts_with("![")) {
        let rel = &line[line.find('(').unwrap() + 1..line.len() - 1];
        let png = std::fs::read(out.join(rel)).unwrap_or_else(|_| panic!("{rel} missing"));
        assert!(png.starts_with(b"\x89PNG"), "{rel} is not a PNG");
    }
}

/// Issue 16: ensemble tests with the power to see a 10 % difference. The quick suite's own
/// per-seed hopper rates and mill powers of each engine found equivalent to native, with a
/// planted bias (10 % low, what a damping or a friction mistranslated by that much would do),
/// must come out "different" against native under the suite's 5 % margin, and unchanged
/// "equivalent" (as the suite said). Each metric is tested for at least one engine.
fn planted_bias_is_different(comparisons: &[serde_json::Value]) {
    for metric in ["hopper.discharge_rate_kg_s", "mill.power_w"] {
        planted_bias_in(comparisons, metric);
    }
}

fn planted_bias_in(comparisons: &[serde_json::Value], metric: &str) {
    use demx::verify::stats::{equivalence, Outcome};
    let mut tested = 0;
    for c in comparisons
        .iter()
        .filter(|c| c["metric"] == metric && c["equivalence"]["outcome"] == "equivalent")
    {
        let samples = |engine: &serde_json::Value| -> Vec<(u64, f64)> {
            c["samples"][engine.as_str().unwrap()]
                .as_array()
                .unwrap()
                .iter()
                .map(|p| (p[0].as_u64().unwrap(), p[1].as_f64().unwrap()))
                .collect()
        };
        let (mine, native) = (samples(&c["engine"]), samples(&c["reference"]));
        let paired: Vec<(f64, f64)> = mine
            .iter()
            .filter_map(|&(s, x)| native.iter().find(|n| n.0 == s).map(|n| (x, n.1)))
            .collect();
        let (a, b): (Vec<f64>, Vec<f64>) = paired.into_iter().unzip();
        let margin = c["equivalence"]["margin"].as_f64().unwrap();
        assert_eq!(
            equivalence(&a, &b, margin).unwrap().outcome,
            Outcome::Equivalent
        );
        let low: Vec<f64> = a.iter().map(|x| 0.9 * x).collect();
        let e = equivalence(&low, &b, margin).unwrap();
        assert_eq!(
            e.outcome,
            Outcome::Different,
            "{metric}, {}: 10 % low gives {e:?}",
            c["engine"]
        );
        tested += 1;
    }
    assert!(
        tested >= 1,
        "no engine's {metric} was found equivalent to native's"
    );
}

#[test]
fn a_yade_translation_without_the_series_correction_fails_the_comparison() {
    if !crate::yade_common::yade_or_skip() {
        return;
    }
    let case_path = root().join("verification/cases/impact_plane_clipped.toml");
    let case = Case::load(&case_path).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let script = demx::engine::yade::script::generate(&case).unwrap();
    script.write_to(dir.path()).unwrap();
    // Break the translation the way a user would by hand: give each YADE material the contact's
    // own kn, ks, cn, cs, forgetting that ViscElMat combines two materials in series (halving
    // them).
    let data_path = dir.path().join(demx::engine::yade::script::DATA);
    let mut data: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&data_path).unwrap()).unwrap();
    for m in data["materials"].as_array_mut().unwrap() {
        for k in ["kn", "ks", "cn", "cs"] {
            m[k] = serde_json::json!(m[k].as_f64().unwrap() / 2.0);
        }
    }
    std::fs::write(&data_path, serde_json::to_vec(&data).unwrap()).unwrap();
    let runner = demx::engine::yade::Runner::default();
    runner
        .run(
            dir.path(),
            demx::engine::yade::script::SCRIPT,
            demx::engine::yade::script::DONE,
            None,
        )
        .expect("yade runs the broken script");
    let traj = demx::engine::yade::reader::read(&case, &script.layout, dir.path()).unwrap();
    let metrics = demx::verify::measure::metrics(&case, &traj, "yade", serde_json::Value::Null);

    let suite_path = dir.path().join("suite.toml");
    std::fs::write(
        &suite_path,
        format!(
            r#"version = 1
name = "broken"
[[entry]]
name = "plane"
case = {case_path:?}
engines = ["yade"]
[[entry.check]]
metric = "impact.restitution_normal"
reference = {{ analytic = "restitution" }}
tolerance = {{ absolute = 1.0e-3 }}
source = "docs/verification.md §2"
"#
        ),
    )
    .unwrap();
    let suite = Suite::load(&suite_path).unwrap();
    let runs = Runs {
        variants: vec![Variant {
            entry: 0,
            point: 0,
            sweep_value: None,
            label: String::new(),
            seed: 0,
            case,
            dir: dir.path().to_path_buf(),
        }],
        outcomes: vec![vec![(
            Engine::Yade,
            Outcome::Done {
                metrics,
                not_comparable: Vec::new(),
                wall_time_s: 0.0,
            },
        )]],
    };
    let cs = compare(&suite, &runs);
    assert_eq!(cs.len(), 1);
    let c = &cs[0];
    println!("{}: {}", c.name, c.reason);
    assert_eq!(c.status, Status::Fail);
    let e = c.values["yade"].unwrap();
    // docs/engines.md: without the doubling YADE gives 0.6457.
    assert!((e - 0.6457).abs() < 2e-3, "e = {e}");
    assert!(
        c.reason.contains("yade") && c.reason.contains("0.55") && c.reason.contains("allowed"),
        "unreadable: {}",
        c.reason
    );
}
