//! The planner's probabilistic occupancy grid: log-odds cells updated by depth rays, with
//! RTAB-Map's parameters as iRotate configured them (reference §5: `Grid/CellSize` 0.05,
//! `ProbHit` 0.8, `ProbMiss` 0.4, clamping 0.001/0.999, `OccupancyThr` 0.55).
//!
//! Bounds are fixed at construction. The worlds are of known size, so the caller sizes the grid
//! from the world's extent plus a margin ([`LogOddsGrid::covering`]); a fixed frame keeps cell
//! indices stable across a run and across a rebuild after graph optimisation, which a growing
//! grid would shift. Ray parts outside the bounds are ignored.
//!
//! One frame updates a cell at most once, a hit winning over a miss, as RTAB-Map merges a node's
//! local grid: with 256 rays over 69°, the cells near the camera are crossed by dozens of rays of
//! the same frame, and counting each crossing would make one frame look like dozens of
//! independent observations.

use std::ops::ControlFlow;

use model::grid::{Cell, CellIndex, OccupancyGrid};
use model::raycast::Ray;

use super::depth::DepthRays;
use super::error::{MappingError, check};

/// How far past a return the hit cell is looked up, m: a simulated return lies exactly on the
/// face of the cell it hit, and a ray travelling towards −x or −y would otherwise name the free
/// cell in front of that face. Far below a cell, far above the grid's snap (5·10⁻¹¹ m).
const HIT_NUDGE: f64 = 1e-6;

/// Sensor-model probabilities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogOddsParams {
    /// Occupancy probability a return gives its cell (> 0.5).
    pub prob_hit: f64,
    /// Occupancy probability a ray passing through gives a cell (< 0.5).
    pub prob_miss: f64,
    /// Lowest and highest probability a cell may reach, so that it can still change its mind.
    pub clamp_min: f64,
    pub clamp_max: f64,
    /// A cell is occupied above this probability.
    pub occupied_thresh: f64,
}

impl Default for LogOddsParams {
    fn default() -> Self {
        Self {
            prob_hit: 0.8,
            prob_miss: 0.4,
            clamp_min: 0.001,
            clamp_max: 0.999,
            occupied_thresh: 0.55,
        }
    }
}

impl LogOddsParams {
    fn validate(&self) -> Result<(), MappingError> {
        let open = |p: f64| p > 0.0 && p < 1.0;
        check(
            "prob_hit",
            "in (0.5, 1)",
            self.prob_hit,
            open(self.prob_hit) && self.prob_hit > 0.5,
        )?;
        check(
            "prob_miss",
            "in (0, 0.5)",
            self.prob_miss,
            open(self.prob_miss) && self.prob_miss < 0.5,
        )?;
        check(
            "clamp_min",
            "in (0, 0.5)",
            self.clamp_min,
            open(self.clamp_min) && self.clamp_min < 0.5,
        )?;
        check(
            "clamp_max",
            "in (0.5, 1)",
            self.clamp_max,
            open(self.clamp_max) && self.clamp_max > 0.5,
        )?;
        check(
            "occupied_thresh",
            "in (0, 1)",
            self.occupied_thresh,
            open(self.occupied_thresh),
        )?;
        Ok(())
    }
}

/// ln(p / (1 − p)).
pub fn log_odds(p: f64) -> f64 {
    (p / (1.0 - p)).ln()
}

/// The probability of a log-odds value.
pub fn probability(l: f64) -> f64 {
    1.0 / (1.0 + (-l).exp())
}

/// Binary entropy of a probability, bits (0 at 0 and 1).
pub fn entropy_bits(p: f64) -> f64 {
    let term = |q: f64| if q > 0.0 { -q * q.log2() } else { 0.0 };
    term(p) + term(1.0 - p)
}

/// A fixed rectangle of log-odds cells; a cell no ray has touched is unknown.
#[derive(Debug, Clone)]
pub struct LogOddsGrid {
    /// The geometry (size, resolution, origin) and the ray traversal; its cells are unused.
    frame: OccupancyGrid,
    params: LogOddsParams,
    hit: f64,
    miss: f64,
    min: f64,
    max: f64,
    log_odds: Vec<f64>,
    observed: Vec<bool>,
}

impl LogOddsGrid {
    /// A `width` × `height` grid of unknown cells, lower-left corner at `origin`.
    pub fn new(
        width: usize,
        height: usize,
        resolution: f64,
        origin: [f64; 2],
        params: LogOddsParams,
    ) -> Result<Self, MappingError> {
        params.validate()?;
        let frame = OccupancyGrid::new(width, height, resolution, origin, Cell::Unknown)?;
        let len = width * height;
        Ok(Self {
            frame,
            params,
            hit: log_odds(params.prob_hit),
            miss: log_odds(params.prob_miss),
            min: log_odds(params.clamp_min),
            max: log_odds(params.clamp_max),
            log_odds: vec![0.0; len],
            observed: vec![false; len],
        })
    }

