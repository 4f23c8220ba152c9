//! The files of a translation: `translation.json`, `translation.md` (the table `demx calibrate`
//! prints), and per law `liggghts_params_LAW.in` (lines ready to `include`) and
//! `yade_materials_LAW.py` (definitions ready to `exec`). Each is written under a temporary
//! name and renamed when complete (`io::atomic`).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde_json::{json, Value};

use super::{law_name, Inputs, LawResult, PairResult, Translation, YadeSet};
use crate::engine::liggghts::deck::comment as lcomment;
use crate::engine::yade::script::{comment as pcomment, py_str, PY_MATERIALS};
use crate::error::{Error, Result};

/// The LIGGGHTS file of a law.
pub fn liggghts_file(law: &LawResult) -> String {
    format!("liggghts_params_{}.in", law_name(law.law))
}

/// `lammps_params_LAW.in`.
pub fn lammps_file(law: &LawResult) -> String {
    format!("lammps_params_{}.in", law_name(law.law))
}

/// The YADE file of a law.
pub fn yade_file(law: &LawResult) -> String {
    format!("yade_materials_{}.py", law_name(law.law))
}

/// Short numbers for tables (the files carry full precision).
fn g(x: f64) -> String {
    format!("{x:.6e}")
}

fn clip_words(tr: &Translation) -> &'static str {
    if tr.targets.clipped() {
        "normal force clipped at zero (attraction = false: LIGGGHTS limitForce on, YADE)"
    } else {
        "attractive normal force allowed at the end of a contact (attraction = true: LIGGGHTS limitForce off; YADE cannot)"
    }
}

/// The human-readable tables (also printed).
pub fn markdown(tr: &Translation) -> String {
    let t = &tr.targets;
    let mut s = String::new();
    let _ = writeln!(s, "# Contact parameters from targets: {}\n", t.file.name);
    let _ = writeln!(
        s,
        "From `{}`; {}. The targets are what a normal impact shows: the rebound e = −v′_n/v_n and the duration of the overlap t_c, at the representative radius of each material.\n",
        t.path.display(),
        clip_words(tr)
    );
    for law in &tr.laws {
        let _ = writeln!(s, "## {} law\n", law_name(law.law));
        match law.law {
            crate::case::LawKind::Linear => linear_table(&mut s, law),
            crate::case::LawKind::Hertz => hertz_table(&mut s, law),
        }
        radius_ranges(&mut s, law);
        timestep_lines(&mut s, law);
        engine_lines(&mut s, law);
        s.push('\n');
    }
    s
}

/// The linear law's table: per pair, the targets, the stiffnesses and dampings, and the impact
/// they predict.
fn linear_table(s: &mut String, law: &LawResult) {
    let _ = writeln!(s, "| pair | e target | t_c target (s) | k_n (N/m) | k_t (N/m) | η_n (N·s/m) | η_t (N·s/m) | μ | ζ | m* (kg) | e predicted | t_c predicted (s) |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|");
    for p in &law.pairs {
        let l = p.native.linear.expect("linear");
        let zeta = match p.inputs {
            Inputs::Linear { zeta, .. } => zeta,
            _ => f64::NAN,
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.6} | {} | {:.6} | {} |",
            p.label,
            p.pair.target.restitution,
            p.pair.target.collision_time.map_or("(from k_n)".into(), g),
            g(l.k_n),
            g(l.k_t),
            g(l.eta_n),
            g(l.eta_t),
            p.native.mu,
            zeta,
            g(p.m_eff),
            p.predicted.restitution,
            g(p.predicted.contact_time)
        );
    }
}

