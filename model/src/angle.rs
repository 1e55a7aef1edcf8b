//! Planar angle helpers shared by every node: wrapping into (−π, π] and choosing a 2π branch.

use std::f64::consts::{PI, TAU};

/// `angle` wrapped into (−π, π]. Finite inputs give finite outputs that differ from the input by
/// a whole number of turns; non-finite input comes back unchanged (callers reject it).
pub fn wrap(angle: f64) -> f64 {
    if angle > -PI && angle <= PI {
        // Most calls (innovations, small increments) need no arithmetic, which keeps them exact.
        return angle;
    }
    if !angle.is_finite() {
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

/// The 2π-equivalent of `a` nearest to `reference`: `reference + wrap(a − reference)`.
pub fn nearest_branch(a: f64, reference: f64) -> f64 {
    reference + wrap(a - reference)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wraps_into_the_half_open_interval() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap(-0.5) + 0.5).abs() < 1e-15);
        assert!((wrap(7.0) - (7.0 - TAU)).abs() < 1e-12);
        assert!((wrap(-7.0) - (-7.0 + TAU)).abs() < 1e-12);
        for k in -50..50 {
            let a = f64::from(k) * 0.37;
            let w = wrap(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((a - w) / TAU - ((a - w) / TAU).round()).abs() < 1e-9);
        }
        assert!(wrap(f64::NAN).is_nan());
    }

    #[test]
    fn nearest_branch_picks_the_short_way() {
        assert!((nearest_branch(-3.1, 3.1) - (TAU - 3.1)).abs() < 1e-12);
        assert!((nearest_branch(0.2, 4.0 * PI) - (4.0 * PI + 0.2)).abs() < 1e-12);
        assert_eq!(nearest_branch(1.0, 1.0), 1.0);
    }
}
