//! The script writer: a case → a YADE 2023.02 script (`script.py`), the data it reads
//! (`case.json`) and the STL files of its mesh walls (`wall_K.stl`).
//!
//! The script's Python text never holds a string from the case: it opens `case.json` (its name is
//! the one literal, produced by [`py_str`]) and builds everything from it. User text (case,
//! material and wall names, derivations) appears only in comments, through [`comment`], which
//! removes line breaks (the only way out of a Python comment).
//!
//! Materials: one YADE material per case material used by particles and one per case material
//! used by walls ("slots", as LIGGGHTS' atom types), translated per law by [`super::materials`].
//!
//! Walls removed during the run (`remove_at`): one gone before the first step is not built (it
//! only served the native settling); one removed later has its facets erased by the script
//! between two `O.run` calls, before the first step at which native no longer counts it
//! ([`removal_step`]), and its loads are recorded as zero from then on, as native's.

use std::fmt::Write as _;

use serde_json::json;

use crate::case::{Case, LawKind};
use crate::engine::external::{self, Purpose, Unsupported};
use crate::error::{Error, Result};
use crate::geometry::stl::write_stl_ascii;
use crate::geometry::walls::WallBody;
use crate::geometry::walls::{WallGeometry, WallMotion};
use crate::geometry::Vec3;

use super::materials::{self, SlotPair};
use super::CAPABILITIES;

/// The script's file name.
pub const SCRIPT: &str = "script.py";
/// The data file the script reads.
pub const DATA: &str = "case.json";
/// Probe samples written by the script.
pub const PROBES: &str = "probes.csv";
/// All particles every series step.
pub const PARTICLES: &str = "particles.csv";
/// Contact counts every series step.
pub const CONTACTS: &str = "contacts.csv";
/// Wall loads every series step.
pub const WALLS: &str = "walls.csv";
/// Written by the script when it reaches its end.
pub const DONE: &str = "done.json";

/// How the case maps onto YADE materials and outputs (the reader needs it too).
#[derive(Clone, Debug, PartialEq)]
pub struct Layout {
    /// Case material of each YADE material slot.
    pub slot_material: Vec<u32>,
    /// Whether each slot is a wall slot.
    pub slot_is_wall: Vec<bool>,
    /// The probe particles' ids, in the order native records them.
    pub probe_ids: Vec<u64>,
    /// Steps between records of the probes, loads, contacts and energies (native's series
    /// rate).
    pub series_every: u64,
    /// Steps between records of every particle (native's snapshot rate; the whole run where
    /// the case takes no snapshots but the first and the last).
    pub snapshot_every: u64,
}

impl Layout {
    /// The layout of a case.
    pub fn of(case: &Case) -> Layout {
        let n = case.materials.len() as u32;
        let mut slot_material = Vec::new();
        let mut slot_is_wall = Vec::new();
        for m in 0..n {
            if case.spheres.iter().any(|s| s.material == m) {
                slot_material.push(m);
                slot_is_wall.push(false);
            }
        }
        for m in 0..n {
            if case
                .walls
                .iter()
                .any(|w| w.material == m && !absent(w, case.dt))
            {
                slot_material.push(m);
                slot_is_wall.push(true);
            }
        }
        let probe_ids = crate::trajectory::probe_ids(case);
        let series_every = ((case.file.output.series_interval / case.dt).round() as u64).max(1);
        let snapshot_every = crate::trajectory::particle_dump_every(case);
        Layout {
            slot_material,
            slot_is_wall,
            probe_ids,
            series_every,
            snapshot_every,
        }
    }

    fn slot(&self, m: u32, wall: bool) -> usize {
        self.slot_material
            .iter()
            .zip(&self.slot_is_wall)
            .position(|(&sm, &w)| sm == m && w == wall)
            .expect("every used material has a slot")
    }
}

/// A generated script: file names (all plain, in one folder) and contents.
#[derive(Clone, Debug)]
pub struct Script {
    /// The files, script first.
    pub files: Vec<(String, Vec<u8>)>,
    /// The material and output layout.
    pub layout: Layout,
    /// Where the comparison with the other engines needs care (also in the script's header).
    pub caveats: Vec<String>,
    /// Why the run, though YADE can do it, cannot be compared with the other engines (also in
    /// the script's header); empty when it can.
    pub not_comparable: Vec<String>,
}

/// A string made safe for a Python `#` comment: a comment ends only at a line break, so every
/// control character and Unicode line or paragraph separator becomes a space.
pub fn comment(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() || matches!(c, '\u{2028}' | '\u{2029}' | '\u{85}') {
                ' '
            } else {
                c
            }
        })
        .collect()
}

/// A Python string literal that evaluates to `s`: single-quoted, pure ASCII, with backslash,
/// quote and every non-printable or non-ASCII character escaped (`\xNN`, `\uNNNN`, `\UNNNNNNNN`).
pub fn py_str(s: &str) -> String {
    let mut out = String::from("'");
    for c in s.chars() {
        match c {
            '\\' => out.push_str("\\\\"),
            '\'' => out.push_str("\\'"),
            ' '..='~' => out.push(c),
            c if (c as u32) < 0x100 => {
                let _ = write!(out, "\\x{:02x}", c as u32);
            }
            c if (c as u32) < 0x10000 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => {
                let _ = write!(out, "\\U{:08x}", c as u32);
            }
        }
    }
    out.push('\'');
    out
}

