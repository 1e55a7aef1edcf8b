//! Why an exploration call refused its input.

use thiserror::Error;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum ExploreError {
    #[error("{what} ({x}, {y}) is not a finite point inside the map")]
    OutsideMap { what: &'static str, x: f64, y: f64 },
    #[error("{name} must be {rule}, got {value}")]
    Param {
        name: &'static str,
        rule: &'static str,
        value: f64,
    },
    #[error("a path needs at least one point")]
    EmptyPath,
    #[error("path point {0} is not finite")]
    PathPoint(usize),
    #[error("a heading score array needs at least one bin")]
    NoBins,
    #[error("heading score {0} is not finite")]
    Score(usize),
}

pub(crate) fn check(
    name: &'static str,
    rule: &'static str,
    value: f64,
    ok: bool,
) -> Result<(), ExploreError> {
    if ok {
        Ok(())
    } else {
        Err(ExploreError::Param { name, rule, value })
    }
}
