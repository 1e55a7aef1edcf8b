//! The planner's odometry frame: the control node's estimate with the planner's own loop-closure
//! fixes taken out, so that SLAM's odometry edges never contain the jump a `loc/fix` causes.
//!
//! A fix moves the robot EKF's position; `loc/fix` carries x, y only, but through the filter's
//! correlations it can turn the heading a little too (up to 0.05 rad measured, issue 16), which
//! this frame does not take out: it keeps the estimate's heading. For the
//! states that arrive within [`FIX_WINDOW_NS`] of a fix being sent, the position step between
//! consecutive states is replaced by the body twist integrated over the interval (midpoint rule),
//! and the difference is kept as an offset: the odometry-frame pose is the estimate minus the
//! accumulated offsets. Without fixes it is the estimate exactly. The covariance is treated the
//! same way: a fix shrinks the estimate's position covariance, which an odometry edge (the growth
//! between two keyframes) must not see, so within the window only the positive-semidefinite part
//! of each step's change is accumulated.

use nalgebra::Matrix3;
use publishers::msg::state::{SlamSource, State};

use crate::graph::Pose2;
use crate::slam::OdometrySample;
use crate::slam::odometry::with_eigenvalue_floor;

/// States this long after a fix was sent may contain its jump, ns (the control node fuses a fix
/// within one or two of its 10 ms ticks; ten ticks leave margin for a loaded real-time run).
pub const FIX_WINDOW_NS: u64 = 100_000_000;
/// States kept for looking up the pose at a sensor stamp (2.56 s at 100 Hz).
const HISTORY: usize = 256;

/// The pose of the base and camera at one instant, in both frames.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePose {
    pub stamp_ns: u64,
    /// The control node's estimate [x, y, θ] (its odometry frame, fixes included).
    pub estimate: [f64; 3],
    /// The same with the fixes taken out.
    pub odometry: [f64; 3],
    /// Camera joint angle γ, rad.
    pub camera_angle: f64,
    /// Camera pose covariance as SLAM uses it (merged or robot, by the state's source).
    pub covariance: [f64; 9],
    /// The state's [`State::fixes`]: which frame `estimate` is in.
    pub fixes: u32,
}

impl FramePose {
    /// The camera pose in the odometry frame with its covariance.
    pub fn sample(&self) -> OdometrySample {
        let [x, y, theta] = self.odometry;
        OdometrySample {
            camera: Pose2::new(x, y, model::angle::wrap(theta + self.camera_angle)),
            covariance: self.covariance,
        }
    }

    /// The base pose in the odometry frame.
    pub fn base(&self) -> Pose2 {
        Pose2::new(self.odometry[0], self.odometry[1], self.odometry[2])
    }
}

/// The fix-free odometry frame, fed with every accepted `state`.
#[derive(Debug, Clone)]
pub struct OdometryFrame {
    history: Vec<FramePose>,
    /// Index of the newest entry in `history` (a ring once full).
    newest: usize,
    last_twist: [f64; 3],
    offset: [f64; 2],
    /// The estimate's covariance at the last state, as published.
    last_covariance: Option<Matrix3<f64>>,
    /// The covariance with the fixes' shrinking taken out.
    covariance: Matrix3<f64>,
    fix_sent_ns: Option<u64>,
}

impl Default for OdometryFrame {
    fn default() -> Self {
        Self::new()
    }
}

impl OdometryFrame {
    pub fn new() -> Self {
        Self {
            history: Vec::with_capacity(HISTORY),
            newest: 0,
            last_twist: [0.0; 3],
            offset: [0.0; 2],
            last_covariance: None,
            covariance: Matrix3::zeros(),
            fix_sent_ns: None,
        }
    }

    /// The planner sent a `loc/fix` at `now_ns`.
    pub fn fix_sent(&mut self, now_ns: u64) {
        self.fix_sent_ns = Some(now_ns);
    }

