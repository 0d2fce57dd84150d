//! A small layer over plotters: figures are stacks of panels, each with
//! line series (solid or dashed, optionally labelled), vertical marker lines
//! and shaded time bands.

use plotters::coord::Shift;
use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::compact::{DASH_MARKER, PATH_MARKER, compact};
use crate::error::{Error, Result};

/// Line colours (Tableau 10): distinguishable and readable on white.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// Grey of the demonstrations drawn behind a reproduction.
pub(crate) const DEMO_GREY: RGBColor = RGBColor(150, 150, 150);

/// Dash pattern of dashed series, `stroke-dasharray` in pixels.
const SERIES_DASH: &str = "7 5";

/// Dash pattern of the vertical marker lines.
const VLINE_DASH: &str = "2 3";

/// Legend box width, pixels: fixed part (sample line, padding) and per
/// character of the longest label (13 px labels in DejaVu Sans).
const LEGEND_BASE_PX: f64 = 55.0;
const LEGEND_CHAR_PX: f64 = 6.0;

/// One polyline.
#[derive(Debug, Clone)]
pub(crate) struct Series {
    /// Legend text; `None` leaves it out of the legend.
    pub(crate) label: Option<String>,
    /// Points `(x, y)`; non-finite points are skipped.
    pub(crate) points: Vec<(f64, f64)>,
    pub(crate) color: RGBColor,
    pub(crate) dashed: bool,
    pub(crate) width: u32,
}

impl Series {
    /// A solid line of width 2.
    pub(crate) fn solid(label: Option<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label,
            points,
            color,
            dashed: false,
            width: 2,
        }
    }

    /// A thin dashed line.
    pub(crate) fn dashed(label: Option<String>, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label,
            points,
            color,
            dashed: true,
            width: 1,
        }
    }
}

/// A shaded band `x0..x1` over the whole height of a panel.
#[derive(Debug, Clone)]
pub(crate) struct Band {
    pub(crate) x0: f64,
    pub(crate) x1: f64,
    pub(crate) color: RGBColor,
}

/// One chart.
#[derive(Debug, Clone, Default)]
pub(crate) struct Panel {
    pub(crate) title: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) series: Vec<Series>,
    /// Vertical lines at these x (the switch instants), drawn black dotted.
    pub(crate) vlines: Vec<f64>,
    /// Legend text of the vertical lines.
    pub(crate) vline_label: Option<String>,
    pub(crate) bands: Vec<Band>,
    /// Same scale on both axes (2-D paths).
    pub(crate) equal_axes: bool,
}

/// `points` mapped by `to_px` to pixel positions and thinned for drawing:
/// non-finite points are dropped, and of each run of consecutive points in
/// one pixel column (`floor(px)`) only the first, the lowest, the highest
/// and the last are kept (in their order), then points that round to the
/// same 0.1 px as the one before. So at most 4 points per pixel column
/// (about 2 for a smooth time series sampled finer than the pixels) and
/// every peak survives: the drawing differs from the full one by less than
/// a pixel.
pub(crate) fn decimate(
    points: &[(f64, f64)],
    to_px: impl Fn((f64, f64)) -> (f64, f64),
) -> Vec<(f64, f64)> {
    let finite: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .map(to_px)
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .collect();
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut last: Option<(i64, i64)> = None;
    for run in finite.chunk_by(|a, b| column(a.0) == column(b.0)) {
        let by_y = |i: &usize, j: &usize| run[*i].1.total_cmp(&run[*j].1);
        let lowest = (0..run.len()).min_by(by_y).unwrap_or(0);
        let highest = (0..run.len()).max_by(by_y).unwrap_or(0);
        let mut keep = [0, lowest, highest, run.len() - 1];
        keep.sort_unstable();
        for &k in &keep {
            let q = tenths(run[k]);
            if last != Some(q) {
                out.push(run[k]);
                last = Some(q);
            }
        }
    }
    out
}

/// Largest distance, in pixels, between a drawn path and a point
/// [`simplify`] leaves out.
const SIMPLIFY_TOLERANCE: f64 = 0.2;

