//! The case's materials and pair parameters in YADE 2023.02's terms: one YADE material per
//! "slot" (a case material used by particles, or by walls; [`Layout`]), and the per-pair values
//! YADE takes through `MatchMaker`s (material ids → value). Each law's translation returns the
//! materials' data for `case.json`, the derivation of every number for the script's header and
//! the caveats.
//!
//! Linear law (`ViscElMat`). `Ip2_ViscElMat_ViscElMat_ViscElPhys` combines the two materials of a
//! contact in series, k = k₁k₂/(k₁+k₂) (the same for cn, ks, cs), while the case gives per-pair
//! values: [`solve_series`] finds, for each of k_n, k_t, η_n, η_t separately, the compliances
//! c = 1/x of the slots so that c_a + c_b = 1/x_ab for every pair that can touch — a pair of two
//! equal slots gets 2× the pair value each; a slot that meets an already fixed one gets the rest,
//! 1/(1/x_ab − 1/x_other); a pair of two free slots is split equally (2× each). A case whose pairs
//! cannot all be met with positive values is refused, with the reason (e.g. a wall pair stiffer
//! than twice the particles' own pair: a series combination is below its softer part).
//!
//! Hertz law (`FrictMat` + `Ip2_FrictMat_FrictMat_MindlinPhys` + `Law2_ScGeom_MindlinPhys_Mindlin`,
//! yade `pkg/dem/HertzMindlin.cpp`). YADE's E* is the standard one, so particle slots keep the
//! case's E and ν. Against a facet YADE's contact radius is 2r/3, native's (and LIGGGHTS') r: each
//! wall slot gets the E (and ν) that restore native's kno = 4/3 E*√r and kso = 8G*√r
//! ([`cv::yade_wall_compliance`], [`cv::yade_wall_poisson`]); a wall too stiff for that (more than
//! 4.45× the particles' E/(1−ν²)), or one wall material that would need different values for two
//! particle materials, is refused. Damping per pair, β_n = β_s = −√(5/6)β, reproduces LIGGGHTS'
//! γ_n ([`cv::yade_mindlin_damping`]); where YADE's mean-G shear rule cannot give native's G*
//! (two different particle materials), a caveat says by how much the shear stiffness differs.
//!
//! Friction (both laws): YADE's material rule tan(min(φ₁, φ₂)) cannot express every table (e.g.
//! glass–glass 0.4 and glass–steel 0.5), so the angle atan(μ) is given per pair through Ip2's
//! `frictAngle` MatchMaker; each material's own `frictionAngle` (the largest atan(μ) of its pairs)
//! is only a fallback no touching pair uses, and YADE's default 0.5 rad is never used.

use serde_json::{json, Value};

use super::script::{num, Layout};
use crate::case::{Case, LawKind, PairParams};
use crate::error::{Error, Result};
use crate::physics::contact::{HertzParams, LinearParams};
use crate::physics::conversions as cv;

/// Two material slots that can touch (`b` the wall slot of a particle–wall pair), with the case's
/// resolved parameters and a label for messages.
pub struct SlotPair<'a> {
    /// First slot (a particle slot).
    pub a: usize,
    /// Second slot.
    pub b: usize,
    /// The case's parameters of the pair.
    pub params: &'a PairParams,
    /// "glass–steel (wall)".
    pub label: String,
}

/// The materials of a case in YADE's terms.
pub struct Translation {
    /// Per slot, the data the script's law branch reads.
    pub materials: Vec<Value>,
    /// `[slot a, slot b, friction angle]` per pair.
    pub friction: Vec<Value>,
    /// `[slot a, slot b, β_n]` per pair (Hertz; empty for the linear law).
    pub damping: Vec<Value>,
    /// The script header's lines on the contact law (formulas, every derived number).
    pub lines: Vec<String>,
    /// Where the comparison needs care.
    pub caveats: Vec<String>,
}

fn refuse(case: &Case, what: String) -> Error {
    crate::engine::external::Unsupported::new(super::CAPABILITIES.engine, "interaction", &what)
        .into_error(case)
}

/// Translates the materials of `case` for the slot pairs that can touch.
pub fn translate(case: &Case, layout: &Layout, pairs: &[SlotPair]) -> Result<Translation> {
    let (friction, phi) = friction(layout, pairs);
    let mut t = match case.law {
        LawKind::Linear => linear(case, layout, pairs, &phi)?,
        LawKind::Hertz => hertz(case, layout, pairs, &phi)?,
    };
    t.friction = friction;
    Ok(t)
}

