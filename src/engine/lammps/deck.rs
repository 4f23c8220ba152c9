//! The deck writer: a case → a LAMMPS input deck (`in.lammps`) and its particle data
//! (`data.lammps`), for Debian's `lammps` (29 Sep 2021, update 2; GRANULAR package).
//!
//! LAMMPS and LIGGGHTS share their input language, data file and `dump custom` format (LIGGGHTS
//! is a fork of LAMMPS), so the deck writes the same outputs under the same names as the
//! LIGGGHTS deck ([`crate::engine::liggghts::deck`]), and the LIGGGHTS reader reads them back.
//! What differs is the contact law and the walls:
//!
//! - `pair_style granular` with one `pair_coeff I J` per pair of particle types: the linear law
//!   as `hooke k_n η_n tangential linear_history k_t x_γt μ damping velocity` (absolute
//!   dashpots, η_t = x_γt η_n), the Hertz law as `hertz/material E e′ ν tangential mindlin
//!   k_t x_γt μ damping tsuji` with the numbers chosen so that LAMMPS' definitions give native's
//!   E*, k_t = 8G*a and dashpots ([`hertz_coefficients`]); `limit_damping` where the case
//!   forbids attraction;
//! - walls are `fix wall/gran granular …` fixes with the same coefficients, one per wall and
//!   particle type (a fix takes one coefficient set): `xplane|yplane|zplane` for fixed
//!   axis-aligned planes, `zcylinder` for a fixed drum about the z axis. Their `contacts`
//!   output (the force on each particle and its nearest point on the wall) gives the wall loads.
//!
//! docs/engines.md ("LAMMPS") has the measurements behind each definition. Atom types are the
//! particle materials only (walls are not atoms in LAMMPS); every number derived from the case
//! comes from the resolved [`crate::case::PairTable`], with its derivation in a comment.
//!
//! Safety: nothing the user wrote is pasted into a command: fixes and groups get generated
//! names (`w0_1`, `t1`), user strings appear only in comments through
//! [`crate::engine::liggghts::deck::comment`] (LAMMPS' parser treats `#` and `&` as LIGGGHTS'
//! does).

use std::fmt::Write as _;

use crate::case::{Case, LawKind, PairParams};
use crate::engine::external::{Purpose, Unsupported};
use crate::engine::liggghts::deck::{self as lig, axis_index, comment, num, Layout, LOADS};
use crate::error::Result;
use crate::geometry::surfaces::Surface;
use crate::geometry::walls::{WallBody, WallGeometry, WallMotion};
use crate::geometry::Vec3;
use crate::physics::contact::{LeverArm, TangentialKind};
use crate::physics::conversions::hertz_beta;

use super::CAPABILITIES;

/// The deck's file name.
pub const DECK: &str = "in.lammps";
/// The particle data file.
pub const DATA: &str = "data.lammps";

/// A generated deck: file names (all plain, in one folder) and contents.
#[derive(Clone, Debug)]
pub struct Deck {
    /// The files, deck first.
    pub files: Vec<(String, Vec<u8>)>,
    /// The type and output layout (the LIGGGHTS reader's).
    pub layout: Layout,
}

/// Writes one line into a deck section (`writeln!` into a String cannot fail).
macro_rules! out { ($d:expr, $($t:tt)*) => { let _ = writeln!($d, $($t)*); } }

/// The layout of a case in LAMMPS: LIGGGHTS' layout without the wall types (a LAMMPS wall is
/// a fix, not atoms; particle types come first in LIGGGHTS' layout, so their numbers agree).
pub fn layout_of(case: &Case, ranks: usize) -> Layout {
    let mut layout = Layout::of(case);
    let particle_types = layout.type_is_wall.iter().filter(|&&w| !w).count();
    layout.type_material.truncate(particle_types);
    layout.type_is_wall.truncate(particle_types);
    layout.ranks = ranks.max(1);
    layout
}

