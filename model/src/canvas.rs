//! Drawing shapes into occupancy grids in world coordinates: how worlds are built (the shipped
//! worlds' generator, test maps, later moving obstacles).
//!
//! A shape sets every cell whose **centre** lies in it (boundary included), so a rectangle whose
//! edges are on grid lines covers exactly the cells between them, and the result depends only on
//! the shape, never on drawing order within one call.

use crate::grid::{Cell, CellIndex, OccupancyGrid};

impl OccupancyGrid {
    /// Sets the cells whose centres lie in the closed box [lo, hi] (world frame, m).
    pub fn fill_rect(&mut self, lo: [f64; 2], hi: [f64; 2], cell: Cell) {
        self.fill_where(lo, hi, cell, |_| true);
    }

    /// Sets the cells whose centres lie within `radius` of `center`.
    pub fn fill_disc(&mut self, center: [f64; 2], radius: f64, cell: Cell) {
        let [cx, cy] = center;
        let lo = [cx - radius, cy - radius];
        let hi = [cx + radius, cy + radius];
        self.fill_where(lo, hi, cell, |[x, y]| {
            (x - cx) * (x - cx) + (y - cy) * (y - cy) <= radius * radius
        });
    }

    /// Sets the cells whose centres lie within `half_width` of the segment from `a` to `b`
    /// (a wall of thickness 2·half_width with round ends).
    pub fn fill_segment(&mut self, a: [f64; 2], b: [f64; 2], half_width: f64, cell: Cell) {
        let lo = [a[0].min(b[0]) - half_width, a[1].min(b[1]) - half_width];
        let hi = [a[0].max(b[0]) + half_width, a[1].max(b[1]) + half_width];
        let d = [b[0] - a[0], b[1] - a[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        self.fill_where(lo, hi, cell, |[x, y]| {
            let t = if len2 > 0.0 {
                (((x - a[0]) * d[0] + (y - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (px, py) = (a[0] + t * d[0] - x, a[1] + t * d[1] - y);
            px * px + py * py <= half_width * half_width
        });
    }

    /// Sets the cells whose centres lie in [lo, hi] and satisfy `inside`.
    fn fill_where(
        &mut self,
        lo: [f64; 2],
        hi: [f64; 2],
        cell: Cell,
        inside: impl Fn([f64; 2]) -> bool,
    ) {
        let r = self.resolution();
        let [ox, oy] = self.origin();
        // Candidate index ranges (one cell of slack), then the exact centre test.
        let range = |lo: f64, hi: f64, o: f64, n: usize| {
            let first = ((lo - o) / r - 1.0).floor().max(0.0);
            let last = ((hi - o) / r + 1.0).ceil().min(n as f64);
            (first as usize, last.max(first) as usize)
        };
        if !(lo[0].is_finite() && lo[1].is_finite() && hi[0].is_finite() && hi[1].is_finite()) {
            return;
        }
        let (x0, x1) = range(lo[0], hi[0], ox, self.width());
        let (y0, y1) = range(lo[1], hi[1], oy, self.height());
        for y in y0..y1 {
            for x in x0..x1 {
                let index = CellIndex::new(x, y);
                let c = self.cell_center(index);
                let within = c[0] >= lo[0] && c[0] <= hi[0] && c[1] >= lo[1] && c[1] <= hi[1];
                if within && inside(c) {
                    self.set(index, cell);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> OccupancyGrid {
        OccupancyGrid::new(20, 20, 0.05, [0.0, 0.0], Cell::Free).unwrap()
    }

    #[test]
    fn a_rectangle_on_grid_lines_covers_exactly_its_cells() {
        let mut g = grid();
        g.fill_rect([0.1, 0.2], [0.3, 0.25], Cell::Occupied);
        assert_eq!(g.counts().occupied, 4);
        for x in 2..6 {
            assert_eq!(g.get(CellIndex::new(x, 4)), Some(Cell::Occupied));
        }
        // Partly outside the grid: clipped, no panic.
        g.fill_rect([-5.0, -5.0], [0.05, 0.05], Cell::Unknown);
        assert_eq!(g.counts().unknown, 1);
        g.fill_rect([f64::NAN, 0.0], [1.0, 1.0], Cell::Unknown);
        assert_eq!(g.counts().unknown, 1);
    }

    #[test]
    fn discs_and_segments() {
        let mut g = grid();
        g.fill_disc([0.5, 0.5], 0.1, Cell::Occupied);
        // Centres within 0.1 of (0.5, 0.5): the 4×4 block around it minus its 4 corners.
        assert_eq!(g.counts().occupied, 12);
        let mut g = grid();
        g.fill_segment([0.1, 0.5], [0.9, 0.5], 0.05, Cell::Occupied);
        // Rows 9 and 10 (centres 0.475 and 0.525) from x centre 0.075 to 0.925.
        assert_eq!(g.counts().occupied, 2 * 16 + 2 * 2);
    }
}
