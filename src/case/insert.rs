//! The initial particles: explicit lists, packing files, and seeded insertion.
//!
//! Insertion places `count` spheres one at a time at uniformly random positions in the region,
//! rejecting any that would overlap a placed sphere or a wall (random sequential addition). The
//! generator is ChaCha8 seeded from the case, so the same case gives the same particles on every
//! machine; these particles are what every engine starts from.

use std::collections::{HashMap, HashSet};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::check::{material_index, Ctx};
use super::schema::{CaseFile, ParticleSet, RadiusDistribution, Region, Settle};
use super::{InitialSphere, MaterialModel};
use crate::error::Result;
use crate::geometry::walls::WallBody;
use crate::geometry::Vec3;
use crate::io::packing;

/// A cell of the insertion grid.
type Cell = (i64, i64, i64);

/// How many random positions insertion tries per particle before giving up.
const ATTEMPTS_PER_PARTICLE: usize = 2000;

/// Builds the initial particle list (sorted by id) and the settling request, if any.
pub fn initial_spheres(
    ctx: &Ctx,
    f: &CaseFile,
    materials: &[MaterialModel],
    walls: &[WallBody],
) -> Result<(Vec<InitialSphere>, Option<Settle>)> {
    let mut spheres: Vec<InitialSphere> = Vec::new();
    let mut ids = HashSet::new();
    let mut settle = None;
    let mut next_id = 1u64;
    for (k, set) in f.particles.iter().enumerate() {
        let key = |s: &str| format!("particles[{k}].{s}");
        match set {
            ParticleSet::List {
                material,
                spheres: list,
            } => {
                let m = material_index(ctx, &key("material"), materials, material)?;
                for (j, s) in list.iter().enumerate() {
                    let kk = |s: &str| format!("particles[{k}].spheres[{j}].{s}");
                    let sphere = InitialSphere {
                        id: s.id,
                        material: m,
                        radius: ctx.positive(&kk("radius"), s.radius)?,
                        position: ctx.vector(&kk("position"), s.position)?.into(),
                        velocity: ctx.vector(&kk("velocity"), s.velocity)?.into(),
                        spin: ctx.vector(&kk("spin"), s.spin)?.into(),
                    };
                    add(ctx, &kk("id"), &mut ids, &mut spheres, sphere)?;
                }
            }
            ParticleSet::File { material, path } => {
                let m = material_index(ctx, &key("material"), materials, material)?;
                let full = ctx.relative(path);
                let rows = packing::read_packing(&full)
                    .map_err(|e| ctx.err(key("path"), format!("{}: {e}", full.display())))?;
                for (j, mut s) in rows.into_iter().enumerate() {
                    s.material = m;
                    // The file's line (the header is line 1), as the reader's own errors say.
                    let kk = format!("particles[{k}].path (line {})", j + 2);
                    if !(s.radius > 0.0 && s.radius.is_finite()) {
                        return Err(ctx.err(&kk, format!("radius must be > 0, got {}", s.radius)));
                    }
                    add(ctx, &kk, &mut ids, &mut spheres, s)?;
                }
            }
            ParticleSet::Insert {
                material,
                count,
                seed,
                radius,
                region,
                velocity,
                settle: s,
            } => {
                let m = material_index(ctx, &key("material"), materials, material)?;
                let velocity: [f64; 3] = ctx.vector(&key("velocity"), *velocity)?.into();
                if *count == 0 {
                    return Err(ctx.err(key("count"), "must be ≥ 1"));
                }
                let (rmin, rmax) = match radius {
                    RadiusDistribution::Constant { value } => {
                        let v = ctx.positive(&key("radius.value"), *value)?;
                        (v, v)
                    }
                    RadiusDistribution::Uniform { min, max } => {
                        let lo = ctx.positive(&key("radius.min"), *min)?;
                        let hi = ctx.positive(&key("radius.max"), *max)?;
                        if hi < lo {
                            return Err(ctx.err(key("radius.max"), format!("must be ≥ min ({lo})")));
                        }
                        (lo, hi)
                    }
                };
                let bounds = region_bounds(ctx, &key("region"), region)?;
                if let Some(st) = s {
                    ctx.positive(
                        &key("settle.kinetic_energy_per_particle"),
                        st.kinetic_energy_per_particle,
                    )?;
                    ctx.positive(&key("settle.max_time"), st.max_time)?;
                    settle = Some(st.clone());
                }
                next_id = next_id.max(spheres.iter().map(|s| s.id + 1).max().unwrap_or(1));
                let placed = insert(*count, *seed, rmin, rmax, region, &bounds, &spheres, walls)
                    .map_err(|placed| {
                        ctx.err(
                            key("count"),
                            format!(
                                "could place only {placed} of {count} particles without overlap \
                             after {ATTEMPTS_PER_PARTICLE} attempts each: enlarge the region \
                             or insert fewer"
                            ),
                        )
                    })?;
                for (p, r) in placed {
                    let sphere = InitialSphere {
                        id: next_id,
                        material: m,
                        radius: r,
                        position: p,
                        velocity,
                        spin: [0.0; 3],
                    };
                    next_id += 1;
                    add(ctx, &key("count"), &mut ids, &mut spheres, sphere)?;
                }
            }
        }
    }
    spheres.sort_by_key(|s| s.id);
    Ok((spheres, settle))
}