/// The `fix wall/gran` wall style of a fixed wall LAMMPS has a primitive for: `zplane lo NULL`
/// for a plane facing +z at z = lo (particles above it), `zplane NULL hi` for one facing −z,
/// `zcylinder R` for a drum of radius R about the z axis (particles inside). `None` for every
/// other wall.
pub fn wall_style(w: &WallBody) -> Option<String> {
    if w.motion != WallMotion::Fixed {
        return None;
    }
    match &w.geometry {
        WallGeometry::Plane { point, normal } => {
            let a = axis_index(normal)?;
            let axis = ["x", "y", "z"][a];
            Some(if normal[a] > 0.0 {
                format!("{axis}plane {} NULL", num(point[a]))
            } else {
                format!("{axis}plane NULL {}", num(point[a]))
            })
        }
        WallGeometry::Cylinder {
            point,
            axis,
            radius,
            inner: true,
        } if axis_index(axis) == Some(2) && point.x == 0.0 && point.y == 0.0 => {
            Some(format!("zcylinder {}", num(*radius)))
        }
        _ => None,
    }
}

/// LAMMPS' Tsuji damping coefficient α(e′) (`pair_granular.cpp`, `fix_wall_gran.cpp`: the
/// sixth-order fit it applies to the coefficient given after the modulus).
pub fn tsuji_alpha(e: f64) -> f64 {
    1.2728 - 4.2783 * e + 11.087 * e.powi(2) - 22.348 * e.powi(3) + 27.467 * e.powi(4)
        - 18.022 * e.powi(5)
        + 4.8218 * e.powi(6)
}

/// The coefficient e′ LAMMPS must be given for its Tsuji dashpot to be native's: α(e′) =
/// √5 |β(e)|, solved by bisection on [0, 1] where α falls from 1.2728 to 3e-4 (`None` where no
/// e′ reaches it: e ≲ 0.114 or e ≳ 0.9996).
///
/// Native (src/physics/contact/damping_hertz.rs): γ_n = 2√(5/6)|β|√(S_n m*), S_n = 2E*a.
/// LAMMPS: γ_n = α(e′)√(m* · 4/3 E* a). Equal when α(e′)√(4/3) = 2√(5/6)√2 |β|, i.e.
/// α(e′) = √5 |β|.
pub fn tsuji_coefficient(e: f64) -> Option<f64> {
    let target = 5f64.sqrt() * hertz_beta(e).abs();
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    if !(tsuji_alpha(hi)..=tsuji_alpha(lo)).contains(&target) {
        return None;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if tsuji_alpha(mid) > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(
        if (tsuji_alpha(lo) - target).abs() <= (tsuji_alpha(hi) - target).abs() {
            lo
        } else {
            hi
        },
    )
}

/// The arguments after `pair_coeff I J` (and after `wall/gran granular`) for one pair.
pub fn coefficients(case: &Case, p: &PairParams) -> std::result::Result<String, Unsupported> {
    let limit = if case.attraction {
        ""
    } else {
        " limit_damping"
    };
    match case.law {
        LawKind::Linear => {
            let l = p.linear.expect("linear law");
            let x = if l.eta_n > 0.0 {
                l.eta_t / l.eta_n
            } else if l.eta_t == 0.0 {
                0.0
            } else {
                return Err(Unsupported::new(
                    CAPABILITIES.engine,
                    "interaction",
                    "a tangential dashpot without a normal one (it gives η_t as a multiple of η_n)",
                ));
            };
            Ok(format!(
                "hooke {} {} tangential linear_history {} {} {} damping velocity{limit}",
                num(l.k_n),
                num(l.eta_n),
                num(l.k_t),
                num(x),
                num(p.mu)
            ))
        }
        LawKind::Hertz => {
            let (e_mod, e_prime, k_t, x) = hertz_coefficients(p)?;
            // An elastic pair (e = 1, β = 0) has no dashpot: a velocity dashpot of 0.
            let (damp, model) =
                e_prime.map_or(("0".to_string(), "velocity"), |ep| (num(ep), "tsuji"));
            // demx's tangential model by LAMMPS' name.
            let tangential = match case.file.contact.tangential_model() {
                TangentialKind::History => "mindlin",
                TangentialKind::MindlinRescale => "mindlin_rescale",
                TangentialKind::MindlinRescaleForce => "mindlin_rescale/force",
                TangentialKind::MindlinDeresiewicz => {
                    return Err(Unsupported::new(
                        CAPABILITIES.engine,
                        "contact.tangential.model",
                        super::translator::NO_MINDLIN_DERESIEWICZ,
                    ));
                }
            };
            Ok(format!(
                "hertz/material {} {damp} 0 tangential {tangential} {} {} {} damping {model}{limit}",
                num(e_mod),
                num(k_t),
                num(x),
                num(p.mu)
            ))
        }
    }
}

/// The Hertz law's numbers for LAMMPS: (E, e′, k_t, x_γt) for `hertz/material E e′ 0 tangential
/// mindlin k_t x_γt μ`, e′ `None` for an elastic pair (no dashpot, x_γt = 0). With ν = 0 both LAMMPS' pair mixing, E* = 1/((1−ν²)/E + (1−ν²)/E), and
/// its wall rule, E* = E/(2(1−ν)), give E* = E/2: E = 2E*. k_t = 8G* (LAMMPS multiplies it by
/// the contact radius a). Native's dashpots are γ_t/γ_n = √(S_t/S_n) = √(8G*a/(2E*a)) =
/// 2√(G*/E*) apart, LAMMPS' x_γt apart: x_γt = 2√(G*/E*).
pub fn hertz_coefficients(
    p: &PairParams,
) -> std::result::Result<(f64, Option<f64>, f64, f64), Unsupported> {
    let h = p.hertz.expect("Hertz law");
    if h.beta == 0.0 {
        return Ok((2.0 * h.e_star, None, 8.0 * h.g_star, 0.0));
    }
    let e = p.restitution.expect("a Hertz pair has a restitution");
    let e_prime = tsuji_coefficient(e).ok_or_else(|| {
        Unsupported::new(
            CAPABILITIES.engine,
            "interaction.restitution",
            &format!(
                "a Hertz restitution of {e} (its Tsuji damping α(e′) spans {:.4} to {:.4}, \
                 native's needs √5|β(e)| = {:.4})",
                tsuji_alpha(1.0),
                tsuji_alpha(0.0),
                5f64.sqrt() * hertz_beta(e).abs()
            ),
        )
    })?;
    Ok((
        2.0 * h.e_star,
        Some(e_prime),
        8.0 * h.g_star,
        2.0 * (h.g_star / h.e_star).sqrt(),
    ))
}

/// The resolved parameters of particle types i and j (0-based), if they can touch.
fn type_pair<'a>(case: &'a Case, layout: &Layout, i: usize, j: usize) -> Option<&'a PairParams> {
    case.pairs
        .particle(layout.type_material[i], layout.type_material[j])
}

