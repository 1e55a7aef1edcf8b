//! Per-direction utility from a viewpoint: for each of N direction bins, the summed utility of
//! the map cells the camera could see in that direction (reference §3.2 "Visibility of a
//! candidate pose", "Per-cell utility"; 360° span as for path scoring).
//!
//! A cell counts if its centre lies in (`min_dist`, `range`] of the viewpoint and the straight
//! line to it crosses no nearer occupied cell ([`line_of_sight`]). Its bearing is rounded to the
//! nearest bin, as the reference rounds bearings to whole degrees. The reference weights a cell
//! by e^(−λ·dist) with `dist` the distance *travelled along the path* to the waypoint, not the
//! cell's distance from the camera; within one viewpoint that weight is the same for every cell.
//!
//! # Cost
//! A ray cast per cell (about 20 000 cells within 4 m at 5 cm) took ~12 ms a viewpoint. Now the
//! window is read once (one probability per cell), its occupied cells go into a polar occlusion
//! buffer (`utility::occlusion`) that decides almost every centre as certainly visible or
//! certainly hidden, and only the near ties (under 1 % of cells on an apartment map) are ray cast
//! with `line_of_sight`; the bin comes from a table of edge pseudo-angles
//! (`utility::bearing`), `atan2` only next to an edge. Cells are still visited in row-major
//! order with the same per-cell arithmetic, so the scores are the same bit for bit: the old
//! implementation is kept as the test reference and compared on seeded random maps.

use std::f64::consts::TAU;

use model::grid::{Cell, CellIndex};

use super::bearing::BearingBins;
use super::error::{UtilityError, check, check_point};
use super::kind::{CellView, UtilityKind};
use super::occlusion::{Occlusion, Verdict, pseudo_angle};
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
    occlusion: Occlusion,
    bearing: BearingBins,
    /// Per row of the window, the columns `[from, to)` worth a look.
    rows: Vec<(usize, usize)>,
    /// The occupancy probability of every window cell in those columns if observed, else NaN
    /// (row-major over the window).
    probs: Vec<f64>,
    /// Verdicts given: visible, hidden, unsure; and the cells the last call counted, in order
    /// (tests only).
    #[cfg(test)]
    tally: [usize; 3],
    #[cfg(test)]
    seen: Vec<usize>,
}

