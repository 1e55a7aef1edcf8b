//! The SE(2) pose graph: nodes, edges and its Levenberg-Marquardt optimisation.

use nalgebra::{Matrix3, Vector3};

use super::block_cholesky::BlockCholesky;
use super::edge::Edge;
use super::error::GraphError;
use super::ordering::VariableOrdering;
use super::pose::Pose2;
use super::residual::{residual, residual_and_jacobians};
use super::settings::OptimizeSettings;

/// A graph node: a robot pose at the time of a kept frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// Insertion index; edges refer to nodes by it.
    pub id: u32,
    /// Map-frame pose; updated by [`PoseGraph::optimize`].
    pub pose: Pose2,
    /// Simulated time of the frame, ns.
    pub stamp: u64,
}

/// What one [`PoseGraph::optimize`] call did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimizeReport {
    /// Accepted (χ²-lowering) steps.
    pub iterations: u32,
    /// Σ eᵀΩe over all edges before and after.
    pub initial_chi2: f64,
    pub final_chi2: f64,
    /// The relative χ² decrease fell below the tolerance (or χ² is zero) within the iteration
    /// budget.
    pub converged: bool,
}

/// An SE(2) pose graph whose first node is fixed (the gauge: the map frame is the first pose).
#[derive(Debug, Default, Clone)]
pub struct PoseGraph {
    nodes: Vec<Node>,
    edges: Vec<Edge>,
    solver: BlockCholesky,
    /// Whether `solver`'s pattern matches the current edges.
    pattern_valid: bool,
    step: Vec<Vector3<f64>>,
    candidate: Vec<Pose2>,
    /// Poses saved by a closure attempt, restored on rejection.
    pub(super) backup: Vec<Pose2>,
}

impl PoseGraph {
    /// An empty graph.
    pub fn new() -> Self {
        PoseGraph::default()
    }

    /// Adds a node and returns its id (its insertion index).
    pub fn add_node(&mut self, pose: Pose2, stamp: u64) -> Result<u32, GraphError> {
        if !pose.is_finite() {
            return Err(GraphError::NotFinite { what: "node pose" });
        }
        let id = u32::try_from(self.nodes.len()).map_err(|_| GraphError::TooManyNodes {
            nodes: self.nodes.len(),
        })?;
        self.nodes.push(Node {
            id,
            pose: Pose2::new(pose.x, pose.y, pose.theta),
            stamp,
        });
        self.pattern_valid = false;
        Ok(id)
    }

    /// Adds an edge unconditionally (odometry, or a closure already vetted) and returns its index.
    pub fn add_edge(&mut self, edge: Edge) -> Result<usize, GraphError> {
        for id in [edge.from, edge.to] {
            if id as usize >= self.nodes.len() {
                return Err(GraphError::UnknownNode {
                    from: edge.from,
                    to: edge.to,
                    missing: id,
                    nodes: self.nodes.len(),
                });
            }
        }
        self.edges.push(edge);
        self.pattern_valid = false;
        Ok(self.edges.len() - 1)
    }

    /// Chooses how the solver orders the poses for elimination (approximate minimum degree
    /// unless told otherwise). The optimum is the same in any order up to rounding; the cost is not.
    pub fn set_ordering(&mut self, ordering: VariableOrdering) {
        self.solver.set_ordering(ordering);
        self.pattern_valid = false;
    }

    /// The ordering [`Self::optimize`] factors in.
    pub fn ordering(&self) -> VariableOrdering {
        self.solver.ordering()
    }

    /// Off-diagonal 3×3 blocks of the last optimisation's Cholesky factor, fill-in included.
    pub fn factor_blocks(&self) -> usize {
        self.solver.factor_blocks()
    }

    /// Removes the newest edge (a rejected closure).
    pub(super) fn pop_edge(&mut self) -> Option<Edge> {
        self.pattern_valid = false;
        self.edges.pop()
    }

    /// Puts back poses saved from [`Self::nodes`] (same length: nodes are never removed).
    pub(super) fn restore_poses(&mut self, poses: &[Pose2]) {
        for (node, p) in self.nodes.iter_mut().zip(poses) {
            node.pose = *p;
        }
    }

    pub fn nodes(&self) -> &[Node] {
        &self.nodes
    }

    pub fn edges(&self) -> &[Edge] {
        &self.edges
    }

    /// The pose of node `id`, if it exists.
    pub fn pose(&self, id: u32) -> Option<Pose2> {
        self.nodes.get(id as usize).map(|n| n.pose)
    }

    /// The current residual of edge `index` (x, y, θ in its measurement frame), if it exists.
    pub fn edge_residual(&self, index: usize) -> Option<Vector3<f64>> {
        let e = self.edges.get(index)?;
        Some(residual(
            &self.nodes[e.from as usize].pose,
            &self.nodes[e.to as usize].pose,
            &e.measurement,
        ))
    }

    /// The Mahalanobis norm √(eᵀΩe) of edge `index`'s current residual: its error in standard
    /// deviations.
    pub fn edge_error_sigma(&self, index: usize) -> Option<f64> {
        let r = self.edge_residual(index)?;
        Some(
            r.dot(&(self.edges[index].information() * r))
                .max(0.0)
                .sqrt(),
        )
    }

