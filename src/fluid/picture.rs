//! A picture of a bed at one instant (x–z, the plane of a pseudo-2-D bed), true to scale: the
//! gas cells shaded by their voidage (averaged over y; white is ε = 1), the particles as circles
//! of their size coloured by their vertical velocity (red rising, blue falling, saturating at
//! `v_scale`). It is the view of the seed's figure 3 and of photographs of thin spouted beds.

use std::io;
use std::path::Path;

use plotters::prelude::*;

use super::solver::GasSolver;
use crate::particles::Particles;
use crate::plot::{to_io, write_png};

/// Pixels across the picture's width.
const WIDTH_PX: u32 = 360;

/// The colour of a particle rising at `v` (m/s), blue to grey to red over ±`scale`.
fn velocity_colour(v: f64, scale: f64) -> RGBColor {
    let t = (v / scale).clamp(-1.0, 1.0);
    let mix = |a: f64, b: f64, f: f64| (a + (b - a) * f) as u8;
    if t >= 0.0 {
        RGBColor(
            mix(150.0, 215.0, t),
            mix(150.0, 30.0, t),
            mix(150.0, 30.0, t),
        )
    } else {
        RGBColor(
            mix(150.0, 30.0, -t),
            mix(150.0, 80.0, -t),
            mix(150.0, 220.0, -t),
        )
    }
}

/// Draws the bed to `path` (PNG, written atomically).
pub fn bed_picture(
    path: &Path,
    title: &str,
    gas: &GasSolver,
    p: &Particles,
    v_scale: f64,
) -> io::Result<()> {
    let g = &gas.grid;
    let (x0, z0) = (g.origin[0], g.origin[2]);
    let (w, h) = (g.n[0] as f64 * g.h[0], g.n[2] as f64 * g.h[2]);
    let px_per_m = WIDTH_PX as f64 / w;
    let top = 40u32;
    let size = (WIDTH_PX, (h * px_per_m) as u32 + top);
    write_png(path, |file| {
        let root = BitMapBackend::new(file, size).into_drawing_area();
        root.fill(&WHITE).map_err(to_io)?;
        let (head, body) = root.split_vertically(top);
        head.titled(title, ("sans-serif", 16)).map_err(to_io)?;
        let mut chart = ChartBuilder::on(&body)
            .build_cartesian_2d(x0..x0 + w, z0..z0 + h)
            .map_err(to_io)?;
        let row = g.n[0] * g.n[1];
        for k in 0..g.n[2] {
            for i in 0..g.n[0] {
                let eps = (0..g.n[1])
                    .map(|j| gas.eps[k * row + i + g.n[0] * j])
                    .sum::<f64>()
                    / g.n[1] as f64;
                // ε = 0.4 (packed) is mid-grey, ε = 1 white.
                let shade = (255.0 - 160.0 * ((1.0 - eps) / 0.6).clamp(0.0, 1.0)) as u8;
                let (xa, za) = (x0 + i as f64 * g.h[0], z0 + k as f64 * g.h[2]);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(xa, za), (xa + g.h[0], za + g.h[2])],
                        RGBColor(shade, shade, shade).filled(),
                    )))
                    .map_err(to_io)?;
            }
        }
        chart
            .draw_series((0..p.len()).map(|i| {
                let r_px = ((p.radius[i] * px_per_m).round() as i32).max(1);
                let c = velocity_colour(p.vel[i][2], v_scale);
                Circle::new((p.pos[i][0], p.pos[i][2]), r_px, c.filled())
            }))
            .map_err(to_io)?;
        root.present().map_err(to_io)
    })
}
