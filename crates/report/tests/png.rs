//! Figures rasterised to PNG: a valid, non-blank image of the SVG's size
//! times the scale, the same bytes every time, and text really drawn with
//! the embedded font.

#![allow(clippy::unwrap_used)] // shared fixture outside #[test] functions

use std::path::Path;
use std::sync::LazyLock;

use cyclic_report::figures::{self, FigureOptions};
use cyclic_report::{Error, FigureKind, Study, StudySpec, svg_to_png};
use resvg::tiny_skia::Pixmap;

/// The demonstrations figure of three painting demos (no evaluation).
static SVG: LazyLock<String> = LazyLock::new(|| {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/painting");
    let files: Vec<_> = (1..=3)
        .map(|k| root.join(format!("demo_{k:02}.csv")))
        .collect();
    let spec = StudySpec {
        evaluate: false,
        ..StudySpec::default()
    };
    let study = Study::from_csv_files(&files, &spec).unwrap();
    figures::draw(&study, FigureKind::Demos, &FigureOptions::default())
        .unwrap()
        .svg
});

/// `width` and `height` attributes of the root `<svg>`.
fn svg_size(svg: &str) -> (u32, u32) {
    let head = &svg[..svg.find('>').unwrap()];
    let attr = |name: &str| {
        let key = format!(" {name}=\"");
        let start = head.find(&key).unwrap() + key.len();
        let len = head[start..].find('"').unwrap();
        head[start..start + len].parse::<u32>().unwrap()
    };
    (attr("width"), attr("height"))
}

/// Fractions of dark (luma < 100) and light (white or the grid's light
/// grey: every channel at least 230) pixels.
fn dark_and_white(p: &Pixmap) -> (f64, f64) {
    let n = p.pixels().len() as f64;
    let luma = |c: &resvg::tiny_skia::PremultipliedColorU8| {
        (299 * u32::from(c.red()) + 587 * u32::from(c.green()) + 114 * u32::from(c.blue())) / 1000
    };
    let dark = p.pixels().iter().filter(|c| luma(c) < 100).count() as f64;
    let white = p
        .pixels()
        .iter()
        .filter(|c| c.red() >= 230 && c.green() >= 230 && c.blue() >= 230)
        .count() as f64;
    (dark / n, white / n)
}

/// The SVG without its `<text>` elements (plotters writes each on 3 lines).
fn without_text(svg: &str) -> String {
    let mut out = String::new();
    let mut in_text = false;
    for line in svg.lines() {
        if line.starts_with("<text") {
            in_text = true;
        }
        if !in_text {
            out.push_str(line);
            out.push('\n');
        }
        if line.trim() == "</text>" {
            in_text = false;
        }
    }
    out
}

#[test]
fn a_figure_renders_to_a_valid_non_blank_png_of_the_right_size() {
    let (w, h) = svg_size(&SVG);
    for scale in [1.0_f32, 2.0] {
        let png = svg_to_png(&SVG, scale).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let pixmap = Pixmap::decode_png(&png).unwrap();
        let want = (
            (w as f32 * scale).ceil() as u32,
            (h as f32 * scale).ceil() as u32,
        );
        assert_eq!((pixmap.width(), pixmap.height()), want);
        let (dark, white) = dark_and_white(&pixmap);
        assert!(dark > 0.001, "dark fraction {dark}");
        assert!(white > 0.7, "light fraction {white}");
        assert!(pixmap.pixels().iter().all(|c| c.alpha() == 255), "opaque");
    }
}

#[test]
fn the_same_svg_gives_the_same_png_bytes() {
    let a = svg_to_png(&SVG, 2.0).unwrap();
    let b = svg_to_png(&SVG, 2.0).unwrap();
    assert_eq!(a, b);
}

#[test]
fn text_is_rendered_with_the_embedded_font() {
    let plain = without_text(&SVG);
    assert!(plain.len() < SVG.len() && !plain.contains("<text"));
    let with = Pixmap::decode_png(&svg_to_png(&SVG, 1.0).unwrap()).unwrap();
    let without = Pixmap::decode_png(&svg_to_png(&plain, 1.0).unwrap()).unwrap();
    let differing = with
        .pixels()
        .iter()
        .zip(without.pixels())
        .filter(|(a, b)| a != b)
        .count();
    // Title, axis labels, tick labels and legend: thousands of pixels.
    assert!(differing > 2_000, "{differing} pixels differ");
    // A family nobody has falls back to the embedded font too.
    let text = |family: &str| {
        format!(
            "<svg width=\"200\" height=\"40\" xmlns=\"http://www.w3.org/2000/svg\">\
             <text x=\"5\" y=\"30\" font-family=\"{family}\" font-size=\"24\">Cyclic 1.5 s</text></svg>"
        )
    };
    let blank = svg_to_png(
        "<svg width=\"200\" height=\"40\" xmlns=\"http://www.w3.org/2000/svg\"/>",
        1.0,
    )
    .unwrap();
    for family in ["sans-serif", "DejaVu Sans", "No Such Font", "serif"] {
        let png = svg_to_png(&text(family), 1.0).unwrap();
        assert_ne!(png, blank, "{family}");
        let (dark, _) = dark_and_white(&Pixmap::decode_png(&png).unwrap());
        assert!(dark > 0.02, "{family}: dark fraction {dark}");
    }
}

#[test]
fn scales_out_of_range_are_errors() {
    assert!(matches!(svg_to_png(&SVG, 0.0), Err(Error::BadScale { .. })));
    assert!(matches!(
        svg_to_png(&SVG, 100.0),
        Err(Error::PngTooLarge { .. })
    ));
}