/// The Hertz law's table: per pair, the targets, the effective moduli, radius and mass, each
/// engine's damping input, and the impact they predict.
fn hertz_table(s: &mut String, law: &LawResult) {
    let _ = writeln!(s, "| pair | e target | v (m/s) | E* (Pa) | G* (Pa) | R* (m) | m* (kg) | μ | LIGGGHTS coefficientRestitution | β | YADE β_n = β_s | e predicted | t_c predicted (s) |");
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for p in &law.pairs {
        let h = p.native.hertz.expect("hertz");
        let e_in = match p.inputs {
            Inputs::Hertz { e_in } => e_in,
            _ => f64::NAN,
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.6} | {:.6} | {:.6} | {:.6} | {} |",
            p.label,
            p.pair.target.restitution,
            p.pair.speed,
            g(h.e_star),
            g(h.g_star),
            g(p.r_eff),
            g(p.m_eff),
            p.native.mu,
            e_in,
            h.beta,
            crate::physics::conversions::yade_mindlin_damping(h.beta),
            p.predicted.restitution,
            g(p.predicted.contact_time)
        );
    }
}

/// The impact at both ends of the radius range, for each pair whose materials give one.
fn radius_ranges(s: &mut String, law: &LawResult) {
    for p in law.pairs.iter().filter(|p| p.range.is_some()) {
        let [lo, hi] = p.range.expect("filtered");
        let _ = writeln!(
            s,
            "\n{}: over the radius range, e = {:.6} … {:.6}, t_c = {} … {} s (smallest … largest radii)",
            p.label,
            lo.restitution,
            hi.restitution,
            g(lo.contact_time),
            g(hi.contact_time)
        );
    }
}

/// The time step the shortest contact allows (and the Rayleigh time's share of it).
fn timestep_lines(s: &mut String, law: &LawResult) {
    let ts = &law.timestep;
    let _ = writeln!(
        s,
        "\nTime step: the shortest contact is {} ({} s at the smallest radii): dt ≤ t_c/10 = {} s (demx refuses more), dt ≤ t_c/1000 = {} s for e within 1e-3 (docs/verification.md §2).",
        ts.controlling,
        g(ts.collision_time),
        g(ts.dt_max),
        g(ts.dt_accurate)
    );
    if let Some((tr_, m)) = &ts.rayleigh {
        let _ = writeln!(
            s,
            "Rayleigh time T_R = {} s ({}, smallest radius): dt = {:.3} T_R at t_c/10.",
            g(*tr_),
            m,
            ts.dt_max / tr_
        );
    }
}

/// The files each external engine reads (LIGGGHTS, LAMMPS, YADE), and what one of them cannot
/// express.
fn engine_lines(s: &mut String, law: &LawResult) {
    let _ = writeln!(
        s,
        "\nLIGGGHTS: `{}` (atom types: {}).",
        liggghts_file(law),
        law.liggghts_types
            .iter()
            .enumerate()
            .map(|(i, (m, w))| format!("{} = {m}{}", i + 1, if *w { " (walls)" } else { "" }))
            .collect::<Vec<_>>()
            .join(", ")
    );
    match &law.lammps {
        Ok(_) => {
            let _ = writeln!(
                s,
                "LAMMPS: `{}` (particle types as LIGGGHTS', walls as `fix wall/gran` keywords).",
                lammps_file(law)
            );
        }
        Err(why) => {
            let _ = writeln!(s, "LAMMPS: not expressible: {why}.");
        }
    }
    match &law.yade {
        Ok(_) => {
            let _ = writeln!(
                s,
                "YADE: `{}`, set `all` holds every material.",
                yade_file(law)
            );
        }
        Err(why) => {
            let _ = writeln!(
                s,
                "YADE: no single set of per-material values gives every pair: {why}. `{}` holds one set per pair.",
                yade_file(law)
            );
        }
    }
    for p in &law.pairs {
        if let Err(why) = &p.yade {
            let _ = writeln!(s, "YADE cannot express {}: {why}", p.label);
        }
        if let Some(line) = utils_wall_line(p) {
            let _ = writeln!(s, "YADE {}: {line}", p.label);
        }
    }
    if law.law == crate::case::LawKind::Linear && law.pairs.iter().any(|p| p.pair.wall) {
        let _ = writeln!(s, "YADE walls: facets or utils.wall take the same ViscElMat (the linear law has no contact radius); utils.wall's lever arm r − δ changes oblique impacts by 1–2 % (docs/engines.md).");
    }
}

