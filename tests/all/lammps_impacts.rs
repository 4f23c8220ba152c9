//! Issue 20, "What it must show", first item: impacts in the real LAMMPS (`lmp`, Debian's
//! `lammps`, 29 Sep 2021) through demx's deck against the native engine. Where the two codes
//! share the physics (docs/engines.md, "LAMMPS": the linear law with absolute dashpots and
//! `limit_damping`, the Hertz law with E = 2E*, k_t = 8G*, Tsuji's α(e′) = √5|β(e)|), every
//! metric agrees to 1e-9 relative: normal impacts on a plane, a drum and between two unequal
//! spheres at e ∈ {0.1, 0.5, 0.9} (Hertz from 0.2: LAMMPS' Tsuji damping cannot reach native's
//! at e = 0.1), clipped and not; oblique impacts on a plane with friction μ ∈ {0.1, 0.5, 10}
//! under LAMMPS' rules (lever arm r at walls, no tangential dashpot); the same with a
//! tangential dashpot, on a plane and between particles, under native's rendering of LAMMPS'
//! Coulomb rule (`coulomb_limit = "total_less_dashpot"`); and a pair impact on two MPI ranks. The equality does not depend on Δt: t_c/1000 throughout.

use std::path::Path;

use crate::common;

use demx::case::Case;
use demx::engine::lammps;
use demx::engine::liggghts::runner::Runner;
use demx::metrics::impact::{self, ImpactMetrics};
use demx::run_folder::RunFolder;

/// The agreement where the two codes compute the same thing (measured: a few 1e-16).
pub(crate) const SAME: f64 = 1e-9;

pub(crate) fn lammps_or_skip() -> bool {
    if lammps::available() {
        true
    } else {
        common::engine_missing("lammps");
        false
    }
}

/// Runs a case given as TOML text in LAMMPS on `ranks` MPI ranks; its impact metrics.
pub(crate) fn run_lammps(toml: &str, ranks: usize) -> ImpactMetrics {
    let (case, traj) = run_lammps_trajectory(toml, ranks);
    impact::measure_case(&case, &traj)
        .expect("impact metrics")
        .expect("the case has an impact analysis")
}

/// Runs a case given as TOML text in LAMMPS on `ranks` MPI ranks; the case and trajectory.
pub(crate) fn run_lammps_trajectory(
    toml: &str,
    ranks: usize,
) -> (Case, demx::trajectory::Trajectory) {
    std::env::set_var("DEMX_QUIET", "1");
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("case.toml");
    std::fs::write(&path, toml).unwrap();
    let case = Case::load(&path).unwrap_or_else(|e| panic!("case does not load: {e}"));
    let folder = RunFolder::create(&dir.path().join("run"), true).unwrap();
    let runner = Runner {
        ranks,
        ..lammps::runner()
    };
    let (traj, _) =
        lammps::run(&case, &folder, &runner).unwrap_or_else(|e| panic!("LAMMPS run failed: {e}"));
    (case, traj)
}

/// The metrics of both runs, each within [`SAME`] of native's (an undefined one must be
/// undefined in both).
pub(crate) fn compare(label: &str, toml: &str, ranks: usize) -> (ImpactMetrics, ImpactMetrics) {
    let native = common::run_toml(toml, 1).impact();
    let lmp = run_lammps(toml, ranks);
    let pairs = [
        (
            "e_n",
            Some(native.restitution_normal),
            Some(lmp.restitution_normal),
        ),
        ("t_c", Some(native.contact_time), Some(lmp.contact_time)),
        (
            "max overlap",
            Some(native.max_overlap),
            Some(lmp.max_overlap),
        ),
        ("max force", Some(native.max_force), Some(lmp.max_force)),
        (
            "e_t",
            native.restitution_tangential,
            lmp.restitution_tangential,
        ),
        ("spin", native.spin_after, lmp.spin_after),
        ("angle", native.rebound_angle_deg, lmp.rebound_angle_deg),
    ];
    for (what, n, l) in pairs {
        match (n, l) {
            (Some(n), Some(l)) => {
                let d = common::rel(l, n);
                println!("{label}: {what} native {n:.12e}, LAMMPS {l:.12e} (Δ {d:.1e})");
                assert!(d <= SAME, "{label}: {what}: LAMMPS {l} against native {n}");
            }
            (None, None) => {}
            _ => panic!("{label}: {what} is defined in one engine only: {n:?} / {l:?}"),
        }
    }
    (native, lmp)
}

