//! Hopper discharge, native (docs/verification.md §4; issue 5).
//!
//! A flat-bottomed bin discharging through a circular orifice empties at a constant rate once the
//! flow has started: the arch above the orifice, not the head of grains above it, sets the
//! rate, so the discharged mass is a straight line in time (R² > 0.99 over the steady window,
//! 20–80 % of the mass discharged), the rate does not depend on the fill height once it exceeds
//! about 1.2 bin widths (Janssen: the walls carry the weight above that), and over a series of
//! orifice sizes it follows Beverloo's law W = C ρ_b √g (D₀ − k d)^(5/2), C in 0.5–0.7
//! (Beverloo et al. 1961; Mankoc et al. 2007).
//!
//! Every case is the committed `verification/cases/hopper_quick.toml` with a few lines changed
//! (the grains, the contacts and the gate stay as committed); the metrics are the ones
//! `metrics.json` reports (`demx::verify::measure::discharge_spec`, `metrics::hopper`).

use crate::common;

use demx::engine::native;
use demx::metrics::hopper::{self, Discharge, Orifice};
use demx::run_folder::RunFolder;
use demx::verify::measure::discharge_spec;

/// The committed quick hopper case.
const QUICK: &str = include_str!("../../verification/cases/hopper_quick.toml");

/// Runs a hopper case natively on one thread and measures its discharge.
fn discharge(toml: &str) -> Discharge {
    let run = common::run_toml(toml, 1);
    let spec = discharge_spec(&run.case, &run.traj)
        .expect("the case has a bin")
        .expect("a discharge spec");
    hopper::measure(&run.traj, &spec).unwrap_or_else(|e| panic!("no discharge metrics: {e}"))
}

/// hopper_quick as committed (1200 spheres, d = 4 mm, bin W = 12 d, orifice D₀ = 7 d), with
/// snapshots every 5 ms instead of 10 ms so the steady window holds over 30 points: the
/// discharged mass is linear in time over the window, R² > 0.99 (docs/verification.md §4).
/// Measured: W = 0.162 kg/s, R² = 0.9996 over 0.075–0.245 s (35 points), ρ_b = 1471 kg/m³;
/// the curve is drawn in target/verification/hopper/quick_discharge.png.
#[test]
fn discharged_mass_is_linear_in_time() {
    let toml = common::edit(
        QUICK,
        "snapshot_interval = 0.01",
        "snapshot_interval = 0.005",
    );
    let d = discharge(&toml);
    let m = &d.metrics;
    println!(
        "W = {:.4} kg/s, R² = {:.5} over {:.3}–{:.3} s ({} points), {:.4} kg discharged, ρ_b = {:?}",
        m.discharge_rate_kg_s,
        m.discharge_r2,
        m.window_start_s,
        m.window_end_s,
        d.steady.points,
        m.discharged_mass_kg,
        m.bulk_density
    );
    hopper::plot_discharge(
        &common::artefact_dir("hopper").join("quick_discharge.png"),
        "hopper_quick (native): discharged mass",
        &d.curve,
        &d.steady,
    )
    .unwrap();
    assert!(d.steady.points >= 10, "too few points in the window");
    assert!(m.discharge_r2 > 0.99, "R² = {}", m.discharge_r2);
}

/// The straight line is a property of the flow, not of one packing's luck: hopper_quick filled
/// from three other insertion seeds (other packings, other arches) discharges linearly too,
/// R² > 0.99 over each steady window. Measured (2026-12-25): seeds 2, 3, 4: W = 0.1637,
/// 0.1648, 0.1753 kg/s (seed 1: 0.1627), R² = 0.99912, 0.99925, 0.99944 over 32–34 points; the
/// rate's spread between packings, up to 8 %, is why engines' rates are compared as ensembles
/// (docs/verification.md §4, the quick suite's `hopper` entry); the line is straight in each.
#[test]
fn discharge_is_linear_for_other_packings() {
    for seed in [2, 3, 4] {
        let toml = common::edit(QUICK, "seed = 1", &format!("seed = {seed}"));
        let toml = common::edit(
            &toml,
            "snapshot_interval = 0.01",
            "snapshot_interval = 0.005",
        );
        let d = discharge(&toml);
        let m = &d.metrics;
        println!(
            "seed {seed}: W = {:.4} kg/s, R² = {:.5} over {:.3}–{:.3} s ({} points)",
            m.discharge_rate_kg_s,
            m.discharge_r2,
            m.window_start_s,
            m.window_end_s,
            d.steady.points
        );
        assert!(
            d.steady.points >= 10,
            "seed {seed}: too few points in the window"
        );
        assert!(
            m.discharge_r2 > 0.99,
            "seed {seed}: R² = {}",
            m.discharge_r2
        );
    }
}