/// The `utils.wall` alternative of a Hertz wall pair, in words.
fn utils_wall_line(p: &PairResult) -> Option<String> {
    p.yade_utils_wall.as_ref().map(|r| match r {
        Ok((e, nu, shear)) => format!(
            "as a utils.wall (contact radius r/2, not a facet's 2r/3) the wall material needs young = {e:e} Pa, poisson = {nu:e} (conversions::yade_wall_compliance{}); its lever arm r − δ changes oblique impacts by 1–2 % (docs/engines.md)",
            if *shear { ", yade_wall_poisson: the shear stiffness is native's too" } else { "; no ν in (−1, 1) also gives native's shear stiffness: the wall keeps its own ν and tangential forces differ" }
        ),
        Err(why) => why.clone(),
    })
}

fn yade_json(set: &YadeSet) -> Value {
    let mut v = set.data.clone();
    v["names"] = json!(set.names);
    v
}

/// The YADE set key of a pair.
pub fn yade_key(p: &PairResult) -> String {
    p.label.replace('–', "/")
}

/// `translation.json`.
pub fn json(tr: &Translation) -> Value {
    let t = &tr.targets;
    let laws: Vec<Value> = tr
        .laws
        .iter()
        .map(|law| {
            let pairs: Vec<Value> = law
                .pairs
                .iter()
                .map(|p| {
                    let native = match (p.native.linear, p.native.hertz) {
                        (Some(l), _) => json!({"k_n": l.k_n, "k_t": l.k_t, "eta_n": l.eta_n, "eta_t": l.eta_t, "mu": p.native.mu}),
                        (_, Some(h)) => json!({"e_star": h.e_star, "g_star": h.g_star, "beta": h.beta, "mu": p.native.mu}),
                        _ => Value::Null,
                    };
                    let inputs = match p.inputs {
                        Inputs::Linear { zeta, k_n, eta_n, kt_ratio } => json!({"zeta": zeta, "k_n": k_n, "eta_n": eta_n, "kt_ratio": kt_ratio}),
                        Inputs::Hertz { e_in } => json!({"liggghts_coefficient_restitution": e_in, "yade_betan": crate::physics::conversions::yade_mindlin_damping(crate::physics::conversions::hertz_beta(e_in))}),
                    };
                    json!({
                        "pair": p.label, "key": p.pair.key, "wall": p.pair.wall,
                        "materials": [t.materials[p.pair.a].name, t.materials[p.pair.b].name],
                        "targets": {"restitution": p.pair.target.restitution, "collision_time": p.pair.target.collision_time, "kn": p.pair.target.kn, "friction": p.pair.target.friction, "impact_speed": p.pair.speed},
                        "m_eff": p.m_eff, "r_eff": p.r_eff,
                        "inputs": inputs, "native": native,
                        "derivation": p.native.derivation,
                        "predicted": p.predicted,
                        "predicted_over_radius_range": p.range,
                        "liggghts_types": [p.liggghts_types.0, p.liggghts_types.1],
                        "yade_pair_set": match &p.yade { Ok(s) => json!({"key": yade_key(p), "set": yade_json(s)}), Err(w) => json!({"not_expressible": w}) },
                        "yade_utils_wall": match &p.yade_utils_wall { Some(Ok((e, nu, shear))) => json!({"young": e, "poisson": nu, "shear_stiffness_native": shear}), Some(Err(w)) => json!({"not_expressible": w}), None => Value::Null },
                    })
                })
                .collect();
            json!({
                "law": law_name(law.law),
                "pairs": pairs,
                "timestep": law.timestep,
                "liggghts": {"file": liggghts_file(law), "types": law.liggghts_types.iter().map(|(m, w)| json!({"material": m, "walls": w})).collect::<Vec<_>>(), "wall_gran": law.liggghts_wall},
                "yade": {"file": yade_file(law), "all": match &law.yade { Ok(s) => yade_json(s), Err(w) => json!({"not_expressible": w}) }},
                "lammps": match &law.lammps { Ok(_) => json!({"file": lammps_file(law)}), Err(w) => json!({"not_expressible": w}) },
            })
        })
        .collect();
    json!({
        "format": "demx-translation", "version": 1,
        "targets": t.path.display().to_string(), "name": t.file.name,
        "attraction": t.file.attraction,
        "laws": laws,
    })
}

