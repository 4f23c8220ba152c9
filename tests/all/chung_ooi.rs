//! Chung & Ooi (2011) benchmark tests 1–7 at particle-impact level (docs/verification.md §1), run with
//! the Hertz law (LIGGGHTS `model hertz tangential history`).
//!
//! Every reference value below is a closed form written out here (Hertz theory and rigid-body
//! impulse analysis), not taken from demx. Conventions, for a sphere against a plane z = 0 with
//! its normal +z: n = −ẑ is the unit normal from the sphere's centre towards the wall, the
//! contact-point velocity is v_cp = v + R ω × n, t is the unit vector of the incoming tangential
//! velocity, and a spin is reported about n × t (the axis along which friction, opposing the
//! slip, drives it, so the sliding-limit spin is negative; docs/verification.md §1 and
//! `ImpactMetrics::spin_after`).
//!
//! "Rigid" plane: the wall's material has E_wall = 10⁶ × the sphere's E (same ν), so that
//! E* = 1/((1−ν²)/E + (1−ν²)/E_wall) = E/(1−ν²) (1 − 10⁻⁶) (docs/verification.md §1).
//!
//! Time step: Δt = t_c/2000 with t_c the Hertz contact time of the case's normal impact speed,
//! so that the discretisation stays far below every tolerance. Curves go to
//! `target/verification/chung_ooi_test{4,5,6}` as CSV and PNG.
//!
//! Run with `cargo test --release --test all chung_ooi:: -- --nocapture` to see the measured tables.

use crate::common;

use std::f64::consts::PI;
use std::io::Write;
use std::path::Path;

use demx::io::atomic::write_atomic;
use demx::metrics::impact::Tangent;
use demx::plot::{line_chart, Series};
use demx::trajectory::Probe;

/// A material of the benchmark.
#[derive(Clone, Copy)]
pub(crate) struct Mat {
    pub(crate) name: &'static str,
    pub(crate) youngs: f64,
    pub(crate) poisson: f64,
    pub(crate) density: f64,
}

pub(crate) const GLASS: Mat = Mat {
    name: "glass",
    youngs: 48e9,
    poisson: 0.20,
    density: 2800.0,
};
pub(crate) const LIMESTONE: Mat = Mat {
    name: "limestone",
    youngs: 20e9,
    poisson: 0.25,
    density: 2500.0,
};
pub(crate) const AL_ALLOY: Mat = Mat {
    name: "al_alloy",
    youngs: 70e9,
    poisson: 0.30,
    density: 2699.0,
};
pub(crate) const MG_ALLOY: Mat = Mat {
    name: "mg_alloy",
    youngs: 40e9,
    poisson: 0.35,
    density: 1800.0,
};
pub(crate) const AL_OXIDE: Mat = Mat {
    name: "al_oxide",
    youngs: 380e9,
    poisson: 0.23,
    density: 4000.0,
};
pub(crate) const STEEL: Mat = Mat {
    name: "steel",
    youngs: 208e9,
    poisson: 0.30,
    density: 7850.0,
};

/// E_wall / E_sphere of the "rigid" plane.
const RIGID_FACTOR: f64 = 1e6;

/// Steps per Hertz contact time.
const STEPS_PER_CONTACT: f64 = 2000.0;

pub(crate) fn mass(m: &Mat, r: f64) -> f64 {
    m.density * 4.0 / 3.0 * PI * r.powi(3)
}

/// The Hertz closed forms of docs/verification.md §1 for an elastic normal impact at relative speed v:
/// (δ_max, F_max, t_c) with δ_max = (15 m* v²/(16 E* √R*))^(2/5), F_max = 4/3 E* √R* δ_max^(3/2),
/// t_c = 2.868 (m*²/(R* E*² v))^(1/5).
pub(crate) fn hertz(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> (f64, f64, f64) {
    let d = (15.0 * m_eff * v * v / (16.0 * e_star * r_eff.sqrt())).powf(0.4);
    let f = 4.0 / 3.0 * e_star * r_eff.sqrt() * d.powf(1.5);
    let t = 2.868 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2);
    (d, f, t)
}

/// E* of a sphere of `m` against the rigid plane.
pub(crate) fn e_star_plane(m: &Mat) -> f64 {
    let s = 1.0 - m.poisson * m.poisson;
    1.0 / (s / m.youngs + s / (RIGID_FACTOR * m.youngs))
}

/// Hertz contact time of a sphere of radius r on the rigid plane at normal speed v_n.
fn plane_contact_time(m: &Mat, r: f64, v_n: f64) -> f64 {
    hertz(mass(m, r), r, e_star_plane(m), v_n).2
}

fn v3(a: [f64; 3]) -> String {
    format!("[{:e}, {:e}, {:e}]", a[0], a[1], a[2])
}