/// Per-pair friction angles atan(μ), and each slot's fallback angle.
fn friction(layout: &Layout, pairs: &[SlotPair]) -> (Vec<Value>, Vec<f64>) {
    let mut phi = vec![None::<f64>; layout.slot_material.len()];
    for p in pairs {
        let f = p.params.mu.atan();
        for s in [p.a, p.b] {
            phi[s] = Some(phi[s].map_or(f, |x: f64| x.max(f)));
        }
    }
    let list = pairs
        .iter()
        .map(|p| json!([p.a, p.b, p.params.mu.atan()]))
        .collect();
    (list, phi.into_iter().map(|f| f.unwrap_or(0.0)).collect())
}

fn slot_title(case: &Case, layout: &Layout, slot: usize) -> String {
    format!(
        "material {slot}: case material {} ({})",
        case.materials[layout.slot_material[slot] as usize].name,
        if layout.slot_is_wall[slot] {
            "walls"
        } else {
            "particles"
        }
    )
}

fn pair_title(p: &SlotPair) -> String {
    format!(
        "pair {} (materials {} and {}): mu = {}, friction angle atan(mu) = {} rad",
        p.label,
        p.a,
        p.b,
        num(p.params.mu),
        num(p.params.mu.atan())
    )
}

fn fallback_line(phi: f64) -> String {
    format!(
        "    frictionAngle = {} rad = the largest atan(mu) of this material's pairs (only the MatchMaker's fallback)",
        num(phi)
    )
}

/// One of the four linear quantities, for [`solve_series`].
struct Quantity {
    key: &'static str,
    unit: &'static str,
    get: fn(&LinearParams) -> f64,
}

const QUANTITIES: [Quantity; 4] = [
    Quantity {
        key: "kn",
        unit: "N/m",
        get: |p| p.k_n,
    },
    Quantity {
        key: "ks",
        unit: "N/m",
        get: |p| p.k_t,
    },
    Quantity {
        key: "cn",
        unit: "N·s/m",
        get: |p| p.eta_n,
    },
    Quantity {
        key: "cs",
        unit: "N·s/m",
        get: |p| p.eta_t,
    },
];

/// Per-slot values x_s with x_a x_b/(x_a + x_b) = target for every (a, b, target, label), and
/// each value's derivation. A zero target needs zero on both sides (YADE gives 0 for a zero
/// operand, checked on 2023.02). Errors: the reason no positive solution was found.
pub fn solve_series(
    nslots: usize,
    pairs: &[(usize, usize, f64, String)],
    unit: &str,
) -> std::result::Result<Vec<(f64, String)>, String> {
    let mut x: Vec<Option<(f64, String)>> = vec![None; nslots];
    if pairs.iter().any(|p| p.2 == 0.0) {
        if pairs.iter().all(|p| p.2 == 0.0) {
            return Ok((0..nslots)
                .map(|_| (0.0, "0 (every pair's value is 0)".to_string()))
                .collect());
        }
        return Err(
            "some pairs have a zero value and others not: a series combination cannot give both"
                .into(),
        );
    }
    // Pairs of a slot with itself fix it first.
    for (a, b, t, l) in pairs {
        if a == b && x[*a].is_none() {
            x[*a] = Some((
                2.0 * t,
                format!(
                    "2 × {} {unit} (series of two equal values gives the pair {l})",
                    num(*t)
                ),
            ));
        }
    }
    loop {
        if series_pass(pairs, &mut x, unit)? {
            continue;
        }
        // A pair of two free slots: split equally, then propagate again.
        match pairs
            .iter()
            .find(|(a, b, _, _)| x[*a].is_none() && x[*b].is_none())
        {
            Some((a, b, t, l)) => {
                for s in [*a, *b] {
                    x[s] = Some((
                        2.0 * t,
                        format!(
                            "2 × {} {unit} (pair {l} split equally between its two materials)",
                            num(*t)
                        ),
                    ));
                }
            }
            None => break,
        }
    }
    check_series(pairs, &x, unit)?;
    Ok(x.into_iter()
        .map(|v| v.unwrap_or((1.0, "1 (never in contact: any value)".to_string())))
        .collect())
}

