//! Rasterising figures: the SVG text of a figure rendered to PNG with
//! resvg, using one embedded font so the pixels do not depend on the
//! machine's fonts.

use std::sync::{Arc, OnceLock};

use resvg::tiny_skia::{Pixmap, Transform};
use resvg::usvg::{self, fontdb};

use crate::error::{Error, Result};

/// DejaVu Sans 2.37 (Bitstream Vera licence, in `assets/fonts/LICENSE`):
/// every font family of a figure resolves to it.
const FONT: &[u8] = include_bytes!("../assets/fonts/DejaVuSans.ttf");

/// Family name of [`FONT`].
const FONT_FAMILY: &str = "DejaVu Sans";

/// Scale the `cyclic` command rasterises with by default: 2 output pixels
/// per SVG pixel, so a 900 x 900 figure becomes a crisp 1800 x 1800 PNG.
pub const DEFAULT_PNG_SCALE: f32 = 2.0;

/// Largest PNG side, in pixels; larger requests are an error rather than
/// gigabytes of memory.
pub const MAX_PNG_SIDE: u32 = 16_384;

/// The font database: only the embedded font, standing in for every generic
/// family (`sans-serif`, `serif`, `monospace`, ...).
fn font_db() -> Arc<fontdb::Database> {
    static DB: OnceLock<Arc<fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.set_sans_serif_family(FONT_FAMILY);
        db.set_serif_family(FONT_FAMILY);
        db.set_monospace_family(FONT_FAMILY);
        db.set_cursive_family(FONT_FAMILY);
        db.set_fantasy_family(FONT_FAMILY);
        Arc::new(db)
    })
    .clone()
}

/// Renders the SVG document `svg` to PNG bytes, `scale` output pixels per
/// SVG pixel (the PNG is `ceil(scale * width)` x `ceil(scale * height)`),
/// on an opaque white background. Text uses the embedded DejaVu Sans
/// whatever family the SVG names, so the same input gives the same bytes
/// on every machine.
///
/// Errors: [`Error::BadScale`] unless `scale` is finite and positive,
/// [`Error::PngTooLarge`] beyond [`MAX_PNG_SIDE`], [`Error::Rasterize`] if
/// the SVG does not parse or the PNG cannot be encoded.
pub fn svg_to_png(svg: &str, scale: f32) -> Result<Vec<u8>> {
    if !scale.is_finite() || scale <= 0.0 {
        return Err(Error::BadScale { scale });
    }
    let options = usvg::Options {
        font_family: FONT_FAMILY.to_owned(),
        fontdb: font_db(),
        ..usvg::Options::default()
    };
    let tree = usvg::Tree::from_str(svg, &options).map_err(|e| Error::Rasterize {
        message: e.to_string(),
    })?;
    let size = tree.size();
    let side = |v: f32| f64::from(v) * f64::from(scale);
    let (w, h) = (side(size.width()).ceil(), side(size.height()).ceil());
    let max = f64::from(MAX_PNG_SIDE);
    if !(w >= 1.0 && h >= 1.0 && w <= max && h <= max) {
        return Err(Error::PngTooLarge {
            width: w,
            height: h,
            max: MAX_PNG_SIDE,
        });
    }
    // Both sides are whole numbers in 1..=MAX_PNG_SIDE here.
    let (w, h) = (w as u32, h as u32);
    let mut pixmap = Pixmap::new(w, h).ok_or(Error::PngTooLarge {
        width: f64::from(w),
        height: f64::from(h),
        max: MAX_PNG_SIDE,
    })?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        Transform::from_scale(scale, scale),
        &mut pixmap.as_mut(),
    );
    pixmap.encode_png().map_err(|e| Error::Rasterize {
        message: e.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_scales_and_bad_svg_are_errors() {
        let svg = r#"<svg width="10" height="10" xmlns="http://www.w3.org/2000/svg"/>"#;
        for scale in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(matches!(
                svg_to_png(svg, scale),
                Err(Error::BadScale { .. })
            ));
        }
        assert!(matches!(
            svg_to_png(svg, 10_000.0),
            Err(Error::PngTooLarge {
                max: MAX_PNG_SIDE,
                ..
            })
        ));
        assert!(matches!(
            svg_to_png("<svg", 1.0),
            Err(Error::Rasterize { .. })
        ));
    }

    #[test]
    fn the_embedded_font_answers_the_generic_families() {
        let db = font_db();
        for family in [
            fontdb::Family::SansSerif,
            fontdb::Family::Serif,
            fontdb::Family::Name(FONT_FAMILY),
        ] {
            let query = fontdb::Query {
                families: &[family],
                ..fontdb::Query::default()
            };
            assert!(db.query(&query).is_some());
        }
    }
}
