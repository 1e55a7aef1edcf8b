//! The `state` message: the robot estimate, the camera estimate and the merged x_sum (paper
//! §III-B, reference §4.4).
//!
//! x_sum = [x, y, wrap(θ + γ)], the camera's pose in the odometry frame. Its covariance is the
//! robot's pose covariance with the yaw variance replaced by var θ + var γ; the x/y–yaw cross
//! terms stay the robot's cov(x, θ), which is cov(x, θ + γ) exactly when the two filters are
//! independent (they share no input but the base gyro, which the camera EKF sees only through
//! the differential IMU; the reference makes the same assumption). The merged twist
//! [vx, vy, ω + γ̇] gets the yaw-rate variance summed likewise.

use publishers::msg::state::{SlamSource, State};

use super::camera_ekf::CameraEstimate;
use super::robot_ekf::RobotEstimate;
use model::angle::wrap;

/// Index of the yaw entry in a row-major 3×3 covariance.
const YAW_YAW: usize = 8;

/// The `state` message for `robot` and `camera`, with `source` telling SLAM which estimate to
/// use. The header and `fixes` are left zero: the node sets them.
pub fn state_message(robot: &RobotEstimate, camera: &CameraEstimate, source: SlamSource) -> State {
    let [x, y, theta] = robot.pose;
    let [vx, vy, omega] = robot.twist;
    let mut merged_pose_cov = robot.pose_cov;
    merged_pose_cov[YAW_YAW] += camera.angle_var;
    let mut merged_twist_cov = robot.twist_cov;
    merged_twist_cov[YAW_YAW] += camera.rate_var;
    State {
        header: Default::default(),
        robot_pose: [x, y, wrap(theta)],
        robot_pose_cov: robot.pose_cov,
        robot_twist: robot.twist,
        robot_twist_cov: robot.twist_cov,
        camera_angle: wrap(camera.angle),
        camera_angle_var: camera.angle_var,
        camera_rate: camera.rate,
        camera_rate_var: camera.rate_var,
        merged_pose: [x, y, wrap(theta + camera.angle)],
        merged_pose_cov,
        merged_twist: [vx, vy, omega + camera.rate],
        merged_twist_cov,
        slam_source: source as u32,
        fixes: 0,
    }
}

#[cfg(test)]
mod tests {
    use std::f64::consts::PI;

    use publishers::Message;

    use super::*;

    fn robot() -> RobotEstimate {
        RobotEstimate {
            stamp_ns: 5,
            pose: [1.0, 2.0, 3.0],
            pose_cov: [0.1, 0.01, 0.02, 0.01, 0.2, 0.03, 0.02, 0.03, 0.3],
            twist: [0.5, -0.1, 0.4],
            twist_cov: [0.01, 0.0, 0.001, 0.0, 0.01, 0.0, 0.001, 0.0, 0.02],
            accel: [0.0; 2],
            accel_cov: [0.0; 4],
        }
    }

    fn camera() -> CameraEstimate {
        CameraEstimate {
            stamp_ns: 5,
            angle: 7.0,
            angle_var: 0.05,
            rate: -0.3,
            rate_var: 0.004,
            angle_rate_cov: 0.0,
        }
    }

    #[test]
    fn merged_yaw_variance_is_the_exact_sum_and_the_message_validates() {
        let (r, c) = (robot(), camera());
        for source in [SlamSource::Merged, SlamSource::RobotWithExactCamera] {
            let s = state_message(&r, &c, source);
            s.validate().unwrap();
            assert_eq!(s.slam_source, source as u32);
            assert_eq!(s.merged_pose_cov[8], r.pose_cov[8] + c.angle_var);
            assert_eq!(s.merged_twist_cov[8], r.twist_cov[8] + c.rate_var);
            // Everything else is the robot's.
            for i in 0..8 {
                assert_eq!(s.merged_pose_cov[i], r.pose_cov[i]);
                assert_eq!(s.merged_twist_cov[i], r.twist_cov[i]);
            }
            assert_eq!(s.robot_pose_cov, r.pose_cov);
            assert_eq!(s.camera_angle_var, c.angle_var);
            assert_eq!(s.camera_rate_var, c.rate_var);
            // θ + γ = 10 rad wraps to 10 − 4π; γ = 7 to 7 − 2π.
            assert!((s.merged_pose[2] - (10.0 - 4.0 * PI)).abs() < 1e-12);
            assert!((s.camera_angle - (7.0 - 2.0 * PI)).abs() < 1e-12);
            assert_eq!(&s.merged_pose[..2], &[1.0, 2.0]);
            assert_eq!(s.merged_twist, [0.5, -0.1, 0.4 + -0.3]);
            assert_eq!(s.header, Default::default());
        }
    }
}
