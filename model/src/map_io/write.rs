//! Writing grids as map_server maps (P5 PGM + YAML), byte for byte reproducible.
//!
//! Pixel values are map_saver's: 254 free, 0 occupied, 205 unknown, with map_saver's thresholds
//! (occupied 0.65, free 0.196), so that map_server reads back the same cells.

use crate::grid::{Cell, OccupancyGrid};

use super::pgm::Pgm;

pub const FREE_PIXEL: u8 = 254;
pub const OCCUPIED_PIXEL: u8 = 0;
pub const UNKNOWN_PIXEL: u8 = 205;
pub const OCCUPIED_THRESH: f64 = 0.65;
pub const FREE_THRESH: f64 = 0.196;

/// The grid as a P5 image (row 0 at the top) with one comment line.
pub fn to_pgm(grid: &OccupancyGrid, comment: &str) -> Vec<u8> {
    let (w, h) = (grid.width(), grid.height());
    let mut samples = Vec::with_capacity(w * h);
    for row in grid.cells().chunks_exact(w).rev() {
        samples.extend(row.iter().map(|cell| {
            u16::from(match cell {
                Cell::Free => FREE_PIXEL,
                Cell::Occupied => OCCUPIED_PIXEL,
                Cell::Unknown => UNKNOWN_PIXEL,
            })
        }));
    }
    Pgm {
        width: w,
        height: h,
        maxval: 255,
        samples,
    }
    .encode_p5(comment)
}

/// The YAML of a map whose image is `image` (a path relative to the YAML), with swivel's optional
/// `start` and comment lines at the top. Numbers are written in Rust's shortest round-trip form.
pub fn to_yaml(
    grid: &OccupancyGrid,
    image: &str,
    start: Option<[f64; 3]>,
    comments: &[&str],
) -> String {
    let [ox, oy] = grid.origin();
    let mut out = String::new();
    for comment in comments {
        out += &format!("# {}\n", comment.replace(['\n', '\r'], " "));
    }
    out += &format!(
        "image: {image}\nresolution: {:?}\norigin: [{ox:?}, {oy:?}, 0.0]\nnegate: 0\n\
         occupied_thresh: {OCCUPIED_THRESH:?}\nfree_thresh: {FREE_THRESH:?}\nmode: trinary\n",
        grid.resolution()
    );
    if let Some([x, y, yaw]) = start {
        out += &format!("start: [{x:?}, {y:?}, {yaw:?}]\n");
    }
    out
}