/// A number as the header's comments write it.
pub(super) fn num(x: f64) -> String {
    format!("{x:e}")
}

/// The refusal of a case in which no two slots can touch (YADE's materials are solved per pair).
pub fn untouchable(pairs: &[SlotPair]) -> Option<Unsupported> {
    pairs.is_empty().then(|| {
        Unsupported::new(
            CAPABILITIES.engine,
            "interaction",
            "a case in which nothing can touch",
        )
    })
}

/// A plane as one triangle (no shared edge, which YADE would count twice) whose inscribed circle
/// has radius `reach` around the particles' centroid projected on the plane. Vertex order gives
/// the plane's normal by the right-hand rule.
fn plane_triangle(point: &Vec3, normal: &Vec3, centre: &Vec3, reach: f64) -> [Vec3; 3] {
    let n = normal.normalize();
    let c = centre - n * (centre - point).dot(&n);
    let helper = if n.x.abs() < 0.9 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let u = n.cross(&helper).normalize();
    let v = n.cross(&u);
    // Circumradius 2 × inradius for an equilateral triangle.
    let corner = |deg: f64| {
        let a = deg.to_radians();
        c + (u * a.cos() + v * a.sin()) * (2.0 * reach)
    };
    [corner(90.0), corner(210.0), corner(330.0)]
}

/// The first step whose force evaluation happens at t = step × Δt ≥ `at` — where native stops
/// counting a wall removed at `at` (its force loop skips a wall with t ≥ removed_at).
pub fn removal_step(at: f64, dt: f64) -> u64 {
    let mut k = (at / dt).ceil().max(0.0) as u64;
    // The same comparison as native's, in floating point, on either side of the rounded ratio.
    while k > 0 && (k - 1) as f64 * dt >= at {
        k -= 1;
    }
    while (k as f64) * dt < at {
        k += 1;
    }
    k
}

/// Whether a wall is gone before the run's first force evaluation (the script never builds it).
fn absent(w: &WallBody, dt: f64) -> bool {
    w.removed_at.is_some_and(|at| removal_step(at, dt) == 0)
}

/// Every pair of material slots of `layout` that can touch in `case`, with its resolved
/// parameters (particle slots first: `b` is the wall of a particle–wall pair). Public so that
/// `demx calibrate --from-targets` translates exactly what a script would.
pub fn slot_pairs<'a>(case: &'a Case, layout: &Layout) -> Vec<SlotPair<'a>> {
    let ns = layout.slot_material.len();
    let mname = |m: u32| case.materials[m as usize].name.clone();
    // Every pair of slots that can touch, with its resolved parameters.
    let mut pairs = Vec::new();
    for a in 0..ns {
        for b in a..ns {
            let (ma, mb) = (layout.slot_material[a], layout.slot_material[b]);
            // Particle slots come first: b is the wall of a particle–wall pair.
            let p = match (layout.slot_is_wall[a], layout.slot_is_wall[b]) {
                (false, false) => {
                    let n_a = case.spheres.iter().filter(|s| s.material == ma).count();
                    if a == b && n_a < 2 {
                        None
                    } else {
                        case.pairs.particle(ma, mb)
                    }
                }
                (false, true) => case.pairs.wall(ma, mb),
                (true, _) => None,
            };
            if let Some(params) = p {
                let label = format!(
                    "{}–{}{}",
                    mname(ma),
                    mname(mb),
                    if layout.slot_is_wall[b] {
                        " (wall)"
                    } else {
                        ""
                    }
                );
                pairs.push(SlotPair {
                    a,
                    b,
                    params,
                    label,
                });
            }
        }
    }
    pairs
}

/// Writes one line into a script section (`writeln!` into a String cannot fail).
macro_rules! out { ($d:expr, $($t:tt)*) => { let _ = writeln!($d, $($t)*); } }

/// The full script, data and STL files of a case.
pub fn generate(case: &Case) -> Result<Script> {
    generate_for(case, Purpose::Full)
}

/// The script, data and STL files of a case. The data file holds everything the script builds
/// (materials, spheres, walls, outputs); the script is its header of derivations followed by the
/// fixed Python: the full script's recorders, or the timing script's progress line and timed
/// run ([`Purpose`]). The data file is the same for both.
pub fn generate_for(case: &Case, purpose: Purpose) -> Result<Script> {
    if let Some(u) = external::expressible(&CAPABILITIES, case)
        .into_iter()
        .next()
    {
        return Err(u.into_error(case));
    }
    let layout = Layout::of(case);
    let pairs = slot_pairs(case, &layout);
    if let Some(u) = untouchable(&pairs) {
        return Err(u.into_error(case));
    }
    let tr = materials::translate(case, &layout, &pairs)?;
    let walls = wall_section(case, &layout)?;
    let mut caveats = tr.caveats.clone();
    caveats.extend(walls.caveats.iter().cloned());
    if touching_at_start(case) {
        caveats.push("particles touch at t = 0: the leapfrog half-step shift of the initial velocities uses gravity alone, not the initial contact forces".to_string());
    }
    let not_comparable = shared_edge_hits(case);
    let notes = Notes {
        caveats,
        not_comparable,
    };
    let data = data_file(case, &layout, &tr, &walls, &notes)?;
    let mut s = header_section(case, &layout, &tr, &walls, &notes, purpose);
    s.extend(python(purpose));
    let mut files = vec![
        (SCRIPT.to_string(), s.into_bytes()),
        (DATA.to_string(), data),
    ];
    files.extend(walls.stl);
    Ok(Script {
        files,
        layout,
        caveats: notes.caveats,
        not_comparable: notes.not_comparable,
    })
}

