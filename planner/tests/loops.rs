//! Loop-closure detection: appearance ranking, short-term memory, geometric verification against
//! perceptual aliasing, degenerate inputs and seed determinism, on synthesised camera frames.

use bytemuck::Zeroable;
use planner::graph::Pose2;
use planner::loops::{
    LoopError, PlaceIndex, Rejection, Signature, Verification, VerifySettings, verify,
};
use publishers::msg::camera::{CAMERA_MAX_FEATURES, CameraFrame};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const FOV: f64 = 69.4 * std::f64::consts::PI / 180.0;

/// A place: world points with their visual words.
struct Place {
    points: Vec<(u32, [f64; 2])>,
}

/// `n` points ahead of the origin, words drawn from `words` (a small range, so words repeat).
fn place(seed: u64, n: usize, words: std::ops::Range<u32>) -> Place {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let points = (0..n)
        .map(|_| {
            let w = rng.random_range(words.clone());
            (w, [rng.random_range(1.8..3.5), rng.random_range(-0.8..0.8)])
        })
        .collect();
    Place { points }
}

/// The same words as `p` but every point moved somewhere else in the same region.
fn aliased(p: &Place, seed: u64) -> Place {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let points = p
        .points
        .iter()
        .map(|&(w, _)| (w, [rng.random_range(1.8..3.5), rng.random_range(-0.8..0.8)]))
        .collect();
    Place { points }
}

/// The camera frame seen from `pose`, with σ = 1 cm position noise per axis, FOV and depth limits.
fn view(p: &Place, pose: Pose2, seed: u64) -> CameraFrame {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.01).unwrap();
    let mut frame = CameraFrame::zeroed();
    frame.fov = FOV;
    frame.depth_min = 0.4;
    frame.depth_max = 4.0;
    let inv = pose.inverse();
    let mut n = 0;
    for &(word, w) in &p.points {
        let c = inv.compose(&Pose2::new(w[0], w[1], 0.0));
        let (x, y) = (c.x + noise.sample(&mut rng), c.y + noise.sample(&mut rng));
        let (bearing, depth) = (y.atan2(x), x.hypot(y));
        if bearing.abs() <= 0.5 * FOV && (0.4..=4.0).contains(&depth) && n < CAMERA_MAX_FEATURES {
            frame.feature_word[n] = word;
            frame.feature_bearing[n] = bearing;
            frame.feature_depth[n] = depth;
            n += 1;
        }
    }
    frame.feature_count = n as u32;
    frame
}

/// The query pose of the revisit: 0.3 m and 0.2 rad from the first visit.
fn revisit_pose() -> Pose2 {
    Pose2::new(0.3 * 0.5_f64.cos(), 0.3 * 0.5_f64.sin(), 0.2)
}

/// Place A (node 4) among distractors, plus its aliased twin (node 7).
fn scene() -> (PlaceIndex, Signature, Signature, Signature) {
    let a = place(1, 150, 0..100);
    let twin = aliased(&a, 2);
    let first = Signature::from_frame(&view(&a, Pose2::IDENTITY, 10));
    let alias = Signature::from_frame(&view(&twin, Pose2::IDENTITY, 11));
    let query = Signature::from_frame(&view(&a, revisit_pose(), 12));
    let mut index = PlaceIndex::new();
    for id in 0..10u32 {
        let sig = match id {
            4 => first.clone(),
            7 => alias.clone(),
            _ => Signature::from_frame(&view(
                &place(100 + u64::from(id), 150, 0..1000),
                Pose2::IDENTITY,
                20 + u64::from(id),
            )),
        };
        index.add(id, &sig).unwrap();
    }
    (index, query, first, alias)
}