/// hopper_quick's bin (W = 48 mm = 12 d) with its orifice at D₀ = 5 d (20 mm, where these rates
/// were measured), filled with `count` spheres: the bin raised to 0.4 m and the insertion
/// cylinder to 0.36 m, settled for up to 1 s.
fn deep_bin(count: usize) -> String {
    let mut t = common::edit(QUICK, "count = 1200", &format!("count = {count}"));
    t = common::edit(&t, "orifice_width = 0.028", "orifice_width = 0.02");
    t = common::edit(
        &t,
        "outline = \"circle\", width = 0.028",
        "outline = \"circle\", width = 0.02",
    );
    t = common::edit(
        &t,
        "radius = 0.024, height = 0.09",
        "radius = 0.024, height = 0.36",
    );
    t = common::edit(
        &t,
        "width = 0.048, height = 0.07",
        "width = 0.048, height = 0.4",
    );
    common::edit(&t, "max_time = 0.5", "max_time = 1.0")
}

/// The rate does not depend on the fill height above 1.2 bin widths (docs/verification.md §4;
/// Mankoc et al. 2007): hopper_quick's bin with a 5 d orifice (W = 48 mm, narrow enough that a deep bed is
/// affordable) with 3000 and 4500 spheres, beds about 1.6 W and 2.3 W deep (1200 spheres make
/// 30 mm), each still above 1.4 W after the 0.3 s run; the two steady rates agree within 5 %.
///
/// Measured: W = 0.0592 kg/s (R² = 0.9942, ρ_b = 1500 kg/m³) with 3000 spheres and
/// 0.0576 kg/s (R² = 0.9950, ρ_b = 1485 kg/m³) with 4500, 2.7 % apart.
///
/// Ignored: settling the two deep beds takes about four minutes on one core.
#[test]
#[ignore]
fn rate_does_not_depend_on_fill_height() {
    let rates: Vec<(usize, f64)> = [3000, 4500]
        .into_iter()
        .map(|n| {
            let d = discharge(&deep_bin(n));
            println!(
                "{n} spheres: W = {:.4} kg/s, R² = {:.5}, ρ_b = {:?}",
                d.metrics.discharge_rate_kg_s, d.metrics.discharge_r2, d.metrics.bulk_density
            );
            assert!(d.metrics.discharge_r2 > 0.99);
            (n, d.metrics.discharge_rate_kg_s)
        })
        .collect();
    let spread = common::rel(rates[1].1, rates[0].1);
    println!("relative difference {spread:.4}");
    assert!(spread < 0.05, "rates {rates:?} differ by {spread}");
}

/// A flat-bottomed cylindrical bin W = 180 mm (45 d = D₀ + 30 d and 3 D₀ for the largest
/// orifice, Mankoc et al.'s conditions for a width-independent rate) holding 60 000 spheres
/// (a bed about 0.75 W deep: below 1.2 W, the fill-height condition traded for the width
/// conditions to stay affordable), orifices D₀/d = 5, 7.5, 10, 15; each run lasts long enough to
/// discharge about 0.12 kg (1400 spheres) by Beverloo's estimate, between 0.3 and 1 s: the
/// steady window then holds over 25 snapshots at the smallest orifice.
fn beverloo_case(d0: f64) -> String {
    let w_estimate = 0.58 * 1500.0 * 9.81f64.sqrt() * (d0 - 1.5 * 0.004f64).powf(2.5);
    let duration = (0.12 / w_estimate).clamp(0.3, 1.0);
    let mut t = common::edit(
        QUICK,
        "duration = 0.3",
        &format!("duration = {duration:.2}"),
    );
    t = common::edit(&t, "count = 1200", "count = 60000");
    t = common::edit(
        &t,
        "radius = 0.024, height = 0.09",
        "radius = 0.09, height = 0.6",
    );
    t = common::edit(&t, "max_time = 0.5", "max_time = 1.2");
    t = common::edit(
        &t,
        "width = 0.048, height = 0.07, orifice = \"circle\", orifice_width = 0.028",
        &format!("width = 0.18, height = 0.62, orifice = \"circle\", orifice_width = {d0}"),
    );
    t = common::edit(
        &t,
        "outline = \"circle\", width = 0.028",
        &format!("outline = \"circle\", width = {d0}"),
    );
    common::edit(&t, "point = [0.0, 0.0, -0.1]", "point = [0.0, 0.0, -0.3]")
}

