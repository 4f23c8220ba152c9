//! Ball mill, native (docs/verification.md §5; issue 5).
//!
//! A drum of diameter D turning at ω holds a ball of diameter d against its shell at the top
//! only if ω² (D − d)/2 ≥ g: the critical speed ω_c = √(2g/(D − d)) separates balls carried over
//! the top from balls that leave the shell before it, whatever lifts them. A charge filling 30 %
//! of the drum goes from rolling/cascading through cataracting to centrifuging as the speed rises
//! (Mellmann 2001); the drive's power P = τω peaks below ω_c (around 70–85 % of critical for
//! such fills), and at steady state all of it is dissipated in the contacts: mean τω equals the
//! mean contact dissipation rate, a check that needs no outside data.
//!
//! Every case is the committed `verification/cases/mill_quick.toml` (D = 0.15 m, L = 0.04 m, six
//! lifters of 10 mm, steel balls d = 8 mm, linear law k_n = 2e4 N/m, e = 0.5, μ = 0.5) with a few
//! lines changed; the metrics are the ones `metrics.json` reports
//! (`demx::verify::measure::{metrics, mill_spec}`, `metrics::mill`).

use crate::common;

use std::f64::consts::PI;

use demx::metrics::mill::{self, Mill, ProfileOptions, Section};
use demx::metrics::plots::{self, MapPanel};
use demx::verify::measure::{self, mill_spec, MILL_REVOLUTIONS};

/// The committed quick mill case.
const QUICK: &str = include_str!("../../verification/cases/mill_quick.toml");

/// mill_quick's drum: diameter and ball diameter, m.
const D: f64 = 0.15;
const BALL: f64 = 0.008;

/// ω_c = √(2g/(D − d)), rad/s.
fn critical_speed() -> f64 {
    (2.0 * 9.81 / (D - BALL)).sqrt()
}

/// mill_quick at `fraction` of critical for `revolutions` revolutions after settling.
fn at_speed(fraction: f64, revolutions: f64) -> String {
    let period = 2.0 * PI / (fraction * critical_speed());
    let t = common::edit(
        QUICK,
        "duration = 1.8",
        &format!("duration = {:.4}", revolutions * period),
    );
    common::edit(
        &t,
        "critical_fraction = 0.75",
        &format!("critical_fraction = {fraction}"),
    )
}

/// The particles block of mill_quick.
const CHARGE: &str = r#"[[particles]]
kind = "insert"
material = "ball"
fill_fraction = 0.3
seed = 7
radius = { distribution = "constant", value = 0.004 }
region = { shape = "mill", wall = "mill" }
settle = { kinetic_energy_per_particle = 1.0e-8, max_time = 0.5 }"#;

/// One ball (id 1, a probe) in mill_quick's drum with four lifters instead of six, so that
/// lifter 1 lies at the bottom (lifter k sits at 2πk/4 from x about the axis y, and the drum
/// turns x → −z), ball–liner friction 0.9, turning at `fraction` of critical for 0.35 s. The
/// ball starts 0.2 mm inside the shell's circle (its facets lie up to 0.13 mm inside it) just
/// ahead of the lifter on the rising side, 11.5° past it (10.7° is contact: R_c = √(R² − r_l²)
/// = 74.3 mm, |centre − lifter axis| = r_l + r), moving with the drum; gravity keeps it against
/// the lifter.
fn single_ball(fraction: f64) -> String {
    let omega = fraction * critical_speed();
    let rp = 0.5 * (D - BALL) - 2.0e-4;
    // Angle about the axis from x, in the sense x → −z the drum turns.
    let a = (90.0f64 + 11.5).to_radians();
    let p = [rp * a.cos(), 0.0, -rp * a.sin()];
    // ω ŷ × p.
    let v = [omega * p[2], 0.0, -omega * p[0]];
    let ball = format!(
        "[[particles]]\nkind = \"list\"\nmaterial = \"ball\"\nspheres = [{{ id = 1, radius = \
         0.004, position = {p:?}, velocity = {v:?}, spin = [0.0, {omega}, 0.0] }}]"
    );
    let mut t = common::edit(QUICK, "duration = 1.8", "duration = 0.35");
    t = common::edit(
        &t,
        "critical_fraction = 0.75",
        &format!("critical_fraction = {fraction}"),
    );
    t = common::edit(&t, CHARGE, &ball);
    t = common::edit(&t, "lifters = 6", "lifters = 4");
    t = common::edit(
        &t,
        "materials = [\"ball\", \"liner\"]\nfriction = 0.5",
        "materials = [\"ball\", \"liner\"]\nfriction = 0.9",
    );
    common::edit(
        &t,
        "series_interval = 1.0e-3",
        "series_interval = 1.0e-3\nprobes = [1]",
    )
}

