//! The deck writer: a case → a LIGGGHTS 3.8 input deck (`in.liggghts`), its particle data
//! (`data.liggghts`) and the STL files of its mesh walls (`wall_K.stl`).
//!
//! Atom types: every material that particles use gets a type, and every material that walls use
//! gets another one, so that a particle–particle and a particle–wall contact of the same two
//! materials can carry different parameters (their reduced masses differ, so the dashpot derived
//! from one restitution differs). Every number derived from the case comes from the resolved
//! [`crate::case::PairTable`] (so from `physics::conversions`); the deck repeats its derivation
//! in a comment beside it. Type pairs that can never touch (two walls, or a material with a single
//! particle against itself) get a copy of a real pair's values, so LIGGGHTS' range checks pass,
//! and a comment saying so.
//!
//! Safety: nothing the user wrote is pasted into a command. Files and fixes get generated names
//! (`wall_0.stl`, `w0`); user strings (case, material and wall names, derivations) appear only
//! in comments, through [`comment`], which removes what LIGGGHTS would still interpret there (a
//! line break would start a new command; a trailing `&` would join the next line to the comment).

use std::fmt::Write as _;

use crate::case::{Case, LawKind, PairParams};
use crate::engine::external::{self, Purpose, Unsupported};
use crate::error::{Error, Result};
use crate::geometry::stl::write_stl_ascii;
use crate::geometry::walls::{WallBody, WallGeometry, WallMotion};
use crate::geometry::Vec3;

use super::CAPABILITIES;

/// The deck's file names.
pub const DECK: &str = "in.liggghts";
/// The particle data file.
pub const DATA: &str = "data.liggghts";
/// The probe dump (every `series_every` steps).
pub const PROBE_DUMP: &str = "probes.dump";
/// The dump of all particles, at native's snapshot steps (every `particle_every` steps).
pub const PARTICLE_DUMP: &str = "particles.dump";
/// The dump of all particles at step 0 and the last step, written only where the last step is
/// not one of [`PARTICLE_DUMP`]'s (native's last snapshot is the last step, whatever its
/// remainder).
pub const LAST_DUMP: &str = "particles_last.dump";
/// The timing deck's dump of all particles after the timed run (`demx bench`), at the last step.
pub const FINAL_DUMP: &str = "final.dump";
/// The wall loads, contact counts and energies (`fix print`, every `series_every` steps): the
/// step, nine numbers per wall (force on the wall, torque about the reference point, the
/// reference point), the number of particle–particle contacts, then the translational,
/// rotational and gravitational potential energies.
pub const LOADS: &str = "loads.txt";

/// LIGGGHTS' sanity range for Young's modulus in SI units (`global_properties.cpp`): outside it
/// the deck needs `soft_particles yes` / `hard_particles yes`.
const E_SOFT: f64 = 5e6;
const E_HARD: f64 = 1e9;

/// How the case maps onto LIGGGHTS' atom types and outputs (the reader needs it too).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Material of each atom type (index 0 is type 1).
    pub type_material: Vec<u32>,
    /// Whether each type is a wall type.
    pub type_is_wall: Vec<bool>,
    /// The probe particles' ids, in the order native records them.
    pub probe_ids: Vec<u64>,
    /// Steps between probe dumps and load rows (native's series rate).
    pub series_every: u64,
    /// Steps between particle dumps (native's snapshot rate; the whole run where the case
    /// takes no snapshots but the first and the last).
    pub particle_every: u64,
    /// Whether the last step needs [`LAST_DUMP`].
    pub last_dump: bool,
    /// Per case wall, the point its torque is reported about (the rotation origin of a rotating
    /// wall, else the world origin). [`LOADS`] gives LIGGGHTS' torque about its reference point
    /// (which moves with a translating mesh); the reader moves it to this point.
    pub torque_points: Vec<Vec3>,
    /// MPI ranks the deck is written for (`processors * * *` when more than one).
    pub ranks: usize,
}

impl Layout {
    /// The layout of a case.
    pub fn of(case: &Case) -> Layout {
        let n = case.materials.len();
        let mut type_material = Vec::new();
        let mut type_is_wall = Vec::new();
        for m in 0..n as u32 {
            if case.spheres.iter().any(|s| s.material == m) {
                type_material.push(m);
                type_is_wall.push(false);
            }
        }
        for m in 0..n as u32 {
            if case.walls.iter().any(|w| w.material == m) {
                type_material.push(m);
                type_is_wall.push(true);
            }
        }
        let probe_ids = crate::trajectory::probe_ids(case);
        let series_every = ((case.file.output.series_interval / case.dt).round() as u64).max(1);
        let particle_every = crate::trajectory::particle_dump_every(case);
        let torque_points = case.walls.iter().map(torque_point).collect();
        Layout {
            type_material,
            type_is_wall,
            probe_ids,
            series_every,
            particle_every,
            last_dump: !case.steps.is_multiple_of(particle_every),
            torque_points,
            ranks: 1,
        }
    }

    /// The atom type (1-based) of a particle of material m.
    pub fn particle_type(&self, m: u32) -> usize {
        self.find(m, false)
    }

    /// The atom type (1-based) of a wall of material m.
    pub fn wall_type(&self, m: u32) -> usize {
        self.find(m, true)
    }

    fn find(&self, m: u32, wall: bool) -> usize {
        self.type_material
            .iter()
            .zip(&self.type_is_wall)
            .position(|(&tm, &w)| tm == m && w == wall)
            .expect("every used material has a type")
            + 1
    }
}

/// A generated deck: file names (all plain, in one folder) and contents.
#[derive(Clone, Debug)]
pub struct Deck {
    /// The files, deck first.
    pub files: Vec<(String, Vec<u8>)>,
    /// The type and output layout.
    pub layout: Layout,
}

/// A string made safe for a `#` comment: control characters (a newline would end the comment and
/// start a command) become spaces, and `&` (at the end of a line it joins the next line) becomes
/// `+`. Everything else after `#` is ignored by LIGGGHTS' parser.
pub fn comment(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            c if c.is_control() => ' ',
            '&' => '+',
            c => c,
        })
        .collect()
}

/// Full precision: the shortest text that reads back as the same `f64` (Rust's `{:e}`), which
/// LIGGGHTS' `atof` and LAMMPS' `strtod` parse exactly.
pub fn num(x: f64) -> String {
    format!("{x:e}")
}

