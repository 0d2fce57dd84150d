//! Figures and a self-contained HTML report of what cyclic learned from a
//! set of demonstrations.
//!
//! A [`Study`] runs the whole pipeline once (analysis, learning, a
//! reproduction, and optionally the experiments E1, E2 and E4); the
//! functions of [`figures`] draw it as SVG with [plotters], after the
//! paper's figures (Fig. 1a-f, the reproduction panels of Figs. 2, 4, 5, 7,
//! 9 and 10, the forcing term of Figs. 3d and 4d, the stroke path of
//! Fig. 8a), and [`report_html`] puts everything into one HTML file with
//! inline SVG and no external assets. [`svg_to_png`] rasterises a figure
//! with resvg and an embedded DejaVu Sans, so a PNG is the same bytes on
//! every machine.
//!
//! Figures stay small: series are decimated to the first, lowest, highest
//! and last point of each pixel column, simplified to within 0.2 px, and
//! written as one relative `<path>` each at 0.1 px (dashed ones with
//! `stroke-dasharray`, not one element per dash).
//!
//! ```no_run
//! use cyclic_report::{Study, StudySpec, figures, report_html};
//! let study = Study::from_csv_files(&["demo_01.csv", "demo_02.csv"], &StudySpec::default())?;
//! let all = figures::all(&study)?;                 // every figure, SVG text
//! let html = report_html(&study, &all);            // one self-contained page
//! let png = cyclic_report::svg_to_png(&all[0].svg, 2.0)?; // 2 px per SVG px
//! # Ok::<(), cyclic_report::Error>(())
//! ```

mod chart;
mod compact;
mod error;
pub mod figures;
mod html;
mod png;
mod study;

pub use crate::{
    error::{Error, Result},
    figures::{Figure, FigureKind},
    html::{METRIC_NOTES, REPORT_SECTIONS, report_html},
    png::{DEFAULT_PNG_SCALE, MAX_PNG_SIDE, svg_to_png},
    study::{Study, StudySpec},
};
