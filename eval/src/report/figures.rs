//! The report's SVG figures: per world, one chart per [`Curve`] with a mean ± std band per
//! scenario ([`super::bands`]), drawn by [`crate::plot`].

use std::path::{Path, PathBuf};

use super::ReportError;
use super::bands::{BandStat, Curve, world_bands};
use super::collect::Collected;
use crate::plot::{Band, BandPoint, LineChart, PlotError, write_line_chart_svg};

/// The file name of a world's figure: `<stem>_<label>.svg`.
pub fn figure_file_name(curve: Curve, label: &str) -> String {
    format!("{}_{label}.svg", curve.stem())
}

/// The plot's series for one world's curve: one band per scenario, named by it.
pub fn chart_series(collected: &Collected, world: &str, curve: Curve) -> Vec<Band> {
    world_bands(collected, world, curve)
        .into_iter()
        .map(|(name, points)| Band {
            name,
            points: points.iter().map(band_point).collect(),
        })
        .collect()
}

fn band_point(p: &BandStat) -> BandPoint {
    BandPoint {
        x: p.x,
        mean: p.mean,
        std: Some(p.std),
    }
}

/// Writes the figures of `world` into `out`, file names with `label`; returns their paths.
pub fn write_world_figures(
    collected: &Collected,
    world: &str,
    label: &str,
    out: &Path,
) -> Result<Vec<PathBuf>, ReportError> {
    let mut written = Vec::new();
    for curve in Curve::ALL {
        let series = chart_series(collected, world, curve);
        let title = format!("{world}: {}", curve.describe());
        let chart = LineChart {
            title: &title,
            x_label: curve.x_label(),
            y_label: curve.y_label(),
            series: &series,
            y_range: None,
        };
        let path = out.join(figure_file_name(curve, label));
        write_line_chart_svg(&path, &chart).map_err(|e| match e {
            // Already names the path.
            PlotError::Io { source, .. } => ReportError::file(&path, source),
            e => ReportError::file(&path, e),
        })?;
        written.push(path);
    }
    Ok(written)
}
