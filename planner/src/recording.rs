//! What the planner records into `planner.mcap`: every topic it publishes, each switchable, in one
//! order shared by the planner process and the in-process lockstep run, so that equal runs give
//! equal bytes. Written in the planner's own loop (the planner is not real-time); the process
//! flushes after every step that published, so a crash loses at most the open chunk.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use publishers::recorder::{RecordingError, RecordingOptions, RecordingWriter, TopicId};
use publishers::topic;
use thiserror::Error;

use crate::node::PlannerOutputs;

/// A topic the planner publishes and records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PlannerTopic {
    Plan,
    Obstacles,
    Headings,
    Diagnostics,
    OdomIcp,
    LocFix,
}

impl PlannerTopic {
    /// Every recorded topic, in the order of the recording's channels.
    pub const ALL: [PlannerTopic; 6] = [
        PlannerTopic::Plan,
        PlannerTopic::Obstacles,
        PlannerTopic::Headings,
        PlannerTopic::Diagnostics,
        PlannerTopic::OdomIcp,
        PlannerTopic::LocFix,
    ];

    /// The topic's name on the wire and in the recording.
    pub fn name(self) -> &'static str {
        match self {
            PlannerTopic::Plan => topic::PLAN.name,
            PlannerTopic::Obstacles => topic::OBSTACLES.name,
            PlannerTopic::Headings => topic::HEADINGS.name,
            PlannerTopic::Diagnostics => topic::DIAGNOSTICS.name,
            PlannerTopic::OdomIcp => topic::ODOM_ICP.name,
            PlannerTopic::LocFix => topic::LOC_FIX.name,
        }
    }

    /// The topic called `name`, if the planner records one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// `--no-record-topics` named a topic the planner does not record.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("--no-record-topics: unknown topic {name:?} (the planner records {})", PlannerTopic::ALL.map(PlannerTopic::name).join(", "))]
pub struct UnknownTopic {
    pub name: String,
}

/// Which topics a recording holds: all by default, some switched off with `--no-record-topics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlannerTopics {
    on: [bool; PlannerTopic::ALL.len()],
}

impl Default for PlannerTopics {
    fn default() -> Self {
        Self::ALL
    }
}

impl PlannerTopics {
    /// Every topic.
    pub const ALL: PlannerTopics = PlannerTopics {
        on: [true; PlannerTopic::ALL.len()],
    };

    /// Every topic but those named in `list` (comma-separated; empty items are ignored).
    pub fn without_list(list: &str) -> Result<Self, UnknownTopic> {
        let mut topics = Self::ALL;
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let t = PlannerTopic::from_name(name).ok_or_else(|| UnknownTopic {
                name: name.to_owned(),
            })?;
            topics = topics.without(t);
        }
        Ok(topics)
    }

    /// These topics but `topic`.
    #[must_use]
    pub fn without(mut self, topic: PlannerTopic) -> Self {
        self.on[topic as usize] = false;
        self
    }

    /// Whether `topic` is recorded.
    pub fn records(&self, topic: PlannerTopic) -> bool {
        self.on[topic as usize]
    }
}

/// Smaller than one plan (4 KiB of waypoints), so the message after a plan (the same step's
/// obstacles, or at most 100 ms later) closes the plan's chunk and it survives a kill -9 from then
/// on; without plans, the 10 Hz obstacles close a chunk about every second.
pub const CHUNK_BYTES: u64 = 4 * 1024;

/// The planner's recording.
pub struct PlannerRecording {
    writer: RecordingWriter<BufWriter<File>>,
    ids: [Option<TopicId>; PlannerTopic::ALL.len()],
    /// Flush after every step that recorded something (a process that may be killed).
    flush_each_step: bool,
    plans: u64,
}

impl PlannerRecording {
    /// Creates the recording at `path` with `topics`.
    pub fn create(
        path: &Path,
        topics: PlannerTopics,
        flush_each_step: bool,
    ) -> Result<Self, RecordingError> {
        let file =
            model::regular_file::create_regular(path).map_err(|source| RecordingError::Create {
                path: path.to_path_buf(),
                source,
            })?;
        let mut writer = RecordingWriter::with_options(
            BufWriter::new(file),
            RecordingOptions::with_chunk_size(CHUNK_BYTES),
        )?;
        let mut ids = [None; PlannerTopic::ALL.len()];
        for t in PlannerTopic::ALL.into_iter().filter(|&t| topics.records(t)) {
            ids[t as usize] = Some(match t {
                PlannerTopic::Plan => writer.add_message_topic(&topic::PLAN)?,
                PlannerTopic::Obstacles => writer.add_message_topic(&topic::OBSTACLES)?,
                PlannerTopic::Headings => writer.add_message_topic(&topic::HEADINGS)?,
                PlannerTopic::Diagnostics => writer.add_message_topic(&topic::DIAGNOSTICS)?,
                PlannerTopic::OdomIcp => writer.add_message_topic(&topic::ODOM_ICP)?,
                PlannerTopic::LocFix => writer.add_message_topic(&topic::LOC_FIX)?,
            });
        }
        Ok(Self {
            writer,
            ids,
            flush_each_step,
            plans: 0,
        })
    }

    /// Plans recorded so far.
    pub fn plans(&self) -> u64 {
        self.plans
    }

    fn write<T: publishers::Message>(
        &mut self,
        topic: PlannerTopic,
        msg: Option<&T>,
    ) -> Result<bool, RecordingError> {
        match (self.ids[topic as usize], msg) {
            (Some(id), Some(m)) => {
                self.writer.write_message(id, m)?;
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// Records what one step published, in the order of [`PlannerTopic::ALL`].
    pub fn record(&mut self, out: &PlannerOutputs) -> Result<(), RecordingError> {
        let plan = self.write(PlannerTopic::Plan, out.plan.as_ref())?;
        if plan {
            self.plans += 1;
        }
        let mut wrote = plan;
        wrote |= self.write(PlannerTopic::Obstacles, out.obstacles.as_ref())?;
        wrote |= self.write(PlannerTopic::Headings, out.headings.as_ref())?;
        wrote |= self.write(PlannerTopic::Diagnostics, out.diagnostics.as_ref())?;
        wrote |= self.write(PlannerTopic::OdomIcp, out.icp.as_ref())?;
        wrote |= self.write(PlannerTopic::LocFix, out.fix.as_ref())?;
        if wrote && self.flush_each_step {
            self.writer.flush()?;
        }
        Ok(())
    }

    /// Closes the recording.
    pub fn finish(self) -> Result<(), RecordingError> {
        self.writer.finish().map(drop)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_switch_turns_off_exactly_the_named_topics_and_refuses_unknown_ones() {
        let t = PlannerTopics::without_list("obstacles,loc/fix").unwrap();
        for topic in PlannerTopic::ALL {
            let off = matches!(topic, PlannerTopic::Obstacles | PlannerTopic::LocFix);
            assert_eq!(t.records(topic), !off, "{topic:?}");
            assert_eq!(PlannerTopic::from_name(topic.name()), Some(topic));
        }
        let err = PlannerTopics::without_list("plan,scan").unwrap_err();
        assert_eq!(err.name, "scan");
        assert!(err.to_string().contains("odom/icp"), "{err}");
    }
}
