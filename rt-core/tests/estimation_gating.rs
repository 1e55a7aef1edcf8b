//! The Mahalanobis gate of both EKFs: an injected 10σ outlier is rejected without touching the
//! filter and counted; a 1σ measurement is fused.

mod estimation_support;

use estimation_support::{MS, S, config};
use nalgebra::{Matrix3, Vector3};
use rt_core::estimation::camera_ekf::CameraInput;
use rt_core::estimation::robot_ekf::RobotInput;
use rt_core::estimation::{CameraEkf, EncoderSample, FuseOutcome, RobotEkf};

/// A robot EKF that has been fusing wheel odometry and the base IMU for a second while moving
/// slowly (the filter starts at rest with a 1e-9 covariance, so a faster start would be gated).
fn warmed_up_robot() -> RobotEkf {
    // The default leaves wheel odometry ungated (as the reference); gate it at 5σ here.
    let mut cfg = config().estimation.robot_ekf;
    cfg.wheel_odom.mahalanobis_threshold = 5.0;
    let mut ekf = RobotEkf::new(&cfg, [0.5, 0.2, 0.1]);
    for k in 1..=100 {
        let t = k * 10 * MS;
        assert_eq!(
            ekf.fuse_wheel_odometry(t, [0.05, 0.0, 0.002]),
            FuseOutcome::Fused
        );
        assert_eq!(ekf.fuse_imu_base(t, 0.002, [0.0, 0.0]), FuseOutcome::Fused);
    }
    ekf
}

/// A wheel-odometry measurement at `stamp` that lies `sigmas` Mahalanobis units from the
/// prediction, along a direction that mixes all three components.
fn wheel_measurement(ekf: &RobotEkf, stamp: u64, sigmas: f64) -> [f64; 3] {
    let cfg = config().estimation.robot_ekf;
    let predicted = ekf.estimate_at(stamp);
    let s = Matrix3::from_row_slice(&predicted.twist_cov)
        + Matrix3::from_diagonal_element(cfg.wheel_odom_variance);
    let l = s.cholesky().unwrap().l();
    let direction = Vector3::new(0.6, -0.64, 0.48); // unit length
    let nu = l * direction * sigmas;
    let t = predicted.twist;
    [t[0] + nu.x, t[1] + nu.y, t[2] + nu.z]
}

#[test]
fn robot_ekf_rejects_a_10_sigma_wheel_outlier_and_accepts_a_1_sigma_one() {
    let mut ekf = warmed_up_robot();
    let before = ekf.clone();
    let stamp = S + 10 * MS;
    let gated_before = ekf.input_counters(RobotInput::WheelOdometry).gated;

    let outlier = wheel_measurement(&ekf, stamp, 10.0);
    assert_eq!(ekf.fuse_wheel_odometry(stamp, outlier), FuseOutcome::Gated);
    // Nothing changed: state, covariance, time; only the counter moved.
    assert_eq!(ekf.state(), before.state());
    assert_eq!(ekf.filter_time_ns(), before.filter_time_ns());
    assert_eq!(
        ekf.input_counters(RobotInput::WheelOdometry).gated,
        gated_before + 1
    );
    assert_eq!(ekf.counters().gated, before.counters().gated + 1);
    assert_eq!(ekf.counters().fused, before.counters().fused);

    // Just inside the 5σ gate is still fused; 1σ certainly.
    let inside = wheel_measurement(&ekf, stamp, 4.99);
    assert_eq!(
        ekf.clone().fuse_wheel_odometry(stamp, inside),
        FuseOutcome::Fused
    );
    let one = wheel_measurement(&ekf, stamp, 1.0);
    assert_eq!(ekf.fuse_wheel_odometry(stamp, one), FuseOutcome::Fused);
    assert_ne!(ekf.state(), before.state());
    assert_eq!(ekf.filter_time_ns(), Some(stamp));
    assert_eq!(ekf.counters().fused, before.counters().fused + 1);
}