impl DirectionUtility {
    pub fn new(params: UtilityParams) -> Result<Self, UtilityError> {
        params.validate()?;
        Ok(Self {
            params,
            scores: vec![0.0; params.bins],
            counted: Vec::new(),
            occlusion: Occlusion::default(),
            bearing: BearingBins::new(params.bins),
            rows: Vec::new(),
            probs: Vec::new(),
            #[cfg(test)]
            tally: [0; 3],
            #[cfg(test)]
            seen: Vec::new(),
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
        #[cfg(test)]
        self.seen.clear();
        let p = self.params;
        let weight = (-p.lambda * at.dist).exp();
        let remaining = at.length - at.dist;
        let [x0, x1, y0, y1] = window(map, viewpoint, p.range);
        self.survey(map, viewpoint, [x0, x1, y0, y1]);
        let width = map.width();
        for y in y0..y1 {
            let (from, to) = self.rows[y - y0];
            let row = (y - y0) * (x1 - x0);
            for x in from..to {
                let cell = CellIndex::new(x, y);
                let i = y * width + x;
                if dedupe && self.counted[i] {
                    continue;
                }
                let c = map.geometry().cell_center(cell);
                let (dx, dy) = (c[0] - viewpoint[0], c[1] - viewpoint[1]);
                // √(dx² + dy²) is within a few ulps of `hypot`; near a limit, take `hypot`
                // itself, so that exactly the same cells are in range as with it.
                let mut d = (dx * dx + dy * dy).sqrt();
                if (d - p.range).abs() <= TIE || (d - p.min_dist).abs() <= TIE {
                    d = dx.hypot(dy);
                }
                if d <= p.min_dist || d > p.range {
                    continue;
                }
                let q = pseudo_angle(dx, dy);
                let verdict = self.occlusion.verdict(i, q, d);
                #[cfg(test)]
                {
                    self.tally[verdict as usize] += 1;
                }
                let visible = match verdict {
                    Verdict::Visible => true,
                    Verdict::Hidden => false,
                    Verdict::Unsure => line_of_sight(map, viewpoint, c, Some(cell)),
                };
                if !visible {
                    continue;
                }
                let known = self.probs[row + x - x0];
                let view = if known.is_nan() {
                    CellView {
                        p: map.probability(cell).unwrap_or(0.5),
                        unknown: true,
                    }
                } else {
                    CellView {
                        p: known,
                        unknown: false,
                    }
                };
                let bin = self.bearing.bin(dx, dy, q);
                self.scores[bin] += p
                    .kind
                    .cell_utility(view, weight, remaining, p.obstacle_thresh);
                #[cfg(test)]
                self.seen.push(i);
                if dedupe {
                    self.counted[i] = true;
                }
            }
        }
        Ok(())
    }

    /// Reads the window: per row the columns whose squares come within range (every centre in
    /// range is among them, and every cell that could hide one), their probabilities, and every
    /// occupied one but the viewer's own into the occlusion buffer.
    fn survey(&mut self, map: &LogOddsGrid, viewpoint: [f64; 2], [x0, x1, y0, y1]: [usize; 4]) {
        let (res, origin) = (map.resolution(), map.origin());
        self.occlusion.reset(res, self.params.range);
        let (range, width) = (self.params.range, map.width());
        let threshold = map.params().occupied_thresh;
        let own = map.geometry().cell_of(viewpoint);
        self.rows.clear();
        self.probs.resize((x1 - x0) * (y1 - y0), f64::NAN);
        for y in y0..y1 {
            let ys = [
                origin[1] + y as f64 * res - viewpoint[1],
                origin[1] + (y + 1) as f64 * res - viewpoint[1],
            ];
            // Only squares with a point within range can hide a centre within range; the row's
            // are among these (widened by a cell).
            let gap = if ys[0] > 0.0 {
                ys[0]
            } else if ys[1] < 0.0 {
                -ys[1]
            } else {
                0.0
            };
            let Some(half) = chord(range, gap) else {
                self.rows.push((x0, x0));
                continue;
            };
            let from = ((viewpoint[0] - half - origin[0]) / res).floor() - 1.0;
            let to = ((viewpoint[0] + half - origin[0]) / res).floor() + 2.0;
            let (from, to) = (clamp(from, x0, x1), clamp(to, x0, x1));
            self.rows.push((from, to));
            let row = (y - y0) * (x1 - x0);
            for x in from..to {
                let cell = CellIndex::new(x, y);
                // `LogOddsGrid::state`'s rule: occupied if observed and above the threshold.
                let p = if map.is_observed(cell) == Some(true) {
                    map.probability(cell).unwrap_or(f64::NAN)
                } else {
                    f64::NAN
                };
                self.probs[row + x - x0] = p;
                let occupied = p > threshold;
                debug_assert_eq!(occupied, map.state(cell) == Some(Cell::Occupied));
                if !occupied || Some(cell) == own {
                    continue;
                }
                let xs = [
                    origin[0] + x as f64 * res - viewpoint[0],
                    origin[0] + (x + 1) as f64 * res - viewpoint[0],
                ];
                self.occlusion.add(y * width + x, xs, ys);
            }
        }
    }
}

/// Distances this close to `range` or `min_dist` are recomputed with `hypot`, m.
const TIE: f64 = 1e-9;

/// Half the chord of a circle of `radius` at `offset` from its centre (a little more), `None` if
/// the line misses the circle by more than [`TIE`].
fn chord(radius: f64, offset: f64) -> Option<f64> {
    (offset <= radius + TIE).then(|| (radius * radius - offset * offset).max(0.0).sqrt() + TIE)
}

/// A cell coordinate rounded down, clamped to `[lo, hi]`.
fn clamp(v: f64, lo: usize, hi: usize) -> usize {
    (v.max(lo as f64) as usize).min(hi)
}

/// The cells whose squares can hold a centre within `range` of `viewpoint`: `[x0, x1, y0, y1]`
/// (half-open), a bounding box clamped to the grid (a float → usize cast saturates, so a
/// viewpoint far outside gives an empty box).
fn window(map: &LogOddsGrid, viewpoint: [f64; 2], range: f64) -> [usize; 4] {
    let (res, origin) = (map.resolution(), map.origin());
    let lo = |v: f64, o: f64| ((v - range - o) / res).floor().max(0.0) as usize;
    let hi = |v: f64, o: f64, n: usize| {
        (((v + range - o) / res).floor().max(-1.0) + 1.0).min(n as f64) as usize
    };
    let (x1, y1) = (
        hi(viewpoint[0], origin[0], map.width()),
        hi(viewpoint[1], origin[1], map.height()),
    );
    // Beyond the far side, `lo` saturates past `hi`: an empty box, not a negative one.
    [
        lo(viewpoint[0], origin[0]).min(x1),
        x1,
        lo(viewpoint[1], origin[1]).min(y1),
        y1,
    ]
}

/// The implementation before the occlusion buffer (a ray cast per cell), kept as the reference
/// the buffer must reproduce bit for bit.
#[cfg(test)]
mod reference {
    use super::*;

    /// The old `accumulate`: the scores and, in order, the flat indices of the cells counted.
    pub(super) fn scores(
        p: UtilityParams,
        counted: Option<&mut [bool]>,
        map: &LogOddsGrid,
        viewpoint: [f64; 2],
        at: PathPosition,
    ) -> (Vec<f64>, Vec<usize>) {
        let mut scores = vec![0.0; p.bins];
        let mut seen = Vec::new();
        let mut counted = counted;
        let weight = (-p.lambda * at.dist).exp();
        let remaining = at.length - at.dist;
        let bin_width = TAU / p.bins as f64;
        let (res, origin) = (map.resolution(), map.origin());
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
                if counted.as_ref().is_some_and(|c| c[i]) {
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
                scores[bin as usize] +=
                    p.kind
                        .cell_utility(view, weight, remaining, p.obstacle_thresh);
                seen.push(i);
                if let Some(c) = counted.as_mut() {
                    c[i] = true;
                }
            }
        }
        (scores, seen)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mapping::LogOddsParams;

    /// SplitMix64: a seeded, portable generator.
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }

        /// Uniform in [0, 1).
        fn unit(&mut self) -> f64 {
            (self.next() >> 11) as f64 / (1u64 << 53) as f64
        }

        fn below(&mut self, n: usize) -> usize {
            (self.next() % n as u64) as usize
        }
    }

