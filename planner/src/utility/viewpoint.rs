//! Per-direction utility from a viewpoint: for each of N direction bins, the summed utility of
//! the map cells the camera could see in that direction (reference §3.2 "Visibility of a
//! candidate pose", "Per-cell utility"; 360° span as for path scoring).
//!
//! A cell counts if its centre lies in (`min_dist`, `range`] of the viewpoint and the straight
//! line to it crosses no nearer occupied cell ([`line_of_sight`]). Its bearing is rounded to the
//! nearest bin, as the reference rounds bearings to whole degrees. The reference weights a cell
//! by e^(−λ·dist) with `dist` the distance *travelled along the path* to the waypoint, not the
//! cell's distance from the camera; within one viewpoint that weight is the same for every cell.

use std::f64::consts::TAU;

use model::grid::CellIndex;

use super::error::{UtilityError, check, check_point};
use super::kind::{CellView, UtilityKind};
use super::sight::line_of_sight;
use crate::mapping::LogOddsGrid;

/// The reference's `map_extract` parameters (§3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UtilityParams {
    /// Direction bins around the circle (360: whole degrees, as the reference).
    pub bins: usize,
    /// Camera depth range, m (`depth` = 4).
    pub range: f64,
    /// Cells closer than this are invisible, m (`min_dist` = 0.5).
    pub min_dist: f64,
    /// Path-distance decay λ, 1/m (0.25).
    pub lambda: f64,
    /// Camera field of view, rad (69°: `camera.yaml`'s 69.4 read as an int).
    pub fov: f64,
    pub kind: UtilityKind,
    /// Divide a path's total by Σ_k e^(−λ·dist_k) (launch default true).
    pub weighted_avg: bool,
    /// Probability from which a known cell earns the obstacle bonus (kinds 5, 8, 9).
    pub obstacle_thresh: f64,
}

impl Default for UtilityParams {
    fn default() -> Self {
        Self {
            bins: 360,
            range: 4.0,
            min_dist: 0.5,
            lambda: 0.25,
            fov: 69f64.to_radians(),
            kind: UtilityKind::Shannon,
            weighted_avg: true,
            obstacle_thresh: 0.7,
        }
    }
}

impl UtilityParams {
    fn validate(&self) -> Result<(), UtilityError> {
        check(
            "bins",
            "in [1, 3600]",
            self.bins as f64,
            (1..=3600).contains(&self.bins),
        )?;
        check(
            "range",
            "finite and > 0",
            self.range,
            self.range.is_finite() && self.range > 0.0,
        )?;
        check(
            "min_dist",
            "finite, ≥ 0 and < range",
            self.min_dist,
            self.min_dist.is_finite() && self.min_dist >= 0.0 && self.min_dist < self.range,
        )?;
        check(
            "lambda",
            "finite and ≥ 0",
            self.lambda,
            self.lambda.is_finite() && self.lambda >= 0.0,
        )?;
        check(
            "fov",
            "in (0, 2π]",
            self.fov,
            self.fov > 0.0 && self.fov <= TAU,
        )?;
        check(
            "obstacle_thresh",
            "in [0, 1]",
            self.obstacle_thresh,
            (0.0..=1.0).contains(&self.obstacle_thresh),
        )
    }
}

/// Where along its path a viewpoint lies: `dist` travelled to it, `length` of the whole path, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PathPosition {
    pub dist: f64,
    pub length: f64,
}

/// The workspace: parameters, the score array and the "already counted" marks of a path. After
/// the first call on a map of a given size, calls allocate nothing.
#[derive(Debug, Clone)]
pub struct DirectionUtility {
    params: UtilityParams,
    scores: Vec<f64>,
    counted: Vec<bool>,
}

impl DirectionUtility {
    pub fn new(params: UtilityParams) -> Result<Self, UtilityError> {
        params.validate()?;
        Ok(Self {
            params,
            scores: vec![0.0; params.bins],
            counted: Vec::new(),
        })
    }