/// The script's fixed Python after its header, for `purpose`: every script builds the same
/// bodies, walls and motion engines and removes walls the same way.
fn python(purpose: Purpose) -> [&'static str; 6] {
    let (engines, run) = match purpose {
        Purpose::Full => (PY_RECORDERS, PY_RECORDED_RUN),
        Purpose::Timing => (PY_TIMED_ENGINES, PY_TIMED_RUN),
    };
    [
        PY_HEAD,
        PY_MATERIALS,
        PY_BUILD,
        engines,
        PY_RUN_HELPERS,
        run,
    ]
}

/// Where the comparison needs care, and why it may not be comparable at all.
struct Notes {
    caveats: Vec<String>,
    not_comparable: Vec<String>,
}

/// The leapfrog shift of the initial velocities: YADE takes a body's velocity as v(−Δt/2). With
/// no contact at t = 0 the acceleration is g, so v(−Δt/2) = v(0) − g Δt/2 gives the
/// velocity-Verlet v(Δt/2).
fn velocity_shift(case: &Case) -> Vec3 {
    -Vec3::from(case.gravity) * (0.5 * case.dt)
}

/// The walls of a case as the data file describes them, with the header's lines on each.
struct WallSection {
    /// Per wall, its entry in the data file's `walls`.
    json: Vec<serde_json::Value>,
    /// The STL files of the mesh and cylinder walls.
    stl: Vec<(String, Vec<u8>)>,
    /// The header's lines on the walls.
    lines: Vec<String>,
    /// Where the walls make the comparison need care.
    caveats: Vec<String>,
}

/// Planes become one facet, cylinders and meshes facets from an STL; a wall gone before the
/// first step is not built.
fn wall_section(case: &Case, layout: &Layout) -> Result<WallSection> {
    let mut ws = WallSection {
        json: Vec::new(),
        stl: Vec::new(),
        lines: Vec::new(),
        caveats: Vec::new(),
    };
    for (k, w) in case.walls.iter().enumerate() {
        if absent(w, case.dt) {
            ws.lines.push(format!(
                "wall {k} ({}): remove_at = {} s, gone before the first step: not built (it served the settling that made the starting packing)",
                w.name,
                num(w.removed_at.unwrap_or(0.0))
            ));
            ws.json.push(json!({"name": w.name, "kind": "absent"}));
            continue;
        }
        let (kind, tris) = wall_facets(case, k, &mut ws);
        let erase_before = wall_removal(case, k, &mut ws.lines);
        let mut wj = json!({"name": w.name, "slot": layout.slot(w.material, true), "kind": kind,
                            "motion": motion_json(&w.motion), "remove_at_step": erase_before});
        if kind == "stl" {
            let file = format!("wall_{k}.stl");
            let mut bytes = Vec::new();
            write_stl_ascii(&mut bytes, &format!("wall_{k}"), &tris)
                .map_err(|e| Error::Run(format!("wall {}: cannot write its STL: {e}", w.name)))?;
            ws.stl.push((file.clone(), bytes));
            wj["stl"] = json!(file);
        } else {
            wj["triangles"] = json!(tris
                .iter()
                .map(|t| t.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>())
                .collect::<Vec<_>>());
        }
        ws.json.push(wj);
    }
    Ok(ws)
}

/// Wall k's facets and how the data file gives them (`triangles` inline, or `stl`), with the
/// header's line and caveat on them.
fn wall_facets(case: &Case, k: usize, ws: &mut WallSection) -> (&'static str, Vec<[Vec3; 3]>) {
    let w = &case.walls[k];
    let (centre, extent) = case.spread();
    let reach = 100.0 * extent;
    match &w.geometry {
        WallGeometry::Plane { point, normal } => {
            ws.lines.push(format!(
                "wall {k} ({}): plane → one facet, inscribed radius {} m = 100 × the particles' extent {} m around their centroid (facets: lever arm r − δ/2 as the case asks; utils.wall would give r − δ)",
                w.name,
                num(reach),
                num(extent)
            ));
            (
                "triangles",
                vec![plane_triangle(point, normal, &centre, reach)],
            )
        }
        WallGeometry::Cylinder { .. } => {
            ws.caveats.push(format!("wall {} is a cylinder tessellated into facets: YADE counts a contact on an edge shared by two facets twice", w.name));
            ws.lines.push(format!(
                "wall {k} ({}): cylinder → facets of demx's tessellation, wall_{k}.stl",
                w.name
            ));
            ("stl", w.surface_triangles(0.0, &centre, extent))
        }
        WallGeometry::Mesh { mesh, .. } => {
            ws.caveats.push(format!("wall {} is a mesh: YADE counts a contact on an edge shared by two facets twice (LIGGGHTS and native once)", w.name));
            ws.lines.push(format!(
                "wall {k} ({}): mesh → facets, wall_{k}.stl",
                w.name
            ));
            ("stl", mesh.to_triangles())
        }
        WallGeometry::Exact { .. } => {
            unreachable!("YADE's capability table refuses exact surfaces")
        }
    }
}

