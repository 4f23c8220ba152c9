//! The particle updates of the integrators, one block of particles at a time: the kick
//! v += h (F/m + g), ω += h T/I, and the opening half of a velocity-Verlet step (kick, drift
//! x += Δt v, and the displacement since the last neighbour build) in one pass.
//!
//! Each block is a plain loop over slices cut to the block's length, so the compiler sees one
//! bounds check per array and no iterator adaptors per particle (the zipped rayon iterators
//! these replace spent ~150 instructions per particle and step on the dense bed). Every particle's
//! arithmetic is the same IEEE operations in the same order whatever the blocking, so results do
//! not depend on it or on the thread count.

/// v += h (F/m + g), ω += h T/I for one block (all slices of the same length as `v`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn kick(
    v: &mut [[f64; 3]],
    w: &mut [[f64; 3]],
    f: &[[f64; 3]],
    t: &[[f64; 3]],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    h: f64,
    g: [f64; 3],
) {
    let n = v.len();
    let (w, f, t) = (&mut w[..n], &f[..n], &t[..n]);
    let (inv_mass, inv_inertia) = (&inv_mass[..n], &inv_inertia[..n]);
    for i in 0..n {
        kick_one(
            &mut v[i],
            &mut w[i],
            &f[i],
            &t[i],
            inv_mass[i],
            inv_inertia[i],
            h,
            g,
        );
    }
}

/// The kick of one particle: v += h (F/m + g), ω += h T/I.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn kick_one(
    v: &mut [f64; 3],
    w: &mut [f64; 3],
    f: &[f64; 3],
    t: &[f64; 3],
    inv_mass: f64,
    inv_inertia: f64,
    h: f64,
    g: [f64; 3],
) {
    for k in 0..3 {
        v[k] += h * (f[k] * inv_mass + g[k]);
        w[k] += h * t[k] * inv_inertia;
    }
}

/// The opening half of a velocity-Verlet step for one block: [`kick`] by `h`, then
/// x += Δt v; returns the largest squared distance of a particle from where it was at the last
/// neighbour build (`x0`), 0 for an empty block.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn kick_drift(
    x: &mut [[f64; 3]],
    v: &mut [[f64; 3]],
    w: &mut [[f64; 3]],
    f: &[[f64; 3]],
    t: &[[f64; 3]],
    inv_mass: &[f64],
    inv_inertia: &[f64],
    x0: &[[f64; 3]],
    h: f64,
    dt: f64,
    g: [f64; 3],
) -> f64 {
    let n = x.len();
    let (v, w, f, t) = (&mut v[..n], &mut w[..n], &f[..n], &t[..n]);
    let (inv_mass, inv_inertia, x0) = (&inv_mass[..n], &inv_inertia[..n], &x0[..n]);
    let mut max2: f64 = 0.0;
    for i in 0..n {
        kick_one(
            &mut v[i],
            &mut w[i],
            &f[i],
            &t[i],
            inv_mass[i],
            inv_inertia[i],
            h,
            g,
        );
        let mut d2 = 0.0;
        for k in 0..3 {
            x[i][k] += dt * v[i][k];
            let d = x[i][k] - x0[i][k];
            d2 += d * d;
        }
        max2 = max2.max(d2);
    }
    max2
}
