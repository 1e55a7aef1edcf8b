//! Ray casting for the simulated sensors: `model`'s exact grid caster, started further along the
//! ray where a clearance field proves the way free, and the movers' discs.
//!
//! The field holds, for each cell, its chessboard (L∞) distance in cells to the nearest cell that
//! blocks (occupied, unknown, or outside the map). A cell at distance k ≥ 2 is the centre of a
//! (2k − 1)-cell square of cells none of which blocks, so a ray in that cell may skip to where it
//! leaves the square (less a nanometre) without touching a blocking cell; next to a blocking cell
//! (k = 1) the rest is cast exactly by [`OccupancyGrid::cast`](model::raycast), a few cells at a
//! time. The result is that of one exact
//! cast from the original origin (the closed-cell rule included) up to rounding in the last bits;
//! a test compares the two on thousands of rays.

use glam::DVec2;
use model::grid::{Cell, CellIndex, OccupancyGrid};
use model::raycast::{RangeLimits, Ray, RayHit, UnknownCells};

use crate::movers::Movers;

/// How far short of the proven-free distance a skip stops, m: keeps the new origin strictly
/// inside free space, far above rounding and far below any physical length.
const SKIP_MARGIN: f64 = 1e-9;
/// Length of each exact cast next to blocking cells, in cells.
const CHUNK_CELLS: f64 = 4.0;

/// Chessboard distance to the nearest blocking cell, per cell.
#[derive(Debug, Clone)]
pub struct ClearanceField {
    width: usize,
    height: usize,
    resolution: f64,
    inverse_resolution: f64,
    origin: DVec2,
    /// 0 for blocking cells; free cells next to one hold 1; capped at 255 (12.75 m at 0.05 m,
    /// more than any sensor's reach needs), which keeps the field small enough for the cache.
    cells: Vec<u8>,
}

impl ClearanceField {
    /// The exact chessboard distance transform of `grid` (two raster passes), with everything
    /// outside the grid blocking.
    pub fn new(grid: &OccupancyGrid) -> Self {
        let (w, h) = (grid.width(), grid.height());
        let mut d: Vec<u8> = grid
            .cells()
            .iter()
            .map(|&c| if c == Cell::Free { u8::MAX } else { 0 })
            .collect();
        let at = |d: &[u8], x: i64, y: i64| -> u8 {
            if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                0
            } else {
                d[y as usize * w + x as usize]
            }
        };
        for y in 0..h as i64 {
            for x in 0..w as i64 {
                let i = y as usize * w + x as usize;
                if d[i] == 0 {
                    continue;
                }
                let m = at(&d, x - 1, y)
                    .min(at(&d, x - 1, y - 1))
                    .min(at(&d, x, y - 1))
                    .min(at(&d, x + 1, y - 1));
                d[i] = d[i].min(m.saturating_add(1));
            }
        }
        for y in (0..h as i64).rev() {
            for x in (0..w as i64).rev() {
                let i = y as usize * w + x as usize;
                if d[i] == 0 {
                    continue;
                }
                let m = at(&d, x + 1, y)
                    .min(at(&d, x + 1, y + 1))
                    .min(at(&d, x, y + 1))
                    .min(at(&d, x - 1, y + 1));
                d[i] = d[i].min(m.saturating_add(1));
            }
        }
        let [ox, oy] = grid.origin();
        Self {
            width: w,
            height: h,
            resolution: grid.resolution(),
            inverse_resolution: 1.0 / grid.resolution(),
            origin: DVec2::new(ox, oy),
            cells: d,
        }
    }

    /// The distance, in cells, of the cell holding `p` (0 outside the grid or in a blocking cell).
    pub fn cells_at(&self, p: DVec2) -> u8 {
        self.locate(p).0
    }

    /// The distance of the cell holding `p`, `p` in cell coordinates (cell (i, j) spans
    /// [i, i+1) × [j, j+1)), and that cell's lower-left corner in cell coordinates.
    fn locate(&self, p: DVec2) -> (u8, DVec2, DVec2) {
        let u = (p - self.origin) * self.inverse_resolution;
        if !(u.x >= 0.0 && u.y >= 0.0) {
            return (0, u, u);
        }
        // Truncation is the floor here (u ≥ 0), without a call to `floor`.
        let (x, y) = (u.x as usize, u.y as usize);
        if x >= self.width || y >= self.height {
            return (0, u, u);
        }
        let corner = DVec2::new(x as f64, y as f64);
        (self.cells[y * self.width + x], u, corner)
    }

    /// A distance, m, that every blocking cell is at least as far from `p` in each axis (hence
    /// also in the Euclidean sense): (k − 1) cells for a cell at distance k, 0 next to a wall.
    pub fn clearance(&self, p: DVec2) -> f64 {
        f64::from(self.cells_at(p).saturating_sub(1)) * self.resolution
    }

    /// The value of cell `index` (for tests).
    pub fn get(&self, index: CellIndex) -> u8 {
        self.cells[index.y * self.width + index.x]
    }
}