    /// A random w × h map: each cell occupied with `p_occ`, unknown with `p_unknown`, else free;
    /// plus a few straight walls so that long shadows, corners and sealed diagonals appear.
    fn random_map(rng: &mut Rng, w: usize, h: usize, res: f64, p_occ: f64) -> LogOddsGrid {
        let origin = [-(w as f64) * res * 0.37, -(h as f64) * res * 0.61];
        let mut map = LogOddsGrid::new(w, h, res, origin, LogOddsParams::default()).unwrap();
        let mut wall = vec![false; w * h];
        for _ in 0..rng.below(8) {
            let (x, y) = (rng.below(w), rng.below(h));
            // Horizontal, vertical or diagonal (cells meeting only at corners, which the ray
            // caster seals).
            let (len, dir) = (1 + rng.below(w / 2), rng.below(4));
            for k in 0..len {
                let (cx, cy) = match dir {
                    0 => (x + k, y),
                    1 => (x, y + k),
                    2 => (x + k, y + k),
                    _ => (x + k, y.wrapping_sub(k)),
                };
                if cx < w && cy < h {
                    wall[cy * w + cx] = true;
                }
            }
        }
        for y in 0..h {
            for x in 0..w {
                let r = rng.unit();
                let cell = CellIndex::new(x, y);
                let updates = 1 + rng.below(6);
                if wall[y * w + x] || r < p_occ {
                    for _ in 0..updates {
                        map.update_cell(cell, true);
                    }
                } else if r < p_occ + 0.2 {
                    // unknown
                } else {
                    for _ in 0..updates {
                        map.update_cell(cell, false);
                    }
                    if rng.below(8) == 0 {
                        // A mixed cell, near the occupancy threshold.
                        map.update_cell(cell, true);
                    }
                }
            }
        }
        map
    }

    /// Viewpoints of every awkward kind: anywhere, on cell centres, on grid lines, on grid
    /// corners, just off a line, outside the map.
    fn viewpoint(rng: &mut Rng, map: &LogOddsGrid) -> [f64; 2] {
        let (res, o) = (map.resolution(), map.origin());
        let (w, h) = (map.width() as f64 * res, map.height() as f64 * res);
        let free = [o[0] + rng.unit() * w, o[1] + rng.unit() * h];
        let snap = |v: f64, o: f64, off: f64| o + (((v - o) / res).floor() + off) * res;
        match rng.below(8) {
            0 | 1 => free,
            2 => [snap(free[0], o[0], 0.5), snap(free[1], o[1], 0.5)],
            3 => [snap(free[0], o[0], 0.0), free[1]],
            4 => [snap(free[0], o[0], 0.0), snap(free[1], o[1], 0.0)],
            5 => [snap(free[0], o[0], 1e-7), snap(free[1], o[1], 0.5 + 1e-12)],
            6 => [o[0] - 1.0 + rng.unit() * (w + 2.0), o[1] - 1.5],
            // Far outside, on any side (the window is empty or a sliver).
            _ => {
                let far = [1e300, -1e300, o[0] + w + 3.99, o[1] - 3.99, 0.5 * w];
                [far[rng.below(5)], far[rng.below(5)]]
            }
        }
    }

