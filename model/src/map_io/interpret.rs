//! From pixel values to cells, exactly as map_server reads an image.
//!
//! map_server (ROS 1 `image_loader.cpp`, ROS 2 `map_io.cpp`) takes a pixel's occupancy probability
//! as p = (255 − v) / 255, or v / 255 with `negate`, for an 8-bit image; for a 16-bit image
//! (maxval up to 65535, read by ROS 2's GraphicsMagick loader) the same with maxval for 255.
//! - `trinary` and `scale`: occupied if p > occupied_thresh, free if p < free_thresh, else unknown.
//!   (`scale` gives the cells between the thresholds graded values; a three-state grid has no
//!   grades, so they stay unknown. A PGM has no alpha channel, the other thing `scale` reads.)
//! - `raw`: the value itself (maxval − v with `negate`, as ROS 1 applies it) is the occupancy in
//!   percent, unknown above 100; the three states come from the same thresholds on value / 100.
//!
//! Image row 0 is the top of the map (largest y); grid row 0 is the bottom.

use crate::grid::{Cell, OccupancyGrid};

use super::pgm::Pgm;
use super::yaml::{MapMode, MapYaml};

/// The cell map_server makes of one sample.
pub fn classify(sample: u16, maxval: u16, yaml: &MapYaml) -> Cell {
    let p = match yaml.mode {
        MapMode::Trinary | MapMode::Scale => {
            let (v, m) = (f64::from(sample), f64::from(maxval));
            // (m − v) / m, not 1 − v / m: map_server's rounding, which decides values at a threshold.
            if yaml.negate { v / m } else { (m - v) / m }
        }
        MapMode::Raw => {
            let value = if yaml.negate { maxval - sample } else { sample };
            if value > 100 {
                return Cell::Unknown;
            }
            f64::from(value) / 100.0
        }
    };
    if p > yaml.occupied_thresh {
        Cell::Occupied
    } else if p < yaml.free_thresh {
        Cell::Free
    } else {
        Cell::Unknown
    }
}

/// The grid an image makes under the YAML's keys.
pub fn to_grid(image: &Pgm, yaml: &MapYaml) -> Result<OccupancyGrid, crate::grid::GridError> {
    let (w, h) = (image.width, image.height);
    let mut cells = Vec::with_capacity(w * h);
    // A small table: maps hold few distinct values, and this keeps the loop to a lookup.
    let mut table = [None::<Cell>; 256];
    for row in image.samples.chunks_exact(w).rev() {
        cells.extend(row.iter().map(|&s| {
            let slot = table.get_mut(usize::from(s));
            match slot {
                Some(Some(cell)) => *cell,
                Some(slot) => *slot.insert(classify(s, image.maxval, yaml)),
                None => classify(s, image.maxval, yaml),
            }
        }));
    }
    OccupancyGrid::from_cells(w, h, yaml.resolution, yaml.origin, cells)
}
