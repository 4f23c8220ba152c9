//! Small PNG charts for verification artefacts: measured points against a reference line.
//!
//! One call draws one chart: [`line_chart`] takes a list of [`Series`], each drawn as a line or
//! as markers, and writes a PNG with axes, axis labels, a title and a legend. The picture is
//! rendered to a sibling temporary (a name from [`crate::io::atomic::temporary_path`] with `.png`
//! appended, because the encoder picks the format from the extension) and renamed onto the final
//! name with [`crate::io::atomic::commit`], so a reader never sees half a file. Every drawing
//! error comes back as an [`std::io::Error`]; nothing here panics.

use std::io;
use std::path::{Path, PathBuf};

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::io::atomic::{commit, temporary_path};

/// Width and height of every chart, pixels.
pub const SIZE: (u32, u32) = (900, 600);

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A polyline through the points in the order given (a reference curve).
    Line,
    /// A filled circle at each point (measurements).
    Points,
}

/// One named set of (x, y) points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// The legend entry.
    pub label: String,
    /// The points; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub style: Style,
    /// The colour (default: the next of the palette).
    pub colour: Option<RGBColor>,
    /// Line width, pixels.
    pub width: u32,
    /// A dashed line (references, so they read apart from measurements).
    pub dashed: bool,
}

impl Series {
    /// A series drawn as a line.
    pub fn line(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.into(),
            points,
            style: Style::Line,
            colour: None,
            width: 2,
            dashed: false,
        }
    }

    /// A series drawn as markers.
    pub fn points(label: impl Into<String>, points: Vec<(f64, f64)>) -> Series {
        Series {
            style: Style::Points,
            ..Series::line(label, points)
        }
    }

    /// The same series in a given colour.
    pub fn coloured(self, colour: RGBColor) -> Series {
        Series {
            colour: Some(colour),
            ..self
        }
    }

    /// The same series with a line this wide.
    pub fn width(self, width: u32) -> Series {
        Series { width, ..self }
    }

    /// The same series dashed.
    pub fn dashed(self) -> Series {
        Series {
            dashed: true,
            ..self
        }
    }
}

/// Each engine's colour, the same in every plot (references are black).
pub fn engine_colour(engine: &str) -> RGBColor {
    match engine {
        "native" => COLOURS[0],
        "liggghts" => COLOURS[1],
        "yade" => COLOURS[2],
        "lammps" => COLOURS[4],
        _ => BLACK,
    }
}

/// Colours given to the series in order (then repeated).
const COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
];

/// A drawing error as an I/O error.
pub fn to_io<E: std::fmt::Display>(e: E) -> io::Error {
    io::Error::other(format!("plot: {e}"))
}

/// Writes a PNG atomically: `draw` renders into a sibling temporary (a name from
/// [`temporary_path`] with `.png` appended, since the encoder picks the format from the
/// extension), which is renamed onto `path` when it succeeds and removed when it fails.
pub fn write_png(path: &Path, draw: impl FnOnce(&Path) -> io::Result<()>) -> io::Result<()> {
    let mut tmp = temporary_path(path).into_os_string();
    tmp.push(".png");
    let tmp = PathBuf::from(tmp);
    let result = draw(&tmp).and_then(|()| commit(&tmp, path));
    if result.is_err() {
        // The temporary may not exist (the drawing failed before saving); nothing to report.
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// One bar per label, the value written above it (the mill's power per engine), each bar in its
/// engine's colour ([`engine_colour`]: black for a label that is no engine).
pub fn bar_chart(
    path: &Path,
    title: &str,
    y_label: &str,
    unit: &str,
    bars: &[(&str, f64)],
) -> io::Result<()> {
    let top = bars.iter().map(|b| b.1).fold(0.0, f64::max) * 1.15;
    write_png(path, |file| {
        let root = BitMapBackend::new(file, (700, 450)).into_drawing_area();
        root.fill(&WHITE).map_err(to_io)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..bars.len() as f64, 0.0..top.max(1e-12))
            .map_err(to_io)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(y_label)
            .axis_desc_style(("sans-serif", 18))
            .label_style(("sans-serif", 16))
            .draw()
            .map_err(to_io)?;
        chart
            .draw_series(bars.iter().enumerate().map(|(i, (label, v))| {
                let x = i as f64;
                Rectangle::new(
                    [(x + 0.2, 0.0), (x + 0.8, *v)],
                    engine_colour(label).filled(),
                )
            }))
            .map_err(to_io)?;
        chart
            .draw_series(bars.iter().enumerate().map(|(i, (label, v))| {
                Text::new(
                    format!("{label}: {v:.4} {unit}"),
                    (i as f64 + 0.22, v * 1.03 + 0.01 * top),
                    ("sans-serif", 16),
                )
            }))
            .map_err(to_io)?;
        root.present().map_err(to_io)
    })
}

/// The range covering `values` with 5 % margins; a single value gets ±1 (or ±5 % of itself).
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()) {
        let half = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - half, hi + half);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// A tick label with the digits the axis' span needs: plotters' default prints every tick of a