/// A wall's motion as the script's `TranslationEngine` / `RotationEngine` take it.
fn motion_json(motion: &WallMotion) -> serde_json::Value {
    match motion {
        WallMotion::Fixed => json!({"kind": "fixed"}),
        WallMotion::Translate { velocity } => {
            let s = velocity.norm();
            let axis = if s > 0.0 { velocity / s } else { Vec3::z() };
            json!({"kind": "translate", "axis": [axis.x, axis.y, axis.z], "speed": s})
        }
        WallMotion::Rotate {
            origin,
            axis,
            omega,
        } => {
            json!({"kind": "rotate", "axis": [axis.x, axis.y, axis.z], "omega": omega,
                   "origin": [origin.x, origin.y, origin.z]})
        }
    }
}

/// The step before which the script erases wall k's facets (a wall removed during the run:
/// before the step at which native stops counting it), with the header's line on it.
fn wall_removal(case: &Case, k: usize, lines: &mut Vec<String>) -> Option<u64> {
    let w = &case.walls[k];
    match w.removed_at.map(|at| (at, removal_step(at, case.dt))) {
        Some((at, step)) if step <= case.steps => {
            lines.push(format!(
                "wall {k} ({}): remove_at = {} s: its facets are erased before step {step}, the first step whose time (step × Δt = {} s) is ≥ remove_at, as native drops it",
                w.name,
                num(at),
                num(step as f64 * case.dt)
            ));
            Some(step)
        }
        Some((at, _)) => {
            lines.push(format!(
                "wall {k} ({}): remove_at = {} s is after the run's end: it stays",
                w.name,
                num(at)
            ));
            None
        }
        None => None,
    }
}

/// Whether particles touch a wall or each other at t = 0 (then initial contact forces would
/// add to the half-step shift; pairs are checked for cases of up to 2000 particles).
fn touching_at_start(case: &Case) -> bool {
    case.spheres.iter().any(|s| {
        let p = Vec3::from(s.position);
        case.walls
            .iter()
            .filter(|w| !absent(w, case.dt))
            .any(|w| w.distance(0.0, &p, s.radius).is_some_and(|d| d < 0.0))
    }) || (case.spheres.len() <= 2000
        && case.spheres.iter().enumerate().any(|(i, a)| {
            case.spheres[i + 1..].iter().any(|b| {
                (Vec3::from(a.position) - Vec3::from(b.position)).norm() < a.radius + b.radius
            })
        }))
}

/// The data file [`DATA`]: everything the script builds, at full precision.
fn data_file(
    case: &Case,
    layout: &Layout,
    tr: &materials::Translation,
    walls: &WallSection,
    notes: &Notes,
) -> Result<Vec<u8>> {
    let shift = velocity_shift(case);
    let spheres_json: Vec<_> = case
        .spheres
        .iter()
        .map(|s| {
            let v = Vec3::from(s.velocity) + shift;
            json!({"id": s.id, "material": s.material, "slot": layout.slot(s.material, false),
                   "radius": s.radius, "position": s.position, "velocity": [v.x, v.y, v.z],
                   "spin": s.spin})
        })
        .collect();
    let data = json!({
        "demx_version": env!("CARGO_PKG_VERSION"),
        "case": case.name(),
        "law": match case.law { LawKind::Linear => "linear", LawKind::Hertz => "hertz" },
        "dt": case.dt,
        "steps": case.steps,
        "series_every": layout.series_every,
        "snapshot_every": layout.snapshot_every,
        "gravity": case.gravity,
        "materials": tr.materials,
        "friction": tr.friction,
        "damping": tr.damping,
        "spheres": spheres_json,
        "walls": walls.json,
        "probes": layout.probe_ids,
        "caveats": notes.caveats,
        "not_comparable": notes.not_comparable,
        "outputs": {"probes": PROBES, "particles": PARTICLES, "contacts": CONTACTS,
                    "walls": WALLS, "done": DONE},
    });
    serde_json::to_vec_pretty(&data).map_err(|e| Error::Run(e.to_string()))
}

