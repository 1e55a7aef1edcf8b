//! The NMPC's obstacle list from the planner's `obstacles` message: inflated by the pose
//! uncertainty, too-near points dropped, moving ones first (original-implementation.md §2.2,
//! `computeObsPos`).

use crate::nmpc::ObstaclePoint;
use publishers::msg::plan::{MAX_OBSTACLES, Obstacles};

/// The reference's "covariance radius" of a 2×2 position covariance (row-major): with λ₁ ≥ λ₂ its
/// eigenvalues and φ the direction of the first eigenvector, the largest of √λ₁|cos φ|,
/// √λ₂|sin φ|, √λ₂|cos φ| and √λ₁|sin φ|, m. Obstacles are moved towards the robot by it, so an
/// uncertain robot keeps more room.
pub fn covariance_radius(cov: &[f64; 4]) -> f64 {
    let (a, b, d) = (cov[0], 0.5 * (cov[1] + cov[2]), cov[3]);
    if !(a.is_finite() && b.is_finite() && d.is_finite()) {
        return 0.0;
    }
    let mean = 0.5 * (a + d);
    let half_gap = (0.25 * (a - d) * (a - d) + b * b).sqrt();
    let l1 = (mean + half_gap).max(0.0);
    let l2 = (mean - half_gap).max(0.0);
    // First eigenvector (b, l1 − a), or an axis when the matrix is diagonal.
    let phi = if b == 0.0 {
        if a >= d {
            0.0
        } else {
            std::f64::consts::FRAC_PI_2
        }
    } else {
        (l1 - a).atan2(b)
    };
    let (s, c) = (phi.sin().abs(), phi.cos().abs());
    let (r1, r2) = (l1.sqrt(), l2.sqrt());
    (r1 * c).max(r2 * s).max(r2 * c).max(r1 * s)
}

/// Fills `out` with at most [`MAX_OBSTACLES`] points for the NMPC and returns how many: each
/// obstacle moved towards the robot by `inflation` (never past it), those then nearer than
/// `discard_dist` dropped (the reference drops them rather than let the NMPC fight a point it is
/// already inside), tracked (moving) ones first, then by distance; ties keep message order.
pub fn select(
    obstacles: &Obstacles,
    robot_xy: [f64; 2],
    inflation: f64,
    discard_dist: f64,
    out: &mut [ObstaclePoint; MAX_OBSTACLES],
) -> usize {
    let mut keys = [(0u32, 0.0f64); MAX_OBSTACLES];
    let mut n = 0;
    for o in obstacles.obstacles() {
        let dx = o.position[0] - robot_xy[0];
        let dy = o.position[1] - robot_xy[1];
        let d = dx.hypot(dy);
        if !d.is_finite() {
            continue;
        }
        let shifted = (d - inflation.max(0.0)).max(0.0);
        if shifted < discard_dist {
            continue;
        }
        let k = if d > 0.0 { shifted / d } else { 1.0 };
        let p = ObstaclePoint {
            position: [robot_xy[0] + dx * k, robot_xy[1] + dy * k],
            velocity: if o.tracked != 0 { o.velocity } else { [0.0; 2] },
        };
        // Insertion by (static?, distance): stable and allocation-free for 10 items.
        let key = (u32::from(o.tracked == 0), shifted);
        let mut i = n;
        while i > 0 && (keys[i - 1].0, keys[i - 1].1) > key {
            keys[i] = keys[i - 1];
            out[i] = out[i - 1];
            i -= 1;
        }
        keys[i] = key;
        out[i] = p;
        n += 1;
    }
    n
}

#[cfg(test)]
mod tests {
    use super::*;
    use publishers::msg::plan::Obstacle;

    fn message(points: &[([f64; 2], bool)]) -> Obstacles {
        let mut m = <Obstacles as bytemuck::Zeroable>::zeroed();
        for (i, (p, tracked)) in points.iter().enumerate() {
            m.obstacles[i] = Obstacle {
                position: *p,
                velocity: if *tracked { [0.5, 0.0] } else { [0.0; 2] },
                tracked: u32::from(*tracked),
                reserved: 0,
            };
        }
        m.count = points.len() as u32;
        m
    }

    #[test]
    fn covariance_radius_of_isotropic_and_axis_aligned_covariances() {
        assert!((covariance_radius(&[0.04, 0.0, 0.0, 0.04]) - 0.2).abs() < 1e-12);
        // λ₁ = 0.09 along x, λ₂ = 0.01: the radius is √λ₁ = 0.3.
        assert!((covariance_radius(&[0.09, 0.0, 0.0, 0.01]) - 0.3).abs() < 1e-12);
        assert!((covariance_radius(&[0.01, 0.0, 0.0, 0.09]) - 0.3).abs() < 1e-12);
        assert_eq!(covariance_radius(&[f64::NAN, 0.0, 0.0, 1.0]), 0.0);
        // Rotated by 45°: λ₁ = 0.09 along (1, 1); the components are √0.09·cos 45°.
        let r = covariance_radius(&[0.05, 0.04, 0.04, 0.05]);
        assert!(
            (r - 0.3 * std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-12,
            "{r}"
        );
    }

    #[test]
    fn moving_first_then_nearest_too_near_dropped_and_points_pulled_in() {
        let m = message(&[
            ([3.0, 0.0], false),
            ([0.2, 0.0], false),
            ([0.0, 2.0], false),
            ([5.0, 0.0], true),
        ]);
        let mut out = [ObstaclePoint {
            position: [0.0; 2],
            velocity: [0.0; 2],
        }; MAX_OBSTACLES];
        let n = select(&m, [0.0, 0.0], 0.1, 0.25, &mut out);
        assert_eq!(n, 3);
        assert_eq!(out[0].position, [4.9, 0.0]);
        assert_eq!(out[0].velocity, [0.5, 0.0]);
        assert!((out[1].position[1] - 1.9).abs() < 1e-12);
        assert!((out[2].position[0] - 2.9).abs() < 1e-12);
        assert_eq!(out[2].velocity, [0.0, 0.0]);
    }
}
