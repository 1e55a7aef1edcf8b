//! The SLAM back end's front half: keyframes from camera motion (a turning camera on a still base
//! makes them), and odometry edges whose information comes from the state's covariances, merged or
//! `_NC`.

use planner::graph::Pose2;
use planner::slam::{KeyframeRule, KeyframeSelector, OdometrySample, odometry_edge};
use publishers::msg::state::{SlamSource, State};

const STEP_NS: u64 = 100_000_000;

#[test]
fn a_camera_turning_on_a_still_base_makes_keyframes_at_most_at_2_hz() {
    let mut k = KeyframeSelector::new(KeyframeRule::default());
    let mut made = Vec::new();
    // The base never moves; the camera turns 0.05 rad every 0.1 s for 3 s.
    for i in 0..=30u64 {
        let camera = Pose2::new(1.0, 2.0, 0.05 * i as f64);
        if k.offer(i * STEP_NS, camera) {
            made.push(i);
        }
    }
    // First at once; then whenever 0.5 s passed and the heading changed by > 0.1 rad: 0.5 s =
    // 0.25 rad, so every 5 steps.
    assert_eq!(made, [0, 5, 10, 15, 20, 25, 30]);
}

#[test]
fn a_still_camera_makes_no_keyframe_and_small_motions_accumulate() {
    let mut k = KeyframeSelector::new(KeyframeRule::default());
    assert!(k.offer(0, Pose2::new(0.0, 0.0, 0.0)));
    for i in 1..20u64 {
        assert!(!k.offer(i * STEP_NS, Pose2::new(0.0, 0.0, 0.0)));
    }
    // 0.03 m per second: the keyframe comes once the distance since the last one exceeds 0.1 m.
    let mut first = None;
    for i in 20..100u64 {
        let x = 0.003 * (i - 19) as f64;
        if k.offer(i * STEP_NS, Pose2::new(x, 0.0, 0.0)) {
            first = Some(x);
            break;
        }
    }
    let x = first.expect("a keyframe after 0.1 m");
    assert!(x > 0.1 && x < 0.1 + 0.0031, "keyframe at {x} m");
    // A stamp going backwards never makes one.
    assert!(!k.offer(0, Pose2::new(5.0, 0.0, 0.0)));
}

fn state(
    pose: [f64; 3],
    gamma: f64,
    robot_cov: [f64; 9],
    camera_var: f64,
    source: SlamSource,
) -> State {
    let mut s: State = bytemuck::Zeroable::zeroed();
    s.robot_pose = pose;
    s.camera_angle = gamma;
    s.robot_pose_cov = robot_cov;
    s.merged_pose_cov = robot_cov;
    s.merged_pose_cov[8] += camera_var;
    s.camera_angle_var = camera_var;
    s.slam_source = source as u32;
    s
}

fn diag(x: f64, y: f64, yaw: f64) -> [f64; 9] {
    [x, 0.0, 0.0, 0.0, y, 0.0, 0.0, 0.0, yaw]
}

#[test]
fn merged_and_nc_edges_differ_in_the_yaw_information_only() {
    for (gamma, heading) in [
        (0.0, 0.0),
        (std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2),
    ] {
        let a_m = state(
            [0.0, 0.0, 0.0],
            gamma,
            diag(0.01, 0.01, 0.001),
            0.002,
            SlamSource::Merged,
        );
        let b_m = state(
            [1.0, 0.0, 0.0],
            gamma,
            diag(0.05, 0.02, 0.003),
            0.006,
            SlamSource::Merged,
        );
        let (a, b) = (
            OdometrySample::from_state(&a_m).unwrap(),
            OdometrySample::from_state(&b_m).unwrap(),
        );
        assert_eq!(a.camera.theta, heading);
        let merged = odometry_edge(0, 1, &a, &b).unwrap();
        let nc_a = state(
            [0.0, 0.0, 0.0],
            gamma,
            diag(0.01, 0.01, 0.001),
            0.002,
            SlamSource::RobotWithExactCamera,
        );
        let nc_b = state(
            [1.0, 0.0, 0.0],
            gamma,
            diag(0.05, 0.02, 0.003),
            0.006,
            SlamSource::RobotWithExactCamera,
        );
        let nc = odometry_edge(
            0,
            1,
            &OdometrySample::from_state(&nc_a).unwrap(),
            &OdometrySample::from_state(&nc_b).unwrap(),
        )
        .unwrap();
        // The relative camera motion: 1 m along world x, seen from the first camera frame.
        let m = merged.measurement;
        assert!((m.x - heading.cos()).abs() < 1e-12 && (m.y + heading.sin()).abs() < 1e-12);
        assert_eq!(m, nc.measurement);
        // Yaw: the merged growth is 0.002 + 0.004, the NC one 0.002 only.
        let (im, inc) = (merged.information(), nc.information());
        assert!((im[(2, 2)] - 1.0 / 0.006).abs() < 1e-6, "{im}");
        assert!((inc[(2, 2)] - 1.0 / 0.002).abs() < 1e-6, "{inc}");
        // Translation: the 0.04 m² growth along world x is along the camera's own x at heading 0
        // and along its y at heading π/2.
        let along_x = if heading == 0.0 { (0, 1) } else { (1, 0) };
        assert!(
            (im[(along_x.0, along_x.0)] - 1.0 / 0.04).abs() < 1e-6,
            "{im}"
        );
        assert!(
            (im[(along_x.1, along_x.1)] - 1.0 / 0.01).abs() < 1e-6,
            "{im}"
        );
        assert_eq!(im[(0, 0)], inc[(0, 0)]);
    }
}

#[test]
fn a_shrinking_covariance_gives_the_floor_not_an_invalid_edge() {
    let a = state(
        [0.0, 0.0, 0.0],
        0.0,
        diag(0.5, 0.5, 0.1),
        0.0,
        SlamSource::Merged,
    );
    // After a loop-closure fix the covariance is smaller than before.
    let b = state(
        [0.2, 0.0, 0.0],
        0.0,
        diag(0.01, 0.01, 0.05),
        0.0,
        SlamSource::Merged,
    );
    let edge = odometry_edge(
        3,
        4,
        &OdometrySample::from_state(&a).unwrap(),
        &OdometrySample::from_state(&b).unwrap(),
    )
    .unwrap();
    let i = edge.information();
    for k in 0..3 {
        assert!((i[(k, k)] - 1e6).abs() < 1e-3, "{i}");
    }
    assert_eq!((edge.from, edge.to), (3, 4));
}

#[test]
fn the_edge_covariance_is_in_the_later_keyframes_frame() {
    // The camera turns by π/2 between the keyframes; the position variance grows along world x
    // only. The graph's residual is in the later camera's frame, where world x is its −y axis.
    let a = OdometrySample {
        camera: Pose2::new(0.0, 0.0, 0.0),
        covariance: diag(0.01, 0.01, 0.001),
    };
    let b = OdometrySample {
        camera: Pose2::new(0.5, 0.0, std::f64::consts::FRAC_PI_2),
        covariance: diag(0.05, 0.01 + 1e-6, 0.002),
    };
    let i = odometry_edge(0, 1, &a, &b)
        .unwrap()
        .information()
        .clone_owned();
    assert!((i[(1, 1)] - 1.0 / 0.04).abs() < 1e-6, "{i}");
    assert!((i[(0, 0)] - 1.0 / 1e-6).abs() < 1e-3, "{i}");
    assert!((i[(2, 2)] - 1.0 / 0.001).abs() < 1e-6, "{i}");
}
