//! Energy conservation: with e = 1 (no dashpot), no friction and velocity Verlet, a gas of spheres
//! colliding with each other and with the walls of a closed box keeps its kinetic energy: the
//! drift between contact-free instants stays below 1e-4 over many collisions (the contact is a
//! conservative spring, and velocity Verlet is symplectic; what remains is the O(Δt²) error of
//! entering and leaving a contact between two steps).

mod common;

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