fn add(
    ctx: &Ctx,
    key: &str,
    ids: &mut HashSet<u64>,
    spheres: &mut Vec<InitialSphere>,
    s: InitialSphere,
) -> Result<()> {
    if s.id == 0 {
        return Err(ctx.err(key, "particle ids must be ≥ 1"));
    }
    if !ids.insert(s.id) {
        return Err(ctx.err(key, format!("particle id {} is used twice", s.id)));
    }
    spheres.push(s);
    Ok(())
}

/// The axis-aligned bounds of a region, checked.
fn region_bounds(ctx: &Ctx, key: &str, region: &Region) -> Result<([f64; 3], [f64; 3])> {
    match region {
        Region::Box { min, max } => {
            let lo: [f64; 3] = ctx.vector(&format!("{key}.min"), *min)?.into();
            let hi: [f64; 3] = ctx.vector(&format!("{key}.max"), *max)?.into();
            for k in 0..3 {
                if hi[k] <= lo[k] {
                    return Err(ctx.err(
                        format!("{key}.max"),
                        format!("component {k} must exceed min"),
                    ));
                }
            }
            Ok((lo, hi))
        }
        Region::Cylinder {
            base,
            radius,
            height,
        } => {
            let b: [f64; 3] = ctx.vector(&format!("{key}.base"), *base)?.into();
            let r = ctx.positive(&format!("{key}.radius"), *radius)?;
            let h = ctx.positive(&format!("{key}.height"), *height)?;
            Ok(([b[0] - r, b[1] - r, b[2]], [b[0] + r, b[1] + r, b[2] + h]))
        }
    }
}

fn inside(region: &Region, p: &[f64; 3], r: f64) -> bool {
    match region {
        Region::Box { min, max } => (0..3).all(|k| p[k] - r >= min[k] && p[k] + r <= max[k]),
        Region::Cylinder {
            base,
            radius,
            height,
        } => {
            let dx = p[0] - base[0];
            let dy = p[1] - base[1];
            (dx * dx + dy * dy).sqrt() + r <= *radius
                && p[2] - r >= base[2]
                && p[2] + r <= base[2] + height
        }
    }
}

/// Random sequential addition; `Err(placed)` when the region is too full.
#[allow(clippy::too_many_arguments)]
fn insert(
    count: usize,
    seed: u64,
    rmin: f64,
    rmax: f64,
    region: &Region,
    bounds: &([f64; 3], [f64; 3]),
    existing: &[InitialSphere],
    walls: &[WallBody],
) -> std::result::Result<Vec<([f64; 3], f64)>, usize> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let global_rmax = existing.iter().map(|s| s.radius).fold(rmax, f64::max);
    let cell = 2.0 * global_rmax;
    let key = |p: &[f64; 3]| {
        (
            (p[0] / cell).floor() as i64,
            (p[1] / cell).floor() as i64,
            (p[2] / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<Cell, Vec<([f64; 3], f64)>> = HashMap::new();
    for s in existing {
        grid.entry(key(&s.position))
            .or_default()
            .push((s.position, s.radius));
    }
    let mut out = Vec::with_capacity(count);
    let mut contacts = Vec::new();
    let (lo, hi) = bounds;
    for _ in 0..count {
        let r = if rmax > rmin {
            rng.gen_range(rmin..=rmax)
        } else {
            rmin
        };
        let mut done = false;
        for _ in 0..ATTEMPTS_PER_PARTICLE {
            let p = [
                rng.gen_range(lo[0] + r..=(hi[0] - r).max(lo[0] + r)),
                rng.gen_range(lo[1] + r..=(hi[1] - r).max(lo[1] + r)),
                rng.gen_range(lo[2] + r..=(hi[2] - r).max(lo[2] + r)),
            ];
            if !inside(region, &p, r) {
                continue;
            }
            let (cx, cy, cz) = key(&p);
            let mut free = true;
            'cells: for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(list) = grid.get(&(cx + dx, cy + dy, cz + dz)) {
                            for (q, rq) in list {
                                let d2 = (p[0] - q[0]).powi(2)
                                    + (p[1] - q[1]).powi(2)
                                    + (p[2] - q[2]).powi(2);
                                if d2 < (r + rq) * (r + rq) {
                                    free = false;
                                    break 'cells;
                                }
                            }
                        }
                    }
                }
            }
            if !free {
                continue;
            }
            let c = Vec3::new(p[0], p[1], p[2]);
            if walls.iter().any(|w| {
                w.contacts_brute(0.0, &c, r, &mut contacts);
                !contacts.is_empty()
            }) {
                continue;
            }
            grid.entry(key(&p)).or_default().push((p, r));
            out.push((p, r));
            done = true;
            break;
        }
        if !done {
            return Err(out.len());
        }
    }
    Ok(out)
}
