//! Issue 19: Chung & Ooi (2011) tests 4–6 over their whole range, micro-slip included, for each
//! tangential model of the Hertz law (src/physics/contact/laws.rs), against the paper's
//! digitised curves (src/verify/published.rs; docs/verification.md §1, "The micro-slip
//! references" and "Micro-slip: what the models give").
//!
//! Each curve is run at the paper's nominal abscissae on tests/all/chung_ooi.rs's set-ups
//! (Δt = t_c/2000, the "rigid" plane 10⁶ × stiffer). What is asserted:
//!
//! - in gross sliding (test 4 above 32.5°, test 5 above Ψ = 7) every model meets every
//!   published point within 2.5 %, or within the curve's reading where that is wider
//!   ([`published::Curve::reading`]);
//! - the results are converged in Δt at the micro-slip points (t_c/2000 against t_c/8000);
//! - they obey the similarity the benchmark's normalisation rests on: test 4's set-up with
//!   steel's ν and e = 1 gives test 5's Rω′/(μ v_n) at the same Ψ;
//! - the published curves do not: at Ψ = tan 5°/0.092, the one point tests 4 and 5 share,
//!   test 4's series and test 5's two series differ by a factor of 5 to 9 where ν and e move
//!   every model's value by a factor of 2.2 at most. No contact law follows both curves there,
//!   which is why no point-by-point tolerance is asserted in micro-slip: the tables and the
//!   whole-curve errors are printed (and written to `target/verification/chung_ooi_micro_slip/`
//!   as CSV and PNG, one line per model, the paper's points as points).
//!
//! `cargo test --release --test all chung_ooi_micro_slip -- --nocapture` prints them.

use crate::chung_ooi::{plane_case, write_csv, AL_ALLOY, AL_OXIDE, STEEL};
use crate::common;
use demx::metrics::impact::ImpactMetrics;
use demx::plot::{line_chart, Series};
use demx::verify::published::{self, Curve, Ordinate};

/// The Hertz law's tangential models (`[contact] tangential.model`).
pub(crate) const MODELS: [&str; 4] = [
    "history",
    "mindlin_rescale",
    "mindlin_rescale_force",
    "mindlin_deresiewicz",
];

/// The case text with `[contact] tangential = { model = "<model>" }`.
pub(crate) fn with_tangential(toml: &str, model: &str) -> String {
    toml.replacen(
        "[contact]\n",
        &format!("[contact]\ntangential = {{ model = \"{model}\" }}\n"),
        1,
    )
}

/// Test 4: the aluminium-oxide sphere R = 2.5 mm at 3.9 m/s, `deg` from the normal, μ = 0.092,
/// e = 0.98.
fn test4(deg: f64) -> String {
    let th = deg.to_radians();
    let vel = [3.9 * th.sin(), 0.0, -3.9 * th.cos()];
    plane_case("mst4", &AL_OXIDE, 2.5e-3, vel, [0.0; 3], 0.092, 0.98, true)
}

/// Test 5: the steel sphere R = 10 µm at v_n = 5 m/s and v_t = Ψ μ v_n, μ = 0.3, e = 1.
fn test5(psi: f64) -> String {
    let vel = [psi * 0.3 * 5.0, 0.0, -5.0];
    plane_case("mst5", &STEEL, 10e-6, vel, [0.0; 3], 0.3, 1.0, true)
}

/// Test 6: the Al-alloy sphere R = 0.1 m at v_n = 0.2 m/s spinning at ω₀ with
/// x = 3.5 μ (1 + e) v_n/(R ω₀), μ = 0.4, e = 0.5, normal force clipped (tests/all/chung_ooi.rs
/// says why).
fn test6(x: f64) -> String {
    let w0 = 3.5 * 0.4 * 1.5 * 0.2 / (0.1 * x);
    plane_case(
        "mst6",
        &AL_ALLOY,
        0.1,
        [0.0, 0.0, -0.2],
        [0.0, w0, 0.0],
        0.4,
        0.5,
        false,
    )
}

