//! ICP scan matching on analytically ray-cast synthetic scans: accuracy, typed failures,
//! determinism and covariance behaviour.

use bytemuck::Zeroable;
use planner::icp::{Icp, IcpSettings, IcpStatus, ScanPoints, Se2, to_odometry};
use publishers::msg::scan::{SCAN_BEAMS, Scan};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

type Segment = [[f64; 2]; 2];

// The counting allocator lives with the synthetic scans; `align` must make no allocation.
mod synthetic;
use synthetic::allocations;

/// An irregular room with a box, a slanted cabinet and a pillar.
fn room() -> Vec<Segment> {
    let mut s = vec![];
    let mut poly = |pts: &[[f64; 2]]| {
        for k in 0..pts.len() {
            s.push([pts[k], pts[(k + 1) % pts.len()]]);
        }
    };
    poly(&[
        [-4.0, -3.0],
        [5.0, -3.0],
        [5.0, 1.0],
        [3.5, 1.0],
        [3.5, 3.5],
        [-4.0, 3.5],
    ]);
    poly(&[[1.0, 1.0], [1.8, 1.0], [1.8, 1.6], [1.0, 1.6]]);
    poly(&[[-2.5, -1.5], [-1.8, -2.2], [-1.4, -1.8], [-2.1, -1.1]]);
    poly(&[[2.5, -1.2], [2.8, -1.2], [2.8, -0.9], [2.5, -0.9]]);
    s
}

/// Two parallel walls 2 m apart, far longer than the range.
fn corridor() -> Vec<Segment> {
    vec![
        [[-500.0, 1.0], [500.0, 1.0]],
        [[-500.0, -1.0], [500.0, -1.0]],
    ]
}

/// A 360-beam scan from `pose` (world), ranges with Gaussian noise `sigma`, +∞ beyond 12 m.
fn scan(world: &[Segment], pose: Se2, sigma: f64, seed: u64) -> Scan {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, sigma.max(1e-300)).unwrap();
    let mut out = Scan::zeroed();
    out.angle_min = -std::f64::consts::PI;
    out.angle_increment = std::f64::consts::TAU / SCAN_BEAMS as f64;
    out.range_min = 0.05;
    out.range_max = 12.0;
    out.count = SCAN_BEAMS as u32;
    for i in 0..SCAN_BEAMS {
        let (dy, dx) = (pose.theta + out.bearing(i)).sin_cos();
        let mut best = f64::INFINITY;
        for [a, b] in world {
            // Solve pose + t·d = a + u·(b − a).
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let den = dx * ey - dy * ex;
            if den.abs() < 1e-12 {
                continue;
            }
            let (wx, wy) = (a[0] - pose.x, a[1] - pose.y);
            let t = (wx * ey - wy * ex) / den;
            let u = (wx * dy - wy * dx) / den;
            if t > 0.0 && (0.0..=1.0).contains(&u) {
                best = best.min(t);
            }
        }
        let r = best
            + if sigma > 0.0 {
                noise.sample(&mut rng)
            } else {
                0.0
            };
        out.ranges[i] = if r <= out.range_max { r } else { f64::INFINITY };
    }
    out
}

fn points(world: &[Segment], pose: Se2, sigma: f64, seed: u64) -> ScanPoints {
    ScanPoints::from_scan(&scan(world, pose, sigma, seed))
}

const START: Se2 = Se2 {
    x: 0.3,
    y: -0.2,
    theta: 0.1,
};

/// Known motions up to 0.3 m and 0.2 rad.
fn motions() -> Vec<Se2> {
    vec![
        Se2::new(0.0, 0.0, 0.0),
        Se2::new(0.3, 0.0, 0.0),
        Se2::new(0.0, -0.3, 0.0),
        Se2::new(0.0, 0.0, 0.2),
        Se2::new(0.2, 0.2, -0.2),
        Se2::new(-0.21, 0.21, 0.15),
        Se2::new(0.1, -0.25, -0.1),
        Se2::new(-0.3, -0.05, 0.2),
    ]
}

/// The prior is the truth off by a state-estimate-sized error (5 cm, 3°).
fn prior_of(truth: Se2, k: usize) -> Se2 {
    let sign = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
    truth.compose(&Se2::new(0.04 * sign, -0.03, 0.05 * sign))
}

