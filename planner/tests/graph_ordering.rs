//! The pose-graph solver's variable ordering changes the cost, not the answer: approximate
//! minimum degree and natural order give the same poses, verdicts and errors, to rounding, on the
//! drifting square loop of `tests/pose_graph.rs` and on randomised loopy graphs.

use planner::graph::{
    ClosureSettings, ClosureVerdict, Edge, EdgeKind, GraphError, OptimizeSettings, Pose2,
    PoseGraph, VariableOrdering,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

mod square_loop;
use square_loop::{cov, ground_truth as square_truth};

const ORDERS: [VariableOrdering; 2] = [
    VariableOrdering::ApproximateMinimumDegree,
    VariableOrdering::Natural,
];
/// Two elimination orders round differently; anything beyond this would be a different answer.
const TOLERANCE: f64 = 1e-9;

/// Dead reckoning along `truth` with a heading bias and noise (as in `tests/pose_graph.rs`).
fn dead_reckoned(truth: &[Pose2], seed: u64, ordering: VariableOrdering) -> PoseGraph {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let t_noise = Normal::new(0.0, 0.002).unwrap();
    let h_noise = Normal::new(0.0, 0.0003).unwrap();
    let mut g = PoseGraph::new();
    g.set_ordering(ordering);
    let mut pose = truth[0];
    g.add_node(pose, 0).unwrap();
    for k in 0..truth.len() - 1 {
        let t = truth[k].between(&truth[k + 1]);
        let z = Pose2::new(
            t.x + t_noise.sample(&mut rng),
            t.y + t_noise.sample(&mut rng),
            t.theta + 0.004 + h_noise.sample(&mut rng),
        );
        pose = pose.compose(&z);
        let id = g.add_node(pose, k as u64 + 1).unwrap();
        let e = Edge::from_covariance(EdgeKind::Odometry, id - 1, id, z, cov(0.005, 0.01));
        g.add_edge(e.unwrap()).unwrap();
    }
    g
}

fn closure(from: u32, to: u32, z: Pose2) -> Edge {
    Edge::from_covariance(EdgeKind::LoopClosure, from, to, z, cov(0.02, 0.01)).unwrap()
}

/// Asserts the poses agree within [`TOLERANCE`]; returns the largest difference.
fn assert_same_poses(a: &PoseGraph, b: &PoseGraph) -> f64 {
    assert_eq!(a.nodes().len(), b.nodes().len());
    let mut worst = 0.0_f64;
    for (p, q) in a.nodes().iter().zip(b.nodes()) {
        let d = [
            p.pose.x - q.pose.x,
            p.pose.y - q.pose.y,
            p.pose.theta - q.pose.theta,
        ];
        assert!(
            d.iter().all(|v| v.abs() <= TOLERANCE),
            "node {}: {:?} vs {:?}",
            p.id,
            p.pose,
            q.pose
        );
        worst = d.iter().fold(worst, |w, v| w.max(v.abs()));
    }
    worst
}

fn assert_same_verdict(a: &ClosureVerdict, b: &ClosureVerdict) {
    assert_eq!(a.accepted, b.accepted, "{a:?} vs {b:?}");
    assert_eq!(a.worst_edge, b.worst_edge, "{a:?} vs {b:?}");
    assert_eq!(a.report.iterations, b.report.iterations, "{a:?} vs {b:?}");
    assert_eq!(a.report.converged, b.report.converged, "{a:?} vs {b:?}");
    let rel = |x: f64, y: f64| (x - y).abs() <= TOLERANCE * x.abs().max(1.0);
    assert!(
        rel(a.worst_error_sigma, b.worst_error_sigma),
        "{a:?} vs {b:?}"
    );
    assert!(
        rel(a.report.final_chi2, b.report.final_chi2),
        "{a:?} vs {b:?}"
    );
}

#[test]
fn the_square_loop_closes_to_the_same_poses_in_either_order() {
    let truth = square_truth();
    let last = truth.len() as u32 - 1;
    let settings = ClosureSettings::default();
    let (mut graphs, mut verdicts) = (Vec::new(), Vec::new());
    for ordering in ORDERS {
        let mut g = dead_reckoned(&truth, 11, ordering);
        // The alias first (rejected, poses restored), then the true closure, then the alias again.
        let alias = closure(3, 15, Pose2::IDENTITY);
        let right = closure(last, 0, truth[last as usize].between(&truth[0]));
        let v = [
            g.try_add_closure(alias.clone(), &settings).unwrap(),
            g.try_add_closure(right, &settings).unwrap(),
            g.try_add_closure(alias, &settings).unwrap(),
        ];
        assert_eq!(
            v.map(|v| v.accepted),
            [false, true, false],
            "{ordering:?}: {v:?}"
        );
        graphs.push(g);
        verdicts.push(v);
    }
    let worst = assert_same_poses(&graphs[0], &graphs[1]);
    eprintln!("square loop: poses differ by at most {worst:e}");
    for (a, b) in verdicts[0].iter().zip(&verdicts[1]) {
        assert_same_verdict(a, b);
    }
}

/// A random walk of `n` nodes with closures between random pairs within 1.5 m of each other,
/// measured from the truth with noise, so the graph is consistent but loopy in every direction.
fn random_loopy_graph(seed: u64, n: usize, ordering: VariableOrdering) -> (PoseGraph, Vec<Edge>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut truth = vec![Pose2::IDENTITY];
    for _ in 1..n {
        let step = Pose2::new(
            rng.random_range(0.1..0.3),
            rng.random_range(-0.05..0.05),
            rng.random_range(-0.4..0.4),
        );
        let next = truth.last().unwrap().compose(&step);
        // Stay in a 4 m box so that the walk keeps revisiting places.
        let turn = if next.x.abs() > 2.0 || next.y.abs() > 2.0 {
            std::f64::consts::PI
        } else {
            0.0
        };
        truth.push(next.compose(&Pose2::new(0.0, 0.0, turn)));
    }
    let g = dead_reckoned(&truth, seed + 1000, ordering);
    let noise = Normal::new(0.0, 0.005).unwrap();
    let mut closures = Vec::new();
    let mut rng = ChaCha8Rng::seed_from_u64(seed + 2000);
    while closures.len() < n / 3 {
        let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
        if a + 10 > b || truth[a].distance(&truth[b]) > 1.5 {
            continue;
        }
        let t = truth[a].between(&truth[b]);
        let z = Pose2::new(
            t.x + noise.sample(&mut rng),
            t.y + noise.sample(&mut rng),
            t.theta + 0.2 * noise.sample(&mut rng),
        );
        closures.push(closure(a as u32, b as u32, z));
    }
    (g, closures)
}

#[test]
fn random_loopy_graphs_optimise_to_the_same_poses_in_either_order() {
    for seed in 0..4 {
        let mut results = Vec::new();
        for ordering in ORDERS {
            let (mut g, closures) = random_loopy_graph(seed, 300, ordering);
            for c in closures {
                g.add_edge(c).unwrap();
            }
            let mut reports = Vec::new();
            // Several runs, as the back end makes them, each from the last one's poses.
            for _ in 0..3 {
                reports.push(g.optimize(&OptimizeSettings::default()).unwrap());
            }
            results.push((g, reports));
        }
        let ((a, ra), (b, rb)) = (&results[0], &results[1]);
        let worst = assert_same_poses(a, b);
        eprintln!(
            "seed {seed}: poses differ by at most {worst:e}; LM steps {:?}; factor blocks {} vs {}",
            ra.iter().map(|r| r.iterations).collect::<Vec<_>>(),
            a.factor_blocks(),
            b.factor_blocks()
        );
        for (x, y) in ra.iter().zip(rb) {
            assert_eq!(x.iterations, y.iterations, "seed {seed}: {x:?} vs {y:?}");
            assert!((x.final_chi2 - y.final_chi2).abs() <= TOLERANCE * x.final_chi2.max(1.0));
        }
        assert!(
            a.factor_blocks() < b.factor_blocks(),
            "seed {seed}: ordering should cut fill-in: {} vs {} blocks",
            a.factor_blocks(),
            b.factor_blocks()
        );
    }
}

#[test]
fn closures_added_one_by_one_give_the_same_verdicts_in_either_order() {
    let settings = ClosureSettings::default();
    let mut runs = Vec::new();
    for ordering in ORDERS {
        let (mut g, closures) = random_loopy_graph(7, 200, ordering);
        let verdicts: Vec<ClosureVerdict> = closures
            .into_iter()
            .map(|c| g.try_add_closure(c, &settings).unwrap())
            .collect();
        runs.push((g, verdicts));
    }
    let worst = assert_same_poses(&runs[0].0, &runs[1].0);
    let accepted = runs[0].1.iter().filter(|v| v.accepted).count();
    eprintln!(
        "{accepted} of {} closures accepted; poses differ by at most {worst:e}",
        runs[0].1.len()
    );
    assert!(accepted > runs[0].1.len() / 2, "the closures are true ones");
    for (a, b) in runs[0].1.iter().zip(&runs[1].1) {
        assert_same_verdict(a, b);
    }
}

#[test]
fn a_singular_system_names_the_same_node_in_either_order() {
    for ordering in ORDERS {
        let truth = square_truth();
        let mut g = dead_reckoned(&truth, 1, ordering);
        let lonely = g.add_node(Pose2::new(9.0, 9.0, 0.0), 0).unwrap();
        assert!(
            matches!(
                g.optimize(&OptimizeSettings::default()),
                Err(GraphError::Singular { node }) if node == lonely
            ),
            "{ordering:?}"
        );
        assert_eq!(g.ordering(), ordering);
    }
}
