//! Edges against the truth: exact edges have zero error, edges perturbed by their own claimed
//! covariance are χ²(3)-consistent, an overconfident claim lies above the band, and a closure
//! off by more than 0.2 m is counted as wrong.

use eval::TumPose;
use eval::edges::{EdgeRow, edge_consistency, read_edges_csv, residual, truth_at};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn pose(t: f64, x: f64, y: f64, yaw: f64) -> TumPose {
    let h = 0.5 * yaw;
    TumPose {
        t,
        p: [x, y, 0.0],
        q: [0.0, 0.0, h.sin(), h.cos()],
    }
}

/// A circle of radius 3 m in 60 s at 100 Hz, camera looking along the path plus a slow sweep.
fn truth() -> Vec<TumPose> {
    (0..=6000)
        .map(|k| {
            let t = k as f64 * 0.01;
            let a = t * std::f64::consts::TAU / 60.0;
            pose(
                t,
                3.0 * a.cos(),
                3.0 * a.sin(),
                model::angle::wrap(a + 1.6 + 0.5 * (0.3 * t).sin()),
            )
        })
        .collect()
}

/// The true relative pose between the camera at `a` and at `b`.
fn between(truth: &[TumPose], a: f64, b: f64) -> [f64; 3] {
    let (xi, xj) = (truth_at(truth, a).unwrap(), truth_at(truth, b).unwrap());
    let (s, c) = xi[2].sin_cos();
    let (dx, dy) = (xj[0] - xi[0], xj[1] - xi[1]);
    [
        c * dx + s * dy,
        -s * dx + c * dy,
        model::angle::wrap(xj[2] - xi[2]),
    ]
}

/// Odometry edges every 0.533 s (off the 10 ms grid), each perturbed by noise of σ `actual`
/// (x, y, θ) and claiming σ `claimed`.
fn edges(truth: &[TumPose], actual: [f64; 3], claimed: [f64; 3], seed: u64) -> Vec<EdgeRow> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let stamps: Vec<f64> = (0..110).map(|k| 0.005 + k as f64 * 0.533).collect();
    stamps
        .windows(2)
        .map(|w| {
            let mut z = between(truth, w[0], w[1]);
            for i in 0..3 {
                let n: f64 = StandardNormal.sample(&mut rng);
                z[i] += actual[i] * n;
            }
            EdgeRow {
                closure: false,
                from_stamp_s: w[0],
                to_stamp_s: w[1],
                z,
                info: [
                    1.0 / (claimed[0] * claimed[0]),
                    0.0,
                    0.0,
                    1.0 / (claimed[1] * claimed[1]),
                    0.0,
                    1.0 / (claimed[2] * claimed[2]),
                ],
            }
        })
        .collect()
}

#[test]
fn exact_edges_have_no_error_and_truth_is_interpolated_between_samples() {
    let truth = truth();
    let e = edges(&truth, [0.0; 3], [0.01, 0.01, 0.01], 1);
    for row in &e {
        let r = residual(
            truth_at(&truth, row.from_stamp_s).unwrap(),
            truth_at(&truth, row.to_stamp_s).unwrap(),
            row.z,
        );
        assert!(r.iter().all(|v| v.abs() < 1e-12), "{r:?}");
    }
    let s = edge_consistency(&e, &truth);
    assert_eq!((s.odometry.samples, s.unmatched), (109, 0));
    assert!(
        s.odometry.mean_nees < 1e-15 && s.closure_precision.is_none(),
        "{s:?}"
    );
    // Between samples the pose is interpolated, so it is near (not at) the neighbours.
    let p = truth_at(&truth, 10.005).unwrap();
    let (a, b) = (
        truth_at(&truth, 10.0).unwrap(),
        truth_at(&truth, 10.01).unwrap(),
    );
    assert!((p[0] - 0.5 * (a[0] + b[0])).abs() < 1e-12);
    assert!(truth_at(&truth, 61.0).is_none() && truth_at(&truth, -1.0).is_none());
}

#[test]
fn edges_noisy_as_they_claim_are_consistent_and_overconfident_ones_are_not() {
    let truth = truth();
    let sigma = [0.01, 0.02, 0.005];
    let mut all = Vec::new();
    for seed in 0..40 {
        all.extend(edges(&truth, sigma, sigma, seed));
    }
    let s = edge_consistency(&all, &truth).odometry;
    assert!(
        (s.mean_nees - 3.0).abs() < 0.25 && (s.in_band - 0.95).abs() < 0.02,
        "{s:?}"
    );
    let over: Vec<EdgeRow> = (0..10)
        .flat_map(|seed| edges(&truth, sigma, [0.001, 0.002, 0.0005], seed))
        .collect();
    let o = edge_consistency(&over, &truth).odometry;
    assert!(o.above_band > 0.9 && o.mean_nees > 200.0, "{o:?}");
}

#[test]
fn a_closure_off_by_half_a_metre_is_wrong_and_one_off_by_a_centimetre_right() {
    let truth = truth();
    let mut good = EdgeRow {
        closure: true,
        from_stamp_s: 1.0,
        to_stamp_s: 59.0,
        z: between(&truth, 1.0, 59.0),
        info: [1e4, 0.0, 0.0, 1e4, 0.0, 1e4],
    };
    good.z[0] += 0.01;
    let mut bad = good;
    bad.z[1] += 0.5;
    let s = edge_consistency(&[good, bad], &truth);
    assert_eq!(s.closure_precision, Some(0.5));
    assert_eq!(s.closures.samples, 2);
    assert!((s.closures.max - 0.01f64.hypot(0.5)).abs() < 1e-9, "{s:?}");
}

#[test]
fn edges_csv_as_the_planner_writes_it_is_read_back() {
    let text = "kind,from,to,from_stamp_s,to_stamp_s,dx,dy,dtheta,info_xx,info_xy,info_xt,info_yy,info_yt,info_tt\n\
                odometry,0,1,0.100000000,0.633000000,0.25,-0.01,0.1,10000.0,1.5,0.0,20000.0,0.0,400.0\n\
                closure,7,2,3.733000000,1.200000000,-1.0,0.5,3.1,2500.0,0.0,0.0,2500.0,0.0,100.0\n";
    let rows = read_edges_csv(text.as_bytes()).unwrap();
    assert_eq!(rows.len(), 2);
    assert!(!rows[0].closure && rows[1].closure);
    assert_eq!(rows[0].info, [10000.0, 1.5, 0.0, 20000.0, 0.0, 400.0]);
    assert_eq!((rows[1].from_stamp_s, rows[1].z[2]), (3.733, 3.1));
    assert!(read_edges_csv("kind,from\nodometry,0\n".as_bytes()).is_err());
}
