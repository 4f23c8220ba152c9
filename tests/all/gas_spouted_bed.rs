//! The seed's spouted bed (Yuan 1999, figure 3; docs/design.md "spouted bed"; docs/verification.md §6):
//! 800 polystyrene spheres (d = 9 mm, ρ_p = 1042 kg/m³) in a thin column 150 mm wide with a
//! central jet, `verification/cases/gas_spouted_bed.toml`.
//!
//! Spouted beds (Mathur & Epstein 1974, *Spouted Beds*, ch. 2–4) show, and these tests check:
//! - below the minimum spouting velocity U_ms the jet only opens a cavity over the orifice: no
//!   spout reaches the surface, no fountain, the annulus stays put;
//! - above it a spout stays open through the bed, particles rise in it at a fraction of the jet
//!   velocity, a fountain stands above the surface, and the annulus moves down (the circulation);
//! - while spouting, the bed's pressure drop is below its weight per area (ΔP_s/(W/A) ≈ 0.6–0.8
//!   in conical and flat-based beds: the spout carries its particles up on the jet's momentum and
//!   the annulus is not fluidised).
//!
//! U_ms is Mathur & Gishler's (1955): (d/D_c)(D_i/D_c)^(1/3) √(2 g H (ρ_p − ρ_g)/ρ_g), with the
//! column's and the slot's widths as D_c and D_i and the measured bed depth as H; the two
//! default runs sit at 0.6 and 1.8 times it (H the still and the spouting bed's depth), so they
//! bracket the minimum spouting velocity where the correlation puts it. The spouting run's ΔP
//! must lie in Mathur & Epstein's band for spouting beds, 0.6–0.8 W/A (docs/verification.md §6).
//! Measured (2026-12-25, the bed settled on its fastest sphere and a still top): at 0.59 U_ms
//! (H = 0.136 m) no spout (open 0 %), fountain 0.0086 m, annulus still, ΔP = 0.251 W/A; at
//! 1.78 U_ms the spout is open 79 % of 2–4 s, spout 0.182 m in a 0.195 m bed, fountain
//! 0.046 m, particles +0.496 m/s up the spout and −0.097 m/s down the annulus, ΔP = 496 Pa =
//! 0.644 W/A. On 2026-12-19 the same run gave open 99 %, spout 0.189 m in a 0.189 m bed, ΔP
//! 0.628 W/A: the spouting run is one packing of a chaotic flow, and a change of its last bits
//! since then (not bisected) moved it; the open fraction is near its 75 % threshold on this
//! packing. The two default runs take 11 s of wall time on the 2-core machine:
//! `cargo test --release --test all gas_spouted_bed:: -- --nocapture`. The sweep of
//! the onset and the k–ε run are `#[ignore]`d (minutes): add `--ignored`.

use crate::common;

use std::path::Path;

use demx::case::Case;
use demx::engine::native;
use demx::fluid::spout::SpoutMetrics;
use demx::run_folder::RunFolder;

const CASE: &str = include_str!("../../verification/cases/gas_spouted_bed.toml");
const D: f64 = 9e-3;
const RHO: f64 = 1.2;
const RHO_P: f64 = 1042.0;
const G: f64 = 9.81;
/// Column width, slot width (m), background velocity (m/s): as in the case.
const WIDTH: f64 = 0.15;
const SLOT: f64 = 0.03;
const BACKGROUND: f64 = 0.5;

/// Mathur & Gishler's (1955) minimum spouting velocity for a bed `h` deep, m/s.
fn mathur_gishler(h: f64) -> f64 {
    (D / WIDTH) * (SLOT / WIDTH).powf(1.0 / 3.0) * (2.0 * G * h * (RHO_P - RHO) / RHO).sqrt()
}

/// Runs the case with the jet at `jet` m/s, copies its pictures to target/verification/gas, and
/// returns the spout metrics, the bed's weight per area and the superficial velocity.
fn spouted(jet: f64, tag: &str) -> (SpoutMetrics, f64, f64) {
    let (m, w_a, u, _) = spouted_in(CASE, jet, tag);
    (m, w_a, u)
}

