//! Measurements older than the filter's time: inside the lag window they are corrected at the
//! filter's time without prediction (`Late`), beyond it dropped (`TooOld`); the filter's time
//! only moves forward, and `estimate_at` never changes the filter.

mod estimation_support;

use estimation_support::{MS, S, assert_robot_state_sane, config};
use rt_core::estimation::robot_ekf::RobotInput;
use rt_core::estimation::{CameraEkf, EncoderSample, FuseOutcome, RobotEkf};

fn robot_at_one_second() -> RobotEkf {
    let cfg = config().estimation.robot_ekf;
    let mut ekf = RobotEkf::new(&cfg, [0.0, 0.0, 0.0]);
    for k in 1..=100 {
        assert_eq!(
            ekf.fuse_wheel_odometry(k * 10 * MS, [0.05, 0.01, 0.002]),
            FuseOutcome::Fused
        );
    }
    assert_eq!(ekf.filter_time_ns(), Some(S));
    ekf
}

const ICP_COV: [f64; 9] = [4e-4, 0.0, 0.0, 0.0, 4e-4, 0.0, 0.0, 0.0, 1e-4];

#[test]
fn late_icp_inside_the_window_is_corrected_at_the_filter_time_without_prediction() {
    let mut ekf = robot_at_one_second();
    let max_lag_ns = (config().estimation.robot_ekf.max_measurement_lag * 1e9) as u64;
    assert_eq!(max_lag_ns, 500 * MS);
    // The same measurement stamped at the filter's time predicts by zero: it is the correction
    // a late measurement must get.
    let mut reference = ekf.clone();
    let twist = [0.07, 0.0, 0.004];
    assert_eq!(
        reference.fuse_icp_odometry(S, twist, &ICP_COV),
        FuseOutcome::Fused
    );

    let before = ekf.state();
    assert_eq!(
        ekf.fuse_icp_odometry(S - 300 * MS, twist, &ICP_COV),
        FuseOutcome::Late
    );
    assert_ne!(ekf.state(), before);
    assert_eq!(ekf.state(), reference.state());
    // The filter's time stays; the next in-order measurement predicts from it.
    assert_eq!(ekf.filter_time_ns(), Some(S));
    assert_eq!(ekf.input_counters(RobotInput::IcpOdometry).late, 1);
    assert_eq!(ekf.counters().late, 1);
    assert_eq!(ekf.counters().fused, 100);
    // Exactly at the window's edge is still late.
    assert_eq!(
        ekf.fuse_icp_odometry(S - max_lag_ns, twist, &ICP_COV),
        FuseOutcome::Late
    );
    assert_robot_state_sane(&ekf);
}

#[test]
fn measurements_older_than_the_window_are_dropped() {
    let mut ekf = robot_at_one_second();
    let before = ekf.clone();
    let fix_cov = [0.01, 0.0, 0.0, 0.01];
    assert_eq!(
        ekf.fuse_loc_fix(S - 500 * MS - 1, [0.3, 0.1], &fix_cov),
        FuseOutcome::TooOld
    );
    assert_eq!(
        ekf.fuse_wheel_odometry(S - 600 * MS, [0.05, 0.0, 0.0]),
        FuseOutcome::TooOld
    );
    assert_eq!(ekf.state(), before.state());
    assert_eq!(ekf.filter_time_ns(), Some(S));
    assert_eq!(ekf.counters().too_old, 2);
    assert_eq!(ekf.input_counters(RobotInput::LocFix).too_old, 1);
    // A late fix inside the window does move the position towards it.
    assert_eq!(
        ekf.fuse_loc_fix(S - 200 * MS, [0.3, 0.1], &fix_cov),
        FuseOutcome::Late
    );
    assert!(ekf.state().0[0] > before.state().0[0]);
    assert_robot_state_sane(&ekf);
}

#[test]
fn estimate_at_predicts_a_copy_and_never_goes_back() {
    let ekf = robot_at_one_second();
    let before = ekf.clone();
    let now = ekf.estimate_at(S);
    let later = ekf.estimate_at(S + 500 * MS);
    // Predicted forward: stamp moves, x advances by about vx·0.5 s, uncertainty grows.
    assert_eq!(later.stamp_ns, S + 500 * MS);
    assert!((later.pose[0] - now.pose[0] - 0.05 * 0.5).abs() < 0.005);
    assert!(later.pose_cov[0] > now.pose_cov[0]);
    assert!(later.twist_cov[0] > now.twist_cov[0]);
    // Asking for an older instant returns the current estimate at the filter's time.
    let earlier = ekf.estimate_at(S - 200 * MS);
    assert_eq!(earlier, now);
    assert_eq!(earlier.stamp_ns, S);
    assert_eq!(ekf, before);
}

#[test]
fn before_any_measurement_the_estimate_is_the_initial_one() {
    let cfg = config().estimation.robot_ekf;
    let ekf = RobotEkf::new(&cfg, [1.0, 2.0, 4.0]);
    let e = ekf.estimate_at(7 * S);
    assert_eq!(e.stamp_ns, 7 * S);
    assert_eq!(&e.pose[..2], &[1.0, 2.0]);
    // θ wrapped into (−π, π].
    assert!((e.pose[2] - (4.0 - std::f64::consts::TAU)).abs() < 1e-12);
    assert_eq!(e.twist, [0.0; 3]);
    assert_eq!(e.pose_cov[0], cfg.initial_covariance);
    assert_eq!(ekf.filter_time_ns(), None);
    // The first measurement, whatever its stamp, starts the filter's time.
    let mut ekf = ekf;
    assert_eq!(ekf.fuse_wheel_odometry(3 * S, [0.0; 3]), FuseOutcome::Fused);
    assert_eq!(ekf.filter_time_ns(), Some(3 * S));
}

#[test]
fn camera_ekf_follows_the_same_lag_policy() {
    let cfg = config().estimation.camera_ekf;
    let mut ekf = CameraEkf::new(&cfg, 0.0);
    for k in 1..=100 {
        assert_eq!(
            ekf.fuse_differential_rate(k * 10 * MS, 0.2),
            FuseOutcome::Fused
        );
    }
    let sample = |stamp_ns| EncoderSample {
        stamp_ns,
        angle: 0.0,
        rate: 0.21,
        rate_var: 4e-3,
        angle_var: 3e-6,
    };
    let before = ekf.estimate_at(S);
    assert_eq!(ekf.fuse_encoder(&sample(S - 10 * MS)), FuseOutcome::Late);
    let after = ekf.estimate_at(S);
    assert_eq!(after.stamp_ns, S);
    assert!(after.rate > before.rate && after.rate_var < before.rate_var);
    assert_eq!(ekf.fuse_encoder(&sample(S - 501 * MS)), FuseOutcome::TooOld);
    assert_eq!(ekf.estimate_at(S), after);
    let c = ekf.counters();
    assert_eq!((c.fused, c.late, c.too_old), (100, 1, 1));
    // γ is the integral of the rate, which converged from rest to 0.2 rad/s during the second.
    assert!(after.angle > 0.1 && after.angle < 0.2, "{}", after.angle);
}
