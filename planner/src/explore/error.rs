//! Why an exploration call refused its input.

use thiserror::Error;

use crate::utility::UtilityError;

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
    #[error("{0} is not finite")]
    NotFinite(&'static str),
    /// Boxed: a utility error can itself hold an exploration error.
    #[error("utility: {0}")]
    Utility(Box<UtilityError>),
    /// The mapping error's text: it holds an `io::Error` for file writes, which is neither
    /// `Clone` nor `PartialEq`, and a costmap can only fail on its parameters.
    #[error("costmap: {0}")]
    Costmap(String),
}

impl From<UtilityError> for ExploreError {
    fn from(e: UtilityError) -> Self {
        match e {
            UtilityError::Window(inner) => inner,
            other => Self::Utility(Box::new(other)),
        }
    }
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
