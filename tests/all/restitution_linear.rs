//! docs/verification.md §2, "Linear spring-dashpot": the measured restitution and collision time of
//! the seed's linear law (eq. 1) against the closed forms, for a sphere on a plane and for two
//! spheres of unequal radii and densities, target e ∈ {0.1, 0.3, 0.5, 0.7, 0.9, 1.0}, at two
//! impact speeds (the linear law's e does not depend on speed), with the attractive tail allowed
//! and with the force clipped at zero. Tolerance 1e-3 relative, which docs/verification.md §2 supports
//! for Δt ≤ t_c/1000; these runs use Δt = t_c/20000, because at e = 0.1 the dashpot force jumps by η v at the
//! start and end of a contact and Δt = t_c/5000 still leaves a 1.3e-3 error.

use crate::common;

use std::f64::consts::PI;

/// ζ from e for the unclipped law (docs/design.md).
fn zeta(e: f64) -> f64 {
    -e.ln() / (PI * PI + e.ln().powi(2)).sqrt()
}

/// Closed form of the clipped linear contact (force k δ + η δ̇ held ≥ 0), derived independently
/// here: δ(t) = v₀/ω_d e^{−ζω₀t} sin ω_d t until k δ + η δ̇ = 0 at ω_d t* = atan2(2ζs, 2ζ²−1),
/// s = √(1−ζ²); then the sphere leaves at −δ̇(t*) and the overlap closes at constant speed.
/// Returns (e, overlap duration) for ω₀ = √(k/m*).
fn clipped(z: f64, w0: f64) -> (f64, f64) {
    if z == 0.0 {
        return (1.0, PI / w0);
    }
    let s = (1.0 - z * z).sqrt();
    let x = (2.0 * z * s).atan2(2.0 * z * z - 1.0);
    let t = x / (s * w0);
    let decay = (-z * x / s).exp();
    let e = -decay * (x.cos() - z / s * x.sin());
    let overlap = decay * x.sin() / (s * w0); // per unit v₀
    (e, t + overlap / e)
}

const KN: f64 = 1.0e4;

fn plane_case(e: f64, v: f64, attraction: bool) -> String {
    format!(
        r#"
version = 1
name = "restitution_plane"
[simulation]
duration = {dur:e}
dt_fraction = 5.0e-5
[contact]
law = "linear"
attraction = {attraction}
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = {KN:e}
restitution = {e}
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [0.0, 0.0, {z:e}], velocity = [0.0, 0.0, {vz:e}] }}]
[[wall]]
name = "floor"
material = "steel"
shape = {{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}
[output]
vtk = false
hdf5 = false
[analysis]
kind = "impact"
particle = 1
wall = "floor"
"#,
        dur = 1.6e-3,
        z = 0.005 + v * 1e-4,
        vz = -v,
    )
}

fn pair_case(e: f64, v: f64, attraction: bool) -> String {
    format!(
        r#"
version = 1
name = "restitution_pair"
[simulation]
duration = {dur:e}
dt_fraction = 5.0e-5
[contact]
law = "linear"
attraction = {attraction}
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "steel"]
friction = 0.5
kn = {KN:e}
restitution = {e}
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0], velocity = [{v1:e}, 0.0, 0.0] }}]
[[particles]]
kind = "list"
material = "steel"
spheres = [{{ id = 2, radius = 0.003, position = [{x2:e}, 0.0, 0.0], velocity = [{v2:e}, 0.0, 0.0] }}]
[output]
vtk = false
hdf5 = false
[analysis]
kind = "impact"
particle = 1
other = 2
"#,
        dur = 1.2e-3,
        v1 = 0.5 * v,
        v2 = -0.5 * v,
        x2 = 0.008 + v * 1e-4,
    )
}

fn mass(rho: f64, r: f64) -> f64 {
    rho * 4.0 / 3.0 * PI * r.powi(3)
}

/// The closed forms' (e, t_c) for target `e` at this file's k_n and effective mass `m_eff`:
/// the damped oscillator's with attraction, the clipped law's without.
fn closed_form(e: f64, attraction: bool, m_eff: f64) -> (f64, f64) {
    let z = zeta(e);
    let w0 = (KN / m_eff).sqrt();
    if attraction {
        (e, PI / (w0 * (1.0 - z * z).sqrt()))
    } else {
        clipped(z, w0)
    }
}

fn check(label: &str, toml: &str, e: f64, attraction: bool, m_eff: f64) {
    let run = common::run_toml(toml, 1);
    let m = run.impact();
    let (e_ref, tc_ref) = closed_form(e, attraction, m_eff);
    let de = common::rel(m.restitution_normal, e_ref);
    let dt = common::rel(m.contact_time, tc_ref);
    println!(
        "{label}: e {:.6} (ref {e_ref:.6}, {de:.1e}), t_c {:.6e} (ref {tc_ref:.6e}, {dt:.1e})",
        m.restitution_normal, m.contact_time
    );
    assert!(
        de < 1e-3,
        "{label}: e = {} against {e_ref}",
        m.restitution_normal
    );
    assert!(
        dt < 1e-3,
        "{label}: t_c = {} against {tc_ref}",
        m.contact_time
    );
}

