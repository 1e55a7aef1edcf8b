//! What every planner node shares: admission of input messages with their counters, fixed-rate
//! schedules, output headers, and what a step takes and publishes.

mod inputs;
mod io;
mod schedule;

pub use inputs::{Admit, InputCounters, InputGate};
pub use io::{PlannerInputs, PlannerOutputs};
pub use schedule::{Schedule, next_header};
