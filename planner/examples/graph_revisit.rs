//! Cost of one pose-graph optimisation on a robot that keeps lapping a loop room: every keyframe
//! after the first lap closes to the same place on an earlier lap, so closures span node ids far
//! apart. Prints the median and spread of the LM run after one accepted closure at each graph
//! size; a benchmark, not a test (DESIGN §10).
//!
//! `cargo run -p planner --release --example graph_revisit [runs] [previous|any] [amd|natural]`
//!
//! `previous` closes each keyframe to the previous lap, `any` (default) to a seeded-random
//! earlier lap, as a visual match may. `amd` (default) factors in approximate minimum degree
//! order, `natural` in node order (the solver before orderings: seconds an optimisation at 1200
//! nodes).

use std::time::Instant;

use nalgebra::{Matrix3, Vector3};
use planner::graph::{
    ClosureSettings, Edge, EdgeKind, OptimizeSettings, Pose2, PoseGraph, VariableOrdering,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Keyframes per lap (the loop room's lap in `tests/slam_backend.rs` gives ~95).
const LAP: usize = 95;
const SIZES: [usize; 6] = [200, 400, 600, 800, 1000, 1200];
/// Odometry drift per keyframe: a heading bias and white noise, with an honest covariance.
const HEADING_BIAS: f64 = 0.002;
const HEADING_NOISE: f64 = 0.0005;
const TRANSLATION_NOISE: f64 = 0.002;
const ODOM_SIGMA: (f64, f64) = (0.005, 0.005);
const CLOSURE_SIGMA: (f64, f64) = (0.02, 0.01);

fn cov((sxy, sth): (f64, f64)) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(sxy * sxy, sxy * sxy, sth * sth))
}

/// Keyframe `k`'s true pose: around a 1.5 m circle, each lap on a slightly different radius.
fn truth(k: usize) -> Pose2 {
    let (lap, at) = (k / LAP, k % LAP);
    let a = std::f64::consts::TAU * at as f64 / LAP as f64;
    let r = 1.5 + 0.05 * (lap as f64).sin();
    Pose2::new(r * a.cos(), r * a.sin(), a + std::f64::consts::FRAC_PI_2)
}

/// The lap-revisit graph grown keyframe by keyframe, as the back end grows it.
struct Lapper {
    graph: PoseGraph,
    rng: ChaCha8Rng,
    any_lap: bool,
}

impl Lapper {
    fn new(any_lap: bool, ordering: VariableOrdering) -> Self {
        let mut graph = PoseGraph::new();
        graph.set_ordering(ordering);
        graph.add_node(truth(0), 0).unwrap();
        Lapper {
            graph,
            rng: ChaCha8Rng::seed_from_u64(21),
            any_lap,
        }
    }

    /// Adds the next keyframe, dead-reckoned from the current estimate of the previous one, and
    /// its odometry edge; returns the closure it would get (none on the first lap).
    fn add_keyframe(&mut self) -> Option<Edge> {
        let k = self.graph.nodes().len();
        let t = truth(k - 1).between(&truth(k));
        let n = |s: f64, rng: &mut ChaCha8Rng| Normal::new(0.0, s).unwrap().sample(rng);
        let z = Pose2::new(
            t.x + n(TRANSLATION_NOISE, &mut self.rng),
            t.y + n(TRANSLATION_NOISE, &mut self.rng),
            t.theta + HEADING_BIAS + n(HEADING_NOISE, &mut self.rng),
        );
        let pose = self.graph.pose(k as u32 - 1).unwrap().compose(&z);
        let id = self.graph.add_node(pose, k as u64).unwrap();
        let odom = Edge::from_covariance(EdgeKind::Odometry, id - 1, id, z, cov(ODOM_SIGMA));
        self.graph.add_edge(odom.unwrap()).unwrap();
        let lap = k / LAP;
        if lap == 0 {
            return None;
        }
        let earlier = if self.any_lap {
            self.rng.random_range(0..lap)
        } else {
            lap - 1
        };
        let old = earlier * LAP + k % LAP;
        let t = truth(old).between(&truth(k));
        let z = Pose2::new(
            t.x + n(0.005, &mut self.rng),
            t.y + n(0.005, &mut self.rng),
            t.theta + n(0.002, &mut self.rng),
        );
        let e = Edge::from_covariance(EdgeKind::LoopClosure, old as u32, id, z, cov(CLOSURE_SIGMA));
        Some(e.unwrap())
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|v| v.parse().ok()).unwrap_or(9);
    let any_lap = args.next().as_deref() != Some("previous");
    let ordering = match args.next().as_deref() {
        Some("natural") => VariableOrdering::Natural,
        _ => VariableOrdering::ApproximateMinimumDegree,
    };
    let settings = ClosureSettings::default();
    println!(
        "lap-revisit graph, {LAP} keyframes a lap, closures to {} lap, {ordering:?} order; \
         {runs} runs a size",
        if any_lap {
            "a random earlier"
        } else {
            "the previous"
        }
    );
    let mut lapper = Lapper::new(any_lap, ordering);
    for size in SIZES {
        // Grow to one keyframe short of `size`, keeping the graph optimised as the back end does
        // (every closure added, an optimisation every lap).
        while lapper.graph.nodes().len() < size - 1 {
            if let Some(c) = lapper.add_keyframe() {
                lapper.graph.add_edge(c).unwrap();
            }
            if lapper.graph.nodes().len().is_multiple_of(LAP) {
                lapper.graph.optimize(&OptimizeSettings::default()).unwrap();
            }
        }
        while !lapper
            .graph
            .optimize(&OptimizeSettings::default())
            .unwrap()
            .converged
        {}
        let closure = lapper.add_keyframe().expect("past the first lap");
        let mut ms = Vec::new();
        let (mut iterations, mut fill) = (0, 0);
        for _ in 0..runs {
            let mut g = lapper.graph.clone();
            let t = Instant::now();
            let v = g.try_add_closure(closure.clone(), &settings).unwrap();
            ms.push(t.elapsed().as_secs_f64() * 1e3);
            assert!(v.accepted, "{v:?}");
            iterations = v.report.iterations;
            fill = g.factor_blocks();
        }
        lapper.graph.add_edge(closure).unwrap();
        ms.sort_by(f64::total_cmp);
        println!(
            "{size:5} nodes, {:5} edges: median {:9.2} ms (min {:9.2}, max {:9.2}), \
             {iterations} LM steps, {fill} factor blocks",
            lapper.graph.edges().len(),
            ms[ms.len() / 2],
            ms[0],
            ms[ms.len() - 1],
        );
    }
}