fn unsupported(case: &Case, key: &str, what: &str) -> Error {
    Unsupported::new(CAPABILITIES.engine, key, what).into_error(case)
}

/// The refusal of a case in which nothing can touch: LIGGGHTS needs the values of one real type
/// pair to fill the pairs that never meet.
pub fn untouchable(case: &Case, layout: &Layout) -> Option<Unsupported> {
    placeholder(case, layout).is_none().then(|| {
        Unsupported::new(
            CAPABILITIES.engine,
            "interaction",
            "a case in which nothing can touch",
        )
    })
}

/// The resolved parameters of type pair (i, j) (0-based), if the two can touch.
fn type_pair<'a>(case: &'a Case, layout: &Layout, i: usize, j: usize) -> Option<&'a PairParams> {
    let (mi, mj) = (layout.type_material[i], layout.type_material[j]);
    match (layout.type_is_wall[i], layout.type_is_wall[j]) {
        (false, false) => case.pairs.particle(mi, mj),
        (false, true) => case.pairs.wall(mi, mj),
        (true, false) => case.pairs.wall(mj, mi),
        (true, true) => None,
    }
}

/// The first real type pair's values, copied into the pairs that never touch.
fn placeholder<'a>(case: &'a Case, layout: &Layout) -> Option<&'a PairParams> {
    let nt = layout.type_material.len();
    (0..nt)
        .flat_map(|i| (0..nt).map(move |j| (i, j)))
        .find_map(|(i, j)| type_pair(case, layout, i, j))
}

/// Which coordinate axis a unit vector lies along, if any.
pub fn axis_index(v: &Vec3) -> Option<usize> {
    let nz: Vec<usize> = (0..3).filter(|&k| v[k] != 0.0).collect();
    (nz.len() == 1).then(|| nz[0])
}

/// The point a wall's torque is taken about: its rotation origin, else the world origin (as
/// the native recorder and `WallSample` define it).
pub fn torque_point(w: &WallBody) -> Vec3 {
    match &w.motion {
        WallMotion::Rotate { origin, .. } => *origin,
        _ => Vec3::zeros(),
    }
}

/// A number in parentheses, so that a negative one reads right inside a LIGGGHTS expression.
fn par(x: f64) -> String {
    format!("({})", num(x))
}

/// The per-atom variables and the compute that give a primitive wall's load: the force on the
/// wall is minus the sum of the wall forces on the particles (`store_force yes` keeps each in
/// `f_force_wK`), its torque about the world origin the sum of c × (−f) with c the contact
/// point in the middle of the overlap, as the native engine and LIGGGHTS' own contact use it:
/// with s the particle's nearest point on the surface (its projection onto the plane or the
/// cylinder) and d = |s − x| = r − δ, c = x + (r + d)/(2d) (s − x), at r − δ/2 from the centre.
/// Returns the deck lines; the compute `wK_sum` holds −F (1–3) and τ (4–6).
fn primitive_load_lines(k: usize, geometry: &WallGeometry) -> Vec<String> {
    let xyz = ["x", "y", "z"];
    let f = |i: usize| format!("f_force_w{k}[{}]", i + 1);
    let mut c: [String; 3] = xyz.map(str::to_string);
    match geometry {
        WallGeometry::Plane { point, normal } => {
            if let Some(a) = axis_index(normal) {
                c[a] = par(point[a]);
            }
        }
        WallGeometry::Cylinder {
            point,
            axis,
            radius,
            ..
        } => {
            if let Some(a) = axis_index(axis) {
                let others: Vec<usize> = (0..3).filter(|&j| j != a).collect();
                // ρ + 1e-300: a particle on the axis (never in contact) gives 0, not NaN.
                let rho = format!(
                    "(sqrt(({x0}-{o0})^2+({x1}-{o1})^2)+1e-300)",
                    x0 = xyz[others[0]],
                    o0 = par(point[others[0]]),
                    x1 = xyz[others[1]],
                    o1 = par(point[others[1]])
                );
                for &j in &others {
                    c[j] = format!(
                        "({o}+{r}*({x}-{o})/{rho})",
                        o = par(point[j]),
                        r = par(*radius),
                        x = xyz[j]
                    );
                }
            }
        }
        _ => {}
    }
    let mut lines = Vec::new();
    for (j, cj) in c.iter().enumerate() {
        lines.push(format!("variable w{k}_s{} atom {cj}", xyz[j]));
    }
    // d + 1e-300: a particle centred on the surface (never in contact) gives no NaN.
    lines.push(format!(
        "variable w{k}_d atom sqrt((v_w{k}_sx-x)^2+(v_w{k}_sy-y)^2+(v_w{k}_sz-z)^2)+1e-300"
    ));
    lines.push(format!("variable w{k}_k atom (r+v_w{k}_d)/(2*v_w{k}_d)"));
    for x in xyz {
        lines.push(format!(
            "variable w{k}_c{x} atom {x}+v_w{k}_k*(v_w{k}_s{x}-{x})"
        ));
    }
    // τ = c × (−f)
    for (j, (a, b)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
        lines.push(format!(
            "variable w{k}_t{} atom -(v_w{k}_c{}*{}-v_w{k}_c{}*{})",
            xyz[j],
            xyz[a],
            f(b),
            xyz[b],
            f(a)
        ));
    }
    lines.push(format!(
        "compute w{k}_sum all reduce sum {} {} {} v_w{k}_tx v_w{k}_ty v_w{k}_tz",
        f(0),
        f(1),
        f(2)
    ));
    lines
}

/// One wall in LIGGGHTS terms.
enum WallCmd {
    /// `primitive type T STYLE ARGS`.
    Primitive(String),
    /// A mesh written to `wall_K.stl`.
    Mesh(Vec<[Vec3; 3]>),
}

