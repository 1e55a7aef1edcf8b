//! Where a restarted sensor player carries on: after the last played message its earlier
//! incarnations recorded in the new run's directory.
//!
//! Each played message is recorded with its topic and its schedule `seq`, which together name
//! one position of the schedule, so the next position is where playing resumes; what a killed
//! player published after its last complete chunk is published again.

use std::path::PathBuf;

use publishers::recorder::Recording;

use super::schedule::{PLAYED, Schedule};
use crate::recording::SimTopic;

/// The schedule position after the last played message recorded in `earlier` (the earlier
/// incarnations' recordings, oldest first); 0 when none is readable or none holds one.
pub fn resume_position(schedule: &Schedule, earlier: &[PathBuf]) -> usize {
    earlier
        .iter()
        .rev()
        .find_map(|path| {
            let recording = Recording::open(path).ok()?;
            recording.messages.iter().rev().find_map(|m| {
                let topic = SimTopic::from_name(&m.topic).filter(|t| PLAYED.contains(t))?;
                schedule.position(topic, m.seq)
            })
        })
        .map_or(0, |p| p + 1)
}
