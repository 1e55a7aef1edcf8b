//! The sensor player's schedule: a recording's sensor messages, in recorded order, as (due time,
//! topic, payload) re-stamped onto a new clock base with `seq` renumbered per topic.
//!
//! Pure: built from messages, played from any position onto any base; no clock, no I/O. A
//! message's new stamp keeps its recorded offset from the message playing starts at, to the
//! nanosecond, so stamp differences (the IMUs' timestamp jitter included) are the recorded ones.
//! It is due at its stamp, or right after the message before it if that is later (a jittered IMU
//! sample stamped before its predecessor): order is never changed, as a driver publishes in
//! sampling order.

use publishers::msg::camera::CameraFrame;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::imu::Imu;
use publishers::msg::scan::Scan;
use publishers::recorder::RecordedMessage;
use publishers::{Header, Message};
use thiserror::Error;

use crate::recording::SimTopic;

/// The topics the player publishes, as sim-bridge does.
pub const PLAYED: [SimTopic; 7] = [
    SimTopic::ImuBase,
    SimTopic::ImuCamera,
    SimTopic::EncodersWheels,
    SimTopic::EncodersCamera,
    SimTopic::Scan,
    SimTopic::Camera,
    SimTopic::GroundTruth,
];

/// The topics a recording must hold to be played: what rt-core and the planner consume. The
/// ground truth is played when it is there (for the evaluation), but nobody needs it to run.
pub const REQUIRED: [SimTopic; 6] = [
    SimTopic::ImuBase,
    SimTopic::ImuCamera,
    SimTopic::EncodersWheels,
    SimTopic::EncodersCamera,
    SimTopic::Scan,
    SimTopic::Camera,
];

/// Why a recording cannot be played.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ScheduleError {
    #[error(
        "the recording has no {} messages (recorded with them switched off, or by an older \
         sim-bridge): a sensor replay needs {}",
        missing.join(", "),
        REQUIRED.map(SimTopic::name).join(", ")
    )]
    Missing { missing: Vec<&'static str> },
    #[error("{topic} message {index} of the recording is not a valid {type_name}: {reason}")]
    Invalid {
        topic: &'static str,
        type_name: &'static str,
        /// Its position among the recording's messages of that topic, from 0.
        index: usize,
        reason: String,
    },
}

/// One scheduled message, as recorded.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    pub topic: SimTopic,
    /// The recorded stamp, ns.
    pub stamp_ns: u64,
    /// Its number among the schedule's messages of its topic, from 0: the `seq` it is played with.
    pub seq: u64,
    /// The recorded message, header included.
    pub payload: Vec<u8>,
}

/// A recording's played messages in recorded order.
#[derive(Debug, Clone, Default)]
pub struct Schedule {
    entries: Vec<Entry>,
    /// Per topic, the positions of its entries: `positions[t][seq]`.
    positions: [Vec<usize>; SimTopic::ALL.len()],
    /// Messages left out because their stamp was before their topic's previous one.
    backwards: u64,
}

impl Schedule {
    /// The schedule of `messages` (a recording's, in recorded order; topics that are not played,
    /// such as `cmd/motors`, are skipped). Every played message must be a valid message of its
    /// topic's type; one stamped before its topic's previous message (the overlap of two
    /// incarnations' recordings) is left out and counted.
    pub fn new(messages: impl IntoIterator<Item = RecordedMessage>) -> Result<Self, ScheduleError> {
        let mut s = Schedule::default();
        let mut read = [0usize; SimTopic::ALL.len()];
        let mut last_stamp: [Option<u64>; SimTopic::ALL.len()] = [None; SimTopic::ALL.len()];
        for m in messages {
            let Some(topic) = SimTopic::from_name(&m.topic).filter(|t| PLAYED.contains(t)) else {
                continue;
            };
            let t = topic as usize;
            let index = read[t];
            read[t] += 1;
            check(topic, &m.payload).map_err(|(type_name, reason)| ScheduleError::Invalid {
                topic: topic.name(),
                type_name,
                index,
                reason,
            })?;
            if last_stamp[t].is_some_and(|last| m.stamp_ns < last) {
                s.backwards += 1;
                continue;
            }
            last_stamp[t] = Some(m.stamp_ns);
            s.positions[t].push(s.entries.len());
            s.entries.push(Entry {
                topic,
                stamp_ns: m.stamp_ns,
                seq: s.positions[t].len() as u64 - 1,
                payload: m.payload,
            });
        }
        let missing: Vec<&'static str> = REQUIRED
            .into_iter()
            .filter(|t| s.positions[*t as usize].is_empty())
            .map(SimTopic::name)
            .collect();
        if missing.is_empty() {
            Ok(s)
        } else {
            Err(ScheduleError::Missing { missing })
        }
    }

    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }

    pub fn len(&self) -> usize {
        self.entries.len()
    }

    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Scheduled messages of `topic`.
    pub fn count(&self, topic: SimTopic) -> usize {
        self.positions[topic as usize].len()
    }

    /// Messages left out because their stamp went back on their topic.
    pub fn backwards(&self) -> u64 {
        self.backwards
    }

    /// The first scheduled message of `topic`.
    pub fn first(&self, topic: SimTopic) -> Option<&Entry> {
        let &p = self.positions[topic as usize].first()?;
        Some(&self.entries[p])
    }

    /// The position of the message of `topic` played with `seq`.
    pub fn position(&self, topic: SimTopic, seq: u64) -> Option<usize> {
        let seq = usize::try_from(seq).ok()?;
        self.positions[topic as usize].get(seq).copied()
    }

    /// Recorded time from the message at `from` to the last one, ns.
    pub fn span_from_ns(&self, from: usize) -> u64 {
        match (self.entries.get(from), self.entries.last()) {
            (Some(a), Some(b)) => b.stamp_ns.saturating_sub(a.stamp_ns),
            _ => 0,
        }
    }

    /// The messages from position `from` on, re-stamped so that the one at `from` is stamped (and
    /// due) at `base_ns`.
    pub fn play(&self, from: usize, base_ns: u64) -> Play<'_> {
        Play {
            entries: self.entries.get(from..).unwrap_or_default(),
            origin_ns: self.entries.get(from).map_or(0, |e| e.stamp_ns),
            base_ns,
            last_due_ns: base_ns,
        }
    }
}