/// The values written for particle type pairs that never touch (LAMMPS wants every pair set):
/// the first real particle pair's, else the first wall pair's.
fn placeholder<'a>(case: &'a Case, layout: &Layout) -> Option<&'a PairParams> {
    let nt = layout.type_material.len();
    (0..nt)
        .flat_map(|i| (0..nt).map(move |j| (i, j)))
        .find_map(|(i, j)| type_pair(case, layout, i, j))
        .or_else(|| {
            case.walls.iter().find_map(|w| {
                layout
                    .type_material
                    .iter()
                    .find_map(|&m| case.pairs.wall(m, w.material))
            })
        })
}

/// Writes the deck of a case for `ranks` MPI ranks. The deck is its sections in order: header,
/// contact law, walls and their loads, gravity, integration and dumps, the run; the timing deck
/// ([`Purpose::Timing`]) writes the same sections without what exists only to be read back
/// (the walls' `contacts` and loads, the probe and particle dumps), then dumps the final state
/// after the run, as LIGGGHTS' timing deck does.
pub fn generate_for(case: &Case, ranks: usize, purpose: Purpose) -> Result<Deck> {
    if let Some(u) = super::translator::refusals(case).into_iter().next() {
        return Err(u.into_error(case));
    }
    let layout = layout_of(case, ranks);
    let mut d = header_section(case, &layout, purpose);
    d.push_str(&contact_section(case, &layout).map_err(|u| u.into_error(case))?);
    d.push_str(&wall_section(case, &layout, purpose).map_err(|u| u.into_error(case))?);
    d.push_str(&lig::dump_section(case, &layout, "format line", purpose));
    out!(d, "run {}", case.steps);
    if purpose == Purpose::Timing {
        d.push_str(&lig::final_section("format line"));
    }
    let data = lig::data_file(case, &layout, "LAMMPS data file written by demx");
    Ok(Deck {
        files: vec![
            (DECK.to_string(), d.into_bytes()),
            (DATA.to_string(), data.into_bytes()),
        ],
        layout,
    })
}

