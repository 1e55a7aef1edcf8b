//! How much of the environment a run explored: the paper's "explored %" and, as a stricter
//! diagnostic, the share of the ground-truth free space that the estimate maps as free.
//!
//! The paper's definition (reference `slam-and-metrics.md` §3.4, `original-implementation.md`
//! §7.1 and §7.3 item 4): known area = (known cells of the estimated map) × resolution², divided
//! by a fixed area per environment, 183 m² (E1, small house) or 204 m² (E2, cafe). Known means
//! free or occupied, counted over the whole estimated map as the logger did.
//!
//! Where the reference is silent, for worlds without a published area: the denominator defaults
//! to the ground truth's known (free + occupied) area. On E1 that is 75 503 cells × 0.05² ≈
//! 189 m² (§3.2's cell counts), close to the paper's 183 m², so it is the same quantity.
//!
//! `free_coverage` = |estimate free ∧ truth free| / |truth free| on the truth's cells (sampled as
//! [`crate::frame`] describes): unlike the paper's share it cannot be inflated by mapping space
//! outside the building or by calling obstacles free, and it never exceeds 1.

use model::grid::{Cell, OccupancyGrid};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::frame::on_truth_cells;

/// Explored area and shares.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Explored {
    /// Known (free or occupied) area of the estimated map, m².
    pub known_area_m2: f64,
    /// The area `share` is relative to, m².
    pub reference_area_m2: f64,
    /// `known_area_m2 / reference_area_m2`: the paper's explored share (×100 for its "%").
    pub share: f64,
    /// Share of the truth's free cells that the estimate holds as free; `None` if the truth has
    /// no free cell.
    pub free_coverage: Option<f64>,
}

/// Why the explored share could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ExploredError {
    #[error("reference area must be finite and > 0 m², got {0}")]
    ReferenceArea(f64),
    #[error("the ground truth has no known cell, so there is no default reference area")]
    NoKnownTruth,
}

/// Explored share of `estimate` over `truth`; `reference_area_m2` is the paper's per-environment
/// area (183 or 204 m²), or `None` for the truth's known area.
pub fn explored(
    estimate: &OccupancyGrid,
    truth: &OccupancyGrid,
    reference_area_m2: Option<f64>,
) -> Result<Explored, ExploredError> {
    let reference_area_m2 = match reference_area_m2 {
        Some(a) if a.is_finite() && a > 0.0 => a,
        Some(a) => return Err(ExploredError::ReferenceArea(a)),
        None => {
            let c = truth.counts();
            let known = (c.free + c.occupied) as f64 * truth.cell_area();
            if known <= 0.0 {
                return Err(ExploredError::NoKnownTruth);
            }
            known
        }
    };
    let e = estimate.counts();
    let known_area_m2 = (e.free + e.occupied) as f64 * estimate.cell_area();

    let (mut truth_free, mut both_free) = (0u64, 0u64);
    for (t, est) in on_truth_cells(truth, estimate) {
        if t == Cell::Free {
            truth_free += 1;
            if est == Cell::Free {
                both_free += 1;
            }
        }
    }
    Ok(Explored {
        known_area_m2,
        reference_area_m2,
        share: known_area_m2 / reference_area_m2,
        free_coverage: (truth_free > 0).then(|| both_free as f64 / truth_free as f64),
    })
}