fn material_toml(m: &Mat, youngs: f64) -> String {
    format!(
        "[[material]]\nname = \"{}\"\ndensity = {:e}\nyoungs_modulus = {:e}\npoisson_ratio = {:e}\n\n",
        m.name, m.density, youngs, m.poisson
    )
}

fn header(name: &str, dt: f64, duration: f64, attraction: bool) -> String {
    format!(
        "version = 1\nname = \"{name}\"\n\n[simulation]\nduration = {duration:e}\ndt = {dt:e}\n\
         gravity = [0.0, 0.0, 0.0]\n\n[contact]\nlaw = \"hertz\"\nattraction = {attraction}\n\n\
         [output]\nvtk = false\nhdf5 = false\nseries_interval = 0.0\n\n"
    )
}

/// A sphere (id 1) of radius r hitting the rigid plane z = 0 with velocity `vel` (v_z < 0) and
/// spin `spin`, starting a gap of v_n t_c/20 above it; the run lasts the approach plus 2.5 t_c.
#[allow(clippy::too_many_arguments)]
pub(crate) fn plane_case(
    name: &str,
    m: &Mat,
    r: f64,
    vel: [f64; 3],
    spin: [f64; 3],
    mu: f64,
    e: f64,
    attraction: bool,
) -> String {
    let v_n = -vel[2];
    let tc = plane_contact_time(m, r, v_n);
    let gap = v_n * tc / 20.0;
    let mut s = header(
        name,
        tc / STEPS_PER_CONTACT,
        gap / v_n + 2.5 * tc,
        attraction,
    );
    s += &material_toml(m, m.youngs);
    let wall = Mat {
        name: "rigid",
        youngs: RIGID_FACTOR * m.youngs,
        ..*m
    };
    s += &material_toml(&wall, wall.youngs);
    s += &format!(
        "[[interaction]]\nmaterials = [\"{}\", \"rigid\"]\nfriction = {mu:e}\nrestitution = {e:e}\n\n",
        m.name
    );
    s += &format!(
        "[[particles]]\nkind = \"list\"\nmaterial = \"{}\"\nspheres = [{{ id = 1, radius = {r:e}, \
         position = {}, velocity = {}, spin = {} }}]\n\n",
        m.name,
        v3([0.0, 0.0, r + gap]),
        v3(vel),
        v3(spin)
    );
    s += "[[wall]]\nname = \"floor\"\nmaterial = \"rigid\"\n\
          shape = { type = \"plane\", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }\n\n\
          [analysis]\nkind = \"impact\"\nparticle = 1\nwall = \"floor\"\n";
    s
}

/// Two identical spheres (ids 1 at −x, 2 at +x) approaching along x at ±v with spins s1, s2.
#[allow(clippy::too_many_arguments)]
pub(crate) fn pair_case(
    name: &str,
    m: &Mat,
    r: f64,
    v: f64,
    s1: [f64; 3],
    s2: [f64; 3],
    mu: f64,
    e: f64,
) -> String {
    let ms = mass(m, r);
    let e_star = 1.0 / (2.0 * (1.0 - m.poisson * m.poisson) / m.youngs);
    let tc = hertz(0.5 * ms, 0.5 * r, e_star, 2.0 * v).2;
    let gap = 2.0 * v * tc / 20.0;
    let mut s = header(
        name,
        tc / STEPS_PER_CONTACT,
        gap / (2.0 * v) + 2.5 * tc,
        true,
    );
    s += &material_toml(m, m.youngs);
    s += &format!(
        "[[interaction]]\nmaterials = [\"{0}\", \"{0}\"]\nfriction = {mu:e}\nrestitution = {e:e}\n\n",
        m.name
    );
    let x = r + 0.5 * gap;
    s += &format!(
        "[[particles]]\nkind = \"list\"\nmaterial = \"{}\"\nspheres = [\n  \
         {{ id = 1, radius = {r:e}, position = {}, velocity = {}, spin = {} }},\n  \
         {{ id = 2, radius = {r:e}, position = {}, velocity = {}, spin = {} }},\n]\n\n",
        m.name,
        v3([-x, 0.0, 0.0]),
        v3([v, 0.0, 0.0]),
        v3(s1),
        v3([x, 0.0, 0.0]),
        v3([-v, 0.0, 0.0]),
        v3(s2)
    );
    s += "[analysis]\nkind = \"impact\"\nparticle = 1\nother = 2\n";
    s
}

