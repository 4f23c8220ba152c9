//! Direct translation (`demx calibrate --from-targets`): from physical targets — restitution,
//! collision time or stiffness, or Young's modulus and Poisson's ratio, friction — to the contact
//! law's parameters for every pair of materials, native and as LIGGGHTS lines, YADE material
//! definitions and LAMMPS lines, with the time-step limit.
//!
//! The targets are what a normal impact must show in the engines, with the file's clipping
//! choice: the rebound e = −v′_n/v_n and the overlap's duration t_c, both as `metrics::impact`
//! measures them. So the inversion uses the law's impact as the engines integrate it
//! (`physics::conversions`):
//!
//! - linear: ζ from e ([`cv::linear_damping_ratio_for`]: −ln e/√(π² + ln² e), or the inverse of
//!   the clipped closed form), then k_n = m* ω₀² with ω₀ t_c from [`cv::linear_impact`] (π/√(1−ζ²)
//!   unclipped; clipped, the force's zero plus the free flight out of the overlap), or k_n as
//!   given; η_n = 2ζ√(m* k_n); k_t = kt_ratio k_n (default 2/7) and η_t with the normal damping
//!   ratio, as a case's defaults. m* is the representative particles' reduced mass (m against a wall).
//! - Hertz: E*, G* from the materials' E, ν; the `coefficientRestitution` e_in whose LIGGGHTS
//!   damping β(e_in) gives the rebound e ([`cv::hertz_restitution_input`]; unclipped it differs
//!   from e by a few 1e-4, clipped it is lower: 0.5 gives 0.550); t_c from [`cv::hertz_impact`]
//!   at the pair's impact speed.
//!
//! These native parameters become one case holding every material (two spheres of each particle
//! material, a plane of each wall material), resolved by `case::resolve` like any case, and that
//! case goes through the engines' own translations: the LIGGGHTS deck writer's contact section
//! ([`deck::contact_section`]) and the YADE script's materials ([`yade::materials::translate`],
//! its series combination and facet wall-radius correction). Where YADE's per-material values
//! cannot give every pair of the table at once (the series rule over-determines the cross pairs;
//! a Hertz wall meeting particles of different E/(1−ν²); a wall over 4.45× stiffer than the
//! particle on a facet), the reason is reported and each pair gets its own two-material set,
//! the one `--confirm` runs.

pub mod confirm;
pub mod output;
pub mod targets;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use crate::case::{Case, LawKind, PairParams};
use crate::engine::liggghts::deck;
use crate::engine::yade;
use crate::error::{Error, Result};
use crate::physics::conversions as cv;
pub use targets::{Pair, Targets};

/// What the translation fed a pair's case, beyond the targets.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Inputs {
    /// Linear law.
    Linear {
        /// Damping ratio ζ.
        zeta: f64,
        /// Normal stiffness, N/m.
        k_n: f64,
        /// Normal dashpot, N·s/m.
        eta_n: f64,
        /// k_t / k_n.
        kt_ratio: f64,
    },
    /// Hertz law: LIGGGHTS' `coefficientRestitution`.
    Hertz {
        /// e_in.
        e_in: f64,
    },
}

/// What a normal impact gives, predicted from the translated parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Prediction {
    /// Rebound e = −v′_n/v_n.
    pub restitution: f64,
    /// Duration of the overlap, s.
    pub contact_time: f64,
}

/// One material set in YADE's terms (a [`yade::materials::Translation`] with its slot names).
#[derive(Clone, Debug)]
pub struct YadeSet {
    /// Per slot, "glass" or "plate (wall)".
    pub names: Vec<String>,
    /// The engine's translation.
    pub data: Value,
    /// Derivations (the script header's lines).
    pub lines: Vec<String>,
    /// Caveats.
    pub caveats: Vec<String>,
}

