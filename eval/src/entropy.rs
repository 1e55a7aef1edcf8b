//! Map entropy as the paper's logger computed it (reference `slam-and-metrics.md` §3.3,
//! `original-implementation.md` §7.1): Σ of the binary entropy over the **known** cells of the
//! probability map, and that total over the number of known cells (the normalised entropy, a mean
//! per cell in bits, between 0 and 1).
//!
//! The logger read RTAB-Map's `grid_prob_map` (0..100 per cent, −1 unknown) and moved the two ends
//! off the singularities: 0 → 1e-5 and 100 → 0.99999999999999. [`cell_entropy_bits`] takes a
//! probability and applies the same two clamps at the ends, so a certain cell has a tiny entropy
//! rather than exactly 0 and a 0.5 cell exactly 1 bit.

use serde::{Deserialize, Serialize};

/// The logger's replacement for p = 0.
pub const P_FLOOR: f64 = 1e-5;
/// The logger's replacement for p = 1.
pub const P_CEIL: f64 = 0.99999999999999;

/// Binary entropy of a cell's occupancy probability, bits: −p log₂p − (1−p) log₂(1−p), with p
/// clamped to [`P_FLOOR`, `P_CEIL`] as the logger did. A non-finite p counts as unknown (1 bit).
pub fn cell_entropy_bits(p: f64) -> f64 {
    if !p.is_finite() {
        return 1.0;
    }
    let p = p.clamp(P_FLOOR, P_CEIL);
    -p * p.log2() - (1.0 - p) * (1.0 - p).log2()
}

/// Entropy of a map's known cells.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapEntropy {
    /// Σ over the known cells, bits.
    pub total_bits: f64,
    pub known_cells: u64,
}

impl MapEntropy {
    /// Mean entropy per known cell, bits (0 for a map with no known cell).
    pub fn normalized(&self) -> f64 {
        if self.known_cells == 0 {
            0.0
        } else {
            self.total_bits / self.known_cells as f64
        }
    }
}

/// Entropy of a probability map given cell by cell: `None` is unknown and left out.
pub fn map_entropy(cells: impl IntoIterator<Item = Option<f64>>) -> MapEntropy {
    let mut e = MapEntropy {
        total_bits: 0.0,
        known_cells: 0,
    };
    for p in cells.into_iter().flatten() {
        e.total_bits += cell_entropy_bits(p);
        e.known_cells += 1;
    }
    e
}

/// Entropy of a ROS/RTAB-Map percentage map (0..=100, −1 unknown), as the logger read it.
pub fn percent_map_entropy(cells: &[i8]) -> MapEntropy {
    map_entropy(
        cells
            .iter()
            .map(|&v| (0..=100).contains(&v).then(|| f64::from(v) / 100.0)),
    )
}
