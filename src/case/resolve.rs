//! Turns the case's interactions (native parameters or physical targets) into the law's
//! parameters for every pair of materials that can touch, particle–particle and particle–wall
//! separately (their reduced masses differ). All formulas are in `physics::conversions`.
//!
//! Mixing rule: none is implied. Every pair that can touch must be given as an `[[interaction]]`;
//! E* and G* of the Hertz law combine the two materials' E and ν (Hertz; LIGGGHTS `Yeff`, `Geff`).

use super::check::{material_index, Ctx};
use super::schema::{CaseFile, Interaction, LawKind};
use super::{InitialSphere, MaterialModel};
use crate::error::Result;
use crate::geometry::walls::WallBody;
use crate::physics::contact::{HertzParams, LinearParams};
use crate::physics::conversions as cv;

/// The resolved parameters of one material pair in one kind of contact.
#[derive(Clone, Debug, PartialEq)]
pub struct PairParams {
    /// Coulomb friction coefficient.
    pub mu: f64,
    /// Linear law parameters (when the law is linear).
    pub linear: Option<LinearParams>,
    /// Hertz law parameters (when the law is Hertz).
    pub hertz: Option<HertzParams>,
    /// The target restitution, when one was given.
    pub restitution: Option<f64>,
    /// The reduced mass used to convert targets, kg (for the reader of a deck).
    pub reference_mass: Option<f64>,
    /// How each number was derived, one line each (written beside it in generated decks).
    pub derivation: Vec<String>,
}

/// Parameters for every pair of materials: `particle[a·n + b]` for two particles, `wall[a·n + w]`
/// for a particle of material a against a wall of material w.
#[derive(Clone, Debug, PartialEq)]
pub struct PairTable {
    /// Number of materials.
    pub n: usize,
    /// Particle–particle pairs (symmetric).
    pub particle: Vec<Option<PairParams>>,
    /// Particle–wall pairs (particle material first).
    pub wall: Vec<Option<PairParams>>,
}

impl PairTable {
    /// Particle–particle parameters of materials a and b.
    pub fn particle(&self, a: u32, b: u32) -> Option<&PairParams> {
        self.particle[a as usize * self.n + b as usize].as_ref()
    }
    /// Parameters of a particle of material a against a wall of material w.
    pub fn wall(&self, a: u32, w: u32) -> Option<&PairParams> {
        self.wall[a as usize * self.n + w as usize].as_ref()
    }
}

/// Builds the table and checks that every pair that can touch has an interaction.
pub fn pair_table(
    ctx: &Ctx,
    f: &CaseFile,
    materials: &[MaterialModel],
    spheres: &[InitialSphere],
    walls: &[WallBody],
) -> Result<PairTable> {
    let n = materials.len();
    let given = interaction_index(ctx, f, materials)?;
    let (particle_radius, wall_used) = materials_in_contact(n, spheres, walls);
    let mut table = PairTable {
        n,
        particle: vec![None; n * n],
        wall: vec![None; n * n],
    };
    for a in 0..n {
        if particle_radius[a].is_empty() {
            continue;
        }
        for b in 0..n {
            // A material meets itself only when it has two particles.
            let pp = particle_radius[b].len() > usize::from(a == b);
            let pw = wall_used[b];
            if !pp && !pw {
                continue;
            }
            let Some(k) = given[a * n + b] else {
                return Err(ctx.err(
                    "interaction",
                    format!(
                        "no [[interaction]] for materials {:?} and {:?}, which can touch",
                        materials[a].name, materials[b].name
                    ),
                ));
            };
            let it = &f.interactions[k];
            let key = format!("interaction[{k}]");
            if pp {
                let m_a = reference_mass(ctx, &key, it, &materials[a], &particle_radius[a])?;
                let m_b = reference_mass(ctx, &key, it, &materials[b], &particle_radius[b])?;
                let m_eff = match (m_a, m_b) {
                    (Some(x), Some(y)) => Some(cv::reduced_mass(x, Some(y))),
                    _ => None,
                };
                table.particle[a * n + b] = Some(params(
                    ctx,
                    &key,
                    f.contact.law,
                    it,
                    &materials[a],
                    &materials[b],
                    m_eff,
                )?);
            }
            if pw {
                let m_a = reference_mass(ctx, &key, it, &materials[a], &particle_radius[a])?;
                table.wall[a * n + b] = Some(params(
                    ctx,
                    &key,
                    f.contact.law,
                    it,
                    &materials[a],
                    &materials[b],
                    m_a,
                )?);
            }
        }
    }
    Ok(table)
}

