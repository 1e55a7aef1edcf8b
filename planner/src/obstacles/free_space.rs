//! What a scan saw as free: whether a point lies in space that a scan's beams passed through, and
//! a short history of scans to ask. This is the evidence that separates a moving object from a
//! static one whose segment only looks displaced (a wall's visible part sliding as the robot
//! drives by): a moving object comes to occupy space an older scan saw through, or leaves space
//! the newest scan now sees through; a static surface never does.

use std::f64::consts::TAU;

use publishers::msg::scan::{SCAN_BEAMS, Scan};

/// A point counts as seen through only if the beams around its bearing reached this much farther
/// than the point, m. It covers the range noise (σ 1 cm, quantised to 1 cm), the odometry error
/// of the two poses over the baseline (~1 cm) and the step between the beams that bracket a point
/// on a surface seen at an angle (a few cm within 5 m), with room to spare; a person that moved
/// 0.2 m between the two scans is still well beyond it.
pub(super) const FREE_MARGIN: f64 = 0.15;

/// Scans kept, at [`HISTORY_SPACING_NS`] or more apart: 0.7 s back at least, enough for the
/// [`BASELINE_NS`] with missed scans.
const HISTORY: usize = 8;
/// Scans are kept at least this far apart, ns: 0.1 s less 5 ms of stamp jitter, so a 10 Hz lidar
/// keeps every scan and a faster one every few.
const HISTORY_SPACING_NS: u64 = 95_000_000;
/// A moving object is compared with the newest kept scan at least this much older, ns. At 0.4 s
/// a person walking at 0.5 m/s has moved 0.2 m, about its radius, so a good part of it stands in
/// space the old scan saw free; much longer and a turning person is no longer where the constant
/// velocity puts it.
pub(super) const BASELINE_NS: u64 = 400_000_000;

/// A scan's ranges with the pose it was taken at, in the odometry frame.
#[derive(Debug, Clone, Copy)]
pub(super) struct RangeImage {
    pub stamp_ns: u64,
    /// Pose (x, y, θ) of the laser in the odometry frame.
    pub pose: [f64; 3],
    angle_min: f64,
    increment: f64,
    range_min: f64,
    range_max: f64,
    count: usize,
    /// Whether the beams cover the full circle (the last beam is next to the first).
    full_circle: bool,
    ranges: [f64; SCAN_BEAMS],
}

/// What one beam reported.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Beam {
    /// A return at this range, m.
    Hit(f64),
    /// Nothing within the maximum range.
    NoReturn,
    /// Unusable (not finite and not +∞, or outside the limits): nothing can be said.
    Invalid,
}

impl RangeImage {
    /// An image with no beams.
    pub const EMPTY: RangeImage = RangeImage {
        stamp_ns: 0,
        pose: [0.0; 3],
        angle_min: 0.0,
        increment: 1.0,
        range_min: 0.0,
        range_max: 0.0,
        count: 0,
        full_circle: false,
        ranges: [f64::INFINITY; SCAN_BEAMS],
    };

    /// `scan` taken at `pose`.
    pub fn new(scan: &Scan, pose: [f64; 3]) -> Self {
        let count = scan.ranges().len();
        let mut ranges = [f64::INFINITY; SCAN_BEAMS];
        ranges[..count].copy_from_slice(scan.ranges());
        Self {
            stamp_ns: scan.header.stamp_ns,
            pose,
            angle_min: scan.angle_min,
            increment: scan.angle_increment,
            range_min: scan.range_min,
            range_max: scan.range_max,
            count,
            full_circle: count as f64 * scan.angle_increment >= TAU - 0.5 * scan.angle_increment,
            ranges,
        }
    }

    /// Beams in use.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Whether the last beam neighbours the first.
    pub fn full_circle(&self) -> bool {
        self.full_circle
    }

    /// Bearing step between beams, rad.
    pub fn increment(&self) -> f64 {
        self.increment
    }

    /// What beam `i` reported.
    pub fn beam(&self, i: usize) -> Beam {
        match self.ranges.get(i) {
            Some(&r) if i < self.count => {
                if r == f64::INFINITY {
                    Beam::NoReturn
                } else if r.is_finite() && r > 0.0 && r >= self.range_min && r <= self.range_max {
                    Beam::Hit(r)
                } else {
                    Beam::Invalid
                }
            }
            _ => Beam::Invalid,
        }
    }

    /// The return of beam `i` in the odometry frame, if it has one.
    pub fn point(&self, i: usize) -> Option<[f64; 2]> {
        let Beam::Hit(r) = self.beam(i) else {
            return None;
        };
        let b = self.pose[2] + self.angle_min + i as f64 * self.increment;
        let (s, c) = b.sin_cos();
        Some([self.pose[0] + r * c, self.pose[1] + r * s])
    }

