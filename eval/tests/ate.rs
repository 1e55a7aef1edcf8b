//! ATE against hand-computed answers: rigid copies vanish, known offsets give their RMSE, scale is
//! not corrected, association follows the TUM tool.

use eval::ate::{AteError, DEFAULT_MAX_DIFFERENCE_S, associate, ate};
use eval::tum::TumPose;
use nalgebra::{Rotation3, Vector3};

fn pose(t: f64, p: [f64; 3]) -> TumPose {
    TumPose {
        t,
        p,
        q: [0.0, 0.0, 0.0, 1.0],
    }
}

fn traj(points: &[[f64; 3]]) -> Vec<TumPose> {
    points
        .iter()
        .enumerate()
        .map(|(i, &p)| pose(i as f64 * 0.1, p))
        .collect()
}

fn moved(poses: &[TumPose], axis: [f64; 3], angle: f64, shift: [f64; 3]) -> Vec<TumPose> {
    let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(Vector3::from(axis)), angle);
    poses
        .iter()
        .map(|x| {
            let p = r * Vector3::from(x.p) + Vector3::from(shift);
            pose(x.t, [p.x, p.y, p.z])
        })
        .collect()
}

#[test]
fn rigidly_moved_copy_has_zero_error() {
    // Not coplanar, so the full 3-D rotation is determined.
    let truth = traj(&[
        [0.0, 0.0, 0.0],
        [1.0, 0.2, 0.1],
        [2.0, 1.5, -0.3],
        [0.5, 3.0, 0.7],
        [-1.0, 2.0, 0.2],
        [-0.7, 0.4, 1.1],
    ]);
    let est = moved(&truth, [0.3, -0.5, 0.8], 2.1, [4.0, -3.0, 1.5]);
    let s = ate(&truth, &est, DEFAULT_MAX_DIFFERENCE_S).unwrap();
    assert_eq!(s.matched, 6);
    assert!(s.rmse < 1e-9, "rmse {}", s.rmse);
    assert!(s.max < 1e-9);

    // A planar trajectory turned about z (the robot's case), including a near-half turn.
    let flat = traj(&[
        [0.0, 0.0, 0.0],
        [3.0, 0.0, 0.0],
        [3.0, 2.0, 0.0],
        [1.0, 4.0, 0.0],
    ]);
    let est = moved(&flat, [0.0, 0.0, 1.0], 3.1, [-2.0, 7.0, 0.0]);
    assert!(ate(&flat, &est, 0.02).unwrap().rmse < 1e-9);
}

#[test]
fn known_offsets_give_hand_computed_statistics() {
    // Square corners plus centre; x-offsets c = 0.1·(1,−1,−1,1,0) + 0.05·(1,1,1,1,−4) are
    // orthogonal to 1, x̃ and ỹ, so the cross-covariance stays 4·I: the best fit is the identity
    // and the residuals are |c| = 0.15, 0.05, 0.05, 0.15, 0.2.
    // SSE = 0.09, RMSE = √(0.09/5) = √0.018, mean 0.12, median 0.15, max 0.2, min 0.05.
    let g = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [0.0, 2.0, 0.0],
        [2.0, 2.0, 0.0],
        [1.0, 1.0, 0.0],
    ];
    let c = [0.15, -0.05, -0.05, 0.15, -0.2];
    let truth = traj(&g);
    let offset: Vec<[f64; 3]> = g
        .iter()
        .zip(c)
        .map(|(p, c)| [p[0] + c, p[1], p[2]])
        .collect();
    // A rigid motion on top must not change the answer.
    let est = moved(&traj(&offset), [0.0, 0.0, 1.0], -0.7, [10.0, 5.0, 0.0]);
    let s = ate(&truth, &est, 0.02).unwrap();
    assert_eq!(s.matched, 5);
    assert!((s.rmse - 0.018f64.sqrt()).abs() < 1e-12, "rmse {}", s.rmse);
    assert!((s.sse - 0.09).abs() < 1e-12);
    assert!((s.mean - 0.12).abs() < 1e-12);
    assert!((s.median - 0.15).abs() < 1e-12);
    assert!((s.max - 0.2).abs() < 1e-12);
    assert!((s.min - 0.05).abs() < 1e-12);
    // std = √(mean of squares − mean²) = √(0.018 − 0.0144) = 0.06.
    assert!((s.std - 0.06).abs() < 1e-12);
}

