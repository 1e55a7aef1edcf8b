//! Planar rigid transforms (SE(2)): the motion prior and the result of scan matching.

use model::angle::wrap;

/// A rigid transform of the plane: rotate by `theta`, then translate by (`x`, `y`).
///
/// As a pose of frame B in frame A, it maps a point given in B to A: `p_A = R(θ)·p_B + t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Se2 {
    /// Translation x, m.
    pub x: f64,
    /// Translation y, m.
    pub y: f64,
    /// Rotation, rad, wrapped to (−π, π].
    pub theta: f64,
}

impl Default for Se2 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Se2 {
    /// The identity transform.
    pub const IDENTITY: Se2 = Se2 {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };

    /// A transform with its angle wrapped to (−π, π].
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Self {
            x,
            y,
            theta: wrap(theta),
        }
    }

    /// Whether all three components are finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// `R(θ)·p + t`.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (s, c) = self.theta.sin_cos();
        [c * p[0] - s * p[1] + self.x, s * p[0] + c * p[1] + self.y]
    }

    /// `self ∘ other`: apply `other` first.
    pub fn compose(&self, other: &Se2) -> Se2 {
        let [x, y] = self.apply([other.x, other.y]);
        Se2::new(x, y, self.theta + other.theta)
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Se2 {
        let (s, c) = self.theta.sin_cos();
        Se2::new(
            -(c * self.x + s * self.y),
            s * self.x - c * self.y,
            -self.theta,
        )
    }

    /// The constant body twist (vx, vy, ω) that, held for unit time, moves the identity to this
    /// transform (the SE(2) logarithm). Dividing by an interval gives the average body twist over
    /// it, which is what odometry reports; `(x/dt, y/dt)` would be wrong for turning motion.
    pub fn log(&self) -> [f64; 3] {
        let th = self.theta;
        // t = V(θ)·v with V = [[a, −b], [b, a]], a = sin θ/θ, b = (1 − cos θ)/θ.
        let (a, b) = if th.abs() < 1e-6 {
            // Taylor series: the closed form loses all digits as θ → 0.
            (1.0 - th * th / 6.0, th / 2.0 - th * th * th / 24.0)
        } else {
            (th.sin() / th, (1.0 - th.cos()) / th)
        };
        let det = a * a + b * b;
        [
            (a * self.x + b * self.y) / det,
            (-b * self.x + a * self.y) / det,
            th,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icp_se2_compose_inverse_is_identity() {
        let t = Se2::new(0.3, -0.2, 0.7);
        let i = t.compose(&t.inverse());
        assert!(i.x.abs() < 1e-15 && i.y.abs() < 1e-15 && i.theta.abs() < 1e-15);
    }

    #[test]
    fn icp_se2_log_of_an_arc_is_its_twist() {
        // Driving at 1 m/s while turning at 0.5 rad/s for 1 s ends on an arc of radius 2 m.
        let (v, w) = (1.0, 0.5f64);
        let t = Se2::new(v / w * w.sin(), v / w * (1.0 - w.cos()), w);
        let [vx, vy, om] = t.log();
        assert!((vx - v).abs() < 1e-12 && vy.abs() < 1e-12 && (om - w).abs() < 1e-15);
        let [vx, vy, om] = Se2::new(0.1, -0.2, 0.0).log();
        assert_eq!([vx, vy, om], [0.1, -0.2, 0.0]);
    }
}