// Small vector helpers for the raw-sample analysis.
fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// Before/after state of a sphere that hit the plane, read from its first and last samples (no
/// gravity, so the motion is free outside the contact), split along n = −ẑ.
struct PlaneRebound {
    /// Normal approach speed before, −v·ẑ (> 0).
    v_n: f64,
    /// Normal rebound speed after, v′·ẑ (> 0).
    v_n_after: f64,
    /// Centre velocity before and after.
    v: [f64; 3],
    v_after: [f64; 3],
    /// Spin before and after.
    w: [f64; 3],
    w_after: [f64; 3],
    /// Contact-point velocity v + R ω × n before and after (tangential: n·v_cp = −v_z).
    cp: [f64; 3],
    cp_after: [f64; 3],
}

fn plane_rebound(p: &Probe) -> PlaneRebound {
    let first = p.samples.first().expect("samples");
    let last = p.samples.last().expect("samples");
    let n = [0.0, 0.0, -1.0];
    let r = p.radius;
    let cp = |v: [f64; 3], w: [f64; 3]| {
        let c = add(v, scale(cross(w, n), r));
        // Keep the tangential part only.
        sub(c, scale(n, dot(c, n)))
    };
    assert!(
        last.velocity[2] > 0.0,
        "the sphere has not rebounded by the end"
    );
    PlaneRebound {
        v_n: -first.velocity[2],
        v_n_after: last.velocity[2],
        v: first.velocity,
        v_after: last.velocity,
        w: first.spin,
        w_after: last.spin,
        cp: cp(first.velocity, first.spin),
        cp_after: cp(last.velocity, last.spin),
    }
}

/// Writes `rows` under `header` as CSV (9 significant digits).
pub(crate) fn write_csv(path: &Path, header: &str, rows: &[Vec<f64>]) {
    write_atomic(path, |w| {
        writeln!(w, "{header}")?;
        for r in rows {
            let line: Vec<String> = r.iter().map(|x| format!("{x:.9e}")).collect();
            writeln!(w, "{}", line.join(","))?;
        }
        Ok(())
    })
    .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}

fn plot(path: &Path, title: &str, x: &str, y: &str, series: &[Series]) {
    line_chart(path, title, x, y, series)
        .unwrap_or_else(|e| panic!("cannot plot {}: {e}", path.display()));
}

/// A fine grid on [a, b] for analytic lines.
fn grid(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
}

// ---------------------------------------------------------------------------------------------

/// Chung & Ooi test 1 (docs/verification.md §1): two identical spheres R = 10 mm head-on at ±10 m/s,
/// μ = 0.35, e = 1, glass and limestone. Peak force, peak overlap (the total overlap of the two
/// spheres) and contact time within 1 % of the Hertz values of the table: glass 274.1 µm,
/// 10.70 kN, 40.34 µs; limestone 368.3 µm, 7.108 kN, 54.20 µs. Pair: R* = R/2, m* = m/2,
/// E* = E/(2(1−ν²)), impact speed 20 m/s.
#[test]
fn test1_sphere_sphere_normal_elastic() {
    let r = 0.010;
    for (m, table) in [
        (GLASS, (274.1e-6, 10.70e3, 40.34e-6)),
        (LIMESTONE, (368.3e-6, 7.108e3, 54.20e-6)),
    ] {
        // The closed form with these inputs reproduces the table (checks the inputs here).
        let e_star = m.youngs / (2.0 * (1.0 - m.poisson * m.poisson));
        let (d, f, t) = hertz(0.5 * mass(&m, r), 0.5 * r, e_star, 20.0);
        assert!(common::rel(d, table.0) < 1e-3 && common::rel(f, table.1) < 1e-3);
        assert!(common::rel(t, table.2) < 1e-3);

        let run = common::run_toml(
            &pair_case(
                &format!("co1_{}", m.name),
                &m,
                r,
                10.0,
                [0.0; 3],
                [0.0; 3],
                0.35,
                1.0,
            ),
            1,
        );
        let im = run.impact();
        println!(
            "test 1 {:<9}: δ_max {:.5e} m (table {:.4e}, {:+.3} %), F_max {:.5e} N (table {:.4e}, \
             {:+.3} %), t_c {:.5e} s (table {:.4e}, {:+.3} %), e_n {:.6}, dt {:.3e} s",
            m.name,
            im.max_overlap,
            table.0,
            100.0 * (im.max_overlap / table.0 - 1.0),
            im.max_force,
            table.1,
            100.0 * (im.max_force / table.1 - 1.0),
            im.contact_time,
            table.2,
            100.0 * (im.contact_time / table.2 - 1.0),
            im.restitution_normal,
            run.traj.dt,
        );
        assert!(
            common::rel(im.max_overlap, table.0) <= 0.01,
            "{}: δ_max",
            m.name
        );
        assert!(
            common::rel(im.max_force, table.1) <= 0.01,
            "{}: F_max",
            m.name
        );
        assert!(
            common::rel(im.contact_time, table.2) <= 0.01,
            "{}: t_c",
            m.name
        );
    }
}

