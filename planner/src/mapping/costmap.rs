//! The costmap the exploration plans on, from the trinary map: move_base's layers as iRotate set
//! them (reference §3.1: resolution 0.05, `robot_radius` 0.22, inflation 0.5 m, scaling 5.58).
//!
//! Costs follow costmap_2d's scale so that they read the same: 254 on an occupied cell, 253
//! (inscribed) within the robot radius of one, where the robot's centre cannot go, then
//! `252 · e^(−scaling · (d − radius))` out to the inflation radius, 0 beyond. Unknown cells stay
//! 255 whatever lies near them: the planner must tell "unmapped" from "costly". Unknown cells do
//! not inflate, as costmap_2d's inflation layer only spreads from lethal cells.

use model::grid::{Cell, CellIndex, OccupancyGrid};

use super::error::{MappingError, check};

pub const FREE: u8 = 0;
/// Highest inflation cost a traversable cell can have.
pub const MAX_INFLATED: u8 = 252;
pub const INSCRIBED: u8 = 253;
pub const LETHAL: u8 = 254;
pub const UNKNOWN: u8 = 255;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CostmapParams {
    /// m; cells whose centre is this close to an occupied cell's centre are inscribed.
    pub robot_radius: f64,
    /// m; cost falls to 0 beyond this distance.
    pub inflation_radius: f64,
    /// 1/m, how fast the cost decays past the robot radius.
    pub cost_scaling: f64,
}

impl Default for CostmapParams {
    fn default() -> Self {
        Self {
            robot_radius: 0.22,
            inflation_radius: 0.5,
            cost_scaling: 5.58,
        }
    }
}

impl CostmapParams {
    /// The cost at distance `d` (m) from the nearest occupied cell, for a known non-occupied cell.
    pub fn cost_at(&self, d: f64) -> u8 {
        if d <= self.robot_radius {
            INSCRIBED
        } else if d <= self.inflation_radius {
            // Truncation as costmap_2d does; the factor is < 1, so the value is at most 252.
            let c = f64::from(MAX_INFLATED) * (-self.cost_scaling * (d - self.robot_radius)).exp();
            c as u8
        } else {
            FREE
        }
    }
}

/// One cost per cell of a trinary map, with the map's geometry.
#[derive(Debug, Clone)]
pub struct Costmap {
    frame: OccupancyGrid,
    costs: Vec<u8>,
}

impl Costmap {
    pub fn new(map: &OccupancyGrid, params: CostmapParams) -> Result<Self, MappingError> {
        let CostmapParams {
            robot_radius,
            inflation_radius,
            cost_scaling,
        } = params;
        check(
            "robot_radius",
            "finite and ≥ 0",
            robot_radius,
            robot_radius.is_finite() && robot_radius >= 0.0,
        )?;
        check(
            "inflation_radius",
            "finite and ≥ robot_radius",
            inflation_radius,
            inflation_radius.is_finite() && inflation_radius >= robot_radius,
        )?;
        check(
            "cost_scaling",
            "finite and ≥ 0",
            cost_scaling,
            cost_scaling.is_finite() && cost_scaling >= 0.0,
        )?;
        let (w, h, r) = (map.width(), map.height(), map.resolution());
        let mut costs: Vec<u8> = map
            .cells()
            .iter()
            .map(|c| match c {
                Cell::Free => FREE,
                Cell::Occupied => LETHAL,
                Cell::Unknown => UNKNOWN,
            })
            .collect();
        // Every cell within the inflation radius of an occupied cell takes the highest cost any
        // of them gives it; a window per obstacle is exact and, at ±10 cells, cheap enough.
        let reach = (inflation_radius / r).ceil().min(w.max(h) as f64) as i64;
        for (i, cell) in map.cells().iter().enumerate() {
            if *cell != Cell::Occupied {
                continue;
            }
            let (ox, oy) = ((i % w) as i64, (i / w) as i64);
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let (x, y) = (ox + dx, oy + dy);
                    if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                        continue;
                    }
                    let j = y as usize * w + x as usize;
                    if costs[j] >= LETHAL {
                        continue;
                    }
                    let d = r * ((dx * dx + dy * dy) as f64).sqrt();
                    costs[j] = costs[j].max(params.cost_at(d));
                }
            }
        }
        Ok(Self {
            frame: map.clone(),
            costs,
        })
    }

    /// The trinary map the costs were made from (geometry and cells).
    pub fn map(&self) -> &OccupancyGrid {
        &self.frame
    }

    pub fn width(&self) -> usize {
        self.frame.width()
    }

    pub fn height(&self) -> usize {
        self.frame.height()
    }

    pub fn cost(&self, index: CellIndex) -> Option<u8> {
        self.frame
            .contains(index)
            .then(|| self.costs[index.y * self.width() + index.x])
    }

    /// Whether the robot's centre may be in the cell: known and not within the robot radius of
    /// an obstacle.
    pub fn is_traversable(&self, index: CellIndex) -> bool {
        self.cost(index).is_some_and(|c| c < INSCRIBED)
    }

    /// All costs, row-major from the bottom row.
    pub fn costs(&self) -> &[u8] {
        &self.costs
    }
}