#[test]
fn scale_is_not_corrected() {
    // est = 1.1·truth: the fit is R = I, t = −0.1·centroid, residual 0.1·‖gᵢ − ḡ‖ = 0.1·√2 for
    // every corner of the 2 m square. A Sim(3) fit would give 0.
    let truth = traj(&[
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 2.0, 0.0],
        [0.0, 2.0, 0.0],
    ]);
    let scaled: Vec<[f64; 3]> = truth
        .iter()
        .map(|x| [1.1 * x.p[0], 1.1 * x.p[1], 0.0])
        .collect();
    let est = moved(&traj(&scaled), [0.0, 0.0, 1.0], 1.0, [1.0, 2.0, 0.0]);
    let s = ate(&truth, &est, 0.02).unwrap();
    let expected = 0.1 * 2f64.sqrt();
    assert!((s.rmse - expected).abs() < 1e-12, "rmse {}", s.rmse);
    assert!((s.max - expected).abs() < 1e-12);
}

#[test]
fn association_with_jittered_timestamps() {
    // Truth at 10 Hz; estimates jittered by < 0.01 s match their own truth pose, one stamp halfway
    // between two truth poses (0.05 s from both) matches nothing.
    let truth: Vec<TumPose> = (0..10)
        .map(|i| pose(i as f64 * 0.1, [i as f64, 0.0, 0.0]))
        .collect();
    let jitter = [0.004, -0.009, 0.0, 0.007, -0.003];
    let mut est: Vec<TumPose> = jitter
        .iter()
        .enumerate()
        .map(|(k, j)| {
            let i = 2 * k; // truth poses 0, 2, 4, 6, 8
            pose(i as f64 * 0.1 + j, [i as f64, 0.0, 0.0])
        })
        .collect();
    est.push(pose(0.55, [99.0, 0.0, 0.0]));
    est.reverse(); // association must not need sorted input
    let m = associate(&truth, &est, 0.02).unwrap();
    let pairs: Vec<(usize, f64)> = m.iter().map(|a| (a.truth, est[a.estimate].p[0])).collect();
    assert_eq!(
        pairs,
        vec![(0, 0.0), (2, 2.0), (4, 4.0), (6, 6.0), (8, 8.0)]
    );
    let s = ate(&truth, &est, 0.02).unwrap();
    assert_eq!(s.matched, 5);
    assert!(s.rmse < 1e-9);

    // The stricter evo default (0.01 s) still keeps the 0.009 s jitter; 0.005 s drops two.
    assert_eq!(associate(&truth, &est, 0.01).unwrap().len(), 5);
    assert_eq!(associate(&truth, &est, 0.005).unwrap().len(), 3);
}

#[test]
fn each_pose_is_used_once_closest_first() {
    // Two estimates near truth 1.0: the closer (0.995) takes it; the other (1.012) is then
    // 0.088 s from truth 1.1, outside 0.02, so it stays unmatched.
    let truth = vec![pose(1.0, [0.0; 3]), pose(1.1, [1.0, 0.0, 0.0])];
    let est = vec![pose(1.012, [5.0, 0.0, 0.0]), pose(0.995, [0.0; 3])];
    let m = associate(&truth, &est, 0.02).unwrap();
    assert_eq!(m.len(), 1);
    assert_eq!((m[0].truth, m[0].estimate), (0, 1));
}

#[test]
fn bad_input_is_an_error() {
    let truth = traj(&[[0.0; 3], [1.0, 0.0, 0.0]]);
    let late: Vec<TumPose> = truth.iter().map(|x| pose(x.t + 5.0, x.p)).collect();
    assert!(matches!(
        ate(&truth, &late, 0.02),
        Err(AteError::NoMatches { .. })
    ));
    assert!(matches!(
        ate(&truth, &[], 0.02),
        Err(AteError::NoMatches { .. })
    ));
    assert!(matches!(
        ate(&truth, &truth, 0.0),
        Err(AteError::MaxDifference(_))
    ));
    assert!(matches!(
        ate(&truth, &truth, f64::NAN),
        Err(AteError::MaxDifference(_))
    ));
    let mut bad = truth.clone();
    bad[1].p[2] = f64::INFINITY;
    assert!(matches!(
        ate(&truth, &bad, 0.02),
        Err(AteError::NonFinite { index: 1, .. })
    ));
    // One matched pose: trivially aligned, not a panic.
    assert_eq!(ate(&truth[..1], &late[..1], 10.0).unwrap().rmse, 0.0);
}
