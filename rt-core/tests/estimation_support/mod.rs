//! What the estimation tests share: chi-square bands for NEES, NEES itself, and stamp helpers.
#![allow(dead_code)]

use nalgebra::{SMatrix, SVector};

/// Nanoseconds per second.
pub const S: u64 = 1_000_000_000;
/// Nanoseconds per millisecond.
pub const MS: u64 = 1_000_000;

/// The p-quantile of the chi-square distribution with `k` degrees of freedom (Wilson–Hilferty;
/// within 0.1 % of the exact value for k ≥ 50, which is all the tests use).
pub fn chi2_quantile(p: f64, k: f64) -> f64 {
    let z = normal_quantile(p);
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

/// The standard normal p-quantile for the two probabilities the tests need.
fn normal_quantile(p: f64) -> f64 {
    match p {
        0.025 => -1.959_963_984_540_054,
        0.975 => 1.959_963_984_540_054,
        _ => panic!("no quantile table entry for {p}"),
    }
}

/// The two-sided 95 % band of the run-averaged NEES of an `n`-dimensional state over `runs`
/// Monte-Carlo runs: runs·ε̄ is χ²(runs·n) when the filter is consistent.
pub fn nees_band(n: usize, runs: usize) -> (f64, f64) {
    let k = (n * runs) as f64;
    (
        chi2_quantile(0.025, k) / runs as f64,
        chi2_quantile(0.975, k) / runs as f64,
    )
}

/// eᵀP⁻¹e for a row-major covariance.
pub fn nees<const N: usize>(error: [f64; N], cov: &[f64]) -> f64 {
    let e = SVector::<f64, N>::from(error);
    let p = SMatrix::<f64, N, N>::from_row_slice(cov);
    let chol = p.cholesky().expect("covariance is positive definite");
    e.dot(&chol.solve(&e))
}

/// An angle difference wrapped into (−π, π].
pub fn angle_diff(a: f64, b: f64) -> f64 {
    model::angle::wrap(a - b)
}

/// The stamp of sample `k` of a stream at `rate_hz` starting at `offset_ns`.
pub fn stamp(k: u64, rate_hz: u64, offset_ns: u64) -> u64 {
    offset_ns + k * S / rate_hz
}

#[test]
fn chi_square_quantiles_match_tables() {
    // Tabulated χ²(100): 74.222 and 129.561.
    assert!((chi2_quantile(0.025, 100.0) - 74.222).abs() < 0.1);
    assert!((chi2_quantile(0.975, 100.0) - 129.561).abs() < 0.1);
}

/// The robot EKF's full state is finite and its covariance symmetric positive semi-definite.
pub fn assert_robot_state_sane(ekf: &rt_core::estimation::RobotEkf) {
    let (mean, cov) = ekf.state();
    assert!(mean.iter().all(|v| v.is_finite()), "{mean:?}");
    assert_covariance_sane::<8>(&cov);
}

/// A row-major covariance is finite, symmetric and positive semi-definite (up to rounding).
pub fn assert_covariance_sane<const N: usize>(cov: &[f64]) {
    assert!(cov.iter().all(|v| v.is_finite()), "{cov:?}");
    let p = SMatrix::<f64, N, N>::from_row_slice(cov);
    assert_eq!(p, p.transpose(), "asymmetric covariance");
    // Semi-definite up to rounding: P + δI must factor.
    let scale = p.diagonal().amax().max(1e-12);
    let jitter = SMatrix::<f64, N, N>::identity() * (1e-12 * scale);
    assert!(
        (p + jitter).cholesky().is_some(),
        "indefinite covariance {p}"
    );
}

/// An IMU sample with yaw rate `rate_z` and x/y acceleration `accel`.
pub fn imu(stamp_ns: u64, rate_z: f64, accel: [f64; 2]) -> publishers::msg::imu::Imu {
    publishers::msg::imu::Imu {
        header: publishers::Header { stamp_ns, seq: 0 },
        gyro: [0.0, 0.0, rate_z],
        accel: [accel[0], accel[1], 0.0],
    }
}

/// The default (`hh`) configuration.
pub fn config() -> model::config::Config {
    model::config::Config::default_for(model::config::Scenario::Hh)
}