    /// Takes a state (already validated, stamps increasing). An unknown `slam_source` is ignored.
    pub fn push(&mut self, state: &State) {
        let covariance = match SlamSource::from_wire(state.slam_source) {
            Some(SlamSource::Merged) => state.merged_pose_cov,
            Some(SlamSource::RobotWithExactCamera) => state.robot_pose_cov,
            None => return,
        };
        let estimate = state.robot_pose;
        let in_fix_window = self.fix_sent_ns.is_some_and(|sent| {
            state.header.stamp_ns >= sent
                && state.header.stamp_ns <= sent.saturating_add(FIX_WINDOW_NS)
        });
        let published = Matrix3::from_row_slice(&covariance);
        match self.last_covariance {
            None => self.covariance = published,
            Some(last) if in_fix_window => {
                self.covariance += with_eigenvalue_floor(&(published - last), &[0.0; 3]);
            }
            Some(last) => self.covariance += published - last,
        }
        self.last_covariance = Some(published);
        if let Some(prev) = self.latest()
            && in_fix_window
        {
            let dt = (state.header.stamp_ns - prev.stamp_ns) as f64 * 1e-9;
            let heading =
                prev.estimate[2] + 0.5 * model::angle::wrap(estimate[2] - prev.estimate[2]);
            let (s, c) = heading.sin_cos();
            let v = [
                0.5 * (self.last_twist[0] + state.robot_twist[0]),
                0.5 * (self.last_twist[1] + state.robot_twist[1]),
            ];
            let moved = [(c * v[0] - s * v[1]) * dt, (s * v[0] + c * v[1]) * dt];
            let stepped = [
                estimate[0] - prev.estimate[0],
                estimate[1] - prev.estimate[1],
            ];
            self.offset[0] += stepped[0] - moved[0];
            self.offset[1] += stepped[1] - moved[1];
        }
        self.last_twist = state.robot_twist;
        let pose = FramePose {
            stamp_ns: state.header.stamp_ns,
            estimate,
            odometry: [
                estimate[0] - self.offset[0],
                estimate[1] - self.offset[1],
                estimate[2],
            ],
            camera_angle: state.camera_angle,
            covariance: row_major(&self.covariance),
            fixes: state.fixes,
        };
        if self.history.len() < HISTORY {
            self.history.push(pose);
            self.newest = self.history.len() - 1;
        } else {
            self.newest = (self.newest + 1) % HISTORY;
            self.history[self.newest] = pose;
        }
    }

    /// The newest pose.
    pub fn latest(&self) -> Option<FramePose> {
        self.history.get(self.newest).copied()
    }

    /// The pose at `stamp_ns`, interpolated between the two states around it (angles along the
    /// shorter arc); the newest one for a later stamp, `None` for a stamp older than the history.
    pub fn at(&self, stamp_ns: u64) -> Option<FramePose> {
        let n = self.history.len();
        let latest = self.latest()?;
        if stamp_ns >= latest.stamp_ns {
            return Some(latest);
        }
        // Walk back from the newest entry: the ring is in stamp order.
        let mut later = latest;
        for k in 1..n {
            let earlier = self.history[(self.newest + n - k) % n];
            if earlier.stamp_ns <= stamp_ns {
                return Some(interpolate(&earlier, &later, stamp_ns));
            }
            later = earlier;
        }
        None
    }
}

fn row_major(m: &Matrix3<f64>) -> [f64; 9] {
    let mut out = [0.0; 9];
    for (i, v) in out.iter_mut().enumerate() {
        *v = m[(i / 3, i % 3)];
    }
    out
}