    /// Σ eᵀΩe over all edges at the current poses.
    pub fn chi2(&self) -> f64 {
        chi2_of(&self.edges, |id| self.nodes[id].pose)
    }

    /// Levenberg-Marquardt from the current poses; on success the poses are replaced by the
    /// optimised ones, on error they are left as they were.
    ///
    /// Every loop runs over nodes and edges in insertion order and the linear algebra is on
    /// fixed-size blocks, so the same graph gives bit-identical poses.
    pub fn optimize(&mut self, settings: &OptimizeSettings) -> Result<OptimizeReport, GraphError> {
        settings.validate()?;
        let initial_chi2 = self.chi2();
        let mut report = OptimizeReport {
            iterations: 0,
            initial_chi2,
            final_chi2: initial_chi2,
            converged: initial_chi2 == 0.0,
        };
        let vars = self.nodes.len().saturating_sub(1);
        if vars == 0 || self.edges.is_empty() || report.converged {
            report.converged = true;
            return Ok(report);
        }
        if !self.pattern_valid {
            // Variable k is node k + 1: node 0 is the fixed gauge and has no column.
            let pairs = self
                .edges
                .iter()
                .filter(|e| e.from != 0 && e.to != 0)
                .map(|e| (e.from as usize - 1, e.to as usize - 1));
            self.solver.set_pattern(vars, pairs);
            self.pattern_valid = true;
        }

        let mut chi2 = initial_chi2;
        let mut lambda = settings.initial_lambda;
        'outer: while report.iterations < settings.max_iterations {
            loop {
                self.linearise(lambda);
                match self.solver.factor_and_solve(&mut self.step) {
                    Ok(()) => {}
                    Err(k) => {
                        lambda *= 10.0;
                        if lambda > settings.max_lambda {
                            return Err(GraphError::Singular { node: k as u32 + 1 });
                        }
                        continue;
                    }
                }
                self.candidate.clear();
                self.candidate.push(self.nodes[0].pose);
                for (node, dx) in self.nodes[1..].iter().zip(&self.step) {
                    let p = node.pose;
                    self.candidate
                        .push(Pose2::new(p.x + dx.x, p.y + dx.y, p.theta + dx.z));
                }
                let candidate = &self.candidate;
                let new_chi2 = chi2_of(&self.edges, |id| candidate[id]);
                if new_chi2.is_finite() && new_chi2 <= chi2 {
                    for (node, p) in self.nodes.iter_mut().zip(&self.candidate) {
                        node.pose = *p;
                    }
                    report.iterations += 1;
                    let decrease = chi2 - new_chi2;
                    chi2 = new_chi2;
                    lambda = (lambda * 0.1).max(1e-12);
                    if chi2 == 0.0 || decrease <= settings.relative_tolerance * (chi2 + decrease) {
                        report.converged = true;
                        break 'outer;
                    }
                    break;
                }
                // A step that raises χ² by no more than rounding means we are at the minimum.
                if new_chi2.is_finite() && new_chi2 - chi2 <= settings.relative_tolerance * chi2 {
                    report.converged = true;
                    break 'outer;
                }
                lambda *= 10.0;
                if lambda > settings.max_lambda {
                    break 'outer;
                }
            }
        }
        report.final_chi2 = chi2;
        Ok(report)
    }

    /// Builds the damped normal equations (JᵀΩJ + λ·diag) δ = −JᵀΩe at the current poses.
    fn linearise(&mut self, lambda: f64) {
        self.solver.clear_values();
        for e in &self.edges {
            let (i, j) = (e.from as usize, e.to as usize);
            let (r, ji, jj) =
                residual_and_jacobians(&self.nodes[i].pose, &self.nodes[j].pose, &e.measurement);
            let omega = e.information();
            let wi: Matrix3<f64> = ji.transpose() * omega;
            let wj: Matrix3<f64> = jj.transpose() * omega;
            if i != 0 {
                self.solver.add_block(i - 1, i - 1, &(wi * ji));
                self.solver.add_rhs(i - 1, &(-(wi * r)));
            }
            if j != 0 {
                self.solver.add_block(j - 1, j - 1, &(wj * jj));
                self.solver.add_rhs(j - 1, &(-(wj * r)));
            }
            if i != 0 && j != 0 {
                let hij = wi * jj;
                if i < j {
                    self.solver.add_block(i - 1, j - 1, &hij);
                } else {
                    self.solver.add_block(j - 1, i - 1, &hij.transpose());
                }
            }
        }
        // Marquardt's scaling keeps the damping in each variable's own units (m vs rad).
        for k in 0..self.solver.variables() {
            let d = *self.solver.diagonal(k);
            let damp = Matrix3::from_diagonal(&(d.diagonal() * lambda));
            self.solver.add_block(k, k, &damp);
        }
    }
}

fn chi2_of(edges: &[Edge], pose: impl Fn(usize) -> Pose2) -> f64 {
    edges
        .iter()
        .map(|e| {
            let r = residual(&pose(e.from as usize), &pose(e.to as usize), &e.measurement);
            r.dot(&(e.information() * r))
        })
        .sum()
}