/// The contact parameters of a case as LAMMPS lines, for a deck of the user's own (`demx
/// calibrate --from-targets`): the particle types' `pair_style granular` and `pair_coeff`
/// lines, then per wall material and particle type the `fix wall/gran granular` keywords, a
/// commented template with a placeholder wall style. Each with its derivation; the first pair
/// LAMMPS cannot express refuses them all.
pub fn parameters(case: &Case) -> std::result::Result<String, Unsupported> {
    let layout = layout_of(case, 1);
    let mut d = contact_section(case, &layout)?;
    let mut walls: Vec<u32> = case.walls.iter().map(|w| w.material).collect();
    walls.sort_unstable();
    walls.dedup();
    for wm in walls {
        for (t, &m) in layout.type_material.iter().enumerate() {
            let Some(p) = case.pairs.wall(m, wm) else {
                continue;
            };
            derivation(
                &mut d,
                &format!(
                    "type {} against a wall of {}",
                    t + 1,
                    comment(&case.materials[wm as usize].name)
                ),
                p,
            );
            out!(
                d,
                "# fix ID t{} wall/gran granular {} WALLSTYLE (zplane lo NULL, zcylinder R, …)",
                t + 1,
                coefficients(case, p)?
            );
        }
    }
    Ok(d)
}

/// Writes the deck of a case for one MPI rank.
pub fn generate(case: &Case) -> Result<Deck> {
    generate_for(case, 1, Purpose::Full)
}

/// The deck's header: where it comes from, the contact rules, the case's notes, the box, the
/// data file, the atom types and the neighbour list.
fn header_section(case: &Case, layout: &Layout, purpose: Purpose) -> String {
    let mut d = String::new();
    out!(
        d,
        "# LAMMPS (29 Sep 2021, GRANULAR) deck written by demx {} for case {}",
        env!("CARGO_PKG_VERSION"),
        comment(case.name())
    );
    if purpose == Purpose::Timing {
        lig::timing_note(&mut d, case);
    }
    out!(d, "# Generated: edit the case, not this file. Every derived number has its derivation beside it.");
    for note in &case.notes {
        out!(d, "# {}", comment(note));
    }
    out!(d, "");
    out!(d, "units si");
    out!(d, "atom_style sphere");
    out!(d, "atom_modify map array");
    out!(
        d,
        "# m: the box grows with the particles but never shrinks below the data file's box"
    );
    out!(d, "boundary m m m");
    out!(d, "newton off");
    out!(d, "comm_modify vel yes");
    if layout.ranks > 1 {
        out!(d, "# {} MPI ranks: let LAMMPS split the box", layout.ranks);
        out!(d, "processors * * *");
    }
    out!(d, "read_data {DATA}");
    out!(d, "");
    out!(d, "# types (particles only: a LAMMPS wall is a fix):");
    for (t, &m) in layout.type_material.iter().enumerate() {
        out!(
            d,
            "#   {} = material {}",
            t + 1,
            comment(&case.materials[m as usize].name)
        );
        out!(d, "group t{} type {}", t + 1, t + 1);
    }
    out!(d, "neighbor {} bin", num(case.skin));
    out!(d, "neigh_modify delay 0");
    out!(d, "");
    d
}

/// The comment lines of one pair's derivation.
fn derivation(d: &mut String, what: &str, p: &PairParams) {
    out!(
        d,
        "# {what}: mu = {}{}",
        num(p.mu),
        p.reference_mass
            .map_or(String::new(), |m| format!(", m* = {} kg", num(m)))
    );
    for line in &p.derivation {
        out!(d, "#     {}", comment(line));
    }
}

