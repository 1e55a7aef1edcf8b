//! SVG line charts of one or more mean curves, each with an optional translucent mean ± std band:
//! a run's entropy and explored-share curves and a sweep report's per-scenario comparisons.
//!
//! plotters draws the axes, labels, legend and title; the data are prepared here first. Points with
//! a non-finite x or mean are dropped (a line connects its neighbours), a band is drawn over each
//! maximal run of remaining points that have a finite std, and everything is clipped to the axes
//! in data coordinates, since plotters itself does not clip (with a fixed `y_range`, data outside
//! it would otherwise be drawn over the axis labels).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::palette::series_colour;
use super::{PlotError, write_file};

/// Size of every chart, px.
pub const CHART_SIZE: (u32, u32) = (800, 500);

/// Share of the data span added on each side of a fitted y range, so that no curve runs along
/// the frame.
const Y_MARGIN: f64 = 0.05;
/// Opacity of a std band: light enough for eight overlapping bands to stay readable.
const BAND_OPACITY: f64 = 0.18;
const LINE_WIDTH: u32 = 2;

/// One sample of a curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandPoint {
    pub x: f64,
    pub mean: f64,
    /// Standard deviation around `mean`; `None` (or non-finite) draws no band here.
    pub std: Option<f64>,
}

/// One named curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    pub name: String,
    pub points: Vec<BandPoint>,
}

/// A chart: its texts, its series (series `i` in palette colour `i`) and optionally a fixed y range.
#[derive(Debug, Clone, Copy)]
pub struct LineChart<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [Band],
    /// `None`: fit the data (mean ± std) with a margin.
    pub y_range: Option<(f64, f64)>,
}

/// The chart as an SVG document of [`CHART_SIZE`].
///
/// No data at all (no series, or only non-finite points) gives empty axes over [0, 1] (or
/// `y_range`) with the legend still naming the series; an invalid `y_range` (non-finite or not
/// min < max) is an error, as is data whose span overflows.
pub fn line_chart_svg(chart: &LineChart) -> Result<String, PlotError> {
    let prepared: Vec<Prepared> = chart.series.iter().map(Prepared::new).collect();
    let x = fit_x(&prepared)?;
    let y = match chart.y_range {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi && (hi - lo).is_finite() => {
            (lo, hi)
        }
        Some((lo, hi)) => return Err(PlotError::YRange(lo, hi)),
        None => fit_y(&prepared)?,
    };
    let frame = Frame { x, y };
    let clipped: Vec<Clipped> = prepared.iter().map(|p| p.clip(&frame)).collect();

    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, CHART_SIZE).into_drawing_area();
        draw(&root, chart, &frame, &clipped).map_err(|e| PlotError::Draw(e.to_string()))?;
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    Ok(svg)
}

/// Writes [`line_chart_svg`]'s document to `path`.
pub fn write_line_chart_svg(path: &Path, chart: &LineChart) -> Result<(), PlotError> {
    write_file(path, line_chart_svg(chart)?.as_bytes())
}

/// The data rectangle: x and y ranges, each with min < max.
struct Frame {
    x: (f64, f64),
    y: (f64, f64),
}

impl Frame {
    fn bounds(&self) -> [f64; 4] {
        [self.x.0, self.y.0, self.x.1, self.y.1]
    }
}

/// A series' drawable data, before clipping.
struct Prepared<'a> {
    name: &'a str,
    /// The finite (x, mean) points, in order.
    line: Vec<(f64, f64)>,
    /// Runs of ≥ 2 consecutive line points with a finite std: (x, mean − std, mean + std).
    bands: Vec<Vec<(f64, f64, f64)>>,
}

impl<'a> Prepared<'a> {
    fn new(band: &'a Band) -> Self {
        let mut line = Vec::new();
        let mut bands = Vec::new();
        let mut run: Vec<(f64, f64, f64)> = Vec::new();
        for p in band
            .points
            .iter()
            .filter(|p| p.x.is_finite() && p.mean.is_finite())
        {
            line.push((p.x, p.mean));
            // A negative std is read as its size; one whose bounds overflow is no band.
            let bounds = p
                .std
                .map(f64::abs)
                .map(|s| (p.mean - s, p.mean + s))
                .filter(|(lo, hi)| lo.is_finite() && hi.is_finite());
            match bounds {
                Some((lo, hi)) => run.push((p.x, lo, hi)),
                None => flush(&mut run, &mut bands),
            }
        }
        flush(&mut run, &mut bands);
        Self {
            name: &band.name,
            line,
            bands,
        }
    }

