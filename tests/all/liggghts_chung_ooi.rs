//! Issue 3: Chung & Ooi (2011) tests 3 and 7 (docs/verification.md §1) with the Hertz law run in
//! LIGGGHTS through demx's deck (`model hertz tangential history`), against the closed forms and
//! against the native engine on the same case. The set-ups are tests/all/chung_ooi.rs's (Δt = t_c/2000,
//! "rigid" plane = a wall material with 10⁶ × the sphere's E), with LIGGGHTS' contact rules
//! (`coulomb_limit = "spring"`, `lever_arm = "overlap_midpoint"`) so that the deck can be written.
//!
//! - Test 3: Al oxide sphere R = 2.5 mm on the rigid plane at 3.9 m/s, μ = 0, e_in = 0.2 … 1.0,
//!   attraction allowed: e_out = e_in within 1e-3 in LIGGGHTS, and LIGGGHTS = native within 1e-3.
//! - Test 7: two Al-alloy spheres R = 0.1 m at ±0.2 m/s with spins +ω ẑ, −ω ẑ (the surfaces roll
//!   together), μ = 0.4, e = 0.5: ω′ = ω and v′_t = 0 within 1e-6 relative, e_n = e within 1e-3.
//!
//! `cargo test --release --test all liggghts_chung_ooi:: -- --nocapture` prints the tables.

use crate::common;
use crate::liggghts_common;

use std::f64::consts::PI;

struct Mat {
    name: &'static str,
    youngs: f64,
    poisson: f64,
    density: f64,
}

const AL_ALLOY: Mat = Mat {
    name: "al_alloy",
    youngs: 70e9,
    poisson: 0.30,
    density: 2699.0,
};
const AL_OXIDE: Mat = Mat {
    name: "al_oxide",
    youngs: 380e9,
    poisson: 0.23,
    density: 4000.0,
};
const RIGID_FACTOR: f64 = 1e6;
const STEPS_PER_CONTACT: f64 = 2000.0;

fn mass(m: &Mat, r: f64) -> f64 {
    m.density * 4.0 / 3.0 * PI * r.powi(3)
}

/// Hertz contact time t_c = 2.868 (m*²/(R* E*² v))^(1/5).
fn contact_time(m_eff: f64, r_eff: f64, e_star: f64, v: f64) -> f64 {
    2.868 * (m_eff * m_eff / (r_eff * e_star * e_star * v)).powf(0.2)
}

fn v3(a: [f64; 3]) -> String {
    format!("[{:e}, {:e}, {:e}]", a[0], a[1], a[2])
}

fn material(name: &str, m: &Mat, youngs: f64) -> String {
    format!(
        "[[material]]\nname = \"{name}\"\ndensity = {:e}\nyoungs_modulus = {youngs:e}\npoisson_ratio = {:e}\n\n",
        m.density, m.poisson
    )
}

fn header(name: &str, dt: f64, duration: f64) -> String {
    format!(
        "version = 1\nname = \"{name}\"\n\n[simulation]\nduration = {duration:e}\ndt = {dt:e}\n\
         gravity = [0.0, 0.0, 0.0]\n\n[contact]\nlaw = \"hertz\"\nattraction = true\n\
         coulomb_limit = \"spring\"\nlever_arm = \"overlap_midpoint\"\n\n\
         [output]\nvtk = false\nhdf5 = false\nseries_interval = 0.0\n\n"
    )
}

/// Test 3's case: the sphere starts v t_c/20 above the plane; the run lasts the approach + 2.5 t_c.
fn test3_case(e: f64) -> String {
    let (m, r, v) = (&AL_OXIDE, 2.5e-3, 3.9);
    let s = 1.0 - m.poisson * m.poisson;
    let e_star = 1.0 / (s / m.youngs + s / (RIGID_FACTOR * m.youngs));
    let tc = contact_time(mass(m, r), r, e_star, v);
    let gap = v * tc / 20.0;
    let mut t = header("lco3", tc / STEPS_PER_CONTACT, gap / v + 2.5 * tc);
    t += &material(m.name, m, m.youngs);
    t += &material("rigid", m, RIGID_FACTOR * m.youngs);
    t += &format!(
        "[[interaction]]\nmaterials = [\"{}\", \"rigid\"]\nfriction = 0.0\nrestitution = {e:e}\n\n",
        m.name
    );
    t += &format!(
        "[[particles]]\nkind = \"list\"\nmaterial = \"{}\"\nspheres = [{{ id = 1, radius = {r:e}, \
         position = {}, velocity = {} }}]\n\n",
        m.name,
        v3([0.0, 0.0, r + gap]),
        v3([0.0, 0.0, -v])
    );
    t += "[[wall]]\nname = \"floor\"\nmaterial = \"rigid\"\n\
          shape = { type = \"plane\", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }\n\n\
          [analysis]\nkind = \"impact\"\nparticle = 1\nwall = \"floor\"\n";
    t
}