/// `pair_style granular` and one `pair_coeff` per pair of particle types.
fn contact_section(case: &Case, layout: &Layout) -> std::result::Result<String, Unsupported> {
    let mut d = String::new();
    let placeholder = placeholder(case, layout).ok_or_else(|| {
        Unsupported::new(
            CAPABILITIES.engine,
            "interaction",
            "a case in which nothing can touch",
        )
    })?;
    match case.law {
        LawKind::Linear => {
            out!(d, "# linear law: F_n = k_n δ − η_n v_n (damping velocity: η absolute, N·s/m), F_t = −k_t ξ − x_γt η_n v_t");
        }
        LawKind::Hertz => {
            out!(d, "# Hertz law: hertz/material E e' nu with nu = 0 (E* = E/2), mindlin k_t = 8 G* (times a), Tsuji damping with alpha(e') = sqrt(5)|beta(e)|, x_gt = 2 sqrt(G*/E*)");
        }
    }
    out!(
        d,
        "# normal force clipped at zero (limit_damping): {} (case attraction = {})",
        !case.attraction,
        case.attraction
    );
    out!(d, "pair_style granular");
    let nt = layout.type_material.len();
    for i in 0..nt {
        for j in i..nt {
            match type_pair(case, layout, i, j) {
                Some(p) => {
                    derivation(&mut d, &format!("types {}-{}", i + 1, j + 1), p);
                    out!(
                        d,
                        "pair_coeff {} {} {}",
                        i + 1,
                        j + 1,
                        coefficients(case, p)?
                    );
                }
                None => {
                    out!(d, "# types {}-{}: never in contact; values copied from a real pair (LAMMPS wants every pair set)", i + 1, j + 1);
                    out!(
                        d,
                        "pair_coeff {} {} {}",
                        i + 1,
                        j + 1,
                        coefficients(case, placeholder)?
                    );
                }
            }
        }
    }
    out!(d, "");
    Ok(d)
}

/// The walls: per wall and particle type a `fix wall/gran` with the pair's coefficients and
/// `contacts`, then per wall the variables of its load, and the `fix print` of [`LOADS`] with
/// the particle–particle contact count and the energies (a timing deck: the fixes without
/// `contacts`, and gravity).
fn wall_section(
    case: &Case,
    layout: &Layout,
    purpose: Purpose,
) -> std::result::Result<String, Unsupported> {
    let mut d = String::new();
    let mut fields: Vec<String> = Vec::new();
    for (k, w) in case.walls.iter().enumerate() {
        out!(
            d,
            "# wall {k}: {} (material {})",
            comment(&w.name),
            comment(&case.materials[w.material as usize].name)
        );
        if w.removal_step(case.dt) == Some(0) {
            out!(
                d,
                "#   removed at the run's start (remove_at = 0): not in the deck, its loads read 0"
            );
            fields.extend(std::iter::repeat_n("0".to_string(), 9));
            continue;
        }
        fields.extend(wall_fixes(&mut d, case, layout, k, w, purpose)?);
    }
    lig::gravity(&mut d, case);
    if purpose == Purpose::Timing {
        out!(d, "");
        return Ok(d);
    }
    out!(
        d,
        "# wall loads (force on the wall, torque about the origin, the origin), the number of"
    );
    out!(
        d,
        "# particle-particle contacts and the energies, every {} steps into {LOADS}",
        layout.series_every
    );
    lig::series_variables(&mut d, case);
    // LAMMPS' fix print also writes at the run's setup (step 0); the reader drops that row, as
    // LIGGGHTS writes none.
    out!(
        d,
        "fix loads all print {} \"${{l_step}}{}{} ${{n_pp}} $(v_e_kin:%.17g) $(v_e_rot:%.17g) $(v_e_pot:%.17g)\" file {LOADS} screen no title \"# step, per wall fx fy fz tx ty tz rx ry rz, particle contacts, kinetic, rotational, potential energy\"",
        layout.series_every,
        if fields.is_empty() { "" } else { " " },
        fields.join(" ")
    );
    out!(d, "");
    Ok(d)
}

