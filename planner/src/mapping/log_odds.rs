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
//! independent observations. A per-cell stamp (the number of the frame that last updated it)
//! enforces that in one pass: the frame's hits are applied first, then each freed cell not yet
//! stamped. This replaced collecting, sorting and deduplicating the frame's cells, which was more
//! than half of a map re-assembly; the result is the same to the bit, because each cell gets the
//! same single update either way.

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
    /// Per cell, the number of the last frame that updated it (0: none yet).
    stamps: Vec<u32>,
    /// The number of the last frame inserted.
    frames: u32,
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
            stamps: vec![0; len],
            frames: 0,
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
        self.observe(origin, std::iter::once((angle, depth)), max_range);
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
        let bearings = (0..rays.depths.len()).map(|i| pose[2] + rays.bearing(i));
        self.observe(
            [pose[0], pose[1]],
            bearings.zip(rays.depths.iter().copied()),
            rays.max_range,
        );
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
        self.log_odds[i] = update(self.log_odds[i], step, self.min, self.max);
        self.observed[i] = true;
    }

    /// One frame of (checked) rays `(world angle, depth)` from `origin`: each cell it saw updated
    /// once, a hit if any ray returned in it, else a miss.
    fn observe(
        &mut self,
        origin: [f64; 2],
        rays: impl Iterator<Item = (f64, f64)>,
        max_range: f64,
    ) {
        let stamp = self.next_stamp();
        let mut traced = Vec::with_capacity(rays.size_hint().0);
        // Hits first, so that a cell one ray returned in and another passed through is a hit.
        for (angle, depth) in rays {
            let Some(ray) = Ray::from_angle(origin, angle) else {
                continue;
            };
            let returned = depth <= max_range;
            if let Some(h) = returned.then(|| self.hit_cell(&ray, depth)).flatten()
                && self.stamps[h] != stamp
            {
                self.stamps[h] = stamp;
                self.apply(h, true);
            }
            traced.push((ray, if returned { depth } else { max_range }));
        }
        let width = self.width();
        let (miss, min, max) = (self.miss, self.min, self.max);
        let (log_odds, observed, stamps) =
            (&mut self.log_odds, &mut self.observed, &mut self.stamps);
        for (ray, end) in &traced {
            self.frame.visit_cells(ray, *end, |visit| {
                // A cell the ray only grazes was not seen through; one it enters at `end` lies
                // past the measurement. A stamped cell is a hit of this frame or already freed.
                if !visit.grazed && visit.enter < *end {
                    let i = visit.cell.y * width + visit.cell.x;
                    if stamps[i] != stamp {
                        stamps[i] = stamp;
                        log_odds[i] = update(log_odds[i], miss, min, max);
                        observed[i] = true;
                    }
                }
                ControlFlow::Continue(())
            });
        }
    }

    /// A fresh frame number for [`Self::observe`]; on wrap-around every stamp is reset first so
    /// that no old stamp can equal a new number.
    fn next_stamp(&mut self) -> u32 {
        if self.frames == u32::MAX {
            self.stamps.fill(0);
            self.frames = 0;
        }
        self.frames += 1;
        self.frames
    }

    /// The cell a ray that returned at `depth` hit, if it is in the grid.
    fn hit_cell(&self, ray: &Ray, depth: f64) -> Option<usize> {
        self.frame
            .cell_of(ray.at(depth + HIT_NUDGE))
            .and_then(|c| self.offset(c))
    }
}