/// The script's header: how to run it, the derivations of what [`DATA`] holds (law, walls,
/// integrator, recording), the reasons it is not comparable and its caveats.
fn header_section(
    case: &Case,
    layout: &Layout,
    tr: &materials::Translation,
    walls: &WallSection,
    notes: &Notes,
    purpose: Purpose,
) -> String {
    let mut s = String::new();
    out!(s, "# -*- coding: utf-8 -*-");
    out!(
        s,
        "# YADE 2023.02 script written by demx {} for case {}",
        env!("CARGO_PKG_VERSION"),
        comment(case.name())
    );
    out!(s, "# Run: OMP_WAIT_POLICY=PASSIVE yade -n -j 1 -x {SCRIPT}   (demx run --engine yade does this)");
    out!(
        s,
        "# Generated: edit the case, not this file. All data (particles, parameters, names, paths)"
    );
    out!(
        s,
        "# is read from {DATA}; the numbers below are the derivations of what it holds."
    );
    out!(s, "#");
    for line in &tr.lines {
        out!(s, "# {}", comment(line));
    }
    out!(s, "#");
    out!(s, "# Walls are facets: contact point in the middle of the overlap, lever arm r − δ/2 (the case's");
    out!(s, "# lever_arm = \"overlap_midpoint\").");
    for w in &walls.lines {
        out!(s, "# {}", comment(w));
    }
    match purpose {
        Purpose::Full => s.push_str(&recording_lines(case, layout)),
        Purpose::Timing => s.push_str(&timing_lines(case)),
    }
    for c in &notes.not_comparable {
        out!(s, "# NOT COMPARABLE: {}", comment(c));
    }
    if notes.caveats.is_empty() {
        out!(s, "# Caveats: none.");
    } else {
        for c in &notes.caveats {
            out!(s, "# CAVEAT: {}", comment(c));
        }
    }
    out!(s, "");
    out!(s, "DATA_FILE = {}", py_str(DATA));
    s
}

/// The header's lines on the integrator, the leapfrog shift and when the recorders run.
fn recording_lines(case: &Case, layout: &Layout) -> String {
    let mut s = String::new();
    let g = Vec3::from(case.gravity);
    let shift = velocity_shift(case);
    out!(s, "# Integrator: NewtonIntegrator(damping=0) (its default 0.2 would damp), gravity = ({}, {}, {}) m/s², O.dt = {} s fixed,", num(g.x), num(g.y), num(g.z), num(case.dt));
    out!(
        s,
        "# {} + 1 iterations (the last records step {}).",
        case.steps,
        case.steps
    );
    out!(s, "# Leapfrog: YADE takes the initial velocity as v(−Δt/2); {DATA} holds v0 − g Δt/2 = v0 + ({}, {}, {}) m/s", num(shift.x), num(shift.y), num(shift.z));
    out!(
        s,
        "# so that v(+Δt/2) is velocity Verlet's (no contact force at t = 0)."
    );
    out!(s, "# Recording at step 0, every {} steps (series_interval / dt = {} / {}) and at the last step, by a PyRunner after the", layout.series_every, num(case.file.output.series_interval), num(case.dt));
    out!(s, "# InteractionLoop and before NewtonIntegrator; every particle at step 0, every {} steps and at the last step by a second one.", layout.snapshot_every);
    out!(s, "# There O.iter = i, positions are x(i Δt) and the");
    out!(
        s,
        "# forces are those at x(i Δt), while velocities are v((i − 1/2) Δt); the recorder writes"
    );
    out!(s, "# v(i Δt) = v + (F/m + g) Δt/2 and ω(i Δt) = ω + T/I Δt/2, the state velocity Verlet reports.");
    out!(
        s,
        "# (A PyRunner first in O.engines would see the previous step's forces.)"
    );
    s
}

/// The timing script's header lines on the integrator and what it computes besides the steps.
fn timing_lines(case: &Case) -> String {
    let mut s = String::new();
    let g = Vec3::from(case.gravity);
    out!(s, "# Integrator: NewtonIntegrator(damping=0), gravity = ({}, {}, {}) m/s², O.dt = {} s fixed, {} iterations.", num(g.x), num(g.y), num(g.z), num(case.dt), case.steps);
    out!(s, "# TIMING script (demx bench): the full script's bodies, walls and engines without its recorders,");
    out!(s, "# a progress line every {} steps; the O.run calls are timed (loop_s) and {DONE} written after them.", (case.steps / 10).max(1));
    s
}