fn wall_command(case: &Case, k: usize) -> WallCmd {
    let w = &case.walls[k];
    let fixed = w.motion == WallMotion::Fixed;
    let (centre, extent) = case.spread();
    let axes = ["x", "y", "z"];
    match &w.geometry {
        WallGeometry::Plane { point, normal } if fixed => match axis_index(normal) {
            Some(a) => WallCmd::Primitive(format!("{}plane {}", axes[a], num(point[a]))),
            None => WallCmd::Mesh(w.surface_triangles(0.0, &centre, extent)),
        },
        WallGeometry::Cylinder {
            point,
            axis,
            radius,
            ..
        } if fixed => match axis_index(axis) {
            Some(a) => {
                // LIGGGHTS' primitive cylinders are two-sided (primitive_wall_definitions.h), so
                // inner and outer are the same command; the two other coordinates follow in
                // x, y, z order.
                let others: Vec<String> =
                    (0..3).filter(|&j| j != a).map(|j| num(point[j])).collect();
                WallCmd::Primitive(format!(
                    "{}cylinder {} {}",
                    axes[a],
                    num(*radius),
                    others.join(" ")
                ))
            }
            None => WallCmd::Mesh(w.surface_triangles(0.0, &centre, extent)),
        },
        WallGeometry::Mesh { mesh, .. } => WallCmd::Mesh(mesh.to_triangles()),
        _ => WallCmd::Mesh(w.surface_triangles(0.0, &centre, extent)),
    }
}

/// Writes the full deck of a case for one MPI rank.
pub fn generate(case: &Case) -> Result<Deck> {
    generate_for(case, 1, Purpose::Full)
}

/// Writes one line into a deck section (`writeln!` into a String cannot fail).
macro_rules! out { ($d:expr, $($t:tt)*) => { let _ = writeln!($d, $($t)*); } }

/// Writes the deck of a case for `ranks` MPI ranks (`processors * * *` before `read_data` when
/// more than one; LIGGGHTS then splits the box among them). The deck is its sections in order:
/// header, contact law, walls, gravity and loads, integration and dumps, the run; the timing
/// deck ([`Purpose::Timing`]) writes the same sections without what exists only to be read
/// back (`store_force`, the mesh walls' stress module, the loads, the probe and particle
/// dumps), then dumps the final state after the run.
pub fn generate_for(case: &Case, ranks: usize, purpose: Purpose) -> Result<Deck> {
    if let Some(u) = external::expressible(&CAPABILITIES, case)
        .into_iter()
        .next()
    {
        return Err(u.into_error(case));
    }
    let mut layout = Layout::of(case);
    layout.ranks = ranks.max(1);
    let contact = contact_section(case, &layout)?;
    let walls = wall_section(case, &layout, &contact, purpose)?;
    let mut d = header_section(case, &layout, purpose);
    d.push_str(&contact.text);
    d.push_str(&walls.text);
    d.push_str(&loads_section(case, &layout, &walls));
    d.push_str(&dump_section(case, &layout, "format", purpose));
    d.push_str(&run_section(case, &walls, &contact));
    if purpose == Purpose::Timing {
        d.push_str(&final_section("format"));
    }
    let mut files = vec![
        (DECK.to_string(), d.into_bytes()),
        (
            DATA.to_string(),
            data_file(case, &layout, "LIGGGHTS data file written by demx").into_bytes(),
        ),
    ];
    files.extend(walls.stl);
    Ok(Deck { files, layout })
}

/// The deck's header: where it comes from, the contact rules it keeps, the case's notes, the
/// box, the data file, the atom types and the neighbour list.
fn header_section(case: &Case, layout: &Layout, purpose: Purpose) -> String {
    let mut d = String::new();
    out!(
        d,
        "# LIGGGHTS 3.8 deck written by demx {} for case {}",
        env!("CARGO_PKG_VERSION"),
        comment(case.name())
    );
    if purpose == Purpose::Timing {
        timing_note(&mut d, case);
    }
    out!(d, "# Generated: edit the case, not this file. Every derived number has its derivation beside it.");
    out!(d, "# Contact rules: Coulomb limit on the tangential spring only, contact point in the middle of");
    out!(d, "# the overlap (the case asks for coulomb_limit = \"spring\", lever_arm = \"overlap_midpoint\").");
    for note in &case.notes {
        out!(d, "# {}", comment(note));
    }
    out!(d, "");
    out!(d, "units si");
    out!(d, "atom_style granular");
    out!(d, "atom_modify map array");
    out!(
        d,
        "# m: the box grows with the particles but never shrinks below the data file's box"
    );
    out!(d, "boundary m m m");
    out!(d, "newton off");
    out!(d, "communicate single vel yes");
    if layout.ranks > 1 {
        out!(
            d,
            "# {} MPI ranks: let LIGGGHTS split the box",
            layout.ranks
        );
        out!(d, "processors * * *");
    }
    out!(d, "read_data {DATA}");
    out!(d, "");
    out!(d, "# types:");
    for (t, (&m, &wall)) in layout
        .type_material
        .iter()
        .zip(&layout.type_is_wall)
        .enumerate()
    {
        out!(
            d,
            "#   {} = material {} ({})",
            t + 1,
            comment(&case.materials[m as usize].name),
            if wall { "walls" } else { "particles" }
        );
    }
    out!(d, "neighbor {} bin", num(case.skin));
    out!(d, "neigh_modify delay 0");
    out!(d, "");
    d
}

/// The header lines of a timing deck (LAMMPS' deck writes the same).
pub fn timing_note(d: &mut String, case: &Case) {
    out!(d, "# TIMING deck (demx bench): the full deck's physics, with nothing computed or written in the");
    out!(d, "# run but thermo every {} steps (no per-particle wall forces, wall loads, probe or particle", thermo_every(case));
    out!(d, "# dumps). The final state goes into {FINAL_DUMP} after the timed run, by a `run 0` outside its");
    out!(d, "# Loop time.");
}

/// The walls' part of a deck, and what the later sections need to know of them.
struct WallSection {
    /// What the deck is for: a timing deck has no load variables.
    purpose: Purpose,
    /// The wall fixes, their motions and the one `wall/gran` fix of all meshes.
    text: String,
    /// The STL files of the mesh walls.
    stl: Vec<(String, Vec<u8>)>,
    /// The walls written as meshes.
    meshes: Vec<usize>,
    /// Per wall, the nine `fix print` fields of [`LOADS`].
    load_fields: Vec<[String; 9]>,
    /// The variables and computes those fields read.
    load_lines: Vec<String>,
    /// Per wall, the step after which it is gone (`remove_at`), if within the run.
    removal: Vec<Option<u64>>,
}

