//! The costmap the exploration plans on, from the trinary map: move_base's layers as iRotate set
//! them (reference §3.1: resolution 0.05, `robot_radius` 0.22; the global costmap's inflation
//! 2 m at scaling 2, from `exploration.inflation_radius` and `cost_scaling`).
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
        // The cost is non-increasing in the distance to the nearest occupied cell centre, so the
        // highest cost any occupied cell gives a cell is the cost at that distance: an exact
        // Euclidean distance transform makes this O(cells) whatever the inflation radius (the
        // global costmap's 2 m would be an 81 × 81 window per occupied cell).
        let sq = squared_distances(map.cells(), w, h);
        let reach_sq = (inflation_radius / r).powi(2);
        for (j, c) in costs.iter_mut().enumerate() {
            if *c < LETHAL && sq[j] <= reach_sq {
                *c = params.cost_at(r * sq[j].sqrt());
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

/// Squared distance, in cells², from each cell centre to the nearest occupied cell centre (+∞
/// without one): Felzenszwalb and Huttenlocher's exact transform, a 1-D lower envelope of
/// parabolas per column and then per row. Squared distances between cell centres are integers,
/// so every value is exact in f64.
fn squared_distances(cells: &[Cell], w: usize, h: usize) -> Vec<f64> {
    let mut d: Vec<f64> = cells
        .iter()
        .map(|c| {
            if *c == Cell::Occupied {
                0.0
            } else {
                f64::INFINITY
            }
        })
        .collect();
    let n = w.max(h);
    let (mut f, mut out, mut v, mut z) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0usize; n],
        vec![0.0; n + 1],
    );
    for x in 0..w {
        for y in 0..h {
            f[y] = d[y * w + x];
        }
        envelope(&f[..h], &mut out[..h], &mut v, &mut z);
        for y in 0..h {
            d[y * w + x] = out[y];
        }
    }
    for y in 0..h {
        f[..w].copy_from_slice(&d[y * w..(y + 1) * w]);
        envelope(&f[..w], &mut out[..w], &mut v, &mut z);
        d[y * w..(y + 1) * w].copy_from_slice(&out[..w]);
    }
    d
}

/// out[q] = min_p (q − p)² + f[p], over the finite f[p] (+∞ when none is).
fn envelope(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k: usize = 0;
    let mut any = false;
    for q in 0..n {
        if !f[q].is_finite() {
            continue;
        }
        if !any {
            any = true;
            v[0] = q;
            z[0] = f64::NEG_INFINITY;
            z[1] = f64::INFINITY;
            k = 0;
            continue;
        }
        let qf = q as f64;
        loop {
            let p = v[k] as f64;
            let s = ((f[q] + qf * qf) - (f[v[k]] + p * p)) / (2.0 * (qf - p));
            // z[0] = −∞, so k never goes below 0.
            if s <= z[k] {
                k -= 1;
            } else {
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
        }
    }
    if !any {
        out.fill(f64::INFINITY);
        return;
    }
    let mut k = 0;
    for (q, o) in out.iter_mut().enumerate() {
        let qf = q as f64;
        while z[k + 1] < qf {
            k += 1;
        }
        let p = v[k] as f64;
        *o = (qf - p) * (qf - p) + f[v[k]];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The brute-force squared distance of every cell to the nearest occupied one.
    fn brute(cells: &[Cell], w: usize, h: usize) -> Vec<f64> {
        (0..w * h)
            .map(|j| {
                let (x, y) = ((j % w) as f64, (j / w) as f64);
                cells
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| **c == Cell::Occupied)
                    .map(|(i, _)| {
                        let (ox, oy) = ((i % w) as f64, (i / w) as f64);
                        (x - ox).powi(2) + (y - oy).powi(2)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn the_distance_transform_is_exact_against_brute_force() {
        let (w, h) = (37, 23);
        // A deterministic scatter of occupied cells, unknown and free elsewhere.
        let mut state = 12345u64;
        let cells: Vec<Cell> = (0..w * h)
            .map(|_| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                match state >> 60 {
                    0 => Cell::Occupied,
                    1..=3 => Cell::Unknown,
                    _ => Cell::Free,
                }
            })
            .collect();
        assert!(cells.contains(&Cell::Occupied));
        assert_eq!(squared_distances(&cells, w, h), brute(&cells, w, h));
        // One occupied cell in a corner, and none at all.
        let mut one = vec![Cell::Free; w * h];
        one[w * h - 1] = Cell::Occupied;
        assert_eq!(squared_distances(&one, w, h), brute(&one, w, h));
        let none = vec![Cell::Free; w * h];
        assert!(
            squared_distances(&none, w, h)
                .iter()
                .all(|d| d.is_infinite())
        );
    }
}
