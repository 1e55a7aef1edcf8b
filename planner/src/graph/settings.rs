//! Optimiser and closure-acceptance settings, with RTAB-Map's defaults and validation.

use super::error::GraphError;

/// Levenberg-Marquardt settings of [`super::PoseGraph::optimize`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OptimizeSettings {
    /// Accepted steps at most (RTAB-Map: `Optimizer/Iterations` = 20).
    pub max_iterations: u32,
    /// Stop once an accepted step lowers χ² by less than this fraction of it
    /// (RTAB-Map: `Optimizer/Epsilon` = 1e-5 for GTSAM).
    pub relative_tolerance: f64,
    /// Initial damping λ, relative to each diagonal entry (Marquardt scaling). Small: from a good
    /// odometry guess the first steps are nearly Gauss-Newton.
    pub initial_lambda: f64,
    /// Give up (not converged) once λ has to grow beyond this.
    pub max_lambda: f64,
}

impl Default for OptimizeSettings {
    fn default() -> Self {
        OptimizeSettings {
            max_iterations: 20,
            relative_tolerance: 1e-5,
            initial_lambda: 1e-6,
            max_lambda: 1e8,
        }
    }
}

impl OptimizeSettings {
    /// Checks ranges and finiteness.
    pub fn validate(&self) -> Result<(), GraphError> {
        if self.max_iterations == 0 {
            return Err(bad("max_iterations", "must be at least 1"));
        }
        if !(self.relative_tolerance.is_finite() && self.relative_tolerance >= 0.0) {
            return Err(bad("relative_tolerance", "must be finite and >= 0"));
        }
        if !(self.initial_lambda.is_finite() && self.initial_lambda > 0.0) {
            return Err(bad("initial_lambda", "must be finite and > 0"));
        }
        if !(self.max_lambda.is_finite() && self.max_lambda >= self.initial_lambda) {
            return Err(bad("max_lambda", "must be finite and >= initial_lambda"));
        }
        Ok(())
    }
}

/// Settings of [`super::PoseGraph::try_add_closure`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosureSettings {
    pub optimize: OptimizeSettings,
    /// Reject when any edge's optimised error exceeds this many standard deviations
    /// (RTAB-Map: `RGBD/OptimizeMaxError` = 3).
    pub max_error_sigma: f64,
}

impl Default for ClosureSettings {
    fn default() -> Self {
        ClosureSettings {
            optimize: OptimizeSettings::default(),
            max_error_sigma: 3.0,
        }
    }
}

impl ClosureSettings {
    /// Checks ranges and finiteness.
    pub fn validate(&self) -> Result<(), GraphError> {
        self.optimize.validate()?;
        if !(self.max_error_sigma.is_finite() && self.max_error_sigma > 0.0) {
            return Err(bad("max_error_sigma", "must be finite and > 0"));
        }
        Ok(())
    }
}

fn bad(field: &'static str, message: &'static str) -> GraphError {
    GraphError::BadSettings { field, message }
}