/// Chung & Ooi test 2 (docs/verification.md §1): a sphere R = 0.1 m on a rigid plane (E_wall =
/// 10⁶ E_sphere) at 0.2 m/s, μ = 0, e = 1, Al and Mg alloy. Peak overlap, force and contact time
/// within 1 % of the table: Al 49.72 µm, 11.37 kN, 731.7 µs; Mg 52.12 µm, 7.233 kN, 767.1 µs.
/// Plane: R* = R, m* = m, E* = E/(1−ν²).
#[test]
fn test2_sphere_plane_normal_elastic() {
    let r = 0.1;
    for (m, table) in [
        (AL_ALLOY, (49.72e-6, 11.37e3, 731.7e-6)),
        (MG_ALLOY, (52.12e-6, 7.233e3, 767.1e-6)),
    ] {
        let (d, f, t) = hertz(mass(&m, r), r, e_star_plane(&m), 0.2);
        assert!(common::rel(d, table.0) < 1e-3 && common::rel(f, table.1) < 1e-3);
        assert!(common::rel(t, table.2) < 1e-3);

        let run = common::run_toml(
            &plane_case(
                &format!("co2_{}", m.name),
                &m,
                r,
                [0.0, 0.0, -0.2],
                [0.0; 3],
                0.0,
                1.0,
                true,
            ),
            1,
        );
        let im = run.impact();
        println!(
            "test 2 {:<9}: δ_max {:.5e} m (table {:.4e}, {:+.3} %), F_max {:.5e} N (table {:.4e}, \
             {:+.3} %), t_c {:.5e} s (table {:.4e}, {:+.3} %), e_n {:.6}, dt {:.3e} s",
            m.name,
            im.max_overlap,
            table.0,
            100.0 * (im.max_overlap / table.0 - 1.0),
            im.max_force,
            table.1,
            100.0 * (im.max_force / table.1 - 1.0),
            im.contact_time,
            table.2,
            100.0 * (im.contact_time / table.2 - 1.0),
            im.restitution_normal,
            run.traj.dt,
        );
        assert!(
            common::rel(im.max_overlap, table.0) <= 0.01,
            "{}: δ_max",
            m.name
        );
        assert!(
            common::rel(im.max_force, table.1) <= 0.01,
            "{}: F_max",
            m.name
        );
        assert!(
            common::rel(im.contact_time, table.2) <= 0.01,
            "{}: t_c",
            m.name
        );
    }
}

/// Chung & Ooi test 3 (docs/verification.md §1 and §2): a sphere R = 2.5 mm of aluminium oxide on the
/// rigid plane at 3.9 m/s, μ = 0, input restitution e_in = 0.2 … 1.0, attraction allowed
/// (LIGGGHTS' default): e_out = −v′_n/v_n equals e_in within 1e-3.
#[test]
fn test3_restitution() {
    let r = 2.5e-3;
    for e_in in [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0] {
        let run = common::run_toml(
            &plane_case(
                "co3",
                &AL_OXIDE,
                r,
                [0.0, 0.0, -3.9],
                [0.0; 3],
                0.0,
                e_in,
                true,
            ),
            1,
        );
        let im = run.impact();
        let raw = plane_rebound(&run.traj.probes[0]);
        let e_raw = raw.v_n_after / raw.v_n;
        println!(
            "test 3 e_in {e_in:.2}: e_out {:.7} (raw {e_raw:.7}), error {:+.2e}, t_c {:.4e} s",
            im.restitution_normal,
            im.restitution_normal - e_in,
            im.contact_time
        );
        assert!((im.restitution_normal - e_in).abs() <= 1e-3, "e_in {e_in}");
        assert!((e_raw - e_in).abs() <= 1e-3, "e_in {e_in} (raw)");
    }
}

