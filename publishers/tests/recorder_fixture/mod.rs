//! Shared input of the recorder tests: a deterministic message stream over topics of different
//! payload sizes, the messages a reader should return for it, and the recording it makes.

use std::io::{Cursor, Seek, Write};
use std::path::PathBuf;

use publishers::recorder::{RecordedMessage, RecordingOptions, RecordingWriter, TopicId};

/// (topic, type, payload size). Two topics share a type, so they share a schema.
pub const TOPICS: [(&str, &str, usize); 4] = [
    ("imu/base", "swivel::Imu", 48),
    ("imu/camera", "swivel::Imu", 48),
    ("encoders/wheels", "swivel::WheelEncoders", 24),
    ("scan", "swivel::Scan", 720),
];

pub struct Sample {
    pub topic: usize,
    pub stamp_ns: u64,
    pub seq: u64,
    pub payload: Vec<u8>,
}

/// `n` messages: mostly IMU, some encoders, a scan every tenth. Each topic's seq starts just
/// below 2^32, so that it crosses the 32 bits MCAP's own sequence field can hold.
pub fn samples(n: usize) -> Vec<Sample> {
    let mut seqs = [u64::from(u32::MAX) - 2; TOPICS.len()];
    (0..n)
        .map(|i| {
            let topic = match i % 10 {
                0 => 3,
                8 => 2,
                k if k % 2 == 1 => 0,
                _ => 1,
            };
            let seq = seqs[topic];
            seqs[topic] += 1;
            let payload = (0..TOPICS[topic].2)
                .map(|j| (i.wrapping_mul(31) ^ j.wrapping_mul(7)) as u8)
                .collect();
            Sample {
                topic,
                stamp_ns: 1_000_000 * i as u64 + 17,
                seq,
                payload,
            }
        })
        .collect()
}

/// What reading `samples` back should give.
pub fn expected(samples: &[Sample]) -> Vec<RecordedMessage> {
    samples
        .iter()
        .map(|s| RecordedMessage {
            topic: TOPICS[s.topic].0.to_owned(),
            type_name: TOPICS[s.topic].1.to_owned(),
            stamp_ns: s.stamp_ns,
            seq: s.seq,
            payload: s.payload.clone(),
        })
        .collect()
}

/// Registers [`TOPICS`], in order.
pub fn register<W: Write + Seek>(w: &mut RecordingWriter<W>) -> Vec<TopicId> {
    TOPICS
        .iter()
        .map(|&(topic, type_name, size)| w.add_topic(topic, type_name, size).unwrap())
        .collect()
}

/// The finished recording of `samples`, with chunks of `chunk_size` bytes.
pub fn record(samples: &[Sample], chunk_size: u64) -> Vec<u8> {
    let options = RecordingOptions {
        chunk_size,
        chunk_period_ns: None,
    };
    let mut w = RecordingWriter::with_options(Cursor::new(Vec::new()), options).unwrap();
    let ids = register(&mut w);
    for s in samples {
        w.write(ids[s.topic], s.stamp_ns, s.seq, &s.payload)
            .unwrap();
    }
    w.finish().unwrap().into_inner()
}

/// A fresh path for a test's file, in the target's scratch directory.
pub fn temp_path(name: &str) -> PathBuf {
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR"))
        .join(format!("recorder-{name}-{}.mcap", std::process::id()));
    let _ = std::fs::remove_file(&path);
    path
}