/// One propagation pass of [`solve_series`]: every pair with one slot fixed fixes the other to
/// the rest of the pair's compliance. True if a slot was fixed; an error where the rest is not
/// positive.
fn series_pass(
    pairs: &[(usize, usize, f64, String)],
    x: &mut [Option<(f64, String)>],
    unit: &str,
) -> std::result::Result<bool, String> {
    let mut changed = false;
    for (a, b, t, l) in pairs {
        let (a, b) = (*a, *b);
        match (&x[a], &x[b]) {
            (Some((xa, _)), None) | (None, Some((xa, _))) => {
                let other = if x[a].is_some() { b } else { a };
                let c = 1.0 / t - 1.0 / xa;
                if c <= 0.0 {
                    return Err(format!(
                        "pair {l} needs {} {unit} but its other material already gives {} {unit} in series (only a larger pair value than half of it can be met)",
                        num(*t),
                        num(*xa)
                    ));
                }
                x[other] = Some((
                    1.0 / c,
                    format!(
                        "1/(1/{} − 1/{}) {unit} (pair {l}: {} in series with the other material's {})",
                        num(*t),
                        num(*xa),
                        num(*t),
                        num(*xa)
                    ),
                ));
                changed = true;
            }
            _ => {}
        }
    }
    Ok(changed)
}

/// Checks that the per-slot values `x` (all fixed) give every pair's target in series.
fn check_series(
    pairs: &[(usize, usize, f64, String)],
    x: &[Option<(f64, String)>],
    unit: &str,
) -> std::result::Result<(), String> {
    for (a, b, t, l) in pairs {
        let (xa, xb) = (x[*a].as_ref().unwrap().0, x[*b].as_ref().unwrap().0);
        let got = xa * xb / (xa + xb);
        if ((got - t) / t).abs() > 1e-12 {
            return Err(format!(
                "pair {l} needs {} {unit} but the per-material values give {} in series",
                num(*t),
                num(got)
            ));
        }
    }
    Ok(())
}

/// The linear law: per-slot kn, ks, cn, cs from [`solve_series`].
fn linear(case: &Case, layout: &Layout, pairs: &[SlotPair], phi: &[f64]) -> Result<Translation> {
    let ns = layout.slot_material.len();
    let mut values: Vec<Vec<(f64, String)>> = Vec::new();
    for q in &QUANTITIES {
        let list: Vec<(usize, usize, f64, String)> = pairs
            .iter()
            .map(|p| {
                let l = p.params.linear.as_ref().expect("linear law");
                (p.a, p.b, (q.get)(l), p.label.clone())
            })
            .collect();
        values.push(solve_series(ns, &list, q.unit).map_err(|m| {
            refuse(
                case,
                format!(
                    "these pair values of {} with per-material parameters: {m}",
                    q.key
                ),
            )
        })?);
    }
    let mut lines = vec![
        "Contact law: linear spring-dashpot, ViscElMat + Ip2_ViscElMat_ViscElMat_ViscElPhys +".to_string(),
        "Law2_ScGeom_ViscElPhys_Basic: F_n = kn δ + cn v_n, clipped at 0 (the case has".to_string(),
        "attraction = false); F_s += ks Δt v_s, capped at tan(φ) F_n (the spring alone, as the".to_string(),
        "case's coulomb_limit = \"spring\"), plus cs v_s while sticking.".to_string(),
        "YADE combines the two materials of a contact in series, x = x1 x2/(x1 + x2) (kn, ks, cn, cs),".to_string(),
        "per-material values solved so that every pair gets the case's value; the friction angle".to_string(),
        "is given per pair (Ip2 frictAngle = MatchMaker of material ids):".to_string(),
    ];
    for p in pairs {
        lines.push(format!("  {}", pair_title(p)));
        lines.extend(p.params.derivation.iter().map(|d| format!("      {d}")));
    }
    for (slot, &phi) in phi.iter().enumerate() {
        lines.push(format!("  {}", slot_title(case, layout, slot)));
        for (q, v) in QUANTITIES.iter().zip(&values) {
            lines.push(format!(
                "      {} = {} {} = {}",
                q.key,
                num(v[slot].0),
                q.unit,
                v[slot].1
            ));
        }
        lines.push(format!("  {}", fallback_line(phi)));
    }
    let materials = (0..ns)
        .map(|s| {
            let m = &case.materials[layout.slot_material[s] as usize];
            json!({
                "case_material": m.name, "walls": layout.slot_is_wall[s],
                "kn": values[0][s].0, "ks": values[1][s].0, "cn": values[2][s].0, "cs": values[3][s].0,
                "friction_angle": phi[s], "density": m.density,
            })
        })
        .collect();
    Ok(Translation {
        materials,
        friction: Vec::new(),
        damping: Vec::new(),
        lines,
        caveats: Vec::new(),
    })
}

