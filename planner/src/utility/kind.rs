//! The utility kinds of iRotate's `cost_function` (reference §3.2, table "Kinds"): what one
//! visible cell is worth.
//!
//! RANDOM (6) and INTERPOLATION (7) are not here: they change how the heading window is chosen,
//! not what a cell is worth, and are not implemented yet.

use super::entropy::cell_entropy;

/// What a visible cell contributes; the reference's `kind` argument in brackets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UtilityKind {
    /// (0) Every visible cell counts 1·weight.
    NumberOfCells,
    /// (1) weight · (1 if unknown, else 1 − p).
    Baseline,
    /// (2) weight · H(p): the paper's information gain.
    #[default]
    Shannon,
    /// (3) weight · H · (k_s for known cells, 1 − k_s for unknown), k_s = 0.2 within 1.5 m of the
    /// path's end, else 0.8.
    StaticWeight,
    /// (4) As `StaticWeight` with k_d = clamp(0.2·(L − dist) − 0.1, 0.2, 0.8).
    DynamicWeight,
    /// (5) `DynamicWeight` + weight for an obstacle cell.
    DynamicWeightObstacles,
    /// (8) `StaticWeight` + weight for an obstacle cell.
    StaticWeightObstacles,
    /// (9) `Shannon` + weight for an obstacle cell.
    ShannonObstacles,
}

impl From<model::config::planner::UtilityKindName> for UtilityKind {
    fn from(name: model::config::planner::UtilityKindName) -> Self {
        use model::config::planner::UtilityKindName as N;
        match name {
            N::NumberOfCells => Self::NumberOfCells,
            N::Baseline => Self::Baseline,
            N::Shannon => Self::Shannon,
            N::StaticWeight => Self::StaticWeight,
            N::DynamicWeight => Self::DynamicWeight,
            N::DynamicWeightObstacles => Self::DynamicWeightObstacles,
            N::StaticWeightObstacles => Self::StaticWeightObstacles,
            N::ShannonObstacles => Self::ShannonObstacles,
        }
    }
}

/// One cell as the utility sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct CellView {
    /// Occupancy probability (0.5 for an unknown cell).
    pub p: f64,
    pub unknown: bool,
}

impl UtilityKind {
    /// The cell's utility. `weight` = e^(−λ·dist); `remaining` = L − dist, the path left to the
    /// frontier (m), which the static and dynamic kinds use to shift interest from unknown cells
    /// (far from the goal: explore) to known ones (near it: re-observe for localisation);
    /// `obstacle_thresh` is the probability from which a known cell earns the obstacle bonus.
    pub(crate) fn cell_utility(
        self,
        cell: CellView,
        weight: f64,
        remaining: f64,
        obstacle_thresh: f64,
    ) -> f64 {
        let h = cell_entropy(cell.p);
        let split = |k: f64| if cell.unknown { 1.0 - k } else { k };
        let k_static = if remaining <= 1.5 { 0.2 } else { 0.8 };
        let k_dynamic = (0.2 * remaining - 0.1).clamp(0.2, 0.8);
        // The reference compares the integer 0–100 probability with 0.7, which gives the bonus
        // to every known cell with prob ≥ 1 % (§3.2, §8); we compare with the intended
        // threshold and leave it a parameter (0.01 reproduces the quirk).
        let obstacle = if !cell.unknown && cell.p >= obstacle_thresh {
            weight
        } else {
            0.0
        };
        match self {
            Self::NumberOfCells => weight,
            Self::Baseline => weight * if cell.unknown { 1.0 } else { 1.0 - cell.p },
            Self::Shannon => weight * h,
            Self::StaticWeight => weight * h * split(k_static),
            Self::DynamicWeight => weight * h * split(k_dynamic),
            Self::DynamicWeightObstacles => weight * h * split(k_dynamic) + obstacle,
            Self::StaticWeightObstacles => weight * h * split(k_static) + obstacle,
            Self::ShannonObstacles => weight * h + obstacle,
        }
    }
}
