//! Occupancy maps of the mill's cross-section as PNG heat maps: one map, or the maps of a speed
//! series side by side on one colour scale, each with the drum circle, the toe and shoulder
//! and the fitted free surface. Line charts (discharge curves, the Beverloo fit) use
//! [`crate::plot::line_chart`].
//!
//! As there, the picture is rendered to a sibling temporary with `.png` appended (the encoder
//! picks the format from the extension) and renamed onto the final name, so a reader never
//! sees half a file; drawing errors come back as [`std::io::Error`].

use std::io;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::mill::{ChargeProfile, Occupancy};
use crate::plot::{to_io, write_png};

/// One map of a figure.
#[derive(Clone, Copy, Debug)]
pub struct MapPanel<'a> {
    /// The panel's caption (say, "0.8 ω_c").
    pub label: &'a str,
    /// The map.
    pub occupancy: &'a Occupancy,
    /// Toe, shoulder and free surface to mark, if measured.
    pub profile: Option<&'a ChargeProfile>,
}

/// Side of one map panel, pixels.
const PANEL: u32 = 560;
/// Width of the colour bar's strip, pixels.
const BAR: u32 = 130;
/// Height of the figure's title strip, pixels.
const TITLE: u32 = 50;

/// Viridis at nine even stops (matplotlib's table): perceptually even and readable in grey.
const VIRIDIS: [(u8, u8, u8); 9] = [
    (68, 1, 84),
    (71, 44, 122),
    (59, 81, 139),
    (44, 113, 142),
    (33, 144, 141),
    (39, 173, 129),
    (92, 200, 99),
    (170, 220, 50),
    (253, 231, 37),
];

