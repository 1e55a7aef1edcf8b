//! The picture outputs of a run and of a sweep report: `map.png` (the estimated map with the
//! ground-truth and estimated paths and the accepted loop closures) and SVG line charts of mean ±
//! std curves (entropy and explored share against time or path length).
//!
//! Everything here is deterministic (the same input gives the same bytes), so that pictures can be
//! diffed between runs, and total: no input panics; what cannot be drawn is a [`PlotError`], and
//! what can be drawn in part (non-finite points, empty series) is drawn without it.
//!
//! The charts are SVG because plotters writes SVG text as `<text>` elements, so no font has to be
//! found or rasterised on the machine that makes them; the map is a PNG because it is a raster.

mod line_chart;
mod map_image;
pub mod palette;

use std::path::{Path, PathBuf};

use thiserror::Error;

pub use line_chart::{
    Band, BandPoint, CHART_SIZE, LineChart, line_chart_svg, write_line_chart_svg,
};
pub use map_image::{
    CLOSURE_COLOUR, ESTIMATE_COLOUR, FREE_COLOUR, MAX_PIXELS, MapLayers, OCCUPIED_COLOUR, RgbImage,
    TRUTH_COLOUR, UNKNOWN_COLOUR, encode_png, render_map, write_map_png,
};

/// Why a picture could not be made or written.
#[derive(Debug, Error)]
pub enum PlotError {
    #[error("writing {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("map scale must be at least 1 pixel per cell, got {0}")]
    Scale(u32),
    #[error("a {width}×{height} pixel image is more than the {MAX_PIXELS} pixels allowed")]
    TooLarge { width: u64, height: u64 },
    #[error("a {width}×{height} image needs {} pixels, got {got}", u64::from(*width) * u64::from(*height))]
    ImageSize { width: u32, height: u32, got: usize },
    #[error("encoding the PNG: {0}")]
    Png(#[from] png::EncodingError),
    #[error("y range must be finite with min < max, got ({0}, {1})")]
    YRange(f64, f64),
    #[error("the data span on the {axis} axis is not finite (from {min} to {max})")]
    DataRange {
        axis: &'static str,
        min: f64,
        max: f64,
    },
    #[error("drawing the chart: {0}")]
    Draw(String),
}

/// Writes `bytes` to `path`, naming the path in the error.
fn write_file(path: &Path, bytes: &[u8]) -> Result<(), PlotError> {
    model::regular_file::write_regular(path, bytes).map_err(|source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    })
}