/// The case's header: the linear law's contact lasts about 1.2 ms, the Hertz law's (3 m/s)
/// about 30 µs.
fn header(law: &str, attraction: bool, extra: &str) -> String {
    let duration = if law == "linear" { 2.0e-3 } else { 1.0e-4 };
    format!(
        r#"
version = 1
name = "lammps_impact"
[simulation]
duration = {duration:e}
dt_fraction = 1.0e-3
[contact]
law = "{law}"
attraction = {attraction}
coulomb_limit = "spring"
lever_arm = "overlap_midpoint"
[[material]]
name = "glass"
density = 2500.0
youngs_modulus = 6.0e10
poisson_ratio = 0.25
[[material]]
name = "steel"
density = 7800.0
youngs_modulus = 2.0e11
poisson_ratio = 0.3
[output]
vtk = false
hdf5 = false
{extra}"#
    )
}

/// One interaction between glass and steel: the linear law's k_n or the Hertz law's moduli.
fn interaction(law: &str, e: f64, mu: f64, extra: &str) -> String {
    let stiffness = if law == "linear" { "kn = 1.0e4\n" } else { "" };
    format!(
        "[[interaction]]\nmaterials = [\"glass\", \"steel\"]\nfriction = {mu:?}\n{stiffness}restitution = {e}\n{extra}"
    )
}

const PLANE: &str = r#"
[[particles]]
kind = "list"
material = "glass"
spheres = [{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0051], velocity = [0.0, 0.0, -1.0] }]
[[wall]]
name = "floor"
material = "steel"
shape = { type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }
[analysis]
kind = "impact"
particle = 1
wall = "floor"
"#;

const DRUM: &str = r#"
[[particles]]
kind = "list"
material = "glass"
spheres = [{ id = 1, radius = 0.005, position = [0.0449, 0.0, 0.0], velocity = [1.0, 0.0, 0.0] }]
[[wall]]
name = "drum"
material = "steel"
shape = { type = "cylinder", point = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 1.0], radius = 0.05, side = "inner" }
[analysis]
kind = "impact"
particle = 1
wall = "drum"
"#;

const PAIR: &str = r#"
[[particles]]
kind = "list"
material = "glass"
spheres = [{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0], velocity = [0.5, 0.0, 0.0] }]
[[particles]]
kind = "list"
material = "steel"
spheres = [{ id = 2, radius = 0.003, position = [0.0081, 0.0, 0.0], velocity = [-0.5, 0.0, 0.0] }]
[analysis]
kind = "impact"
particle = 1
other = 2
"#;

/// A normal impact: no friction, so LAMMPS' Coulomb rule and lever arms cannot act. (In the
/// pair, glass–glass and steel–steel never touch: the deck's placeholder coefficients.)
fn normal_case(law: &str, attraction: bool, e: f64, geometry: &str) -> String {
    header(law, attraction, &interaction(law, e, 0.0, "")) + geometry
}

#[test]
fn lammps_linear_normal_impacts_equal_native() {
    if !lammps_or_skip() {
        return;
    }
    for (name, geometry) in [("plane", PLANE), ("pair", PAIR), ("drum", DRUM)] {
        for attraction in [true, false] {
            for e in [0.1, 0.5, 0.9] {
                compare(
                    &format!("linear {name} e={e} attraction={attraction}"),
                    &normal_case("linear", attraction, e, geometry),
                    1,
                );
            }
        }
    }
}

#[test]
fn lammps_hertz_normal_impacts_equal_native() {
    if !lammps_or_skip() {
        return;
    }
    for (name, geometry) in [("plane", PLANE), ("pair", PAIR)] {
        for attraction in [true, false] {
            for e in [0.2, 0.5, 0.9] {
                // 3 m/s, so that the contact starts and ends within the 0.1 ms.
                let toml = normal_case("hertz", attraction, e, geometry)
                    .replace("velocity = [0.0, 0.0, -1.0]", "velocity = [0.0, 0.0, -3.0]")
                    .replace("velocity = [0.5, 0.0, 0.0]", "velocity = [1.5, 0.0, 0.0]")
                    .replace("velocity = [-0.5, 0.0, 0.0]", "velocity = [-1.5, 0.0, 0.0]");
                compare(
                    &format!("Hertz {name} e={e} attraction={attraction}"),
                    &toml,
                    1,
                );
            }
        }
    }
}

