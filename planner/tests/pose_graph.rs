//! The SE(2) pose graph on a drifting square loop: closure correction, false-closure rejection,
//! the effect of information matrices, determinism and input errors.

use nalgebra::Matrix3;
use planner::graph::{
    ClosureSettings, Edge, EdgeKind, GraphError, OptimizeSettings, Pose2, PoseGraph,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

mod square_loop;
use square_loop::{cov, ground_truth};

/// Injected drift: a constant heading bias per step plus white noise (what the odometry gets wrong).
const HEADING_BIAS: f64 = 0.004;
const HEADING_NOISE: f64 = 0.0003;
const TRANSLATION_NOISE: f64 = 0.002;
/// The covariance the "estimator" reports per odometry edge: honest, i.e. covering the bias.
const ODOM_SIGMA_XY: f64 = 0.005;
const ODOM_SIGMA_THETA: f64 = 0.01;
const CLOSURE_SIGMA_XY: f64 = 0.02;
const CLOSURE_SIGMA_THETA: f64 = 0.01;

/// A graph of dead-reckoned nodes; `uncertain_edge` reports a 10⁴× larger covariance.
fn drifting_graph(seed: u64, uncertain_edge: Option<usize>) -> (PoseGraph, Vec<Pose2>) {
    let gt = ground_truth();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let t_noise = Normal::new(0.0, TRANSLATION_NOISE).unwrap();
    let h_noise = Normal::new(0.0, HEADING_NOISE).unwrap();
    let mut g = PoseGraph::new();
    let mut pose = gt[0];
    g.add_node(pose, 0).unwrap();
    for k in 0..gt.len() - 1 {
        let truth = gt[k].between(&gt[k + 1]);
        let z = Pose2::new(
            truth.x + t_noise.sample(&mut rng),
            truth.y + t_noise.sample(&mut rng),
            truth.theta + HEADING_BIAS + h_noise.sample(&mut rng),
        );
        pose = pose.compose(&z);
        let id = g.add_node(pose, (k as u64 + 1) * 250_000_000).unwrap();
        let scale = if uncertain_edge == Some(k) { 1e4 } else { 1.0 };
        let c = cov(ODOM_SIGMA_XY, ODOM_SIGMA_THETA) * scale;
        g.add_edge(Edge::from_covariance(EdgeKind::Odometry, id - 1, id, z, c).unwrap())
            .unwrap();
    }
    (g, gt)
}

fn closure(from: u32, to: u32, measured: Pose2) -> Edge {
    Edge::from_covariance(
        EdgeKind::LoopClosure,
        from,
        to,
        measured,
        cov(CLOSURE_SIGMA_XY, CLOSURE_SIGMA_THETA),
    )
    .unwrap()
}

/// The true closure: the last node (back at the start) seen from the first, as it really is.
fn true_closure(gt: &[Pose2]) -> Edge {
    let last = gt.len() as u32 - 1;
    closure(last, 0, gt[last as usize].between(&gt[0]))
}

/// A false closure: (0.75, 0) and (3.75, 0), 3 m apart, taken for the same place.
fn false_closure(gt: &[Pose2]) -> Edge {
    assert!((gt[3].distance(&gt[15]) - 3.0).abs() < 1e-12);
    closure(3, 15, Pose2::IDENTITY)
}

fn max_error(g: &PoseGraph, gt: &[Pose2]) -> f64 {
    g.nodes()
        .iter()
        .zip(gt)
        .map(|(n, t)| n.pose.distance(t))
        .fold(0.0, f64::max)
}

fn pose_bits(g: &PoseGraph) -> Vec<[u64; 3]> {
    g.nodes()
        .iter()
        .map(|n| {
            [
                n.pose.x.to_bits(),
                n.pose.y.to_bits(),
                n.pose.theta.to_bits(),
            ]
        })
        .collect()
}

#[test]
fn a_true_closure_pulls_a_drifting_square_back_onto_ground_truth() {
    let (mut g, gt) = drifting_graph(7, None);
    let before = max_error(&g, &gt);
    let verdict = g
        .try_add_closure(true_closure(&gt), &ClosureSettings::default())
        .unwrap();
    let after = max_error(&g, &gt);
    eprintln!("square: max error before {before:.3} m, after {after:.4} m; {verdict:?}");
    assert!(verdict.accepted, "{verdict:?}");
    assert!(verdict.report.converged, "{verdict:?}");
    assert!(verdict.report.final_chi2 < verdict.report.initial_chi2 * 1e-2);
    assert!(before > 0.5, "the drift must be real: {before} m");
    assert!(after < 0.02, "every node within 2 cm: worst {after} m");
    assert_eq!(g.edges().len(), 73);
}

#[test]
fn a_false_closure_is_rejected_and_a_true_one_accepted() {
    let (mut g, gt) = drifting_graph(11, None);
    let settings = ClosureSettings::default();
    let untouched = pose_bits(&g);

    let wrong = g.try_add_closure(false_closure(&gt), &settings).unwrap();
    eprintln!("false closure: {wrong:?}");
    assert!(!wrong.accepted, "{wrong:?}");
    assert!(wrong.worst_error_sigma > settings.max_error_sigma);
    assert_eq!(
        pose_bits(&g),
        untouched,
        "a rejected closure restores the poses bit for bit"
    );
    assert_eq!(g.edges().len(), 72);

    let right = g.try_add_closure(true_closure(&gt), &settings).unwrap();
    eprintln!("true closure: {right:?}");
    assert!(right.accepted, "{right:?}");
    assert!(right.worst_error_sigma <= settings.max_error_sigma);
    assert!(
        right.initial_closure_error_sigma > 10.0,
        "it had something to correct"
    );
    assert_eq!(g.edges().len(), 73);

    // Once the loop is closed the graph is stiffer: the alias is still rejected.
    let corrected = pose_bits(&g);
    let again = g.try_add_closure(false_closure(&gt), &settings).unwrap();
    eprintln!("false closure after the true one: {again:?}");
    assert!(!again.accepted, "{again:?}");
    assert_eq!(pose_bits(&g), corrected);
    assert_eq!(g.edges().len(), 73);
}

/// Share of the total odometry correction (unweighted residual norm) that edge `k` carries.
fn correction_share(g: &PoseGraph, k: usize) -> f64 {
    let norms: Vec<f64> = (0..g.edges().len())
        .filter(|&i| g.edges()[i].kind == EdgeKind::Odometry)
        .map(|i| g.edge_residual(i).unwrap().norm())
        .collect();
    norms[k] / norms.iter().sum::<f64>()
}

#[test]
fn the_correction_concentrates_on_the_uncertain_edge() {
    const WEAK: usize = 30;
    let settings = ClosureSettings::default();
    let (mut even, gt) = drifting_graph(5, None);
    assert!(
        even.try_add_closure(true_closure(&gt), &settings)
            .unwrap()
            .accepted
    );
    let (mut weak, _) = drifting_graph(5, Some(WEAK));
    assert!(
        weak.try_add_closure(true_closure(&gt), &settings)
            .unwrap()
            .accepted
    );

    let share_even = correction_share(&even, WEAK);
    let share_weak = correction_share(&weak, WEAK);
    eprintln!("edge {WEAK}'s share of the correction: {share_even:.4} even, {share_weak:.4} weak");
    assert!(share_even < 0.05, "{share_even}");
    assert!(share_weak > 0.9, "{share_weak}");
}

#[test]
fn the_same_inputs_give_bit_identical_poses() {
    let run = || {
        let (mut g, gt) = drifting_graph(3, None);
        let s = ClosureSettings::default();
        let a = g.try_add_closure(false_closure(&gt), &s).unwrap();
        let b = g.try_add_closure(true_closure(&gt), &s).unwrap();
        (
            pose_bits(&g),
            a.worst_error_sigma.to_bits(),
            b.report.final_chi2.to_bits(),
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn optimize_reports_and_a_consistent_graph_stays_put() {
    let gt = ground_truth();
    let mut g = PoseGraph::new();
    for (k, p) in gt.iter().enumerate() {
        g.add_node(*p, k as u64).unwrap();
    }
    for k in 0..gt.len() - 1 {
        let z = gt[k].between(&gt[k + 1]);
        let e = Edge::from_covariance(
            EdgeKind::Odometry,
            k as u32,
            k as u32 + 1,
            z,
            cov(0.01, 0.01),
        );
        g.add_edge(e.unwrap()).unwrap();
    }
    let r = g.optimize(&OptimizeSettings::default()).unwrap();
    assert!(r.converged);
    assert!(r.final_chi2 < 1e-20, "{r:?}");
    assert!(max_error(&g, &gt) < 1e-9);
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (mut g, _) = drifting_graph(1, None);
    let before = pose_bits(&g);
    let c = cov(0.1, 0.1);
    let z = Pose2::IDENTITY;

    let unknown = Edge::from_covariance(EdgeKind::LoopClosure, 0, 500, z, c).unwrap();
    assert!(matches!(
        g.try_add_closure(unknown.clone(), &ClosureSettings::default()),
        Err(GraphError::UnknownNode { missing: 500, .. })
    ));
    assert!(matches!(
        g.add_edge(unknown),
        Err(GraphError::UnknownNode { .. })
    ));
    assert_eq!(g.edges().len(), 72);
    assert_eq!(pose_bits(&g), before);

    assert!(matches!(
        Edge::from_covariance(EdgeKind::Odometry, 2, 2, z, c),
        Err(GraphError::SelfLoop { node: 2 })
    ));
    assert!(matches!(
        Edge::from_covariance(EdgeKind::Odometry, 0, 1, Pose2::new(f64::NAN, 0.0, 0.0), c),
        Err(GraphError::NotFinite { .. })
    ));
    let singular = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, 0.0));
    assert!(matches!(
        Edge::from_covariance(EdgeKind::Odometry, 0, 1, z, singular),
        Err(GraphError::NotPositiveDefinite { .. })
    ));
    let mut asym = c;
    asym[(0, 1)] = 0.5;
    assert!(matches!(
        Edge::from_information(EdgeKind::Odometry, 0, 1, z, asym),
        Err(GraphError::NotPositiveDefinite { .. })
    ));
    assert!(matches!(
        g.add_node(Pose2::new(0.0, f64::INFINITY, 0.0), 0),
        Err(GraphError::NotFinite { .. })
    ));
    let bad = OptimizeSettings {
        max_iterations: 0,
        ..OptimizeSettings::default()
    };
    assert!(matches!(
        g.optimize(&bad),
        Err(GraphError::BadSettings { .. })
    ));

    // A node no edge reaches makes the system singular: an error, poses untouched.
    let lonely = g.add_node(Pose2::new(9.0, 9.0, 0.0), 0).unwrap();
    assert!(matches!(
        g.optimize(&OptimizeSettings::default()),
        Err(GraphError::Singular { node }) if node == lonely
    ));
    assert_eq!(&pose_bits(&g)[..before.len()], &before[..]);
}
