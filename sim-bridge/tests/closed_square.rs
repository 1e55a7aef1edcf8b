//! With exact sensors, a closed square returns to its start, and wheel-encoder odometry through
//! `model`'s forward kinematics retraces the ground truth up to the encoders' quantisation.

mod common;

use std::f64::consts::{FRAC_PI_4, TAU};

use common::{Driver, noise_free, pose, room};
use model::angle::wrap;
use nalgebra::Vector3;
use sim_bridge::SimNode;

#[test]
fn a_closed_square_returns_to_the_start_and_odometry_follows_it() {
    let config = noise_free();
    let world = room(6.0, 6.0, "");
    let start = pose(1.0, 1.0, 0.0);
    let node = SimNode::new(&config, &world, start, 3).unwrap();
    let mut d = Driver::new(node);
    let kinematics = *d.node.plant().kinematics();
    let ticks_per_rad = f64::from(config.sensors.wheel_encoders.ticks_per_rev) / TAU;

    // Wheel odometry integrated from the encoder stream, against the ground truth at each sample.
    let mut odom = [start.x, start.y, start.yaw];
    let mut last: Option<[i64; 3]> = None;
    let mut worst: f64 = 0.0;

    // A 2 m square driven sideways as an omnidirectional base does, with a quarter turn in
    // place and back at the first corner; the camera turns throughout and must not disturb the
    // base. Each motion ramps its twist up and down over 0.5 s (as the NMPC's commands do), so no
    // motor saturates: the three wheels' loops then respond alike and the twist keeps its
    // direction. Legs: 0.4 m/s held 4.5 s after a 0.5 s ramp, then 0.5 s down: 2 m.
    let corners = [[3.0, 1.0], [3.0, 3.0], [1.0, 3.0], [1.0, 1.0]];
    let turn = FRAC_PI_4; // rad/s, 2 s of it: a quarter turn
    let legs: [&[[f64; 3]]; 4] = [
        &[[0.4, 0.0, 0.0], [0.0, 0.0, turn], [0.0, 0.0, -turn]],
        &[[0.0, 0.4, 0.0]],
        &[[-0.4, 0.0, 0.0]],
        &[[0.0, -0.4, 0.0]],
    ];
    for (leg, corner) in legs.iter().zip(corners) {
        for &twist in leg.iter() {
            let hold = if twist[2] != 0.0 { 2.0 } else { 5.0 };
            // Ramp up (0.5 s), hold, ramp down (0.5 s), rest (0.5 s); 10 ms per command.
            let total: f64 = hold + 1.0;
            let steps = (total * 1000.0) as u64;
            let mut command = None;
            for i in 0..steps {
                if i % 10 == 0 {
                    let t = i as f64 * 1e-3;
                    let up = (t / 0.5).min(1.0);
                    let down = ((hold + 0.5 - t) / 0.5).clamp(0.0, 1.0);
                    let scale = up.min(down);
                    let body = Vector3::from(twist) * scale;
                    let rates = kinematics.motor_rates(&body, 0.3);
                    command = Some(d.command(rates.wheels, rates.joint));
                }
                d.step += 1;
                let now = d.now();
                let fresh = if i % 10 == 0 { command.as_ref() } else { None };
                let tick = d.node.step(now, fresh).unwrap();
                let Some(enc) = tick.wheel_encoders.copied() else {
                    continue;
                };
                if let Some(prev) = last {
                    let dphi =
                        Vector3::from_fn(|i, _| (enc.ticks[i] - prev[i]) as f64 / ticks_per_rad);
                    let body = kinematics.body_twist_from_wheel_rates(&dphi);
                    // Displacement over the sample, integrated at the mid heading.
                    let mid = odom[2] + 0.5 * body.z;
                    odom[0] += body.x * mid.cos() - body.y * mid.sin();
                    odom[1] += body.x * mid.sin() + body.y * mid.cos();
                    odom[2] += body.z;
                }
                last = Some(enc.ticks);
                let gt = d.node.ground_truth().pose;
                worst = worst.max((odom[0] - gt[0]).hypot(odom[1] - gt[1]));
            }
            // Half a second at rest between motions.
            for _ in 0..500 {
                d.step += 1;
                let now = d.now();
                d.node.step(now, None).unwrap();
            }
        }
        let gt = d.node.ground_truth().pose;
        let off = (gt[0] - corner[0]).hypot(gt[1] - corner[1]);
        assert!(off < 5e-3, "{off} m off the corner {corner:?}: {gt:?}");
    }
    let gt = d.node.ground_truth();
    // The commands are open loop: the motors' lag (and their slow integral term) shape each
    // leg's speed profile, but opposite legs are mirror images, so the square closes on itself.
    let home = (gt.pose[0] - start.x).hypot(gt.pose[1] - start.y);
    assert!(home < 1e-3, "ended {home} m from the start: {:?}", gt.pose);
    // The turn and its reverse cancel but for the slow tail of the integral term.
    assert!(wrap(gt.pose[2] - start.yaw).abs() < 1e-4, "{:?}", gt.pose);
    assert!(gt.joint_rotation > 0.3 * 24.0, "{}", gt.joint_rotation);
    assert_eq!(d.node.counters().collisions, 0);
    // Odometry: one tick is 3.1 mrad of wheel, 0.12 mm at the rim; a few ticks' worth over 8 m.
    assert!(
        worst < 2e-3,
        "odometry strayed {worst} m from the ground truth"
    );
    let final_gap = (odom[0] - gt.pose[0]).hypot(odom[1] - gt.pose[1]);
    assert!(final_gap < 2e-3, "{final_gap}");
    assert!(wrap(odom[2] - gt.pose[2]).abs() < 2e-3);
    // The rotation odometer saw every wheel turn.
    assert!(
        gt.wheel_rotation.iter().all(|&r| r > 50.0),
        "{:?}",
        gt.wheel_rotation
    );
}

