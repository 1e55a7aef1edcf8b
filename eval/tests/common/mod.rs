//! Helpers shared by eval's tests.
#![allow(dead_code)] // each test file uses a part

use model::grid::{Cell, OccupancyGrid};

/// A grid from rows written top row first (as drawn): 'F' free, 'O' occupied, anything else
/// unknown.
pub fn grid_from_rows(rows: &[&str], resolution: f64, origin: [f64; 2]) -> OccupancyGrid {
    let width = rows[0].len();
    let cells = rows
        .iter()
        .rev()
        .flat_map(|r| {
            r.chars().map(|c| match c {
                'F' => Cell::Free,
                'O' => Cell::Occupied,
                _ => Cell::Unknown,
            })
        })
        .collect();
    OccupancyGrid::from_cells(width, rows.len(), resolution, origin, cells).unwrap()
}