/// Relative agreement for values derived along two routes (rounding only).
fn same(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * a.abs().max(b.abs())
}

/// The case's Hertz parameters of a pair (the Hertz law resolves them for every pair).
fn hertz_params(p: &SlotPair) -> HertzParams {
    p.params.hertz.expect("hertz law")
}

/// Per-slot Young's modulus and Poisson ratio for YADE's Hertz law, with each slot's derivation.
struct ElasticSlots {
    young: Vec<f64>,
    poisson: Vec<f64>,
    derivation: Vec<Vec<String>>,
}

/// The Hertz law: particle slots keep the case's E, ν; wall slots get the E, ν that restore
/// native's stiffness against a facet; β_n = β_s per pair.
fn hertz(case: &Case, layout: &Layout, pairs: &[SlotPair], phi: &[f64]) -> Result<Translation> {
    let ns = layout.slot_material.len();
    let ElasticSlots {
        young,
        poisson,
        derivation,
    } = hertz_elastic(case, layout, pairs)?;
    let mut caveats = Vec::new();
    let mut damping = Vec::new();
    let mut lines = hertz_header();
    for p in pairs {
        damping.push(hertz_pair(
            layout,
            p,
            &young,
            &poisson,
            &mut lines,
            &mut caveats,
        )?);
    }
    for (slot, &phi) in phi.iter().enumerate() {
        lines.push(format!("  {}", slot_title(case, layout, slot)));
        lines.extend(derivation[slot].iter().map(|d| format!("      {d}")));
        lines.push(format!("  {}", fallback_line(phi)));
    }
    caveats.push("Hertz tangential spring: YADE's is incremental (F_s −= ks(δ) Δu_s), native's and LIGGGHTS' total (F_t = −k_t(δ) ξ): under a tangential load with a changing overlap the forces differ: little in gross sliding, by up to +156 % in the rebound spin at 5° incidence (docs/engines.md, \"YADE's Hertz tangential spring in oblique impacts\")".to_string());
    let materials = (0..ns)
        .map(|s| {
            let m = &case.materials[layout.slot_material[s] as usize];
            json!({
                "case_material": m.name, "walls": layout.slot_is_wall[s],
                "young": young[s], "poisson": poisson[s],
                "friction_angle": phi[s], "density": m.density,
            })
        })
        .collect();
    Ok(Translation {
        materials,
        friction: Vec::new(),
        damping,
        lines,
        caveats,
    })
}

/// Every slot's E and ν for the Hertz law: particle slots keep the case material's, each wall
/// slot gets those [`hertz_wall`] solves.
fn hertz_elastic(case: &Case, layout: &Layout, pairs: &[SlotPair]) -> Result<ElasticSlots> {
    let ns = layout.slot_material.len();
    let elastic = |s: usize| -> (f64, f64) {
        let m = &case.materials[layout.slot_material[s] as usize];
        // Case loading requires both for the Hertz law.
        (
            m.youngs_modulus.unwrap_or(f64::NAN),
            m.poisson_ratio.unwrap_or(f64::NAN),
        )
    };
    // The case's values, kept by particle slots; wall slots are solved below.
    let (mut young, mut poisson): (Vec<f64>, Vec<f64>) = (0..ns).map(elastic).unzip();
    let mut derivation: Vec<Vec<String>> = vec![Vec::new(); ns];
    for s in (0..ns).filter(|&s| !layout.slot_is_wall[s]) {
        derivation[s].push(format!(
            "young = {} Pa, poisson = {} (the case material's: YADE's E* is the standard one)",
            num(young[s]),
            num(poisson[s])
        ));
    }
    for w in (0..ns).filter(|&s| layout.slot_is_wall[s]) {
        hertz_wall(case, pairs, w, &mut young, &mut poisson, &mut derivation[w])?;
    }
    Ok(ElasticSlots {
        young,
        poisson,
        derivation,
    })
}