/// span of 1e-5 (a difference plot) as "0.0". Fixed decimals for spans of a thousandth and more,
/// scientific notation below that or for large numbers.
fn tick(v: f64, span: f64) -> String {
    // Plotters puts up to about a dozen labels on an axis: resolve a twentieth of the span.
    let step = span / 20.0;
    if !(step.is_finite() && step > 0.0) {
        return format!("{v}");
    }
    // Plotters' tick at zero may carry rounding (-2e-22 on a span of 3e-6).
    if v.abs() < 1e-9 * step {
        return "0".to_string();
    }
    let magnitude = v.abs().max(step);
    if step < 1e-4 || magnitude >= 1e5 {
        let digits = ((magnitude / step).log10().ceil().max(1.0) as usize).min(8);
        return format!("{v:.digits$e}");
    }
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// The corner of the plot whose box (40 % of the width, 30 % of the height) holds the fewest
/// points, for the legend.
fn emptiest_corner(points: &[(f64, f64)], x: (f64, f64), y: (f64, f64)) -> SeriesLabelPosition {
    let u = |v: f64, (a, b): (f64, f64)| (v - a) / (b - a);
    let count = |left: bool, top: bool| {
        points
            .iter()
            .filter(|p| {
                let (px, py) = (u(p.0, x), u(p.1, y));
                let in_x = if left { px < 0.4 } else { px > 0.6 };
                let in_y = if top { py > 0.7 } else { py < 0.3 };
                in_x && in_y
            })
            .count()
    };
    [
        (false, true, SeriesLabelPosition::UpperRight),
        (true, true, SeriesLabelPosition::UpperLeft),
        (false, false, SeriesLabelPosition::LowerRight),
        (true, false, SeriesLabelPosition::LowerLeft),
    ]
    .into_iter()
    .min_by_key(|(l, t, _)| count(*l, *t))
    .map_or(SeriesLabelPosition::UpperRight, |c| c.2)
}

/// Writes a chart of `series` to `path` as a PNG of [`SIZE`] pixels, atomically.
///
/// The axes cover all finite points with a 5 % margin. Lines are drawn first and markers on
/// top, so measurements stay visible over a reference curve. The legend goes to the corner with
/// the fewest points.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> io::Result<()> {
    write_png(path, |tmp| draw(tmp, title, x_label, y_label, series))
}

fn draw(
    file: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> io::Result<()> {
    let finite = |s: &Series| -> Vec<(f64, f64)> {
        s.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect()
    };
    let data: Vec<Vec<(f64, f64)>> = series.iter().map(finite).collect();
    let (x0, x1) = padded_range(data.iter().flatten().map(|p| p.0));
    let (y0, y1) = padded_range(data.iter().flatten().map(|p| p.1));
    let all: Vec<(f64, f64)> = data.iter().flatten().copied().collect();

    let root = BitMapBackend::new(file, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(to_io)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 26))
        .margin(15)
        .x_label_area_size(55)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(to_io)?;
    draw_mesh(&mut chart, x_label, y_label, (x0, x1), (y0, y1))?;
    draw_series(&mut chart, series, &data)?;
    chart
        .configure_series_labels()
        .position(emptiest_corner(&all, (x0, x1), (y0, y1)))
        .label_font(("sans-serif", 17))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(to_io)?;
    root.present().map_err(to_io)?;
    Ok(())
}

/// A chart of [`line_chart`]: f64 axes on a PNG.
type Chart<'a, 'b> =
    ChartContext<'a, BitMapBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The axes' grid, ticks (with the digits the ranges `x` and `y` need) and labels.