/// An oblique impact on a plane under LAMMPS' rules: the lever arm r at the wall, no
/// tangential dashpot (so LAMMPS' Coulomb rule and native's `total` one agree).
fn oblique_case(mu: f64) -> String {
    header(
        "linear",
        false,
        &interaction(
            "linear",
            0.5,
            mu,
            "kt_ratio = 0.2857142857142857\ndamping_t = 0.0\n",
        ),
    )
    .replace("lever_arm = \"overlap_midpoint\"", "lever_arm = \"radius\"")
    .replace("coulomb_limit = \"spring\"", "coulomb_limit = \"total\"")
        + &PLANE.replace("velocity = [0.0, 0.0, -1.0]", "velocity = [1.0, 0.0, -1.0]")
}

#[test]
fn lammps_oblique_impacts_on_a_plane_equal_native() {
    if !lammps_or_skip() {
        return;
    }
    for mu in [0.1, 0.5, 10.0] {
        let (native, _) = compare(&format!("oblique μ={mu}"), &oblique_case(mu), 1);
        assert!(
            native.spin_after.is_some_and(|w| w.abs() > 1.0),
            "μ={mu}: no spin"
        );
    }
}

/// An oblique impact with friction and a tangential dashpot (the linear law's default: the
/// normal damping ratio; the Hertz law's: native's γ_t) under LAMMPS' Coulomb rule
/// (`coulomb_limit = "total_less_dashpot"`) and lever arms (between particles the torque at
/// r − δ/2 and the slip at r, `midpoint_torque`; r at walls): on the plane and between the
/// unequal spheres, sliding at 1 m/s (3 m/s for Hertz)
/// across a normal approach of the same speed.
fn dashpot_case(law: &str, mu: f64, geometry: &str) -> String {
    let (v, speed) = if law == "linear" {
        (1.0, "1.0")
    } else {
        (3.0, "3.0")
    };
    let geometry = geometry
        .replace(
            "velocity = [0.0, 0.0, -1.0]",
            &format!("velocity = [{speed}, 0.0, -{speed}]"),
        )
        .replace(
            "velocity = [0.5, 0.0, 0.0]",
            &format!("velocity = [{}, {speed}, 0.0]", 0.5 * v),
        )
        .replace(
            "velocity = [-0.5, 0.0, 0.0]",
            &format!("velocity = [-{}, 0.0, 0.0]", 0.5 * v),
        );
    lammps_rules(&header(law, false, &interaction(law, 0.5, mu, ""))) + &geometry
}

/// A case (TOML) under the contact rules LAMMPS fixes (docs/engines.md, "LAMMPS"): the Coulomb
/// cap on spring and dashpot with the spring reset to carry the cap less the dashpot
/// (`total_less_dashpot`), between particles the tangential force at r − δ/2 with the slip at
/// r (`midpoint_torque`), both at r on a wall. The case's own rule keys give way.
pub(crate) fn lammps_rules(toml: &str) -> String {
    let rule_key = |l: &str| {
        ["coulomb_limit", "lever_arm", "wall_lever_arm"]
            .iter()
            .any(|k| l.trim_start().starts_with(&format!("{k} ")))
    };
    let kept: Vec<&str> = toml.lines().filter(|l| !rule_key(l)).collect();
    (kept.join("\n") + "\n").replacen(
        "[contact]\n",
        "[contact]\ncoulomb_limit = \"total_less_dashpot\"\nlever_arm = \"midpoint_torque\"\n\
         wall_lever_arm = \"radius\"\n",
        1,
    )
}

/// LAMMPS' Coulomb rule, where it differs from the other two (friction with a tangential
/// dashpot), is native's `total_less_dashpot`: every metric within 1e-9, for the linear and
/// Hertz laws, on a plane and between particles, at μ ∈ {0.2, 0.3, 0.5}. The rule is what is
/// tested: for each law and geometry, native's `total` rule, which resets the spring to carry
/// the whole cap, misses LAMMPS' e_t by more than 1 % at one μ at least (the rules part where
/// the contact passes from sliding to sticking; they agree in gross sliding and in sticking).
#[test]
fn lammps_coulomb_rule_is_natives_total_less_dashpot() {
    if !lammps_or_skip() {
        return;
    }
    for law in ["linear", "hertz"] {
        for (name, geometry) in [("plane", PLANE), ("pair", PAIR)] {
            let mut apart: f64 = 0.0;
            for mu in [0.2, 0.3, 0.5] {
                let toml = dashpot_case(law, mu, geometry);
                let label = format!("{law} {name} μ={mu} with a tangential dashpot");
                let (native, _) = compare(&label, &toml, 1);
                let total =
                    common::run_toml(&toml.replace("\"total_less_dashpot\"", "\"total\""), 1)
                        .impact();
                let (a, b) = (
                    native.restitution_tangential.expect("e_t"),
                    total.restitution_tangential.expect("e_t"),
                );
                println!("{label}: e_t {a:.6}, under the `total` rule {b:.6}");
                apart = apart.max(common::rel(b, a));
            }
            assert!(
                apart > 0.01,
                "{law} {name}: the rules agree within {apart:.1e}: the cases do not test the rule"
            );
        }
    }
}