    /// Everything drawn, clipped to `frame`: lines as polylines, bands as polygons.
    fn clip(&self, frame: &Frame) -> Clipped {
        let bounds = frame.bounds();
        let mut lines: Vec<Vec<(f64, f64)>> = Vec::new();
        let mut current: Vec<(f64, f64)> = Vec::new();
        for w in self.line.windows(2) {
            match clip_segment(w[0], w[1], bounds) {
                Some((a, b)) => {
                    if current.last() != Some(&a) {
                        if current.len() >= 2 {
                            lines.push(std::mem::take(&mut current));
                        }
                        current.clear();
                        current.push(a);
                    }
                    current.push(b);
                }
                None => {
                    if current.len() >= 2 {
                        lines.push(std::mem::take(&mut current));
                    }
                    current.clear();
                }
            }
        }
        if current.len() >= 2 {
            lines.push(current);
        }
        // A lone point would be an invisible zero-length line: show it as a dot.
        let dots = match self.line.as_slice() {
            [p] if inside(*p, bounds) => vec![*p],
            _ => Vec::new(),
        };
        let polygons = self
            .bands
            .iter()
            .filter_map(|run| {
                // Upper edge forward, lower edge back: one simple polygon per run.
                let ring: Vec<(f64, f64)> = run
                    .iter()
                    .map(|&(x, _, hi)| (x, hi))
                    .chain(run.iter().rev().map(|&(x, lo, _)| (x, lo)))
                    .collect();
                let clipped = clip_polygon(&ring, bounds);
                (clipped.len() >= 3).then_some(clipped)
            })
            .collect();
        Clipped {
            name: self.name.replace(['\n', '\r'], " "),
            lines,
            dots,
            polygons,
        }
    }
}

fn flush(run: &mut Vec<(f64, f64, f64)>, bands: &mut Vec<Vec<(f64, f64, f64)>>) {
    if run.len() >= 2 {
        bands.push(std::mem::take(run));
    }
    run.clear();
}

