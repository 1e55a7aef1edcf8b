//! Every cheapest path from the robot at once: one Dijkstra search over the costmap, with the same
//! steps and step costs as [`plan_path`](super::plan_path), as move_base's global planner runs
//! Dijkstra (`use_dijkstra true`, reference §3.1 "Planner").
//!
//! One search per decision answers "how far, and by which path" for every frontier and every
//! revisit candidate; an A* per goal would redo most of the same work for each of them.
//!
//! The robot's own cell is always the start, whatever its cost: the robot is physically there, and
//! move_base clears the robot's cell before planning for the same reason (a map update can leave
//! the robot inside the inscribed band of a wall). Every other cell on a path is traversable.

use std::collections::BinaryHeap;

use model::grid::CellIndex;

use super::error::{ExploreError, check};
use super::path::{Entry, Path, PathParams, assemble, for_each_step};
use crate::mapping::costmap::Costmap;

/// The search tree from one start.
#[derive(Debug, Clone)]
pub struct Reach {
    width: usize,
    start: [f64; 2],
    start_cell: usize,
    cost: Vec<f64>,
    parent: Vec<usize>,
}

impl Reach {
    /// Searches the whole costmap from `start` (m, world frame).
    pub fn new(
        costmap: &Costmap,
        start: [f64; 2],
        params: PathParams,
    ) -> Result<Self, ExploreError> {
        check(
            "cost_weight",
            "finite and ≥ 0",
            params.cost_weight,
            params.cost_weight.is_finite() && params.cost_weight >= 0.0,
        )?;
        let s = costmap
            .map()
            .cell_of(start)
            .ok_or(ExploreError::OutsideMap {
                what: "start",
                x: start[0],
                y: start[1],
            })?;
        let width = costmap.width();
        let n = width * costmap.height();
        let si = s.y * width + s.x;
        let mut cost = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut done = vec![false; n];
        let mut heap = BinaryHeap::new();
        cost[si] = 0.0;
        heap.push(Entry { f: 0.0, cell: si });
        while let Some(Entry { cell, .. }) = heap.pop() {
            if done[cell] {
                continue;
            }
            done[cell] = true;
            for_each_step(costmap, cell, params.cost_weight, |next, step| {
                let c = cost[cell] + step;
                if c < cost[next] {
                    cost[next] = c;
                    parent[next] = cell;
                    heap.push(Entry { f: c, cell: next });
                }
            });
        }
        Ok(Self {
            width,
            start,
            start_cell: si,
            cost,
            parent,
        })
    }

    /// The search cost to the cell (path length weighted by the inflation cost), `None` if the
    /// cell is unreachable or outside the map.
    pub fn cost(&self, cell: CellIndex) -> Option<f64> {
        if cell.x >= self.width {
            return None;
        }
        self.cost
            .get(cell.y * self.width + cell.x)
            .copied()
            .filter(|c| c.is_finite())
    }

    /// Whether a path reaches the cell.
    pub fn reaches(&self, cell: CellIndex) -> bool {
        self.cost(cell).is_some()
    }

    /// The reachable cell nearest to `goal` (m) whose centre lies within `tolerance` of it, the
    /// goal's own cell first: move_base's `make_plan` tolerance. Ties go to the lower cost, then to
    /// the lower cell offset. `None` if no reachable cell is that close.
    pub fn nearest_reachable(
        &self,
        costmap: &Costmap,
        goal: [f64; 2],
        tolerance: f64,
    ) -> Option<CellIndex> {
        let map = costmap.map();
        let own = map.cell_of(goal)?;
        if self.reaches(own) {
            return Some(own);
        }
        if !(tolerance.is_finite() && tolerance > 0.0) {
            return None;
        }
        let k = (tolerance / map.resolution()).ceil() as usize + 1;
        let (x0, y0) = (own.x.saturating_sub(k), own.y.saturating_sub(k));
        let (x1, y1) = (
            (own.x + k).min(map.width() - 1),
            (own.y + k).min(map.height() - 1),
        );
        let mut best: Option<(f64, f64, CellIndex)> = None;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let c = CellIndex::new(x, y);
                let Some(cost) = self.cost(c) else {
                    continue;
                };
                let p = map.cell_center(c);
                let d = (p[0] - goal[0]).hypot(p[1] - goal[1]);
                if d > tolerance {
                    continue;
                }
                // Row-major visiting order makes "first found" the lower offset on a full tie.
                if best.is_none_or(|(bd, bc, _)| d < bd || (d == bd && cost < bc)) {
                    best = Some((d, cost, c));
                }
            }
        }
        best.map(|(_, _, c)| c)
    }

    /// The path to `cell`, ending exactly at `end` (the goal itself when it lies in `cell`, else the
    /// cell's centre, as the caller decides); `None` if the cell is unreachable.
    pub fn path_to(&self, costmap: &Costmap, cell: CellIndex, end: [f64; 2]) -> Option<Path> {
        if !self.reaches(cell) {
            return None;
        }
        let gi = cell.y * self.width + cell.x;
        Some(assemble(
            costmap,
            &self.parent,
            self.start_cell,
            gi,
            self.start,
            end,
        ))
    }

    /// The path to the reachable cell nearest `goal` within `tolerance`, ending at `goal` when that
    /// is the goal's own cell and at the cell's centre otherwise.
    pub fn path_near(&self, costmap: &Costmap, goal: [f64; 2], tolerance: f64) -> Option<Path> {
        let cell = self.nearest_reachable(costmap, goal, tolerance)?;
        let end = if costmap.map().cell_of(goal) == Some(cell) {
            goal
        } else {
            costmap.map().cell_center(cell)
        };
        self.path_to(costmap, cell, end)
    }
}
