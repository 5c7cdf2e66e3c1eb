//! Plot helpers on plotters: line charts and heat maps, PNG (bitmap backend) or
//! SVG chosen by the file extension. Every file is written atomically: drawn into
//! memory, then saved through [`crate::io::write_atomic`].

use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Series with more points than this are drawn with a 1-pixel line (see `draw_lines!`).
const DENSE_POINTS: usize = 1500;

/// Pixel size of every figure.
pub const SIZE: (u32, u32) = (1000, 700);

/// One line of a line chart.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points `(x, y)`; non-finite points break the line.
    pub points: Vec<(f64, f64)>,
    /// Colour index into [`palette`].
    pub color: usize,
    /// Dashed (drawn as points) instead of solid.
    pub dashed: bool,
}

impl Series {
    /// A solid series.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Self {
        Self {
            label: label.into(),
            points,
            color,
            dashed: false,
        }
    }

    /// The same series dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
}

/// A line chart description.
#[derive(Debug, Clone)]
pub struct LineChart<'a> {
    /// Title at the top.
    pub title: &'a str,
    /// X axis label, with unit.
    pub x_label: &'a str,
    /// Y axis label, with unit.
    pub y_label: &'a str,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// The lines.
    pub series: &'a [Series],
}

/// The colours used for series, in order: ten, one for each controller kind of a figure
/// that shows them all (with eight, the ninth and tenth repeated the first two).
pub fn palette(i: usize) -> RGBColor {
    const P: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
    ];
    P[i % P.len()]
}

/// The corner of the plot with the fewest data points in it (a box of 35 % of the width
/// and 45 % of the height), for the legend; the upper right on a tie. The x axis is
/// taken in logarithms when `log_x`.
fn legend_corner(series: &[Series], x: (f64, f64), y: (f64, f64), log_x: bool) -> SeriesLabelPosition {
    let fx = |v: f64| {
        if log_x {
            (v.ln() - x.0.ln()) / (x.1.ln() - x.0.ln())
        } else {
            (v - x.0) / (x.1 - x.0)
        }
    };
    let fy = |v: f64| (v - y.0) / (y.1 - y.0);
    // Upper right, upper left, lower right, lower left.
    let mut counts = [0usize; 4];
    for &(px, py) in series.iter().flat_map(|s| s.points.iter()) {
        let (u, w) = (fx(px), fy(py));
        if !(u.is_finite() && w.is_finite()) {
            continue;
        }
        let (right, left, top, bottom) = (u > 0.65, u < 0.35, w > 0.55, w < 0.45);
        counts[0] += usize::from(right && top);
        counts[1] += usize::from(left && top);
        counts[2] += usize::from(right && bottom);
        counts[3] += usize::from(left && bottom);
    }
    match (0..4).min_by_key(|&i| (counts[i], i)) {
        Some(1) => SeriesLabelPosition::UpperLeft,
        Some(2) => SeriesLabelPosition::LowerRight,
        Some(3) => SeriesLabelPosition::LowerLeft,
        _ => SeriesLabelPosition::UpperRight,
    }
}

/// Draws onto a backend area, then hands the finished bytes to `save`.
fn render(
    path: &Path,
    draw: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> Result<()>,
    draw_svg: impl Fn(&DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<()> {
    crate::fonts::register();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "svg" => {
            let mut text = String::new();
            {
                let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
                draw_svg(&root)?;
                root.present()
                    .map_err(|e| anyhow!("cannot draw {}: {e}", path.display()))?;
            }
            crate::io::write_atomic(path, text.as_bytes())
        }
        "png" => {
            let mut buf = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut buf, SIZE).into_drawing_area();
                draw(&root)?;
                root.present()
                    .map_err(|e| anyhow!("cannot draw {}: {e}", path.display()))?;
            }
            crate::io::write_atomic(path, &encode_png(&buf, SIZE)?)
        }
        other => Err(anyhow!(
            "cannot plot to {}: unknown extension '{other}', expected .png or .svg",
            path.display()
        )),
    }
}