#[test]
fn lammps_on_two_ranks_equals_one() {
    if !lammps_or_skip() {
        return;
    }
    let toml = normal_case("linear", false, 0.5, PAIR);
    let one = run_lammps(&toml, 1);
    let two = run_lammps(&toml, 2);
    for (what, a, b) in [
        ("e_n", one.restitution_normal, two.restitution_normal),
        ("t_c", one.contact_time, two.contact_time),
    ] {
        assert!(common::rel(a, b) <= SAME, "{what}: 1 rank {a}, 2 ranks {b}");
    }
}

/// LAMMPS refuses what its rules would change, naming the key: the lever arm r − δ/2 at a wall
/// with friction, a Coulomb limit with friction and a tangential dashpot, a mesh wall, and a
/// Hertz restitution its Tsuji damping cannot reach. Nothing runs.
#[test]
fn lammps_refuses_what_its_rules_would_change() {
    let refusal = |toml: &str| -> Vec<String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("case.toml");
        std::fs::write(&path, toml).unwrap();
        let square = [[
            [-0.1, -0.1, 0.0],
            [0.1, -0.1, 0.0],
            [0.1, 0.1, 0.0],
            [-0.1, 0.1, 0.0],
        ]
        .map(|p| demx::geometry::Vec3::new(p[0], p[1], p[2]))];
        let mut tris = Vec::new();
        crate::meshes::quad(&mut tris, square[0]);
        std::fs::write(
            dir.path().join("square.stl"),
            crate::meshes::stl("square", &tris),
        )
        .unwrap();
        let case = Case::load(&path).unwrap();
        demx::engine::lammps::translator::refusals(&case)
            .into_iter()
            .map(|u| u.to_string())
            .collect()
    };
    let friction = header("linear", false, &interaction("linear", 0.5, 0.3, "")) + PLANE;
    let r = refusal(&friction);
    assert!(
        r.iter()
            .any(|u| u.starts_with("contact.coulomb_limit: LAMMPS")),
        "{r:?}"
    );
    assert!(
        r.iter()
            .any(|u| u.starts_with("contact.wall_lever_arm: LAMMPS")),
        "{r:?}"
    );
    let mesh = normal_case("linear", false, 0.5, PLANE).replace(
        "shape = { type = \"plane\", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }",
        "shape = { type = \"mesh\", file = \"square.stl\" }",
    );
    let r = refusal(&mesh);
    assert!(
        r.len() == 1 && r[0].contains("triangle-mesh wall \"floor\""),
        "{r:?}"
    );
    let r = refusal(&normal_case("hertz", false, 0.1, PLANE));
    assert!(
        r.len() == 1 && r[0].starts_with("interaction.restitution: LAMMPS"),
        "{r:?}"
    );
    assert!(refusal(&normal_case("hertz", false, 0.5, PLANE)).is_empty());
    assert!(refusal(&oblique_case(0.5)).is_empty());
    for law in ["linear", "hertz"] {
        for geometry in [PLANE, PAIR] {
            let r = refusal(&dashpot_case(law, 0.5, geometry));
            assert!(r.is_empty(), "{law}: {r:?}");
        }
    }
}

/// `lammps_inputs/` holds the deck of every case in `verification/cases/` (or `UNSUPPORTED.txt`
/// with the first reason LAMMPS cannot express it); this is `demx gen --check`'s comparison.
/// Regenerate with `demx gen --update`.
#[test]
fn committed_lammps_inputs_match_the_generator() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let diffs = lammps::check_inputs(
        &root.join("verification/cases"),
        &root.join("lammps_inputs"),
    )
    .unwrap();
    assert!(
        diffs.is_empty(),
        "lammps_inputs/ is stale (run `demx gen --update`):\n{}",
        diffs.join("\n")
    );
}

