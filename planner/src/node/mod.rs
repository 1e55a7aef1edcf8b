//! What every planner node shares: admission of input messages with their counters, fixed-rate
//! schedules and output headers.

mod inputs;
mod schedule;

pub use inputs::{Admit, InputCounters, InputGate};
pub use schedule::{Schedule, next_header};