/// Which interaction gives each material pair, `given[a·n + b]` (symmetric), after checking
/// every interaction's values and that no pair is given twice.
fn interaction_index(
    ctx: &Ctx,
    f: &CaseFile,
    materials: &[MaterialModel],
) -> Result<Vec<Option<usize>>> {
    let n = materials.len();
    let mut given: Vec<Option<usize>> = vec![None; n * n];
    for (k, it) in f.interactions.iter().enumerate() {
        check_values(ctx, &format!("interaction[{k}]"), it)?;
        let a = material_index(
            ctx,
            &format!("interaction[{k}].materials[0]"),
            materials,
            &it.materials[0],
        )?;
        let b = material_index(
            ctx,
            &format!("interaction[{k}].materials[1]"),
            materials,
            &it.materials[1],
        )?;
        let (a, b) = (a as usize, b as usize);
        if let Some(prev) = given[a * n + b] {
            return Err(ctx.err(
                format!("interaction[{k}].materials"),
                format!(
                    "the pair {:?} is already given by interaction[{prev}]",
                    it.materials
                ),
            ));
        }
        given[a * n + b] = Some(k);
        given[b * n + a] = Some(k);
    }
    Ok(given)
}

/// Which materials particles and walls use: the radii of each material's particles, and
/// whether some wall is of each material.
fn materials_in_contact(
    n: usize,
    spheres: &[InitialSphere],
    walls: &[WallBody],
) -> (Vec<Vec<f64>>, Vec<bool>) {
    let mut particle_radius: Vec<Vec<f64>> = vec![Vec::new(); n];
    for s in spheres {
        particle_radius[s.material as usize].push(s.radius);
    }
    let mut wall_used = vec![false; n];
    for w in walls {
        wall_used[w.material as usize] = true;
    }
    (particle_radius, wall_used)
}

/// The mass used to turn targets into parameters: the particles' own when the material is
/// monodisperse, else that of `reference_radius`. `None` when no target needs it.
fn reference_mass(
    ctx: &Ctx,
    key: &str,
    it: &Interaction,
    m: &MaterialModel,
    radii: &[f64],
) -> Result<Option<f64>> {
    if let Some(r) = it.reference_radius {
        ctx.positive(&format!("{key}.reference_radius"), r)?;
        return Ok(Some(cv::sphere_mass(m.density, r)));
    }
    let lo = radii.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = radii.iter().cloned().fold(0.0, f64::max);
    if radii.is_empty() {
        return Ok(None);
    }
    if hi - lo <= 1e-12 * hi {
        Ok(Some(cv::sphere_mass(m.density, hi)))
    } else {
        Ok(None)
    }
}

/// The range of each value of an interaction; returns the friction coefficient. Run on every
/// interaction, also on one no pair uses, so that no value in the file goes unchecked.
fn check_values(ctx: &Ctx, key: &str, it: &Interaction) -> Result<f64> {
    let k = |s: &str| format!("{key}.{s}");
    let mu = ctx.non_negative(&k("friction"), it.friction)?;
    if let Some(e) = it.restitution {
        ctx.finite(&k("restitution"), e)?;
        if !(e > 0.0 && e <= 1.0) {
            return Err(ctx.err(k("restitution"), format!("must lie in (0, 1], got {e}")));
        }
    }
    for (name, v) in [
        ("kn", it.kn),
        ("kt", it.kt),
        ("kt_ratio", it.kt_ratio),
        ("collision_time", it.collision_time),
        ("reference_radius", it.reference_radius),
    ] {
        if let Some(v) = v {
            ctx.positive(&k(name), v)?;
        }
    }
    for (name, v) in [("damping_n", it.damping_n), ("damping_t", it.damping_t)] {
        if let Some(v) = v {
            ctx.non_negative(&k(name), v)?;
        }
    }
    Ok(mu)
}