/// Chung & Ooi test 4 (docs/verification.md §1): the test-3 sphere at |V| = 3.9 m/s, θ = 5°…85° from
/// the normal, no spin, μ = 0.092, e = 0.98. In the sliding regime, tan θ > 3.5μ(1+e) (θ > 32.5°),
/// rigid-body impulse analysis gives e_t = 1 − μ(1+e) cot θ, ω′ = −2.5 μ(1+e) V cos θ / R and
/// tan θ′ = (tan θ − 3.5 μ(1+e))/e; each within 2 %. Below it the tangential spring makes θ′
/// negative for some small θ (checked qualitatively).
#[test]
fn test4_oblique_impacts() {
    let (r, speed, mu, e): (f64, f64, f64, f64) = (2.5e-3, 3.9, 0.092, 0.98);
    let k = mu * (1.0 + e);
    let theta_c = (3.5 * k).atan().to_degrees();
    let dir = common::artefact_dir("chung_ooi_test4");
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    let mut negative_small = false;
    println!("test 4: sliding for θ > {theta_c:.3}°");
    println!(
        "  θ°     e_t       ref      err%    ω' rad/s     ref       err%    θ'°      ref      err%"
    );
    for deg in (1..=17).map(|k| 5.0 * k as f64) {
        let th = deg.to_radians();
        let vel = [speed * th.sin(), 0.0, -speed * th.cos()];
        let run = common::run_toml(
            &plane_case("co4", &AL_OXIDE, r, vel, [0.0; 3], mu, e, true),
            1,
        );
        let im = run.impact();
        // The harness's metric against the raw samples: same definitions (see the module doc).
        let raw = plane_rebound(&run.traj.probes[0]);
        let t = scale(raw.cp, 1.0 / norm(raw.cp));
        let axis = cross([0.0, 0.0, -1.0], t);
        let et_raw = dot(raw.v_after, t) / dot(raw.v, t);
        let w_raw = dot(raw.w_after, axis);
        let th_raw = dot(raw.cp_after, t).atan2(raw.v_n_after).to_degrees();
        assert!((im.restitution_tangential.unwrap() - et_raw).abs() < 1e-9);
        assert!((im.spin_after.unwrap() - w_raw).abs() < 1e-9 * w_raw.abs().max(1.0));
        assert!((im.rebound_angle_deg.unwrap() - th_raw).abs() < 1e-7);
        assert_eq!(norm(raw.w), 0.0);

        let sliding = th.tan() > 3.5 * k;
        let et_ref = 1.0 - k / th.tan();
        let w_ref = -2.5 * k * speed * th.cos() / r;
        let thp_ref = ((th.tan() - 3.5 * k) / e).atan().to_degrees();
        let (m_et, m_w, m_th) = (
            im.restitution_tangential.unwrap(),
            im.spin_after.unwrap(),
            im.rebound_angle_deg.unwrap(),
        );
        println!(
            "  {deg:4.0} {m_et:9.5} {et_ref:9.5} {:7.3} {m_w:11.3} {w_ref:11.3} {:7.3} {m_th:8.3} \
             {thp_ref:8.3} {:7.3} {}",
            100.0 * (m_et / et_ref - 1.0),
            100.0 * (m_w / w_ref - 1.0),
            100.0 * (m_th / thp_ref - 1.0),
            if sliding { "sliding" } else { "" }
        );
        if sliding {
            for (what, m, rf) in [
                ("e_t", m_et, et_ref),
                ("ω′", m_w, w_ref),
                ("θ′", m_th, thp_ref),
            ] {
                if common::rel(m, rf) > 0.02 {
                    failures.push(format!("θ = {deg}°: {what} = {m:.6} against {rf:.6}"));
                }
            }
        } else if m_th < 0.0 {
            negative_small = true;
        }
        rows.push(vec![
            deg,
            m_et,
            et_ref,
            m_w,
            w_ref,
            m_th,
            thp_ref,
            f64::from(u8::from(sliding)),
        ]);
    }
    write_csv(
        &dir.join("test4.csv"),
        "theta_deg,e_t,e_t_sliding,omega_after,omega_sliding,theta_after_deg,theta_after_sliding_deg,sliding",
        &rows,
    );
    // Analytic lines: the sliding limit over its range, the rigid-body rolling limit (no
    // tangential compliance: e_t = 5/7, ω′ = −(5/7)V sin θ/R, θ′ = 0) below it.
    let slide = grid(theta_c, 87.0, 200);
    let roll = grid(0.0, theta_c, 100);
    let col = |i: usize| -> Vec<(f64, f64)> { rows.iter().map(|r| (r[0], r[i])).collect() };
    let lines = |f: &dyn Fn(f64) -> f64, g: &dyn Fn(f64) -> f64| {
        [
            Series::line(
                "sliding limit (rigid body)",
                slide.iter().map(|&d| (d, f(d.to_radians()))).collect(),
            ),
            Series::line(
                "rolling limit (rigid body)",
                roll.iter().map(|&d| (d, g(d.to_radians()))).collect(),
            ),
        ]
    };
    let [a, b] = lines(&|t| 1.0 - k / t.tan(), &|_| 5.0 / 7.0);
    plot(
        &dir.join("test4_tangential_restitution.png"),
        "Chung & Ooi test 4: tangential restitution",
        "incident angle θ (deg)",
        "e_t = v′_t / v_t",
        &[a, b, Series::points("demx (Hertz–Mindlin)", col(1))],
    );
    let [a, b] = lines(&|t| -2.5 * k * speed * t.cos() / r, &|t| {
        -5.0 / 7.0 * speed * t.sin() / r
    });
    plot(
        &dir.join("test4_rebound_spin.png"),
        "Chung & Ooi test 4: rebound spin",
        "incident angle θ (deg)",
        "ω′ about n × t (rad/s)",
        &[a, b, Series::points("demx (Hertz–Mindlin)", col(3))],
    );
    let [a, b] = lines(&|t| ((t.tan() - 3.5 * k) / e).atan().to_degrees(), &|_| 0.0);
    plot(
        &dir.join("test4_rebound_angle.png"),
        "Chung & Ooi test 4: rebound angle of the contact point",
        "incident angle θ (deg)",
        "rebound angle θ′ (deg)",
        &[a, b, Series::points("demx (Hertz–Mindlin)", col(5))],
    );
    assert!(
        failures.is_empty(),
        "sliding-regime points off by more than 2 %:\n{}",
        failures.join("\n")
    );
    assert!(
        negative_small,
        "θ′ is never negative below {theta_c:.1}° (no tangential spring?)"
    );
}

