//! Same inputs, same outputs, bit for bit: the whole estimation pipeline (tick counts through
//! the merged `state` message) run twice on one seeded input sequence, with noise, outliers,
//! late and stale measurements and invalid samples in it.

mod estimation_support;

use estimation_support::{MS, S, config, imu};
use model::kinematics::OmniKinematics;
use publishers::Header;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::state::SlamSource;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rt_core::estimation::merged::state_message;
use rt_core::estimation::{
    CameraEkf, CameraEncoderRate, DifferentialImu, FuseOutcome, RobotEkf, WheelOdometry,
};

/// Every output of a 5 s run as bits: each tick's `state` message and every fusion outcome.
fn pipeline(seed: u64) -> Vec<u64> {
    let cfg = config();
    let est = &cfg.estimation;
    let kin = OmniKinematics::from_config(&cfg.robot);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 1.0).unwrap();

    let mut robot = RobotEkf::new(&est.robot_ekf, [0.0, 0.0, 0.0]);
    let mut camera = CameraEkf::new(&est.camera_ekf, 0.0);
    let mut wheels = WheelOdometry::new(
        kin,
        cfg.sensors.wheel_encoders.ticks_per_rev,
        0.01,
        2.0 * cfg.robot.wheel_rate_limit,
    );
    let mut joint = CameraEncoderRate::new(
        cfg.sensors.camera_encoder.ticks_per_rev,
        2.0 * cfg.robot.camera_joint.pid.output_limit,
    );
    let mut pairing = DifferentialImu::from_config(&est.camera_ekf);

    let mut out = Vec::new();
    let record = |o: FuseOutcome, out: &mut Vec<u64>| out.push(o as u64);
    let (mut wheel_angle, mut joint_angle) = ([0.0_f64; 3], 0.0_f64);
    let mut late_icp: Vec<(u64, u64, [f64; 3])> = Vec::new();
    let mut imu_k = 0u64;
    for tick in 1..=500u64 {
        let now = tick * 10 * MS;
        let t = now as f64 * 1e-9;
        let twist =
            nalgebra::Vector3::new(0.2 * t.min(1.0), 0.05 * (t).sin(), 0.3 * (0.7 * t).sin());
        let rates = kin.wheel_rates_from_body(&twist);
        for i in 0..3 {
            wheel_angle[i] += rates[i] * 0.01;
        }
        let joint_rate = 0.5 * (0.9 * t).sin();
        joint_angle += joint_rate * 0.01;

        let ticks = wheel_angle.map(|a| (a / (std::f64::consts::TAU / 2048.0)).floor() as i64);
        let msg = WheelEncoders {
            header: Header {
                stamp_ns: now,
                seq: tick,
            },
            ticks,
        };
        if let Some((stamp, tw)) = wheels.update(&msg) {
            record(robot.fuse_wheel_odometry(stamp, tw), &mut out);
        }
        let msg = CameraEncoder {
            header: Header {
                stamp_ns: now,
                seq: tick,
            },
            ticks: (joint_angle / (std::f64::consts::TAU / 1000.0)).floor() as i64,
        };
        if let Some(sample) = joint.update(&msg) {
            record(camera.fuse_encoder(&sample), &mut out);
        }
        // IMU samples of this tick, jittered, an occasional NaN and outlier.
        while imu_k * S / 150 <= now {
            let ts = imu_k * S / 150 + rng.random_range(0..500_000);
            let mut w = twist.z + 0.002 * noise.sample(&mut rng);
            if rng.random_range(0..200) == 0 {
                w = f64::NAN;
            }
            let a = [0.03 * noise.sample(&mut rng), 0.03 * noise.sample(&mut rng)];
            let spike = if rng.random_range(0..300) == 0 {
                5.0
            } else {
                0.0
            };
            pairing.push_base(&imu(ts, w, a));
            record(robot.fuse_imu_base(ts, w + spike, a), &mut out);
            let wc = twist.z + joint_rate + 0.01 * noise.sample(&mut rng);
            pairing.push_camera(&imu(ts + rng.random_range(0..800_000), wc, a));
            record(robot.fuse_imu_camera(ts, a), &mut out);
            imu_k += 1;
        }
        while let Some((stamp, rate)) = pairing.pop_pair() {
            record(camera.fuse_differential_rate(stamp, rate), &mut out);
        }
        // ICP measured every 100 ms, delivered 50–700 ms later (some too old by then).
        if tick % 10 == 0 {
            let z = [twist.x + 0.02 * noise.sample(&mut rng), twist.y, twist.z];
            late_icp.push((now + rng.random_range(5..70) * 10 * MS, now, z));
        }
        let cov = [4e-4, 0.0, 0.0, 0.0, 4e-4, 0.0, 0.0, 0.0, 1e-4];
        for (_, measured_at, z) in late_icp.iter().filter(|(due, _, _)| *due <= now) {
            record(robot.fuse_icp_odometry(*measured_at, *z, &cov), &mut out);
        }
        late_icp.retain(|(due, _, _)| *due > now);
        if tick % 170 == 0 {
            record(
                robot.fuse_loc_fix(now - 200 * MS, [0.1, 0.0], &[0.01, 0.0, 0.0, 0.01]),
                &mut out,
            );
        }

        let r = robot.estimate_at(now);
        let c = camera.estimate_at(now);
        let state = state_message(&r, &c, SlamSource::Merged);
        publishers::Message::validate(&state).unwrap();
        out.extend(
            publishers::Message::as_bytes(&state)
                .chunks(8)
                .map(|b| u64::from_le_bytes(b.try_into().unwrap())),
        );
    }
    let counters = robot.counters();
    out.extend([
        counters.fused,
        counters.late,
        counters.gated,
        counters.too_old,
        counters.invalid,
    ]);
    out.push(pairing.unpaired());
    out
}

#[test]
fn the_same_inputs_give_bit_identical_estimates() {
    let a = pipeline(11);
    let b = pipeline(11);
    assert_eq!(a.len(), b.len());
    assert!(a == b, "outputs differ");
    // The input exercised every path the policy has.
    let n = a.len();
    let (fused, late, gated, too_old, invalid) = (a[n - 6], a[n - 5], a[n - 4], a[n - 3], a[n - 2]);
    assert!(
        fused > 500 && late > 0 && gated > 0 && too_old > 0 && invalid > 0,
        "{fused} {late} {gated} {too_old} {invalid}"
    );
    // And a different input does give different output: the comparison can fail.
    assert_ne!(a, pipeline(12));
}