/// The walls of a case: primitives for fixed axis-aligned planes and cylinders, meshes for the
/// rest (see [`wall_command`]).
fn wall_section(
    case: &Case,
    layout: &Layout,
    contact: &ContactSection,
    purpose: Purpose,
) -> Result<WallSection> {
    let mut ws = WallSection {
        purpose,
        text: String::new(),
        stl: Vec::new(),
        meshes: Vec::new(),
        load_fields: Vec::new(),
        load_lines: Vec::new(),
        removal: case
            .walls
            .iter()
            .map(|w| w.removal_step(case.dt).filter(|&s| s < case.steps))
            .collect(),
    };
    for k in 0..case.walls.len() {
        wall(case, layout, k, contact, &mut ws)?;
    }
    if !ws.meshes.is_empty() {
        out!(ws.text, "{}", mesh_fix(contact, &ws.meshes));
    }
    out!(ws.text, "");
    Ok(ws)
}

/// One wall's comments, fix and load variables.
fn wall(
    case: &Case,
    layout: &Layout,
    k: usize,
    contact: &ContactSection,
    ws: &mut WallSection,
) -> Result<()> {
    let wall = &case.walls[k];
    out!(
        ws.text,
        "# wall {k}: {} (material {})",
        comment(&wall.name),
        comment(&case.materials[wall.material as usize].name)
    );
    if ws.removal[k] == Some(0) {
        // A gate the run starts without: the packing was settled against it.
        out!(
            ws.text,
            "#   removed at the run's start (remove_at = 0): not in the deck, its loads read 0"
        );
        ws.load_fields
            .push(std::array::from_fn(|_| "0".to_string()));
        return Ok(());
    }
    if let (Some(s), Some(r)) = (ws.removal[k], wall.removed_at) {
        out!(
            ws.text,
            "#   removed after step {s} (remove_at = {} s: its force is gone from step {s} on)",
            num(r)
        );
    }
    let t = layout.wall_type(wall.material);
    match wall_command(case, k) {
        WallCmd::Primitive(p) => primitive_wall(k, t, &p, wall, contact, ws),
        WallCmd::Mesh(tris) => mesh_wall(k, t, wall, &tris, ws)?,
    }
    Ok(())
}

/// A primitive wall: its own `wall/gran` fix, its load summed from the particles' wall forces.
fn primitive_wall(
    k: usize,
    t: usize,
    primitive: &str,
    wall: &WallBody,
    contact: &ContactSection,
    ws: &mut WallSection,
) {
    let (model, opts) = (&contact.model, &contact.opts);
    if ws.purpose == Purpose::Timing {
        out!(
            ws.text,
            "fix w{k} all wall/gran {model} primitive type {t} {primitive} {opts}"
        );
        return;
    }
    // store_force: the per-particle wall force, summed into the wall's load below.
    out!(
        ws.text,
        "fix w{k} all wall/gran {model} primitive type {t} {primitive} store_force yes {opts}"
    );
    ws.load_lines
        .extend(primitive_load_lines(k, &wall.geometry));
    for i in 1..=6 {
        let sign = if i <= 3 { "-" } else { "" };
        ws.load_lines
            .push(format!("variable L{k}_{i} equal {sign}c_w{k}_sum[{i}]"));
    }
    ws.load_fields.push(std::array::from_fn(|i| {
        if i < 6 {
            format!("${{L{k}_{}}}", i + 1)
        } else {
            "0".to_string()
        }
    }));
}

/// A mesh wall: its STL file, the stress module that sums its load, and its motion.
fn mesh_wall(
    k: usize,
    t: usize,
    wall: &WallBody,
    tris: &[[Vec3; 3]],
    ws: &mut WallSection,
) -> Result<()> {
    let file = format!("wall_{k}.stl");
    let mut bytes = Vec::new();
    write_stl_ascii(&mut bytes, &format!("wall_{k}"), tris)
        .map_err(|e| Error::Run(format!("wall {}: cannot write its STL: {e}", wall.name)))?;
    ws.stl.push((file.clone(), bytes));
    if ws.purpose == Purpose::Timing {
        // The same mesh without the stress module, which only sums its load.
        out!(ws.text, "fix w{k} all mesh/surface file {file} type {t}");
    } else {
        mesh_stress(k, &file, t, wall, ws);
    }
    match &wall.motion {
        WallMotion::Fixed => {}
        WallMotion::Translate { velocity } => {
            out!(
                ws.text,
                "fix mv{k} all move/mesh mesh w{k} linear {} {} {}",
                num(velocity.x),
                num(velocity.y),
                num(velocity.z)
            );
        }
        WallMotion::Rotate {
            origin,
            axis,
            omega,
        } => {
            // LIGGGHTS takes a period; a negative ω turns the axis round.
            let a = if *omega < 0.0 { -axis } else { *axis };
            let period = std::f64::consts::TAU / omega.abs();
            out!(ws.text, "# period = 2π/|ω| from ω = {} rad/s", num(*omega));
            out!(
                ws.text,
                "fix mv{k} all move/mesh mesh w{k} rotate origin {} {} {} axis {} {} {} period {}",
                num(origin.x),
                num(origin.y),
                num(origin.z),
                num(a.x),
                num(a.y),
                num(a.z),
                num(period)
            );
        }
    }
    ws.meshes.push(k);
    Ok(())
}

/// A mesh wall's fix with the stress module, which sums the force on the mesh and its torque
/// about reference_point (f_wK[1–3], [4–6], the point itself in [7–9]), and its load fields.
fn mesh_stress(k: usize, file: &str, t: usize, wall: &WallBody, ws: &mut WallSection) {
    let rp = torque_point(wall);
    out!(
        ws.text,
        "fix w{k} all mesh/surface/stress file {file} type {t} reference_point {} {} {}",
        num(rp.x),
        num(rp.y),
        num(rp.z)
    );
    for i in 1..=9 {
        ws.load_lines
            .push(format!("variable L{k}_{i} equal f_w{k}[{i}]"));
    }
    ws.load_fields
        .push(std::array::from_fn(|i| format!("${{L{k}_{}}}", i + 1)));
}

/// One wall/gran fix for all meshes, so a contact on a shared edge is counted once.
fn mesh_fix(contact: &ContactSection, meshes: &[usize]) -> String {
    let ids: Vec<String> = meshes.iter().map(|k| format!("w{k}")).collect();
    format!(
        "fix w_meshes all wall/gran {} mesh n_meshes {} meshes {} {}",
        contact.model,
        ids.len(),
        ids.join(" "),
        contact.opts
    )
}

