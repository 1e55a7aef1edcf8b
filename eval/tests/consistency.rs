//! NEES against the truth: a filter whose covariance matches its errors keeps about 95 % of its
//! samples in the χ² band with a mean NEES equal to the degrees of freedom; an overconfident one
//! lies above the band, an over-cautious one below.

use eval::consistency::NeesTrack;
use eval::consistency::integrated_correlation_time;
use eval::{ConsistencyTrack, EstimateSample, TrueSample};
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
        robot_twist: [0.3, 0.0, 0.1],
        robot_twist_cov: [1e-2, 0.0, 0.0, 0.0, 1e-2, 0.0, 0.0, 0.0, 1e-2],
        camera_rate: -0.2,
        camera_rate_var: 1e-2,
    };
    // True yaw just across −π: the error is 0.02 rad, not 2π − 0.02.
    t.push(
        &est,
        &TrueSample {
            stamp_ns: 0,
            pose: [1.0, 2.0, -std::f64::consts::PI + 0.01],
            twist: [0.2, 0.0, 0.1],
            camera_angle: 0.04,
            camera_rate: -0.1,
        },
    );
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
    // Twist: 0.1 m/s off in vx with variance 1e-2 gives NEES 1; γ̇ 0.1 rad/s (5.73°/s) off.
    let twist = s.robot_twist.unwrap();
    assert!((twist.mean_nees - 1.0).abs() < 1e-9, "{twist:?}");
    assert!((twist.last - 0.1).abs() < 1e-12, "{twist:?}");
    let rate = s.camera_rate.unwrap();
    assert!(
        (rate.last - (-0.1f64).to_degrees()).abs() < 1e-9,
        "{rate:?}"
    );
}

/// An AR(1) series e_{k+1} = a·e_k + w_k with a = exp(−Δt/τ): its integrated autocorrelation
/// time is Σ a^k·Δt = Δt·a/(1 − a) ≈ τ − Δt/2. White noise gives about 0, a constant the cap.
#[test]
fn the_correlation_time_of_a_gauss_markov_error_is_its_time_constant() {
    let dt = 0.01f64;
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for tau in [0.05f64, 0.2, 1.0] {
        let a = (-dt / tau).exp();
        let mut e = 0.0;
        let series: Vec<f64> = (0..200_000)
            .map(|_| {
                let w: f64 = StandardNormal.sample(&mut rng);
                e = a * e + w;
                e
            })
            .collect();
        let expected = dt * a / (1.0 - a);
        let got = integrated_correlation_time(&series, dt, 1000);
        assert!(
            (got - expected).abs() < 0.1 * expected + 0.005,
            "τ {tau}: {got} against {expected}"
        );
    }
    let white: Vec<f64> = (0..100_000)
        .map(|_| StandardNormal.sample(&mut rng))
        .collect();
    assert!(integrated_correlation_time(&white, dt, 1000) < 0.002);
    let constant = vec![0.5; 2000];
    assert!((integrated_correlation_time(&constant, dt, 100) - 100.0 * dt * 0.975).abs() < 0.05);
}
