//! Why a message is rejected, and the small checks every message type's `validate()` is built from.

use thiserror::Error;

/// The reason a message was rejected. Field names are static so that rejecting allocates nothing.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum Invalid {
    /// NaN or ±∞ where a finite number is required.
    #[error("{field} is not finite")]
    NonFinite { field: &'static str },
    /// A count field larger than the fixed capacity of its array.
    #[error("{field} = {count} exceeds the capacity {capacity}")]
    OverCapacity {
        field: &'static str,
        count: u64,
        capacity: u64,
    },
    /// A finite value outside its physical range.
    #[error("{field} = {value} is outside [{min}, {max}]")]
    OutOfRange {
        field: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    /// An enumeration or flag field holding a value with no meaning.
    #[error("{field} = {value} is not a known value")]
    UnknownVariant { field: &'static str, value: u64 },
    /// A covariance that is not symmetric or has a negative variance.
    #[error("{field} is not a covariance (asymmetric or negative variance)")]
    NotCovariance { field: &'static str },
    /// A reserved field that is not zero: the sender uses a layout this build does not know.
    #[error("reserved field {field} is not zero")]
    ReservedNonZero { field: &'static str },
    /// The stamp is older than the previous accepted message's on the same subscriber.
    #[error("stamp {stamp_ns} ns is before the previous {previous_ns} ns")]
    StampBackwards { stamp_ns: u64, previous_ns: u64 },
    /// The stamp jumps implausibly far ahead of the previous accepted message's.
    #[error("stamp {stamp_ns} ns jumps too far ahead of the previous {previous_ns} ns")]
    StampJump { stamp_ns: u64, previous_ns: u64 },
}

/// Rejection reasons as counter indices, for per-subscriber statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(usize)]
pub enum RejectKind {
    NonFinite = 0,
    OverCapacity,
    OutOfRange,
    UnknownVariant,
    NotCovariance,
    ReservedNonZero,
    StampBackwards,
    StampJump,
}

impl RejectKind {
    /// Number of kinds, the length of a counter array indexed by `RejectKind`.
    pub const COUNT: usize = 8;
    /// Every kind, in index order.
    pub const ALL: [RejectKind; Self::COUNT] = [
        RejectKind::NonFinite,
        RejectKind::OverCapacity,
        RejectKind::OutOfRange,
        RejectKind::UnknownVariant,
        RejectKind::NotCovariance,
        RejectKind::ReservedNonZero,
        RejectKind::StampBackwards,
        RejectKind::StampJump,
    ];

    /// Stable snake_case name, for reports.
    pub fn name(self) -> &'static str {
        match self {
            RejectKind::NonFinite => "non_finite",
            RejectKind::OverCapacity => "over_capacity",
            RejectKind::OutOfRange => "out_of_range",
            RejectKind::UnknownVariant => "unknown_variant",
            RejectKind::NotCovariance => "not_covariance",
            RejectKind::ReservedNonZero => "reserved_non_zero",
            RejectKind::StampBackwards => "stamp_backwards",
            RejectKind::StampJump => "stamp_jump",
        }
    }
}

impl Invalid {
    /// The counter this rejection is counted under.
    pub fn kind(&self) -> RejectKind {
        match self {
            Invalid::NonFinite { .. } => RejectKind::NonFinite,
            Invalid::OverCapacity { .. } => RejectKind::OverCapacity,
            Invalid::OutOfRange { .. } => RejectKind::OutOfRange,
            Invalid::UnknownVariant { .. } => RejectKind::UnknownVariant,
            Invalid::NotCovariance { .. } => RejectKind::NotCovariance,
            Invalid::ReservedNonZero { .. } => RejectKind::ReservedNonZero,
            Invalid::StampBackwards { .. } => RejectKind::StampBackwards,
            Invalid::StampJump { .. } => RejectKind::StampJump,
        }
    }
}

/// Every value finite.
pub fn finite(field: &'static str, values: &[f64]) -> Result<(), Invalid> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(Invalid::NonFinite { field })
    }
}

/// Every value finite and within `[min, max]`.
pub fn in_range(field: &'static str, values: &[f64], min: f64, max: f64) -> Result<(), Invalid> {
    for &value in values {
        if !value.is_finite() {
            return Err(Invalid::NonFinite { field });
        }
        if value < min || value > max {
            return Err(Invalid::OutOfRange {
                field,
                value,
                min,
                max,
            });
        }
    }
    Ok(())
}

/// A count that fits its array; returns it as an index bound.
pub fn count(field: &'static str, count: u32, capacity: usize) -> Result<usize, Invalid> {
    let n = count as usize;
    if n <= capacity {
        Ok(n)
    } else {
        Err(Invalid::OverCapacity {
            field,
            count: u64::from(count),
            capacity: capacity as u64,
        })
    }
}

/// A reserved (explicit padding) field is zero.
pub fn reserved_zero(field: &'static str, value: u32) -> Result<(), Invalid> {
    if value == 0 {
        Ok(())
    } else {
        Err(Invalid::ReservedNonZero { field })
    }
}

/// An SE(2) pose `[x, y, yaw]`: coordinates within ±`max_coord`, yaw wrapped.
pub fn pose(field: &'static str, pose: &[f64; 3], max_coord: f64) -> Result<(), Invalid> {
    in_range(field, &pose[..2], -max_coord, max_coord)?;
    in_range(field, &pose[2..], -ANGLE_BOUND, ANGLE_BOUND)
}

/// A 0/1 flag.
pub fn flag(field: &'static str, value: u32) -> Result<(), Invalid> {
    if value <= 1 {
        Ok(())
    } else {
        Err(Invalid::UnknownVariant {
            field,
            value: u64::from(value),
        })
    }
}

/// A row-major n×n covariance: finite, symmetric to a relative 1e-9, non-negative diagonal.
pub fn covariance(field: &'static str, cov: &[f64], n: usize) -> Result<(), Invalid> {
    debug_assert_eq!(cov.len(), n * n);
    finite(field, cov)?;
    for i in 0..n {
        if cov[i * n + i] < 0.0 {
            return Err(Invalid::NotCovariance { field });
        }
        for j in (i + 1)..n {
            let (a, b) = (cov[i * n + j], cov[j * n + i]);
            if (a - b).abs() > 1e-9 * (1.0 + a.abs().max(b.abs())) {
                return Err(Invalid::NotCovariance { field });
            }
        }
    }
    Ok(())
}

/// π, the bound of wrapped angles; a small slack admits values wrapped in single precision elsewhere.
pub const ANGLE_BOUND: f64 = std::f64::consts::PI + 1e-9;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kinds_index_their_counters() {
        for (i, kind) in RejectKind::ALL.iter().enumerate() {
            assert_eq!(*kind as usize, i);
        }
    }

    #[test]
    fn range_check_rejects_nan_before_range() {
        assert_eq!(
            in_range("x", &[f64::NAN], 0.0, 1.0),
            Err(Invalid::NonFinite { field: "x" })
        );
        assert!(matches!(
            in_range("x", &[0.5, 2.0], 0.0, 1.0),
            Err(Invalid::OutOfRange { value, .. }) if value == 2.0
        ));
        assert_eq!(in_range("x", &[0.0, 1.0], 0.0, 1.0), Ok(()));
    }

    #[test]
    fn covariance_needs_symmetry_and_non_negative_variance() {
        assert!(covariance("c", &[1.0, 0.1, 0.1, 2.0], 2).is_ok());
        assert!(covariance("c", &[1.0, 0.1, 0.2, 2.0], 2).is_err());
        assert!(covariance("c", &[-1.0, 0.0, 0.0, 2.0], 2).is_err());
    }
}