/// Chung & Ooi test 5 (docs/verification.md §1): a steel sphere R = 10 µm on the rigid plane with
/// v_n = 5 m/s and v_t = 0.1…21 m/s, μ = 0.3, e = 1. With Ψ = v_t/(μ v_n),
/// Ψ′ = v′_cp,t/(μ v′_n) and the spin scaled as Rω′/(μ v_n), gross sliding (Ψ > 3.5(1+e) = 7)
/// gives Ψ′ = Ψ − 7 and Rω′/(μ v_n) = −5; within 2 % at the sliding points.
///
/// This pins the seed's lever arm (contact point at r from the centre, `lever_arm = "radius"`, the
/// default): with LIGGGHTS' r − δ/2 (δ_max/R = 0.65 % here) the spin impulse is 0.26 % short,
/// Rω′/(μv_n) = −4.987 and Ψ′ = Ψ − 7 + 0.013, 4 % off at Ψ = 7.33.
#[test]
fn test5_tangential_speed_sweep() {
    let (r, v_n, mu, e) = (10e-6, 5.0, 0.3, 1.0);
    let limit = 3.5 * (1.0 + e);
    let dir = common::artefact_dir("chung_ooi_test5");
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    println!("test 5: sliding for Ψ > {limit}");
    println!("  v_t     Ψ        Ψ'       ref     err%     Rω'/μv_n   ref    err%");
    let speeds: Vec<f64> = [0.1, 0.5, 1.0, 2.0]
        .into_iter()
        .chain((3..=21).map(f64::from))
        .collect();
    for v_t in speeds {
        let run = common::run_toml(
            &plane_case("co5", &STEEL, r, [v_t, 0.0, -v_n], [0.0; 3], mu, e, true),
            1,
        );
        let raw = plane_rebound(&run.traj.probes[0]);
        let t = [1.0, 0.0, 0.0];
        let axis = cross([0.0, 0.0, -1.0], t);
        let psi = dot(raw.cp, t) / (mu * raw.v_n);
        let psi_after = dot(raw.cp_after, t) / (mu * raw.v_n_after);
        let spin = r * dot(raw.w_after, axis) / (mu * raw.v_n);
        let sliding = psi > limit;
        let (psi_ref, spin_ref) = (psi - limit, -2.5 * (1.0 + e));
        println!(
            "  {v_t:5.1} {psi:8.4} {psi_after:8.4} {psi_ref:8.4} {:7.3} {spin:9.4} {spin_ref:7.3} {:7.3} {}",
            100.0 * (psi_after / psi_ref - 1.0),
            100.0 * (spin / spin_ref - 1.0),
            if sliding { "sliding" } else { "" }
        );
        if sliding {
            for (what, m, rf) in [("Ψ′", psi_after, psi_ref), ("Rω′/μv_n", spin, spin_ref)] {
                if common::rel(m, rf) > 0.02 {
                    failures.push(format!("Ψ = {psi:.4}: {what} = {m:.6} against {rf:.6}"));
                }
            }
        }
        rows.push(vec![
            v_t,
            psi,
            psi_after,
            psi_ref,
            spin,
            spin_ref,
            f64::from(u8::from(sliding)),
        ]);
    }
    write_csv(
        &dir.join("test5.csv"),
        "v_t,psi,psi_after,psi_after_sliding,spin_scaled,spin_scaled_sliding,sliding",
        &rows,
    );
    let psi_max = rows.iter().map(|r| r[1]).fold(0.0, f64::max);
    let slide = grid(limit, psi_max, 100);
    let roll = grid(0.0, limit, 100);
    plot(
        &dir.join("test5_contact_velocity.png"),
        "Chung & Ooi test 5: rebound contact-point velocity",
        "Ψ = v_t / (μ v_n)",
        "Ψ′ = v′_cp,t / (μ v′_n)",
        &[
            Series::line(
                "sliding limit Ψ′ = Ψ − 7",
                slide.iter().map(|&p| (p, p - limit)).collect(),
            ),
            Series::line(
                "rolling limit Ψ′ = 0 (rigid body)",
                roll.iter().map(|&p| (p, 0.0)).collect(),
            ),
            Series::points(
                "demx (Hertz–Mindlin)",
                rows.iter().map(|r| (r[1], r[2])).collect(),
            ),
        ],
    );
    plot(
        &dir.join("test5_rebound_spin.png"),
        "Chung & Ooi test 5: rebound spin",
        "Ψ = v_t / (μ v_n)",
        "R ω′ / (μ v_n) about n × t",
        &[
            Series::line(
                "sliding limit −5",
                slide.iter().map(|&p| (p, -2.5 * (1.0 + e))).collect(),
            ),
            Series::line(
                "rolling limit −(5/7)Ψ (rigid body)",
                roll.iter().map(|&p| (p, -5.0 / 7.0 * p)).collect(),
            ),
            Series::points(
                "demx (Hertz–Mindlin)",
                rows.iter().map(|r| (r[1], r[4])).collect(),
            ),
        ],
    );
    assert!(
        failures.is_empty(),
        "sliding-regime points off by more than 2 %:\n{}",
        failures.join("\n")
    );
}