/// `fix gravity`, where the case has gravity (LAMMPS' deck writes the same line).
pub fn gravity(d: &mut String, case: &Case) {
    let g = Vec3::from(case.gravity);
    if g.norm() > 0.0 {
        let u = g / g.norm();
        out!(
            d,
            "fix grav all gravity {} vector {} {} {}",
            num(g.norm()),
            num(u.x),
            num(u.y),
            num(u.z)
        );
    }
}

/// The variables [`LOADS`] prints besides the wall loads: the step, the particle–particle
/// contact count and the translational, rotational and potential energies (LAMMPS' deck
/// defines the same ones).
pub fn series_variables(d: &mut String, case: &Case) {
    out!(d, "compute n_pa all contact/atom");
    out!(d, "compute n_ps all reduce sum c_n_pa");
    out!(d, "variable n_pp equal c_n_ps/2");
    out!(d, "variable l_step equal step");
    out!(
        d,
        "# the energies of the series (the particles are dumped only at the snapshot steps)"
    );
    out!(d, "compute e_kin all ke");
    out!(d, "compute e_rot all erotate/sphere");
    out!(
        d,
        "variable e_pot_atom atom -mass*({}*x+{}*y+{}*z)",
        par(case.gravity[0]),
        par(case.gravity[1]),
        par(case.gravity[2])
    );
    out!(d, "compute e_pot all reduce sum v_e_pot_atom");
    out!(d, "variable e_kin equal c_e_kin");
    out!(d, "variable e_rot equal c_e_rot");
    out!(d, "variable e_pot equal c_e_pot");
}

/// Gravity, and the `fix print` of [`LOADS`]: the wall loads, the particle–particle contact
/// count and the energies, every series step (a timing deck has gravity alone).
fn loads_section(case: &Case, layout: &Layout, ws: &WallSection) -> String {
    let mut d = String::new();
    gravity(&mut d, case);
    if ws.purpose == Purpose::Timing {
        out!(d, "");
        return d;
    }
    out!(
        d,
        "# wall loads (force on the wall, torque about the reference point, the point) and the"
    );
    out!(
        d,
        "# number of particle-particle contacts, every {} steps into {LOADS}",
        layout.series_every
    );
    for line in &ws.load_lines {
        out!(d, "{line}");
    }
    series_variables(&mut d, case);
    let fields: Vec<String> = ws.load_fields.iter().flatten().cloned().collect();
    out!(
        d,
        "fix loads all print {} \"${{l_step}}{}{} ${{n_pp}} ${{e_kin}} ${{e_rot}} ${{e_pot}}\" file {LOADS} screen no title \"# step, per wall fx fy fz tx ty tz rx ry rz, particle contacts, kinetic, rotational, potential energy\"",
        layout.series_every,
        if fields.is_empty() { "" } else { " " },
        fields.join(" ")
    );
    out!(d, "");
    d
}

/// The steps between thermo lines: a tenth of the run, for the progress reports.
pub fn thermo_every(case: &Case) -> u64 {
    (case.steps / 10).max(1)
}

/// The `dump custom` columns and format of all particles.
const PARTICLE_COLUMNS: &str = "id type radius x y z vx vy vz omegax omegay omegaz";

/// The `dump_modify` format of a line of [`PARTICLE_COLUMNS`].
fn particle_format() -> String {
    format!("\"%d %d{}\"", " %.17g".repeat(10))
}

/// The integrator and time step, the probe and particle dumps (none in a timing deck), and the
/// thermo output. `format` is the `dump_modify` keyword that sets a whole line's format:
/// `format` in LIGGGHTS 3.8, `format line` in LAMMPS (src/engine/lammps/deck.rs).
pub fn dump_section(case: &Case, layout: &Layout, format: &str, purpose: Purpose) -> String {
    let mut d = String::new();
    out!(d, "# velocity Verlet, as demx's velocity_verlet");
    out!(d, "fix integrate all nve/sphere");
    out!(d, "timestep {}", num(case.dt));
    out!(d, "");
    if purpose == Purpose::Full {
        d.push_str(&dumps(case, layout, format));
    }
    out!(d, "thermo_style custom step atoms ke");
    out!(d, "thermo {}", thermo_every(case));
    // Flushed, so that demx can report the step reached while the run goes on.
    out!(d, "thermo_modify flush yes");
    d
}

/// The full deck's probe and particle dumps.
fn dumps(case: &Case, layout: &Layout, format: &str) -> String {
    let mut d = String::new();
    let fmt = |cols: usize| format!("\"%d{}\"", " %.17g".repeat(cols));
    let every = layout.series_every;
    if !layout.probe_ids.is_empty() {
        let ids: Vec<String> = layout.probe_ids.iter().map(u64::to_string).collect();
        out!(d, "group probes id {}", ids.join(" "));
        out!(d, "dump d_probes probes custom {every} {PROBE_DUMP} id x y z vx vy vz omegax omegay omegaz fx fy fz");
        out!(d, "dump_modify d_probes sort id {format} {}", fmt(12));
    }
    let particle_format = particle_format();
    out!(
        d,
        "dump d_all all custom {} {PARTICLE_DUMP} {PARTICLE_COLUMNS}",
        layout.particle_every
    );
    out!(d, "dump_modify d_all sort id {format} {particle_format}");
    if layout.last_dump {
        out!(
            d,
            "# the last step is not a multiple of the snapshot period: its frame (and step 0's)"
        );
        out!(
            d,
            "dump d_last all custom {} {LAST_DUMP} {PARTICLE_COLUMNS}",
            case.steps
        );
        out!(d, "dump_modify d_last sort id {format} {particle_format}");
    }
    d
}

/// A timing deck's last lines: the final state dumped into [`FINAL_DUMP`] by a `run 0`, after
/// the timed run and outside its `Loop time` (LIGGGHTS 3.8 has no `write_dump`; a dump defined
/// before the run would write inside it). `format` as in [`dump_section`].
pub fn final_section(format: &str) -> String {
    let mut d = String::new();
    out!(
        d,
        "# after the timed run: the final state, which shows what the run did"
    );
    out!(
        d,
        "dump d_final all custom 1 {FINAL_DUMP} {PARTICLE_COLUMNS}"
    );
    out!(
        d,
        "dump_modify d_final sort id {format} {}",
        particle_format()
    );
    out!(d, "run 0");
    d
}