/// One translated pair.
#[derive(Clone, Debug)]
pub struct PairResult {
    /// The pair's entry.
    pub pair: Pair,
    /// "glass–steel" or "glass–plate (wall)".
    pub label: String,
    /// Reduced mass at the representative radii, kg.
    pub m_eff: f64,
    /// Effective radius R*, m (r against a wall).
    pub r_eff: f64,
    /// What the case was given.
    pub inputs: Inputs,
    /// The resolved native parameters.
    pub native: PairParams,
    /// Predicted impact at the representative radii.
    pub predicted: Prediction,
    /// At the smallest and largest radii (both partners), when a material has a range.
    pub range: Option<[Prediction; 2]>,
    /// The LIGGGHTS atom types of the pair in [`LawResult::liggghts`].
    pub liggghts_types: (usize, usize),
    /// This pair alone in YADE (the set `--confirm` runs), or why YADE cannot.
    pub yade: std::result::Result<YadeSet, String>,
    /// The pair's normal-impact case (TOML), as `--confirm` runs it.
    pub impact_case: String,
    /// A Hertz wall pair: the wall material's (E, ν, whether the shear stiffness is native's
    /// too) if the wall is a YADE `utils.wall` (contact radius r/2) instead of a facet, or why
    /// none can restore native's normal stiffness.
    pub yade_utils_wall: Option<std::result::Result<(f64, f64, bool), String>>,
}

/// YADE's `utils.wall` gives a Hertz contact the radius r/2 (`Ig2_Wall_Sphere_ScGeom`: both
/// radii r; [`cv::YADE_FACET_RADIUS_RATIO`]'s note).
const YADE_UTILS_WALL_RADIUS_RATIO: f64 = 0.5;

/// The wall material (E, ν) that makes a YADE `utils.wall` give native's Hertz stiffness
/// (kno = 4/3 E*√r, kso = 8G*√r) to particles of material `a`: the compliance and Poisson solve
/// of `conversions` at the radius ratio 1/2 (the facet's is in the YADE writer).
fn utils_wall(
    t: &Targets,
    p: &Pair,
    native: &PairParams,
) -> std::result::Result<(f64, f64, bool), String> {
    let h = native.hertz.expect("a Hertz pair");
    let m = &t.materials[p.a];
    let (e_p, nu_p) = (
        m.youngs_modulus.unwrap_or(f64::NAN),
        m.poisson_ratio.unwrap_or(f64::NAN),
    );
    let rho = YADE_UTILS_WALL_RADIUS_RATIO;
    let c = cv::yade_wall_compliance(e_p, nu_p, h.e_star, rho);
    if c <= 0.0 {
        return Err(format!(
            "as a utils.wall (contact radius r/2) the wall would need a compliance (1−ν²)/E = {c:.4e} 1/Pa ≤ 0: it is more than 1/(√2 − 1) = 2.41× as stiff as the particle in E/(1−ν²); use a facet"
        ));
    }
    let nu = cv::yade_wall_poisson(e_p, nu_p, h.g_star, c, rho);
    // As the facet translation does: where no ν in (−1, 1) also restores the shear stiffness,
    // the wall keeps its own ν and only the normal stiffness is exact.
    let (nu, shear) = if nu > -1.0 && nu < 1.0 {
        (nu, true)
    } else {
        (t.materials[p.b].poisson_ratio.unwrap_or(f64::NAN), false)
    };
    Ok(((1.0 - nu * nu) / c, nu, shear))
}

/// The time-step limit of one law.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Timestep {
    /// The shortest contact time (smallest radii), s.
    pub collision_time: f64,
    /// The pair that gives it.
    pub controlling: String,
    /// demx's limit, t_c/10 (a larger step is refused by a case).
    pub dt_max: f64,
    /// The step for a 1e-3 restitution, t_c/1000 (docs/verification.md §2).
    pub dt_accurate: f64,
    /// Hertz: the smallest Rayleigh time, s, and its material.
    pub rayleigh: Option<(f64, String)>,
}

/// One law's translation.
#[derive(Clone, Debug)]
pub struct LawResult {
    /// The law.
    pub law: LawKind,
    /// Every pair.
    pub pairs: Vec<PairResult>,
    /// LIGGGHTS' atom types: (material, walls?) per type.
    pub liggghts_types: Vec<(String, bool)>,
    /// The LIGGGHTS lines (`fix property/global …`, `pair_style gran …`, `pair_coeff * *`).
    pub liggghts: String,
    /// The `wall/gran` model and its keywords (after `primitive …` / `mesh …`).
    pub liggghts_wall: String,
    /// Every material in one YADE set, or why YADE cannot give all the pairs at once.
    pub yade: std::result::Result<YadeSet, String>,
    /// The LAMMPS lines (`pair_style granular`, `pair_coeff`, the `wall/gran` keywords per wall
    /// material), or why LAMMPS cannot give a pair.
    pub lammps: std::result::Result<String, String>,
    /// The time-step limit.
    pub timestep: Timestep,
}

