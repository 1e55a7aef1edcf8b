//! When a new keyframe (graph node) is made: at most at the detection rate, and only when the
//! **camera** moved more than the linear update or turned more than the angular update since the
//! last keyframe (slam-and-metrics §2.1, iRotate's patch: a camera turning on a still base makes
//! nodes too).

use model::angle::wrap;

use crate::graph::Pose2;

/// The keyframe rule's parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyframeRule {
    /// Shortest time between keyframes, ns (`Rtabmap/DetectionRate` 2 Hz in iRotate → 0.5 s).
    pub min_period_ns: u64,
    /// Camera translation that makes a keyframe, m (`RGBD/LinearUpdate` 0.1).
    pub linear_update: f64,
    /// Camera rotation that makes a keyframe, rad (`RGBD/AngularUpdate` 0.1).
    pub angular_update: f64,
}

impl Default for KeyframeRule {
    fn default() -> Self {
        Self {
            min_period_ns: 500_000_000,
            linear_update: 0.1,
            angular_update: 0.1,
        }
    }
}

/// Decides, message by message, whether the camera pose makes a keyframe.
#[derive(Debug, Clone)]
pub struct KeyframeSelector {
    rule: KeyframeRule,
    last: Option<(u64, Pose2)>,
}

impl KeyframeSelector {
    pub fn new(rule: KeyframeRule) -> Self {
        Self { rule, last: None }
    }

    /// Whether the camera pose `camera` (world x, y and camera heading θ + γ) at `stamp_ns` makes a
    /// keyframe; if so it becomes the reference for the next decision. The first offer always
    /// does. A stamp going backwards never does.
    pub fn offer(&mut self, stamp_ns: u64, camera: Pose2) -> bool {
        let make = match self.last {
            None => true,
            Some((t, p)) => {
                stamp_ns >= t.saturating_add(self.rule.min_period_ns)
                    && ((camera.x - p.x).hypot(camera.y - p.y) > self.rule.linear_update
                        || wrap(camera.theta - p.theta).abs() > self.rule.angular_update)
            }
        };
        if make && camera.is_finite() {
            self.last = Some((stamp_ns, camera));
            return true;
        }
        false
    }

    /// The last keyframe's stamp and camera pose.
    pub fn last(&self) -> Option<(u64, Pose2)> {
        self.last
    }
}