/// The law's parameters of one pair from its interaction (`key`), for the case's law; `m_eff`
/// is the pair's reduced mass when the particles give one.
fn params(
    ctx: &Ctx,
    key: &str,
    law: LawKind,
    it: &Interaction,
    ma: &MaterialModel,
    mb: &MaterialModel,
    m_eff: Option<f64>,
) -> Result<PairParams> {
    let mu = check_values(ctx, key, it)?;
    match law {
        LawKind::Linear => linear_params(ctx, key, it, mu, m_eff),
        LawKind::Hertz => hertz_params(ctx, key, it, mu, ma, mb, m_eff),
    }
}

/// The pair's reduced mass, which converting `what` needs; an error when the particles are
/// polydisperse and no reference_radius gives one.
fn need_mass(ctx: &Ctx, key: &str, m_eff: Option<f64>, what: &str) -> Result<f64> {
    m_eff.ok_or_else(|| {
        ctx.err(
            format!("{key}.reference_radius"),
            format!(
                "{what} needs the pair's reduced mass, but the particles are polydisperse: \
                 give reference_radius"
            ),
        )
    })
}

/// The linear law's spring-dashpot parameters: each stiffness and dashpot given, or derived
/// from the targets (collision time, restitution) with a line in the derivation.
fn linear_params(
    ctx: &Ctx,
    key: &str,
    it: &Interaction,
    mu: f64,
    m_eff: Option<f64>,
) -> Result<PairParams> {
    let k = |s: &str| format!("{key}.{s}");
    let mut derivation = Vec::new();
    let k_n = normal_stiffness(ctx, key, it, m_eff, &mut derivation)?;
    let k_t = match (it.kt, it.kt_ratio) {
        (Some(kt), None) => kt,
        (None, r) => {
            let r = r.unwrap_or(2.0 / 7.0);
            derivation.push(format!("k_t = {r:.10} k_n = {:.10e} N/m", r * k_n));
            r * k_n
        }
        (Some(_), Some(_)) => return Err(ctx.err(k("kt"), "give kt or kt_ratio, not both")),
    };
    let eta_n = normal_dashpot(ctx, key, it, m_eff, k_n, &mut derivation)?;
    let eta_t = match it.damping_t {
        Some(d) => d,
        None => {
            // The same damping ratio as the normal dashpot: η_t = η_n √(k_t/k_n).
            let eta = eta_n * (k_t / k_n).sqrt();
            derivation.push(format!(
                "η_t = η_n √(k_t/k_n) = {eta:.10e} N·s/m (same damping ratio as normal)"
            ));
            eta
        }
    };
    Ok(PairParams {
        mu,
        linear: Some(LinearParams {
            k_n,
            k_t,
            eta_n,
            eta_t,
        }),
        hertz: None,
        restitution: it.restitution,
        reference_mass: m_eff,
        derivation,
    })
}

/// The linear law's normal stiffness: kn, or from the collision time and restitution.
fn normal_stiffness(
    ctx: &Ctx,
    key: &str,
    it: &Interaction,
    m_eff: Option<f64>,
    derivation: &mut Vec<String>,
) -> Result<f64> {
    let k = |s: &str| format!("{key}.{s}");
    Ok(match (it.kn, it.collision_time) {
        (Some(kn), None) => kn,
        (None, Some(tc)) => {
            let e = it.restitution.ok_or_else(|| {
                ctx.err(k("restitution"), "collision_time needs restitution as well")
            })?;
            let m = need_mass(ctx, key, m_eff, "collision_time")?;
            let kn = cv::stiffness_from_collision_time(m, tc, e);
            derivation.push(format!(
                "k_n = m*(π² + ln²e)/t_c² = {kn:.10e} N/m from t_c = {tc:e} s, e = {e}, m* = {m:.10e} kg"
            ));
            kn
        }
        (Some(_), Some(_)) => return Err(ctx.err(k("kn"), "give kn or collision_time, not both")),
        (None, None) => {
            return Err(ctx.err(
                k("kn"),
                "missing: the linear law needs kn or collision_time",
            ))
        }
    })
}

