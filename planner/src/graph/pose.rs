//! SE(2) poses: the pose graph's node states and relative measurements.

use model::angle::wrap;

/// A planar rigid transform: translation `(x, y)` in metres and heading `theta` in radians.
///
/// As a node state it is the robot's pose in the map frame; as an edge measurement it is the pose
/// of the edge's `to` node expressed in the frame of its `from` node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose2 {
    /// m
    pub x: f64,
    /// m
    pub y: f64,
    /// rad; kept in (-π, π] by the operations below
    pub theta: f64,
}

impl Pose2 {
    /// The identity transform.
    pub const IDENTITY: Pose2 = Pose2 {
        x: 0.0,
        y: 0.0,
        theta: 0.0,
    };

    /// A pose from its parts; the heading is wrapped.
    pub fn new(x: f64, y: f64, theta: f64) -> Self {
        Pose2 {
            x,
            y,
            theta: wrap(theta),
        }
    }

    /// Whether every component is finite (input validation).
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// `self ⊕ other`: `other` (expressed in `self`'s frame) carried into `self`'s parent frame.
    pub fn compose(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            self.theta + other.theta,
        )
    }

    /// The inverse transform.
    pub fn inverse(&self) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        Pose2::new(
            -(c * self.x + s * self.y),
            s * self.x - c * self.y,
            -self.theta,
        )
    }

    /// `self⁻¹ ⊕ other`: where `other` is, seen from `self` (what an edge `self → other` measures).
    pub fn between(&self, other: &Pose2) -> Pose2 {
        let (s, c) = self.theta.sin_cos();
        let dx = other.x - self.x;
        let dy = other.y - self.y;
        Pose2::new(c * dx + s * dy, -s * dx + c * dy, other.theta - self.theta)
    }

    /// Euclidean distance between the two positions (headings ignored).
    pub fn distance(&self, other: &Pose2) -> f64 {
        (other.x - self.x).hypot(other.y - self.y)
    }
}