/// The colour of `v` on a scale from 0 to `max`.
fn colour(v: f64, max: f64) -> RGBColor {
    let t = (v / max).clamp(0.0, 1.0) * (VIRIDIS.len() - 1) as f64;
    let k = (t.floor() as usize).min(VIRIDIS.len() - 2);
    let f = t - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Writes the panels side by side, on one colour scale, to `path` as a PNG, atomically.
pub fn occupancy_maps(path: &Path, title: &str, panels: &[MapPanel]) -> io::Result<()> {
    if panels.is_empty() {
        return Err(io::Error::other("plot: no occupancy maps to draw"));
    }
    write_png(path, |tmp| draw(tmp, title, panels))
}

/// The top of the colour scale: the largest solid fraction, rounded up to a tenth.
fn scale_top(panels: &[MapPanel]) -> f64 {
    let max = panels
        .iter()
        .flat_map(|p| p.occupancy.solid_fraction.iter().copied())
        .fold(0.0, f64::max);
    ((max * 10.0).ceil() / 10.0).max(0.1)
}

fn draw(file: &Path, title: &str, panels: &[MapPanel]) -> io::Result<()> {
    let width = PANEL * panels.len() as u32 + BAR;
    let root = BitMapBackend::new(file, (width, PANEL + TITLE + INFO + 30)).into_drawing_area();
    root.fill(&WHITE).map_err(to_io)?;
    let body = root.titled(title, ("sans-serif", 26)).map_err(to_io)?;
    let (maps, bar) = body.split_horizontally(PANEL * panels.len() as u32);
    let top = scale_top(panels);
    for (area, panel) in maps.split_evenly((1, panels.len())).iter().zip(panels) {
        draw_panel(area, panel, top)?;
    }
    draw_colour_bar(&bar, top)?;
    root.present().map_err(to_io)?;
    Ok(())
}

/// Pixels of the panel's margins and axis label areas around its plot.
const MARGIN: u32 = 12;
const X_LABELS: u32 = 45;
const Y_LABELS: u32 = 62;
/// Height of the line under each map that gives toe, shoulder and surface angles, pixels.
const INFO: u32 = 30;

const TOE: RGBColor = RGBColor(255, 127, 14);
const SHOULDER: RGBColor = RGBColor(214, 39, 40);

/// Tick labels for a drum of radius `r`: two significant digits of r (0.05 for a 0.1 m
/// radius, 0.005 for 0.01 m), and 0 rather than −0.00.
fn tick_format(r: f64) -> impl Fn(&f64) -> String {
    let decimals = (1 - r.log10().floor() as i32).max(0) as usize;
    move |v: &f64| {
        let v = if v.abs() < 1e-9 * r { 0.0 } else { *v };
        format!("{v:.decimals$}")
    }
}

fn draw_panel(
    area: &DrawingArea<BitMapBackend, Shift>,
    panel: &MapPanel,
    top: f64,
) -> io::Result<()> {
    let occ = panel.occupancy;
    let r = occ.radius;
    let lim = 1.04 * r;
    let tick = tick_format(r);
    let titled = area
        .titled(panel.label, ("sans-serif", 22))
        .map_err(to_io)?;
    let (w, h) = titled.dim_in_pixel();
    let (map_area, info) = titled.split_vertically(h.saturating_sub(INFO));
    // Margins that make the plot square, so the drum is drawn round.
    let plot_w = w.saturating_sub(2 * MARGIN + Y_LABELS);
    let plot_h = (h.saturating_sub(INFO)).saturating_sub(2 * MARGIN + X_LABELS);
    let side = plot_w.min(plot_h);
    let mut chart = ChartBuilder::on(&map_area)
        .margin_top(MARGIN + (plot_h - side) / 2)
        .margin_bottom(MARGIN + (plot_h - side).div_ceil(2))
        .margin_left(MARGIN + (plot_w - side) / 2)
        .margin_right(MARGIN + (plot_w - side).div_ceil(2))
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(-lim..lim, -lim..lim)
        .map_err(to_io)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x towards the rising side, m")
        .y_desc("y up, m")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 14))
        .x_labels(5)
        .y_labels(5)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(to_io)?;
    chart
        .draw_series((0..occ.cells).flat_map(|j| {
            (0..occ.cells).filter_map(move |i| {
                let c = colour(occ.solid_fraction[j * occ.cells + i], top);
                clipped_cell(occ, i, j).map(|pts| Polygon::new(pts, c.filled()))
            })
        }))
        .map_err(to_io)?;
    let circle: Vec<(f64, f64)> = (0..=360)
        .map(|k| {
            let a = (k as f64).to_radians();
            (r * a.cos(), r * a.sin())
        })
        .collect();
    chart
        .draw_series(std::iter::once(PathElement::new(
            circle,
            BLACK.stroke_width(2),
        )))
        .map_err(to_io)?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(-r, 0.0), (r, 0.0)],
            WHITE.mix(0.5).stroke_width(1),
        )))
        .map_err(to_io)?;
    if let Some(p) = panel.profile {
        mark_profile(&mut chart, r, p)?;
        describe_profile(&info, p)?;
    }
    Ok(())
}

type Chart<'a, 'b> = ChartContext<
    'a,
    BitMapBackend<'b>,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Toe and shoulder as radii ending in dots on the shell; the fitted free surface as a white
/// line edged in black, which reads on dark and light cells alike.
fn mark_profile(chart: &mut Chart, r: f64, p: &ChargeProfile) -> io::Result<()> {
    for (angle, c) in [(p.toe_deg, TOE), (p.shoulder_deg, SHOULDER)] {
        let Some(deg) = angle else { continue };
        let a = deg.to_radians();
        let at = (r * a.cos(), r * a.sin());
        chart
            .draw_series([
                PathElement::new(vec![(0.0, 0.0), at], c.stroke_width(2)).into_dyn(),
                Circle::new(at, 7, c.filled()).into_dyn(),
            ])
            .map_err(to_io)?;
    }
    if let Some([a, b]) = p.surface {
        chart
            .draw_series([
                PathElement::new(vec![a, b], BLACK.stroke_width(6)),
                PathElement::new(vec![a, b], WHITE.stroke_width(3)),
            ])
            .map_err(to_io)?;
    }
    Ok(())
}