/// Distance from `p` to the segment `a`-`b`.
fn segment_distance(p: (f64, f64), a: (f64, f64), b: (f64, f64)) -> f64 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let (ex, ey) = (a.0 + t * dx - p.0, a.1 + t * dy - p.1);
    (ex * ex + ey * ey).sqrt()
}

/// Ramer-Douglas-Peucker: the fewest of `px` (ends kept) such that every
/// left-out point is within `tol` pixels of the polyline through the kept
/// ones. Peaks farther than `tol` from their neighbours' chord stay.
pub(crate) fn simplify(px: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    if px.len() < 3 {
        return px.to_vec();
    }
    let mut keep = vec![false; px.len()];
    keep[0] = true;
    keep[px.len() - 1] = true;
    let mut stack = vec![(0, px.len() - 1)];
    while let Some((i, j)) = stack.pop() {
        let mut far = (0.0, 0);
        for k in i + 1..j {
            let d = segment_distance(px[k], px[i], px[j]);
            if d > far.0 {
                far = (d, k);
            }
        }
        if far.0 > tol {
            keep[far.1] = true;
            stack.push((i, far.1));
            stack.push((far.1, j));
        }
    }
    px.iter()
        .zip(&keep)
        .filter_map(|(&p, &k)| k.then_some(p))
        .collect()
}

/// The pixel column of `x`.
fn column(x: f64) -> i64 {
    x.floor() as i64
}

/// A pixel position in whole tenths of a pixel.
fn tenths((x, y): (f64, f64)) -> (i64, i64) {
    ((10.0 * x).round() as i64, (10.0 * y).round() as i64)
}

/// `v` tenths of a pixel as SVG path number text: `12` is `1.2`, `-5` is
/// `-.5`, `30` is `3`.
fn fmt_tenths(v: i64) -> String {
    let sign = if v < 0 { "-" } else { "" };
    let (int, frac) = (v.unsigned_abs() / 10, v.unsigned_abs() % 10);
    match (int, frac) {
        (i, 0) => format!("{sign}{i}"),
        (0, f) => format!("{sign}.{f}"),
        (i, f) => format!("{sign}{i}.{f}"),
    }
}

/// A `<path>` through the pixel positions `px` (absolute start, then
/// relative steps at 0.1 px), in `color` and `width`, dashed with the
/// `stroke-dasharray` value `dash` if given.
fn svg_path(px: &[(f64, f64)], color: RGBColor, width: u32, dash: Option<&str>) -> String {
    let mut d = String::new();
    let mut prev: Option<(i64, i64)> = None;
    for &p in px {
        let q = tenths(p);
        match prev {
            None => d.push_str(&format!("M{} {}", fmt_tenths(q.0), fmt_tenths(q.1))),
            Some(o) if o == q => continue,
            Some(o) => {
                let first = !d.contains('l');
                for (k, delta) in [q.0 - o.0, q.1 - o.1].into_iter().enumerate() {
                    if k == 0 && first {
                        d.push('l');
                    } else if delta >= 0 {
                        d.push(' ');
                    }
                    d.push_str(&fmt_tenths(delta));
                }
            }
        }
        prev = Some(q);
    }
    let RGBColor(r, g, b) = color;
    let dash = dash.map_or(String::new(), |v| format!(" stroke-dasharray=\"{v}\""));
    format!(
        "<path fill=\"none\" stroke=\"#{r:02X}{g:02X}{b:02X}\" stroke-width=\"{width}\"{dash} d=\"{d}\"/>"
    )
}

/// `(x, y)` pairs of two equally long slices.
pub(crate) fn zip_points(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter().copied().zip(y.iter().copied()).collect()
}

fn range_of(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() || !hi.is_finite() {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad, hi + pad)
}

