//! Energy conservation: with e = 1 (no dashpot), no friction and velocity Verlet, a gas of spheres
//! colliding with each other and with the walls of a closed box keeps its kinetic energy: the
//! drift between contact-free instants stays below 1e-4 over many collisions (the contact is a
//! conservative spring, and velocity Verlet is symplectic; what remains is the O(Δt²) error of
//! entering and leaving a contact between two steps).

use crate::common;

#[test]
fn elastic_gas_in_a_box_conserves_energy() {
    let walls: String = [
        ("x0", [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]),
        ("x1", [0.05, 0.0, 0.0], [-1.0, 0.0, 0.0]),
        ("y0", [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
        ("y1", [0.0, 0.05, 0.0], [0.0, -1.0, 0.0]),
        ("z0", [0.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
        ("z1", [0.0, 0.0, 0.05], [0.0, 0.0, -1.0]),
    ]
    .iter()
    .map(|(n, p, q)| {
        format!(
            "[[wall]]\nname = \"{n}\"\nmaterial = \"steel\"\nshape = {{ type = \"plane\", point = {p:?}, normal = {q:?} }}\n"
        )
    })
    .collect();
    let toml = format!(
        r#"
version = 1
name = "elastic_gas"
[simulation]
duration = 0.5
dt_fraction = 0.01
[contact]
law = "linear"
attraction = true
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.0
kn = 1.0e4
damping_n = 0.0
[[interaction]]
materials = ["glass", "steel"]
friction = 0.0
kn = 1.0e4
damping_n = 0.0
[[particles]]
kind = "insert"
material = "glass"
count = 40
seed = 7
radius = {{ distribution = "uniform", min = 0.003, max = 0.005 }}
region = {{ shape = "box", min = [0.0, 0.0, 0.0], max = [0.05, 0.05, 0.05] }}
velocity = [0.3, -0.2, 0.25]
[output]
vtk = false
hdf5 = false
series_interval = 1.0e-4
{walls}
"#
    );
    let run = common::run_toml(&toml, 1);
    let free: Vec<_> = run
        .traj
        .series
        .iter()
        .filter(|r| r.particle_contacts == 0 && r.wall_contacts == 0)
        .collect();
    let (first, last) = (free[0], free[free.len() - 1]);
    let drift = common::rel(last.kinetic, first.kinetic);
    let collisions: u64 = run
        .traj
        .series
        .windows(2)
        .map(|w| {
            (w[1].particle_contacts + w[1].wall_contacts)
                .saturating_sub(w[0].particle_contacts + w[0].wall_contacts)
        })
        .sum();
    println!(
        "kinetic energy {:.10e} J at t = {:.4} s, {:.10e} J at t = {:.4} s: drift {drift:.2e} over ≥ {collisions} contacts",
        first.kinetic, first.time, last.kinetic, last.time
    );
    assert!(
        collisions > 100,
        "only {collisions} contacts: the test would prove nothing"
    );
    assert!(drift < 1e-4, "energy drift {drift:e}");
}

/// The dissipation rate the native engine reports (dashpots, Coulomb sliding, springs dropped
/// when a contact ends) integrates to the kinetic energy an impact loses: the bookkeeping the mill
/// power balance (docs/verification.md §5, τω = mean dissipation) relies on. An oblique impact with
/// friction on a plane and between two spheres, normal force clipped and unclipped; no gravity,
/// so all lost energy went through the contacts. Rate sampled every step (a rectangle sum). With
/// the rate taken at the full-step velocities velocity Verlet's work is done with, the sum equals
/// the loss to 2.8e-6 at dt = t_c/1000 and 1.3e-7 at t_c/4000, second order in dt (with the
/// half-step velocities: 1.5e-3 and 3.8e-4, first order): a bookkeeping error of 1e-5 shows.
#[test]
fn dissipation_rate_integrates_to_the_energy_lost() {
    for (attraction, pair) in [(true, false), (false, false), (false, true)] {
        let spheres = if pair {
            "{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0055], velocity = [1.0, 0.0, -1.0], spin = [0.0, 30.0, 0.0] },\n { id = 2, radius = 0.005, position = [0.0, 0.0, -0.0055], velocity = [0.0, 0.0, 0.0] }"
        } else {
            "{ id = 1, radius = 0.005, position = [0.0, 0.0, 0.0055], velocity = [1.0, 0.0, -1.0], spin = [0.0, 30.0, 0.0] }"
        };
        let wall = if pair {
            ""
        } else {
            "[[wall]]\nname = \"floor\"\nmaterial = \"steel\"\nshape = { type = \"plane\", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }\n"
        };
        let toml = format!(
            r#"
version = 1
name = "dissipation"
[simulation]
duration = 3.0e-3
dt_fraction = 1.0e-3
gravity = [0.0, 0.0, 0.0]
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
materials = ["glass", "glass"]
friction = 0.3
kn = 1.0e4
kt_ratio = 0.2857142857142857
restitution = 0.5
[[interaction]]
materials = ["glass", "steel"]
friction = 0.3
kn = 1.0e4
kt_ratio = 0.2857142857142857
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{spheres}]
[output]
vtk = false
hdf5 = false
{wall}
"#
        );
        let run = common::run_toml(&toml, 1);
        let s = &run.traj.series;
        let energy = |r: &demx::trajectory::SeriesRow| r.kinetic + r.rotational;
        let (first, last) = (&s[0], &s[s.len() - 1]);
        assert_eq!(
            last.particle_contacts + last.wall_contacts,
            0,
            "still in contact"
        );
        let lost = energy(first) - energy(last);
        let dissipated: f64 = s[1..]
            .iter()
            .map(|r| r.dissipation.expect("native reports dissipation") * run.traj.dt)
            .sum();
        println!(
            "attraction {attraction}, pair {pair}: lost {lost:.6e} J, dissipated {dissipated:.6e} J, {:.2e}",
            common::rel(dissipated, lost)
        );
        assert!(lost > 0.1 * energy(first), "too little lost to test");
        assert!(common::rel(dissipated, lost) < 1e-5);
    }
}
