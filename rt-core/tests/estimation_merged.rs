//! The `state` message from running filters: x_sum's yaw variance is exactly the sum of the
//! robot's and the camera's, its rate variance likewise, and the message validates in both
//! SLAM modes even after the camera has turned several times round.

mod estimation_support;

use estimation_support::{MS, config};
use publishers::Message;
use publishers::msg::state::SlamSource;
use rt_core::estimation::merged::state_message;
use rt_core::estimation::{CameraEkf, FuseOutcome, RobotEkf};

#[test]
fn merged_estimate_from_running_filters_sums_yaw_variances_exactly_and_validates() {
    let est = config().estimation;
    let mut robot = RobotEkf::new(&est.robot_ekf, [1.0, -2.0, 3.0]);
    let mut camera = CameraEkf::new(&est.camera_ekf, 0.0);
    // The camera spins at ≈ 1 rad/s for 20 s (over three turns); the rate ramps up so the filter,
    // starting at rest, follows it.
    for k in 1..=2000u64 {
        let t = k * 10 * MS;
        let rate = (k as f64 / 200.0).min(1.0);
        assert_eq!(camera.fuse_differential_rate(t, rate), FuseOutcome::Fused);
        assert_eq!(
            robot.fuse_wheel_odometry(t, [0.05, 0.0, 0.01]),
            FuseOutcome::Fused
        );
    }
    let now = 20_005 * MS;
    let (r, c) = (robot.estimate_at(now), camera.estimate_at(now));
    assert!(c.angle > 3.0 * std::f64::consts::TAU, "{}", c.angle);
    for source in [SlamSource::Merged, SlamSource::RobotWithExactCamera] {
        let s = state_message(&r, &c, source);
        s.validate().unwrap();
        assert_eq!(s.slam_source, source as u32);
        assert_eq!(s.merged_pose_cov[8], r.pose_cov[8] + c.angle_var);
        assert_eq!(s.merged_twist_cov[8], r.twist_cov[8] + c.rate_var);
        assert_eq!(&s.merged_pose_cov[..8], &r.pose_cov[..8]);
        assert_eq!(s.robot_pose_cov, r.pose_cov);
        assert_eq!(s.robot_twist, r.twist);
        let yaw = model::angle::wrap(r.pose[2] + c.angle);
        assert_eq!(s.merged_pose, [r.pose[0], r.pose[1], yaw]);
        assert_eq!(s.merged_twist[2], r.twist[2] + c.rate);
        assert_eq!(s.camera_angle, model::angle::wrap(c.angle));
        assert!(c.angle_var > 0.0 && c.rate_var > 0.0);
    }
}