/// The case of `curve` at the nominal abscissa `x`.
fn case_at(curve: &Curve, x: f64) -> String {
    match curve.ordinate {
        Ordinate::TangentialRestitution | Ordinate::ReboundSpin | Ordinate::ReboundAngle => {
            test4(x)
        }
        Ordinate::ScaledReboundSpin | Ordinate::ScaledReboundSlip => test5(x),
        Ordinate::ContactPointRestitution => test6(x),
    }
}

/// A run's value in the paper's units for the ordinate of `curve` (test 5 scaled by μ v_n/R
/// and μ: R = 10 µm, μ = 0.3, v_n = 5 m/s).
fn paper_value(curve: &Curve, m: &ImpactMetrics) -> f64 {
    match curve.ordinate {
        Ordinate::TangentialRestitution => m.restitution_tangential.unwrap(),
        Ordinate::ReboundSpin => m.spin_after.unwrap(),
        Ordinate::ReboundAngle => m.rebound_angle_deg.unwrap(),
        Ordinate::ScaledReboundSpin => 10e-6 * m.spin_after.unwrap() / (0.3 * 5.0),
        Ordinate::ScaledReboundSlip => m.rebound_angle_deg.unwrap().to_radians().tan() / 0.3,
        Ordinate::ContactPointRestitution => m.restitution_contact_point.unwrap(),
    }
}

/// Whether the nominal abscissa `x` of `curve` lies in the rigid-body gross-sliding range of
/// its test (test 6: none asserted, its clipped rebound is not the paper's e).
fn sliding(curve: &Curve, x: f64) -> bool {
    match curve.ordinate {
        Ordinate::TangentialRestitution | Ordinate::ReboundSpin | Ordinate::ReboundAngle => {
            x.to_radians().tan() > 3.5 * 0.092 * 1.98
        }
        Ordinate::ScaledReboundSpin | Ordinate::ScaledReboundSlip => x > 7.0,
        Ordinate::ContactPointRestitution => false,
    }
}

/// One model's run at each nominal abscissa of `curve` that has a published point (test 5's
/// FEM series starts at Ψ = 0, a normal impact): (x, model, reference).
fn sweep(curve: &Curve, model: &str) -> Vec<(f64, f64, f64)> {
    published::nominal(curve)
        .into_iter()
        .filter(|&x| x > 0.0)
        .filter_map(|x| {
            let reference = curve.at_nominal(x)?;
            let run = common::run_toml(&with_tangential(&case_at(curve, x), model), 1);
            Some((x, paper_value(curve, &run.impact()), reference))
        })
        .collect()
}

#[test]
fn chung_ooi_micro_slip_tests_4_to_6_for_every_tangential_model() {
    let dir = common::artefact_dir("chung_ooi_micro_slip");
    let mut failures = Vec::new();
    for curve in &published::CURVES {
        let label = curve.ordinate.label();
        println!(
            "\n{} — {label} against {}",
            curve.series,
            curve.abscissa.label()
        );
        let runs: Vec<Vec<(f64, f64, f64)>> = MODELS.iter().map(|m| sweep(curve, m)).collect();
        let mut header = format!("{:>9} {:>10}", "x", "paper");
        for m in MODELS {
            header += &format!(" {m:>22}");
        }
        println!("{header}");
        let mut rows = Vec::new();
        for k in 0..runs[0].len() {
            let (x, _, reference) = runs[0][k];
            let mut line = format!("{x:9.4} {reference:10.4}");
            let mut row = vec![x, reference];
            for (model, run) in MODELS.iter().zip(&runs) {
                let value = run[k].1;
                let off = value - reference;
                line += &format!(" {value:10.4} ({:+7.2} %)", 100.0 * off / reference.abs());
                row.push(value);
                let bound = (0.025 * reference.abs()).max(curve.reading);
                if sliding(curve, x) && off.abs() > bound {
                    failures.push(format!(
                        "{}: {model} at {x}: {value} against {reference}",
                        curve.name
                    ));
                }
            }
            println!("{line}{}", if sliding(curve, x) { "  sliding" } else { "" });
            rows.push(row);
        }
        let mut errors = String::from("whole-curve error Σ|Δ|/Σ|ref|:");
        for (model, run) in MODELS.iter().zip(&runs) {
            let pairs: Vec<(f64, f64)> = run.iter().map(|&(_, m, r)| (m, r)).collect();
            let e = published::aggregate_error(&pairs).unwrap();
            errors += &format!(" {model} {:.2} %", 100.0 * e);
        }
        println!("{errors}");
        write_csv(
            &dir.join(format!("{}.csv", curve.name)),
            &format!("x,paper,{}", MODELS.join(",")),
            &rows,
        );
        let mut series: Vec<Series> = MODELS
            .iter()
            .zip(&runs)
            .map(|(m, run)| Series::line(*m, run.iter().map(|&(x, v, _)| (x, v)).collect()))
            .collect();
        series.push(Series::points(
            format!("{} (digitised)", curve.series),
            runs[0].iter().map(|&(x, _, r)| (x, r)).collect(),
        ));
        let png = dir.join(format!("{}.png", curve.name));
        line_chart(&png, curve.series, curve.abscissa.label(), label, &series)
            .unwrap_or_else(|e| panic!("cannot plot {}: {e}", png.display()));
    }
    assert!(
        failures.is_empty(),
        "gross-sliding points off the paper's by more than 2.5 % (or its reading):\n{}",
        failures.join("\n")
    );
}

