//! Closed-loop harness for the control node without the simulator: an exact kinematic plant, a
//! test course, and the timed lockstep loop that the NMPC timing benches share.

pub mod closed_loop;
pub mod course;
pub mod planner_stand_in;
pub mod plant;
pub mod stats;
pub mod timing;

pub use closed_loop::{ClosedLoop, TickRecord};
pub use course::Course;
pub use planner_stand_in::{PlannerStandIn, StandInMessages};
pub use plant::{ExactPlant, PlantState, SensorBatch};
pub use timing::{SolveTiming, TimedRun, TimingOptions, time_closed_loop};