#[test]
fn clipped_closed_form_matches_verification_md() {
    // docs/verification.md §2 / docs/engines.md: target 0.5 clipped gives 0.550283.
    let (e, _) = clipped(zeta(0.5), 1.0);
    assert!((e - 0.550_283).abs() < 1e-6, "{e}");
}

#[test]
fn sphere_plane_all_targets_both_speeds_both_tails() {
    for attraction in [true, false] {
        for e in [0.1, 0.3, 0.5, 0.7, 0.9, 1.0] {
            for v in [0.3, 2.0] {
                let label = format!("plane e={e} v={v} attraction={attraction}");
                check(
                    &label,
                    &plane_case(e, v, attraction),
                    e,
                    attraction,
                    mass(2500.0, 0.005),
                );
            }
        }
    }
}

#[test]
fn sphere_sphere_unequal_all_targets_both_speeds_both_tails() {
    let (m1, m2) = (mass(2500.0, 0.005), mass(7800.0, 0.003));
    for attraction in [true, false] {
        for e in [0.1, 0.3, 0.5, 0.7, 0.9, 1.0] {
            for v in [0.3, 2.0] {
                let label = format!("pair e={e} v={v} attraction={attraction}");
                check(
                    &label,
                    &pair_case(e, v, attraction),
                    e,
                    attraction,
                    m1 * m2 / (m1 + m2),
                );
            }
        }
    }
}

/// What `common::impact_dt_fraction` rests on, for both geometries and both tails at 1 m/s:
/// from e = 0.5 up, Δt = t_c/5000 gives e within 2e-4 of the closed forms (and t_c within
/// 1e-3); at e = 0.1 the sphere–plane impact is not within 1e-3, which is why the heavily
/// damped targets run at t_c/20000.
#[test]
fn time_step_of_the_cross_code_restitution_tests() {
    let (m1, m2) = (mass(2500.0, 0.005), mass(7800.0, 0.003));
    let plane = mass(2500.0, 0.005);
    let pair = m1 * m2 / (m1 + m2);
    let error = |e: f64, attraction: bool, geometry: &str, fraction: f64| {
        let (case, m_eff) = match geometry {
            "plane" => (plane_case(e, 1.0, attraction), plane),
            _ => (pair_case(e, 1.0, attraction), pair),
        };
        let fraction = format!("dt_fraction = {fraction:e}");
        let m =
            common::run_toml(&common::edit(&case, "dt_fraction = 5.0e-5", &fraction), 1).impact();
        let (e_ref, tc_ref) = closed_form(e, attraction, m_eff);
        (
            common::rel(m.restitution_normal, e_ref),
            common::rel(m.contact_time, tc_ref),
        )
    };
    for geometry in ["plane", "pair"] {
        for attraction in [true, false] {
            for e in [0.5, 0.7, 0.9] {
                assert_eq!(common::impact_dt_fraction(e), 2.0e-4);
                let (de, dt) = error(e, attraction, geometry, 2.0e-4);
                println!("{geometry} e={e} attraction={attraction} at t_c/5000: Δe {de:.1e}, Δt_c {dt:.1e}");
                assert!(de < 2e-4, "{geometry} e={e}: Δe {de:.1e}");
                assert!(dt < 1e-3, "{geometry} e={e}: Δt_c {dt:.1e}");
            }
        }
    }
    // The end-of-contact jump depends on where the last step falls: the sphere–plane impact
    // shows it (the pair's happens to fall closer).
    assert!(common::impact_dt_fraction(0.1) < 2.0e-4);
    let (de, _) = error(0.1, true, "plane", 2.0e-4);
    println!("plane e=0.1 attraction=true at t_c/5000: Δe {de:.1e}");
    assert!(de > 1e-3, "plane e=0.1 at t_c/5000: Δe {de:.1e}");
}

/// The seed's explicit scheme (eqs. 10–12: v = v₀ + aΔt, then r = r₀ + vΔt with the new v) is
/// symplectic Euler. It generates the same positions as velocity Verlet with forces evaluated at
/// the half-step velocity (LIGGGHTS' `nve/sphere`), only its velocities are the half-step ones;
/// in free flight the two coincide, so it reproduces the linear law's e and t_c within 1e-3 at
/// Δt = t_c/20000 (docs/verification.md §2) — and gives the same numbers as velocity Verlet.
#[test]
fn euler_integrator_reproduces_the_linear_law() {
    for (e, attraction) in [(0.5, true), (0.5, false), (0.9, true)] {
        let toml = plane_case(e, 1.0, attraction).replace(
            "dt_fraction = 5.0e-5",
            "dt_fraction = 5.0e-5\nintegrator = \"euler\"",
        );
        assert!(toml.contains("euler"));
        check(
            &format!("euler plane e={e} attraction={attraction}"),
            &toml,
            e,
            attraction,
            mass(2500.0, 0.005),
        );
    }
}