/// `liggghts_params_LAW.in`.
pub fn liggghts(tr: &Translation, law: &LawResult) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# LIGGGHTS 3.8 contact parameters written by demx {} (calibrate --from-targets) from {}, {} law",
        env!("CARGO_PKG_VERSION"),
        lcomment(&tr.targets.path.display().to_string()),
        law_name(law.law)
    );
    let _ = writeln!(s, "# {}", clip_words(tr));
    let _ = writeln!(
        s,
        "# include after read_data / create_box with {} atom types (walls have types of their own: a",
        law.liggghts_types.len()
    );
    let _ = writeln!(
        s,
        "# particle-particle and a particle-wall contact of the same materials differ in m*):"
    );
    for (i, (m, w)) in law.liggghts_types.iter().enumerate() {
        let _ = writeln!(
            s,
            "#   type {} = {}{}",
            i + 1,
            lcomment(m),
            if *w { " (walls)" } else { " (particles)" }
        );
    }
    let _ = writeln!(s, "# needs: atom_style granular, atom_modify map array, newton off, communicate single vel yes.");
    let _ = writeln!(
        s,
        "# walls: fix ID all wall/gran {} — the keywords after `primitive type T …` / `mesh …` (docs/engines.md).",
        law.liggghts_wall.replacen(" ... ", " primitive type T zplane 0.0 ", 1)
    );
    if tr.targets.clipped() {
        let _ = writeln!(s, "# limitForce on clips the normal force at zero; the targets' rebound assumes it (with limitForce off e is lower, docs/verification.md §2).");
    } else {
        let _ = writeln!(s, "# limitForce off: the normal force may pull at the end of a contact, as the targets assume.");
    }
    if law.law == crate::case::LawKind::Hertz {
        let _ = writeln!(s, "# coefficientRestitution is LIGGGHTS' input e_in, chosen so that its damping β(e_in) gives the target rebound with this clipping (not the target itself).");
    }
    s.push('\n');
    s.push_str(&law.liggghts);
    s
}

/// `lammps_params_LAW.in`.
pub fn lammps(tr: &Translation, law: &LawResult, lines: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# LAMMPS 29Sep2021 (GRANULAR) contact parameters written by demx {} (calibrate --from-targets) from {}, {} law",
        env!("CARGO_PKG_VERSION"),
        lcomment(&tr.targets.path.display().to_string()),
        law_name(law.law)
    );
    let _ = writeln!(s, "# {}", clip_words(tr));
    let _ = writeln!(
        s,
        "# include after read_data / create_box with the particle types of the LIGGGHTS file (walls are fixes, not types):"
    );
    for (i, (m, _)) in law.liggghts_types.iter().filter(|(_, w)| !w).enumerate() {
        let _ = writeln!(s, "#   type {} = {}", i + 1, lcomment(m));
    }
    let _ = writeln!(
        s,
        "# needs: atom_style sphere, comm_modify vel yes, fix nve/sphere."
    );
    let _ = writeln!(s, "# LAMMPS applies its own Coulomb rule and contact point (demx's coulomb_limit = \"total_less_dashpot\", lever_arm = \"midpoint_torque\", wall_lever_arm = \"radius\"; docs/engines.md): the targets are normal impacts, which those do not change.");
    s.push('\n');
    s.push_str(lines);
    s
}

