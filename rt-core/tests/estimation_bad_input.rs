//! Malformed input never reaches a filter state: non-finite values, negative, non-finite,
//! asymmetric or indefinite covariances, and IMU streams that never line up are rejected and
//! counted, and the states stay finite with symmetric PSD covariances.

mod estimation_support;

use estimation_support::{MS, S, assert_covariance_sane, assert_robot_state_sane, config, imu};
use rt_core::estimation::camera_ekf::CameraInput;
use rt_core::estimation::robot_ekf::RobotInput;
use rt_core::estimation::{CameraEkf, DifferentialImu, EncoderSample, FuseOutcome, RobotEkf};

const NAN: f64 = f64::NAN;
const INF: f64 = f64::INFINITY;

fn moving_robot() -> RobotEkf {
    let cfg = config().estimation.robot_ekf;
    let mut ekf = RobotEkf::new(&cfg, [0.0, 0.0, 0.0]);
    for k in 1..=50 {
        assert_eq!(
            ekf.fuse_wheel_odometry(k * 10 * MS, [0.05, 0.0, 0.002]),
            FuseOutcome::Fused
        );
    }
    ekf
}

#[test]
fn non_finite_values_are_invalid_and_change_nothing() {
    let mut ekf = moving_robot();
    let before = ekf.clone();
    let t = S;
    let ok_cov = [1e-3, 0.0, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 1e-3];
    let outcomes = [
        ekf.fuse_wheel_odometry(t, [NAN, 0.0, 0.0]),
        ekf.fuse_wheel_odometry(t, [0.0, INF, 0.0]),
        ekf.fuse_icp_odometry(t, [0.0, 0.0, -INF], &ok_cov),
        ekf.fuse_imu_base(t, NAN, [0.0, 0.0]),
        ekf.fuse_imu_base(t, 0.0, [INF, 0.0]),
        ekf.fuse_imu_camera(t, [0.0, NAN]),
        ekf.fuse_loc_fix(t, [NAN, 0.0], &[0.01, 0.0, 0.0, 0.01]),
        // Finite but absurd: the squared distance overflows.
        ekf.fuse_wheel_odometry(t, [1e300, 0.0, 0.0]),
    ];
    assert!(
        outcomes.iter().all(|&o| o == FuseOutcome::Invalid),
        "{outcomes:?}"
    );
    assert_eq!(ekf.state(), before.state());
    assert_eq!(ekf.filter_time_ns(), before.filter_time_ns());
    assert_eq!(ekf.counters().invalid, 8);
    assert_eq!(ekf.input_counters(RobotInput::WheelOdometry).invalid, 3);
    assert_eq!(ekf.input_counters(RobotInput::ImuBase).invalid, 2);
    assert_robot_state_sane(&ekf);
}

#[test]
fn bad_icp_and_loc_fix_covariances_are_invalid() {
    let mut ekf = moving_robot();
    let before = ekf.clone();
    let t = S;
    let icp = [
        // Negative variance.
        [-1e-3, 0.0, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 1e-3],
        // NaN variance, NaN and infinite correlations.
        [1e-3, 0.0, 0.0, 0.0, NAN, 0.0, 0.0, 0.0, 1e-3],
        [1e-3, NAN, 0.0, NAN, 1e-3, 0.0, 0.0, 0.0, 1e-3],
        [1e-3, 0.0, INF, 0.0, 1e-3, 0.0, INF, 0.0, 1e-3],
        // Asymmetric.
        [1e-3, 5e-4, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 1e-3],
        // Symmetric with positive variances, but not a covariance (correlation > 1).
        [1e-3, 2e-3, 0.0, 2e-3, 1e-3, 0.0, 0.0, 0.0, 1e-3],
    ];
    for cov in &icp {
        assert_eq!(
            ekf.fuse_icp_odometry(t, [0.05, 0.0, 0.002], cov),
            FuseOutcome::Invalid,
            "{cov:?}"
        );
    }
    let fixes = [
        [-0.01, 0.0, 0.0, 0.01],
        [0.01, 0.0, 0.0, NAN],
        [0.01, 0.02, 0.02, 0.01],
        [INF, 0.0, 0.0, 0.01],
    ];
    for cov in &fixes {
        assert_eq!(
            ekf.fuse_loc_fix(t, [0.0, 0.0], cov),
            FuseOutcome::Invalid,
            "{cov:?}"
        );
    }
    assert_eq!(ekf.state(), before.state());
    assert_eq!(ekf.input_counters(RobotInput::IcpOdometry).invalid, 6);
    assert_eq!(ekf.input_counters(RobotInput::LocFix).invalid, 4);
    // A zero covariance is floored to 1e-9, not rejected: the filter then trusts the fix.
    assert_eq!(
        ekf.fuse_loc_fix(t, [0.02, 0.0], &[0.0; 4]),
        FuseOutcome::Fused
    );
    let (mean, cov) = ekf.state();
    assert!((mean[0] - 0.02).abs() < 1e-6 && cov[0] < 2e-9);
    assert_robot_state_sane(&ekf);
}