/// Distance between segments [p0, p1] and [q0, q1].
fn segment_distance(p0: &Vec3, p1: &Vec3, q0: &Vec3, q1: &Vec3) -> f64 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.dot(&d1), d2.dot(&d2), d2.dot(&r));
    let (s, t) = if a <= 1e-300 && e <= 1e-300 {
        (0.0, 0.0)
    } else if a <= 1e-300 {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= 1e-300 {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let den = a * e - b * b;
            let mut s = if den > 0.0 {
                ((b * f - c * e) / den).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    ((p0 + d1 * s) - (q0 + d2 * t)).norm()
}

/// The particles whose straight path over the run (initial velocity × duration; gravity and
/// collisions ignored, so a heuristic meant for impact cases) passes within their radius of an
/// edge that two facets of a mesh or tessellated wall share: YADE 2023.02 makes a contact with
/// each facet there (e = 0.4455 instead of 0.5503 measured, docs/engines.md), LIGGGHTS and native one.
/// Checked for cases of up to 200 particles (beyond, the walls' caveat says it in general).
fn shared_edge_hits(case: &Case) -> Vec<String> {
    let mut out = Vec::new();
    if case.spheres.len() > 200 {
        return out;
    }
    let (centre, extent) = case.spread();
    let duration = case.steps as f64 * case.dt;
    for w in case.walls.iter().filter(|w| !absent(w, case.dt)) {
        let tris = match &w.geometry {
            WallGeometry::Plane { .. } => continue,
            WallGeometry::Mesh { mesh, .. } => mesh.to_triangles(),
            WallGeometry::Cylinder { .. } => w.surface_triangles(0.0, &centre, extent),
            WallGeometry::Exact { .. } => {
                unreachable!("YADE's capability table refuses exact surfaces")
            }
        };
        // Edges by their end points' exact coordinates, in a sorted map so that the edge named
        // (and so the generated script) is the same on every run.
        let key = |p: &Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        let mut edges: std::collections::BTreeMap<_, (Vec3, Vec3, u32)> = Default::default();
        for t in &tris {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let (ka, kb) = (key(&a), key(&b));
                let e = edges
                    .entry(if ka < kb { (ka, kb) } else { (kb, ka) })
                    .or_insert((a, b, 0));
                e.2 += 1;
            }
        }
        for s in &case.spheres {
            let p0 = Vec3::from(s.position);
            let p1 = p0 + Vec3::from(s.velocity) * duration;
            if let Some((a, b, _)) = edges
                .values()
                .find(|(a, b, n)| *n >= 2 && segment_distance(&p0, &p1, a, b) < s.radius)
            {
                out.push(format!(
                    "particle {} heads for the edge ({}, {}, {})–({}, {}, {}) that two facets of wall {} share: YADE counts that contact twice, LIGGGHTS and native once",
                    s.id, num(a.x), num(a.y), num(a.z), num(b.x), num(b.y), num(b.z), w.name
                ));
                if out.len() >= 5 {
                    return out;
                }
            }
        }
    }
    out
}

/// The fixed part of the script (no case data) before [`PY_MATERIALS`].
const PY_HEAD: &str = r#"
import json
from yade import ymport, utils

with open(DATA_FILE, encoding='utf-8') as f:
    D = json.load(f)

O.dt = D['dt']
"#;

/// The YADE materials, `Ip2` and `Law2` functors from the data's `law`, `materials`, `friction`
/// and `damping` ([`super::materials::Translation`]): defines `mats`, `physics` and `law`.
/// Public so that `demx calibrate --from-targets` writes the same definitions.
pub const PY_MATERIALS: &str = r#"if D['law'] == 'linear':
    mats = [O.materials.append(ViscElMat(kn=m['kn'], ks=m['ks'], cn=m['cn'], cs=m['cs'],
                                         frictionAngle=m['friction_angle'],
                                         density=m['density']))
            for m in D['materials']]
else:
    mats = [O.materials.append(FrictMat(young=m['young'], poisson=m['poisson'],
                                        frictionAngle=m['friction_angle'],
                                        density=m['density']))
            for m in D['materials']]

def per_pair(rows):
    # Values keyed by YADE material ids, one for every pair of materials that can touch.
    return MatchMaker(matches=[(mats[a], mats[b], x) for a, b, x in rows])

if D['law'] == 'linear':
    physics = Ip2_ViscElMat_ViscElMat_ViscElPhys(frictAngle=per_pair(D['friction']))
    law = Law2_ScGeom_ViscElPhys_Basic()
else:
    physics = Ip2_FrictMat_FrictMat_MindlinPhys(frictAngle=per_pair(D['friction']),
                                                betan=per_pair(D['damping']),
                                                betas=per_pair(D['damping']))
    law = Law2_ScGeom_MindlinPhys_Mindlin()
"#;

/// The fixed part of the script after [`PY_MATERIALS`]: the bodies, the walls and their motion
/// engines, as every script builds them.
const PY_BUILD: &str = r#"
body = {}        # case id -> YADE body id
sphere_rows = []  # (case id, case material, radius, body id)
for s in D['spheres']:
    b = utils.sphere(Vector3(*s['position']), s['radius'], material=mats[s['slot']])
    b.state.vel = Vector3(*s['velocity'])
    b.state.angVel = Vector3(*s['spin'])
    i = O.bodies.append(b)
    body[s['id']] = i
    sphere_rows.append((s['id'], s['material'], s['radius'], i))

wall_ids = []    # per wall, its facets' body ids (emptied when the wall is removed)
motion = []
wall_motion = []  # per wall, its motion engine or None
removals = {}     # step -> walls whose facets are erased before it
for k, w in enumerate(D['walls']):
    wall_motion.append(None)
    if w['kind'] == 'absent':
        wall_ids.append([])
        continue
    if w['remove_at_step'] is not None:
        removals.setdefault(w['remove_at_step'], []).append(k)
    if w['kind'] == 'stl':
        fs = ymport.stl(w['stl'], material=mats[w['slot']])
    else:
        fs = [utils.facet([Vector3(*p) for p in t], material=mats[w['slot']], fixed=True)
              for t in w['triangles']]
    ids = O.bodies.append(fs)
    wall_ids.append(ids)
    m = w['motion']
    if m['kind'] == 'translate':
        wall_motion[k] = TranslationEngine(ids=ids, translationAxis=Vector3(*m['axis']),
                                           velocity=m['speed'])
    elif m['kind'] == 'rotate':
        wall_motion[k] = RotationEngine(ids=ids, rotationAxis=Vector3(*m['axis']),
                                        angularVelocity=m['omega'], rotateAroundZero=True,
                                        zeroPoint=Vector3(*m['origin']))
    if wall_motion[k] is not None:
        motion.append(wall_motion[k])
"#;

/// The full script's recorders and engines (after [`PY_BUILD`]).
const PY_RECORDERS: &str = r#"sphere_rows.sort()  # ids increasing, as a frame's
facet_wall = {i: k for k, ids in enumerate(wall_ids) for i in ids}
# Two contacts of one sphere with one wall whose normals agree within 30 degrees touch one
# physical surface twice: coplanar facets meeting at an edge or a vertex, a convex edge, or
# neighbouring facets of a tessellated curve. Native and LIGGGHTS count such a touch once; YADE
# gives each facet its own contact, so the count of such spheres, per wall and frame, is
# recorded and any nonzero count makes the run not comparable (docs/engines.md "Shared edges").
ONE_SURFACE = 0.8660254037844387  # cos 30 degrees
wall_origin = [Vector3(*w.get('motion', {}).get('origin', [0.0, 0.0, 0.0])) for w in D['walls']]

out = D['outputs']
f_probes = open(out['probes'], 'w')
f_probes.write('step,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz\n')
f_parts = open(out['particles'], 'w')
f_parts.write('step,id,material,radius,x,y,z,vx,vy,vz,wx,wy,wz\n')
f_contacts = open(out['contacts'], 'w')
f_contacts.write('step,particle_contacts,wall_contacts,kinetic,rotational,potential\n')
f_walls = open(out['walls'], 'w')
f_walls.write('step,wall,fx,fy,fz,tx,ty,tz,doubled\n')
probe_bodies = [(pid, body[pid]) for pid in D['probes'] if pid in body]
GRAVITY = Vector3(*D['gravity'])

def state_now(i):
    # Velocities at the full step (see the header): v + (F/m + g) dt/2, w + T/I dt/2.
    st = O.bodies[i].state
    f = O.forces.f(i, sync=True)
    t = O.forces.t(i, sync=True)
    h = 0.5 * O.dt
    v = st.vel + (f / st.mass + GRAVITY) * h
    w = st.angVel + t * (h / st.inertia[0])
    return st.pos, v, w, f

def row(vals):
    return ','.join(repr(float(x)) for x in vals)

def xyz(*vs):
    # The components of Vector3s by index: list(v) iterates until an IndexError, about ten
    # times slower, and the recorder runs on every series step.
    return [v[c] for v in vs for c in range(3)]

NOTE_EVERY = max(1, D['steps'] // 10)
next_note = [0]

def demx_snapshot():
    step = O.iter
    for pid, mat, rad, i in sphere_rows:
        p, v, w, f = state_now(i)
        f_parts.write('%d,%d,%d,%s\n' % (step, pid, mat, row([rad] + xyz(p, v, w))))

def demx_record():
    step = O.iter
    if step >= next_note[0]:
        # Read by demx while the run goes on (its progress lines): flushed at once.
        print('demx: step %d of %d' % (step, D['steps']), flush=True)
        next_note[0] = step + NOTE_EVERY
    for pid, i in probe_bodies:
        p, v, w, f = state_now(i)
        f_probes.write('%d,%d,%s\n' % (step, pid, row(xyz(p, v, w, f))))
    kinetic = rotational = potential = 0.0
    for pid, mat, rad, i in sphere_rows:
        p, v, w, f = state_now(i)
        st = O.bodies[i].state
        kinetic += 0.5 * st.mass * v.dot(v)
        rotational += 0.5 * st.inertia[0] * w.dot(w)
        potential -= st.mass * GRAVITY.dot(p)
    npp = nw = 0
    touching = {}  # (sphere, wall) -> unit normals from the contact points to the centre
    for I in O.interactions:
        if not I.isReal:
            continue
        k = facet_wall.get(I.id1, facet_wall.get(I.id2))
        if k is None:
            npp += 1
            continue
        nw += 1
        s = I.id2 if I.id1 in facet_wall else I.id1
        n = O.bodies[s].state.pos - I.geom.contactPoint
        if n.norm() > 0.0:
            touching.setdefault((s, k), []).append(n / n.norm())
    doubled = [0] * len(wall_ids)
    for (s, k), ns in touching.items():
        if any(ns[a].dot(ns[b]) > ONE_SURFACE for a in range(len(ns)) for b in range(a)):
            doubled[k] += 1
    f_contacts.write('%d,%d,%d,%s\n' % (step, npp, nw, row([kinetic, rotational, potential])))
    for k, ids in enumerate(wall_ids):
        F = Vector3(0, 0, 0)
        T = Vector3(0, 0, 0)
        for i in ids:
            fi = O.forces.f(i, sync=True)
            F += fi
            T += O.forces.t(i, sync=True) + (O.bodies[i].state.pos - wall_origin[k]).cross(fi)
        f_walls.write('%d,%d,%s,%d\n' % (step, k, row(xyz(F, T)), doubled[k]))

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [physics], [law]),
] + motion + [
    PyRunner(command='demx_record()', iterPeriod=D['series_every'], initRun=True,
             label='demx_recorder'),
    PyRunner(command='demx_snapshot()', iterPeriod=D['snapshot_every'], initRun=True,
             label='demx_snapshots'),
    NewtonIntegrator(damping=0.0, gravity=GRAVITY),
]
"#;