#[test]
fn robot_ekf_gates_loop_closure_fixes_at_their_own_threshold() {
    // loc_fix's gate is 10σ: a 12σ fix is rejected, a 1σ one moves the position.
    let mut ekf = warmed_up_robot();
    let stamp = S + 5 * MS;
    let e = ekf.estimate_at(stamp);
    let cov = [0.01, 0.0, 0.0, 0.01];
    let sigma_x = (e.pose_cov[0] + cov[0]).sqrt();
    let before = ekf.clone();
    let far = [e.pose[0] + 12.0 * sigma_x, e.pose[1]];
    assert_eq!(ekf.fuse_loc_fix(stamp, far, &cov), FuseOutcome::Gated);
    assert_eq!(ekf.state(), before.state());
    assert_eq!(ekf.input_counters(RobotInput::LocFix).gated, 1);
    let near = [e.pose[0] + sigma_x, e.pose[1]];
    assert_eq!(ekf.fuse_loc_fix(stamp, near, &cov), FuseOutcome::Fused);
    assert!(ekf.state().0[0] > e.pose[0]);
}

#[test]
fn icp_odometry_is_gated_with_its_full_covariance() {
    // With a 0.99 vx–vy correlation, an innovation along (1, −1, 0) is far less likely than
    // with the same variances uncorrelated: the gate must use the off-diagonal terms.
    let mut ekf = warmed_up_robot();
    let stamp = S + 5 * MS;
    let e = ekf.estimate_at(stamp);
    let p = Matrix3::from_row_slice(&e.twist_cov);
    let correlated = Matrix3::new(0.01, 0.0099, 0.0, 0.0099, 0.01, 0.0, 0.0, 0.0, 0.01);
    let uncorrelated = Matrix3::from_diagonal_element(0.01);
    let dir = Vector3::new(1.0, -1.0, 0.0);
    let distance = |r: Matrix3<f64>| {
        let s = p + r;
        (dir.transpose() * s.try_inverse().unwrap() * dir)[0].sqrt()
    };
    // 2σ without the correlation …
    let nu = dir / distance(uncorrelated) * 2.0;
    // … is beyond the 5σ gate with it.
    let d_correlated = 2.0 * distance(correlated) / distance(uncorrelated);
    assert!(d_correlated > 5.5, "{d_correlated}");
    let z = [e.twist[0] + nu.x, e.twist[1] + nu.y, e.twist[2]];
    let row = |r: Matrix3<f64>| -> [f64; 9] { r.transpose().as_slice().try_into().unwrap() };
    let mut with_correlation = ekf.clone();
    assert_eq!(
        with_correlation.fuse_icp_odometry(stamp, z, &row(correlated)),
        FuseOutcome::Gated
    );
    assert_eq!(
        ekf.fuse_icp_odometry(stamp, z, &row(uncorrelated)),
        FuseOutcome::Fused
    );
}

#[test]
fn camera_ekf_rejects_a_10_sigma_encoder_outlier_and_accepts_a_1_sigma_one() {
    // The default leaves the encoder ungated (as the reference); gate it at 5σ here.
    let mut cfg = config().estimation.camera_ekf;
    cfg.encoder.mahalanobis_threshold = 5.0;
    let mut ekf = CameraEkf::new(&cfg, 0.0);
    for k in 1..=100 {
        assert_eq!(
            ekf.fuse_differential_rate(k * 10 * MS, 0.3),
            FuseOutcome::Fused
        );
    }
    let stamp = S + 10 * MS;
    let e = ekf.estimate_at(stamp);
    let rate_var = 4e-3;
    let sigma = (e.rate_var + rate_var + cfg.encoder_variance).sqrt();
    let sample = |sigmas: f64| EncoderSample {
        stamp_ns: stamp,
        angle: e.angle,
        rate: e.rate + sigmas * sigma,
        rate_var,
        angle_var: 3e-6,
    };
    let before = ekf.clone();
    assert_eq!(ekf.fuse_encoder(&sample(10.0)), FuseOutcome::Gated);
    assert_eq!(ekf.estimate_at(stamp), before.estimate_at(stamp));
    assert_eq!(ekf.filter_time_ns(), before.filter_time_ns());
    assert_eq!(ekf.input_counters(CameraInput::Encoder).gated, 1);
    assert_eq!(ekf.fuse_encoder(&sample(-1.0)), FuseOutcome::Fused);
    assert!(ekf.estimate_at(stamp).rate < e.rate);
    assert_eq!(ekf.counters().gated, 1);
    assert_eq!(ekf.counters().fused, 101);
}