/// Wall slot `w`'s E and ν (in `young`, `poisson`) that give, against a facet (YADE's contact
/// radius 2r/3), native's kno and, where one ν can, kso for every pair of the wall material;
/// the derivation lines go to `derivation`. A wall material no pair uses keeps the case's.
fn hertz_wall(
    case: &Case,
    pairs: &[SlotPair],
    w: usize,
    young: &mut [f64],
    poisson: &mut [f64],
    derivation: &mut Vec<String>,
) -> Result<()> {
    let rho = cv::YADE_FACET_RADIUS_RATIO;
    let mine: Vec<&SlotPair> = pairs.iter().filter(|p| p.b == w).collect();
    let (e_case, nu_case) = (young[w], poisson[w]);
    let Some(first) = mine.first() else {
        return Ok(());
    };
    let c = wall_compliance(case, &mine, young, poisson)?;
    let nus: Vec<f64> = mine
        .iter()
        .map(|p| cv::yade_wall_poisson(young[p.a], poisson[p.a], hertz_params(p).g_star, c, rho))
        .collect();
    let nu = nus[0];
    let shear_ok = nus.iter().all(|x| same(*x, nu)) && nu > -1.0 && nu < 1.0;
    poisson[w] = if shear_ok { nu } else { nu_case };
    young[w] = (1.0 - poisson[w] * poisson[w]) / c;
    derivation.push(format!(
        "young = (1 − poisson²)/c_w = {} Pa ({} × the case material's E = {} Pa), c_w = √(2/3)/E* − (1 − ν_p²)/E_p = {} 1/Pa (conversions::yade_wall_compliance) from native's E* = {} Pa of pair {} and the particle's E_p = {} Pa, ν_p = {}: YADE's facet contact radius 2r/3 then gives native's kno = 4/3 E*√r (R* = r)",
        num(young[w]),
        num(young[w] / e_case),
        num(e_case),
        num(c),
        num(hertz_params(first).e_star),
        first.label,
        num(young[first.a]),
        num(poisson[first.a])
    ));
    derivation.push(if shear_ok {
        format!(
            "poisson = {} (the case's {}) solved so that YADE's kso = 4√(2r/3) Ḡ/(2 − ν̄) equals native's 8G*√r, G* = {} Pa (conversions::yade_wall_poisson)",
            num(poisson[w]),
            num(nu_case),
            num(hertz_params(first).g_star)
        )
    } else {
        format!(
            "poisson = {} (the case's: no Poisson ratio in (−1, 1) gives native's shear stiffness for every pair of this wall material)",
            num(poisson[w])
        )
    });
    Ok(())
}

/// The wall compliance (1−ν²)/E that every pair of one wall material (`mine`, not empty) asks
/// for; refused where two pairs ask for different ones or the one asked for is not positive.
fn wall_compliance(case: &Case, mine: &[&SlotPair], young: &[f64], poisson: &[f64]) -> Result<f64> {
    let rho = cv::YADE_FACET_RADIUS_RATIO;
    let first = mine[0];
    // The compliance each particle material asks for; one wall material can give only one.
    let need: Vec<f64> = mine
        .iter()
        .map(|p| {
            let (e_p, nu_p) = (young[p.a], poisson[p.a]);
            cv::yade_wall_compliance(e_p, nu_p, hertz_params(p).e_star, rho)
        })
        .collect();
    let c = need[0];
    if let Some((p, _)) = mine.iter().zip(&need).find(|(_, x)| !same(**x, c)) {
        return Err(refuse(
            case,
            format!(
                "the Hertz stiffness of pairs {} and {} with one wall material: against a facet YADE's contact radius is 2r/3 instead of r, and the wall modulus that compensates it depends on the particle material's E/(1−ν²), which differ for these two (a wall material can meet only particle materials of one E/(1−ν²) in YADE)",
                first.label, p.label
            ),
        ));
    }
    if c <= 0.0 {
        let (e_p, nu_p) = (young[first.a], poisson[first.a]);
        return Err(refuse(
            case,
            format!(
                "pair {}'s Hertz stiffness against a facet: YADE's contact radius there is 2r/3 instead of native's r, compensated by the wall material's modulus only while the wall is less than 1/(√(3/2) − 1) = 4.45× as stiff as the particle in E/(1−ν²); here native's E* = {} Pa against the particle's E/(1−ν²) = {} Pa would need a wall compliance (1−ν²)/E = {} 1/Pa ≤ 0 (give the wall a modulus at most 4.4× the particle's, or leave YADE out of this comparison)",
                first.label,
                num(hertz_params(first).e_star),
                num(e_p / (1.0 - nu_p * nu_p)),
                num(c)
            ),
        ));
    }
    Ok(c)
}