/// A series as drawn.
struct Clipped {
    /// Legend text on one line (plotters' legend lays out one entry per text line).
    name: String,
    lines: Vec<Vec<(f64, f64)>>,
    dots: Vec<(f64, f64)>,
    polygons: Vec<Vec<(f64, f64)>>,
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &LineChart,
    frame: &Frame,
    series: &[Clipped],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let mut builder = ChartBuilder::on(root);
    builder
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80);
    if !chart.title.is_empty() {
        builder.caption(chart.title, ("sans-serif", 22));
    }
    let mut ctx = builder.build_cartesian_2d(frame.x.0..frame.x.1, frame.y.0..frame.y.1)?;

    // Own tick labels: a fixed number of decimals per axis (from its span) reads better than
    // plotters' shortest representation, which varies from tick to tick.
    let (x_range, y_range) = (frame.x, frame.y);
    let x_fmt = move |v: &f64| tick_label(*v, x_range);
    let y_fmt = move |v: &f64| tick_label(*v, y_range);
    ctx.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        // Grid lines at the ticks only: ten minor lines per tick (plotters' default) crowd out
        // the data.
        .max_light_lines(0)
        .bold_line_style(RGBColor(225, 225, 225))
        .draw()?;

    // All bands before any line, so that no band veils another series' line.
    for (i, s) in series.iter().enumerate() {
        let fill = colour(i).mix(BAND_OPACITY).filled();
        ctx.draw_series(s.polygons.iter().map(|p| Polygon::new(p.clone(), fill)))?;
    }
    for (i, s) in series.iter().enumerate() {
        let stroke = colour(i).stroke_width(LINE_WIDTH);
        ctx.draw_series(
            s.dots
                .iter()
                .map(|&p| Circle::new(p, 3, colour(i).filled())),
        )?;
        ctx.draw_series(s.lines.iter().map(|l| PathElement::new(l.clone(), stroke)))?
            .label(s.name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], stroke));
    }

    if !series.is_empty() {
        ctx.configure_series_labels()
            .position(legend_position(frame, series))
            .label_font(("sans-serif", 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    Ok(())
}

fn colour(i: usize) -> RGBColor {
    let [r, g, b] = series_colour(i);
    RGBColor(r, g, b)
}

/// The x range of all finite points; [0, 1] without any.
fn fit_x(series: &[Prepared]) -> Result<(f64, f64), PlotError> {
    let xs = series.iter().flat_map(|s| s.line.iter().map(|p| p.0));
    span_or_unit("x", xs, 0.0)
}

/// The y range of all means and band edges, widened by [`Y_MARGIN`]; [0, 1] without any.
fn fit_y(series: &[Prepared]) -> Result<(f64, f64), PlotError> {
    let ys = series.iter().flat_map(|s| {
        s.line
            .iter()
            .map(|p| p.1)
            .chain(s.bands.iter().flatten().flat_map(|&(_, lo, hi)| [lo, hi]))
    });
    span_or_unit("y", ys, Y_MARGIN)
}

/// `[min, max]` of `values` widened by `margin` of the span on each side. A span of (nearly)
/// zero, which plotters cannot scale, is widened to 5 % of the value (at least ±0.5) around it.
fn span_or_unit(
    axis: &'static str,
    values: impl Iterator<Item = f64>,
    margin: f64,
) -> Result<(f64, f64), PlotError> {
    let (min, max) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if min > max {
        return Ok((0.0, 1.0));
    }
    let span = max - min;
    let mid = min / 2.0 + max / 2.0;
    let range = if span <= mid.abs() * 1e-9 || span < 1e-12 {
        let half = (mid.abs() * 0.05).max(0.5);
        (mid - half, mid + half)
    } else {
        (min - margin * span, max + margin * span)
    };
    if range.0.is_finite() && range.1.is_finite() && (range.1 - range.0).is_finite() {
        Ok(range)
    } else {
        Err(PlotError::DataRange { axis, min, max })
    }
}

/// A tick label on an axis over `range`, with as many decimals as a tenth of its span needs, so
/// that all of an axis' labels have the same form; scientific notation (with as many digits)
/// when the axis' values are too large or too small for that to read well.
fn tick_label(v: f64, (lo, hi): (f64, f64)) -> String {
    let step = (hi - lo) / 10.0;
    let scale = lo.abs().max(hi.abs());
    let text = if (1e-3..1e6).contains(&scale) {
        let decimals = (-step.log10()).ceil().clamp(0.0, 6.0) as usize;
        format!("{v:.decimals$}")
    } else {
        let digits = (scale / step).log10().ceil().clamp(1.0, 8.0) as usize;
        format!("{v:.digits$e}")
    };
    // "-0.0" for a tick a rounding error below zero.
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        _ => text,
    }
}

/// Which corner the legend goes in: the one with the least data under it, so that it hides as
/// little as possible (ties: upper right, upper left, lower right, lower left).
fn legend_position(frame: &Frame, series: &[Clipped]) -> SeriesLabelPosition {
    // The legend's extent as a share of the ~690 × 390 px plot, as plotters lays it out (about
    // 18 px per entry and 7 px per character of the longest name, plus margins and sample),
    // with a few pixels to spare so that a curve does not graze the box.
    let longest = series.iter().map(|s| s.name.len()).max().unwrap_or(0);
    let w = ((50.0 + 7.5 * longest as f64) / 690.0).min(1.0);
    let h = ((30.0 + 18.0 * series.len() as f64) / 390.0).min(1.0);
    let corners = [
        (
            SeriesLabelPosition::UpperRight,
            [1.0 - w, 1.0 - h, 1.0, 1.0],
        ),
        (SeriesLabelPosition::UpperLeft, [0.0, 1.0 - h, w, 1.0]),
        (SeriesLabelPosition::LowerRight, [1.0 - w, 0.0, 1.0, h]),
        (SeriesLabelPosition::LowerLeft, [0.0, 0.0, w, h]),
    ];
    let (sx, sy) = (frame.x.1 - frame.x.0, frame.y.1 - frame.y.0);
    let unit = |(x, y): (f64, f64)| ((x - frame.x.0) / sx, (y - frame.y.0) / sy);
    // Data samples: polygon vertices, dots and points along each line segment (vertices alone
    // would miss a long straight stretch through a corner).
    let mut samples = Vec::new();
    for s in series {
        samples.extend(s.polygons.iter().flatten().map(|&p| unit(p)));
        samples.extend(s.dots.iter().map(|&p| unit(p)));
        for l in &s.lines {
            for seg in l.windows(2) {
                let (a, b) = (unit(seg[0]), unit(seg[1]));
                for k in 0..=8 {
                    let t = f64::from(k) / 8.0;
                    samples.push((a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1)));
                }
            }
        }
    }
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for (position, [x0, y0, x1, y1]) in corners {
        let n = samples
            .iter()
            .filter(|(x, y)| (x0..=x1).contains(x) && (y0..=y1).contains(y))
            .count();
        if n < best.0 {
            best = (n, position);
        }
    }
    best.1
}