/// [`spouted`] for the case text `case`, with the settled bed's depth (the 95th percentile of
/// the particle tops of the settled packing, m) last.
fn spouted_in(case: &str, jet: f64, tag: &str) -> (SpoutMetrics, f64, f64, f64) {
    std::env::set_var("DEMX_QUIET", "1");
    let toml = common::edit(case, "velocity = 16.0", &format!("velocity = {jet:?}"));
    let dir = tempfile::tempdir().unwrap();
    let case = common::load_in(dir.path(), &toml).expect("the case loads");
    let run = dir.path().join("run");
    let folder = RunFolder::create(&run, true).unwrap();
    let (_, stats) = native::run(&case, &folder, 1).unwrap_or_else(|e| panic!("run failed: {e}"));
    drop(folder);
    // The run log's counters (gas steps: what the k–ε model's step limit costs).
    let log = std::fs::read_to_string(run.join("run.log")).unwrap();
    for line in log
        .lines()
        .filter(|l| l.starts_with("gas: ") && l.contains("advances"))
    {
        println!("{tag}: {line}");
    }
    let packing = demx::io::packing::read_packing(&run.join("packing.csv")).unwrap();
    let mut tops: Vec<f64> = packing.iter().map(|s| s.position[2] + s.radius).collect();
    tops.sort_by(f64::total_cmp);
    let settled = tops[(tops.len() - 1) * 95 / 100];
    let gas = stats.gas.expect("gas metrics");
    let out = common::artefact_dir("gas");
    for entry in std::fs::read_dir(run.join("plots")).unwrap().flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        std::fs::copy(entry.path(), out.join(format!("spouted_{tag}_{name}"))).unwrap();
    }
    let u = SLOT / WIDTH * jet + (1.0 - SLOT / WIDTH) * BACKGROUND;
    (
        gas.spout.expect("spout metrics"),
        gas.bed.weight_per_area,
        u,
        settled,
    )
}

fn report(tag: &str, m: &SpoutMetrics, u: f64, u_ms: f64) {
    println!(
        "{tag}: U = {u:.3} m/s = {:.2} U_ms (U_ms = {u_ms:.3} m/s, H = {:.4} m); spout open {:.0} % \
         of {:.1}–{:.1} s, spout height {:.4} m, fountain {:.4} m; particles {:+.3} m/s in the \
         spout, {:+.4} m/s in the annulus; ΔP = {:.1} Pa = {:.3} W/A",
        u / u_ms,
        m.bed_height,
        100.0 * m.open_fraction,
        m.window_s[0],
        m.window_s[1],
        m.spout_height,
        m.fountain_height,
        m.spout_velocity,
        m.annulus_velocity,
        m.pressure_drop,
        m.pressure_drop_over_weight
    );
}

#[test]
fn the_case_is_the_committed_one() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("verification/cases/gas_spouted_bed.toml");
    let case = Case::load(&path).expect("the spouted-bed case loads");
    assert_eq!(
        case.file.gas.as_ref().unwrap().inlet.jet.unwrap().velocity,
        16.0
    );
}

/// Jet at 3 m/s: U = 1.0 m/s ≈ 0.6 U_ms. No spout, no fountain, a still annulus.
#[test]
fn no_spout_below_minimum_spouting() {
    let (m, _, u) = spouted(3.0, "below");
    let u_ms = mathur_gishler(m.bed_height);
    report("below U_ms", &m, u, u_ms);
    assert!(u < 0.7 * u_ms, "U = {u} is not below U_ms = {u_ms}");
    assert!(
        m.open_fraction < 0.05,
        "the spout broke through {} of the time",
        m.open_fraction
    );
    // A still bed's highest top lies about a diameter above the 95th percentile.
    assert!(
        m.fountain_height < 1.5 * D,
        "fountain {} m",
        m.fountain_height
    );
    assert!(
        m.annulus_velocity.abs() < 2e-3,
        "annulus moves at {} m/s",
        m.annulus_velocity
    );
}

/// Jet at 16 m/s: U = 3.6 m/s ≈ 2.1 U_ms of the settled bed (1.8 of the spouting one). A spout
/// open through the bed (three quarters of the time at least), a fountain, particles
/// up the spout and down the annulus, and ΔP below the bed's weight per area, in Mathur &
/// Epstein's band for spouting beds, 0.6–0.8 W/A (docs/verification.md §6).
#[test]
fn stable_spout_with_fountain_and_annulus_circulation() {
    let (m, w_a, u) = spouted(16.0, "above");
    let u_ms = mathur_gishler(m.bed_height);
    report("above U_ms", &m, u, u_ms);
    assert!(u > 1.5 * u_ms, "U = {u} is not above U_ms = {u_ms}");
    assert_spouts(&m, w_a);
    assert!(
        (0.6..=0.8).contains(&m.pressure_drop_over_weight),
        "ΔP = {} W/A, outside the spouting band 0.6–0.8",
        m.pressure_drop_over_weight
    );
}

/// A stable spout: open over 75 % of the time, a fountain above three diameters, particles up
/// the spout and down the annulus, and ΔP below the bed's weight per area `w_a`.
fn assert_spouts(m: &SpoutMetrics, w_a: f64) {
    assert!(
        m.open_fraction > 0.75,
        "the spout is open {} of the time",
        m.open_fraction
    );
    assert!(
        m.fountain_height > 3.0 * D,
        "fountain {} m",
        m.fountain_height
    );
    assert!(
        m.spout_velocity > 0.2,
        "spout particles move at {} m/s",
        m.spout_velocity
    );
    assert!(
        m.annulus_velocity < -5e-3,
        "annulus particles move at {} m/s",
        m.annulus_velocity
    );
    assert!(
        m.pressure_drop < w_a,
        "ΔP {} Pa against W/A {w_a} Pa",
        m.pressure_drop
    );
}

