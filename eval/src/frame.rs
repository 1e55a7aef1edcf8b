//! Bringing an estimated map onto the ground-truth grid's cells, the common frame of the map
//! metrics (BAC, explored share).
//!
//! The paper compares the two grids cell by cell in the same world frame with **no alignment**,
//! and its estimate already has the ground truth's size, resolution and origin (reference
//! `slam-and-metrics.md` §3.2, `original-implementation.md` §7.2). Our estimated map may be
//! smaller, larger or offset, so we decide, where the reference is silent:
//! - the ground-truth grid is the domain: every truth cell is scored exactly once, estimate cells
//!   outside it are not scored (the paper's GT grid is the whole 621×621 comparison area);
//! - a truth cell takes the estimate cell containing its centre, in world coordinates (no
//!   registration; with equal resolution and origins a whole number of cells apart this is the
//!   exact cell-to-cell correspondence the paper assumes);
//! - where the estimate has no cell, the estimate is unknown — what RTAB-Map's grid reports
//!   outside its bounds once padded to the GT's geometry.

use model::grid::{Cell, CellIndex, OccupancyGrid};

/// `(truth, estimate)` for every cell of `truth`, in the truth's row-major order.
pub fn on_truth_cells<'a>(
    truth: &'a OccupancyGrid,
    estimate: &'a OccupancyGrid,
) -> impl Iterator<Item = (Cell, Cell)> + 'a {
    let width = truth.width();
    truth.cells().iter().enumerate().map(move |(i, &t)| {
        let centre = truth.cell_center(CellIndex::new(i % width, i / width));
        (t, estimate.cell_at(centre))
    })
}
