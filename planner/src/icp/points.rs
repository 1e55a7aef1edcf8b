//! The valid returns of one laser scan as points in the scan frame, in a fixed-capacity buffer.

use publishers::msg::scan::{SCAN_BEAMS, Scan};

/// Capacity of a [`ScanPoints`]: one point per beam.
pub const MAX_POINTS: usize = SCAN_BEAMS;

/// Points (x, y, m, in the scan frame) of the valid returns of a scan, in beam order.
///
/// A plain array: building one allocates nothing, and neither does reading it. Beam order matters:
/// the line normals are fitted from a point's neighbours in that order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanPoints {
    points: [[f64; 2]; MAX_POINTS],
    len: usize,
}

impl Default for ScanPoints {
    fn default() -> Self {
        Self::new()
    }
}

impl ScanPoints {
    /// No points.
    pub const fn new() -> Self {
        Self {
            points: [[0.0; 2]; MAX_POINTS],
            len: 0,
        }
    }

    /// The returns of `scan` that are finite and within `[range_min, range_max]`; "no return"
    /// (+∞), NaN and out-of-range values are skipped rather than rejected, so that one bad beam
    /// does not cost the whole scan. Beams beyond `count` (or capacity) are ignored.
    pub fn from_scan(scan: &Scan) -> Self {
        let mut out = Self::new();
        let (lo, hi) = (scan.range_min, scan.range_max);
        for (i, &r) in scan.ranges().iter().enumerate() {
            if r.is_finite() && r >= lo && r <= hi && r > 0.0 {
                let (s, c) = scan.bearing(i).sin_cos();
                out.push([r * c, r * s]);
            }
        }
        out
    }

    /// Appends a point; returns false (and drops it) when full or when it is not finite.
    pub fn push(&mut self, p: [f64; 2]) -> bool {
        if self.len == MAX_POINTS || !(p[0].is_finite() && p[1].is_finite()) {
            return false;
        }
        self.points[self.len] = p;
        self.len += 1;
        true
    }

    /// Removes every point.
    pub fn clear(&mut self) {
        self.len = 0;
    }

    /// The points.
    pub fn as_slice(&self) -> &[[f64; 2]] {
        &self.points[..self.len]
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}