/// The grid and its clearance field: what every sensor casts against.
#[derive(Debug, Clone)]
pub struct Caster {
    grid: OccupancyGrid,
    field: ClearanceField,
}

impl Caster {
    pub fn new(grid: &OccupancyGrid) -> Self {
        Self {
            grid: grid.clone(),
            field: ClearanceField::new(grid),
        }
    }

    pub fn grid(&self) -> &OccupancyGrid {
        &self.grid
    }

    pub fn field(&self) -> &ClearanceField {
        &self.field
    }

    /// Distance along the unit direction `dir` from `origin` to the first blocking cell
    /// (occupied, unknown or outside the map) within `max` m, by the rule of
    /// [`model::raycast`]; `None` if there is none.
    pub fn grid_hit(&self, origin: DVec2, dir: DVec2, max: f64) -> Option<f64> {
        let per_cell = self.per_cell(dir);
        let mut t = 0.0;
        loop {
            match self.skip(origin, dir, per_cell, t, max) {
                Skip::Free(next) => t = next,
                Skip::Beyond => return None,
                Skip::Near => return self.finish(origin, dir, t, max),
            }
        }
    }

    /// [`grid_hit`](Self::grid_hit) from `origin` along each of `dirs`, into `out` (as long as
    /// `dirs`). The rays skip through free space four at a time, so that their latency-bound
    /// steps overlap; each answer is the one `grid_hit` gives.
    pub fn grid_hits(&self, origin: DVec2, dirs: &[DVec2], max: f64, out: &mut [Option<f64>]) {
        self.batch(
            origin,
            dirs.len(),
            |i| (dirs[i], max),
            |i, hit| out[i] = hit,
        );
    }

    /// [`grid_line_of_sight`](Self::grid_line_of_sight) from `from` to each of `targets`, into
    /// `clear` (as long as `targets`), four at a time.
    pub fn grid_lines_of_sight(&self, from: DVec2, targets: &[DVec2], clear: &mut [bool]) {
        let ray = |i: usize| {
            let delta = targets[i] - from;
            let distance = delta.length();
            if distance <= LOS_END_MARGIN {
                (DVec2::X, -1.0)
            } else {
                (delta / distance, distance - LOS_END_MARGIN)
            }
        };
        self.batch(from, targets.len(), ray, |i, hit| clear[i] = hit.is_none());
    }

    /// Casts `n` rays from `origin`, ray i along the unit direction and up to the range `ray(i)`
    /// gives (a negative range: nothing to cast, a miss), handing each answer to `answer`.
    fn batch<R, A>(&self, origin: DVec2, n: usize, ray: R, mut answer: A)
    where
        R: Fn(usize) -> (DVec2, f64),
        A: FnMut(usize, Option<f64>),
    {
        const LANES: usize = 4;
        for base in (0..n).step_by(LANES) {
            let lanes = LANES.min(n - base);
            let mut t = [0.0; LANES];
            let mut dir = [DVec2::X; LANES];
            let mut max = [0.0; LANES];
            let mut per_cell = [DVec2::ZERO; LANES];
            // 0: skipping, 1: missed, 2: next to a blocking cell.
            let mut state = [1u8; LANES];
            for i in 0..lanes {
                (dir[i], max[i]) = ray(base + i);
                per_cell[i] = self.per_cell(dir[i]);
                state[i] = if max[i] < 0.0 { 1 } else { 0 };
            }
            loop {
                let mut skipping = false;
                for i in 0..lanes {
                    if state[i] != 0 {
                        continue;
                    }
                    match self.skip(origin, dir[i], per_cell[i], t[i], max[i]) {
                        Skip::Free(next) => {
                            t[i] = next;
                            skipping = true;
                        }
                        Skip::Beyond => state[i] = 1,
                        Skip::Near => state[i] = 2,
                    }
                }
                if !skipping {
                    break;
                }
            }
            for i in 0..lanes {
                let hit = match state[i] {
                    2 => self.finish(origin, dir[i], t[i], max[i]),
                    _ => None,
                };
                answer(base + i, hit);
            }
        }
    }

    /// Metres of ray per cell of travel along each axis (∞ along an axis it does not move on).
    fn per_cell(&self, dir: DVec2) -> DVec2 {
        let res = self.field.resolution;
        DVec2::new(res / dir.x.abs(), res / dir.y.abs())
    }

