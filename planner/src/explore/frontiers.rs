//! Frontiers on the trinary map: where known free space meets the unknown, clustered, filtered
//! and given a goal point as iRotate's `frontier_exploration.cpp` does (reference §3.1
//! "Frontiers", slam-and-metrics §5.2).
//!
//! Differences from the original, on purpose:
//! - A frontier cell is a *free* cell with an unknown 8-neighbour (the original grows clusters
//!   over the unknown cells with a free 8-neighbour, step 4): the goal then lies in space the
//!   robot can stand in. Clusters are 8-connected.
//! - Every frontier of the map is returned, not only those the BFS from the robot reaches
//!   (step 3): reachability is the path planner's answer, and a frontier behind a closed door is
//!   still worth knowing about.
//! - The outside of the map is not unknown here: the map's bounds are the world's, nothing lies
//!   beyond them to explore.

use std::collections::VecDeque;

use model::grid::{Cell, CellIndex, OccupancyGrid};

use super::error::{ExploreError, check};

/// Filters, with the reference's values as defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontierParams {
    /// A cluster is kept only with **more than** this many cells (launch `frontier_size: 5`,
    /// step 5).
    pub min_cells: usize,
    /// A goal needs no occupied cell within ±this many cells in x and y (±8 = ±0.4 m, step 6).
    pub clearance_cells: usize,
    /// Goals inside the box of this half-width (m) around the robot are dropped (step 7: "a
    /// 0.8 m box around the robot").
    pub robot_box: f64,
}

impl Default for FrontierParams {
    fn default() -> Self {
        Self {
            min_cells: 5,
            clearance_cells: 8,
            robot_box: 0.8,
        }
    }
}

/// One frontier cluster.
#[derive(Debug, Clone, PartialEq)]
pub struct Frontier {
    /// Its cells, bottom row first, left to right in a row.
    pub cells: Vec<CellIndex>,
    /// Mean of the cells' centres, m.
    pub centroid: [f64; 2],
    /// Where to go: the centroid if it is clear of obstacles, else the cluster cell nearest to it
    /// that is (its centre), m.
    pub goal: [f64; 2],
    /// The cell holding `goal`.
    pub goal_cell: CellIndex,
}

/// The frontiers of `map` seen from a robot at `robot` (m), ordered by their lowest cell
/// (bottom row first, then left to right).
pub fn find_frontiers(
    map: &OccupancyGrid,
    robot: [f64; 2],
    params: FrontierParams,
) -> Result<Vec<Frontier>, ExploreError> {
    if !(robot[0].is_finite() && robot[1].is_finite()) {
        return Err(ExploreError::OutsideMap {
            what: "robot",
            x: robot[0],
            y: robot[1],
        });
    }
    check(
        "robot_box",
        "finite and ≥ 0",
        params.robot_box,
        params.robot_box.is_finite() && params.robot_box >= 0.0,
    )?;
    let (w, h) = (map.width(), map.height());
    let cells = map.cells();
    let is_frontier =
        |i: usize| cells[i] == Cell::Free && neighbours(i, w, h).any(|j| cells[j] == Cell::Unknown);
    let occupied = OccupiedCounts::new(map);
    let mut seen = vec![false; w * h];
    let mut out = Vec::new();
    for seed in 0..w * h {
        if seen[seed] || !is_frontier(seed) {
            continue;
        }
        // Breadth-first over 8-connected frontier cells.
        let mut cluster = Vec::new();
        let mut queue = VecDeque::from([seed]);
        seen[seed] = true;
        while let Some(i) = queue.pop_front() {
            cluster.push(i);
            for j in neighbours(i, w, h) {
                if !seen[j] && is_frontier(j) {
                    seen[j] = true;
                    queue.push_back(j);
                }
            }
        }
        if cluster.len() <= params.min_cells {
            continue;
        }
        cluster.sort_unstable();
        let cells: Vec<CellIndex> = cluster
            .iter()
            .map(|&i| CellIndex::new(i % w, i / w))
            .collect();
        let n = cells.len() as f64;
        let sum = cells.iter().fold([0.0, 0.0], |acc, c| {
            let p = map.cell_center(*c);
            [acc[0] + p[0], acc[1] + p[1]]
        });
        let centroid = [sum[0] / n, sum[1] / n];
        let clear = |c: CellIndex| !occupied.any_within(c, params.clearance_cells);
        let goal = match map.cell_of(centroid) {
            Some(c) if clear(c) => Some((centroid, c)),
            _ => {
                // The clear cluster cell nearest the centroid; the first in row order on a tie.
                let mut best: Option<(f64, CellIndex)> = None;
                for &c in &cells {
                    let p = map.cell_center(c);
                    let d = (p[0] - centroid[0]).hypot(p[1] - centroid[1]);
                    if clear(c) && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, c));
                    }
                }
                best.map(|(_, c)| (map.cell_center(c), c))
            }
        };
        let Some((goal, goal_cell)) = goal else {
            continue;
        };
        let near_robot = (goal[0] - robot[0]).abs() <= params.robot_box
            && (goal[1] - robot[1]).abs() <= params.robot_box;
        if near_robot {
            continue;
        }
        out.push(Frontier {
            cells,
            centroid,
            goal,
            goal_cell,
        });
    }
    Ok(out)
}

/// The in-grid 8-neighbours of offset `i`, in a fixed order.
fn neighbours(i: usize, w: usize, h: usize) -> impl Iterator<Item = usize> {
    let (x, y) = ((i % w) as i64, (i / w) as i64);
    (-1..=1_i64)
        .flat_map(move |dy| (-1..=1_i64).map(move |dx| (x + dx, y + dy)))
        .filter(move |&(nx, ny)| {
            (nx, ny) != (x, y) && nx >= 0 && ny >= 0 && nx < w as i64 && ny < h as i64
        })
        .map(move |(nx, ny)| ny as usize * w + nx as usize)
}

/// A summed-area table of occupied cells: "any obstacle within ±k cells?" in constant time.
struct OccupiedCounts {
    w: usize,
    h: usize,
    /// `sums[(y) * (w+1) + x]` = occupied cells in columns < x and rows < y.
    sums: Vec<u32>,
}

impl OccupiedCounts {
    fn new(map: &OccupancyGrid) -> Self {
        let (w, h) = (map.width(), map.height());
        let mut sums = vec![0_u32; (w + 1) * (h + 1)];
        for y in 0..h {
            for x in 0..w {
                let occ = u32::from(map.cells()[y * w + x] == Cell::Occupied);
                sums[(y + 1) * (w + 1) + x + 1] =
                    occ + sums[y * (w + 1) + x + 1] + sums[(y + 1) * (w + 1) + x]
                        - sums[y * (w + 1) + x];
            }
        }
        Self { w, h, sums }
    }

    fn any_within(&self, c: CellIndex, k: usize) -> bool {
        let (x0, y0) = (c.x.saturating_sub(k), c.y.saturating_sub(k));
        let (x1, y1) = ((c.x + k + 1).min(self.w), (c.y + k + 1).min(self.h));
        let s = |x: usize, y: usize| self.sums[y * (self.w + 1) + x];
        s(x1, y1) + s(x0, y0) - s(x0, y1) - s(x1, y0) > 0
    }
}