/// Test 7's case: spheres 1 (at −x, +v, spin +ω ẑ) and 2 (at +x, −v, spin −ω ẑ).
fn test7_case(w: f64) -> String {
    let (m, r, v, mu, e) = (&AL_ALLOY, 0.1, 0.2, 0.4, 0.5);
    let ms = mass(m, r);
    let e_star = 1.0 / (2.0 * (1.0 - m.poisson * m.poisson) / m.youngs);
    let tc = contact_time(0.5 * ms, 0.5 * r, e_star, 2.0 * v);
    let gap = 2.0 * v * tc / 20.0;
    let mut t = header("lco7", tc / STEPS_PER_CONTACT, gap / (2.0 * v) + 2.5 * tc);
    t += &material(m.name, m, m.youngs);
    t += &format!(
        "[[interaction]]\nmaterials = [\"{0}\", \"{0}\"]\nfriction = {mu:e}\nrestitution = {e:e}\n\n",
        m.name
    );
    let x = r + 0.5 * gap;
    t += &format!(
        "[[particles]]\nkind = \"list\"\nmaterial = \"{}\"\nspheres = [\n  \
         {{ id = 1, radius = {r:e}, position = {}, velocity = {}, spin = {} }},\n  \
         {{ id = 2, radius = {r:e}, position = {}, velocity = {}, spin = {} }},\n]\n\n",
        m.name,
        v3([-x, 0.0, 0.0]),
        v3([v, 0.0, 0.0]),
        v3([0.0, 0.0, w]),
        v3([x, 0.0, 0.0]),
        v3([-v, 0.0, 0.0]),
        v3([0.0, 0.0, -w])
    );
    t += "[analysis]\nkind = \"impact\"\nparticle = 1\nother = 2\n";
    t
}

#[test]
fn liggghts_chung_ooi_test3_restitution() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    println!("  e_in   LIGGGHTS e_out  native e_out   |L−e_in|   |L−N|");
    let mut failures = Vec::new();
    for e_in in [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0] {
        let toml = test3_case(e_in);
        let l = liggghts_common::run_liggghts(&toml, &[]);
        let n = common::run_toml(&toml, 1);
        // Raw e from the first and last samples (free flight outside the contact).
        let raw = |p: &demx::trajectory::Probe| {
            p.samples.last().unwrap().velocity[2] / -p.samples.first().unwrap().velocity[2]
        };
        let (el, en) = (raw(&l.traj.probes[0]), raw(&n.traj.probes[0]));
        let el_metric = l.impact().restitution_normal;
        println!(
            "  {e_in:.1}   {el:.7}      {en:.7}      {:.2e}   {:.2e}",
            (el - e_in).abs(),
            (el - en).abs()
        );
        if (el - e_in).abs() > 1e-3 || (el_metric - e_in).abs() > 1e-3 {
            failures.push(format!(
                "e_in {e_in}: LIGGGHTS e_out {el} (metric {el_metric})"
            ));
        }
        if (el - en).abs() > 1e-3 {
            failures.push(format!("e_in {e_in}: LIGGGHTS {el} against native {en}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn liggghts_chung_ooi_test7_rolling_together() {
    if !liggghts_common::liggghts_or_skip() {
        return;
    }
    let (v, e) = (0.2, 0.5);
    let norm = |a: [f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    for w in [0.5, 5.0, 20.0] {
        let toml = test7_case(w);
        let l = liggghts_common::run_liggghts(&toml, &[]);
        let n = common::run_toml(&toml, 1);
        let a = l.traj.probe(1).expect("probe 1").samples.last().unwrap();
        let b = l.traj.probe(2).expect("probe 2").samples.last().unwrap();
        let dw1 = common::rel(a.spin[2], w).max(norm([a.spin[0], a.spin[1], 0.0]) / w);
        let dw2 = common::rel(b.spin[2], -w).max(norm([b.spin[0], b.spin[1], 0.0]) / w);
        let vt1 = norm([0.0, a.velocity[1], a.velocity[2]]) / v;
        let vt2 = norm([0.0, b.velocity[1], b.velocity[2]]) / v;
        let e1 = -a.velocity[0] / v;
        let en = -n.traj.probe(1).unwrap().samples.last().unwrap().velocity[0] / v;
        println!(
            "test 7 ω {w:5.1}: LIGGGHTS |ω′−ω|/ω {dw1:.2e} {dw2:.2e}, |v′_t|/v {vt1:.2e} {vt2:.2e}, \
             e_n {e1:.6} (native {en:.6})"
        );
        assert!(dw1 <= 1e-6 && dw2 <= 1e-6, "ω {w}: spin changed");
        assert!(
            vt1 <= 1e-6 && vt2 <= 1e-6,
            "ω {w}: tangential velocity appeared"
        );
        assert!((e1 - e).abs() <= 1e-3, "ω {w}: e_n {e1}");
        assert!(
            (e1 - en).abs() <= 1e-3,
            "ω {w}: LIGGGHTS e_n {e1}, native {en}"
        );
    }
}