/// The `run` commands: one run, or, where walls are removed during the run, a run up to each
/// removal step, the wall taken out, and a run on (those removed at step 0 were never written).
fn run_section(case: &Case, ws: &WallSection, contact: &ContactSection) -> String {
    let mut d = String::new();
    let mut stops: Vec<u64> = ws
        .removal
        .iter()
        .flatten()
        .copied()
        .filter(|&s| s > 0)
        .collect();
    stops.sort_unstable();
    stops.dedup();
    if stops.is_empty() {
        out!(d, "run {}", case.steps);
        return d;
    }
    out!(
        d,
        "# LIGGGHTS evaluates the forces at a stop twice: at the end of the run before it"
    );
    out!(
        d,
        "# (with the wall) and in the next run's setup (without it), so the wall acts for"
    );
    out!(d, "# half a kick more than in demx's native run.");
    let mut meshes = ws.meshes.clone();
    for s in stops {
        out!(d, "run {s} upto");
        let gone: Vec<usize> = (0..case.walls.len())
            .filter(|&k| ws.removal[k] == Some(s))
            .collect();
        for &k in &gone {
            remove_wall(&mut d, case, k, s, meshes.contains(&k), ws.purpose);
        }
        let before = meshes.len();
        meshes.retain(|k| !gone.contains(k));
        if meshes.len() < before {
            // A mesh cannot leave a wall/gran fix: replace the fix (the remaining meshes'
            // contacts start with fresh tangential springs), then drop the mesh and its motion.
            out!(d, "unfix w_meshes");
            for &k in &gone {
                if case.walls[k].motion != WallMotion::Fixed {
                    out!(d, "unfix mv{k}");
                }
                out!(d, "unfix w{k}");
            }
            if !meshes.is_empty() {
                out!(d, "{}", mesh_fix(contact, &meshes));
            }
        }
    }
    out!(d, "run {} upto", case.steps);
    d
}

/// Wall k taken out after step s: its loads read 0 (a mesh's reference point stays), and a
/// primitive's fix and compute go (a timing deck has no loads: the fix alone).
fn remove_wall(d: &mut String, case: &Case, k: usize, s: u64, mesh: bool, purpose: Purpose) {
    if purpose == Purpose::Timing {
        out!(
            d,
            "# step {s}: wall {k} ({}) removed",
            comment(&case.walls[k].name)
        );
        if !mesh {
            out!(d, "unfix w{k}");
        }
        return;
    }
    out!(
        d,
        "# step {s}: wall {k} ({}) removed; its loads read 0 from here",
        comment(&case.walls[k].name)
    );
    let rp = torque_point(&case.walls[k]);
    for i in 1..=9 {
        let value = match (mesh, i) {
            (true, 7..=9) => num(rp[i - 7]),
            (false, 7..=9) => continue,
            _ => "0".to_string(),
        };
        out!(d, "variable L{k}_{i} equal {value}");
    }
    if !mesh {
        out!(d, "uncompute w{k}_sum");
        out!(d, "unfix w{k}");
    }
}

/// The contact section of a deck: the per-type-pair `fix property/global` matrices with each
/// pair's derivation in comments, and `pair_style gran …` / `pair_coeff * *`. `model` and
/// `opts` are what every `wall/gran` fix repeats (the options after `primitive …` / `mesh …`).
/// Public so that `demx calibrate --from-targets` prints exactly what a deck would say.
pub struct ContactSection {
    /// The deck lines, each ending in a newline.
    pub text: String,
    /// `model hooke/stiffness tangential history` or `model hertz tangential history`.
    pub model: String,
    /// The model keywords (`absolute_damping`, `tangential_damping`, `limitForce`).
    pub opts: String,
}

/// Writes the contact section of `case` for the atom types of `layout` ([`ContactSection`]).
pub fn contact_section(case: &Case, layout: &Layout) -> Result<ContactSection> {
    if let Some(u) = untouchable(case, layout) {
        return Err(u.into_error(case));
    }
    let table = TypeTable {
        case,
        layout,
        placeholder: placeholder(case, layout).expect("a touchable case has a real pair"),
    };
    let mut d = pair_comments(&table);
    let limit = if case.attraction { "off" } else { "on" };
    // (model, its keywords): the keywords must follow `primitive …` / `mesh …` in wall/gran.
    let (model, opts) = match case.law {
        LawKind::Linear => linear_law(&table, &mut d, limit),
        LawKind::Hertz => hertz_law(&table, &mut d, limit)?,
    };
    out!(
        d,
        "fix p_mu all property/global coefficientFriction peratomtypepair {}{}",
        table.types(),
        table.matrix(&|p| p.mu)
    );
    out!(
        d,
        "# normal force clipped at zero: {} (case attraction = {})",
        !case.attraction,
        case.attraction
    );
    out!(d, "pair_style gran {model} {opts}");
    out!(d, "pair_coeff * *");
    out!(d, "");
    Ok(ContactSection {
        text: d,
        model,
        opts,
    })
}

/// The resolved parameters per pair of atom types, as the deck's matrices list them.
struct TypeTable<'a> {
    case: &'a Case,
    layout: &'a Layout,
    /// The values written for type pairs that never touch (LIGGGHTS checks every entry).
    placeholder: &'a PairParams,
}

impl TypeTable<'_> {
    /// The number of atom types.
    fn types(&self) -> usize {
        self.layout.type_material.len()
    }

    /// A `peratomtypepair` matrix of `f` (row-major, type 1 first).
    fn matrix(&self, f: &dyn Fn(&PairParams) -> f64) -> String {
        let nt = self.types();
        let mut s = String::new();
        for i in 0..nt {
            for j in 0..nt {
                let p = type_pair(self.case, self.layout, i, j).unwrap_or(self.placeholder);
                let _ = write!(s, " {}", num(f(p)));
            }
        }
        s
    }
}

