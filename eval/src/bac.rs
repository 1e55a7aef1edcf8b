//! Balanced accuracy (BAC) of an estimated occupancy map against the ground-truth grid, the map
//! score of the paper's tables (reference `slam-and-metrics.md` §3.2, `original-implementation.md`
//! §7.3, notebook `bac_manual`).
//!
//! Cells are classed by their **ground-truth** label (free, occupied, unknown); a cell counts as
//! correct only when the estimate holds exactly the same label; BAC is the mean of the per-class
//! recalls TP_k / N_k. Three classes, unknown included: not the textbook 2-class score.
//! The estimate must already be ternary (our `OccupancyGrid` is); it is sampled onto the truth's
//! cells as [`crate::frame`] describes.
//!
//! Where §3.2 is silent: a class absent from the truth has no recall and is left out of the mean,
//! as scikit-learn's `balanced_accuracy_score` does (which §3.2 says the notebook equals); the
//! paper's ⅓·Σ assumes all three are present, which they are on its maps.

use model::grid::{Cell, OccupancyGrid};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::frame::on_truth_cells;

/// The BAC and what it is made of. Confusion rows are truth, columns estimate, both ordered
/// free, occupied, unknown.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bac {
    pub bac: f64,
    /// Recall of each truth class; `None` when the truth has no cell of that class.
    pub recall_free: Option<f64>,
    pub recall_occupied: Option<f64>,
    pub recall_unknown: Option<f64>,
    pub confusion: [[u64; 3]; 3],
}

/// Why the BAC could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BacError {
    /// Unreachable with a valid grid (it has at least one cell), kept so bad input never panics.
    #[error("the ground-truth grid has no cells")]
    EmptyTruth,
}

const fn class(cell: Cell) -> usize {
    match cell {
        Cell::Free => 0,
        Cell::Occupied => 1,
        Cell::Unknown => 2,
    }
}

/// BAC of `estimate` against `truth`.
pub fn bac(estimate: &OccupancyGrid, truth: &OccupancyGrid) -> Result<Bac, BacError> {
    let mut confusion = [[0u64; 3]; 3];
    for (t, e) in on_truth_cells(truth, estimate) {
        confusion[class(t)][class(e)] += 1;
    }
    let recall = |k: usize| {
        let n: u64 = confusion[k].iter().sum();
        (n > 0).then(|| confusion[k][k] as f64 / n as f64)
    };
    let recalls = [recall(0), recall(1), recall(2)];
    let present: Vec<f64> = recalls.iter().flatten().copied().collect();
    if present.is_empty() {
        return Err(BacError::EmptyTruth);
    }
    Ok(Bac {
        bac: present.iter().sum::<f64>() / present.len() as f64,
        recall_free: recalls[0],
        recall_occupied: recalls[1],
        recall_unknown: recalls[2],
        confusion,
    })
}