    /// Whether `q` (odometry frame) lies in space this scan saw through: the two beams that
    /// bracket its bearing both reached [`FREE_MARGIN`] beyond it (or had no return while it is
    /// that far within the maximum range). Taking both beams keeps a point on a surface seen at an
    /// angle, whose own beam falls between two, from looking free. Outside the scan's coverage,
    /// or nearer than its minimum range, nothing was seen: false.
    pub fn sees_past(&self, q: [f64; 2]) -> bool {
        if self.count == 0 {
            return false;
        }
        let (s, c) = self.pose[2].sin_cos();
        let (dx, dy) = (q[0] - self.pose[0], q[1] - self.pose[1]);
        let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
        let r = lx.hypot(ly);
        if !(r.is_finite() && r >= self.range_min) {
            return false;
        }
        let f = (ly.atan2(lx) - self.angle_min).rem_euclid(TAU) / self.increment;
        if !f.is_finite() {
            return false;
        }
        let lo = f.floor() as usize;
        let hi = lo + 1;
        let wrap = |i: usize| {
            if i < self.count {
                Some(i)
            } else if self.full_circle {
                Some(i % self.count)
            } else {
                None
            }
        };
        let (Some(lo), Some(hi)) = (wrap(lo), wrap(hi)) else {
            return false;
        };
        [lo, hi].into_iter().all(|i| match self.beam(i) {
            Beam::Hit(range) => range > r + FREE_MARGIN,
            Beam::NoReturn => r + FREE_MARGIN < self.range_max,
            Beam::Invalid => false,
        })
    }
}

/// The last few scans, at least [`HISTORY_SPACING_NS`] apart, newest last.
#[derive(Debug, Clone)]
pub(super) struct History {
    images: [RangeImage; HISTORY],
    /// Index of the oldest kept image.
    head: usize,
    len: usize,
}

impl History {
    pub fn new() -> Self {
        Self {
            images: [RangeImage::EMPTY; HISTORY],
            head: 0,
            len: 0,
        }
    }

    /// Forgets every scan.
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// Keeps `image` if it is at least [`HISTORY_SPACING_NS`] newer than the newest kept one.
    pub fn offer(&mut self, image: &RangeImage) {
        if let Some(newest) = self.nth(self.len.wrapping_sub(1))
            && image.stamp_ns < newest.stamp_ns.saturating_add(HISTORY_SPACING_NS)
        {
            return;
        }
        if self.len == HISTORY {
            self.images[self.head] = *image;
            self.head = (self.head + 1) % HISTORY;
        } else {
            self.images[(self.head + self.len) % HISTORY] = *image;
            self.len += 1;
        }
    }

    /// The newest kept scan at least [`BASELINE_NS`] older than `now_ns`.
    pub fn baseline(&self, now_ns: u64) -> Option<&RangeImage> {
        (0..self.len)
            .rev()
            .filter_map(|k| self.nth(k))
            .find(|im| im.stamp_ns.saturating_add(BASELINE_NS) <= now_ns)
    }

    /// The k-th kept scan, oldest first.
    fn nth(&self, k: usize) -> Option<&RangeImage> {
        (k < self.len).then(|| &self.images[(self.head + k) % HISTORY])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    fn scan(stamp_ns: u64, range: f64) -> Scan {
        let mut s = Scan::zeroed();
        s.header.stamp_ns = stamp_ns;
        s.angle_min = -std::f64::consts::PI;
        s.angle_increment = TAU / SCAN_BEAMS as f64;
        s.range_min = 0.1;
        s.range_max = 50.0;
        s.count = SCAN_BEAMS as u32;
        s.ranges = [range; SCAN_BEAMS];
        s
    }

    #[test]
    fn free_space_a_ring_sees_past_what_is_inside_it_only() {
        // A 3 m ring around a laser at (1, 1) facing +y.
        let im = RangeImage::new(&scan(0, 3.0), [1.0, 1.0, std::f64::consts::FRAC_PI_2]);
        assert!(im.full_circle());
        assert!(im.sees_past([1.0, 3.0]));
        assert!(im.sees_past([-0.5, 1.3]));
        assert!(!im.sees_past([1.0, 3.9]), "on the ring's far side");
        assert!(!im.sees_past([1.0, 3.95]), "within the margin of the ring");
        assert!(!im.sees_past([1.0, 1.05]), "nearer than the minimum range");
        // Straight behind (bearing π, beams 0 and 1), and half a beam short of it: between the
        // last beam and the first.
        assert!(im.sees_past([1.0, -0.5]));
        let b = std::f64::consts::PI - 0.5f64.to_radians();
        // Local (1.5 cos b, 1.5 sin b), rotated by +90° into the world.
        assert!(im.sees_past([1.0 - 1.5 * b.sin(), 1.0 + 1.5 * b.cos()]));
        let none = RangeImage::new(&scan(0, f64::INFINITY), [0.0; 3]);
        assert!(none.sees_past([30.0, 0.0]) && !none.sees_past([49.9, 0.0]));
    }

    #[test]
    fn free_space_history_keeps_spaced_scans_and_finds_the_baseline() {
        let mut h = History::new();
        for k in 0..20u64 {
            // 20 Hz: every other scan is kept.
            h.offer(&RangeImage::new(&scan(k * 50_000_000, 3.0), [0.0; 3]));
        }
        assert_eq!(h.len, HISTORY);
        assert_eq!(h.nth(HISTORY - 1).unwrap().stamp_ns, 900_000_000);
        assert_eq!(h.baseline(1_000_000_000).unwrap().stamp_ns, 600_000_000);
        assert!(h.baseline(300_000_000).is_none());
        h.clear();
        assert!(h.baseline(u64::MAX).is_none());
    }
}