/// An 8-bit RGB buffer (as plotters' `BitMapBackend::with_buffer` draws it) encoded
/// as PNG in memory, so that the file can be written whole or not at all.
pub(crate) fn encode_png(rgb: &[u8], (width, height): (u32, u32)) -> Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut encoder = png::Encoder::new(&mut out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    // Adaptive per-row filtering, as the image crate used: the default single Sub
    // filter makes these flat-coloured charts 2–4× larger.
    encoder.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
    let mut writer = encoder.write_header().context("cannot encode PNG")?;
    writer.write_image_data(rgb).context("cannot encode PNG")?;
    writer.finish().context("cannot encode PNG")?;
    Ok(out)
}

fn ranges(series: &[Series]) -> ((f64, f64), (f64, f64)) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(px, py) in &s.points {
            if px.is_finite() && py.is_finite() {
                x = (x.0.min(px), x.1.max(px));
                y = (y.0.min(py), y.1.max(py));
            }
        }
    }
    let pad = |r: (f64, f64)| {
        if !r.0.is_finite() {
            (0.0, 1.0)
        } else if r.1 - r.0 <= f64::EPSILON * r.0.abs().max(1.0) {
            (r.0 - 0.5 - r.0.abs() * 0.05, r.1 + 0.5 + r.1.abs() * 0.05)
        } else {
            let d = 0.04 * (r.1 - r.0);
            (r.0 - d, r.1 + d)
        }
    };
    (pad(x), pad(y))
}

macro_rules! draw_lines {
    ($root:expr, $chart:expr) => {{
        let c = $chart;
        let root = $root;
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let ((x0, x1), (y0, y1)) = ranges(c.series);
        // A logarithmic axis starts at the smallest positive x.
        let (lx0, lx1) = if c.log_x {
            let lo = c
                .series
                .iter()
                .flat_map(|s| s.points.iter())
                .map(|p| p.0)
                .filter(|x| *x > 0.0)
                .fold(f64::INFINITY, f64::min);
            let lo = if lo.is_finite() { lo } else { 1e-3 };
            (lo, x1.max(lo * 10.0))
        } else {
            (x0, x1)
        };
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(c.title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80);
        // Wide strokes are rasterised as polygons with mitred joins, which throw long
        // spikes at the sharp turns of dense, noisy data; dense series get a 1-px line.
        let style = |s: &Series| {
            let width = if s.points.len() > DENSE_POINTS { 1 } else { 2 };
            ShapeStyle::from(&palette(s.color)).stroke_width(width)
        };
        macro_rules! body {
            ($ch:expr) => {{
                let mut ch = $ch;
                ch.configure_mesh()
                    .x_desc(c.x_label)
                    .y_desc(c.y_label)
                    .label_style(("sans-serif", 16))
                    .draw()
                    .map_err(|e| anyhow!("{e}"))?;
                for s in c.series {
                    let color = palette(s.color);
                    let segments = split_finite(&s.points);
                    let mut first = true;
                    for seg in segments {
                        let anno = if s.dashed {
                            ch.draw_series(DashedLineSeries::new(seg, 8, 5, style(s)))
                                .map_err(|e| anyhow!("{e}"))?
                        } else {
                            ch.draw_series(LineSeries::new(seg, style(s)))
                                .map_err(|e| anyhow!("{e}"))?
                        };
                        if first && !s.label.is_empty() {
                            anno.label(s.label.clone()).legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2))
                            });
                        }
                        first = false;
                    }
                }
                if c.series.iter().any(|s| !s.label.is_empty()) {
                    ch.configure_series_labels()
                        .background_style(WHITE.mix(0.85))
                        .border_style(BLACK)
                        .label_font(("sans-serif", 16))
                        .position(legend_corner(c.series, (lx0, lx1), (y0, y1), c.log_x))
                        .draw()
                        .map_err(|e| anyhow!("{e}"))?;
                }
            }};
        }
        if c.log_x {
            body!(builder
                .build_cartesian_2d((lx0..lx1).log_scale(), y0..y1)
                .map_err(|e| anyhow!("{e}"))?);
        } else {
            body!(builder.build_cartesian_2d(x0..x1, y0..y1).map_err(|e| anyhow!("{e}"))?);
        }
        Ok::<(), anyhow::Error>(())
    }};
}