/// Draws `panels` stacked vertically into one SVG document of
/// `width` x `panel_height * panels.len()` pixels.
pub(crate) fn draw_svg(
    figure: &str,
    panels: &[Panel],
    width: u32,
    panel_height: u32,
) -> Result<String> {
    let err = |e: &dyn std::fmt::Display| Error::Draw {
        figure: figure.to_owned(),
        message: e.to_string(),
    };
    let n = panels.len().max(1);
    let height = panel_height * n as u32;
    let mut svg = String::new();
    let mut paths = Vec::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let areas = root.split_evenly((n, 1));
        for (area, panel) in areas.iter().zip(panels) {
            draw_panel(area, panel, &mut paths).map_err(|e| err(&e))?;
        }
        root.present().map_err(|e| err(&e))?;
    }
    Ok(compact(&svg, &paths))
}

/// Fraction of the data's x span to add on the right so that a legend
/// whose longest label has `chars` characters fits beside the data in a
/// plot `plot_w` pixels wide (between 0.15 and 1).
fn legend_room(chars: usize, plot_w: f64) -> f64 {
    let legend = LEGEND_BASE_PX + LEGEND_CHAR_PX * chars as f64;
    let data = (plot_w - legend).max(0.5 * plot_w);
    (legend / data).clamp(0.15, 1.0)
}

/// Tick label text: plotters' own, without the sign of a zero (`-0.0`).
fn tick_label(v: &f64) -> String {
    let text = <RangedCoordf64 as ValueFormatter<f64>>::format(v);
    match text.strip_prefix('-') {
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => text,
    }
}

/// An invisible marker that makes [`compact`] dash the next polyline.
fn dash_marker<C>(pattern: &str, at: C) -> Text<'static, C, String> {
    Text::new(format!("{DASH_MARKER}{pattern}"), at, ("sans-serif", 1))
}

