//! Exact ray casting on occupancy grids (Amanatides–Woo traversal), for the simulated lidar and
//! camera, the planner's visibility checks and occupancy mapping.
//!
//! # The rule
//! A blocking cell is a **closed** square, and the ray is the open half-line from its origin: the
//! range of a cast is `inf { t > 0 : origin + t·dir lies in a blocking cell }`. Every special case
//! follows from that one sentence:
//! - **Starting inside** a blocking cell: range 0.
//! - **Starting on a cell boundary** (a face or a corner): only the cells the ray goes into count;
//!   a ray that starts on a wall's face and points away from it does not hit that wall, one that
//!   points into it hits at 0.
//! - **Exactly along a grid line**: the ray touches the cells on both sides of the line, so it stops
//!   where either side blocks (a ray sliding along a wall's face hits that wall where it begins).
//! - **Through a corner**: the ray touches all four cells around it, so it stops there if any of
//!   them blocks. Two blocking cells that meet only at a corner therefore seal it: no ray slips
//!   between them. A ray that only grazes a lone obstacle's corner also stops there.
//! - "Exactly" means within [`SNAP_CELLS`](crate::grid::SNAP_CELLS) of a cell (5·10⁻¹¹ m at
//!   0.05 m), so that the decimal coordinates and the directions of 0°, 45°, 90°… that callers write
//!   behave as the lines and corners they name; a direction component below 10⁻¹² is taken as 0.
//!
//! # Unknown cells
//! Unknown cells, and everything outside the grid (which is unknown), block or not as the caller
//! says ([`UnknownCells`]). The simulator uses [`UnknownCells::Block`]: in a world map unknown means
//! "not mapped", i.e. outside the building or inside solid walls, and a ray must not leak out of the
//! world. The planner, on its own partial map, may use [`UnknownCells::PassThrough`].
//!
//! # Cost
//! No allocation per ray; each step is a comparison and one cell read. Crossing times are computed
//! from the number of lines crossed (not accumulated), so the error stays at a few ulps over any
//! distance.

use std::ops::ControlFlow;

use crate::grid::{Cell, CellIndex, OccupancyGrid, SNAP_CELLS};

/// A direction component whose magnitude is below this is taken as exactly 0 (a ray built from
/// the angle π/2 has cos = 6·10⁻¹⁷, and drifts 3·10⁻¹⁵ m over 50 m).
const AXIS_SNAP: f64 = 1e-12;

/// A half-line: an origin (m, world frame) and a unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ray {
    origin: [f64; 2],
    dir: [f64; 2],
}

impl Ray {
    /// A ray from `origin` along `direction` (any length but zero). `None` for a zero or
    /// non-finite direction or a non-finite origin.
    pub fn new(origin: [f64; 2], direction: [f64; 2]) -> Option<Self> {
        let [dx, dy] = direction;
        let norm = dx.hypot(dy);
        if !(origin[0].is_finite() && origin[1].is_finite() && norm.is_finite() && norm > 0.0) {
            return None;
        }
        let axis = |d: f64| if d.abs() < AXIS_SNAP { 0.0 } else { d };
        Some(Self {
            origin,
            dir: [axis(dx / norm), axis(dy / norm)],
        })
    }

    /// A ray from `origin` at `angle` rad from the world x axis.
    pub fn from_angle(origin: [f64; 2], angle: f64) -> Option<Self> {
        Self::new(origin, [angle.cos(), angle.sin()])
    }

    pub fn origin(&self) -> [f64; 2] {
        self.origin
    }

    /// The unit direction (components below 10⁻¹² set to 0).
    pub fn direction(&self) -> [f64; 2] {
        self.dir
    }

    /// The point at distance `t` along the ray.
    pub fn at(&self, t: f64) -> [f64; 2] {
        [
            self.origin[0] + t * self.dir[0],
            self.origin[1] + t * self.dir[1],
        ]
    }
}

/// Whether unknown cells (and the outside of the grid) stop a ray.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum UnknownCells {
    /// Unknown is a wall: the simulator's physics, where the unmapped is not free space.
    #[default]
    Block,
    /// Unknown is transparent: the ray goes on, and ends where it leaves the grid.
    PassThrough,
}

impl UnknownCells {
    fn blocks(self, cell: Cell) -> bool {
        match cell {
            Cell::Occupied => true,
            Cell::Unknown => self == Self::Block,
            Cell::Free => false,
        }
    }
}

/// A sensor's valid ranges, m: `0 ≤ min ≤ max`, `max` may be infinite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RangeLimits {
    min: f64,
    max: f64,
}

impl RangeLimits {
    /// `None` unless `0 ≤ min ≤ max` with `min` finite.
    pub fn new(min: f64, max: f64) -> Option<Self> {
        (min.is_finite() && min >= 0.0 && max >= min).then_some(Self { min, max })
    }

    pub fn min(&self) -> f64 {
        self.min
    }

    pub fn max(&self) -> f64 {
        self.max
    }
}

