//! Sensor replay: a recorded run's sensor messages published again, at their recorded times, as a
//! hardware driver would publish them (the `sensor-player` process).
//!
//! - [`schedule`]: the pure part, a recording's messages as (due time, topic, payload) on a new
//!   clock base with `seq` renumbered per topic
//! - [`source`]: reading a run directory's `sim.mcap` and `sim.K.mcap` into a schedule, with the
//!   damage found on the way
//! - [`resume`]: where a restarted player carries on

pub mod resume;
pub mod schedule;
pub mod source;

pub use schedule::{Due, Entry, PLAYED, Play, REQUIRED, Schedule, ScheduleError};
pub use source::{Damage, RecordedRun, SourceError, load_recorded_run};