type DrawResult = std::result::Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// Draws one panel; its series go into `paths` as finished `<path>`
/// elements (at 0.1 px, finer than plotters' whole pixels), each standing
/// in the SVG as a marker that [`compact`] replaces.
fn draw_panel(
    area: &DrawingArea<SVGBackend<'_>, Shift>,
    p: &Panel,
    paths: &mut Vec<String>,
) -> DrawResult {
    let (mut x0, mut x1) = range_of(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)));
    let (mut y0, mut y1) = range_of(p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)));
    let has_legend = p.series.iter().any(|s| s.label.is_some())
        || (p.vline_label.is_some() && !p.vlines.is_empty());
    // Room on the right for the legend, so it never hides data.
    let (w, h) = area.dim_in_pixel();
    let room = if has_legend {
        let longest = p
            .series
            .iter()
            .filter_map(|s| s.label.as_deref())
            .chain(p.vline_label.as_deref())
            .map(|l| l.chars().count())
            .max()
            .unwrap_or(0);
        legend_room(longest, f64::from(w.saturating_sub(96)))
    } else {
        0.0
    };
    if p.equal_axes {
        let plot_w = f64::from(w.saturating_sub(110).max(1)) / (1.0 + room);
        let aspect = plot_w / f64::from(h.saturating_sub(90).max(1));
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let half_y = (0.5 * (y1 - y0)).max(0.5 * (x1 - x0) / aspect);
        let half_x = half_y * aspect;
        (x0, x1, y0, y1) = (cx - half_x, cx + half_x, cy - half_y, cy + half_y);
    }
    x1 += room * (x1 - x0);
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(72)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .axis_desc_style(("sans-serif", 14))
        .label_style(("sans-serif", 13))
        .x_label_formatter(&tick_label)
        .y_label_formatter(&tick_label)
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .draw()?;
    let mut labelled = false;
    for band in &p.bands {
        let style = band.color.mix(0.15).filled();
        chart.draw_series(std::iter::once(Rectangle::new(
            [(band.x0.max(x0), y0), (band.x1.min(x1), y1)],
            style,
        )))?;
    }
    // Plotters' own mapping, unrounded: `a + (b - a) t` from the corners.
    let (left, bottom) = chart.backend_coord(&(x0, y0));
    let (right, top) = chart.backend_coord(&(x1, y1));
    let to_px = |(x, y): (f64, f64)| {
        (
            f64::from(left) + f64::from(right - left) * (x - x0) / (x1 - x0),
            f64::from(bottom) + f64::from(top - bottom) * (y - y0) / (y1 - y0),
        )
    };
    for s in &p.series {
        let px = simplify(&decimate(&s.points, to_px), SIMPLIFY_TOLERANCE);
        let dash = s.dashed.then_some(SERIES_DASH);
        paths.push(svg_path(&px, s.color, s.width, dash));
        let marker = Text::new(
            format!("{PATH_MARKER}{}", paths.len() - 1),
            (x0, y0),
            ("sans-serif", 1),
        );
        let anno = chart.draw_series(std::iter::once(marker))?;
        let style = ShapeStyle {
            color: s.color.to_rgba(),
            filled: false,
            stroke_width: s.width,
        };
        if let Some(label) = &s.label {
            labelled = true;
            let legend_style = ShapeStyle {
                stroke_width: 2,
                ..style
            };
            let line =
                move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 22, y)], legend_style);
            if s.dashed {
                anno.label(label).legend(move |c| {
                    EmptyElement::at((0, 0)) + dash_marker(SERIES_DASH, c) + line(c)
                });
            } else {
                anno.label(label).legend(line);
            }
        }
    }
    if !p.vlines.is_empty() {
        let style = ShapeStyle {
            color: BLACK.to_rgba(),
            filled: false,
            stroke_width: 1,
        };
        let mut first = true;
        for &x in &p.vlines {
            chart.draw_series(std::iter::once(dash_marker(VLINE_DASH, (x0, y0))))?;
            let anno = chart.draw_series(LineSeries::new([(x, y0), (x, y1)], style))?;
            if first && let Some(label) = &p.vline_label {
                labelled = true;
                anno.label(label).legend(move |(x, y)| {
                    PathElement::new(vec![(x + 11, y - 6), (x + 11, y + 6)], style)
                });
            }
            first = false;
        }
    }
    if labelled {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 13))
            .draw()?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_per_pixel_column_and_drops_non_finite() {
        // 10 001 samples of a sine over 100 pixel columns: at most 4 kept
        // per column, ends kept.
        let dense: Vec<(f64, f64)> = (0..10_001)
            .map(|k| (k as f64 / 100.0, (k as f64 / 100.0).sin()))
            .collect();
        let to_px = |(x, y): (f64, f64)| (x, 50.0 - 40.0 * y);
        let d = decimate(&dense, to_px);
        assert!(d.len() <= 4 * 101, "{}", d.len());
        assert_eq!(d.first(), Some(&to_px(dense[0])));
        assert_eq!(d.last(), Some(&to_px(dense[10_000])));
        // 7 samples per column (0.14 px apart, so none merge at 0.1 px):
        // every column keeps its lowest and highest point.
        let pts: Vec<(f64, f64)> = (0..=700)
            .map(|k| (k as f64 / 7.0, (k as f64 / 7.0).sin()))
            .collect();
        let px: Vec<(f64, f64)> = pts.iter().copied().map(to_px).collect();
        let d = decimate(&pts, to_px);
        assert!(d.len() <= 4 * 101 && d.len() < pts.len() / 2, "{}", d.len());
        let extremes = |v: &[(f64, f64)], col: i64| {
            let ys = v.iter().filter(|q| column(q.0) == col).map(|q| q.1);
            ys.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), y| {
                (lo.min(y), hi.max(y))
            })
        };
        for col in 0..=100 {
            assert_eq!(extremes(&d, col), extremes(&px, col), "column {col}");
        }
        // A spike of one sample survives.
        let mut spiky = dense.clone();
        spiky[5_000].1 = 9.0;
        assert!(decimate(&spiky, to_px).contains(&to_px(spiky[5_000])));
        let short = vec![(0.0, 1.0), (1.0, f64::NAN), (2.0, 3.0)];
        assert_eq!(
            decimate(&short, to_px),
            vec![to_px((0.0, 1.0)), to_px((2.0, 3.0))]
        );
    }

    #[test]
    fn simplification_keeps_ends_and_peaks_within_tolerance() {
        // A straight line collapses to its ends.
        let line: Vec<(f64, f64)> = (0..100).map(|k| (k as f64, 0.5 * k as f64)).collect();
        assert_eq!(simplify(&line, 0.2), vec![line[0], line[99]]);
        // A sine keeps fewer points, and every left-out one is near the
        // kept polyline; the spike stays.
        let mut sine: Vec<(f64, f64)> = (0..2_000)
            .map(|k| (k as f64 * 0.4, 50.0 + 40.0 * (k as f64 * 0.01).sin()))
            .collect();
        sine[1_000].1 += 5.0;
        let s = simplify(&sine, 0.2);
        assert!(s.len() < sine.len() / 3, "{}", s.len());
        assert!(s.contains(&sine[1_000]));
        for &p in &sine {
            let d = s
                .windows(2)
                .map(|w| segment_distance(p, w[0], w[1]))
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 0.2 + 1e-9, "{p:?} is {d} px away");
        }
        assert_eq!(simplify(&line[..2], 0.2), line[..2].to_vec());
    }

    #[test]
    fn legends_get_room_by_label_length_and_zero_has_no_sign() {
        // 32 characters beside 804 px of plot: a 247 px box, 557 px of data.
        let room = legend_room(32, 804.0);
        assert!((room - 247.0 / 557.0).abs() < 1e-12, "{room}");
        assert!((legend_room(0, 804.0) - 0.15).abs() < 1e-12);
        assert!((legend_room(500, 804.0) - 1.0).abs() < 1e-12);
        assert_eq!(tick_label(&-1e-17), "0.0");
        assert_eq!(tick_label(&-0.5), "-0.5");
        assert_eq!(tick_label(&2.0), "2.0");
    }

    #[test]
    fn paths_are_relative_at_a_tenth_of_a_pixel() {
        assert_eq!(
            [12, -5, 30, 0, -40, 7].map(fmt_tenths),
            ["1.2", "-.5", "3", "0", "-4", ".7"]
        );
        let px = [
            (10.04, 20.0),
            (10.06, 20.0),
            (11.5, 19.0),
            (11.5, 19.04),
            (9.0, 21.25),
        ];
        assert_eq!(
            svg_path(&px, RGBColor(31, 119, 180), 2, Some("7 5")),
            "<path fill=\"none\" stroke=\"#1F77B4\" stroke-width=\"2\" \
             stroke-dasharray=\"7 5\" d=\"M10 20l.1 0 1.4-1-2.5 2.3\"/>"
        );
    }

    #[test]
    fn ranges_pad_and_survive_degenerate_data() {
        let (lo, hi) = range_of([0.0, 10.0].into_iter());
        assert!((lo + 0.5).abs() < 1e-12 && (hi - 10.5).abs() < 1e-12);
        let (lo, hi) = range_of([2.0, 2.0].into_iter());
        assert!(lo < 2.0 && hi > 2.0);
        assert_eq!(range_of(std::iter::empty()), (-1.0, 1.0));
    }

    #[test]
    fn a_panel_renders_to_svg_with_its_labels() {
        let panel = Panel {
            title: "a cosine".into(),
            x_label: "time (s)".into(),
            y_label: "x (m)".into(),
            series: vec![Series::solid(
                Some("cos".into()),
                (0..100)
                    .map(|k| (k as f64 * 0.1, (k as f64 * 0.1).cos()))
                    .collect(),
                PALETTE[0],
            )],
            vlines: vec![1.0, 2.0],
            vline_label: Some("switch".into()),
            ..Panel::default()
        };
        let svg = draw_svg("test", &[panel], 400, 300).unwrap();
        for text in [
            "a cosine",
            "time (s)",
            "x (m)",
            "cos",
            "switch",
            "viewBox=\"0 0 400 300\"",
            "stroke-dasharray=\"2 3\"",
        ] {
            assert!(svg.contains(text), "{text}");
        }
        assert!(!svg.contains(DASH_MARKER) && !svg.contains("<polyline"));
    }
}