/// The whole translation.
#[derive(Clone, Debug)]
pub struct Translation {
    /// The checked targets.
    pub targets: Targets,
    /// One per law, in the file's order.
    pub laws: Vec<LawResult>,
}

/// Full precision in generated text (reads back as the same f64).
fn num(x: f64) -> String {
    format!("{x:e}")
}

/// Reads a targets file and translates it.
pub fn translate_file(path: &Path) -> Result<Translation> {
    translate(Targets::load(path)?)
}

/// Translates checked targets for every law they name.
pub fn translate(targets: Targets) -> Result<Translation> {
    let laws = targets
        .file
        .laws
        .iter()
        .map(|&law| translate_law(&targets, law))
        .collect::<Result<Vec<_>>>()?;
    Ok(Translation { targets, laws })
}

fn mass(t: &Targets, m: usize, r: f64) -> f64 {
    cv::sphere_mass(t.materials[m].density, r)
}

/// m* and R* of a pair for particle radii (r_a, r_b).
fn reduced(t: &Targets, p: &Pair, r_a: f64, r_b: f64) -> (f64, f64) {
    let m_a = mass(t, p.a, r_a);
    if p.wall {
        (m_a, r_a)
    } else {
        (
            cv::reduced_mass(m_a, Some(mass(t, p.b, r_b))),
            r_a * r_b / (r_a + r_b),
        )
    }
}

/// The native inputs of one pair from its targets.
fn inputs(t: &Targets, law: LawKind, p: &Pair) -> Result<Inputs> {
    let clipped = t.clipped();
    let e = p.target.restitution;
    let bad = |m: String| Error::input(&t.path, format!("{}.restitution", p.key), m);
    match law {
        LawKind::Linear => {
            let (m_eff, _) = reduced(t, p, t.materials[p.a].radius, t.materials[p.b].radius);
            let zeta = cv::linear_damping_ratio_for(e, clipped).ok_or_else(|| {
                bad(format!(
                    "{e} is below what the clipped linear law can give (ζ → 1 rebounds at {:.4})",
                    cv::linear_impact(1.0 - 1e-9, true).0
                ))
            })?;
            let k_n = match (p.target.collision_time, p.target.kn) {
                (Some(tc), _) => {
                    let (_, tau) = cv::linear_impact(zeta, clipped);
                    m_eff * (tau / tc).powi(2)
                }
                (None, Some(kn)) => kn,
                (None, None) => unreachable!("checked: collision_time or kn"),
            };
            Ok(Inputs::Linear {
                zeta,
                k_n,
                eta_n: cv::dashpot_from_damping_ratio(zeta, m_eff, k_n),
                kt_ratio: p.target.kt_ratio.unwrap_or(2.0 / 7.0),
            })
        }
        LawKind::Hertz => {
            let e_in = cv::hertz_restitution_input(e, clipped)
                .ok_or_else(|| bad(format!("{e} is below what the Hertz law can give")))?;
            // LIGGGHTS' model hertz takes 0.05 < e ≤ 1 (docs/verification.md §3).
            if e_in <= 0.05 {
                return Err(bad(format!(
                    "{e} needs LIGGGHTS' coefficientRestitution {e_in:.6}, below the 0.05 its model hertz accepts{}",
                    if clipped { " (the clipped law rebounds higher than its input)" } else { "" }
                )));
            }
            Ok(Inputs::Hertz { e_in })
        }
    }
}

fn law_name(law: LawKind) -> &'static str {
    match law {
        LawKind::Linear => "linear",
        LawKind::Hertz => "hertz",
    }
}

/// The `[simulation]`, `[contact]` and `[[material]]` tables of a generated case, for the given
/// materials (all when `used` is None).
fn case_head(
    t: &Targets,
    law: LawKind,
    name: &str,
    dt: f64,
    duration: f64,
    used: &[usize],
) -> String {
    let mut s = String::new();
    let _ = write!(
        s,
        "version = 1\nname = \"{name}\"\ndescription = \"generated by demx calibrate --from-targets from {}\"\n\n\
         [simulation]\nduration = {}\ndt = {}\n\n\
         [contact]\nlaw = \"{}\"\nattraction = {}\ncoulomb_limit = \"spring\"\nlever_arm = \"overlap_midpoint\"\n",
        t.file.name,
        num(duration),
        num(dt),
        law_name(law),
        t.file.attraction
    );
    for &m in used {
        let mat = &t.materials[m];
        // A wall's density is never used (walls have infinite mass); a case requires one.
        let density = if mat.wall { 1000.0 } else { mat.density };
        let _ = write!(
            s,
            "\n[[material]]\nname = \"{}\"\ndensity = {}\n",
            mat.name,
            num(density)
        );
        if law == LawKind::Hertz {
            let (e, nu) = (
                mat.youngs_modulus.unwrap_or(f64::NAN),
                mat.poisson_ratio.unwrap_or(f64::NAN),
            );
            let _ = write!(
                s,
                "youngs_modulus = {}\npoisson_ratio = {}\n",
                num(e),
                num(nu)
            );
        }
    }
    s
}