/// `yade_materials_LAW.py`.
pub fn yade(tr: &Translation, law: &LawResult) -> String {
    let (sets, header) = yade_sets(law);
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# YADE 2023.02 materials written by demx {} (calibrate --from-targets) from {}, {} law",
        env!("CARGO_PKG_VERSION"),
        pcomment(&tr.targets.path.display().to_string()),
        law_name(law.law)
    );
    let _ = writeln!(s, "# {}", pcomment(clip_words(tr)));
    // The default set: every material when YADE can hold them at once, else the first pair's.
    let first = if sets.contains_key("all") {
        "all".to_string()
    } else {
        sets.keys().next().cloned().unwrap_or_default()
    };
    let _ = writeln!(
        s,
        "# Use: exec(open('{}').read()); mats, physics, law = demx_materials({})",
        yade_file(law),
        py_str(&first)
    );
    let _ = writeln!(
        s,
        "#   (sets: {}); give each body material=mats[NAME]",
        pcomment(&sets.keys().cloned().collect::<Vec<_>>().join(", "))
    );
    let _ = writeln!(s, "#   (walls: mats['NAME (wall)'], as facets: the Hertz wall moduli correct YADE's facet contact radius 2r/3);");
    let _ = writeln!(s, "#   InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Facet_Sphere_ScGeom()], [physics], [law]),");
    let _ = writeln!(
        s,
        "#   NewtonIntegrator(damping=0) (its default 0.2 changes the physics, docs/engines.md)."
    );
    for l in &header {
        let _ = writeln!(s, "# {}", pcomment(l));
    }
    let data = serde_json::to_string(&Value::Object(sets)).unwrap_or_default();
    let _ = writeln!(
        s,
        "\nimport json\n\nDEMX_SETS = json.loads({})\n",
        py_str(&data)
    );
    let _ = writeln!(s, "def demx_materials(name={}):", py_str(&first));
    let _ = writeln!(s, "    D = DEMX_SETS[name]");
    for line in PY_MATERIALS.lines() {
        if line.is_empty() {
            s.push('\n');
        } else {
            let _ = writeln!(s, "    {line}");
        }
    }
    let _ = writeln!(s, "    return dict(zip(D['names'], mats)), physics, law");
    s
}

/// The YADE material sets of one law (`all` when one set gives every pair, then one per pair
/// YADE can express), and the header lines that describe them.
fn yade_sets(law: &LawResult) -> (serde_json::Map<String, Value>, Vec<String>) {
    let mut sets = serde_json::Map::new();
    let mut header = Vec::new();
    if let Ok(all) = &law.yade {
        sets.insert("all".into(), yade_json(all));
        header.push("set 'all': every material".to_string());
        header.extend(all.lines.iter().map(|l| format!("  {l}")));
        header.extend(all.caveats.iter().map(|c| format!("  CAVEAT: {c}")));
    } else if let Err(why) = &law.yade {
        header.push(format!("no set 'all': {why}"));
    }
    for p in &law.pairs {
        match &p.yade {
            Ok(set) => {
                sets.insert(yade_key(p), yade_json(set));
                header.push(format!(
                    "set '{}': this pair alone (the set `demx calibrate --confirm` runs)",
                    yade_key(p)
                ));
                header.extend(set.lines.iter().map(|l| format!("  {l}")));
                header.extend(set.caveats.iter().map(|c| format!("  CAVEAT: {c}")));
            }
            Err(why) => header.push(format!("pair {}: YADE cannot express it: {why}", p.label)),
        }
        if let Some(line) = utils_wall_line(p) {
            header.push(format!("pair {}: {line}", p.label));
        }
    }
    (sets, header)
}

fn write(dir: &Path, name: &str, text: &str) -> Result<PathBuf> {
    let p = dir.join(name);
    crate::io::atomic::write_atomic(&p, |w| w.write_all(text.as_bytes()))
        .map_err(|e| Error::io(&p, e))?;
    Ok(p)
}

/// Writes every file into `dir` (created); returns their paths.
pub fn write_all(tr: &Translation, dir: &Path) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let json = serde_json::to_string_pretty(&json(tr)).map_err(|e| Error::Run(e.to_string()))?;
    let mut out = vec![
        write(dir, "translation.json", &(json + "\n"))?,
        write(dir, "translation.md", &markdown(tr))?,
    ];
    for law in &tr.laws {
        out.push(write(dir, &liggghts_file(law), &liggghts(tr, law))?);
        if let Ok(lines) = &law.lammps {
            out.push(write(dir, &lammps_file(law), &lammps(tr, law, lines))?);
        }
        out.push(write(dir, &yade_file(law), &yade(tr, law))?);
    }
    Ok(out)
}