/// Wall `k`'s fixes (per particle type and surface: one `fix wall/gran`, or a drum's
/// `wall/gran/region` per region) and the variables of its load; its nine fields of the
/// [`LOADS`] line (a timing deck: the fixes alone, without `contacts`).
fn wall_fixes(
    d: &mut String,
    case: &Case,
    layout: &Layout,
    k: usize,
    w: &WallBody,
    purpose: Purpose,
) -> std::result::Result<Vec<String>, Unsupported> {
    let mut fields = Vec::new();
    let surfaces = match &w.geometry {
        WallGeometry::Exact { parts, .. } => exact_regions(d, k, w, parts),
        _ => vec![(
            "wall/gran".to_string(),
            wall_style(w).expect("refusals leave only walls LAMMPS writes"),
        )],
    };
    let origin = lig::torque_point(w);
    let mut sums = Vec::new();
    for (t, &m) in layout.type_material.iter().enumerate() {
        let Some(p) = case.pairs.wall(m, w.material) else {
            continue;
        };
        derivation(d, &format!("type {} against it", t + 1), p);
        for (j, (fix, style)) in surfaces.iter().enumerate() {
            let id = if surfaces.len() == 1 {
                format!("w{k}_{}", t + 1)
            } else {
                format!("w{k}_{j}_{}", t + 1)
            };
            let coefficients = coefficients(case, p)?;
            if purpose == Purpose::Timing {
                out!(
                    d,
                    "fix {id} t{} {fix} granular {coefficients} {style}",
                    t + 1
                );
                continue;
            }
            // contacts: per particle 1 if touching, the force on it (2-4), its nearest point
            // on the wall (5-7) and its radius (8).
            out!(
                d,
                "fix {id} t{} {fix} granular {coefficients} {style} contacts",
                t + 1
            );
            d.push_str(&load_lines(&id, case.file.contact.wall_lever(), &origin));
            sums.push(id);
        }
    }
    if purpose == Purpose::Timing {
        return Ok(fields);
    }
    // The force on the wall is minus the sum of its forces on the particles; the torques
    // are already of −f.
    for i in 1..=6 {
        let terms: Vec<String> = sums.iter().map(|id| format!("c_{id}_sum[{i}]")).collect();
        let sum = if terms.is_empty() {
            "0".to_string()
        } else {
            terms.join("+")
        };
        let sign = if i <= 3 { "-" } else { "" };
        out!(d, "variable L{k}_{i} equal {sign}({sum})");
        fields.push(format!("$(v_L{k}_{i}:%.17g)"));
    }
    // The torque point as the reader takes it (0 written as LIGGGHTS' deck writes it).
    fields.extend(
        origin
            .iter()
            .map(|&x| if x == 0.0 { "0".to_string() } else { num(x) }),
    );
    Ok(fields)
}

/// The regions of a wall of exact surfaces (`surfaces = "exact"`), one per surface, in the
/// order of its parts; the fix style and the `region` argument of each.
///
/// - A mill's drum turns with its regions (`rotate`, at the angle ω·time about its axis through
///   its centre): the shell the inside of an infinite `cylinder`, each lifter the outside of
///   one, each end wall a `plane` whose normal points into the drum. LAMMPS takes a turning
///   region's surface as at rest in the evaluation before the first step
///   (`Region::set_velocity` gives ω = 0 at step 0), native as turning: the two agree from the
///   first step on (docs/engines.md, "Region walls that turn").
/// - A bin's side wall is the inside of a `cylinder` from the floor to its height with both ends
///   open; its floor the lateral surface of a `cone` from the orifice's rim (at the floor) to the
///   wall's radius, [`FLOOR_RISE`] higher, both ends open: a region keeps its own edges, so the
///   rim is an edge as native's (docs/engines.md, "Region walls at edges").
fn exact_regions(
    d: &mut String,
    k: usize,
    w: &WallBody,
    parts: &[Surface],
) -> Vec<(String, String)> {
    let turn = match &w.motion {
        WallMotion::Rotate {
            origin,
            axis,
            omega,
        } => {
            out!(d, "variable w{k}_theta equal {}*time", num(*omega));
            format!(" rotate v_w{k}_theta {} {}", xyz(origin), xyz(axis))
        }
        _ => String::new(),
    };
    let mut out = Vec::new();
    for (j, part) in parts.iter().enumerate() {
        let id = format!("w{k}_r{j}");
        out!(d, "region {id} {}{turn}", region_shape(part));
        out.push(("wall/gran/region".to_string(), format!("region {id}")));
    }
    out
}

/// A vector as three full-precision numbers.
fn xyz(v: &Vec3) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