/// The ball's ride: the largest angle it reaches from the bottom of the drum (in the sense of
/// rotation, 180° at the top) while held by the drum, and whether it left the drum within the
/// run. Held: its contact force points inwards, towards the axis, by more than 1 % of its weight
/// (shell and lifter carry it: in the drum's frame that inward force balances the centrifugal
/// force less gravity's radial part, m(ω² (R − r) − g cos θ) from the top; a ball in flight
/// has none), and its centre is within 0.1 d of R − r. It is looked at from 60° on, once it is
/// carried (it first drops up to 0.2 mm onto the shell and may bounce).
fn ride(fraction: f64) -> (f64, bool) {
    let run = common::run_toml(&single_ball(fraction), 1);
    let section = Section::new(&mill_spec(&run.case).expect("a mill")).unwrap();
    let rp = 0.5 * (D - BALL);
    let probe = run.traj.probe(1).expect("probe 1");
    let weight = probe.mass * 9.81;
    let (mut highest, mut previous) = (f64::NEG_INFINITY, None::<f64>);
    for s in &probe.samples {
        let (x, y, _) = section.coordinates(s.position);
        // θ from the rising horizontal counter-clockwise; from the bottom, unwrapped.
        let mut from_bottom = (y.atan2(x) + 0.5 * PI).to_degrees().rem_euclid(360.0);
        if let Some(prev) = previous {
            from_bottom += 360.0 * ((prev - from_bottom) / 360.0).round();
        }
        previous = Some(from_bottom);
        // The drum's axis is y through the origin: the inward force is −F·(x, 0, z)/|(x, 0, z)|.
        let [px, _, pz] = s.position;
        let inward = -(s.force[0] * px + s.force[2] * pz) / px.hypot(pz);
        let held = inward > 0.01 * weight && x.hypot(y) > rp - 0.1 * BALL;
        if from_bottom > 60.0 && !held {
            return (highest, true);
        }
        highest = highest.max(from_bottom);
    }
    (highest, false)
}

/// A ball resting against a lifter is carried over the top at 1.05 ω_c and leaves the shell
/// before the top at 0.95 ω_c (docs/verification.md §5; ω_c = √(2g/(D − d)), the Froude number
/// ω² (D − d)/(2g) of 1.10 and 0.90 on the ball's centre). Measured: at 1.05 ω_c the drum holds
/// it to 234° from the bottom, 54° past the top; at 0.95 ω_c it leaves at 158°, 22° before the
/// top (a ball on a bare shell leaves where cos θ = 0.90, 25° before it: the lifter holds it a
/// little longer).
#[test]
fn a_ball_on_a_lifter_goes_over_the_top_only_above_critical() {
    let (over, left_over) = ride(1.05);
    let (under, left_under) = ride(0.95);
    println!(
        "1.05 ω_c: highest {over:.1}° from the bottom on the shell (left it: {left_over}); \
         0.95 ω_c: highest {under:.1}° (left it: {left_under})"
    );
    assert!(over > 200.0, "at 1.05 ω_c the ball reached only {over:.1}°");
    assert!(
        under < 180.0 && left_under,
        "at 0.95 ω_c the ball reached {under:.1}° (left the shell: {left_under})"
    );
    assert!(under > 120.0, "at 0.95 ω_c it was not lifted ({under:.1}°)");
}