/// The `[[interaction]]` of a pair with its native inputs.
fn interaction(t: &Targets, p: &Pair, i: &Inputs) -> String {
    let mut s = format!(
        "\n[[interaction]]\nmaterials = [\"{}\", \"{}\"]\nfriction = {}\n",
        t.materials[p.a].name,
        t.materials[p.b].name,
        num(p.target.friction)
    );
    match i {
        Inputs::Linear {
            k_n,
            eta_n,
            kt_ratio,
            ..
        } => {
            let _ = write!(
                s,
                "kn = {}\ndamping_n = {}\nkt_ratio = {}\n",
                num(*k_n),
                num(*eta_n),
                num(*kt_ratio)
            );
        }
        Inputs::Hertz { e_in } => {
            let _ = writeln!(s, "restitution = {}", num(*e_in));
        }
    }
    s
}

/// The case holding every material: two spheres of each particle material side by side and a
/// plane of each wall material under them (never run; resolved and translated only).
fn full_case(t: &Targets, law: LawKind, inputs: &[Inputs]) -> Result<Case> {
    let all: Vec<usize> = (0..t.materials.len()).collect();
    let mut s = case_head(
        t,
        law,
        &format!("{}_{}", t.file.name, law_name(law)),
        1e-12,
        1e-12,
        &all,
    );
    for (p, i) in t.pairs.iter().zip(inputs) {
        s.push_str(&interaction(t, p, i));
    }
    let rmax = t.materials.iter().map(|m| m.radius).fold(0.0, f64::max);
    let mut id = 1;
    for (k, m) in t.materials.iter().enumerate().filter(|(_, m)| !m.wall) {
        let _ = write!(
            s,
            "\n[[particles]]\nkind = \"list\"\nmaterial = \"{}\"\nspheres = [",
            m.name
        );
        for j in 0..2 {
            let x = (4 * k + 2 * j) as f64 * 2.0 * rmax;
            let _ = write!(
                s,
                "{}{{ id = {id}, radius = {}, position = [{}, 0.0, {}] }}",
                if j == 0 { "" } else { ", " },
                num(m.radius),
                num(x),
                num(4.0 * rmax)
            );
            id += 1;
        }
        s.push_str("]\n");
    }
    for (k, m) in t.materials.iter().filter(|m| m.wall).enumerate() {
        let _ = write!(
            s,
            "\n[[wall]]\nname = \"wall_{k}\"\nmaterial = \"{}\"\nshape = {{ type = \"plane\", point = [0.0, 0.0, {}], normal = [0.0, 0.0, 1.0] }}\n",
            m.name,
            num(-(k as f64) * rmax)
        );
    }
    s.push_str("\n[output]\nvtk = false\nhdf5 = false\n");
    Case::from_str(&generated_path(t, law, "all"), &s)
}

/// Where a generated case says it comes from (it names errors; nothing is read from there).
fn generated_path(t: &Targets, law: LawKind, what: &str) -> PathBuf {
    let mut p = t.path.clone().into_os_string();
    p.push(format!(" (generated {} case: {what})", law_name(law)));
    PathBuf::from(p)
}