/// The angles in words under the map, each in its mark's colour.
fn describe_profile(area: &DrawingArea<BitMapBackend, Shift>, p: &ChargeProfile) -> io::Result<()> {
    let angle = |a: Option<f64>| a.map_or("–".to_string(), |v| format!("{v:.0}°"));
    let parts = [
        (format!("toe {}", angle(p.toe_deg)), TOE),
        (format!("shoulder {}", angle(p.shoulder_deg)), SHOULDER),
        (format!("free surface {}", angle(p.repose_deg)), BLACK),
    ];
    let font = TextStyle::from(("sans-serif", 18).into_font());
    let gap = 24;
    let widths: Vec<u32> = parts
        .iter()
        .map(|(t, _)| area.estimate_text_size(t, &font).map_or(0, |s| s.0))
        .collect();
    let total = widths.iter().sum::<u32>() + gap * (parts.len() as u32 - 1);
    let mut x = (area.dim_in_pixel().0.saturating_sub(total) / 2) as i32;
    for ((text, c), w) in parts.iter().zip(widths) {
        area.draw_text(text, &font.color(c), (x, 4))
            .map_err(to_io)?;
        x += (w + gap) as i32;
    }
    Ok(())
}

/// The outline of cell (i, j) within the drum: points along the square's edges, those outside
/// the shell moved radially onto it (close enough to the true intersection for cells of a
/// particle diameter). `None` for a cell wholly outside.
fn clipped_cell(occ: &Occupancy, i: usize, j: usize) -> Option<Vec<(f64, f64)>> {
    let (x, y) = occ.cell_centre(i, j);
    let h = 0.5 * occ.cell_size;
    let r = occ.radius;
    if x.hypot(y) - h * std::f64::consts::SQRT_2 >= r {
        return None;
    }
    const PER_EDGE: usize = 6;
    let corners = [(-h, -h), (h, -h), (h, h), (-h, h), (-h, -h)];
    let pts: Vec<(f64, f64)> = corners
        .windows(2)
        .flat_map(|e| {
            (0..PER_EDGE).map(move |k| {
                let f = k as f64 / PER_EDGE as f64;
                (
                    x + e[0].0 + f * (e[1].0 - e[0].0),
                    y + e[0].1 + f * (e[1].1 - e[0].1),
                )
            })
        })
        .map(|(px, py)| {
            let d = px.hypot(py);
            if d > r {
                (px * r / d, py * r / d)
            } else {
                (px, py)
            }
        })
        .collect();
    Some(pts)
}

fn draw_colour_bar(area: &DrawingArea<BitMapBackend, Shift>, top: f64) -> io::Result<()> {
    let mut chart = ChartBuilder::on(area)
        .margin_top(60)
        .margin_bottom(60)
        .margin_left(10)
        .margin_right(10)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..1.0, 0.0..top)
        .map_err(to_io)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc("solid fraction")
        .axis_desc_style(("sans-serif", 16))
        .label_style(("sans-serif", 14))
        .y_labels(8)
        .draw()
        .map_err(to_io)?;
    let steps = 200;
    chart
        .draw_series((0..steps).map(|k| {
            let (a, b) = (
                top * k as f64 / steps as f64,
                top * (k + 1) as f64 / steps as f64,
            );
            Rectangle::new([(0.0, a), (1.0, b)], colour(0.5 * (a + b), top).filled())
        }))
        .map_err(to_io)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_suit_the_drum() {
        let t = tick_format(0.1);
        assert_eq!(
            (t(&0.05), t(&-1e-17), t(&-0.1)),
            ("0.05".into(), "0.00".into(), "-0.10".into())
        );
        assert_eq!(tick_format(0.01)(&0.005), "0.005");
        assert_eq!(tick_format(2.0)(&1.5), "1.5");
    }

    #[test]
    fn colour_scale_ends() {
        assert_eq!(colour(0.0, 0.6), RGBColor(68, 1, 84));
        assert_eq!(colour(0.6, 0.6), RGBColor(253, 231, 37));
        assert_eq!(colour(9.0, 0.6), colour(0.6, 0.6));
        assert_eq!(colour(-1.0, 0.6), colour(0.0, 0.6));
    }
}
