//! Shortest paths on the costmap from the robot to a goal: A* over 8-connected cells, the
//! deterministic stand-in for move_base's Dijkstra global planner with `allow_unknown false`
//! (reference §3.1 "Planner").
//!
//! A step costs its length times `1 + weight · cost / 252`, so the path keeps off walls where the
//! detour is cheap; the octile distance is an admissible heuristic for that, so the path found is
//! optimal. The robot's centre never enters an unknown, occupied or inscribed cell (within the
//! robot radius of an obstacle), and a diagonal step never cuts the corner of such a cell.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use model::grid::CellIndex;

use super::error::{ExploreError, check};
use crate::mapping::costmap::{Costmap, MAX_INFLATED};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathParams {
    /// How much the inflation cost lengthens a step: 0 for the plain shortest path.
    pub cost_weight: f64,
}

impl Default for PathParams {
    fn default() -> Self {
        Self { cost_weight: 1.0 }
    }
}

/// A planned path.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// The cells from the robot's to the goal's.
    pub cells: Vec<CellIndex>,
    /// The robot's position, the centres of the cells in between, the goal, m.
    pub points: Vec<[f64; 2]>,
    /// Length of `points` as a polyline, m.
    pub length: f64,
}

/// The cheapest path from `start` to `goal` (m, world frame), `None` if there is none (including
/// when either end is in a cell the robot may not be in).
pub fn plan_path(
    costmap: &Costmap,
    start: [f64; 2],
    goal: [f64; 2],
    params: PathParams,
) -> Result<Option<Path>, ExploreError> {
    check(
        "cost_weight",
        "finite and ≥ 0",
        params.cost_weight,
        params.cost_weight.is_finite() && params.cost_weight >= 0.0,
    )?;
    let map = costmap.map();
    let locate = |what, p: [f64; 2]| {
        map.cell_of(p).ok_or(ExploreError::OutsideMap {
            what,
            x: p[0],
            y: p[1],
        })
    };
    let (s, g) = (locate("start", start)?, locate("goal", goal)?);
    if !costmap.is_traversable(s) || !costmap.is_traversable(g) {
        return Ok(None);
    }
    let w = costmap.width();
    let offset = |c: CellIndex| c.y * w + c.x;
    let r = map.resolution();
    let heuristic = |i: usize| {
        let (dx, dy) = ((i % w).abs_diff(g.x) as f64, (i / w).abs_diff(g.y) as f64);
        r * (dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy))
    };
    let n_cells = w * costmap.height();
    let mut best = vec![f64::INFINITY; n_cells];
    let mut parent = vec![usize::MAX; n_cells];
    let mut done = vec![false; n_cells];
    let mut heap = BinaryHeap::new();
    let (si, gi) = (offset(s), offset(g));
    best[si] = 0.0;
    heap.push(Entry {
        f: heuristic(si),
        cell: si,
    });
    while let Some(Entry { cell, .. }) = heap.pop() {
        if done[cell] {
            continue;
        }
        done[cell] = true;
        if cell == gi {
            break;
        }
        for_each_step(costmap, cell, params.cost_weight, |n, step| {
            let g_new = best[cell] + step;
            if g_new < best[n] {
                best[n] = g_new;
                parent[n] = cell;
                heap.push(Entry {
                    f: g_new + heuristic(n),
                    cell: n,
                });
            }
        });
    }
    if !done[gi] {
        return Ok(None);
    }
    Ok(Some(assemble(costmap, &parent, si, gi, start, goal)))
}

/// Calls `f(neighbour, cost)` for every step the robot's centre may take from the cell at offset
/// `cell`: into a traversable 8-neighbour, diagonally only when both cells beside the diagonal are
/// traversable too, at the cost length · (1 + `cost_weight` · cost / 252). Shared by every search
/// on the costmap, so they all agree on what a path may do.
pub(crate) fn for_each_step(
    costmap: &Costmap,
    cell: usize,
    cost_weight: f64,
    mut f: impl FnMut(usize, f64),
) {
    let (w, h) = (costmap.width(), costmap.height());
    let r = costmap.map().resolution();
    let open_cell = |x: i64, y: i64| {
        x >= 0
            && y >= 0
            && x < w as i64
            && y < h as i64
            && costmap.is_traversable(CellIndex::new(x as usize, y as usize))
    };
    let (x, y) = ((cell % w) as i64, (cell / w) as i64);
    for (dx, dy) in STEPS {
        let (nx, ny) = (x + dx, y + dy);
        if !open_cell(nx, ny)
            || (dx != 0 && dy != 0 && !(open_cell(x + dx, y) && open_cell(x, y + dy)))
        {
            continue;
        }
        let n = ny as usize * w + nx as usize;
        let len = if dx != 0 && dy != 0 {
            r * std::f64::consts::SQRT_2
        } else {
            r
        };
        let penalty = f64::from(costmap.costs()[n]) / f64::from(MAX_INFLATED);
        f(n, len * (1.0 + cost_weight * penalty));
    }
}

/// The path from offset `si` to offset `gi` along `parent` links (each cell's predecessor, as a
/// search left them), with the exact `start` and `end` points at its ends and cell centres in
/// between.
pub(crate) fn assemble(
    costmap: &Costmap,
    parent: &[usize],
    si: usize,
    gi: usize,
    start: [f64; 2],
    end: [f64; 2],
) -> Path {
    let w = costmap.width();
    let map = costmap.map();
    let mut cells = vec![CellIndex::new(gi % w, gi / w)];
    let mut i = gi;
    // At most one step per cell: a broken parent chain cannot loop forever.
    while i != si && cells.len() <= parent.len() {
        i = parent[i];
        if i == usize::MAX {
            break;
        }
        cells.push(CellIndex::new(i % w, i / w));
    }
    cells.reverse();
    // The robot's own position and the goal itself at the ends, cell centres in between.
    let inner = &cells[1..cells.len().saturating_sub(1).max(1)];
    let mut points = vec![start];
    points.extend(inner.iter().map(|c| map.cell_center(*c)));
    points.push(end);
    let length = points
        .windows(2)
        .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
        .sum();
    Path {
        cells,
        points,
        length,
    }
}

/// The 8 neighbour steps, in the fixed order ties are broken in.
const STEPS: [(i64, i64); 8] = [
    (1, 0),
    (0, 1),
    (-1, 0),
    (0, -1),
    (1, 1),
    (-1, 1),
    (-1, -1),
    (1, -1),
];

/// An open-list entry: the lowest `f` first, the lowest cell offset on a tie.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Entry {
    pub(crate) f: f64,
    pub(crate) cell: usize,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .f
            .total_cmp(&self.f)
            .then_with(|| other.cell.cmp(&self.cell))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