/// How far a bin's floor rises from the orifice's rim to the wall in its `cone` region, m: a
/// cone needs a height, and 1e-15 m tilts the floor by about 1e-13 rad, which moves a contact's
/// overlap by 1e-15 m (1e-10 of the hopper's 1e-5 m overlaps).
pub const FLOOR_RISE: f64 = 1e-15;

/// The region of one exact surface (the refusals leave only axis-aligned ones).
fn region_shape(part: &Surface) -> String {
    let along = |axis: &Vec3| axis_index(axis).expect("refusals leave only axis-aligned surfaces");
    let across = |a: usize, p: &Vec3| {
        let o: Vec<usize> = (0..3).filter(|&j| j != a).collect();
        format!("{} {}", num(p[o[0]]), num(p[o[1]]))
    };
    let name = |a: usize| ["x", "y", "z"][a];
    match part {
        Surface::Cylinder {
            point,
            axis,
            radius,
            inner,
        } => {
            let a = along(axis);
            format!(
                "cylinder {} {} {} INF INF side {}",
                name(a),
                across(a, point),
                num(*radius),
                if *inner { "in" } else { "out" }
            )
        }
        Surface::Plane { point, normal } => format!("plane {} {} side in", xyz(point), xyz(normal)),
        Surface::Band {
            point,
            axis,
            radius,
            height,
        } => {
            let a = along(axis);
            format!(
                "cylinder {} {} {} {} {} side in open 1 open 2",
                name(a),
                across(a, point),
                num(*radius),
                num(point[a]),
                num(point[a] + height)
            )
        }
        Surface::Annulus {
            point,
            normal,
            inner,
            outer,
        } => {
            let a = along(normal);
            format!(
                "cone {} {} {} {} {} {} side out open 1 open 2",
                name(a),
                across(a, point),
                num(*inner),
                num(*outer),
                num(point[a]),
                num(point[a] + FLOOR_RISE)
            )
        }
    }
}