fn split_finite(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(x, y) in points {
        if x.is_finite() && y.is_finite() {
            if let Some(last) = out.last_mut() {
                last.push((x, y));
            }
        } else if out.last().is_some_and(|l| !l.is_empty()) {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// Writes a line chart to `path` (.png or .svg).
pub fn line_chart(path: &Path, chart: &LineChart) -> Result<()> {
    render(path, |root| draw_lines!(root, chart), |root| draw_lines!(root, chart))
        .with_context(|| format!("cannot write plot {}", path.display()))
}

/// Several line charts stacked vertically in one figure.
pub fn stacked_line_charts(path: &Path, charts: &[LineChart]) -> Result<()> {
    let n = charts.len().max(1);
    render(
        path,
        |root| {
            for (area, chart) in root.split_evenly((n, 1)).iter().zip(charts) {
                draw_lines!(area, chart)?;
            }
            Ok(())
        },
        |root| {
            for (area, chart) in root.split_evenly((n, 1)).iter().zip(charts) {
                draw_lines!(area, chart)?;
            }
            Ok(())
        },
    )
    .with_context(|| format!("cannot write plot {}", path.display()))
}

/// A heat map on a regular grid with optional overlay lines.
#[derive(Debug, Clone)]
pub struct HeatMap<'a> {
    /// Title.
    pub title: &'a str,
    /// X axis label, with unit.
    pub x_label: &'a str,
    /// Y axis label, with unit.
    pub y_label: &'a str,
    /// X range.
    pub x_range: (f64, f64),
    /// Y range.
    pub y_range: (f64, f64),
    /// Cell values, row-major with `nx` columns: `values[iy * nx + ix]`; `None` = blank (white).
    pub values: &'a [Option<f64>],
    /// Number of columns.
    pub nx: usize,
    /// Overlay lines drawn on top.
    pub overlays: &'a [Series],
    /// Label of the colour bar (what the colour means).
    pub color_label: &'a str,
}

/// Viridis-like colour for `t ∈ [0, 1]`.
pub fn colormap(t: f64) -> RGBColor {
    const STOPS: [(f64, (f64, f64, f64)); 5] = [
        (0.0, (68.0, 1.0, 84.0)),
        (0.25, (59.0, 82.0, 139.0)),
        (0.5, (33.0, 145.0, 140.0)),
        (0.75, (94.0, 201.0, 98.0)),
        (1.0, (253.0, 231.0, 37.0)),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let mut out = STOPS[4].1;
    for w in STOPS.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let u = (t - t0) / (t1 - t0);
            out = (
                c0.0 + u * (c1.0 - c0.0),
                c0.1 + u * (c1.1 - c0.1),
                c0.2 + u * (c1.2 - c0.2),
            );
            break;
        }
    }
    RGBColor(out.0 as u8, out.1 as u8, out.2 as u8)
}

macro_rules! draw_heat {
    ($root:expr, $map:expr) => {{
        let m = $map;
        let root = $root;
        root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
        let (main, bar) = root.split_horizontally(SIZE.0 - 110);
        let ny = if m.nx == 0 { 0 } else { m.values.len() / m.nx };
        let finite: Vec<f64> = m.values.iter().flatten().copied().filter(|v| v.is_finite()).collect();
        let lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let (lo, hi) = if lo.is_finite() && hi > lo {
            (lo, hi)
        } else {
            (0.0, 1.0)
        };
        let mut ch = ChartBuilder::on(&main)
            .caption(m.title, ("sans-serif", 22))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(85)
            .build_cartesian_2d(m.x_range.0..m.x_range.1, m.y_range.0..m.y_range.1)
            .map_err(|e| anyhow!("{e}"))?;
        ch.configure_mesh()
            .x_desc(m.x_label)
            .y_desc(m.y_label)
            .label_style(("sans-serif", 16))
            .disable_mesh()
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        if m.nx > 0 && ny > 0 {
            let dx = (m.x_range.1 - m.x_range.0) / m.nx as f64;
            let dy = (m.y_range.1 - m.y_range.0) / ny as f64;
            ch.draw_series(m.values.iter().enumerate().filter_map(|(i, v)| {
                let v = (*v)?;
                let (ix, iy) = (i % m.nx, i / m.nx);
                let x = m.x_range.0 + ix as f64 * dx;
                let y = m.y_range.0 + iy as f64 * dy;
                Some(Rectangle::new(
                    [(x, y), (x + dx, y + dy)],
                    colormap((v - lo) / (hi - lo)).filled(),
                ))
            }))
            .map_err(|e| anyhow!("{e}"))?;
        }
        for s in m.overlays {
            let color = palette(s.color);
            let style = ShapeStyle::from(&color).stroke_width(3);
            for seg in split_finite(&s.points) {
                let seg: Vec<(f64, f64)> = seg
                    .into_iter()
                    .filter(|(x, y)| *x >= m.x_range.0 && *x <= m.x_range.1 && *y >= m.y_range.0 && *y <= m.y_range.1)
                    .collect();
                if seg.is_empty() {
                    continue;
                }
                let anno = if s.dashed {
                    ch.draw_series(DashedLineSeries::new(seg, 10, 6, style))
                        .map_err(|e| anyhow!("{e}"))?
                } else {
                    ch.draw_series(LineSeries::new(seg, style))
                        .map_err(|e| anyhow!("{e}"))?
                };
                anno.label(s.label.clone())
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
            }
        }
        if !m.overlays.is_empty() {
            ch.configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 15))
                .position(SeriesLabelPosition::UpperLeft)
                .draw()
                .map_err(|e| anyhow!("{e}"))?;
        }
        // Colour bar.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(60)
            .margin_bottom(65)
            .margin_right(10)
            .y_label_area_size(60)
            .caption(m.color_label, ("sans-serif", 13))
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(|e| anyhow!("{e}"))?;
        cb.configure_mesh()
            .disable_x_axis()
            .disable_mesh()
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| anyhow!("{e}"))?;
        let steps = 100;
        cb.draw_series((0..steps).map(|i| {
            let a = lo + (hi - lo) * i as f64 / steps as f64;
            let b = lo + (hi - lo) * (i + 1) as f64 / steps as f64;
            Rectangle::new([(0.0, a), (1.0, b)], colormap(i as f64 / steps as f64).filled())
        }))
        .map_err(|e| anyhow!("{e}"))?;
        Ok(())
    }};
}