/// At steady state the drive's mean power τω equals the mean contact dissipation rate
/// (docs/verification.md §5): mill_quick as committed (0.75 ω_c, 2.5 revolutions, the last 2
/// averaged) with the series and the wall loads sampled every 1e-4 s instead of 1e-3 s, since
/// single samples of either scatter by about half the mean. `mill.power_w` and
/// `mill.dissipation_w` agree within 2 %.
///
/// What the sampling leaves uncertain: exactly, τω − D = dE/dt, so over the window the mean
/// difference is the change of the charge's energy over the window's length (its mechanical
/// energy from the series; the elastic energy in the contacts, millijoules, is left out). The
/// sampled means reproduce that change to 0.01 % of D (measured: τω = 2.0784 W,
/// D = 2.0948 W, a difference of −0.0164 W, 0.78 %, against ΔE/T = −0.0166 W from 14 200
/// samples over 0.375–1.800 s), and must to 0.25 %. The means of 20 ms blocks of τω − D scatter
/// far more (a naive standard error of 3.5 % from 77 blocks), but that is the charge's energy
/// rising and falling from block to block, which telescopes over the window.
#[test]
fn drive_power_equals_contact_dissipation() {
    let run = common::run_toml(
        &common::edit(
            QUICK,
            "series_interval = 1.0e-3",
            "series_interval = 1.0e-4",
        ),
        1,
    );
    let m = measure::metrics(&run.case, &run.traj, "native", serde_json::json!({}));
    let get = |path: &str| measure::lookup(&m, path).unwrap_or_else(|e| panic!("{e:?}"));
    let (power, dissipation) = (get("mill.power_w"), get("mill.dissipation_w"));
    let (t0, t1) = (get("mill.window_start_s"), get("mill.window_end_s"));
    let rows: Vec<_> = run
        .traj
        .series
        .iter()
        .filter(|r| r.time >= t0 - 1e-9 && r.time <= t1 + 1e-9)
        .collect();
    let energy = |r: &demx::trajectory::SeriesRow| r.kinetic + r.rotational + r.potential;
    let drift = (energy(rows[rows.len() - 1]) - energy(rows[0])) / (t1 - t0);
    let residual = power - dissipation - drift;
    println!(
        "τω = {power:.4} W, dissipation {dissipation:.4} W over {t0:.3}–{t1:.3} s ({} samples): \
         difference {:.4} W ({:.2} %); mechanical energy change over the window {drift:.4} W; \
         what the sampling misses {residual:.5} W ({:.3} %)",
        rows.len(),
        power - dissipation,
        100.0 * common::rel(power, dissipation),
        100.0 * residual.abs() / dissipation
    );
    assert!(power > 0.0 && dissipation > 0.0);
    assert!(
        residual.abs() < 0.0025 * dissipation,
        "the sampled means miss the energy balance by {residual} W"
    );
    assert!(
        common::rel(power, dissipation) < 0.02,
        "τω = {power} W against {dissipation} W"
    );
}

/// The charge's share of the map within 3 d of the shell.
fn at_the_shell(x: &Mill) -> f64 {
    let occ = &x.occupancy;
    let (mut near, mut all) = (0.0, 0.0);
    for j in 0..occ.cells {
        for i in 0..occ.cells {
            let v = occ.solid_fraction[j * occ.cells + i];
            let (cx, cy) = occ.cell_centre(i, j);
            all += v;
            if cx.hypot(cy) > occ.radius - 3.0 * BALL {
                near += v;
            }
        }
    }
    near / all
}

/// mill_quick (fill 0.3) at `fraction` of critical, measured over its last revolution after
/// at least half a revolution and 1 s of drum time from the settled charge (at 1.5 ω_c half a
/// revolution, 0.18 s, leaves a charge still spreading round the shell).
fn regime(fraction: f64) -> Mill {
    let period = 2.0 * PI / (fraction * critical_speed());
    let run = common::run_toml(&at_speed(fraction, (1.0 + 1.0 / period).max(1.5)), 1);
    let options = ProfileOptions {
        revolutions: 1.0,
        ..ProfileOptions::default()
    };
    mill::measure(&run.traj, &mill_spec(&run.case).unwrap(), &options).unwrap()
}

