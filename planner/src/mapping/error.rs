//! Why a mapping call refused its input.

use model::grid::GridError;
use thiserror::Error;

#[derive(Debug, Error)]
pub enum MappingError {
    #[error("grid: {0}")]
    Grid(#[from] GridError),
    #[error("{name} must be {rule}, got {value}")]
    Param {
        name: &'static str,
        rule: &'static str,
        value: f64,
    },
    #[error("sensor pose must be finite, got ({0}, {1}, {2})")]
    Pose(f64, f64, f64),
    #[error("ray {index}: depth must be > 0 or +inf (no return), got {depth}")]
    Depth { index: usize, depth: f64 },
    #[error("ray bearings must be finite with a step ≥ 0, got min {min}, step {step}")]
    Bearings { min: f64, step: f64 },
    #[error("writing {path}: {source}")]
    Write {
        path: String,
        source: std::io::Error,
    },
}

/// `value` if `ok`, else a [`MappingError::Param`].
pub(crate) fn check(
    name: &'static str,
    rule: &'static str,
    value: f64,
    ok: bool,
) -> Result<f64, MappingError> {
    if ok {
        Ok(value)
    } else {
        Err(MappingError::Param { name, rule, value })
    }
}