/// `toml` with its time step divided by `k` (the run as long).
fn finer(toml: &str, k: f64) -> String {
    let line = toml.lines().find(|l| l.starts_with("dt = ")).expect("dt");
    let dt: f64 = line["dt = ".len()..].parse().expect("a number");
    common::edit(toml, line, &format!("dt = {:e}", dt / k))
}

/// Where a model misses a published micro-slip point, it misses by its law, not by its time
/// step: at test 4's 5°, 10° and 20° (e_t, ω′, θ′) and test 5's Ψ = 2/3 and 7/3 (Rω′/(μ v_n)),
/// the time-step error of the t_c/2000 result, estimated from t_c/8000 as a first-order one,
/// (4/3)|x(t_c/2000) − x(t_c/8000)|, is under a quarter of the miss wherever the miss exceeds
/// the comparison's tolerance (2.5 % or the curve's reading). The schemes converge at first
/// order in Δt (LAMMPS' rescale of ξ before the step's increment, the branches' θ taken at the
/// step's start): `mindlin_rescale` is the slowest, 4.4 % on ω′ at 5° between the two steps.
#[test]
fn chung_ooi_micro_slip_misses_are_not_time_step_errors() {
    let point = |name: &str, x: f64| published::curve(name).unwrap().at_nominal(x).unwrap();
    for model in MODELS {
        let mut checked = 0;
        for (curve, x) in [
            ("chung_ooi_test4_tangential_restitution", 5.0),
            ("chung_ooi_test4_rebound_spin", 5.0),
            ("chung_ooi_test4_rebound_angle", 5.0),
            ("chung_ooi_test4_tangential_restitution", 10.0),
            ("chung_ooi_test4_rebound_spin", 10.0),
            ("chung_ooi_test4_rebound_angle", 10.0),
            ("chung_ooi_test4_rebound_spin", 20.0),
            ("chung_ooi_test4_rebound_angle", 20.0),
            ("chung_ooi_test5_rebound_spin", 2.0 / 3.0),
            ("chung_ooi_test5_rebound_spin", 7.0 / 3.0),
        ] {
            let c = published::curve(curve).unwrap();
            let toml = with_tangential(&case_at(c, x), model);
            let coarse = paper_value(c, &common::run_toml(&toml, 1).impact());
            let fine = paper_value(c, &common::run_toml(&finer(&toml, 4.0), 1).impact());
            let reference = point(curve, x);
            let step_error = 4.0 / 3.0 * (coarse - fine).abs();
            let miss = (coarse - reference).abs();
            let tolerance = (0.025 * reference.abs()).max(c.reading);
            println!(
                "{model} {curve} at {x:.3}: {coarse:.5} (t_c/8000 {fine:.5}), paper {reference:.5}: miss {miss:.4}, step error {step_error:.4}"
            );
            if miss > tolerance {
                checked += 1;
                assert!(
                    step_error < miss / 4.0,
                    "{model} {curve} at {x}: the time step accounts for {step_error} of a miss of {miss}"
                );
            }
        }
        assert!(checked > 0, "{model} misses no point: nothing was checked");
    }
}

