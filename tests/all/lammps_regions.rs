//! What LAMMPS 2021's region walls do at edges (issue 20, item 5), measured in the real `lmp`
//! with decks written here, not by demx: the facts behind the refusal of a bin with an orifice
//! (`src/engine/lammps/translator.rs`, `generated_shape`; docs/engines.md, "LAMMPS"). A sphere
//! r = 2 mm falls at 0.5 m/s, frictionless and undamped, next to the rim of a hole r_h = 14 mm:
//!
//! - over the edge of one region (a disc `cylinder … side out`), centre 1.5 mm outside it: the
//!   edge pushes it off sideways, as an edge contact does;
//! - over the rim of a floor with that hole (`intersect` of a disc and a `side out` cylinder),
//!   centre 0.5 mm inside the hole: nothing touches it while it overlaps the rim's edge, by
//!   0.9 mm when its centre is 1 mm above the floor, and then the hole's side, met with that
//!   overlap, throws it sideways at metres per second. An intersection's surfaces each keep
//!   only the contacts that lie on the other region, so the edge where they meet is lost.

use std::process::Command;

use crate::lammps_impacts::lammps_or_skip;

/// The sphere's (x, z, v_x, v_z) every 500 steps of 1 µs, over 12 ms, from centre (ρ, 0, 4 mm)
/// falling onto the wall `region` (the region named `wall`).
fn fall(rho: f64, region: &str) -> Vec<[f64; 4]> {
    let dir = tempfile::tempdir().unwrap();
    let deck = format!(
        "units si\natom_style sphere\natom_modify map array\nboundary f f f\n\
         region box block -0.05 0.05 -0.05 0.05 -0.05 0.05\ncreate_box 1 box\n\
         create_atoms 1 single {rho:e} 0.0 0.004\nset atom 1 diameter 0.004 density 2500\n\
         velocity all set 0.0 0.0 -0.5\npair_style granular\n\
         pair_coeff * * hooke 2000 0.0 tangential linear_history 0 0 0 damping velocity\n\
         comm_modify vel yes\n{region}\n\
         fix w all wall/gran/region granular hooke 2000 0.0 tangential linear_history 0 0 0 \
         damping velocity region wall\n\
         fix 1 all nve/sphere\ntimestep 1e-6\n\
         variable x equal x[1]\nvariable z equal z[1]\nvariable vx equal vx[1]\n\
         variable vz equal vz[1]\nthermo_style custom step v_x v_z v_vx v_vz\n\
         thermo_modify format float %.17g\nthermo 500\nrun 12000\n"
    );
    let path = dir.path().join("in.region");
    std::fs::write(&path, deck).unwrap();
    let out = Command::new("lmp")
        .args(["-log", "none", "-in"])
        .arg(&path)
        .current_dir(dir.path())
        .output()
        .expect("lmp starts");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "lmp failed:\n{text}");
    text.lines()
        .skip_while(|l| !l.trim_start().starts_with("Step"))
        .skip(1)
        .map_while(|l| {
            let v: Vec<f64> = l
                .split_whitespace()
                .filter_map(|w| w.parse().ok())
                .collect();
            (v.len() == 5).then(|| [v[1], v[2], v[3], v[4]])
        })
        .collect()
}

#[test]
fn lammps_keeps_a_regions_edge_but_loses_an_intersections() {
    if !lammps_or_skip() {
        return;
    }
    // One region, a disc of radius r_h: its edge deflects the sphere outwards.
    let disc = fall(
        0.0155,
        "region wall cylinder z 0 0 0.014 -0.002 0.0 side out",
    );
    let end = disc.last().unwrap();
    println!("disc edge: after {:?}", end);
    assert!(
        end[2] > 0.3 && end[3].abs() < 0.3,
        "no edge contact: {end:?}"
    );

    // A floor of radius 24 mm with the hole: the sphere overlapping the rim gets no force.
    let floor = "region outer cylinder z 0 0 0.024 -0.002 0.0\n\
                 region hole cylinder z 0 0 0.014 -1 1 side out\n\
                 region wall intersect 2 outer hole side out";
    let rim = fall(0.0135, floor);
    for s in &rim {
        println!(
            "rim: x {:.6} z {:.6} v_x {:.4} v_z {:.4}",
            s[0], s[1], s[2], s[3]
        );
    }
    // Its centre 1 mm above the floor, 0.5 mm inside the hole: 0.88 mm into the rim's edge.
    let sunk = rim
        .iter()
        .find(|s| (s[1] - 0.001).abs() < 1e-9)
        .expect("a sample at z = 1 mm");
    let into_edge = 0.002 - (0.0005f64.hypot(0.001));
    assert!(into_edge > 8e-4);
    assert!(
        sunk[2] == 0.0 && (sunk[3] + 0.5).abs() < 1e-12,
        "the rim pushed: {sunk:?}"
    );
    let kick = rim.iter().map(|s| s[2].abs()).fold(0.0, f64::max);
    assert!(kick > 1.0, "no kick from the throat: {kick} m/s");
}