/// The steps to a wall's removal, and the removal (after the engines).
const PY_RUN_HELPERS: &str = r#"
def remove_walls(ks):
    # Between two steps: the next force evaluation no longer sees these walls.
    for k in ks:
        for i in wall_ids[k]:
            O.bodies.erase(i)
        wall_ids[k] = []
        if wall_motion[k] is not None:
            wall_motion[k].dead = True

def run_to(step):
    if step > O.iter:
        O.run(step - O.iter, True)
"#;

/// The full script's run: the steps, the last step recorded, the completion file.
const PY_RECORDED_RUN: &str = r#"
# Steps 0 .. steps-1 (with the walls removed on their steps), then step `steps` itself recorded
# whatever its remainder (as native).
for step in sorted(removals):
    run_to(step)
    remove_walls(removals[step])
run_to(D['steps'])
demx_recorder.iterPeriod = 1
demx_snapshots.iterPeriod = 1
run_to(D['steps'] + 1)
for f in (f_probes, f_parts, f_contacts, f_walls):
    f.close()
with open(out['done'], 'w') as f:
    json.dump({'steps': D['steps'], 'iterations': O.iter, 'realtime': O.realtime}, f)
print('demx: YADE finished %d steps in %.3f s' % (D['steps'], O.realtime))
"#;