fn interpolate(a: &FramePose, b: &FramePose, stamp_ns: u64) -> FramePose {
    let span = b.stamp_ns.saturating_sub(a.stamp_ns);
    if span == 0 {
        return *b;
    }
    let f = (stamp_ns - a.stamp_ns) as f64 / span as f64;
    let lerp = |p: f64, q: f64| p + f * (q - p);
    let turn = |p: f64, q: f64| model::angle::wrap(p + f * model::angle::wrap(q - p));
    let pose = |p: &[f64; 3], q: &[f64; 3]| [lerp(p[0], q[0]), lerp(p[1], q[1]), turn(p[2], q[2])];
    // The covariance of the nearer state: interpolating covariances is not meaningful.
    let covariance = if f < 0.5 { a.covariance } else { b.covariance };
    FramePose {
        stamp_ns,
        estimate: pose(&a.estimate, &b.estimate),
        odometry: pose(&a.odometry, &b.odometry),
        // γ is wrapped to (−π, π] like the yaws: between two states on either side of ±π a
        // straight lerp swung the keyframe's heading by f·2π (two keyframes 107° and 109° off in
        // a 600 s run, with their rays drawn rotated into the map; issue 17).
        camera_angle: turn(a.camera_angle, b.camera_angle),
        covariance,
        fixes: b.fixes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(t_ms: u64, pose: [f64; 3], twist: [f64; 3], gamma: f64) -> State {
        let mut s: State = bytemuck::Zeroable::zeroed();
        s.header.stamp_ns = t_ms * 1_000_000;
        s.robot_pose = pose;
        s.robot_twist = twist;
        s.camera_angle = gamma;
        s.slam_source = SlamSource::Merged as u32;
        s.merged_pose_cov = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4];
        s
    }

    #[test]
    fn without_fixes_the_odometry_frame_is_the_estimate() {
        let mut f = OdometryFrame::new();
        for k in 0..50u64 {
            let x = 0.01 * k as f64;
            f.push(&state(10 * k, [x, 0.5, 0.3], [1.0, 0.0, 0.0], 0.2));
        }
        let p = f.latest().unwrap();
        assert_eq!(p.odometry, p.estimate);
        assert_eq!(p.sample().camera.theta, 0.5);
    }

    #[test]
    fn a_fix_jump_is_taken_out_and_the_motion_kept() {
        let mut f = OdometryFrame::new();
        // Moving along x at 1 m/s, heading 0, 10 ms states.
        for k in 0..10u64 {
            f.push(&state(
                10 * k,
                [0.01 * k as f64, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                0.0,
            ));
        }
        f.fix_sent(95_000_000);
        // The EKF jumps by (+0.3, −0.2) at t = 100 ms, then carries on from there.
        for k in 10..30u64 {
            let x = 0.01 * k as f64 + 0.3;
            f.push(&state(10 * k, [x, -0.2, 0.0], [1.0, 0.0, 0.0], 0.0));
        }
        let p = f.latest().unwrap();
        assert!((p.odometry[0] - 0.29).abs() < 1e-12, "{:?}", p.odometry);
        assert!(p.odometry[1].abs() < 1e-12, "{:?}", p.odometry);
        assert_eq!(p.estimate[0], 0.29 + 0.3);
    }

    #[test]
    fn a_fix_shrinking_the_covariance_is_taken_out_of_it() {
        let mut f = OdometryFrame::new();
        let with_variance = |t_ms: u64, v: f64| {
            let mut s = state(t_ms, [0.0; 3], [0.0; 3], 0.0);
            s.merged_pose_cov = [v, 0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, 1e-4];
            s
        };
        f.push(&with_variance(0, 0.01));
        f.push(&with_variance(10, 0.02));
        f.fix_sent(15_000_000);
        // The fix takes the variance down to 0.0025, then it grows again by 0.001 per state.
        f.push(&with_variance(20, 0.0025));
        f.push(&with_variance(30, 0.0035));
        let c = f.latest().unwrap().covariance;
        assert!((c[0] - 0.021).abs() < 1e-12, "{c:?}");
        assert!((c[8] - 1e-4).abs() < 1e-15);
        // Without a fix the published covariance is passed through, shrinking or not.
        let mut g = OdometryFrame::new();
        g.push(&with_variance(0, 0.01));
        g.push(&with_variance(10, 0.005));
        assert!((g.latest().unwrap().covariance[0] - 0.005).abs() < 1e-15);
    }

    #[test]
    fn poses_between_states_are_interpolated_and_old_ones_are_unknown() {
        let mut f = OdometryFrame::new();
        f.push(&state(0, [0.0, 0.0, 3.1], [0.0; 3], 0.0));
        f.push(&state(10, [1.0, 2.0, -3.1], [0.0; 3], 0.4));
        let p = f.at(5_000_000).unwrap();
        assert!((p.odometry[0] - 0.5).abs() < 1e-12);
        assert!((p.camera_angle - 0.2).abs() < 1e-12);
        // Through ±π, not through 0.
        assert!(p.odometry[2].abs() > 3.1, "{}", p.odometry[2]);
        // So is the camera angle, which is wrapped as the yaws are.
        let mut c = OdometryFrame::new();
        c.push(&state(0, [0.0; 3], [0.0; 3], 3.13));
        c.push(&state(10, [0.0; 3], [0.0; 3], -3.13));
        let g = c.at(3_000_000).unwrap().camera_angle;
        let expected = model::angle::wrap(3.13 + 0.3 * (std::f64::consts::TAU - 6.26));
        assert!((g - expected).abs() < 1e-12, "{g}, expected {expected}");
        for k in 2..(HISTORY as u64 + 10) {
            f.push(&state(10 * k, [0.0; 3], [0.0; 3], 0.0));
        }
        assert!(f.at(5_000_000).is_none());
        assert_eq!(
            f.at(u64::MAX).unwrap().stamp_ns,
            f.latest().unwrap().stamp_ns
        );
    }
}