/// Writes a heat map to `path` (.png or .svg).
pub fn heat_map(path: &Path, map: &HeatMap) -> Result<()> {
    render(path, |root| draw_heat!(root, map), |root| draw_heat!(root, map))
        .with_context(|| format!("cannot write plot {}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The legend goes to the corner the data leave empty: the upper right by default,
    /// another corner when a line runs through it (the force figures' release phase sat
    /// under the legend).
    #[test]
    fn the_legend_takes_the_emptiest_corner() {
        let line = |pts: Vec<(f64, f64)>| vec![Series::new("a", pts, 0)];
        let (x, y) = ((0.0, 1.0), (0.0, 1.0));
        let corner = |s: &[Series]| format!("{:?}", legend_corner(s, x, y, false));
        // A falling diagonal crosses the upper left and the lower right.
        let falling = line((0..=100).map(|i| (i as f64 / 100.0, 1.0 - i as f64 / 100.0)).collect());
        assert_eq!(corner(&falling), format!("{:?}", SeriesLabelPosition::UpperRight));
        // A rising one the lower left and the upper right.
        let rising = line((0..=100).map(|i| (i as f64 / 100.0, i as f64 / 100.0)).collect());
        assert_eq!(corner(&rising), format!("{:?}", SeriesLabelPosition::UpperLeft));
        // Everything high: a lower corner, the right one first.
        let high = line((0..=100).map(|i| (i as f64 / 100.0, 0.9)).collect());
        assert_eq!(corner(&high), format!("{:?}", SeriesLabelPosition::LowerRight));
        // On a logarithmic axis the fractions are of the logarithms: x from 1 to 1000 with
        // points at 1–10 only fills the left third.
        let left = line((0..=50).map(|i| (1.0 + 9.0 * i as f64 / 50.0, 0.9)).collect());
        let c = format!("{:?}", legend_corner(&left, (1.0, 1000.0), y, true));
        assert_eq!(c, format!("{:?}", SeriesLabelPosition::UpperRight));
    }

    /// The encoded PNG decodes to the same RGB pixels, at the same size.
    #[test]
    fn png_round_trip_keeps_every_pixel() {
        let (w, h) = (97u32, 31u32);
        let rgb: Vec<u8> = (0..w * h * 3).map(|i| (i * 37 % 251) as u8).collect();
        let bytes = encode_png(&rgb, (w, h)).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info().unwrap();
        let mut out = vec![0u8; reader.output_buffer_size()];
        let info = reader.next_frame(&mut out).unwrap();
        assert_eq!((info.width, info.height), (w, h));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(&out[..info.buffer_size()], &rgb[..]);
    }
}