    fn compare(
        rng: &mut Rng,
        map: &LogOddsGrid,
        params: UtilityParams,
        views: usize,
    ) -> [usize; 3] {
        let mut u = DirectionUtility::new(params).unwrap();
        for _ in 0..views {
            let vp = viewpoint(rng, map);
            let at = PathPosition {
                dist: rng.unit() * 8.0,
                length: 8.0,
            };
            let fast = u.scores(map, vp, at).unwrap().to_vec();
            let (slow, seen) = reference::scores(params, None, map, vp, at);
            assert_eq!(u.seen, seen, "viewpoint {vp:?}");
            assert_eq!(fast, slow, "viewpoint {vp:?}");
        }
        u.tally
    }

    #[test]
    fn the_occlusion_buffer_gives_the_ray_casts_scores_bit_for_bit() {
        let mut rng = Rng(0x0051_57E1);
        let mut tally = [0; 3];
        for (res, w, h, p_occ) in [
            (0.05, 200, 180, 0.001),
            (0.05, 180, 200, 0.01),
            (0.1, 90, 100, 0.005),
            (0.25, 40, 36, 0.05),
            (1.0, 12, 11, 0.15),
        ] {
            for _ in 0..3 {
                let map = random_map(&mut rng, w, h, res, p_occ);
                for kind in [UtilityKind::Shannon, UtilityKind::NumberOfCells] {
                    let params = UtilityParams {
                        kind,
                        ..UtilityParams::default()
                    };
                    let t = compare(&mut rng, &map, params, 12);
                    for (a, b) in tally.iter_mut().zip(t) {
                        *a += b;
                    }
                }
            }
        }
        // Every verdict was exercised, the ray caster decided a minority of cells.
        println!("visible, hidden, unsure: {tally:?}");
        assert!(tally.iter().all(|&n| n > 0), "{tally:?}");
        assert!(tally[2] * 4 < tally[0] + tally[1], "{tally:?}");
    }

    #[test]
    fn along_a_path_the_same_cells_are_counted_in_the_same_order() {
        let mut rng = Rng(7);
        let map = random_map(&mut rng, 160, 160, 0.05, 0.03);
        let params = UtilityParams::default();
        let mut u = DirectionUtility::new(params).unwrap();
        let mut counted = vec![false; 160 * 160];
        u.start_path(&map);
        let mut p = viewpoint(&mut rng, &map);
        for k in 0..8 {
            let at = PathPosition {
                dist: k as f64,
                length: 8.0,
            };
            let fast = u.scores_along_path(&map, p, at).unwrap().to_vec();
            let (slow, seen) = reference::scores(params, Some(&mut counted), &map, p, at);
            assert_eq!(u.seen, seen);
            assert_eq!(fast, slow);
            assert_eq!(u.counted, counted);
            p = [p[0] + 0.7 * rng.unit(), p[1] + 0.7 * rng.unit()];
        }
    }

    /// The example's apartment (4 × 4 m rooms, 0.1 m walls, 1 m doors), known west of x = 0.
    fn apartment() -> LogOddsGrid {
        let wall = |x: f64, y: f64| {
            let on_wall = |v: f64| !(0.05..=3.95).contains(&(v + 12.0).rem_euclid(4.0));
            let in_door = |v: f64| ((v + 12.0).rem_euclid(4.0) - 2.0).abs() < 0.5;
            let edge = x.abs() > 11.95 || y.abs() > 7.95;
            edge || (on_wall(x) && !in_door(y)) || (on_wall(y) && !in_door(x))
        };
        let mut g =
            LogOddsGrid::new(400, 400, 0.05, [-12.0, -10.0], LogOddsParams::default()).unwrap();
        for y in 0..400 {
            for x in 0..400 {
                let c = CellIndex::new(x, y);
                let [px, py] = g.geometry().cell_center(c);
                if px < 0.0 && py.abs() <= 8.0 {
                    for _ in 0..20 {
                        g.update_cell(c, wall(px, py));
                    }
                }
            }
        }
        g
    }

    #[test]
    fn on_an_apartment_the_ray_caster_decides_almost_no_cell() {
        let map = apartment();
        let params = UtilityParams::default();
        let mut u = DirectionUtility::new(params).unwrap();
        for k in 0..24 {
            let vp = [-9.0 + 0.37 * k as f64, -5.0 + 0.29 * k as f64];
            let at = PathPosition::default();
            let fast = u.scores(&map, vp, at).unwrap().to_vec();
            let (slow, seen) = reference::scores(params, None, &map, vp, at);
            assert_eq!((fast, &u.seen), (slow, &seen), "viewpoint {vp:?}");
        }
        let [visible, hidden, unsure] = u.tally;
        assert!(visible > 0 && hidden > 0);
        assert!(unsure * 100 < visible + hidden, "{:?}", u.tally);
    }
}
