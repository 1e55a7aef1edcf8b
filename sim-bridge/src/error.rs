//! Why a simulator cannot be built, or a step cannot be taken. Each displays as one line.

use thiserror::Error;

/// Building a [`SimNode`](crate::SimNode) failed: the configuration, world or start pose cannot be
/// simulated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// A configuration value the simulator cannot honour (the configuration itself is valid).
    #[error("{key}: {message}")]
    Config { key: &'static str, message: String },
    /// The robot's disc at the start pose overlaps a wall, unknown space or a mover.
    #[error("start ({x:.2}, {y:.2}): {message}")]
    Start { x: f64, y: f64, message: String },
}

/// A step was asked for at a time other than exactly one physics step after the previous one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
#[error(
    "step to {got_ns} ns refused: the simulator is at {now_ns} ns and steps by exactly 1 ms \
     (next {expected_ns} ns)"
)]
pub struct StepError {
    pub now_ns: u64,
    pub expected_ns: u64,
    pub got_ns: u64,
}
