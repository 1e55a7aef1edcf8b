//! Angle wrapping for the estimators: yaw lives in (−π, π], as robot_localization keeps it.

use std::f64::consts::{PI, TAU};

/// `angle` wrapped into (−π, π]. Finite inputs give finite outputs; the result differs from the
/// input by a whole number of turns.
pub fn wrap(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        // Most calls (innovations, small increments) need no arithmetic, which keeps them exact.
        return angle;
    }
    let wrapped = angle - TAU * ((angle - PI) / TAU).ceil();
    // Rounding in the subtraction can land a hair outside the interval.
    if wrapped <= -PI {
        wrapped + TAU
    } else if wrapped > PI {
        wrapped - TAU
    } else {
        wrapped
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_interval() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert_eq!(wrap(0.5), 0.5);
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(2.0 * PI + 0.25) - 0.25).abs() < 1e-12);
        assert!((wrap(-2.0 * PI - 0.25) + 0.25).abs() < 1e-12);
        for i in -2000..2000 {
            let a = f64::from(i) * 0.0137 * PI;
            let w = wrap(a);
            assert!(w > -PI && w <= PI, "{a} → {w}");
            let turns = (a - w) / TAU;
            assert!((turns - turns.round()).abs() < 1e-9, "{a} → {w}");
        }
    }
}
