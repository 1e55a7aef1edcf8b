//! Sensor noise has the configured statistics: IMU white noise, the gyro bias's Gauss–Markov drift
//! (stationary σ and correlation time) and stamp jitter,
//! lidar range noise and quantisation, encoder rate noise; the camera IMU turns with the camera
//! (yaw rate = base rate + joint rate) in its own, offset frame.

mod common;

use std::f64::consts::TAU;

use common::{Driver, noise_free, pose, room};
use glam::DVec2;
use model::config::Config;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim_bridge::sensors::imu::ImuModel;
use sim_bridge::{STEP_NS, SimNode};

/// Mean and standard deviation.
fn stats(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// `xs` has mean 0 within 4 standard errors and standard deviation `sigma` within `rel`.
fn check_noise(what: &str, xs: &[f64], sigma: f64, rel: f64) {
    let (mean, std) = stats(xs);
    let standard_error = sigma / (xs.len() as f64).sqrt();
    assert!(
        mean.abs() < 4.0 * standard_error,
        "{what}: mean {mean} (σ {sigma})"
    );
    assert!(
        (std / sigma - 1.0).abs() < rel,
        "{what}: std {std}, configured {sigma}"
    );
}

#[test]
fn imu_white_noise_and_stamp_jitter_are_as_configured() {
    let mut config = Config::default();
    config.sensors.imu.gyro_drift = 0.0;
    let imu = config.sensors.imu.clone();
    let node = SimNode::new(&config, &room(6.0, 4.0, ""), pose(2.0, 1.5, 0.4), 8).unwrap();
    let mut d = Driver::new(node);
    let mut base: [Vec<f64>; 6] = Default::default();
    let mut camera: [Vec<f64>; 6] = Default::default();
    let (mut jitter_base, mut jitter_camera) = (Vec::new(), Vec::new());
    let mut same_stamp = 0;
    let mut step = 0u64;
    d.idle(60.0, |tick| {
        step += 1;
        let (Some(b), Some(c)) = (tick.imu_base, tick.imu_camera) else {
            return;
        };
        for i in 0..3 {
            base[i].push(b.gyro[i]);
            base[3 + i].push(b.accel[i]);
            camera[i].push(c.gyro[i]);
            camera[3 + i].push(c.accel[i]);
        }
        let t = (step * STEP_NS) as f64;
        jitter_base.push((b.header.stamp_ns as f64 - t) * 1e-9);
        jitter_camera.push((c.header.stamp_ns as f64 - t) * 1e-9);
        same_stamp += usize::from(b.header.stamp_ns == c.header.stamp_ns);
    });
    assert_eq!(base[0].len(), 9000);
    for i in 0..3 {
        check_noise("base gyro", &base[i], imu.gyro_noise_base, 0.05);
        check_noise("camera gyro", &camera[i], imu.gyro_noise_camera, 0.05);
        check_noise("base accel", &base[3 + i], imu.accel_noise, 0.05);
        check_noise("camera accel", &camera[3 + i], imu.accel_noise, 0.05);
    }
    // Uniform in ±jitter: σ = jitter/√3, never beyond, each IMU on its own.
    let j = imu.timestamp_jitter;
    for jitter in [&jitter_base, &jitter_camera] {
        assert!(jitter.iter().all(|x| x.abs() <= j + 1e-9));
        check_noise("stamp jitter", jitter, j / 3f64.sqrt(), 0.05);
    }
    assert!(same_stamp < 10, "{same_stamp}");
}

/// The gyro bias of `seeds` IMUs over `seconds` at the configured rate: per seed, the z bias at
/// every sample (the reading carries it exactly, with no white noise).
fn bias_series(config: &model::config::sensors::Imu, seeds: u64, seconds: f64) -> Vec<Vec<f64>> {
    let samples = (seconds * config.rate_hz).round() as u64;
    let period_ns = (1e9 / config.rate_hz).round() as u64;
    let mut out = bytemuck::Zeroable::zeroed();
    (0..seeds)
        .map(|seed| {
            let mut imu = ImuModel::new(config, 0.0, ChaCha8Rng::seed_from_u64(seed));
            let mut series = vec![imu.bias()[2]];
            for k in 0..samples {
                imu.sample(&mut out, k * period_ns, 0.0, 0.0, DVec2::ZERO);
                assert_eq!(out.gyro[2], imu.bias()[2], "the reading carries the bias");
                series.push(imu.bias()[2]);
            }
            series
        })
        .collect()
}

#[test]
fn gyro_bias_is_stationary_at_the_configured_drift_over_a_run() {
    // Hector's model (reference §4.3): stationary σ = rateDrift, correlation time 1 h. Over a
    // 600 s run the bias keeps its σ and changes by only σ·√(2(1 − e^(−600/3600))) = 0.58σ; a
    // random walk of density rateDrift would start at 0 and end at σ·√600 = 24σ.
    let config = Config::default().sensors.imu;
    let sigma = config.gyro_drift;
    let series = bias_series(&config, 300, 600.0);
    let first: Vec<f64> = series.iter().map(|s| s[0]).collect();
    let last: Vec<f64> = series.iter().map(|s| s[s.len() - 1]).collect();
    let change: Vec<f64> = series.iter().map(|s| s[s.len() - 1] - s[0]).collect();
    check_noise("gyro bias at the start", &first, sigma, 0.15);
    check_noise("gyro bias after 600 s", &last, sigma, 0.15);
    let decay = (-600.0 / config.gyro_drift_time_constant).exp();
    check_noise(
        "gyro bias change over 600 s",
        &change,
        sigma * (2.0 * (1.0 - decay)).sqrt(),
        0.15,
    );
}

#[test]
fn gyro_bias_correlation_time_and_stationary_sigma_match_the_config() {
    // A short time constant, so that a long series holds many correlation times.
    let mut config = Config::default().sensors.imu;
    config.gyro_drift = 1e-3;
    config.gyro_drift_time_constant = 2.0;
    let series = bias_series(&config, 40, 200.0);
    let pooled: Vec<f64> = series.iter().flatten().copied().collect();
    let (_, std) = stats(&pooled);
    assert!(
        (std / config.gyro_drift - 1.0).abs() < 0.1,
        "stationary σ {std}, configured {}",
        config.gyro_drift
    );
    // Autocorrelation at lags of ½τ, τ and 2τ against e^(−lag/τ).
    for lag_tau in [0.5, 1.0, 2.0] {
        let lag = (lag_tau * config.gyro_drift_time_constant * config.rate_hz).round() as usize;
        let (mut product, mut n) = (0.0, 0.0);
        for s in &series {
            for k in 0..s.len() - lag {
                product += s[k] * s[k + lag];
                n += 1.0;
            }
        }
        let rho = product / n / (config.gyro_drift * config.gyro_drift);
        let expected = (-lag_tau).exp();
        assert!(
            (rho - expected).abs() < 0.08,
            "autocorrelation at {lag_tau}τ: {rho}, expected {expected}"
        );
    }
}

#[test]
fn lidar_range_noise_and_quantisation_are_as_configured() {
    let mut config = Config::default();
    config.sensors.lidar.range_resolution = 0.0;
    let sigma = config.sensors.lidar.range_noise;
    for resolution in [0.0, 0.01] {
        config.sensors.lidar.range_resolution = resolution;
        let node = SimNode::new(&config, &room(6.0, 4.0, ""), pose(2.0, 1.5, 0.4), 8).unwrap();
        let truth = noise_free_scan(pose(2.0, 1.5, 0.4));
        let mut d = Driver::new(node);
        let mut errors = Vec::new();
        d.idle(10.0, |tick| {
            if let Some(scan) = tick.scan {
                for (r, t) in scan.ranges().iter().zip(&truth) {
                    errors.push(r - t);
                    if resolution > 0.0 {
                        let k = r / resolution;
                        assert!(
                            (k - k.round()).abs() < 1e-6,
                            "{r} is not a multiple of {resolution}"
                        );
                    }
                }
            }
        });
        assert_eq!(errors.len(), 100 * 360);
        // Quantisation adds a uniform error of variance q²/12.
        let expected = (sigma * sigma + resolution * resolution / 12.0).sqrt();
        check_noise("lidar range", &errors, expected, 0.03);
    }
}

/// The exact ranges of one scan at `start` in the 6 × 4 room.
fn noise_free_scan(start: model::world::StartPose) -> Vec<f64> {
    let mut config = noise_free();
    config.sensors.lidar.range_resolution = 0.0;
    let node = SimNode::new(&config, &room(6.0, 4.0, ""), start, 8).unwrap();
    let mut d = Driver::new(node);
    let mut ranges = Vec::new();
    d.idle(0.1, |tick| {
        if let Some(scan) = tick.scan {
            ranges = scan.ranges().to_vec();
        }
    });
    ranges
}

#[test]
fn encoder_rate_noise_is_as_configured() {
    let mut config = Config::default();
    // Ticks so fine that quantisation vanishes: the measured angle's steps are the noise alone.
    config.sensors.wheel_encoders.ticks_per_rev = 1 << 30;
    config.sensors.camera_encoder.ticks_per_rev = 1 << 30;
    let node = SimNode::new(&config, &room(6.0, 4.0, ""), pose(2.0, 1.5, 0.4), 8).unwrap();
    let mut d = Driver::new(node);
    let per_tick = TAU / f64::from(1u32 << 30);
    let (mut wheel, mut joint) = (Vec::new(), Vec::new());
    let (mut last_wheel, mut last_joint): (Option<[i64; 3]>, Option<i64>) = (None, None);
    d.idle(60.0, |tick| {
        if let Some(e) = tick.wheel_encoders {
            if let Some(prev) = last_wheel {
                for (now, before) in e.ticks.iter().zip(prev) {
                    wheel.push((now - before) as f64 * per_tick);
                }
            }
            last_wheel = Some(e.ticks);
        }
        if let Some(e) = tick.camera_encoder {
            if let Some(prev) = last_joint {
                joint.push((e.ticks - prev) as f64 * per_tick);
            }
            last_joint = Some(e.ticks);
        }
    });
    // Rate noise σ over a 10 ms sample is an angle step of σ·Δt.
    let s = &config.sensors;
    check_noise(
        "wheel angle step",
        &wheel,
        s.wheel_encoders.rate_noise / s.wheel_encoders.rate_hz,
        0.05,
    );
    check_noise(
        "joint angle step",
        &joint,
        s.camera_encoder.rate_noise / s.camera_encoder.rate_hz,
        0.05,
    );
}

#[test]
fn the_camera_imu_turns_with_the_camera_in_its_own_frame() {
    let mut config = Config::default();
    config.sensors.imu.gyro_drift = 0.0;
    // Without slip the base turns exactly as commanded.
    config.robot.wheel_slip.sigma = 0.0;
    let node = SimNode::new(&config, &room(6.0, 4.0, ""), pose(3.0, 2.0, 0.0), 8).unwrap();
    let mut d = Driver::new(node);
    // Base turning at 0.5 rad/s, camera joint at 0.3 rad/s relative to it; settle, then watch.
    d.drive([0.0, 0.0, 0.5], 0.3, 1.0, |_| {});
    let mut difference = Vec::new();
    let mut base_rate = Vec::new();
    d.drive([0.0, 0.0, 0.5], 0.3, 10.0, |tick| {
        if let (Some(b), Some(c)) = (tick.imu_base, tick.imu_camera) {
            difference.push(c.gyro[2] - b.gyro[2] - 0.3);
            base_rate.push(b.gyro[2] - 0.5);
        }
    });
    let imu = &config.sensors.imu;
    let sigma = imu.gyro_noise_camera.hypot(imu.gyro_noise_base);
    // The joint's PID has settled to 1e-9 of its command after a second.
    check_noise("camera − base − joint yaw rate", &difference, sigma, 0.1);
    check_noise("base yaw rate − true", &base_rate, imu.gyro_noise_base, 0.1);
    let gt = d.node.ground_truth();
    assert!((gt.camera_rate - 0.3).abs() < 1e-9, "{gt:?}");
    // The wheel PID's slow integral leaves a trace of over-speed after a step.
    assert!((gt.twist[2] - 0.5).abs() < 1e-4, "{gt:?}");
}

#[test]
fn the_camera_imus_acceleration_is_the_bases_in_the_cameras_offset_frame() {
    let config = noise_free();
    let offset = config.sensors.imu.camera_yaw_offset;
    assert!(offset != 0.0);
    let node = SimNode::new(&config, &room(6.0, 4.0, ""), pose(3.0, 2.0, 0.3), 8).unwrap();
    let mut d = Driver::new(node);
    let mut checked = 0;
    // Accelerating sideways while turning and with the camera turning: every axis is exercised.
    for (twist, camera) in [([0.3, 0.2, 0.4], 0.7), ([-0.2, 0.3, -0.2], -0.5)] {
        for _ in 0..600 {
            d.step += 1;
            let now = d.now();
            let k = *d.node.plant().kinematics();
            let rates = k.motor_rates(&nalgebra::Vector3::from(twist), camera);
            let cmd = d
                .step
                .is_multiple_of(10)
                .then(|| d.command(rates.wheels, rates.joint));
            let tick = d.node.step(now, cmd.as_ref()).unwrap();
            let (Some(b), Some(c)) = (tick.imu_base.copied(), tick.imu_camera.copied()) else {
                continue;
            };
            let gamma = d.node.plant().joint().angle();
            let expected =
                DVec2::from_angle(-(gamma + offset)).rotate(DVec2::new(b.accel[0], b.accel[1]));
            assert!(
                (c.accel[0] - expected.x).abs() < 1e-9 && (c.accel[1] - expected.y).abs() < 1e-9
            );
            assert!(
                (c.gyro[2] - b.gyro[2] - d.node.plant().joint().rate()).abs() < 1e-12,
                "yaw rates"
            );
            assert_eq!(c.accel[2], 0.0);
            checked += usize::from(b.accel[0].abs() + b.accel[1].abs() > 1e-3);
        }
    }
    assert!(checked > 100, "{checked}");
}