/// `contact.wall_lever_arm` moves the contact point of particle–wall contacts alone: an oblique
/// impact on a plane under `lever_arm = "overlap_midpoint"`, `wall_lever_arm = "radius"` is
/// bitwise the one under `lever_arm = "radius"`, and an oblique pair impact is bitwise the one
/// without `wall_lever_arm` (native runs; the rule LAMMPS fixes, docs/engines.md).
#[test]
fn the_wall_lever_arm_acts_at_walls_only() {
    let plane = oblique_case(0.5);
    let mixed = plane.replace(
        "lever_arm = \"radius\"",
        "lever_arm = \"overlap_midpoint\"\nwall_lever_arm = \"radius\"",
    );
    let (a, b) = (
        common::run_toml(&plane, 1).impact(),
        common::run_toml(&mixed, 1).impact(),
    );
    assert_eq!(a.spin_after, b.spin_after);
    assert_eq!(a.restitution_tangential, b.restitution_tangential);
    let midpoint = plane.replace("lever_arm = \"radius\"", "lever_arm = \"overlap_midpoint\"");
    let c = common::run_toml(&midpoint, 1).impact();
    assert!(
        c.spin_after != a.spin_after,
        "the wall's lever arm made no difference"
    );

    let pair = header(
        "linear",
        false,
        &interaction("linear", 0.5, 0.5, "kt_ratio = 0.2857142857142857\n"),
    ) + &PAIR.replace("velocity = [0.5, 0.0, 0.0]", "velocity = [0.5, 0.2, 0.0]");
    let pair_mixed = pair.replace(
        "lever_arm = \"overlap_midpoint\"",
        "lever_arm = \"overlap_midpoint\"\nwall_lever_arm = \"radius\"",
    );
    let (p, q) = (
        common::run_toml(&pair, 1).impact(),
        common::run_toml(&pair_mixed, 1).impact(),
    );
    assert!(p.spin_after.is_some_and(|w| w.abs() > 0.0));
    assert_eq!(p.spin_after, q.spin_after);
    assert_eq!(p.restitution_tangential, q.restitution_tangential);
}

/// The wall loads LAMMPS' deck sums from `fix wall/gran … contacts` (force on the wall, torque
/// about the origin at the case's contact point) are native's, sample by sample, within 1e-9 of
/// the largest: a normal impact (contact point r − δ/2) and an oblique one with friction
/// (contact point r, so the torque has a part from the tangential force too).
#[test]
fn lammps_wall_loads_equal_natives() {
    if !lammps_or_skip() {
        return;
    }
    let normal = normal_case("linear", false, 0.5, PLANE)
        .replace("velocity = [0.0, 0.0, -1.0]", "velocity = [0.3, 0.0, -1.0]");
    for (label, toml) in [("normal", normal), ("oblique", oblique_case(0.5))] {
        let native = common::run_toml(&toml, 1).traj;
        let (_, lmp) = run_lammps_trajectory(&toml, 1);
        let (n, l) = (&native.walls[0].1, &lmp.walls[0].1);
        assert!(
            l.len() > 100,
            "{label}: only {} LAMMPS wall samples",
            l.len()
        );
        let peak = |f: fn(&demx::trajectory::WallSample) -> [f64; 3]| {
            n.iter().flat_map(f).fold(0.0f64, |m, x| m.max(x.abs()))
        };
        let (fmax, tmax) = (peak(|s| s.force), peak(|s| s.torque));
        assert!(
            fmax > 1.0 && tmax > 1e-5,
            "{label}: no load ({fmax}, {tmax})"
        );
        let mut worst = (0.0f64, 0.0f64);
        for b in l {
            // Native's sample of the same step.
            let a = n
                .iter()
                .find(|a| ((a.time - b.time) / lmp.dt).abs() < 0.5)
                .unwrap_or_else(|| panic!("{label}: native has no sample at {}", b.time));
            for k in 0..3 {
                worst.0 = worst.0.max((a.force[k] - b.force[k]).abs() / fmax);
                worst.1 = worst.1.max((a.torque[k] - b.torque[k]).abs() / tmax);
            }
        }
        println!(
            "{label}: wall force within {:.1e}, torque within {:.1e} of the peak",
            worst.0, worst.1
        );
        assert!(worst.0 <= SAME && worst.1 <= SAME, "{label}: {worst:?}");
    }
}