/// The linear law's normal dashpot: damping_n, or from the restitution (none at e = 1).
fn normal_dashpot(
    ctx: &Ctx,
    key: &str,
    it: &Interaction,
    m_eff: Option<f64>,
    k_n: f64,
    derivation: &mut Vec<String>,
) -> Result<f64> {
    let k = |s: &str| format!("{key}.{s}");
    Ok(match (it.damping_n, it.restitution) {
        (Some(d), None) => d,
        (None, Some(1.0)) => {
            // No dissipation whatever the mass: polydisperse sets need no reference.
            derivation.push("η_n = 0 from e = 1".to_string());
            0.0
        }
        (None, Some(e)) => {
            let m = need_mass(ctx, key, m_eff, "restitution")?;
            let z = cv::damping_ratio_from_restitution(e);
            let eta = cv::dashpot_from_damping_ratio(z, m, k_n);
            derivation.push(format!(
                "η_n = 2ζ√(m* k_n) = {eta:.10e} N·s/m, ζ = −ln e/√(π²+ln²e) = {z:.10} from e = {e}, m* = {m:.10e} kg"
            ));
            eta
        }
        (Some(_), Some(_)) => {
            return Err(ctx.err(k("damping_n"), "give damping_n or restitution, not both"))
        }
        (None, None) => {
            return Err(ctx.err(
                k("damping_n"),
                "missing: the linear law needs damping_n (N·s/m) or restitution",
            ))
        }
    })
}

/// The Hertz law's parameters: E* and G* from the two materials, β from the restitution; the
/// linear law's keys are refused.
fn hertz_params(
    ctx: &Ctx,
    key: &str,
    it: &Interaction,
    mu: f64,
    ma: &MaterialModel,
    mb: &MaterialModel,
    m_eff: Option<f64>,
) -> Result<PairParams> {
    let k = |s: &str| format!("{key}.{s}");
    let mut derivation = Vec::new();
    for (name, v) in [
        ("kn", it.kn.is_some()),
        ("kt", it.kt.is_some()),
        ("kt_ratio", it.kt_ratio.is_some()),
        ("damping_n", it.damping_n.is_some()),
        ("damping_t", it.damping_t.is_some()),
        ("collision_time", it.collision_time.is_some()),
    ] {
        if v {
            return Err(ctx.err(
                k(name),
                "not used by the hertz law (it takes E and ν from the materials and restitution here)",
            ));
        }
    }
    let e = it
        .restitution
        .ok_or_else(|| ctx.err(k("restitution"), "missing: the hertz law needs restitution"))?;
    let (e1, n1) = (
        ma.youngs_modulus.unwrap_or(0.0),
        ma.poisson_ratio.unwrap_or(0.0),
    );
    let (e2, n2) = (
        mb.youngs_modulus.unwrap_or(0.0),
        mb.poisson_ratio.unwrap_or(0.0),
    );
    let e_star = cv::effective_modulus(e1, n1, e2, n2);
    let g_star = cv::effective_shear_modulus(e1, n1, e2, n2);
    let beta = cv::hertz_beta(e);
    derivation.push(format!(
        "E* = 1/((1−ν₁²)/E₁ + (1−ν₂²)/E₂) = {e_star:.10e} Pa; G* = {g_star:.10e} Pa; β = ln e/√(ln²e+π²) = {beta:.10} from e = {e}"
    ));
    Ok(PairParams {
        mu,
        linear: None,
        hertz: Some(HertzParams {
            e_star,
            g_star,
            beta,
        }),
        restitution: Some(e),
        reference_mass: m_eff,
        derivation,
    })
}
