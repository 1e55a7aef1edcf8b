//! Rotation per metre against the base's kinematics, and the truth track that accumulates it.

use eval::rotation::{per_metre, unwrapped_travel, wheel_rotation, yaw_travel};
use eval::truth::{TruthSample, TruthTrack, path_length_at, read_truth_csv, write_truth_csv};
use model::kinematics::{OmniKinematics, RotationOdometer};
use nalgebra::Vector3;

const R: f64 = 0.04;
const D: f64 = 0.17;

/// Wheel angles at 1 kHz for `seconds` of a constant body twist, from the kinematics.
fn wheel_angles(twist: [f64; 3], seconds: f64) -> Vec<[f64; 3]> {
    let k = OmniKinematics::new(R, D);
    let rates = k.wheel_rates_from_body(&Vector3::from(twist));
    let dt = 1e-3;
    let steps = (seconds / dt).round() as usize;
    let mut angle = [0.0; 3];
    let mut out = vec![angle];
    for _ in 0..steps {
        for i in 0..3 {
            angle[i] += rates[i] * dt;
        }
        out.push(angle);
    }
    out
}

#[test]
fn translation_along_a_wheel_axle_turns_the_other_two_wheels_root3_over_r_per_metre() {
    // Wheel 0 sits at α = 0 and rolls along +y: driving along +x (its axle) it only slides on
    // its rollers; wheels 1 and 2 (±120°) roll |sin 120°| = √3/2 of the way each, so the three
    // wheels turn (√3/2 + √3/2)/r = √3/r = 43.30 rad per metre.
    let v = 0.25;
    let seconds = 1.0 / v; // 1 m in 4000 steps
    let angles = wheel_angles([v, 0.0, 0.0], seconds);
    let total = wheel_rotation(&angles);
    let rate = per_metre(total, v * seconds).unwrap();
    assert!((rate - 3f64.sqrt() / R).abs() < 1e-9, "{rate} rad/m");
    assert!(unwrapped_travel(angles.iter().map(|a| a[0])).abs() < 1e-12);
    // Along wheel 0's rolling direction (+y) it is wheel 0 that turns fully: (1 + ½ + ½)/r.
    let angles = wheel_angles([0.0, v, 0.0], seconds);
    let rate = per_metre(wheel_rotation(&angles), v * seconds).unwrap();
    assert!((rate - 2.0 / R).abs() < 1e-9, "{rate} rad/m");
}

#[test]
fn the_simulators_odometer_gives_the_same_total_as_the_wheel_angles() {
    // RotationOdometer integrates |ω|·dt (what GroundTruth.wheel_rotation reports); summing the
    // cumulative totals' steps must give the same number as the wheel angles' |Δ|.
    let k = OmniKinematics::new(R, D);
    let twist = Vector3::new(0.2, -0.1, 0.4);
    let rates = k.motor_rates(&twist, 0.0);
    let mut odo = RotationOdometer::default();
    let mut totals = vec![odo.wheels];
    for _ in 0..2000 {
        odo.accumulate(&rates, 1e-3);
        totals.push(odo.wheels);
    }
    let from_totals = wheel_rotation(&totals);
    let from_angles = wheel_rotation(&wheel_angles([0.2, -0.1, 0.4], 2.0));
    assert!((from_totals - from_angles).abs() < 1e-9);
    assert!((from_totals - odo.wheels_total()).abs() < 1e-9);
}

#[test]
fn yaw_travel_takes_each_step_the_short_way_across_pi() {
    let yaws = [3.0, 3.1, -3.1, -3.0, -3.1, 3.1];
    // 0.1 + (2π − 6.2) + 0.1 + 0.1 + (2π − 6.2)
    let expected = 0.3 + 2.0 * (2.0 * std::f64::consts::PI - 6.2);
    assert!((yaw_travel(yaws) - expected).abs() < 1e-12);
    assert_eq!(yaw_travel([]), 0.0);
    assert_eq!(yaw_travel([1.0]), 0.0);
}

#[test]
fn per_metre_is_undefined_without_a_path() {
    assert_eq!(per_metre(10.0, 0.0), None);
    assert_eq!(per_metre(10.0, f64::NAN), None);
    assert_eq!(per_metre(10.0, 4.0), Some(2.5));
}

fn sample(t: f64, x: f64, yaw: f64, camera: f64) -> TruthSample {
    TruthSample {
        time_s: t,
        pose: [x, 0.0, yaw],
        camera_angle: camera,
        wheel_rotation: [t, 2.0 * t, 3.0 * t],
        joint_rotation: 0.5 * t,
        collisions: u64::from(t > 0.55),
    }
}

#[test]
fn truth_track_accumulates_every_sample_and_keeps_rows_every_100_ms() {
    // 1 s at 100 Hz: x advances 1 cm per step, the base turns +0.01 rad per step across π, the
    // camera counter-turns so its world heading is fixed.
    let mut track = TruthTrack::new(0.1);
    for k in 0..=100 {
        let t = k as f64 * 0.01;
        let yaw = model::angle::wrap(3.0 + 0.01 * k as f64);
        track.push(&sample(t, 0.01 * k as f64, yaw, -0.01 * k as f64));
    }
    let rows = track.finish();
    assert_eq!(rows.len(), 11, "t = 0, 0.1, …, 1.0");
    let last = rows.last().unwrap();
    assert!((last.time_s - 1.0).abs() < 1e-12);
    assert!((last.path_length_m - 1.0).abs() < 1e-9);
    assert!((last.robot_rotation_rad - 1.0).abs() < 1e-9);
    assert!(last.camera_heading_rotation_rad < 1e-9);
    assert_eq!(last.wheel_rotation_rad, [1.0, 2.0, 3.0]);
    assert_eq!(last.collisions, 1);
    assert!((path_length_at(&rows, 0.55) - 0.5).abs() < 1e-9);
    assert_eq!(path_length_at(&rows, -1.0), 0.0);

    // truth.csv round trips at its printed precision.
    let mut text = Vec::new();
    write_truth_csv(&rows, &mut text).unwrap();
    let back = read_truth_csv(std::io::Cursor::new(&text)).unwrap();
    assert_eq!(back.len(), rows.len());
    assert!((back[10].path_length_m - 1.0).abs() < 1e-6);
    let broken = String::from_utf8(text).unwrap().replace("0.500000", "nan");
    assert!(read_truth_csv(std::io::Cursor::new(broken)).is_err());
}

#[test]
fn the_last_sample_is_kept_off_the_grid() {
    let mut track = TruthTrack::new(0.1);
    for t in [0.0, 0.05, 0.1, 0.13] {
        track.push(&sample(t, t, 0.0, 0.0));
    }
    let times: Vec<f64> = track.finish().iter().map(|r| r.time_s).collect();
    assert_eq!(times, vec![0.0, 0.1, 0.13]);
}