/// With a fill of 0.3 the regime goes from rolling/cascading at 0.3 ω_c to cataracting at
/// 0.8 ω_c to centrifuging at 1.5 ω_c (docs/verification.md §5; Mellmann 2001): the shoulder rises
/// with the speed; at 1.5 the charge lines the whole shell, so it has no toe nor shoulder (the
/// shell layer is full all round) and nearly all of it lies within 3 d of the shell (a ring
/// holding 30 % of the section is 1.5 d thick). The three occupancy maps are drawn side by
/// side in target/verification/mill/regimes.png.
///
/// Measured: toe 237°, 241° and none; shoulder 27.8°, 54.0° and none; centre of mass 43°,
/// 60°; dynamic repose 45°, 57°; 0.565, 0.671 and 0.960 of the charge within 3 d of the shell
/// at 0.3, 0.8 and 1.5 ω_c. (Measured after half a revolution at 1.5 ω_c, 0.88 lay there.)
///
/// Ignored: 1.5 revolutions at 0.3 ω_c are 2.7 s of drum time; the three runs take about a
/// minute and a half on one core.
#[test]
#[ignore]
fn regime_changes_with_speed() {
    let fractions = [0.3, 0.8, 1.5];
    let runs: Vec<Mill> = fractions.iter().map(|&f| regime(f)).collect();
    for (f, x) in fractions.iter().zip(&runs) {
        let m = &x.metrics;
        println!(
            "{f} ω_c: toe {:?}°, shoulder {:?}°, centre of mass {:?}° at {:.4} m from the axis, \
             Fr = {:.3}, centrifuged {}, repose {:?}°, {:.3} of the charge within 3 d of the \
             shell",
            m.toe_angle_deg,
            m.shoulder_angle_deg,
            m.com_angle_deg,
            m.com_radius_m,
            m.froude,
            m.centrifuged,
            m.dynamic_repose_deg,
            at_the_shell(x)
        );
    }
    let labels: Vec<String> = fractions.iter().map(|f| format!("{f} ω_c")).collect();
    let panels: Vec<MapPanel> = runs
        .iter()
        .zip(&labels)
        .map(|(x, label)| MapPanel {
            label,
            occupancy: &x.occupancy,
            profile: Some(&x.profile),
        })
        .collect();
    plots::occupancy_maps(
        &common::artefact_dir("mill").join("regimes.png"),
        "mill_quick, fill 0.3: time-averaged solid fraction",
        &panels,
    )
    .unwrap();
    let shoulder = |k: usize| runs[k].metrics.shoulder_angle_deg.expect("a shoulder");
    assert!(runs[0].metrics.toe_angle_deg.is_some() && runs[1].metrics.toe_angle_deg.is_some());
    assert!(
        shoulder(1) > shoulder(0) + 10.0,
        "the shoulder does not rise"
    );
    assert!(runs[2].metrics.toe_angle_deg.is_none());
    assert!(runs[2].metrics.shoulder_angle_deg.is_none());
    // Centrifuged at 1.5 ω_c only, and then without a centre-of-mass angle.
    assert!(!runs[0].metrics.centrifuged && !runs[1].metrics.centrifuged);
    assert!(runs[0].metrics.com_angle_deg.is_some() && runs[1].metrics.com_angle_deg.is_some());
    assert!(runs[2].metrics.centrifuged && runs[2].metrics.com_angle_deg.is_none());
    assert!(at_the_shell(&runs[2]) > 0.9);
    assert!(at_the_shell(&runs[0]) < at_the_shell(&runs[2]));
}

/// The drive's power against speed peaks between 0.6 and 0.95 of critical for a fill of 0.3
/// (docs/verification.md §5, a soft check): mill_quick for 2.5 revolutions at 0.4, 0.6, 0.7, 0.8,
/// 0.9, 1.0 and 1.2 ω_c, `mill.power_w` over the last 2 as `metrics.json` reports it; the
/// largest power is at a speed in 0.6–0.95.
///
/// Measured: 1.222, 1.874, 2.040, 2.098, 1.924, 1.641 and 1.036 W, the peak at 0.8 ω_c.
///
/// Ignored: seven runs, two and a half minutes on one core.
#[test]
#[ignore]
fn power_peaks_below_critical() {
    let fractions = [0.4, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2];
    let powers: Vec<f64> = fractions
        .iter()
        .map(|&f| {
            let run = common::run_toml(&at_speed(f, 0.5 + MILL_REVOLUTIONS), 1);
            let m = measure::metrics(&run.case, &run.traj, "native", serde_json::json!({}));
            let p = measure::lookup(&m, "mill.power_w").unwrap_or_else(|e| panic!("{e:?}"));
            println!("{f} ω_c: P = {p:.4} W");
            p
        })
        .collect();
    let (peak, _) =
        fractions
            .iter()
            .zip(&powers)
            .fold((0.0, f64::NEG_INFINITY), |best, (&f, &p)| {
                if p > best.1 {
                    (f, p)
                } else {
                    best
                }
            });
    println!("peak at {peak} ω_c");
    assert!((0.6..=0.95).contains(&peak), "power peaks at {peak} ω_c");
}