    /// The smallest grid at `resolution` whose cells cover the rectangle `[min, max]`, with the
    /// origin at `min`: how a caller sizes the map from the world's extent.
    pub fn covering(
        min: [f64; 2],
        max: [f64; 2],
        resolution: f64,
        params: LogOddsParams,
    ) -> Result<Self, MappingError> {
        check(
            "resolution",
            "finite and > 0",
            resolution,
            resolution.is_finite() && resolution > 0.0,
        )?;
        let cells = |lo: f64, hi: f64, name| {
            let n = ((hi - lo) / resolution).ceil();
            check(
                name,
                "finite with max > min",
                hi - lo,
                (1.0..1e9).contains(&n),
            )
            .map(|_| n as usize)
        };
        let width = cells(min[0], max[0], "map width")?;
        let height = cells(min[1], max[1], "map height")?;
        Self::new(width, height, resolution, min, params)
    }

    /// A grid like `template` (same bounds and parameters) built from scratch from `frames`
    /// (camera pose `[x, y, yaw]` and its rays), in order: the map re-assembled at the poses a
    /// graph optimisation produced.
    pub fn rebuild<'a, I>(template: &Self, frames: I) -> Result<Self, MappingError>
    where
        I: IntoIterator<Item = (&'a [f64; 3], &'a DepthRays)>,
    {
        let mut grid = template.clone();
        grid.clear();
        for (pose, rays) in frames {
            grid.insert_frame(*pose, rays)?;
        }
        Ok(grid)
    }

    /// Every cell back to unknown.
    pub fn clear(&mut self) {
        self.log_odds.fill(0.0);
        self.observed.fill(false);
    }

    pub fn params(&self) -> LogOddsParams {
        self.params
    }

    /// The grid's geometry (its cells are all unknown; see [`Self::to_occupancy_grid`]).
    pub fn geometry(&self) -> &OccupancyGrid {
        &self.frame
    }

    pub fn width(&self) -> usize {
        self.frame.width()
    }

    pub fn height(&self) -> usize {
        self.frame.height()
    }

    pub fn resolution(&self) -> f64 {
        self.frame.resolution()
    }

    pub fn origin(&self) -> [f64; 2] {
        self.frame.origin()
    }

    /// The cell's occupancy probability (0.5 if never observed), `None` outside the grid.
    pub fn probability(&self, index: CellIndex) -> Option<f64> {
        self.offset(index).map(|i| probability(self.log_odds[i]))
    }

    /// Whether any ray has updated the cell.
    pub fn is_observed(&self, index: CellIndex) -> Option<bool> {
        self.offset(index).map(|i| self.observed[i])
    }

    /// The cell's trinary state, `None` outside the grid.
    pub fn state(&self, index: CellIndex) -> Option<Cell> {
        self.offset(index).map(|i| self.state_at(i))
    }

    /// Applies one return (`hit`) or one pass (`!hit`) to a cell; false outside the grid.
    pub fn update_cell(&mut self, index: CellIndex, hit: bool) -> bool {
        match self.offset(index) {
            Some(i) => {
                self.apply(i, hit);
                true
            }
            None => false,
        }
    }

    /// One depth ray from `origin` at world angle `angle`: the cells it crosses become freer, and
    /// the cell where it returned (a finite `depth` ≤ `max_range`) more occupied. A ray with no
    /// return (`+∞`, or beyond `max_range`) clears up to `max_range` and marks no hit.
    pub fn insert_ray(
        &mut self,
        origin: [f64; 2],
        angle: f64,
        depth: f64,
        max_range: f64,
    ) -> Result<(), MappingError> {
        check_pose([origin[0], origin[1], angle])?;
        check_max_range(max_range)?;
        check_depth(0, depth)?;
        let (mut free, mut hits) = (Vec::new(), Vec::new());
        self.trace(origin, angle, depth, max_range, &mut free, &mut hits);
        self.apply_observation(free, hits);
        Ok(())
    }

    /// A whole camera frame at camera pose `[x, y, yaw]` (world frame): each cell it saw updated
    /// once. The frame is checked first, so a bad ray changes nothing.
    pub fn insert_frame(&mut self, pose: [f64; 3], rays: &DepthRays) -> Result<(), MappingError> {
        check_pose(pose)?;
        check_max_range(rays.max_range)?;
        if !(rays.angle_min.is_finite()
            && rays.angle_increment.is_finite()
            && rays.angle_increment >= 0.0)
        {
            return Err(MappingError::Bearings {
                min: rays.angle_min,
                step: rays.angle_increment,
            });
        }
        for (i, &d) in rays.depths.iter().enumerate() {
            check_depth(i, d)?;
        }
        let (mut free, mut hits) = (Vec::new(), Vec::new());
        for (i, &d) in rays.depths.iter().enumerate() {
            let angle = pose[2] + rays.bearing(i);
            self.trace(
                [pose[0], pose[1]],
                angle,
                d,
                rays.max_range,
                &mut free,
                &mut hits,
            );
        }
        self.apply_observation(free, hits);
        Ok(())
    }