fn draw_mesh(
    chart: &mut Chart,
    x_label: &str,
    y_label: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> io::Result<()> {
    let (x_tick, y_tick) = (|v: &f64| tick(*v, x1 - x0), |v: &f64| tick(*v, y1 - y0));
    chart
        .configure_mesh()
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style(("sans-serif", 20))
        .label_style(("sans-serif", 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(to_io)
}

/// Draws every series over its finite points `data`: the lines first, then the markers, each
/// in the legend unless its label is empty.
fn draw_series(chart: &mut Chart, series: &[Series], data: &[Vec<(f64, f64)>]) -> io::Result<()> {
    let order = series
        .iter()
        .enumerate()
        .filter(|(_, s)| s.style == Style::Line)
        .chain(
            series
                .iter()
                .enumerate()
                .filter(|(_, s)| s.style == Style::Points),
        );
    // Markers shrink from one series to the next, so values that coincide (engines that agree
    // to the last digit) show as concentric dots instead of hiding each other.
    let mut marker = 10;
    for (k, s) in order {
        let colour = s.colour.unwrap_or(COLOURS[k % COLOURS.len()]);
        let pts = data[k].clone();
        match s.style {
            Style::Line => {
                let stroke = colour.stroke_width(s.width);
                let drawn = if s.dashed {
                    chart.draw_series(DashedLineSeries::new(pts, 10, 6, stroke))
                } else {
                    chart.draw_series(LineSeries::new(pts, stroke))
                }
                .map_err(to_io)?;
                // An unlabelled series (one seed of several) stays out of the legend.
                if !s.label.is_empty() {
                    drawn
                        .label(s.label.as_str())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], stroke));
                }
            }
            Style::Points => {
                let r = marker;
                marker = (marker - 3).max(3);
                let drawn = chart
                    .draw_series(pts.into_iter().map(|p| Circle::new(p, r, colour.filled())))
                    .map_err(to_io)?;
                if !s.label.is_empty() {
                    drawn
                        .label(s.label.as_str())
                        .legend(move |(x, y)| Circle::new((x + 12, y), r.min(7), colour.filled()));
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_png() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("chart.png");
        let line: Vec<(f64, f64)> = (0..50)
            .map(|k| (k as f64, (k as f64 / 8.0).sin()))
            .collect();
        let marks: Vec<(f64, f64)> = (0..10)
            .map(|k| (5.0 * k as f64, (5.0 * k as f64 / 8.0).sin() + 0.05))
            .chain([(f64::NAN, 0.0)])
            .collect();
        line_chart(
            &path,
            "test chart",
            "x",
            "y",
            &[Series::line("sin", line), Series::points("marks", marks)],
        )
        .unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert!(bytes.starts_with(&[0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a]));
        // Only the final file is left in the folder.
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[test]
    fn legend_avoids_the_data() {
        let pts = [(0.9, 0.9), (0.95, 0.95), (0.1, 0.1), (0.9, 0.1)];
        assert!(matches!(
            emptiest_corner(&pts, (0.0, 1.0), (0.0, 1.0)),
            SeriesLabelPosition::UpperLeft
        ));
    }

    #[test]
    fn ticks_resolve_the_span() {
        assert_eq!(tick(1.0e-5, 2.5e-5), "1.0e-5");
        assert_eq!(tick(0.0, 2.5e-5), "0");
        assert_eq!(tick(-2.1e-22, 3.0e-6), "0");
        assert_eq!(tick(1.27e-3, 1.3e-4), "1.270e-3");
        assert_eq!(tick(0.25, 0.65), "0.25");
        assert_eq!(tick(150.0, 100.0), "150");
    }

    #[test]
    fn degenerate_ranges() {
        assert_eq!(padded_range([2.0, 2.0].into_iter()), (1.9, 2.1));
        assert_eq!(padded_range([0.0].into_iter()), (-1.0, 1.0));
        assert_eq!(padded_range(std::iter::empty()), (0.0, 1.0));
        let (a, b) = padded_range([0.0, 10.0, f64::NAN].into_iter());
        assert!((a + 0.5).abs() < 1e-12 && (b - 10.5).abs() < 1e-12);
    }
}