    pub fn params(&self) -> &UtilityParams {
        &self.params
    }

    /// The utility per direction bin (bin `i` = world direction `i·2π/bins`) seen from
    /// `viewpoint` at `at` along its path. Every visible cell counts.
    pub fn scores(
        &mut self,
        map: &LogOddsGrid,
        viewpoint: [f64; 2],
        at: PathPosition,
    ) -> Result<&[f64], UtilityError> {
        self.accumulate(map, viewpoint, at, false)?;
        Ok(&self.scores)
    }

    /// Forgets which cells earlier waypoints counted: the start of a new path.
    pub(crate) fn start_path(&mut self, map: &LogOddsGrid) {
        let n = map.width() * map.height();
        if self.counted.len() != n {
            self.counted = vec![false; n];
        } else {
            self.counted.fill(false);
        }
    }

    /// As [`Self::scores`], but skipping cells an earlier waypoint of the same path already
    /// counted, and marking the ones counted now (the reference's `added_before`). Occupied cells
    /// still occlude once counted, since occlusion reads the map, not the marks.
    pub(crate) fn scores_along_path(
        &mut self,
        map: &LogOddsGrid,
        viewpoint: [f64; 2],
        at: PathPosition,
    ) -> Result<&[f64], UtilityError> {
        if self.counted.len() != map.width() * map.height() {
            self.start_path(map);
        }
        self.accumulate(map, viewpoint, at, true)?;
        Ok(&self.scores)
    }

    fn accumulate(
        &mut self,
        map: &LogOddsGrid,
        viewpoint: [f64; 2],
        at: PathPosition,
        dedupe: bool,
    ) -> Result<(), UtilityError> {
        check_point("viewpoint", 0, viewpoint)?;
        check(
            "path dist",
            "finite and ≥ 0",
            at.dist,
            at.dist.is_finite() && at.dist >= 0.0,
        )?;
        check("path length", "finite", at.length, at.length.is_finite())?;
        self.scores.fill(0.0);
        let p = self.params;
        let weight = (-p.lambda * at.dist).exp();
        let remaining = at.length - at.dist;
        let bin_width = TAU / p.bins as f64;
        let (res, origin) = (map.resolution(), map.origin());
        // The cells whose squares can hold a centre within range: a bounding box, clamped to the
        // grid (a float → usize cast saturates, so a viewpoint far outside gives an empty box).
        let lo = |v: f64, o: f64| ((v - p.range - o) / res).floor().max(0.0) as usize;
        let hi = |v: f64, o: f64, n: usize| {
            (((v + p.range - o) / res).floor().max(-1.0) + 1.0).min(n as f64) as usize
        };
        let (x0, x1) = (
            lo(viewpoint[0], origin[0]),
            hi(viewpoint[0], origin[0], map.width()),
        );
        let (y0, y1) = (
            lo(viewpoint[1], origin[1]),
            hi(viewpoint[1], origin[1], map.height()),
        );
        let width = map.width();
        for y in y0..y1 {
            for x in x0..x1 {
                let cell = CellIndex::new(x, y);
                let i = y * width + x;
                if dedupe && self.counted[i] {
                    continue;
                }
                let c = map.geometry().cell_center(cell);
                let (dx, dy) = (c[0] - viewpoint[0], c[1] - viewpoint[1]);
                let d = dx.hypot(dy);
                if d <= p.min_dist || d > p.range {
                    continue;
                }
                if !line_of_sight(map, viewpoint, c, Some(cell)) {
                    continue;
                }
                let view = CellView {
                    p: map.probability(cell).unwrap_or(0.5),
                    unknown: !map.is_observed(cell).unwrap_or(false),
                };
                let bin = ((dy.atan2(dx) / bin_width).round() as i64).rem_euclid(p.bins as i64);
                self.scores[bin as usize] +=
                    p.kind
                        .cell_utility(view, weight, remaining, p.obstacle_thresh);
                if dedupe {
                    self.counted[i] = true;
                }
            }
        }
        Ok(())
    }
}
