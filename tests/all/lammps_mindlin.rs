//! Issue 19: LAMMPS' rescaled Mindlin models, `tangential mindlin_rescale` and
//! `mindlin_rescale/force`, are native's `mindlin_rescale` and `mindlin_rescale_force`
//! (src/physics/contact/tangential_rescale.rs): Chung & Ooi tests 4 and 5 (tests/all/chung_ooi.rs's
//! set-ups, docs/verification.md §1) under LAMMPS' contact rules, at incidences that stick,
//! partly slip and slide, with every metric within 1e-9 of native (`lammps_impacts::compare`)
//! in the real `lmp`. The micro-slip points are the ones where the rescale acts: there the
//! models differ from LAMMPS' plain `mindlin` (and from each other) by more than 1 %, so the
//! equality is not the same law twice.
//!
//! `cargo test --release --test all lammps_mindlin -- --nocapture` prints the values.

use crate::chung_ooi::{plane_case, AL_OXIDE, STEEL};
use crate::chung_ooi_micro_slip::with_tangential;
use crate::common;
use crate::lammps_impacts::{compare, lammps_or_skip, lammps_rules};

/// Test 4 at 5°, 15° and 60° (stick, partial slip, sliding) and test 5 at Ψ = 0.6, 2.3 and 9.
fn cases() -> Vec<(String, String)> {
    let (r, speed, mu, e) = (2.5e-3, 3.9, 0.092, 0.98);
    let mut out = Vec::new();
    for deg in [5.0_f64, 15.0, 60.0] {
        let th = deg.to_radians();
        let vel = [speed * th.sin(), 0.0, -speed * th.cos()];
        let toml = plane_case("lmd4", &AL_OXIDE, r, vel, [0.0; 3], mu, e, true);
        out.push((format!("test 4 θ {deg}°"), lammps_rules(&toml)));
    }
    for psi in [0.6, 2.3, 9.0] {
        let (v_n, mu) = (5.0, 0.3);
        let vel = [psi * mu * v_n, 0.0, -v_n];
        let toml = plane_case("lmd5", &STEEL, 10e-6, vel, [0.0; 3], mu, 1.0, true);
        out.push((format!("test 5 Ψ {psi}"), lammps_rules(&toml)));
    }
    out
}

#[test]
fn lammps_mindlin_rescale_models_are_natives() {
    if !lammps_or_skip() {
        return;
    }
    for model in ["mindlin_rescale", "mindlin_rescale_force"] {
        let mut differs = false;
        for (label, toml) in cases() {
            let (native, _) = compare(
                &format!("{model} {label}"),
                &with_tangential(&toml, model),
                1,
            );
            // The same impact under LAMMPS' plain `mindlin` (demx's `history`).
            let plain = common::run_toml(&toml, 1).impact();
            let rel = common::rel(native.spin_after.unwrap(), plain.spin_after.unwrap());
            println!(
                "{model} {label}: ω′ {:.6} against mindlin's {:.6} ({:.2} %)",
                native.spin_after.unwrap(),
                plain.spin_after.unwrap(),
                100.0 * rel
            );
            differs |= rel > 0.01;
        }
        assert!(
            differs,
            "{model} never differs from the total spring: the rescale is not tested"
        );
    }
}