/// The timing script's engines (after [`PY_BUILD`]): the full script's without its recorders.
const PY_TIMED_ENGINES: &str = r#"
GRAVITY = Vector3(*D['gravity'])
NOTE_EVERY = max(1, D['steps'] // 10)

def demx_progress():
    # Read by demx while the run goes on (its progress lines): flushed at once.
    print('demx: step %d of %d' % (O.iter, D['steps']), flush=True)

# The full script's engines without its recorders, a progress line every tenth of the run.
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Facet_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [physics], [law]),
] + motion + [
    PyRunner(command='demx_progress()', iterPeriod=NOTE_EVERY, label='demx_progress'),
    NewtonIntegrator(damping=0.0, gravity=GRAVITY),
]
"#;

/// The timing script's run: the steps, timed, then the completion file with the iterations
/// done and the spheres left (what `demx bench` checks).
const PY_TIMED_RUN: &str = r#"
# Steps 0 .. steps-1 with the walls removed on their steps, timed here: O.realtime counts from
# YADE's start, its start-up and the building above included.
import time
start = time.perf_counter()
for step in sorted(removals):
    run_to(step)
    remove_walls(removals[step])
run_to(D['steps'])
loop_s = time.perf_counter() - start
spheres = sum(1 for b in O.bodies if isinstance(b.shape, Sphere))
with open(D['outputs']['done'], 'w') as f:
    json.dump({'steps': D['steps'], 'iterations': O.iter, 'realtime': O.realtime,
               'loop_s': loop_s, 'spheres': spheres}, f)
print('demx: YADE finished %d steps in %.3f s' % (D['steps'], loop_s))
"#;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::liggghts::deck::tests::{text, walled_case, GATE_AND_RAMP, RULES};

    #[test]
    fn the_timing_script_builds_the_full_scripts_bodies_and_engines_without_its_recorders() {
        let case = walled_case(RULES, GATE_AND_RAMP);
        let full = generate_for(&case, Purpose::Full).unwrap();
        let timing = generate_for(&case, Purpose::Timing).unwrap();
        let (f, t) = (text(&full.files), text(&timing.files));
        // The same data (bodies, materials, walls) and STL files.
        assert_eq!(timing.files[1..], full.files[1..]);
        for recorder in [
            "demx_record()",
            "demx_snapshot()",
            "f_parts = open",
            "O.forces.f(i, sync=True)",
        ] {
            assert!(f.contains(recorder), "{recorder} not in the full script");
            assert!(!t.contains(recorder), "{recorder} in the timing script");
        }
        // The bodies, walls, motion, removal and every engine but the recorders are the full
        // script's, line for line.
        for shared in [PY_HEAD, PY_MATERIALS, PY_BUILD, PY_RUN_HELPERS] {
            assert!(f.contains(shared) && t.contains(shared));
        }
        let engines = |s: &str| -> Vec<String> {
            let from = s.find("O.engines = [").unwrap();
            let to = from + s[from..].find("\n]\n").unwrap();
            s[from..to]
                .lines()
                .filter(|l| !l.trim_start().starts_with("PyRunner") && !l.contains("label="))
                .map(str::to_string)
                .collect()
        };
        assert_eq!(engines(&t), engines(&f));
        assert!(t.contains("PyRunner(command='demx_progress()', iterPeriod=NOTE_EVERY"));
        // The full script runs one iteration more to record the last step; the timing script
        // runs the case's steps, timed, and writes what it did after them.
        assert!(f.contains("run_to(D['steps'] + 1)") && !t.contains("run_to(D['steps'] + 1)"));
        let timed = t.find("start = time.perf_counter()").unwrap();
        assert!(
            t[timed..].find("run_to(D['steps'])").unwrap() < t[timed..].find("loop_s =").unwrap()
        );
        assert!(t.contains("'loop_s': loop_s, 'spheres': spheres"));
    }
}