/// Beverloo's law over four orifice sizes D₀/d = 5, 7.5, 10, 15 in a 3-D flat-bottomed bin
/// (docs/verification.md §4): the exponent fitted freely on ln W against ln(D₀ − k d) is 2.5 ± 0.15
/// and C, with the bulk density measured before opening, lies in 0.5–0.7. Writes the discharge
/// curves of the series and the Beverloo line to target/verification/hopper.
///
/// The bed is settled once, on the gate of the smallest orifice, and every orifice opens under
/// that same packing: the floor is one plane, so a larger hole only takes away floor under
/// spheres that the gate held, which is what opening it does. Four settlings would cost as much
/// again as the four discharges and differ only by the packing's chance.
///
/// Measured (2026-12-14, 2 threads, 78 min wall and 65 CPU-minutes on the shared 2-core
/// machine): ρ_b = 1518 kg/m³; W = 0.0589, 0.2124, 0.5054, 1.7338 kg/s at D₀/d = 5, 7.5, 10, 15
/// (R² 0.9992, 0.9997, 0.9993, 0.99995 over their steady windows); C = 0.543, k = 1.64, free
/// exponent 2.447 (R² 0.9989 on ln W against ln(D₀ − k d)).
///
/// Ignored: 60 000 spheres, one settling and four discharges of 1 + 0.5 + 0.3 + 0.3 s.
#[test]
#[ignore]
fn beverloo_series() {
    std::env::set_var("DEMX_QUIET", "1");
    let d = 0.004;
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let work = tempfile::tempdir().unwrap();
    let load = |d0: f64| common::load_in(work.path(), &beverloo_case(d0)).unwrap();
    let started = std::time::Instant::now();
    let settled = {
        let case = load(5.0 * d);
        let folder = RunFolder::create(&work.path().join("settle"), true).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| native::settle(&case, &folder)).unwrap()
    };
    println!(
        "settled {} spheres in {:.0} s",
        settled.spheres.len(),
        started.elapsed().as_secs_f64()
    );
    let runs: Vec<(f64, Discharge)> = [5.0, 7.5, 10.0, 15.0]
        .into_iter()
        .map(|ratio| {
            let d0 = ratio * d;
            let mut case = load(d0);
            case.spheres = settled.spheres.clone();
            case.settle = None;
            let started = std::time::Instant::now();
            let folder = RunFolder::create(&work.path().join(format!("d0_{ratio}")), true).unwrap();
            let (traj, _) = native::run(&case, &folder, threads).unwrap();
            let spec = discharge_spec(&case, &traj).unwrap().unwrap();
            let run = hopper::measure(&traj, &spec).unwrap();
            println!(
                "D0 = {ratio} d: W = {:.4} kg/s, R² = {:.5} over {:.3}–{:.3} s, {:.3} kg \
                 discharged, ρ_b = {:?} ({:.0} s, {:.2e} particle-steps/s)",
                run.metrics.discharge_rate_kg_s,
                run.metrics.discharge_r2,
                run.metrics.window_start_s,
                run.metrics.window_end_s,
                run.metrics.discharged_mass_kg,
                run.metrics.bulk_density,
                started.elapsed().as_secs_f64(),
                (case.spheres.len() as f64 * case.steps as f64) / started.elapsed().as_secs_f64()
            );
            (d0, run)
        })
        .collect();
    let points: Vec<(f64, f64)> = runs
        .iter()
        .map(|(d0, r)| (*d0, r.metrics.discharge_rate_kg_s))
        .collect();
    let densities: Vec<f64> = runs
        .iter()
        .map(|(_, r)| r.metrics.bulk_density.expect("a bulk density"))
        .collect();
    let rho_b = densities.iter().sum::<f64>() / densities.len() as f64;
    let fit = hopper::beverloo_fit(&points, rho_b, 9.81, d, Orifice::Circular).unwrap();
    println!(
        "ρ_b = {rho_b:.1} kg/m³: C = {:.3}, k = {:.2}, free exponent {:.3} (R² {:.4})",
        fit.c, fit.k, fit.exponent, fit.exponent_r2
    );
    let dir = common::artefact_dir("hopper");
    let curves: Vec<(String, &hopper::DischargeCurve)> = runs
        .iter()
        .map(|(d0, r)| (format!("D0 = {:.1} d", d0 / d), &r.curve))
        .collect();
    hopper::plot_discharge_series(
        &dir.join("beverloo_discharge.png"),
        "Orifice series (native): discharged mass",
        &curves,
    )
    .unwrap();
    hopper::plot_beverloo(
        &dir.join("beverloo_fit.png"),
        "Orifice series (native): Beverloo fit",
        &points,
        &fit,
    )
    .unwrap();
    for (_, r) in &runs {
        assert!(r.metrics.discharge_r2 > 0.99);
    }
    assert!(
        (fit.exponent - 2.5).abs() <= 0.15,
        "exponent {}",
        fit.exponent
    );
    assert!((0.5..=0.7).contains(&fit.c), "C = {}", fit.c);
}