/// The comments that give every type pair's parameters and their derivation.
fn pair_comments(table: &TypeTable) -> String {
    let mut d = String::new();
    let nt = table.types();
    out!(
        d,
        "# contact parameters per type pair (row-major, type 1 first):"
    );
    for i in 0..nt {
        for j in i..nt {
            match type_pair(table.case, table.layout, i, j) {
                Some(p) => {
                    out!(
                        d,
                        "#   {}-{}: mu = {}{}",
                        i + 1,
                        j + 1,
                        num(p.mu),
                        p.reference_mass
                            .map_or(String::new(), |m| format!(", m* = {} kg", num(m)))
                    );
                    for line in &p.derivation {
                        out!(d, "#       {}", comment(line));
                    }
                }
                None => {
                    out!(d, "#   {}-{}: never in contact; values copied from a real pair to satisfy LIGGGHTS' checks", i + 1, j + 1);
                }
            }
        }
    }
    d
}

/// The linear law's matrices; returns the model and its keywords.
fn linear_law(table: &TypeTable, d: &mut String, limit: &str) -> (String, String) {
    let nt = table.types();
    out!(d, "# linear law: F_n = k_n δ − gamman_abs v_n (absolute damping, N·s/m), F_t = −k_t ξ − gammat_abs v_t");
    let lin = |p: &PairParams| p.linear.expect("linear law");
    out!(
        d,
        "fix p_kn all property/global kn peratomtypepair {nt}{}",
        table.matrix(&|p| lin(p).k_n)
    );
    out!(
        d,
        "fix p_kt all property/global kt peratomtypepair {nt}{}",
        table.matrix(&|p| lin(p).k_t)
    );
    out!(
        d,
        "fix p_gn all property/global gamman_abs peratomtypepair {nt}{}",
        table.matrix(&|p| lin(p).eta_n)
    );
    out!(
        d,
        "fix p_gt all property/global gammat_abs peratomtypepair {nt}{}",
        table.matrix(&|p| lin(p).eta_t)
    );
    (
        "model hooke/stiffness tangential history".to_string(),
        format!("absolute_damping on tangential_damping on limitForce {limit}"),
    )
}

/// The Hertz law's per-type moduli and per-pair restitutions (LIGGGHTS derives the rest);
/// returns the model and its keywords.
fn hertz_law(table: &TypeTable, d: &mut String, limit: &str) -> Result<(String, String)> {
    let (case, layout, nt) = (table.case, table.layout, table.types());
    out!(d, "# Hertz law: LIGGGHTS derives E*, G* from these per-type E, ν and β from e (normal_model_hertz.h)");
    let mut ym = String::new();
    let mut pr = String::new();
    for &m in &layout.type_material {
        let mat = &case.materials[m as usize];
        let (e, nu) = (
            mat.youngs_modulus.ok_or_else(|| {
                unsupported(case, "material", "a Hertz material without youngs_modulus")
            })?,
            mat.poisson_ratio.ok_or_else(|| {
                unsupported(case, "material", "a Hertz material without poisson_ratio")
            })?,
        );
        let _ = write!(ym, " {}", num(e));
        let _ = write!(pr, " {}", num(nu));
    }
    let es: Vec<f64> = layout
        .type_material
        .iter()
        .filter_map(|&m| case.materials[m as usize].youngs_modulus)
        .collect();
    if es.iter().any(|&e| e < E_SOFT) {
        out!(
            d,
            "# a Young's modulus below 5e6 Pa: lift LIGGGHTS' sanity check"
        );
        out!(d, "soft_particles yes");
    }
    if es.iter().any(|&e| e > E_HARD) {
        out!(
            d,
            "# a Young's modulus above 1e9 Pa: lift LIGGGHTS' sanity check"
        );
        out!(d, "hard_particles yes");
    }
    if let Some(u) = external::capabilities::hertz_restitution(&CAPABILITIES, case) {
        return Err(u.into_error(case));
    }
    let rest = |p: &PairParams| p.restitution.expect("Hertz law has a restitution");
    out!(
        d,
        "fix p_E all property/global youngsModulus peratomtype{ym}"
    );
    out!(
        d,
        "fix p_nu all property/global poissonsRatio peratomtype{pr}"
    );
    out!(
        d,
        "fix p_e all property/global coefficientRestitution peratomtypepair {nt}{}",
        table.matrix(&|p| rest(p))
    );
    Ok((
        "model hertz tangential history".to_string(),
        format!("tangential_damping on limitForce {limit}"),
    ))
}

