//! The planar laser scan (`scan`): 360 beams at 1°.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::{ANGLE_BOUND, Invalid, count, finite, in_range, reserved_zero};

/// Beam capacity of a scan.
pub const SCAN_BEAMS: usize = 360;
/// Longest range a scan may claim, m.
pub const MAX_SCAN_RANGE: f64 = 100.0;

/// One sweep of the laser, in the laser frame (at the base centre, x forward).
///
/// Beam i points at `angle_min + i·angle_increment`. A range of `+∞` means "no return within
/// `range_max`" (REP 117); every other range lies in `[range_min, range_max]`. NaN and −∞ are
/// rejected.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Scan")]
pub struct Scan {
    pub header: Header,
    /// Bearing of beam 0, rad, wrapped.
    pub angle_min: f64,
    /// Bearing step between beams, rad, > 0.
    pub angle_increment: f64,
    /// Closest valid range, m.
    pub range_min: f64,
    /// Farthest valid range, m.
    pub range_max: f64,
    /// Beams in use.
    pub count: u32,
    pub reserved: u32,
    /// Ranges, m.
    pub ranges: [f64; SCAN_BEAMS],
}

impl Scan {
    fn check(&self) -> Result<(), Invalid> {
        reserved_zero("reserved", self.reserved)?;
        let n = count("count", self.count, SCAN_BEAMS)?;
        in_range("angle_min", &[self.angle_min], -ANGLE_BOUND, ANGLE_BOUND)?;
        in_range(
            "angle_increment",
            &[self.angle_increment],
            f64::MIN_POSITIVE,
            2.0 * std::f64::consts::PI / SCAN_BEAMS as f64 * 4.0,
        )?;
        in_range("range_min", &[self.range_min], 0.0, MAX_SCAN_RANGE)?;
        in_range(
            "range_max",
            &[self.range_max],
            self.range_min,
            MAX_SCAN_RANGE,
        )?;
        for &r in &self.ranges[..n] {
            if r != f64::INFINITY {
                finite("ranges", &[r])?;
                in_range("ranges", &[r], self.range_min, self.range_max)?;
            }
        }
        Ok(())
    }

    /// The ranges in use.
    pub fn ranges(&self) -> &[f64] {
        &self.ranges[..(self.count as usize).min(SCAN_BEAMS)]
    }

    /// Bearing of beam `i` in the laser frame, rad.
    pub fn bearing(&self, i: usize) -> f64 {
        self.angle_min + i as f64 * self.angle_increment
    }
}
impl_message!(Scan, "swivel.Scan");