/// The spouting run with the gas's k–ε model on (`turbulence = { model = "k_epsilon", … }`: 5 %
/// intensity and ℓ = 2 mm, 0.07 of the slot's width, at the inlet; free-slip walls, so no wall
/// functions). It must still spout: the same checks as the laminar run. Measured (2026-12-25,
/// the laminar run of the same build in brackets): spout open 96 % (79 %) of 2–4 s, bed 0.187 m
/// (0.195 m), spout 0.186 m (0.182 m), fountain 0.045 m (0.046 m), particles +0.506 m/s
/// (+0.496 m/s) up the spout and −0.093 m/s (−0.097 m/s) down the annulus, ΔP = 485 Pa =
/// 0.630 W/A (496 Pa = 0.644 W/A): the particles' sink −2βk holds k down in the bed, and the
/// turbulence changes the bed little (each metric within 5 % of the laminar run's but the open
/// fraction, the most sensitive: 79 % laminar, 96 % and 99 % with k–ε under the two time
/// integrations, below). The particles' sink is integrated exactly over each gas
/// step (the module doc of `demx::fluid::turbulence`), so only the turbulence's own k/ε_d caps
/// the step, and here the advection's limit binds first: 16 050 gas steps, as laminar, and
/// 12.4–13.7 s of CPU against 10.6–14.2 s laminar, 1.0–1.2 times the laminar run of the same
/// round (user + system time of the test binary, `/usr/bin/time -v`, four rounds at load
/// 0.1–3 from other jobs on the shared 2-core machine; the wall time is within 0.2 s of the
/// CPU time). Until 2026-12-25 the sink was implicit and the step capped at 0.05 of
/// 1/(ε_d/k + 2β/(ερ)), the drag's time scale in the bed: 160 852 gas steps, 40.8–49.0 s of CPU,
/// and spout open 99 %, bed 0.186 m, spout 0.186 m, fountain 0.050 m, +0.501 and −0.090 m/s,
/// ΔP = 490 Pa = 0.636 W/A.
#[test]
#[ignore = "minutes: run with --ignored"]
fn stable_spout_with_k_epsilon_turbulence() {
    let case = common::edit(
        CASE,
        "coupling_interval = 5",
        "coupling_interval = 5\nturbulence = { model = \"k_epsilon\", intensity = 0.05, length_scale = 0.002 }",
    );
    let (m, w_a, u, _) = spouted_in(&case, 16.0, "k_epsilon");
    let u_ms = mathur_gishler(m.bed_height);
    report("above U_ms, k–ε", &m, u, u_ms);
    assert_spouts(&m, w_a);
}

/// The spout's onset against Mathur & Gishler's U_ms for the settled depth: the jet swept over
/// 6–16 m/s (U = 1.6–3.6 m/s), each run from the settled bed. Started from a packed bed, a spout
/// must break through it, so it opens at or above U_ms, which is measured on falling flow
/// (Mathur & Epstein 1974, ch. 2: the peak pressure drop and its hysteresis); no run below
/// U_ms may break through (open over 5 % of 2–4 s). Measured (2026-12-19, settled H = 0.1364 m,
/// U_ms = 1.690 m/s): open 0 % up to U = 2.0 m/s (1.18 U_ms; ΔP rising to 0.917 W/A, the peak
/// before break-through), 12 % at 2.4 m/s (1.42), 49 % at 2.8 (1.66), 69 % at 3.2 (1.89) and
/// 99 % at 3.6 (2.13, the committed case; ΔP 0.628 W/A). The correlation, made for round
/// conical-based beds, sets U_ms for this thin slot-fed bed lower than where its spout breaks
/// through from rest; this brackets, it does not measure, U_ms.
#[test]
#[ignore = "minutes: run with --ignored"]
fn spout_onset_against_mathur_gishler() {
    let jets = [6.0, 8.0, 10.0, 12.0, 14.0, 16.0];
    let runs: Vec<(f64, SpoutMetrics, f64, f64)> = jets
        .iter()
        .map(|&jet| {
            let (m, _, u, h) = spouted_in(CASE, jet, &format!("sweep_{jet}"));
            (jet, m, u, h)
        })
        .collect();
    for (jet, m, u, h) in &runs {
        let u_ms = mathur_gishler(*h);
        println!(
            "jet {jet} m/s: U = {u:.3} m/s = {:.3} U_ms (settled H = {h:.4} m, U_ms = {u_ms:.3}); \
             open {:.0} %, ΔP = {:.3} W/A",
            u / u_ms,
            100.0 * m.open_fraction,
            m.pressure_drop_over_weight
        );
    }
    let (_, _, u_on, h) = *runs
        .iter()
        .find(|r| r.1.open_fraction > 0.05)
        .expect("no run breaks through");
    let u_ms = mathur_gishler(h);
    println!(
        "breaks through from U = {u_on:.3} m/s = {:.3} U_ms",
        u_on / u_ms
    );
    assert!(
        u_on >= u_ms,
        "the spout breaks through at {u_on} m/s, below U_ms = {u_ms} m/s"
    );
    assert!(
        runs.last().unwrap().1.open_fraction > 0.75,
        "the fastest jet does not spout"
    );
}