#[test]
fn camera_ekf_rejects_bad_encoder_samples_and_rates() {
    let cfg = config().estimation.camera_ekf;
    let mut ekf = CameraEkf::new(&cfg, 0.0);
    assert_eq!(ekf.fuse_differential_rate(10 * MS, 0.0), FuseOutcome::Fused);
    let before = ekf.estimate_at(10 * MS);
    let good = EncoderSample {
        stamp_ns: 20 * MS,
        angle: 0.0,
        rate: 0.01,
        rate_var: 4e-3,
        angle_var: 3e-6,
    };
    let bad = [
        EncoderSample { rate: NAN, ..good },
        EncoderSample { rate: INF, ..good },
        EncoderSample { rate: -INF, ..good },
        EncoderSample {
            rate: f64::MAX,
            ..good
        },
    ];
    for sample in &bad {
        assert_eq!(ekf.fuse_encoder(sample), FuseOutcome::Invalid, "{sample:?}");
    }
    // The angle is not fused by default, and the rate's quantisation variance never is (the
    // rate is fused at `encoder_variance`), so whatever they hold is ignored.
    let odd_angle = EncoderSample {
        angle: NAN,
        angle_var: -1.0,
        rate_var: NAN,
        ..good
    };
    assert_eq!(ekf.fuse_encoder(&odd_angle), FuseOutcome::Fused);
    assert_eq!(
        ekf.fuse_differential_rate(30 * MS, NAN),
        FuseOutcome::Invalid
    );
    assert_eq!(
        ekf.fuse_differential_rate(30 * MS, -INF),
        FuseOutcome::Invalid
    );
    assert_eq!(ekf.input_counters(CameraInput::Encoder).invalid, 4);
    assert_eq!(ekf.input_counters(CameraInput::DifferentialImu).invalid, 2);
    let e = ekf.estimate_at(S);
    for v in [e.angle, e.angle_var, e.rate, e.rate_var, e.angle_rate_cov] {
        assert!(v.is_finite());
    }
    assert_covariance_sane::<2>(&[e.angle_var, e.angle_rate_cov, e.angle_rate_cov, e.rate_var]);
    assert!(e.rate_var > 0.0 && e.angle_var >= before.angle_var);
}

#[test]
fn imu_streams_that_never_line_up_give_no_pairs_and_count_every_sample() {
    // 150 Hz, the camera 10 ms behind: its samples sit 3.3 ms from the nearest base sample, beyond
    // the 2 ms tolerance.
    let cfg = config().estimation.camera_ekf;
    let mut pairing = DifferentialImu::from_config(&cfg);
    let n = 300;
    for k in 0..n {
        let t = k * S / 150;
        pairing.push_base(&imu(t, 0.1, [0.0; 2]));
        pairing.push_camera(&imu(t + 10 * MS, 0.4, [0.0; 2]));
        assert_eq!(pairing.pop_pair(), None);
    }
    pairing.flush();
    assert_eq!(pairing.pop_pair(), None);
    assert_eq!(pairing.unpaired(), 2 * n);
    assert_eq!(pairing.invalid(), 0);
}

#[test]
fn invalid_imu_samples_are_counted_apart_and_never_paired() {
    let mut pairing = DifferentialImu::new(2 * MS);
    pairing.push_base(&imu(0, NAN, [0.0; 2]));
    pairing.push_base(&imu(0, 1e3, [0.0; 2])); // beyond the gyro's range
    pairing.push_camera(&imu(0, INF, [0.0; 2]));
    pairing.push_base(&imu(10 * MS, 0.1, [0.0; 2]));
    pairing.push_base(&imu(5 * MS, 0.1, [0.0; 2])); // backwards
    pairing.push_camera(&imu(10 * MS, 0.3, [0.0; 2]));
    pairing.push_base(&imu(20 * MS, 0.1, [0.0; 2]));
    assert_eq!(pairing.invalid(), 4);
    let (stamp, rate) = pairing.pop_pair().unwrap();
    assert_eq!(stamp, 10 * MS);
    assert!((rate - 0.2).abs() < 1e-15);
    assert_eq!(pairing.pop_pair(), None);
}

#[test]
fn unvalidated_configuration_values_cannot_make_the_state_non_finite() {
    let mut cfg = config().estimation.robot_ekf;
    cfg.initial_covariance = NAN;
    cfg.wheel_odom_variance = -1.0;
    cfg.process_noise.x = INF;
    cfg.process_noise.vx = -0.1;
    cfg.wheel_odom.mahalanobis_threshold = NAN;
    let mut ekf = RobotEkf::new(&cfg, [NAN, INF, 1.0]);
    assert_robot_state_sane(&ekf);
    for k in 1..=20 {
        ekf.fuse_wheel_odometry(k * 10 * MS, [0.05, 0.0, 0.0]);
    }
    assert_robot_state_sane(&ekf);
    let e = ekf.estimate_at(10 * S);
    assert!(e.pose.iter().chain(&e.pose_cov).all(|v| v.is_finite()));
}