    /// The trinary map: occupied above the threshold, free if observed and not occupied, unknown
    /// if never observed.
    pub fn to_occupancy_grid(&self) -> OccupancyGrid {
        let mut grid = self.frame.clone();
        for y in 0..self.height() {
            for x in 0..self.width() {
                let i = y * self.width() + x;
                grid.set(CellIndex::new(x, y), self.state_at(i));
            }
        }
        grid
    }

    /// Σ of the binary entropy (bits) over observed cells: the paper's total, which leaves the
    /// unknown cells (1 bit each) out (slam-and-metrics §3.3).
    pub fn entropy_sum(&self) -> f64 {
        self.log_odds
            .iter()
            .zip(&self.observed)
            .filter(|(_, seen)| **seen)
            .map(|(l, _)| entropy_bits(probability(*l)))
            .sum()
    }

    /// How many cells have been observed.
    pub fn known_cells(&self) -> usize {
        self.observed.iter().filter(|seen| **seen).count()
    }

    /// Area of the observed cells, m².
    pub fn known_area_m2(&self) -> f64 {
        self.known_cells() as f64 * self.frame.cell_area()
    }

    /// Mean entropy per observed cell, bits in [0, 1] (0 for an empty map): the paper's
    /// "normalised entropy", total / (area / cell area).
    pub fn normalized_entropy(&self) -> f64 {
        match self.known_cells() {
            0 => 0.0,
            n => self.entropy_sum() / n as f64,
        }
    }

    fn offset(&self, index: CellIndex) -> Option<usize> {
        self.frame
            .contains(index)
            .then(|| index.y * self.width() + index.x)
    }

    fn state_at(&self, i: usize) -> Cell {
        if !self.observed[i] {
            Cell::Unknown
        } else if probability(self.log_odds[i]) > self.params.occupied_thresh {
            Cell::Occupied
        } else {
            Cell::Free
        }
    }

    fn apply(&mut self, i: usize, hit: bool) {
        let step = if hit { self.hit } else { self.miss };
        self.log_odds[i] = (self.log_odds[i] + step).clamp(self.min, self.max);
        self.observed[i] = true;
    }

    /// Updates each cell once: hits first, then the freed cells that are not hits. Sorting makes
    /// the result independent of the order rays were traced in.
    fn apply_observation(&mut self, mut free: Vec<usize>, mut hits: Vec<usize>) {
        hits.sort_unstable();
        hits.dedup();
        free.sort_unstable();
        free.dedup();
        for &i in &hits {
            self.apply(i, true);
        }
        for &i in &free {
            if hits.binary_search(&i).is_err() {
                self.apply(i, false);
            }
        }
    }

    /// The cell offsets one (checked) ray frees and hits.
    fn trace(
        &self,
        origin: [f64; 2],
        angle: f64,
        depth: f64,
        max_range: f64,
        free: &mut Vec<usize>,
        hits: &mut Vec<usize>,
    ) {
        let Some(ray) = Ray::from_angle(origin, angle) else {
            return;
        };
        let returned = depth <= max_range;
        let end = if returned { depth } else { max_range };
        let hit = if returned {
            self.frame
                .cell_of(ray.at(depth + HIT_NUDGE))
                .and_then(|c| self.offset(c))
        } else {
            None
        };
        if let Some(h) = hit {
            hits.push(h);
        }
        let width = self.width();
        self.frame.visit_cells(&ray, end, |visit| {
            // A cell the ray only grazes was not seen through; one it enters at `end` lies past
            // the measurement.
            if !visit.grazed && visit.enter < end {
                let i = visit.cell.y * width + visit.cell.x;
                if Some(i) != hit {
                    free.push(i);
                }
            }
            ControlFlow::Continue(())
        });
    }
}

fn check_pose(pose: [f64; 3]) -> Result<(), MappingError> {
    if pose.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(MappingError::Pose(pose[0], pose[1], pose[2]))
    }
}

fn check_max_range(max_range: f64) -> Result<(), MappingError> {
    check(
        "max_range",
        "finite and > 0",
        max_range,
        max_range.is_finite() && max_range > 0.0,
    )
    .map(|_| ())
}

fn check_depth(index: usize, depth: f64) -> Result<(), MappingError> {
    if depth > 0.0 {
        Ok(())
    } else {
        Err(MappingError::Depth { index, depth })
    }
}