#[test]
fn icp_recovers_known_motions_in_a_room() {
    let icp = Icp::default();
    let world = room();
    let reference = points(&world, START, 0.01, 1);
    let (mut worst_t, mut worst_r) = (0.0f64, 0.0f64);
    for (k, truth) in motions().into_iter().enumerate() {
        let current = points(&world, START.compose(&truth), 0.01, 100 + k as u64);
        let res = icp.align(&reference, &current, prior_of(truth, k));
        assert_eq!(res.status, IcpStatus::Converged, "motion {k}: {res:?}");
        let err = truth.inverse().compose(&res.transform);
        let (et, er) = (err.x.hypot(err.y), err.theta.abs());
        eprintln!(
            "motion {k}: error {:.2} mm {:.4}°, {} iterations, inliers {:.2}, eigen ratio {:.3}, σθ {:.2e}",
            et * 1e3,
            er.to_degrees(),
            res.iterations,
            res.inlier_ratio,
            res.eigen_ratio,
            res.covariance[(2, 2)].sqrt()
        );
        worst_t = worst_t.max(et);
        worst_r = worst_r.max(er);
        assert!(et < 0.01, "motion {k}: translation error {et} m");
        assert!(
            er < 0.5f64.to_radians(),
            "motion {k}: rotation error {er} rad"
        );
        // Error in standard deviations of the claimed covariance (reported, not asserted: the
        // σ²(JᵀJ)⁻¹ form ignores the noise of the reference lines and is optimistic).
        let z = [err.x, err.y, err.theta]
            .iter()
            .enumerate()
            .map(|(a, e)| e.abs() / res.covariance[(a, a)].sqrt())
            .fold(0.0f64, f64::max);
        eprintln!("motion {k}: worst |error|/σ {z:.1}");
        let odo = to_odometry(&res, 0.1, 1_000).expect("converged result gives odometry");
        assert_eq!(odo.header.stamp_ns, 1_000);
    }
    eprintln!(
        "worst: {:.2} mm, {:.4}°",
        worst_t * 1e3,
        worst_r.to_degrees()
    );
}

#[test]
fn icp_flags_a_featureless_corridor_as_degenerate() {
    let icp = Icp::default();
    let world = corridor();
    let truth = Se2::new(0.2, 0.05, 0.05);
    let reference = points(&world, Se2::IDENTITY, 0.01, 7);
    let current = points(&world, truth, 0.01, 8);
    let res = icp.align(&reference, &current, Se2::IDENTITY);
    eprintln!(
        "corridor: {:?}, σx {:.3e} σy {:.3e}",
        res.status,
        res.covariance[(0, 0)].sqrt(),
        res.covariance[(1, 1)].sqrt()
    );
    assert!(
        matches!(res.status, IcpStatus::Degenerate { .. }),
        "{res:?}"
    );
    assert!(!res.is_converged());
    assert!(to_odometry(&res, 0.1, 0).is_none());
    // Along the corridor the fit knows far less than across it.
    assert!(res.covariance[(0, 0)] > 100.0 * res.covariance[(1, 1)]);
}

#[test]
fn icp_flags_too_few_points() {
    let icp = Icp::default();
    let world = room();
    let mut sparse = scan(&world, START, 0.01, 3);
    // Keep 12 beams, mark the rest "no return"; sprinkle in NaN too, which must be skipped.
    for (i, r) in sparse.ranges.iter_mut().enumerate() {
        if !i.is_multiple_of(30) {
            *r = if i.is_multiple_of(7) {
                f64::NAN
            } else {
                f64::INFINITY
            };
        }
    }
    let few = ScanPoints::from_scan(&sparse);
    assert_eq!(few.len(), 12);
    let full = points(&world, START, 0.01, 4);
    for (a, b) in [(&few, &full), (&full, &few)] {
        let res = icp.align(a, b, Se2::IDENTITY);
        assert!(
            matches!(res.status, IcpStatus::TooFewPoints { .. }),
            "{res:?}"
        );
        assert!(to_odometry(&res, 0.1, 0).is_none());
    }
    let empty = ScanPoints::new();
    let res = icp.align(&empty, &empty, Se2::IDENTITY);
    assert!(matches!(res.status, IcpStatus::TooFewPoints { .. }));
    let res = icp.align(&full, &full, Se2::new(f64::NAN, 0.0, 0.0));
    assert_eq!(res.status, IcpStatus::InvalidPrior);
}

