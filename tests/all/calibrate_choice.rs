//! `demx calibrate` with a discrete choice (issue 19, item 4): the Hertz law's tangential model
//! as a `[[choice]]`, μ fitted under each model in turn, the lowest χ² chosen, and every
//! model's fit reported (docs/calibration.md, "Discrete choices").
//!
//! The case is Chung & Ooi's test 4 (verification/cases/chung_ooi_test4.toml: an aluminium-oxide
//! sphere, R = 2.5 mm, at 3.9 m/s on a rigid plane), whose oblique impacts separate the models
//! in micro-slip (θ ≤ 20°) and pin μ in gross sliding (θ = 40°: e_t = 1 − μ(1 + e) cot θ, as
//! tests/all/chung_ooi.rs checks), docs/verification.md §1.

use crate::calibrate_fit::{calibrate, repo};
use crate::chung_ooi_micro_slip::with_tangential;
use crate::common;

use common::{edit, run_toml};

/// The committed test 4 case's velocity, as its file writes it.
const VELOCITY: &str = "velocity = [0.339907397, 0.0, -3.885159323]";

/// The sphere's velocity at 3.9 m/s, `deg` from the normal.
fn velocity(deg: f64) -> [f64; 3] {
    let th = deg.to_radians();
    [3.9 * th.sin(), 0.0, -3.9 * th.cos()]
}

/// A spec fitting μ of test 4 under `models`, to e_t and ω′ `measured` at `angles`.
fn spec(models: &[&str], angles: &[f64], measured: &[(f64, f64)]) -> String {
    let list = |v: Vec<String>| v.join(", ");
    let values = list(
        angles
            .iter()
            .map(|&a| format!("{:?}", velocity(a)))
            .collect(),
    );
    let at = list(angles.iter().map(|a| format!("{a:?}")).collect());
    let sweep = format!(
        "sweep = {{ key = \"particles.0.spheres.0.velocity\", values = [{values}], at = [{at}], label = \"θ (°)\" }}"
    );
    let et = list(measured.iter().map(|m| format!("{:e}", m.0)).collect());
    let spin = list(measured.iter().map(|m| format!("{:e}", m.1)).collect());
    let models = list(models.iter().map(|m| format!("{m:?}")).collect());
    format!(
        r#"version = 1
name = "hidden_model"

[cases]
test4 = {case:?}

[[parameter]]
name = "mu"
min = 0.05
max = 0.3
keys = {{ test4 = ["interaction.0.friction"] }}

[[choice]]
name = "tangential"
values = [{models}]
keys = {{ test4 = ["contact.tangential.model"] }}

[[target]]
name = "tangential_restitution"
case = "test4"
metric = "impact.restitution_tangential"
{sweep}
measured = [{et}]
sigma = 0.003

[[target]]
name = "rebound_spin"
case = "test4"
metric = "impact.spin_after"
{sweep}
measured = [{spin}]
sigma = 3.5

[fit]
budget = 30
tolerance = 1.0e-6
"#,
        case = repo("verification/cases/chung_ooi_test4.toml")
            .display()
            .to_string(),
    )
}

/// Measurements made natively with Mindlin–Deresiewicz at a hidden μ = 0.12 (the case has
/// 0.092), at θ = 5°, 10°, 20° (micro-slip) and 40° (gross sliding), with the sigmas of the
/// paper's digitised curves (0.003 on e_t, 3.5 rad/s on ω′: docs/verification.md §1). Fitted
/// under `history` and `mindlin_deresiewicz`, the calibration must choose Mindlin–Deresiewicz
/// with μ within 1 % of 0.12 and every point reached; the total spring, whose e_t at 5° is
/// ~0.2 higher than Mindlin–Deresiewicz's (docs/verification.md §1, "Micro-slip: what the
/// models give"), cannot reach the micro-slip points at any μ, and its χ² must be far above.
/// Both fits are reported in calibration.json; the fitted case carries the chosen model, and
/// LIGGGHTS' and YADE's translations of it are refused with the reason, not missing.
///
/// Cost: 4 impacts per evaluation, ≤ 30 evaluations and the Jacobian per model: ~260 short
/// runs, 20–60 s on two cores.
#[test]
fn calibration_chooses_the_tangential_model_that_made_the_measurements() {
    let (mu, model) = (0.12, "mindlin_deresiewicz");
    let angles = [5.0, 10.0, 20.0, 40.0];
    let case = std::fs::read_to_string(repo("verification/cases/chung_ooi_test4.toml")).unwrap();
    let hidden = edit(
        &with_tangential(&case, model),
        "friction = 0.092",
        &format!("friction = {mu}"),
    );
    let measured: Vec<(f64, f64)> = angles
        .iter()
        .map(|&a| {
            let at = format!("velocity = {:?}", velocity(a));
            let m = run_toml(&edit(&hidden, VELOCITY, &at), 1).impact();
            (m.restitution_tangential.unwrap(), m.spin_after.unwrap())
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("spec.toml");
    std::fs::write(&path, spec(&["history", model], &angles, &measured)).unwrap();
    let out = dir.path().join("out");
    let (code, msg) = calibrate(&[path.as_os_str(), "--out".as_ref(), out.as_os_str()]);
    println!("{msg}");
    assert_eq!(code, Some(0), "{msg}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("calibration.json")).unwrap())
            .unwrap();
    assert_eq!(report["chosen"]["tangential"], model, "{report:#}");
    let fitted = report["parameters"][0]["value"].as_f64().unwrap();
    assert!(common::rel(fitted, mu) < 0.01, "μ = {fitted}, hidden {mu}");
    let choices = report["choices"].as_array().unwrap();
    assert_eq!(choices.len(), 2);
    let chi2 = |m: &str| {
        let c = choices
            .iter()
            .find(|c| c["choice"]["tangential"] == m)
            .unwrap();
        (c["chi2"].as_f64().unwrap(), c["reached"].as_bool().unwrap())
    };
    let (md, md_reached) = chi2(model);
    let (total, total_reached) = chi2("history");
    assert!(md_reached && !total_reached, "{choices:#?}");
    assert!(total > 100.0 * md.max(1.0), "χ² history {total}, MD {md}");
    assert!(msg.contains("← chosen"), "{msg}");
    let fitted_case = std::fs::read_to_string(out.join("fitted/test4.toml")).unwrap();
    assert!(fitted_case.contains("mindlin_deresiewicz"), "{fitted_case}");
    assert!(
        msg.contains("fitted case test4: no LIGGGHTS translation"),
        "{msg}"
    );
    assert!(
        msg.contains("fitted case test4: no YADE translation"),
        "{msg}"
    );
    assert!(out.join("choices/tangential-history/evals").exists());
}
