//! NEES against the truth: a filter whose covariance matches its errors keeps about 95 % of its
//! samples in the χ² band with a mean NEES equal to the degrees of freedom; an overconfident one
//! lies above the band, an over-cautious one below.

use eval::consistency::NeesTrack;
use eval::{ConsistencyTrack, EstimateSample};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// Draws correlated 3-D errors with covariance `truth_cov` (via its Cholesky factor `l`) and
/// tracks them against the claimed covariance `claimed`.
fn track_3d(l: [[f64; 3]; 3], claimed: [f64; 9], n: usize) -> eval::NeesStats {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut t = NeesTrack::new(3, (0, 2, 1.0)).unwrap();
    for _ in 0..n {
        let z: [f64; 3] = std::array::from_fn(|_| StandardNormal.sample(&mut rng));
        let e: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| l[i][j] * z[j]).sum());
        t.push(&e, &claimed);
    }
    t.stats()
}

#[test]
fn a_consistent_filter_is_in_the_band_and_its_mean_nees_is_the_dof() {
    // P = L·Lᵀ with correlation between x and θ.
    let l = [[0.1, 0.0, 0.0], [0.02, 0.05, 0.0], [0.01, 0.0, 0.03]];
    let mut p = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            p[i * 3 + j] = (0..3).map(|k| l[i][k] * l[j][k]).sum();
        }
    }
    let s = track_3d(l, p, 20_000);
    assert!((s.mean_nees - 3.0).abs() < 0.1, "{s:?}");
    assert!((s.in_band - 0.95).abs() < 0.01, "{s:?}");
    assert!(
        (s.below_band - 0.025).abs() < 0.006 && (s.above_band - 0.025).abs() < 0.006,
        "{s:?}"
    );
    // A θ σ claimed half its size is inconsistency the track must see (mean NEES > 4).
    let mut half = p;
    for k in 0..3 {
        half[2 * 3 + k] *= 0.5;
        half[k * 3 + 2] *= 0.5;
    }
    let d = track_3d(l, half, 20_000);
    assert!(d.mean_nees > 4.0 && d.above_band > 0.05, "{d:?}");
}

#[test]
fn overconfidence_lies_above_the_band_and_caution_below() {
    let l = [[0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]];
    let p = |v: f64| [v, 0.0, 0.0, 0.0, v, 0.0, 0.0, 0.0, v];
    let over = track_3d(l, p(0.01 / 10.0), 5000);
    assert!(
        over.above_band > 0.5 && (over.mean_nees - 30.0).abs() < 2.0,
        "{over:?}"
    );
    let cautious = track_3d(l, p(0.01 * 10.0), 5000);
    assert!(
        cautious.below_band > 0.25 && (cautious.mean_nees - 0.3).abs() < 0.03,
        "{cautious:?}"
    );
    // A covariance that is not positive-definite counts above the band.
    let mut t = NeesTrack::new(1, (0, 1, 1.0)).unwrap();
    t.push(&[0.1], &[0.0]);
    assert_eq!(t.stats().above_band, 1.0);
}

#[test]
fn the_four_quantities_wrap_angles_and_report_degrees() {
    let mut t = ConsistencyTrack::default();
    let est = EstimateSample {
        robot_pose: [1.0, 2.0, std::f64::consts::PI - 0.01],
        robot_pose_cov: [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4],
        camera_angle: 0.05,
        camera_angle_var: 1e-4,
        camera_heading_var: 2e-4,
    };
    // True yaw just across −π: the error is 0.02 rad, not 2π − 0.02.
    t.push(&est, [1.0, 2.0, -std::f64::consts::PI + 0.01], 0.04);
    let s = t.stats();
    assert!(
        (s.robot_yaw.last - (-0.02f64).to_degrees()).abs() < 1e-9,
        "{s:?}"
    );
    assert!((s.robot_yaw.mean_nees - 4.0).abs() < 1e-6, "{s:?}");
    assert!(
        (s.camera_angle.last - 0.01f64.to_degrees()).abs() < 1e-9,
        "{s:?}"
    );
    // θ + γ: −0.02 + 0.01.
    assert!(
        (s.camera_heading.last - (-0.01f64).to_degrees()).abs() < 1e-9,
        "{s:?}"
    );
    assert!((s.camera_heading.mean_nees - 0.5).abs() < 1e-6, "{s:?}");
    assert_eq!(s.robot_pose.last, 0.0);
}