/// Chung & Ooi test 6 (docs/verification.md §1): an Al-alloy sphere R = 0.1 m hits the rigid plane at
/// v_n = 0.2 m/s with no tangential velocity and a spin ω₀ = 0.175…21 rad/s, μ = 0.4, e = 0.5.
///
/// Signs, all from the measured velocities: t₀ is the unit vector of the incoming contact-point
/// velocity v_cp = v + R ω × n (n = −ẑ towards the wall; here v_cp = R ω₀ × n, |v_cp| = R ω₀),
/// β = −(v′_cp · t₀)/(R ω₀) and x = 3.5 μ (1+e) v_n/(R ω₀) with e = v′_n/v_n the measured
/// restitution. Friction opposes the slip, so in gross sliding (x < 1)
/// v′_cp · t₀ = R ω₀ − 3.5 μ (1+e) v_n and β = x − 1, within 2 %.
///
/// Attraction is off here: the closed form has friction μ F_n act only while the surfaces press
/// together, whereas with attraction allowed μ|F_n| keeps acting through the tensile end of the
/// contact (+6.7 % tangential impulse at e = 0.5). Clipped, the input e = 0.5 gives e ≈ 0.550
/// (docs/verification.md §2), which enters x.
///
/// This pins the seed's Coulomb limit on the whole tangential force (`coulomb_limit = "total"`,
/// the default), with the spring reset to carry the capped force. With LIGGGHTS' rule (spring
/// alone capped, dashpot added unchecked) |F_t| reaches 24 μ|F_n| over the first ~1 % of the
/// contact and the friction impulse is 9 % too large; with the dashpot folded into the reset
/// spring (LAMMPS, `total_less_dashpot`) it comes out 9–17 % too small
/// (`lammps_chung_ooi::lammps_chung_ooi_test6_spinning_sphere_on_plane`).
#[test]
fn test6_spinning_sphere_on_plane() {
    let (r, v_n, mu, e) = (0.1, 0.2, 0.4, 0.5);
    let dir = common::artefact_dir("chung_ooi_test6");
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    println!("test 6");
    println!("  ω0       x        β        ref      err%");
    let spins = [
        0.175, 0.35, 0.7, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 14.0, 17.0, 21.0,
    ];
    for w0 in spins {
        let run = common::run_toml(
            &plane_case(
                "co6",
                &AL_ALLOY,
                r,
                [0.0, 0.0, -v_n],
                [0.0, w0, 0.0],
                mu,
                e,
                false,
            ),
            1,
        );
        let raw = plane_rebound(&run.traj.probes[0]);
        let s0 = norm(raw.cp);
        assert!(common::rel(s0, r * w0) < 1e-12);
        let t0 = scale(raw.cp, 1.0 / s0);
        // The harness's metrics take t from the contact point's slip here (the centre has no
        // tangential velocity): the spin about n × t₀ and the rebound angle are defined, e_t
        // is not (metrics.json: null with its reason).
        let im = run.impact();
        assert_eq!(im.tangent, Tangent::ContactPointSlip);
        assert_eq!(im.restitution_tangential, None);
        let w_raw = dot(raw.w_after, cross([0.0, 0.0, -1.0], t0));
        assert!((im.spin_after.unwrap() - w_raw).abs() < 1e-9 * w_raw.abs().max(1.0));
        let th_raw = dot(raw.cp_after, t0).atan2(raw.v_n_after).to_degrees();
        assert!((im.rebound_angle_deg.unwrap() - th_raw).abs() < 1e-7);
        let e_out = raw.v_n_after / raw.v_n;
        let x = 3.5 * mu * (raw.v_n + raw.v_n_after) / s0;
        let beta = -dot(raw.cp_after, t0) / s0;
        let sliding = x < 1.0;
        let beta_ref = x - 1.0;
        println!(
            "  {w0:6.3} {x:8.4} {beta:8.4} {beta_ref:8.4} {:7.3} e {e_out:.5} {}",
            100.0 * (beta / beta_ref - 1.0),
            if sliding { "sliding" } else { "" }
        );
        if sliding && common::rel(beta, beta_ref) > 0.02 {
            failures.push(format!("x = {x:.4}: β = {beta:.6} against {beta_ref:.6}"));
        }
        rows.push(vec![
            w0,
            x,
            beta,
            beta_ref,
            e_out,
            f64::from(u8::from(sliding)),
        ]);
    }
    write_csv(
        &dir.join("test6.csv"),
        "omega0,x,beta,beta_sliding,e_out,sliding",
        &rows,
    );
    // β against log₁₀ x: the points span x = 0.2 … 25.
    let lx_max = rows
        .iter()
        .map(|r| r[1].log10())
        .fold(f64::NEG_INFINITY, f64::max);
    let lx_min = rows
        .iter()
        .map(|r| r[1].log10())
        .fold(f64::INFINITY, f64::min);
    plot(
        &dir.join("test6_beta.png"),
        "Chung & Ooi test 6: spinning sphere on a plane",
        "log₁₀ x,  x = 3.5 μ (1+e) v_n / (R ω₀)",
        "β = −v′_cp · t₀ / (R ω₀)",
        &[
            Series::line(
                "sliding limit β = x − 1",
                grid(lx_min, 0.0, 100)
                    .iter()
                    .map(|&l| (l, 10f64.powf(l) - 1.0))
                    .collect(),
            ),
            Series::line(
                "rolling limit β = 0 (rigid body)",
                grid(0.0, lx_max, 100).iter().map(|&l| (l, 0.0)).collect(),
            ),
            Series::points(
                "demx (Hertz–Mindlin, attraction off)",
                rows.iter().map(|r| (r[1].log10(), r[2])).collect(),
            ),
        ],
    );
    assert!(
        failures.is_empty(),
        "sliding-regime points off by more than 2 %:\n{}",
        failures.join("\n")
    );
}

