//! Why a utility call refused its input.

use thiserror::Error;

use crate::explore::ExploreError;

#[derive(Debug, Clone, PartialEq, Error)]
pub enum UtilityError {
    #[error("{name} must be {rule}, got {value}")]
    Param {
        name: &'static str,
        rule: &'static str,
        value: f64,
    },
    #[error("{what} {index} is not a finite point")]
    Point { what: &'static str, index: usize },
    #[error("a path needs at least one waypoint")]
    EmptyPath,
    #[error("no candidate paths to choose from")]
    NoPaths,
    #[error(transparent)]
    Window(#[from] ExploreError),
}

pub(crate) fn check(
    name: &'static str,
    rule: &'static str,
    value: f64,
    ok: bool,
) -> Result<(), UtilityError> {
    if ok {
        Ok(())
    } else {
        Err(UtilityError::Param { name, rule, value })
    }
}

pub(crate) fn check_point(
    what: &'static str,
    index: usize,
    p: [f64; 2],
) -> Result<(), UtilityError> {
    if p[0].is_finite() && p[1].is_finite() {
        Ok(())
    } else {
        Err(UtilityError::Point { what, index })
    }
}
