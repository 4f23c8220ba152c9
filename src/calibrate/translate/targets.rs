//! The targets file of `demx calibrate --from-targets`: versioned TOML, SI units, unknown keys
//! rejected, every value checked with an error that names the file, the key and the problem (as
//! the case reader does, with its [`Ctx`]).
//!
//! ```toml
//! version = 1
//! name = "seed_materials"
//! laws = ["linear", "hertz"]
//! attraction = false          # false: normal force clipped at zero (LIGGGHTS limitForce on; YADE)
//! impact_speed = 1.0          # m/s: the Hertz contact time and the confirmation impacts
//!
//! [[material]]                # particles
//! name = "polystyrene"
//! density = 1042.0
//! radius = 4.5e-3             # the targets hold at this radius
//! radius_range = [4.0e-3, 5.0e-3]   # optional: what the spread does to e, t_c and the step
//! youngs_modulus = 3.4e9      # Hertz
//! poisson_ratio = 0.34
//!
//! [[wall_material]]           # optional: materials of walls (infinite mass)
//! name = "steel_plate"
//! youngs_modulus = 2.1e11
//! poisson_ratio = 0.29
//!
//! [[pair]]                    # every pair that can touch: all particle pairs, every particle–wall
//! materials = ["polystyrene", "steel_plate"]
//! restitution = 0.8           # the rebound the engines must give (with the file's clipping)
//! friction = 0.4
//! collision_time = 1.0e-4     # linear: the overlap's duration (or kn, N/m)
//! ```
//!
//! Mixing: none is implied (as in a case): every pair that can touch is given.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::case::check::{check_name, Ctx};
use crate::case::LawKind;
use crate::error::Result;

/// The targets-file format this build reads.
pub const TARGETS_VERSION: u32 = 1;

/// A whole targets file, as written.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetsFile {
    /// Format version; must equal [`TARGETS_VERSION`].
    pub version: u32,
    /// Letters, digits, `-`, `_`, `.` (names the output folder).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// The laws to translate for: `linear`, `hertz` or both.
    pub laws: Vec<LawKind>,
    /// Whether the normal force may turn attractive at the end of a contact (`false`: clipped,
    /// the only choice YADE has).
    pub attraction: bool,
    /// Normal impact speed, m/s, for the Hertz contact time and the confirmation runs.
    pub impact_speed: f64,
    /// Particle materials.
    #[serde(rename = "material")]
    pub materials: Vec<TargetMaterial>,
    /// Wall materials.
    #[serde(rename = "wall_material", default)]
    pub wall_materials: Vec<WallMaterial>,
    /// Per-pair targets.
    #[serde(rename = "pair")]
    pub pairs: Vec<PairTarget>,
}

/// A particle material.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetMaterial {
    /// Name.
    pub name: String,
    /// Density, kg/m³.
    pub density: f64,
    /// Representative radius, m: the targets hold for particles of this radius.
    pub radius: f64,
    /// The smallest and largest radius, m (optional).
    pub radius_range: Option<[f64; 2]>,
    /// Young's modulus, Pa (Hertz).
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio (Hertz).
    pub poisson_ratio: Option<f64>,
}

/// A wall material (walls have infinite mass, so no density).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallMaterial {
    /// Name.
    pub name: String,
    /// Young's modulus, Pa (Hertz).
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio (Hertz).
    pub poisson_ratio: Option<f64>,
}

/// The targets of one pair of materials.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairTarget {
    /// Two particle materials, or a particle material and a wall material.
    pub materials: [String; 2],
    /// The normal restitution the impact must give, in (0, 1].
    pub restitution: f64,
    /// Coulomb friction coefficient μ.
    pub friction: f64,
    /// Linear law: the duration of the overlap in a normal impact, s (or `kn`).
    pub collision_time: Option<f64>,
    /// Linear law: the normal stiffness, N/m (or `collision_time`).
    pub kn: Option<f64>,
    /// Linear law: k_t/k_n (default 2/7, as in a case).
    pub kt_ratio: Option<f64>,
    /// This pair's impact speed, m/s (default: the file's `impact_speed`).
    pub impact_speed: Option<f64>,
}