/// A pair's normal-impact case: sphere on plane, or head-on spheres at ±v/2, starting a
/// twentieth of the contact time apart, Δt = t_c/2000 (docs/verification.md §2: a 1e-3 restitution
/// needs Δt ≤ t_c/1000), run until half a contact time after the separation.
pub fn impact_case_text(t: &Targets, law: LawKind, k: usize, i: &Inputs, t_c: f64) -> String {
    let p = &t.pairs[k];
    let v = p.speed;
    let gap = 0.05 * v * t_c;
    let used: Vec<usize> = if p.a == p.b {
        vec![p.a]
    } else {
        vec![p.a, p.b]
    };
    let name = format!("confirm_{}_{k}", law_name(law));
    let mut s = case_head(t, law, &name, t_c / 2000.0, gap / v + 1.6 * t_c, &used);
    s.push_str(&interaction(t, p, i));
    let (a, b) = (&t.materials[p.a], &t.materials[p.b]);
    if p.wall {
        let _ = write!(
            s,
            "\n[[particles]]\nkind = \"list\"\nmaterial = \"{}\"\nspheres = [{{ id = 1, radius = {}, position = [0.0, 0.0, {}], velocity = [0.0, 0.0, {}] }}]\n\n\
             [[wall]]\nname = \"floor\"\nmaterial = \"{}\"\nshape = {{ type = \"plane\", point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 1.0] }}\n\n\
             [output]\nvtk = false\nhdf5 = false\n\n[analysis]\nkind = \"impact\"\nparticle = 1\nwall = \"floor\"\n",
            a.name,
            num(a.radius),
            num(a.radius + gap),
            num(-v),
            b.name
        );
    } else {
        let sphere = |id: u32, m: &targets::Material, x: f64, vx: f64| {
            format!(
                "\n[[particles]]\nkind = \"list\"\nmaterial = \"{}\"\nspheres = [{{ id = {id}, radius = {}, position = [{}, 0.0, 0.0], velocity = [{}, 0.0, 0.0] }}]\n",
                m.name,
                num(m.radius),
                num(x),
                num(vx)
            )
        };
        s.push_str(&sphere(1, a, 0.0, 0.5 * v));
        s.push_str(&sphere(2, b, a.radius + b.radius + gap, -0.5 * v));
        s.push_str("\n[output]\nvtk = false\nhdf5 = false\n\n[analysis]\nkind = \"impact\"\nparticle = 1\nother = 2\n");
    }
    s
}

/// The predicted impact of a pair's resolved parameters at particle radii (r_a, r_b).
fn predict(t: &Targets, p: &Pair, native: &PairParams, r_a: f64, r_b: f64) -> Prediction {
    let (m_eff, r_eff) = reduced(t, p, r_a, r_b);
    let clipped = t.clipped();
    if let Some(l) = native.linear {
        let zeta = cv::damping_ratio_from_dashpot(l.eta_n, m_eff, l.k_n);
        let (e, tau) = cv::linear_impact(zeta, clipped);
        Prediction {
            restitution: e,
            contact_time: tau / (l.k_n / m_eff).sqrt(),
        }
    } else {
        let h = native.hertz.expect("a pair has linear or Hertz parameters");
        let (e, tau) = cv::hertz_impact(h.beta, clipped);
        Prediction {
            restitution: e,
            contact_time: tau * cv::hertz_time_scale(m_eff, r_eff, h.e_star, p.speed),
        }
    }
}

/// A case's materials in YADE's terms, or the reason YADE refuses them.
fn yade_set(case: &Case) -> std::result::Result<YadeSet, String> {
    let layout = yade::script::Layout::of(case);
    let pairs = yade::script::slot_pairs(case, &layout);
    let tr = yade::materials::translate(case, &layout, &pairs).map_err(|e| match e {
        Error::Input { message, .. } => message,
        e => e.to_string(),
    })?;
    let names = layout
        .slot_material
        .iter()
        .zip(&layout.slot_is_wall)
        .map(|(&m, &w)| {
            let n = case.materials[m as usize].name.clone();
            if w {
                format!("{n} (wall)")
            } else {
                n
            }
        })
        .collect();
    Ok(YadeSet {
        names,
        data: json!({
            "law": law_name(case.law),
            "materials": tr.materials,
            "friction": tr.friction,
            "damping": tr.damping,
        }),
        lines: tr.lines,
        caveats: tr.caveats,
    })
}