/// Chung & Ooi test 7 (docs/verification.md §1): two identical Al-alloy spheres R = 0.1 m at ±0.2 m/s
/// along x, with spins +ω ẑ and −ω ẑ, so that both contact points move at ωR ŷ and the
/// surfaces roll together: no slip, no tangential force, hence ω′ = ω and v′_t = 0 exactly
/// (within 1e-6 relative: |ω′ − ω|/ω and |v′_t|/v). μ = 0.4, e = 0.5; the normal rebound is also
/// checked against e within 1e-3 (test 3's tolerance).
#[test]
fn test7_spheres_rolling_together() {
    let (r, v, mu, e) = (0.1, 0.2, 0.4, 0.5);
    for w in [0.5, 5.0, 20.0] {
        let run = common::run_toml(
            &pair_case("co7", &AL_ALLOY, r, v, [0.0, 0.0, w], [0.0, 0.0, -w], mu, e),
            1,
        );
        let im = run.impact();
        let p1 = run.traj.probe(1).expect("probe 1");
        let p2 = run.traj.probe(2).expect("probe 2");
        let (a, b) = (p1.samples.last().unwrap(), p2.samples.last().unwrap());
        let dw1 = common::rel(a.spin[2], w).max(norm([a.spin[0], a.spin[1], 0.0]) / w);
        let dw2 = common::rel(b.spin[2], -w).max(norm([b.spin[0], b.spin[1], 0.0]) / w);
        let vt1 = norm([0.0, a.velocity[1], a.velocity[2]]) / v;
        let vt2 = norm([0.0, b.velocity[1], b.velocity[2]]) / v;
        let e1 = -a.velocity[0] / v;
        println!(
            "test 7 ω {w:5.1}: |ω′−ω|/ω {dw1:.2e} {dw2:.2e}, |v′_t|/v {vt1:.2e} {vt2:.2e}, \
             e_n {e1:.6} (metric {:.6}), contact {:.4e} s",
            im.restitution_normal, im.contact_time
        );
        assert!(dw1 <= 1e-6 && dw2 <= 1e-6, "spin changed");
        assert!(vt1 <= 1e-6 && vt2 <= 1e-6, "tangential velocity appeared");
        assert!((e1 - e).abs() <= 1e-3 && (im.restitution_normal - e).abs() <= 1e-3);
    }
}