/// A material after checking: particles first, then walls.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// Name.
    pub name: String,
    /// Whether walls use it (then `density` and the radii are unused).
    pub wall: bool,
    /// Density, kg/m³ (particles).
    pub density: f64,
    /// Representative radius, m (particles).
    pub radius: f64,
    /// Smallest and largest radius, m (particles; both `radius` without a range).
    pub radius_range: [f64; 2],
    /// Young's modulus, Pa, when given.
    pub youngs_modulus: Option<f64>,
    /// Poisson's ratio, when given.
    pub poisson_ratio: Option<f64>,
}

/// A pair after checking.
#[derive(Clone, Debug)]
pub struct Pair {
    /// The key of its entry, `pair[K]`, for messages.
    pub key: String,
    /// The particle material (index into [`Targets::materials`]).
    pub a: usize,
    /// The other material: a particle material, or a wall material when `wall`.
    pub b: usize,
    /// Whether `b` is a wall.
    pub wall: bool,
    /// The targets as given.
    pub target: PairTarget,
    /// The impact speed, m/s.
    pub speed: f64,
}

/// A checked targets file.
#[derive(Clone, Debug)]
pub struct Targets {
    /// The file.
    pub path: PathBuf,
    /// As written.
    pub file: TargetsFile,
    /// Particle materials, then wall materials.
    pub materials: Vec<Material>,
    /// Every pair, particle pairs first (in material order), then particle–wall pairs.
    pub pairs: Vec<Pair>,
}

impl Targets {
    /// Whether the normal force is clipped at zero.
    pub fn clipped(&self) -> bool {
        !self.file.attraction
    }

    /// "glass–steel" or "glass–plate (wall)".
    pub fn label(&self, p: &Pair) -> String {
        format!(
            "{}–{}{}",
            self.materials[p.a].name,
            self.materials[p.b].name,
            if p.wall { " (wall)" } else { "" }
        )
    }

    /// Reads and checks a targets file.
    pub fn load(path: &Path) -> Result<Targets> {
        let source = crate::io::limited::read_input(path, "targets file")?;
        let file: TargetsFile =
            toml::from_str(&source).map_err(|e| crate::case::toml_error(path, &source, e))?;
        check(path, file)
    }
}

fn check(path: &Path, file: TargetsFile) -> Result<Targets> {
    let ctx = Ctx::new(path);
    check_header(&ctx, &file)?;
    let hertz = file.laws.contains(&LawKind::Hertz);
    let linear = file.laws.contains(&LawKind::Linear);
    ctx.positive("impact_speed", file.impact_speed)?;
    let materials = check_materials(&ctx, &file, hertz)?;
    let pairs = check_pairs(&ctx, &file, &materials, linear)?;
    let ordered = every_touching_pair(&ctx, &file, &materials, &pairs)?;
    Ok(Targets {
        path: path.to_path_buf(),
        file,
        materials,
        pairs: ordered,
    })
}

/// The file's version, name and laws.
fn check_header(ctx: &Ctx, file: &TargetsFile) -> Result<()> {
    if file.version != TARGETS_VERSION {
        return Err(ctx.err(
            "version",
            format!(
                "this build reads targets files of version {TARGETS_VERSION}, got {}",
                file.version
            ),
        ));
    }
    check_name(ctx, "name", &file.name)?;
    if file.laws.is_empty() {
        return Err(ctx.err("laws", "must name at least one law: \"linear\", \"hertz\""));
    }
    if let Some(k) = (1..file.laws.len()).find(|&k| file.laws[..k].contains(&file.laws[k])) {
        return Err(ctx.err(
            "laws",
            format!(
                "names the same law twice (entry {} repeats an earlier one)",
                k + 1
            ),
        ));
    }
    Ok(())
}