/// Wheel odometry's distance over a 2 m straight leg, and the true distance.
fn leg(config: &model::config::Config, seed: u64) -> (f64, f64) {
    let node = SimNode::new(config, &room(6.0, 6.0, ""), pose(1.0, 3.0, 0.0), seed).unwrap();
    let mut d = Driver::new(node);
    let kinematics = *d.node.plant().kinematics();
    let per_tick = TAU / f64::from(config.sensors.wheel_encoders.ticks_per_rev);
    // The counts start at 0 with the robot at rest.
    let mut last = [0i64; 3];
    d.drive([0.4, 0.0, 0.0], 0.0, 5.0, |tick| {
        if let Some(e) = tick.wheel_encoders {
            last = e.ticks;
        }
    });
    d.idle(1.0, |tick| {
        if let Some(e) = tick.wheel_encoders {
            last = e.ticks;
        }
    });
    let dphi = Vector3::from_fn(|i, _| last[i] as f64 * per_tick);
    let odometry = kinematics.body_twist_from_wheel_rates(&dphi);
    let gt = d.node.ground_truth().pose;
    (odometry.x, gt[0] - 1.0)
}

#[test]
fn wheel_slip_shows_as_odometry_against_true_motion() {
    let mut config = noise_free();
    let (odometry, truth) = leg(&config, 1);
    assert!((odometry - truth).abs() < 5e-4, "{odometry} vs {truth}");
    // With 1 % slip correlated over 0.5 s, a 5 s leg's mean slip has σ ≈ 1 % · √(2·0.5/5):
    // about 9 mm on 2 m.
    config.robot.wheel_slip.sigma = 0.01;
    let errors: Vec<f64> = (1..=20)
        .map(|seed| {
            let (odometry, truth) = leg(&config, seed);
            odometry - truth
        })
        .collect();
    let rms = (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt();
    assert!((0.003..0.03).contains(&rms), "rms {rms}: {errors:?}");
}