/// What a cast found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RayHit {
    /// The first blocking cell, at this distance (m), within [min, max].
    Hit(f64),
    /// The first blocking cell is closer than the minimum range (a sensor reports no reading):
    /// its distance, m.
    TooClose(f64),
    /// Nothing blocks the ray up to the maximum range.
    Miss,
}

impl RayHit {
    /// The measured range, if the hit is within the limits.
    pub fn range(self) -> Option<f64> {
        match self {
            Self::Hit(t) => Some(t),
            Self::TooClose(_) | Self::Miss => None,
        }
    }
}

/// One cell a ray touches, in the order the ray reaches them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellVisit {
    pub cell: CellIndex,
    pub state: Cell,
    /// Distance along the ray where it first touches the cell, m.
    pub enter: f64,
    /// Distance where it leaves the cell (or the range ends), m; `enter == exit` for a corner.
    pub exit: f64,
    /// The ray touches only the cell's boundary (a corner it passes through, or a face it runs
    /// along), never its interior. Occupancy mapping should not mark such a cell free.
    pub grazed: bool,
}

/// A touched cell in signed indices: the traversal also reports the cells just outside the grid.
#[derive(Debug, Clone, Copy)]
struct Touch {
    x: i64,
    y: i64,
    enter: f64,
    exit: f64,
    grazed: bool,
}

impl OccupancyGrid {
    /// The distance to the first blocking cell along `ray` (see the module doc for the rule).
    pub fn cast(&self, ray: &Ray, limits: RangeLimits, unknown: UnknownCells) -> RayHit {
        let first = if unknown == UnknownCells::Block && !self.encloses(ray.origin) {
            // The origin is in the unknown outside of the grid: blocked at once.
            Some(0.0)
        } else {
            let mut first = None;
            self.traverse(ray, limits.max, |touch| {
                if unknown.blocks(self.get_signed(touch.x, touch.y)) {
                    first = Some(touch.enter);
                    ControlFlow::Break(())
                } else {
                    ControlFlow::Continue(())
                }
            });
            first
        };
        match first {
            Some(t) if t < limits.min => RayHit::TooClose(t),
            Some(t) => RayHit::Hit(t),
            None => RayHit::Miss,
        }
    }

    /// Calls `visit` for each cell of the grid that `ray` touches up to `max_range`, in order,
    /// until it returns `Break`. Cells are not judged: the caller decides what stops it. A ray
    /// starting outside the grid is followed from where it enters.
    pub fn visit_cells<F>(&self, ray: &Ray, max_range: f64, mut visit: F)
    where
        F: FnMut(&CellVisit) -> ControlFlow<()>,
    {
        self.traverse(ray, max_range, |touch| {
            if touch.x < 0 || touch.y < 0 {
                return ControlFlow::Continue(());
            }
            let cell = CellIndex::new(touch.x as usize, touch.y as usize);
            match self.get(cell) {
                Some(state) => visit(&CellVisit {
                    cell,
                    state,
                    enter: touch.enter,
                    exit: touch.exit,
                    grazed: touch.grazed,
                }),
                None => ControlFlow::Continue(()),
            }
        });
    }

    /// Whether a world point lies in the closed rectangle the grid covers (up to the snap).
    fn encloses(&self, point: [f64; 2]) -> bool {
        let [u, v] = self.to_cell_coords(point);
        (0.0..=self.width() as f64).contains(&u) && (0.0..=self.height() as f64).contains(&v)
    }