/// Rω′/(μ v_n) after an impact at Ψ of test 4's set-up (radius 2.5 mm, 3.9 m/s, μ = 0.092) with
/// Poisson's ratio `nu` and restitution `e`, and of test 5's (steel, 10 µm, 5 m/s, μ = 0.3, e = 1).
fn scaled_spins(model: &str, deg: f64, nu: f64, e: f64) -> (f64, f64) {
    let th = deg.to_radians();
    let mat = demx_mat(nu);
    let vel = [3.9 * th.sin(), 0.0, -3.9 * th.cos()];
    let t4 = plane_case("sim4", &mat, 2.5e-3, vel, [0.0; 3], 0.092, e, true);
    let w4 = common::run_toml(&with_tangential(&t4, model), 1)
        .impact()
        .spin_after
        .unwrap();
    let psi = th.tan() / 0.092;
    let w5 = common::run_toml(&with_tangential(&test5(psi), model), 1)
        .impact()
        .spin_after
        .unwrap();
    (
        2.5e-3 * w4 / (0.092 * 3.9 * th.cos()),
        10e-6 * w5 / (0.3 * 5.0),
    )
}

/// Test 4's aluminium oxide with Poisson's ratio `nu`.
fn demx_mat(nu: f64) -> crate::chung_ooi::Mat {
    crate::chung_ooi::Mat {
        poisson: nu,
        ..AL_OXIDE
    }
}

/// The benchmark normalises by Ψ = v_t/(μ v_n) because an elastic Hertz–Mindlin impact depends
/// on nothing else but ν, e and the sphere's mass distribution: the contact law's own
/// similarity, which each model keeps (test 4's set-up at steel's ν = 0.3 and e = 1 gives test
/// 5's Rω′/(μ v_n) within 1e-3 at Ψ = tan 5°/0.092 = 0.951). Test 4's own ν = 0.23 and e = 0.98
/// move each model's value by a factor of at most 2.2 (the total spring's; 1.5 for the
/// others). The paper's curves at that Ψ: test 4's ω′ = −19.27 rad/s is Rω′/(μ v_n) = −0.135,
/// test 5's steel series −1.25 and its FEM series −0.72, factors of 9 and 5 apart. So no model
/// can meet both tests there, and a point-by-point micro-slip tolerance would be asserting one
/// of two inconsistent references.
#[test]
fn chung_ooi_tests_4_and_5_are_one_curve_for_each_model_but_not_in_the_paper() {
    let deg = 5.0_f64;
    let psi = deg.to_radians().tan() / 0.092;
    for model in MODELS {
        let (same4, same5) = scaled_spins(model, deg, STEEL.poisson, 1.0);
        assert!(
            common::rel(same4, same5) < 1e-3,
            "{model}: test 4's set-up {same4} against test 5's {same5}"
        );
        let (own4, own5) = scaled_spins(model, deg, AL_OXIDE.poisson, 0.98);
        let factor = (own4 / own5).max(own5 / own4);
        println!(
            "{model} at Ψ {psi:.4}: Rω′/(μ v_n) test 4 {own4:.4} (at ν 0.3, e 1: {same4:.4}), test 5 {own5:.4}: factor {factor:.2}"
        );
        assert!(factor < 2.5, "{model}: ν and e alone move it by {factor}");
    }
    let spin4 = published::curve("chung_ooi_test4_rebound_spin").unwrap();
    let paper4 = 2.5e-3 * spin4.at_nominal(deg).unwrap() / (0.092 * 3.9 * deg.to_radians().cos());
    for name in [
        "chung_ooi_test5_rebound_spin",
        "chung_ooi_test5_rebound_spin_fem",
    ] {
        let paper5 = published::curve(name).unwrap().interpolate(psi).unwrap();
        let factor = paper5 / paper4;
        println!("paper at Ψ {psi:.4}: test 4 {paper4:.4}, {name} {paper5:.4}: factor {factor:.2}");
        assert!(factor > 4.0, "{name}: {paper5} against test 4's {paper4}");
    }
}