/// The per-atom variables and the compute that give one wall fix's load: with s the
/// particle's nearest point on the wall (columns 5–7 of `contacts`, r in column 8) and
/// d = |s − x| = r − δ, the contact point at the case's wall lever arm c_i from the centre,
/// where native takes a wall's torque (src/engine/native/wall_contacts.rs), is
/// c = x + k (s − x) with k = c_i/d: (r + d)/(2d) for r − δ/2, r/d for r. τ = c × (−f). The
/// compute `ID_sum` holds Σf (1–3) and Στ (4–6). A particle not touching has f = 0 and s = 0:
/// the 1e-300 keeps its d from 0. The torque is about `origin` (c less it, where it is not 0).
fn load_lines(id: &str, lever: LeverArm, origin: &Vec3) -> String {
    let mut d = String::new();
    let xyz = ["x", "y", "z"];
    let s = |j: usize| format!("f_{id}[{}]", j + 5);
    let f = |j: usize| format!("f_{id}[{}]", j + 2);
    out!(
        d,
        "variable {id}_d atom sqrt(({}-x)^2+({}-y)^2+({}-z)^2)+1e-300",
        s(0),
        s(1),
        s(2)
    );
    // The radius from column 8 (LAMMPS' atom-style variables have no `radius`).
    match lever {
        LeverArm::OverlapMidpoint | LeverArm::MidpointTorque => {
            out!(d, "variable {id}_k atom (f_{id}[8]+v_{id}_d)/(2*v_{id}_d)");
        }
        LeverArm::Radius => {
            out!(d, "variable {id}_k atom f_{id}[8]/v_{id}_d");
        }
    }
    for (j, x) in xyz.iter().enumerate() {
        let less = if origin[j] == 0.0 {
            String::new()
        } else {
            format!("-({})", num(origin[j]))
        };
        out!(
            d,
            "variable {id}_c{x} atom {x}+v_{id}_k*({}-{x}){less}",
            s(j)
        );
    }
    for (j, (a, b)) in [(1, 2), (2, 0), (0, 1)].into_iter().enumerate() {
        out!(
            d,
            "variable {id}_t{} atom -(v_{id}_c{}*{}-v_{id}_c{}*{})",
            xyz[j],
            xyz[a],
            f(b),
            xyz[b],
            f(a)
        );
    }
    out!(
        d,
        "compute {id}_sum all reduce sum {} {} {} v_{id}_tx v_{id}_ty v_{id}_tz",
        f(0),
        f(1),
        f(2)
    );
    d
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec3;

    #[test]
    fn the_tsuji_coefficient_gives_natives_damping() {
        for e in [0.2, 0.5, 0.7, 0.9, 0.99] {
            let ep = tsuji_coefficient(e).unwrap();
            let want = 5f64.sqrt() * hertz_beta(e).abs();
            // e′ is found to its last bit; α's slope (up to 40 × α near e = 1) magnifies that.
            assert!((tsuji_alpha(ep) - want).abs() <= 1e-13 * want, "{e}");
        }
        // docs/engines.md "LAMMPS": e = 0.5 → e′ ≈ 0.36665; α spans 1.2728 (e′ = 0) to 3e-4
        // (e′ = 1), so native's damping is reachable for about 0.114 < e < 0.9996.
        assert!((tsuji_coefficient(0.5).unwrap() - 0.36665).abs() < 5e-6);
        assert!((tsuji_alpha(1.0) - 3e-4).abs() < 1e-9);
        assert!(tsuji_coefficient(0.12).is_some() && tsuji_coefficient(0.999).is_some());
        assert!(tsuji_coefficient(0.1).is_none());
        assert!(tsuji_coefficient(0.9999).is_none());
    }

    #[test]
    fn fixed_axis_planes_and_the_z_drum_are_wall_styles() {
        let plane = |normal: Vec3| {
            WallBody::new(
                "p".into(),
                0,
                WallGeometry::Plane {
                    point: Vec3::new(0.0, 0.0, 0.25),
                    normal,
                },
                WallMotion::Fixed,
            )
        };
        assert_eq!(
            wall_style(&plane(Vec3::z())).as_deref(),
            Some("zplane 2.5e-1 NULL")
        );
        assert_eq!(
            wall_style(&plane(-Vec3::z())).as_deref(),
            Some("zplane NULL 2.5e-1")
        );
        assert_eq!(wall_style(&plane(Vec3::new(0.6, 0.0, 0.8))), None);
    }

    #[test]
    fn the_timing_deck_is_the_full_decks_physics_without_its_outputs() {
        use crate::engine::liggghts::deck::tests::{physics, text, walled_case};
        // LAMMPS' contact rules, and a drum about the z axis beside the floor.
        let rules = "coulomb_limit = \"total_less_dashpot\"\nlever_arm = \"midpoint_torque\"\nwall_lever_arm = \"radius\"";
        let drum = "[[wall]]\nname = \"drum\"\nmaterial = \"steel\"\nshape = { type = \"cylinder\", point = [0.0, 0.0, 0.0], axis = [0.0, 0.0, 1.0], radius = 0.05, side = \"inner\" }";
        let case = walled_case(rules, drum);
        for ranks in [1, 2] {
            let full = generate_for(&case, ranks, Purpose::Full).unwrap();
            let timing = generate_for(&case, ranks, Purpose::Timing).unwrap();
            let (f, t) = (text(&full.files), text(&timing.files));
            for output in [
                " contacts\n",
                "fix loads all print",
                "dump d_probes",
                "dump d_all",
                "compute ",
                "variable ",
            ] {
                assert!(f.contains(output), "{output} not in the full deck");
                assert!(!t.contains(output), "{output} in the timing deck:\n{t}");
            }
            // `contacts` (the per-particle wall force and nearest point, for the loads) is the
            // full deck's only output option on a physics line.
            let full_physics: Vec<String> = physics(&f)
                .into_iter()
                .map(|l| {
                    l.strip_suffix(" contacts")
                        .map_or(l.clone(), str::to_string)
                })
                .collect();
            let mut tp = physics(&t);
            assert_eq!(tp.pop().as_deref(), Some("run 0"), "{t}");
            assert_eq!(tp, full_physics);
            assert!(tp.iter().any(|l| l.contains("wall/gran granular hooke")));
            assert!(tp.iter().any(|l| l.ends_with("zcylinder 5e-2")), "{tp:?}");
            assert_eq!(timing.files[1..], full.files[1..]);
            assert!(t.rfind("dump d_final").unwrap() > t.rfind("run 100").unwrap());
            assert!(t.contains("thermo 10\n") && f.contains("thermo 10\n"));
        }
    }
}