    /// The traversal behind [`cast`](Self::cast) and [`visit_cells`](Self::visit_cells): every cell
    /// whose closed square the ray touches, including the ring just outside the grid, in order of
    /// first touch, from where the ray is in the grid's closed rectangle until it leaves it or
    /// passes `max_range`.
    fn traverse<F>(&self, ray: &Ray, max_range: f64, mut touch: F)
    where
        F: FnMut(Touch) -> ControlFlow<()>,
    {
        let Some(t0) = self.entry_distance(ray) else {
            return;
        };
        if max_range.is_nan() || t0 > max_range {
            return;
        }
        let r = self.resolution();
        let [u0, v0] = self.to_cell_coords(ray.at(t0));
        // Entering from outside can land a rounding error off the rectangle: clamp onto it.
        let u0 = u0.clamp(0.0, self.width() as f64);
        let v0 = v0.clamp(0.0, self.height() as f64);
        let mut x = Axis::new(u0, ray.dir[0], r, t0);
        let mut y = Axis::new(v0, ray.dir[1], r, t0);
        let eps = SNAP_CELLS * r;
        let (w, h) = (self.width() as i64, self.height() as i64);

        if t0 > 0.0 {
            // Entering from outside, the entry point itself counts (it is on the ray): on a
            // grid line it also touches the cells behind that line, which the ray does not go into.
            let around = |u: f64| {
                let floor = u.floor() as i64;
                if u.floor() == u {
                    (floor - 1, floor)
                } else {
                    (floor, floor)
                }
            };
            let (xs, ys) = (around(u0), around(v0));
            for cx in xs.0..=xs.1 {
                for cy in ys.0..=ys.1 {
                    let in_stretch = x.spans(cx) && y.spans(cy);
                    let instant = Touch {
                        x: cx,
                        y: cy,
                        enter: t0,
                        exit: t0,
                        grazed: true,
                    };
                    if !in_stretch && touch(instant).is_break() {
                        return;
                    }
                }
            }
        }

        let mut t = t0;
        loop {
            // The open stretch of ray from `t` to the next line crossing: one cell, or two when
            // the ray runs along a grid line.
            let exit = x.next.min(y.next).min(max_range);
            let grazed = x.two || y.two;
            for cx in x.lo..=x.lo + i64::from(x.two) {
                for cy in y.lo..=y.lo + i64::from(y.two) {
                    if touch(Touch {
                        x: cx,
                        y: cy,
                        enter: t,
                        exit,
                        grazed,
                    })
                    .is_break()
                    {
                        return;
                    }
                }
            }
            let outside = x.lo + i64::from(x.two) < 0 || x.lo >= w;
            let outside = outside || y.lo + i64::from(y.two) < 0 || y.lo >= h;
            if outside {
                // Left the grid: a convex rectangle is never re-entered.
                return;
            }
            let next = x.next.min(y.next);
            if !(next.is_finite() && next <= max_range) {
                return;
            }
            if (x.next - y.next).abs() <= eps {
                // Through a corner: the two side cells are touched at that instant only.
                let sides = [(x.lo + x.step, y.lo), (x.lo, y.lo + y.step)];
                for (cx, cy) in sides {
                    if touch(Touch {
                        x: cx,
                        y: cy,
                        enter: next,
                        exit: next,
                        grazed: true,
                    })
                    .is_break()
                    {
                        return;
                    }
                }
                x.cross();
                y.cross();
            } else if x.next < y.next {
                x.cross();
            } else {
                y.cross();
            }
            t = next;
        }
    }

    /// Where the ray first touches the grid's closed rectangle: 0 if it starts in it, `None` if it
    /// never does.
    fn entry_distance(&self, ray: &Ray) -> Option<f64> {
        if self.encloses(ray.origin) {
            return Some(0.0);
        }
        let [ox, oy] = self.origin();
        let [sx, sy] = self.size_m();
        let mut t_in = 0.0_f64;
        let mut t_out = f64::INFINITY;
        for (p, d, lo, hi) in [
            (ray.origin[0], ray.dir[0], ox, ox + sx),
            (ray.origin[1], ray.dir[1], oy, oy + sy),
        ] {
            if d == 0.0 {
                if p < lo || p > hi {
                    return None;
                }
            } else {
                let (a, b) = ((lo - p) / d, (hi - p) / d);
                t_in = t_in.max(a.min(b));
                t_out = t_out.min(a.max(b));
            }
        }
        (t_in <= t_out + SNAP_CELLS * self.resolution()).then_some(t_in)
    }
}

/// The traversal's state along one axis.
#[derive(Debug, Clone, Copy)]
struct Axis {
    /// The column (row) of the open stretch of ray; the lower of two when `two`.
    lo: i64,
    /// The ray does not move along this axis and lies exactly on a grid line: it touches the
    /// columns `lo` and `lo + 1` on both sides of it.
    two: bool,
    /// +1 or −1 when moving, 0 when not.
    step: i64,
    /// Distance along the ray of the next line crossing (∞ when not moving).
    next: f64,
    /// Distance from the start to the first crossing, in cells of this axis, and the cells of
    /// distance per crossing: crossing n is at `t0 + (first + n) · scale`.
    t0: f64,
    first: f64,
    scale: f64,
    crossed: f64,
}

impl Axis {
    /// `u`: the start in cell coordinates (already snapped); `d`: the direction component.
    fn new(u: f64, d: f64, resolution: f64, t0: f64) -> Self {
        let fixed = |lo: f64, two: bool| Self {
            lo: lo as i64,
            two,
            step: 0,
            next: f64::INFINITY,
            t0,
            first: 0.0,
            scale: f64::INFINITY,
            crossed: 0.0,
        };
        if d == 0.0 {
            let floor = u.floor();
            return if floor == u {
                fixed(u - 1.0, true)
            } else {
                fixed(floor, false)
            };
        }
        // On a line, the ray is in the cell it moves into; the first crossing is the next line.
        let (lo, first, step) = if d > 0.0 {
            let floor = u.floor();
            (floor, floor + 1.0 - u, 1)
        } else {
            let ceil = u.ceil();
            (ceil - 1.0, u - (ceil - 1.0), -1)
        };
        let scale = resolution / d.abs();
        Self {
            lo: lo as i64,
            two: false,
            step,
            next: t0 + first * scale,
            t0,
            first,
            scale,
            crossed: 0.0,
        }
    }

    /// Whether the open stretch of ray is in column (row) `c`.
    fn spans(&self, c: i64) -> bool {
        c == self.lo || (self.two && c == self.lo + 1)
    }

    fn cross(&mut self) {
        self.lo += self.step;
        self.crossed += 1.0;
        self.next = self.t0 + (self.first + self.crossed) * self.scale;
    }
}