fn inside((x, y): (f64, f64), [xmin, ymin, xmax, ymax]: [f64; 4]) -> bool {
    (xmin..=xmax).contains(&x) && (ymin..=ymax).contains(&y)
}

/// Liang–Barsky: the part of a–b inside `[xmin, ymin, xmax, ymax]`, or `None`.
fn clip_segment(
    a: (f64, f64),
    b: (f64, f64),
    [xmin, ymin, xmax, ymax]: [f64; 4],
) -> Option<((f64, f64), (f64, f64))> {
    let d = (b.0 - a.0, b.1 - a.1);
    if !(d.0.is_finite() && d.1.is_finite()) {
        return None;
    }
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (p, q) in [
        (-d.0, a.0 - xmin),
        (d.0, xmax - a.0),
        (-d.1, a.1 - ymin),
        (d.1, ymax - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    // Touching the frame at one point (often only by rounding) draws nothing.
    if t0 >= t1 {
        return None;
    }
    // The ends themselves when not cut, so that consecutive segments share their vertex exactly;
    // clamped all the same, as rounding can put an end just outside (by far, if the segment is
    // vast next to the frame), and plotters overflows on a point many spans away.
    let at = |t: f64| {
        let p = if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            (a.0 + t * d.0, a.1 + t * d.1)
        };
        (p.0.clamp(xmin, xmax), p.1.clamp(ymin, ymax))
    };
    Some((at(t0), at(t1)))
}

/// Sutherland–Hodgman: `ring` clipped to the rectangle (a band is a simple polygon, for which the
/// result is right up to zero-width slivers along the frame, which draw as nothing).
fn clip_polygon(ring: &[(f64, f64)], [xmin, ymin, xmax, ymax]: [f64; 4]) -> Vec<(f64, f64)> {
    // Each edge: is a point inside, and where does a–b cross the edge's line.
    type Inside = fn((f64, f64), f64) -> bool;
    type Cross = fn((f64, f64), (f64, f64), f64) -> (f64, f64);
    fn at_x(a: (f64, f64), b: (f64, f64), x: f64) -> (f64, f64) {
        let t = (x - a.0) / (b.0 - a.0);
        (x, a.1 + t * (b.1 - a.1))
    }
    fn at_y(a: (f64, f64), b: (f64, f64), y: f64) -> (f64, f64) {
        let t = (y - a.1) / (b.1 - a.1);
        (a.0 + t * (b.0 - a.0), y)
    }
    let edges: [(Inside, Cross, f64); 4] = [
        (|p, v| p.0 >= v, at_x, xmin),
        (|p, v| p.0 <= v, at_x, xmax),
        (|p, v| p.1 >= v, at_y, ymin),
        (|p, v| p.1 <= v, at_y, ymax),
    ];
    let mut out = ring.to_vec();
    for (is_inside, cross, v) in edges {
        let input = std::mem::take(&mut out);
        let Some(&last) = input.last() else {
            break;
        };
        let mut prev = last;
        for &cur in &input {
            match (is_inside(cur, v), is_inside(prev, v)) {
                (true, true) => out.push(cur),
                (true, false) => {
                    out.push(cross(prev, cur, v));
                    out.push(cur);
                }
                (false, true) => out.push(cross(prev, cur, v)),
                (false, false) => {}
            }
            prev = cur;
        }
    }
    // Crossings of vast edges can be NaN (∞ · 0) or land outside by rounding: drop the former,
    // clamp the latter (plotters overflows on a point many spans off the frame).
    out.retain(|p| p.0.is_finite() && p.1.is_finite());
    for p in &mut out {
        *p = (p.0.clamp(xmin, xmax), p.1.clamp(ymin, ymax));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_fit_the_data_and_degenerate_ones_widen() {
        assert_eq!(
            span_or_unit("x", [2.0, 4.0].into_iter(), 0.0).unwrap(),
            (2.0, 4.0)
        );
        assert_eq!(
            span_or_unit("y", [0.0, 10.0].into_iter(), 0.05).unwrap(),
            (-0.5, 10.5)
        );
        assert_eq!(
            span_or_unit("x", [3.0].into_iter(), 0.0).unwrap(),
            (2.5, 3.5)
        );
        assert_eq!(
            span_or_unit("x", [100.0].into_iter(), 0.0).unwrap(),
            (95.0, 105.0)
        );
        assert_eq!(
            span_or_unit("x", std::iter::empty(), 0.0).unwrap(),
            (0.0, 1.0)
        );
        assert!(matches!(
            span_or_unit("y", [-f64::MAX, f64::MAX].into_iter(), 0.05),
            Err(PlotError::DataRange { axis: "y", .. })
        ));
    }

    #[test]
    fn tick_labels_have_the_axis_decimals() {
        assert_eq!(tick_label(0.5, (0.0, 1.0)), "0.5");
        assert_eq!(tick_label(1.0, (0.0, 1.0)), "1.0");
        assert_eq!(tick_label(0.25, (0.2, 0.7)), "0.25");
        assert_eq!(tick_label(20.0, (0.0, 100.0)), "20");
        assert_eq!(tick_label(-1e-17, (-1.0, 1.0)), "0.0");
        assert_eq!(tick_label(2.5e7, (0.0, 1e8)), "2.5e7");
        assert_eq!(
            tick_label(1_000_004.0, (999_990.0, 1_000_010.0)),
            "1.000004e6"
        );
        assert_eq!(tick_label(2e-4, (0.0, 1e-3)), "0.0002");
        assert_eq!(tick_label(2e-4, (0.0, 5e-4)), "2.0e-4");
    }

    #[test]
    fn polygons_are_clipped_to_the_frame() {
        let square = [(-1.0, -1.0), (2.0, -1.0), (2.0, 2.0), (-1.0, 2.0)];
        let mut clipped = clip_polygon(&square, [0.0, 0.0, 1.0, 1.0]);
        clipped.sort_by(|a, b| a.partial_cmp(b).unwrap());
        clipped.dedup();
        assert_eq!(
            clipped,
            vec![(0.0, 0.0), (0.0, 1.0), (1.0, 0.0), (1.0, 1.0)]
        );
        assert!(clip_polygon(&square, [5.0, 5.0, 6.0, 6.0]).is_empty());
    }

    #[test]
    fn lines_are_split_where_they_leave_the_frame() {
        let band = Band {
            name: "a".into(),
            points: [(0.0, 0.5), (1.0, 2.0), (2.0, 0.5), (3.0, 0.5)]
                .iter()
                .map(|&(x, mean)| BandPoint { x, mean, std: None })
                .collect(),
        };
        let frame = Frame {
            x: (0.0, 3.0),
            y: (0.0, 1.0),
        };
        let c = Prepared::new(&band).clip(&frame);
        let close = |got: &[(f64, f64)], want: &[(f64, f64)]| {
            got.len() == want.len()
                && got
                    .iter()
                    .zip(want)
                    .all(|(g, w)| (g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12)
        };
        assert_eq!(c.lines.len(), 2);
        assert!(
            close(&c.lines[0], &[(0.0, 0.5), (1.0 / 3.0, 1.0)]),
            "{:?}",
            c.lines
        );
        assert!(
            close(&c.lines[1], &[(5.0 / 3.0, 1.0), (2.0, 0.5), (3.0, 0.5)]),
            "{:?}",
            c.lines
        );
    }
}