/// Particle materials, then wall materials, each checked, their names distinct.
fn check_materials(ctx: &Ctx, file: &TargetsFile, hertz: bool) -> Result<Vec<Material>> {
    if file.materials.is_empty() {
        return Err(ctx.err(
            "material",
            "no particle material: give at least one [[material]]",
        ));
    }
    let mut materials = Vec::new();
    for (k, m) in file.materials.iter().enumerate() {
        materials.push(particle_material(ctx, k, m, hertz)?);
    }
    for (k, m) in file.wall_materials.iter().enumerate() {
        let key = format!("wall_material[{k}]");
        check_name(ctx, &format!("{key}.name"), &m.name)?;
        elastic(ctx, &key, m.youngs_modulus, m.poisson_ratio, hertz)?;
        materials.push(Material {
            name: m.name.clone(),
            wall: true,
            density: 0.0,
            radius: 0.0,
            radius_range: [0.0; 2],
            youngs_modulus: m.youngs_modulus,
            poisson_ratio: m.poisson_ratio,
        });
    }
    for (i, m) in materials.iter().enumerate() {
        if let Some(j) = materials[..i].iter().position(|o| o.name == m.name) {
            let key = |x: usize| {
                let n = file.materials.len();
                if x < n {
                    format!("material[{x}]")
                } else {
                    format!("wall_material[{}]", x - n)
                }
            };
            return Err(ctx.err(
                format!("{}.name", key(i)),
                format!(
                    "{:?} is already the name of {} (particle and wall materials need distinct names: their pairs differ)",
                    m.name,
                    key(j)
                ),
            ));
        }
    }
    Ok(materials)
}

/// The `k`th `[[material]]`: its name, density, radius (within its range) and elastic constants.
fn particle_material(ctx: &Ctx, k: usize, m: &TargetMaterial, hertz: bool) -> Result<Material> {
    let key = |s: &str| format!("material[{k}].{s}");
    check_name(ctx, &key("name"), &m.name)?;
    ctx.positive(&key("density"), m.density)?;
    ctx.positive(&key("radius"), m.radius)?;
    let range = match m.radius_range {
        Some([lo, hi]) => {
            ctx.positive(&key("radius_range"), lo)?;
            ctx.positive(&key("radius_range"), hi)?;
            if !(lo <= m.radius && m.radius <= hi) {
                return Err(ctx.err(
                    key("radius_range"),
                    format!(
                        "must hold the radius: [{lo}, {hi}] with min ≤ radius = {} ≤ max",
                        m.radius
                    ),
                ));
            }
            [lo, hi]
        }
        None => [m.radius, m.radius],
    };
    elastic(
        ctx,
        &format!("material[{k}]"),
        m.youngs_modulus,
        m.poisson_ratio,
        hertz,
    )?;
    Ok(Material {
        name: m.name.clone(),
        wall: false,
        density: m.density,
        radius: m.radius,
        radius_range: range,
        youngs_modulus: m.youngs_modulus,
        poisson_ratio: m.poisson_ratio,
    })
}

/// Every `[[pair]]` in file order: its materials found and ordered (particle first, then the
/// lower index), given once, its targets checked.
fn check_pairs(
    ctx: &Ctx,
    file: &TargetsFile,
    materials: &[Material],
    linear: bool,
) -> Result<Vec<Pair>> {
    let find = |k: usize, j: usize, name: &str| -> Result<usize> {
        materials
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| {
                ctx.err(
                    format!("pair[{k}].materials[{j}]"),
                    format!("no [[material]] or [[wall_material]] named {name:?}"),
                )
            })
    };
    let mut pairs: Vec<Pair> = Vec::new();
    for (k, t) in file.pairs.iter().enumerate() {
        let key = format!("pair[{k}]");
        let sub = |s: &str| format!("{key}.{s}");
        let (x, y) = (find(k, 0, &t.materials[0])?, find(k, 1, &t.materials[1])?);
        let (a, b) = match (materials[x].wall, materials[y].wall) {
            (true, true) => {
                return Err(ctx.err(
                    sub("materials"),
                    "two wall materials: walls never touch each other",
                ))
            }
            (true, false) => (y, x),
            _ => (x.min(y), x.max(y)),
        };
        let wall = materials[b].wall;
        if let Some(prev) = pairs.iter().find(|p| p.a == a && p.b == b) {
            return Err(ctx.err(
                sub("materials"),
                format!(
                    "the pair {:?} is already given by {}",
                    t.materials, prev.key
                ),
            ));
        }
        check_pair_target(ctx, &key, t, linear)?;
        pairs.push(Pair {
            key,
            a,
            b,
            wall,
            target: t.clone(),
            speed: t.impact_speed.unwrap_or(file.impact_speed),
        });
    }
    Ok(pairs)
}