/// The script header's opening lines on YADE's Hertz–Mindlin law and how native's maps onto it.
fn hertz_header() -> Vec<String> {
    vec![
        "Contact law: Hertz–Mindlin, FrictMat + Ip2_FrictMat_FrictMat_MindlinPhys +".to_string(),
        "Law2_ScGeom_MindlinPhys_Mindlin (yade pkg/dem/HertzMindlin.cpp): F_n = kno δ^1.5 − cn v_n, clipped".to_string(),
        "at 0 (the case has attraction = false), kno = 4/3 E* √R, E* = Ea Eb/((1−νa²)Eb + (1−νb²)Ea),".to_string(),
        "R = Da Db/(Da + Db) (two spheres: their radii, R* as native's; a facet: Da = 2r, Db = r, R = 2r/3,".to_string(),
        "native's R* = r: the wall materials' E below compensate); cn = 2 βn √(m̄ kn), kn = 3/2 kno √δ = 2E*√(Rδ).".to_string(),
        "F_s incremental, F_s −= ks Δu_s, ks = kso √δ, kso = 4√R Ḡ/(2 − ν̄) (mean G and ν), capped at".to_string(),
        "tan(φ) |F_n| (the spring alone, as the case's coulomb_limit = \"spring\"), plus cs v_s while".to_string(),
        "sticking, cs = 2 βs √(m̄ ks). Native (LIGGGHTS' model hertz): γ_n = −2√(5/6) β √(S_n m*),".to_string(),
        "S_n = 2E*√(R*δ), β = ln e/√(ln²e + π²): βn = βs = −√(5/6) β per pair (Ip2 betan, betas =".to_string(),
        "MatchMakers of material ids; friction angles likewise through frictAngle):".to_string(),
    ]
}

/// One pair under the Hertz law: its `[a, b, β_n]` damping entry, its header lines, and a caveat
/// where YADE's shear stiffness differs from native's. Errors if the translated materials do not
/// give native's normal stiffness (a bug in the translation).
fn hertz_pair(
    layout: &Layout,
    p: &SlotPair,
    young: &[f64],
    poisson: &[f64],
    lines: &mut Vec<String>,
    caveats: &mut Vec<String>,
) -> Result<Value> {
    let rho = cv::YADE_FACET_RADIUS_RATIO;
    let h = hertz_params(p);
    let beta_n = cv::yade_mindlin_damping(h.beta);
    let damping = json!([p.a, p.b, beta_n]);
    let r = if layout.slot_is_wall[p.b] { rho } else { 1.0 };
    let (ea, na, eb, nb) = (young[p.a], poisson[p.a], young[p.b], poisson[p.b]);
    // Coefficients per √R* (native's R* = 1): YADE's radius is ρ R* against a facet.
    let kno = cv::yade_mindlin_kno(ea, na, eb, nb, r);
    let kso = cv::yade_mindlin_kso(ea, na, eb, nb, r);
    let (kno_n, kso_n) = (4.0 / 3.0 * h.e_star, 8.0 * h.g_star);
    if !same(kno, kno_n) {
        return Err(Error::Run(format!(
            "YADE script: pair {}: the YADE materials give kno/√R* = {} Pa, native {} Pa (a bug in the translation)",
            p.label,
            num(kno),
            num(kno_n)
        )));
    }
    lines.push(format!("  {}", pair_title(p)));
    lines.extend(p.params.derivation.iter().map(|d| format!("      {d}")));
    lines.push(format!(
        "      betan = betas = −√(5/6) β = {} (conversions::yade_mindlin_damping, β = {})",
        num(beta_n),
        num(h.beta)
    ));
    lines.push(format!(
        "      kno/√R* = {} Pa = native's 4/3 E*; kso/√R* = {} Pa, native's 8G* = {} Pa",
        num(kno),
        num(kso),
        num(kso_n)
    ));
    if !same(kso, kso_n) {
        caveats.push(format!(
            "pair {}: YADE's Mindlin shear stiffness (mean G and ν of the two materials) is {} × native's 8G*√(R*δ): tangential forces differ",
            p.label,
            num(kso / kso_n)
        ));
    }
    Ok(damping)
}