    /// One skip from distance `t` along the ray.
    #[inline]
    fn skip(&self, origin: DVec2, dir: DVec2, per_cell: DVec2, t: f64, max: f64) -> Skip {
        let (k, u, c) = self.field.locate(origin + dir * t);
        if k < 2 {
            return Skip::Near;
        }
        // The free square spans cells [c − k + 1, c + k) on each axis.
        let reach = f64::from(k) - 1.0;
        let to_x = if dir.x > 0.0 {
            (c.x + reach + 1.0 - u.x) * per_cell.x
        } else {
            (u.x - (c.x - reach)) * per_cell.x
        };
        let to_y = if dir.y > 0.0 {
            (c.y + reach + 1.0 - u.y) * per_cell.y
        } else {
            (u.y - (c.y - reach)) * per_cell.y
        };
        let next = t + to_x.min(to_y) - SKIP_MARGIN;
        if next > max {
            Skip::Beyond
        } else {
            Skip::Free(next)
        }
    }

    /// The rest of a cast from distance `t`, where the ray is next to a blocking cell: exact
    /// casts a few cells long, skipping again where the way opens up.
    fn finish(&self, origin: DVec2, dir: DVec2, mut t: f64, max: f64) -> Option<f64> {
        let res = self.field.resolution;
        let per_cell = self.per_cell(dir);
        loop {
            let p = origin + dir * t;
            let ray = Ray::new([p.x, p.y], [dir.x, dir.y])?;
            let chunk = (max - t).min(CHUNK_CELLS * res);
            let limits = RangeLimits::new(0.0, chunk.max(0.0))?;
            match self.grid.cast(&ray, limits, UnknownCells::Block) {
                RayHit::Hit(d) | RayHit::TooClose(d) => return Some(t + d),
                RayHit::Miss => {
                    t += chunk;
                    if t >= max {
                        return None;
                    }
                }
            }
            loop {
                match self.skip(origin, dir, per_cell, t, max) {
                    Skip::Free(next) => t = next,
                    Skip::Beyond => return None,
                    Skip::Near => break,
                }
            }
        }
    }

    /// [`hit`](Self::hit) along each of `dirs`, into `out`.
    pub fn hits(
        &self,
        movers: &Movers,
        origin: DVec2,
        dirs: &[DVec2],
        max: f64,
        out: &mut [Option<f64>],
    ) {
        self.grid_hits(origin, dirs, max, out);
        if movers.is_empty() {
            return;
        }
        for (dir, hit) in dirs.iter().zip(out.iter_mut()) {
            let limit = hit.unwrap_or(max);
            if let Some(t) = movers.ray_hit(origin, *dir, limit) {
                *hit = Some(t);
            }
        }
    }

    /// The first return along `dir` from `origin` within `max` m, from the grid or a mover.
    pub fn hit(&self, movers: &Movers, origin: DVec2, dir: DVec2, max: f64) -> Option<f64> {
        let grid = self.grid_hit(origin, dir, max);
        let limit = grid.unwrap_or(max);
        match movers.ray_hit(origin, dir, limit) {
            Some(t) => Some(t),
            None => grid,
        }
    }

    /// Whether the open segment from `from` to `to` is free of blocking cells and movers: the
    /// line of sight to a point on a surface (the end point itself may touch its own cell).
    pub fn line_of_sight(&self, movers: &Movers, from: DVec2, to: DVec2) -> bool {
        self.grid_line_of_sight(from, to) && !movers.blocks_segment(from, to)
    }

    /// [`line_of_sight`](Self::line_of_sight) through the grid alone.
    pub fn grid_line_of_sight(&self, from: DVec2, to: DVec2) -> bool {
        let delta = to - from;
        let distance = delta.length();
        if distance <= LOS_END_MARGIN {
            return true;
        }
        self.grid_hit(from, delta / distance, distance - LOS_END_MARGIN)
            .is_none()
    }
}

/// What one skip found.
enum Skip {
    /// Free up to this distance.
    Free(f64),
    /// Free beyond the cast's maximum range.
    Beyond,
    /// Next to a blocking cell: cast exactly from here.
    Near,
}

/// How far before its end point a line of sight is checked, m: a feature lies on the face of its
/// own occupied cell, which the ray reaches exactly there.
pub const LOS_END_MARGIN: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_is_the_chessboard_distance() {
        // 7×5 free cells with one occupied cell at (3, 2); outside blocks.
        let mut g = OccupancyGrid::new(7, 5, 0.1, [0.0, 0.0], Cell::Free).unwrap();
        g.set(CellIndex::new(3, 2), Cell::Occupied);
        let f = ClearanceField::new(&g);
        for y in 0..5 {
            for x in 0..7 {
                let to_wall = (x + 1).min(y + 1).min(7 - x).min(5 - y) as i64;
                let to_cell = (x as i64 - 3).abs().max((y as i64 - 2).abs());
                let want = to_wall.min(to_cell) as u8;
                assert_eq!(f.get(CellIndex::new(x, y)), want, "({x}, {y})");
            }
        }
        assert_eq!(f.cells_at(DVec2::new(-0.01, 0.2)), 0);
        assert_eq!(f.cells_at(DVec2::new(0.15, 0.25)), 2);
        assert!((f.clearance(DVec2::new(0.15, 0.25)) - 0.1).abs() < 1e-15);
    }
}