#[test]
fn icp_flags_a_correction_beyond_the_cap() {
    let icp = Icp::new(IcpSettings {
        max_translation_correction: 0.02,
        max_rotation_correction: 0.01,
        ..IcpSettings::default()
    })
    .unwrap();
    let world = room();
    let truth = Se2::new(0.2, 0.1, 0.1);
    let reference = points(&world, START, 0.01, 5);
    let current = points(&world, START.compose(&truth), 0.01, 6);
    // The prior is 5 cm and 0.05 rad off: the match finds the truth, which the cap refuses.
    let res = icp.align(&reference, &current, prior_of(truth, 0));
    assert!(
        matches!(res.status, IcpStatus::CorrectionTooLarge { .. }),
        "{res:?}"
    );
    assert!(to_odometry(&res, 0.1, 0).is_none());
    // Under the default caps the same match converges.
    let res = Icp::default().align(&reference, &current, prior_of(truth, 0));
    assert_eq!(res.status, IcpStatus::Converged);
}

#[test]
fn icp_is_bit_identical_between_runs() {
    let world = room();
    let truth = Se2::new(0.2, 0.2, -0.2);
    let run = || {
        let icp = Icp::default();
        let reference = points(&world, START, 0.01, 11);
        let current = points(&world, START.compose(&truth), 0.01, 12);
        let res = icp.align(&reference, &current, prior_of(truth, 1));
        let odo = to_odometry(&res, 0.05, 42).unwrap();
        let mut bits = vec![
            res.transform.x.to_bits(),
            res.transform.y.to_bits(),
            res.transform.theta.to_bits(),
            res.inlier_ratio.to_bits(),
            res.rms_residual.to_bits(),
            res.iterations as u64,
        ];
        bits.extend(res.covariance.iter().map(|v| v.to_bits()));
        bits.extend(odo.twist.iter().chain(&odo.twist_cov).map(|v| v.to_bits()));
        bits
    };
    assert_eq!(run(), run());
}

#[test]
fn icp_covariance_shrinks_with_more_points_and_less_noise() {
    let icp = Icp::default();
    let world = room();
    let truth = Se2::new(0.1, -0.1, 0.05);
    let trace = |sigma: f64, stride: usize| {
        let reference = points(&world, START, sigma, 21);
        let mut s = scan(&world, START.compose(&truth), sigma, 22);
        for (i, r) in s.ranges.iter_mut().enumerate() {
            if !i.is_multiple_of(stride) {
                *r = f64::INFINITY;
            }
        }
        let res = icp.align(&reference, &ScanPoints::from_scan(&s), prior_of(truth, 0));
        assert_eq!(
            res.status,
            IcpStatus::Converged,
            "σ {sigma} stride {stride}"
        );
        let c = res.covariance;
        // Translation variance plus rotation variance in m² at 1 m.
        c[(0, 0)] + c[(1, 1)] + c[(2, 2)]
    };
    let base = trace(0.01, 1);
    let quiet = trace(0.002, 1);
    let sparse = trace(0.01, 4);
    eprintln!("trace: σ 0.01 {base:.3e}, σ 0.002 {quiet:.3e}, ¼ points {sparse:.3e}");
    assert!(quiet < base / 4.0, "less noise: {quiet} vs {base}");
    assert!(sparse > base * 2.0, "fewer points: {sparse} vs {base}");
}

#[test]
fn icp_align_and_to_odometry_do_not_allocate() {
    let icp = Icp::default();
    let world = room();
    let truth = Se2::new(0.1, 0.05, 0.1);
    let reference = points(&world, START, 0.01, 31);
    let current = points(&world, START.compose(&truth), 0.01, 32);
    let before = allocations();
    let res = icp.align(&reference, &current, prior_of(truth, 0));
    let odo = to_odometry(&res, 0.1, 7);
    let after = allocations();
    assert!(odo.is_some());
    assert_eq!(after - before, 0, "align + to_odometry allocated");
    // The counter does see allocations.
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > after && v.len() == 16);
}