#[test]
fn revisit_ranks_true_place_first_and_verify_recovers_transform() {
    let (index, query, first, _) = scene();
    let ranked = index.query(&query, 0);
    eprintln!("ranking: {ranked:?}");
    // The twin ties on appearance; the tie goes to the lower id, the true place.
    assert_eq!(ranked[0].0, 4, "{ranked:?}");
    // The true place and its look-alike share the vocabulary; both beat every distractor.
    let top2: Vec<u32> = ranked.iter().take(2).map(|r| r.0).collect();
    assert!(top2.contains(&4) && top2.contains(&7), "{ranked:?}");
    assert!(ranked[2].1 < 0.5 * ranked[1].1, "{ranked:?}");

    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let v = verify(&query, &first, &VerifySettings::default(), &mut rng).unwrap();
    let m = v.accepted().unwrap_or_else(|| panic!("rejected: {v:?}"));
    let truth = revisit_pose();
    let (ex, ey) = (m.transform.x - truth.x, m.transform.y - truth.y);
    let eth = (m.transform.theta - truth.theta).abs().to_degrees();
    eprintln!(
        "inliers {}/{} pairs, error {:.4} m {:.4}°, rms {:.4} m, σ (x, y, θ°) = ({:.4}, {:.4}, {:.4})",
        m.inliers,
        m.correspondences,
        ex.hypot(ey),
        eth,
        m.rms,
        m.covariance[(0, 0)].sqrt(),
        m.covariance[(1, 1)].sqrt(),
        m.covariance[(2, 2)].sqrt().to_degrees()
    );
    assert!(m.inliers >= 15);
    assert!(ex.abs() < 0.02 && ey.abs() < 0.02, "{ex} {ey}");
    assert!(eth < 1.0, "{eth}");
    // The covariance is a real, positive-definite estimate of the same order as the error.
    assert!(m.covariance.cholesky().is_some());
    assert!(m.covariance[(0, 0)].sqrt() < 0.02 && m.covariance[(0, 0)].sqrt() > 1e-4);
}

#[test]
fn ranking_prefers_the_true_place_over_distractors_without_its_twin() {
    let a = place(1, 150, 0..100);
    let mut index = PlaceIndex::new();
    for id in 0..10u32 {
        let p = if id == 4 {
            view(&a, Pose2::IDENTITY, 10)
        } else {
            view(
                &place(100 + u64::from(id), 150, 0..1000),
                Pose2::IDENTITY,
                20,
            )
        };
        index.add(id, &Signature::from_frame(&p)).unwrap();
    }
    let query = Signature::from_frame(&view(&a, revisit_pose(), 12));
    let ranked = index.query(&query, 0);
    assert_eq!(ranked[0].0, 4, "{ranked:?}");
    assert!(ranked[0].1 > 0.8, "{ranked:?}");
}

#[test]
fn aliased_place_scores_high_but_fails_verification() {
    let (index, query, _, alias) = scene();
    let ranked = index.query(&query, 0);
    let score = ranked.iter().find(|r| r.0 == 7).unwrap().1;
    eprintln!("alias appearance score {score:.3}");
    assert!(score > 0.8, "{ranked:?}");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let v = verify(&query, &alias, &VerifySettings::default(), &mut rng).unwrap();
    eprintln!("alias verification {v:?}");
    match v {
        Verification::Rejected(Rejection::TooFewInliers { inliers, .. }) => assert!(inliers < 15),
        other => panic!("aliased place not rejected for inliers: {other:?}"),
    }
}

#[test]
fn short_term_memory_is_never_a_candidate() {
    let a = place(3, 80, 0..100);
    let sig = Signature::from_frame(&view(&a, Pose2::IDENTITY, 1));
    let mut index = PlaceIndex::new();
    // Ids out of numeric order: recency is insertion order, not id order.
    let ids = [50u32, 3, 9, 1, 40, 2, 8, 7, 30, 0, 11, 5];
    for id in ids {
        index.add(id, &sig).unwrap();
    }
    let ranked = index.query(&sig, 5);
    let mut got: Vec<u32> = ranked.iter().map(|r| r.0).collect();
    got.sort_unstable();
    let mut want = ids[..7].to_vec();
    want.sort_unstable();
    assert_eq!(got, want);
    // Equal scores: ascending id.
    assert!(ranked.windows(2).all(|w| w[0].0 < w[1].0), "{ranked:?}");
    assert!(index.query(&sig, ids.len()).is_empty());
    assert!(index.query(&sig, usize::MAX).is_empty());
    assert_eq!(
        index.add(3, &sig),
        Err(LoopError::DuplicateNode { node: 3 })
    );
}