/// One pair's targets: restitution in (0, 1], friction, and the stiffness keys the laws use
/// (collision_time or kn for the linear law; none of them for the Hertz law alone).
fn check_pair_target(ctx: &Ctx, key: &str, t: &PairTarget, linear: bool) -> Result<()> {
    let sub = |s: &str| format!("{key}.{s}");
    ctx.finite(&sub("restitution"), t.restitution)?;
    if !(t.restitution > 0.0 && t.restitution <= 1.0) {
        return Err(ctx.err(
            sub("restitution"),
            format!("must lie in (0, 1], got {}", t.restitution),
        ));
    }
    ctx.non_negative(&sub("friction"), t.friction)?;
    for (name, v) in [
        ("collision_time", t.collision_time),
        ("kn", t.kn),
        ("kt_ratio", t.kt_ratio),
        ("impact_speed", t.impact_speed),
    ] {
        if let Some(v) = v {
            ctx.positive(&sub(name), v)?;
        }
    }
    if linear {
        match (t.collision_time, t.kn) {
            (Some(_), Some(_)) => {
                return Err(ctx.err(sub("kn"), "give collision_time or kn, not both"))
            }
            (None, None) => {
                return Err(ctx.err(
                    sub("collision_time"),
                    "missing: the linear law needs collision_time (s) or kn (N/m)",
                ))
            }
            _ => {}
        }
    } else {
        for (name, given) in [
            ("collision_time", t.collision_time.is_some()),
            ("kn", t.kn.is_some()),
            ("kt_ratio", t.kt_ratio.is_some()),
        ] {
            if given {
                return Err(ctx.err(
                    sub(name),
                    "not used by the hertz law, the only law in `laws` (its stiffness comes from the materials' youngs_modulus and poisson_ratio)",
                ));
            }
        }
    }
    Ok(())
}

/// Every pair that can touch, and in a fixed order: particle pairs, then walls; a pair that
/// can touch and has no `[[pair]]` is refused.
fn every_touching_pair(
    ctx: &Ctx,
    file: &TargetsFile,
    materials: &[Material],
    pairs: &[Pair],
) -> Result<Vec<Pair>> {
    let np = file.materials.len();
    let mut ordered = Vec::new();
    for a in 0..np {
        for b in (a..np).chain(np..materials.len()) {
            let Some(p) = pairs.iter().find(|p| p.a == a && p.b == b) else {
                return Err(ctx.err(
                    "pair",
                    format!(
                        "no [[pair]] for {:?} and {:?}{}, which can touch (no mixing rule is implied)",
                        materials[a].name,
                        materials[b].name,
                        if materials[b].wall { " (a wall)" } else { "" }
                    ),
                ));
            };
            ordered.push(p.clone());
        }
    }
    ordered.sort_by_key(|p| (p.wall, p.a, p.b));
    Ok(ordered)
}

/// E and ν: checked when given, required by the Hertz law.
fn elastic(ctx: &Ctx, key: &str, e: Option<f64>, nu: Option<f64>, hertz: bool) -> Result<()> {
    match (e, nu) {
        (Some(e), Some(nu)) => {
            ctx.positive(&format!("{key}.youngs_modulus"), e)?;
            ctx.finite(&format!("{key}.poisson_ratio"), nu)?;
            if !(nu > -1.0 && nu < 0.5) {
                return Err(ctx.err(
                    format!("{key}.poisson_ratio"),
                    format!("must lie in (-1, 0.5), got {nu}"),
                ));
            }
            Ok(())
        }
        (None, _) if hertz => Err(ctx.err(
            format!("{key}.youngs_modulus"),
            "missing: the hertz law needs youngs_modulus and poisson_ratio",
        )),
        (_, None) if hertz => Err(ctx.err(
            format!("{key}.poisson_ratio"),
            "missing: the hertz law needs youngs_modulus and poisson_ratio",
        )),
        (Some(e), None) => ctx
            .positive(&format!("{key}.youngs_modulus"), e)
            .map(|_| ()),
        _ => Ok(()),
    }
}