/// One log-odds update, clamped; the single definition both update paths share.
fn update(l: f64, step: f64, min: f64, max: f64) -> f64 {
    (l + step).clamp(min, max)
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

/// The insertion this module had before stamps: collect the frame's cells, sort, deduplicate,
/// apply the hits, then the freed cells that are not hits. Kept as the reference the stamped
/// insertion must match bit for bit.
#[cfg(test)]
impl LogOddsGrid {
    fn insert_frame_sorted(&mut self, pose: [f64; 3], rays: &DepthRays) {
        let (mut free, mut hits) = (Vec::new(), Vec::new());
        for (i, &d) in rays.depths.iter().enumerate() {
            let angle = pose[2] + rays.bearing(i);
            self.trace_sorted(
                [pose[0], pose[1]],
                angle,
                d,
                rays.max_range,
                &mut free,
                &mut hits,
            );
        }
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

    fn trace_sorted(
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn bits(g: &LogOddsGrid) -> (Vec<u64>, Vec<bool>) {
        (
            g.log_odds.iter().map(|l| l.to_bits()).collect(),
            g.observed.clone(),
        )
    }

    /// A frame of `rays` bearings over ~70° with depths that exercise every case: short and long
    /// returns, returns exactly on cell faces, no return, exactly at and past the range.
    fn random_frame(rng: &mut ChaCha8Rng, rays: usize) -> DepthRays {
        let max_range = 4.0;
        let depths = (0..rays)
            .map(|_| match rng.random_range(0..10) {
                0 => f64::INFINITY,
                1 => max_range,
                2 => max_range + rng.random_range(0.0..1.0),
                3 => 0.05 * rng.random_range(1..60) as f64,
                _ => rng.random_range(0.01..max_range),
            })
            .collect();
        DepthRays {
            angle_min: -0.6,
            angle_increment: 1.2 / rays as f64 * rng.random_range(0.5..1.0),
            max_range,
            depths,
        }
    }

    #[test]
    fn stamped_insertion_matches_the_sorted_one_bit_for_bit() {
        let template = LogOddsGrid::new(90, 70, 0.05, [-2.0, -1.5], LogOddsParams::default())
            .expect("valid grid");
        let (mut stamped, mut sorted) = (template.clone(), template);
        // The same frame again and again first, so that its cells reach both clamps and the
        // random frames then move them off again.
        let wall = DepthRays {
            angle_min: -0.6,
            angle_increment: 0.01,
            max_range: 4.0,
            depths: vec![1.0; 128],
        };
        for _ in 0..25 {
            stamped
                .insert_frame([0.1, 0.2, 0.3], &wall)
                .expect("valid frame");
            sorted.insert_frame_sorted([0.1, 0.2, 0.3], &wall);
        }
        let (min, max) = (stamped.min, stamped.max);
        assert!(stamped.log_odds.contains(&min) && stamped.log_odds.contains(&max));
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        for frame in 0..600 {
            // Mostly inside the 4.5 m × 3.5 m grid, some outside it looking in; on a lattice
            // point now and then, where rays run along cell faces.
            let pose = if frame % 7 == 0 {
                [0.05 * rng.random_range(-30..30) as f64, 0.0, 0.0]
            } else {
                [
                    rng.random_range(-3.0..3.5),
                    rng.random_range(-2.5..2.5),
                    rng.random_range(-3.2..3.2),
                ]
            };
            let rays = random_frame(&mut rng, [1, 16, 128][frame % 3]);
            stamped.insert_frame(pose, &rays).expect("valid frame");
            sorted.insert_frame_sorted(pose, &rays);
            if frame % 50 == 49 {
                assert_eq!(bits(&stamped), bits(&sorted), "after frame {frame}");
            }
        }
        assert_eq!(bits(&stamped), bits(&sorted));
        assert!(stamped.known_cells() > 3000, "{}", stamped.known_cells());
    }

    #[test]
    fn within_a_frame_a_cell_is_updated_once_and_a_hit_beats_a_pass() {
        let mut g = LogOddsGrid::new(40, 10, 0.05, [0.0, 0.0], LogOddsParams::default())
            .expect("valid grid");
        // Three rays along the same line: one returns in cell 10, two pass through it.
        let rays = DepthRays {
            angle_min: 0.0,
            angle_increment: 0.0,
            max_range: 4.0,
            depths: vec![1.5, 0.52, 1.5],
        };
        let mut sorted = g.clone();
        g.insert_frame([0.01, 0.26, 0.0], &rays)
            .expect("valid frame");
        sorted.insert_frame_sorted([0.01, 0.26, 0.0], &rays);
        assert_eq!(bits(&g), bits(&sorted));
        let at = |x: usize| g.log_odds[5 * 40 + x];
        assert_eq!(at(10), g.hit, "one hit, no miss");
        assert_eq!(at(30), g.hit, "the far return");
        for x in [0, 9, 11, 29] {
            assert_eq!(
                at(x),
                g.miss,
                "cell {x}: one miss however many rays crossed it"
            );
        }
    }

    #[test]
    fn single_rays_and_stamp_wrap_around_match_too() {
        let template = LogOddsGrid::new(60, 60, 0.05, [-1.5, -1.5], LogOddsParams::default())
            .expect("valid grid");
        let (mut stamped, mut sorted) = (template.clone(), template);
        // Just short of the wrap: the next frames cross it.
        stamped.frames = u32::MAX - 3;
        stamped.stamps.fill(u32::MAX - 3);
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for frame in 0..40 {
            let pose = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-3.2..3.2),
            ];
            let rays = random_frame(&mut rng, 32);
            if frame % 2 == 0 {
                stamped.insert_frame(pose, &rays).expect("valid frame");
                sorted.insert_frame_sorted(pose, &rays);
            } else {
                let (angle, depth) = (pose[2] + rays.bearing(3), rays.depths[3]);
                let one = DepthRays {
                    angle_min: angle - pose[2],
                    angle_increment: 0.0,
                    max_range: rays.max_range,
                    depths: vec![depth],
                };
                stamped
                    .insert_ray([pose[0], pose[1]], angle, depth, rays.max_range)
                    .expect("valid ray");
                sorted.insert_frame_sorted(pose, &one);
            }
            assert_eq!(bits(&stamped), bits(&sorted), "after frame {frame}");
        }
        assert!(
            stamped.frames < 40,
            "the counter wrapped: {}",
            stamped.frames
        );
    }
}
