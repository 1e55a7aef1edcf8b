//! Loop-closure acceptance: add, optimise, and undo the closure if the graph no longer fits.
//!
//! The rule is RTAB-Map's `RGBD/OptimizeMaxError` check (reference §2.4): after optimising with
//! the new closure, every edge's error is measured in its own standard deviations and the closure
//! is rejected when the worst exceeds the threshold (3). Two deliberate differences: the error is
//! the full 3-DOF Mahalanobis norm √(eᵀΩe) rather than RTAB-Map's translation-only ratio, because
//! our information matrices are full 3×3 and an aliased place often shows in heading too; and the
//! worst is taken over *all* edges, not only the closure, because a confident false closure can
//! fit itself perfectly by bending the odometry — then it is the odometry that shows the error.

use super::edge::{Edge, EdgeKind};
use super::error::GraphError;
use super::pose_graph::{OptimizeReport, PoseGraph};
use super::settings::ClosureSettings;

/// The outcome of [`PoseGraph::try_add_closure`], with the numbers for `loops.csv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosureVerdict {
    pub accepted: bool,
    /// The closure's own error after optimising with it, σ.
    pub closure_error_sigma: f64,
    /// The worst edge error after optimising with the closure, σ, and which edge it was (an index
    /// into [`PoseGraph::edges`] as it was during the attempt: the closure is the last one).
    pub worst_error_sigma: f64,
    pub worst_edge: usize,
    pub worst_edge_kind: EdgeKind,
    /// The closure's error before optimising, σ: how far the graph was from agreeing with it.
    pub initial_closure_error_sigma: f64,
    /// The optimisation with the closure in place (also when it was then undone).
    pub report: OptimizeReport,
}

impl PoseGraph {
    /// Adds `closure`, optimises, and keeps it only if no edge's error then exceeds
    /// `settings.max_error_sigma`; otherwise removes it and restores the poses bit for bit.
    /// An error (unknown node, singular system) also leaves the graph as it was.
    pub fn try_add_closure(
        &mut self,
        closure: Edge,
        settings: &ClosureSettings,
    ) -> Result<ClosureVerdict, GraphError> {
        settings.validate()?;
        let index = self.add_edge(closure)?;
        let mut backup = std::mem::take(&mut self.backup);
        backup.clear();
        backup.extend(self.nodes().iter().map(|n| n.pose));
        let initial_closure_error_sigma = self.edge_error_sigma(index).unwrap_or(f64::INFINITY);

        let outcome = self.optimize(&settings.optimize);
        let verdict = outcome.map(|report| {
            let (mut worst_edge, mut worst) = (index, f64::NEG_INFINITY);
            for k in 0..self.edges().len() {
                // NaN would compare false with everything: count it as the worst possible fit.
                let s = match self.edge_error_sigma(k) {
                    Some(s) if !s.is_nan() => s,
                    _ => f64::INFINITY,
                };
                if s > worst {
                    worst = s;
                    worst_edge = k;
                }
            }
            ClosureVerdict {
                accepted: worst <= settings.max_error_sigma,
                closure_error_sigma: self.edge_error_sigma(index).unwrap_or(f64::INFINITY),
                worst_error_sigma: worst,
                worst_edge,
                worst_edge_kind: self.edges()[worst_edge].kind,
                initial_closure_error_sigma,
                report,
            }
        });
        if !matches!(verdict, Ok(ClosureVerdict { accepted: true, .. })) {
            self.pop_edge();
            self.restore_poses(&backup);
        }
        self.backup = backup;
        verdict
    }
}