#[test]
fn too_few_or_bad_features_are_rejected_without_panic() {
    let settings = VerifySettings::default();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let a = place(5, 10, 0..5);
    let few = Signature::from_frame(&view(&a, Pose2::IDENTITY, 1));
    let empty = Signature::default();
    for (q, c) in [(&few, &few), (&empty, &empty), (&few, &empty)] {
        let v = verify(q, c, &settings, &mut rng).unwrap();
        assert!(
            matches!(v, Verification::Rejected(Rejection::TooFewFeatures { .. })),
            "{v:?}"
        );
    }
    // Non-finite or non-positive depths are dropped; a claimed count past capacity is clamped.
    let mut frame = view(&place(6, 40, 0..10), Pose2::IDENTITY, 2);
    frame.feature_depth[0] = f64::NAN;
    frame.feature_bearing[1] = f64::INFINITY;
    frame.feature_depth[2] = -1.0;
    frame.feature_count = u32::MAX;
    let sig = Signature::from_frame(&frame);
    assert!(
        sig.features()
            .iter()
            .all(|f| f.point.iter().all(|c| c.is_finite()))
    );
    let _ = verify(&sig, &sig, &settings, &mut rng).unwrap();
    // All features at one point: no rotation information.
    let same = Signature::from_points((0..30).map(|i| (i, [1.0, 0.0])));
    let v = verify(&same, &same, &settings, &mut rng).unwrap();
    assert!(v.accepted().is_none(), "{v:?}");
    // Words in common but none repeated with the same geometry.
    let lone = Signature::from_points((0..30).map(|i| (i % 2, [1.0 + f64::from(i), 0.0])));
    let v = verify(&lone, &lone, &settings, &mut rng).unwrap();
    assert!(
        matches!(
            v,
            Verification::Rejected(Rejection::TooFewCorrespondences { .. })
        ),
        "{v:?}"
    );
    let mut index = PlaceIndex::new();
    index.add(0, &empty).unwrap();
    assert!(index.query(&empty, 0).is_empty());
    assert!(index.query(&few, 0).is_empty());
    // Bad settings are an error, not a panic.
    for bad in [
        VerifySettings {
            inlier_distance: f64::NAN,
            ..settings
        },
        VerifySettings {
            min_inliers: 2,
            ..settings
        },
        VerifySettings {
            iterations: 0,
            ..settings
        },
    ] {
        assert!(matches!(
            verify(&few, &few, &bad, &mut rng),
            Err(LoopError::BadSettings { .. })
        ));
    }
}

#[test]
fn same_seed_gives_bit_identical_results() {
    let (index, query, first, alias) = scene();
    let run = |seed: u64| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let s = VerifySettings::default();
        (
            verify(&query, &first, &s, &mut rng).unwrap(),
            verify(&query, &alias, &s, &mut rng).unwrap(),
        )
    };
    let bits = |v: &Verification| {
        v.accepted().map(|m| {
            let mut b = vec![m.transform.x, m.transform.y, m.transform.theta, m.rms];
            b.extend(m.covariance.iter());
            (m.inliers, b.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
        })
    };
    let (a1, b1) = run(42);
    let (a2, b2) = run(42);
    assert!(bits(&a1).is_some());
    assert_eq!(bits(&a1), bits(&a2));
    assert_eq!(b1, b2);
    let q1: Vec<(u32, u64)> = index
        .query(&query, 2)
        .iter()
        .map(|r| (r.0, r.1.to_bits()))
        .collect();
    let q2: Vec<(u32, u64)> = index
        .query(&query, 2)
        .iter()
        .map(|r| (r.0, r.1.to_bits()))
        .collect();
    assert_eq!(q1, q2);
}