/// The `read_data` file: `atom-ID atom-type diameter density x y z` and
/// `atom-ID vx vy vz wx wy wz` (atom_vec_sphere.cpp), every number at full precision, with
/// `title` as its first line. LAMMPS' `atom_style sphere` reads the same file
/// (src/engine/lammps/deck.rs).
pub fn data_file(case: &Case, layout: &Layout, title: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{title}\n");
    let _ = writeln!(s, "{} atoms", case.spheres.len());
    let _ = writeln!(s, "{} atom types\n", layout.type_material.len());
    // The box: the particles and every mesh (LIGGGHTS loses mesh elements outside it), plus a margin.
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    let rmax = case.spheres.iter().map(|s| s.radius).fold(0.0, f64::max);
    for sp in &case.spheres {
        let p = Vec3::from(sp.position);
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    for (k, w) in case.walls.iter().enumerate() {
        if let WallCmd::Mesh(tris) = wall_command(case, k) {
            let pts = tris.iter().flatten();
            match &w.motion {
                WallMotion::Rotate { origin, .. } => {
                    let r = pts.map(|p| (p - origin).norm()).fold(0.0, f64::max);
                    lo = lo.inf(&(origin - Vec3::repeat(r)));
                    hi = hi.sup(&(origin + Vec3::repeat(r)));
                }
                _ => {
                    for p in pts {
                        lo = lo.inf(p);
                        hi = hi.sup(p);
                    }
                }
            }
        }
    }
    let margin = 4.0 * rmax + case.skin;
    for (k, a) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(
            s,
            "{} {} {a}lo {a}hi",
            num(lo[k] - margin),
            num(hi[k] + margin)
        );
    }
    let _ = writeln!(s, "\nAtoms\n");
    for sp in &case.spheres {
        let rho = case.materials[sp.material as usize].density;
        let _ = writeln!(
            s,
            "{} {} {} {} {} {} {}",
            sp.id,
            layout.particle_type(sp.material),
            num(2.0 * sp.radius),
            num(rho),
            num(sp.position[0]),
            num(sp.position[1]),
            num(sp.position[2])
        );
    }
    let _ = writeln!(s, "\nVelocities\n");
    for sp in &case.spheres {
        let [vx, vy, vz] = sp.velocity.map(num);
        let [wx, wy, wz] = sp.spin.map(num);
        let _ = writeln!(s, "{} {vx} {vy} {vz} {wx} {wy} {wz}", sp.id);
    }
    s
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// LIGGGHTS' contact rules.
    pub(crate) const RULES: &str = r#"coulomb_limit = "spring"
lever_arm = "overlap_midpoint""#;

    /// Two spheres on a primitive floor under the contact `rules`, with `walls` besides; a
    /// probe, series every 10 of the 100 steps.
    pub(crate) fn walled_case(rules: &str, walls: &str) -> Case {
        let toml = format!(
            r#"
version = 1
name = "timing"
[simulation]
duration = 1.0e-3
dt = 1.0e-5
gravity = [0.0, 0.0, -9.81]
[contact]
law = "linear"
{rules}
attraction = false
[[material]]
name = "glass"
density = 2500.0
[[material]]
name = "steel"
density = 7800.0
[[interaction]]
materials = ["glass", "glass"]
friction = 0.5
kn = 1.0e4
restitution = 0.5
[[interaction]]
materials = ["glass", "steel"]
friction = 0.3
kn = 1.0e4
restitution = 0.5
[[particles]]
kind = "list"
material = "glass"
spheres = [{{ id = 1, radius = 0.002, position = [0.0, 0.0, 0.01] }}, {{ id = 2, radius = 0.002, position = [0.005, 0.0, 0.01] }}]
[output]
series_interval = 1.0e-4
probes = [1]
[[wall]]
name = "floor"
material = "steel"
shape = {{ type = "plane", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}
{walls}
"#
        );
        Case::from_str(std::path::Path::new("timing.toml"), &toml).unwrap()
    }

    /// A gate (a primitive plane) removed halfway, and a tilted plane LIGGGHTS takes as a mesh.
    pub(crate) const GATE_AND_RAMP: &str = r#"[[wall]]
name = "gate"
material = "steel"
shape = { type = "plane", point = [-0.01, 0.0, 0.0], normal = [1.0, 0.0, 0.0] }
remove_at = 5.0e-4
[[wall]]
name = "ramp"
material = "steel"
shape = { type = "plane", point = [0.05, 0.0, 0.0], normal = [-0.6, 0.0, 0.8] }"#;

    /// The deck's text.
    pub(crate) fn text(files: &[(String, Vec<u8>)]) -> String {
        String::from_utf8(files[0].1.clone()).unwrap()
    }

    /// A deck's physics: its commands that set up or step the particles, walls and contacts,
    /// in order (comments, outputs and the variables and computes of outputs left out).
    pub(crate) fn physics(deck: &str) -> Vec<String> {
        const COMMANDS: [&str; 17] = [
            "units",
            "atom_style",
            "atom_modify",
            "boundary",
            "newton",
            "communicate",
            "processors",
            "read_data",
            "neighbor",
            "neigh_modify",
            "soft_particles",
            "hard_particles",
            "pair_style",
            "pair_coeff",
            "timestep",
            "region",
            "run",
        ];
        const FIXES: [&str; 6] = [
            "property/global",
            "wall/gran",
            "move/mesh",
            "nve/sphere",
            "gravity",
            "wall/gran/region",
        ];
        deck.lines()
            .filter(|l| {
                let w: Vec<&str> = l.split_whitespace().collect();
                match w.first() {
                    // fix ID GROUP STYLE …
                    Some(&"fix") => w
                        .get(3)
                        .is_some_and(|s| FIXES.contains(s) || s.starts_with("mesh/surface")),
                    Some(&"unfix") => true,
                    Some(c) => COMMANDS.contains(c),
                    None => false,
                }
            })
            .map(str::to_string)
            .collect()
    }

    /// The full deck's physics with its two output-only options taken out: `store_force yes`
    /// (the per-particle wall force kept for the loads) and the stress module of a mesh
    /// (`mesh/surface/stress … reference_point X Y Z`, which only sums the mesh's load).
    fn without_outputs(full: Vec<String>) -> Vec<String> {
        full.into_iter()
            .map(|l| {
                let l = l.replace(" store_force yes", "");
                match l.split_once(" reference_point ") {
                    Some((head, _)) => head.replace("mesh/surface/stress", "mesh/surface"),
                    None => l,
                }
            })
            .collect()
    }

    #[test]
    fn the_timing_deck_is_the_full_decks_physics_without_its_outputs() {
        let case = walled_case(RULES, GATE_AND_RAMP);
        for ranks in [1, 2] {
            let full = text(&generate_for(&case, ranks, Purpose::Full).unwrap().files);
            let timing = generate_for(&case, ranks, Purpose::Timing).unwrap();
            let t = text(&timing.files);
            // What exists only to be read back is in the full deck, not in the timing deck.
            for output in [
                "store_force yes",
                "mesh/surface/stress",
                "fix loads all print",
                "dump d_probes",
                "dump d_all",
                "compute ",
                "variable ",
            ] {
                assert!(full.contains(output), "{output} not in the full deck");
                assert!(!t.contains(output), "{output} in the timing deck:\n{t}");
            }
            // The same physics, in the same order, and the timing deck's `run 0` after it.
            let mut tp = physics(&t);
            assert_eq!(tp.pop().as_deref(), Some("run 0"), "{t}");
            assert_eq!(tp, without_outputs(physics(&full)));
            assert!(tp.iter().any(|l| l == "unfix w1"), "the gate goes: {tp:?}");
            assert!(tp
                .iter()
                .any(|l| l.contains("mesh/surface file wall_2.stl")));
            // The data file and the meshes are the same files.
            let full_files = generate_for(&case, ranks, Purpose::Full).unwrap().files;
            assert_eq!(timing.files[1..], full_files[1..]);
            // Thermo as in the full deck; the final dump after the timed run.
            for line in ["thermo_style custom step atoms ke", "thermo 10\n"] {
                assert!(t.contains(line) && full.contains(line), "{line}");
            }
            let last_run = t.rfind("run 100 upto").unwrap();
            assert!(t.rfind("dump d_final all custom 1 final.dump").unwrap() > last_run);
            assert!(t.trim_end().ends_with("run 0"));
        }
    }
}