/// Checks that `payload` is a valid message of `topic`'s type; the type's name and the reason if
/// not.
fn check(topic: SimTopic, payload: &[u8]) -> Result<(), (&'static str, String)> {
    fn valid<T: Message>(payload: &[u8]) -> Result<(), (&'static str, String)> {
        let size = std::mem::size_of::<T>();
        if payload.len() != size {
            return Err((
                T::TYPE_NAME,
                format!("{} bytes, the type has {size}", payload.len()),
            ));
        }
        bytemuck::pod_read_unaligned::<T>(payload)
            .validate()
            .map_err(|e| (T::TYPE_NAME, e.to_string()))
    }
    match topic {
        SimTopic::ImuBase | SimTopic::ImuCamera => valid::<Imu>(payload),
        SimTopic::EncodersWheels => valid::<WheelEncoders>(payload),
        SimTopic::EncodersCamera => valid::<CameraEncoder>(payload),
        SimTopic::Scan => valid::<Scan>(payload),
        SimTopic::Camera => valid::<CameraFrame>(payload),
        SimTopic::GroundTruth => valid::<GroundTruth>(payload),
        // Never scheduled: `new` keeps only the played topics.
        SimTopic::CmdMotors => Err(("", "not a played topic".to_owned())),
    }
}

/// The schedule played onto a clock base, message by message.
#[derive(Debug, Clone)]
pub struct Play<'a> {
    entries: &'a [Entry],
    origin_ns: u64,
    base_ns: u64,
    last_due_ns: u64,
}

/// One message to publish.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Due<'a> {
    /// When to publish it, ns on the new clock.
    pub due_ns: u64,
    pub topic: SimTopic,
    /// Its new stamp and sequence number.
    pub header: Header,
    /// The recorded message (with the recorded header).
    pub recorded: &'a [u8],
}

impl Due<'_> {
    /// Writes the recorded message with the new header into `msg`. `T` must be the topic's type
    /// (the schedule checked the recorded size against it); another size panics.
    pub fn write_into<T: Message>(&self, msg: &mut T) {
        bytemuck::bytes_of_mut(msg).copy_from_slice(self.recorded);
        *msg.header_mut() = self.header;
    }

    /// The recorded message with the new header, as a `T`.
    pub fn message<T: Message>(&self) -> T {
        let mut msg: T = bytemuck::Zeroable::zeroed();
        self.write_into(&mut msg);
        msg
    }
}

impl<'a> Iterator for Play<'a> {
    type Item = Due<'a>;

    fn next(&mut self) -> Option<Due<'a>> {
        let (e, rest) = self.entries.split_first()?;
        self.entries = rest;
        // Offsets may be negative (a jittered IMU sample stamped before the first message); a
        // base closer to 0 than that, or beyond u64, saturates.
        let offset = i128::from(e.stamp_ns) - i128::from(self.origin_ns);
        let stamp = i128::from(self.base_ns) + offset;
        let stamp_ns = u64::try_from(stamp.max(0)).unwrap_or(u64::MAX);
        self.last_due_ns = self.last_due_ns.max(stamp_ns);
        Some(Due {
            due_ns: self.last_due_ns,
            topic: e.topic,
            header: Header {
                stamp_ns,
                seq: e.seq,
            },
            recorded: &e.payload,
        })
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        (self.entries.len(), Some(self.entries.len()))
    }
}

#[cfg(test)]
mod tests;
