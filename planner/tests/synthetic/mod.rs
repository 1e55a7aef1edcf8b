//! Synthetic laser scans as the simulator makes them (sim-bridge `sensors/lidar.rs`): 360 beams
//! from −π, walls cast exactly through a 5 cm occupancy grid (their staircase included), discs
//! cast analytically on top, Gaussian range noise, 1 cm quantisation, clamped to the limits, +∞
//! for no return.
#![allow(dead_code)]

use bytemuck::Zeroable;
use model::grid::{Cell, OccupancyGrid};
use model::raycast::{RangeLimits, Ray, UnknownCells};
use publishers::Header;
use publishers::msg::scan::{SCAN_BEAMS, Scan};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use test_support::alloc::{CountingAllocator, this_thread};

/// Counts heap allocations per thread, so a test can show that a step makes none.
#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// Heap allocations made by this thread so far.
pub fn allocations() -> usize {
    this_thread().allocations as usize
}

/// The simulator's lidar (configs/sensors.toml `[lidar]`).
pub const RANGE_MIN: f64 = 0.1;
pub const RANGE_MAX: f64 = 50.0;
pub const RANGE_NOISE: f64 = 0.01;
pub const RANGE_RESOLUTION: f64 = 0.01;
/// Cell edge of the worlds, m.
pub const CELL: f64 = 0.05;

/// A world: walls in a grid, and discs (people) that the test moves.
pub struct World {
    pub grid: OccupancyGrid,
    pub discs: Vec<([f64; 2], f64)>,
}

impl World {
    /// An empty (free) `size` × `size` m world centred on the origin, closed by the grid's edge.
    pub fn empty(size: f64) -> Self {
        let n = (size / CELL).round() as usize;
        let grid = OccupancyGrid::new(n, n, CELL, [-size / 2.0, -size / 2.0], Cell::Free).unwrap();
        Self {
            grid,
            discs: vec![],
        }
    }

    /// A 9 × 6.5 m room with an alcove, a box, a slanted cabinet and a pillar: every direction
    /// observed.
    pub fn room() -> Self {
        let mut w = Self::empty(12.0);
        let g = &mut w.grid;
        let wall = 0.1;
        // Outer walls.
        g.fill_rect(
            [-4.0 - wall, -3.0 - wall],
            [5.0 + wall, -3.0],
            Cell::Occupied,
        );
        g.fill_rect([-4.0 - wall, 3.5], [3.5 + wall, 3.5 + wall], Cell::Occupied);
        g.fill_rect([-4.0 - wall, -3.0], [-4.0, 3.5], Cell::Occupied);
        g.fill_rect([5.0, -3.0], [5.0 + wall, 1.0], Cell::Occupied);
        // The alcove's corner.
        g.fill_rect([3.5, 1.0], [5.0 + wall, 1.0 + wall], Cell::Occupied);
        g.fill_rect([3.5, 1.0], [3.5 + wall, 3.5], Cell::Occupied);
        // Furniture.
        g.fill_rect([1.0, 1.0], [1.8, 1.6], Cell::Occupied);
        g.fill_segment([-2.5, -1.5], [-1.8, -2.2], 0.2, Cell::Occupied);
        g.fill_disc([2.65, -1.05], 0.15, Cell::Occupied);
        w
    }

    /// Two parallel walls 2 m apart along x, longer than the range reaches in a useful way.
    pub fn corridor() -> Self {
        let mut w = Self::empty(60.0);
        w.grid.fill_rect([-30.0, 1.0], [30.0, 1.1], Cell::Occupied);
        w.grid
            .fill_rect([-30.0, -1.1], [30.0, -1.0], Cell::Occupied);
        w
    }

    /// A scan stamped `stamp_ns` from `pose` (x, y, θ in the world), noise drawn from `seed`.
    pub fn scan(&self, pose: [f64; 3], stamp_ns: u64, seed: u64) -> Scan {
        self.scan_with_noise(pose, stamp_ns, seed, RANGE_NOISE)
    }

    /// [`scan`](Self::scan) with range noise σ = `sigma`.
    pub fn scan_with_noise(&self, pose: [f64; 3], stamp_ns: u64, seed: u64, sigma: f64) -> Scan {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let noise = Normal::new(0.0, 1.0).unwrap();
        let limits = RangeLimits::new(0.0, RANGE_MAX).unwrap();
        let mut out = Scan::zeroed();
        out.header = Header { stamp_ns, seq: 0 };
        out.angle_min = -std::f64::consts::PI;
        out.angle_increment = std::f64::consts::TAU / SCAN_BEAMS as f64;
        out.range_min = RANGE_MIN;
        out.range_max = RANGE_MAX;
        out.count = SCAN_BEAMS as u32;
        let origin = [pose[0], pose[1]];
        for i in 0..SCAN_BEAMS {
            let angle = pose[2] + out.bearing(i);
            let dir = [angle.cos(), angle.sin()];
            let ray = Ray::from_angle(origin, angle).unwrap();
            let mut hit = self.grid.cast(&ray, limits, UnknownCells::Block).range();
            for &(c, r) in &self.discs {
                let f = [origin[0] - c[0], origin[1] - c[1]];
                let b = f[0] * dir[0] + f[1] * dir[1];
                let cc = f[0] * f[0] + f[1] * f[1] - r * r;
                let disc = b * b - cc;
                if cc > 0.0 && b < 0.0 && disc >= 0.0 {
                    let t = -b - disc.sqrt();
                    if hit.is_none_or(|h| t < h) {
                        hit = Some(t);
                    }
                }
            }
            // Draw for every beam, so that the noise of one beam does not depend on the others.
            let n = noise.sample(&mut rng);
            out.ranges[i] = match hit {
                Some(d) if d >= RANGE_MIN => {
                    let noisy = d + sigma * n;
                    ((noisy / RANGE_RESOLUTION).round() * RANGE_RESOLUTION)
                        .clamp(RANGE_MIN, RANGE_MAX)
                }
                _ => f64::INFINITY,
            };
        }
        out
    }
}

/// The pose `a ∘ b` (b given in a's frame).
pub fn compose(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let (s, c) = a[2].sin_cos();
    [
        a[0] + c * b[0] - s * b[1],
        a[1] + s * b[0] + c * b[1],
        model::angle::wrap(a[2] + b[2]),
    ]
}

/// `a⁻¹ ∘ b`: b in a's frame.
pub fn between(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let (s, c) = a[2].sin_cos();
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    [
        c * dx + s * dy,
        -s * dx + c * dy,
        model::angle::wrap(b[2] - a[2]),
    ]
}