fn translate_law(t: &Targets, law: LawKind) -> Result<LawResult> {
    let ins = t
        .pairs
        .iter()
        .map(|p| inputs(t, law, p))
        .collect::<Result<Vec<_>>>()?;
    let case = full_case(t, law, &ins)?;
    let layout = deck::Layout::of(&case);
    let section = deck::contact_section(&case, &layout)?;
    let mut pairs = Vec::new();
    for (k, (p, i)) in t.pairs.iter().zip(&ins).enumerate() {
        pairs.push(pair_result(t, law, &case, &layout, k, p, i));
    }
    let yade = if t.clipped() {
        yade_set(&case)
    } else {
        Err(
            "YADE always clips the normal force at zero (the targets have attraction = true)"
                .into(),
        )
    };
    let lammps = crate::engine::lammps::deck::parameters(&case).map_err(|u| u.to_string());
    Ok(LawResult {
        law,
        lammps,
        liggghts_types: layout
            .type_material
            .iter()
            .zip(&layout.type_is_wall)
            .map(|(&m, &w)| (case.materials[m as usize].name.clone(), w))
            .collect(),
        liggghts: section.text,
        liggghts_wall: format!("{} ... {}", section.model, section.opts),
        timestep: timestep(t, law, &pairs),
        pairs,
        yade,
    })
}

/// One pair of the law's case: its native parameters, the impact they predict (and over the
/// radius range), its impact case, and its LIGGGHTS types and YADE set.
fn pair_result(
    t: &Targets,
    law: LawKind,
    case: &Case,
    layout: &deck::Layout,
    k: usize,
    p: &Pair,
    i: &Inputs,
) -> PairResult {
    let index = |m: usize| {
        case.materials
            .iter()
            .position(|x| x.name == t.materials[m].name)
            .expect("every material is in the case") as u32
    };
    let (a, b) = (index(p.a), index(p.b));
    let native = if p.wall {
        case.pairs.wall(a, b)
    } else {
        case.pairs.particle(a, b)
    }
    .expect("every pair was given")
    .clone();
    let (ma, mb) = (&t.materials[p.a], &t.materials[p.b]);
    let predicted = predict(t, p, &native, ma.radius, mb.radius);
    let range = (ma.radius_range[0] < ma.radius_range[1]
        || (!p.wall && mb.radius_range[0] < mb.radius_range[1]))
        .then(|| [0, 1].map(|j| predict(t, p, &native, ma.radius_range[j], mb.radius_range[j])));
    let (m_eff, r_eff) = reduced(t, p, ma.radius, mb.radius);
    let impact_case = impact_case_text(t, law, k, i, predicted.contact_time);
    let yade_utils_wall = (law == LawKind::Hertz && p.wall).then(|| utils_wall(t, p, &native));
    let yade = Case::from_str(&generated_path(t, law, &format!("pair {k}")), &impact_case)
        .map_err(|e| e.to_string())
        .and_then(|c| {
            if t.clipped() {
                yade_set(&c)
            } else {
                Err("YADE always clips the normal force at zero (the targets have attraction = true)".into())
            }
        });
    PairResult {
        label: t.label(p),
        pair: p.clone(),
        m_eff,
        r_eff,
        inputs: *i,
        native,
        predicted,
        range,
        liggghts_types: (
            layout.particle_type(a),
            if p.wall {
                layout.wall_type(b)
            } else {
                layout.particle_type(b)
            },
        ),
        yade,
        impact_case,
        yade_utils_wall,
    }
}

/// The shortest contact (both partners at their smallest radius) and, for Hertz, the Rayleigh
/// time of the smallest particle of each material ([`cv::rayleigh_time`]).
fn timestep(t: &Targets, law: LawKind, pairs: &[PairResult]) -> Timestep {
    let mut best = (f64::INFINITY, String::new());
    for r in pairs {
        let (ma, mb) = (&t.materials[r.pair.a], &t.materials[r.pair.b]);
        let tc = predict(
            t,
            &r.pair,
            &r.native,
            ma.radius_range[0],
            mb.radius_range[0],
        )
        .contact_time;
        if tc < best.0 {
            best = (tc, r.label.clone());
        }
    }
    let rayleigh = (law == LawKind::Hertz)
        .then(|| {
            t.materials
                .iter()
                .filter(|m| !m.wall)
                .map(|m| {
                    let tr = cv::rayleigh_time(
                        m.radius_range[0],
                        m.density,
                        m.youngs_modulus.unwrap_or(f64::NAN),
                        m.poisson_ratio.unwrap_or(f64::NAN),
                    );
                    (tr, m.name.clone())
                })
                .min_by(|a, b| a.0.total_cmp(&b.0))
        })
        .flatten();
    Timestep {
        collision_time: best.0,
        controlling: best.1,
        dt_max: crate::case::timestep::MAX_DT_FRACTION * best.0,
        dt_accurate: best.0 / 1000.0,
        rayleigh,
    }
}
