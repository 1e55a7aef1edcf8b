//! Graph edges: a relative SE(2) measurement between two nodes with its information matrix.

use nalgebra::Matrix3;

use super::error::GraphError;
use super::pose::Pose2;

/// Where an edge comes from; kept so closures can be told apart (and written to `loops.csv`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EdgeKind {
    /// Consecutive nodes, from odometry or scan matching along the path.
    Odometry,
    /// A loop closure (appearance or proximity), subject to [`super::PoseGraph::try_add_closure`].
    LoopClosure,
}

/// A between-constraint: node `to` measured at `measurement` in the frame of node `from`.
#[derive(Clone, Debug, PartialEq)]
pub struct Edge {
    pub kind: EdgeKind,
    pub from: u32,
    pub to: u32,
    pub measurement: Pose2,
    /// Inverse covariance of `measurement`, order (x, y, θ) in the `from` frame; symmetric positive
    /// definite (checked on construction).
    information: Matrix3<f64>,
}

impl Edge {
    /// An edge whose uncertainty is given as a covariance (the state estimator's output); the
    /// information is its inverse.
    pub fn from_covariance(
        kind: EdgeKind,
        from: u32,
        to: u32,
        measurement: Pose2,
        covariance: Matrix3<f64>,
    ) -> Result<Edge, GraphError> {
        check_spd(&covariance, "edge covariance")?;
        // Cholesky both validates and inverts stably; `check_spd` just made sure it exists.
        let information = covariance
            .cholesky()
            .ok_or(GraphError::NotPositiveDefinite {
                what: "edge covariance",
            })?
            .inverse();
        Edge::from_information(kind, from, to, measurement, symmetrise(&information))
    }

    /// An edge whose uncertainty is given directly as an information matrix.
    pub fn from_information(
        kind: EdgeKind,
        from: u32,
        to: u32,
        measurement: Pose2,
        information: Matrix3<f64>,
    ) -> Result<Edge, GraphError> {
        if !measurement.is_finite() {
            return Err(GraphError::NotFinite {
                what: "edge measurement",
            });
        }
        if from == to {
            return Err(GraphError::SelfLoop { node: from });
        }
        check_spd(&information, "edge information")?;
        Ok(Edge {
            kind,
            from,
            to,
            measurement: Pose2::new(measurement.x, measurement.y, measurement.theta),
            information,
        })
    }

    /// The edge's information matrix (inverse covariance).
    pub fn information(&self) -> &Matrix3<f64> {
        &self.information
    }
}

/// Rejects NaN/∞, asymmetry beyond rounding, and matrices without a Cholesky factor.
fn check_spd(m: &Matrix3<f64>, what: &'static str) -> Result<(), GraphError> {
    if m.iter().any(|v| !v.is_finite()) {
        return Err(GraphError::NotFinite { what });
    }
    let scale = m.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    // Callers invert estimator covariances; allow the last-bit asymmetry that produces.
    if (m - m.transpose()).iter().any(|v| v.abs() > 1e-9 * scale) || scale == 0.0 {
        return Err(GraphError::NotPositiveDefinite { what });
    }
    if m.cholesky().is_none() {
        return Err(GraphError::NotPositiveDefinite { what });
    }
    Ok(())
}

fn symmetrise(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}
