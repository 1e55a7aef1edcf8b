//! Writing a run directory's companion MCAP: which recorded topic or run file feeds each channel,
//! and the file itself, through the Foxglove SDK's MCAP writer on a private context (protobuf
//! messages under the SDK's schemas, uncompressed, pinned chunk size, messages logged in time
//! order with their recorded stamps, so the same run directory always gives the same bytes for
//! one SDK version; the Header's library string names that version).
//!
//! A topic recorded by two processes is taken from one, the first of its list that has it:
//! the planner's plans, obstacles and headings as it published them, else as rt-core consumed
//! them; rt-core's `cmd/motors` as commanded, else as the simulator received them. The ground
//! truth comes from the simulator's recording, else from `truth.csv` (10 Hz, for in-process runs,
//! whose only recording is `control.mcap`). `/map` is the final `map.pgm` only: the grid over
//! time is not recorded, so it is written once at the run's first stamp (to show from the start)
//! and once at its last; `/slam/path` is likewise the final `slam.tum` at both stamps.

use std::collections::BTreeMap;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

use foxglove::{Encode, PartialMetadata, Schema};
use publishers::Message;
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use publishers::recorder::RecordedMessage;
use publishers::topic;
use serde::Serialize;
use thiserror::Error;

use super::convert::{self, TruthPose};
use super::encode;
use super::records;
use super::sources::{self, SourceReport, Sources};

/// The default output file name inside the run directory.
pub const DEFAULT_FILE: &str = "foxglove.mcap";
/// Target uncompressed chunk size, bytes (pinned: the chunking is part of the bytes).
const CHUNK_SIZE: u64 = 1 << 20;

/// Why a run directory could not be exported.
#[derive(Debug, Error)]
pub enum ExportError {
    #[error("{}: not a directory", .0.display())]
    NotADirectory(PathBuf),
    #[error("{}: no recording (control.mcap, sim.mcap or planner.mcap)", .0.display())]
    NoRecording(PathBuf),
    #[error("{}: is one of the run's recordings; choose another --out", .0.display())]
    WouldOverwrite(PathBuf),
    /// Every recording is damaged before its first message (or holds none): there is nothing
    /// to show, so no file is written. The reason is the first warning.
    #[error("{}: no readable message in its recordings ({reason})", dir.display())]
    NothingReadable { dir: PathBuf, reason: String },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Foxglove {
        path: PathBuf,
        source: foxglove::FoxgloveError,
    },
}

impl ExportError {
    /// The user's input is at fault (exit 2), not the run time (exit 1).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            ExportError::NotADirectory(_)
                | ExportError::NoRecording(_)
                | ExportError::WouldOverwrite(_)
                | ExportError::NothingReadable { .. }
        )
    }
}

/// One channel of the written file.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ChannelReport {
    pub topic: &'static str,
    pub schema: String,
    pub messages: usize,
    /// Where its messages come from: a recording's stem and topic, or a run file.
    pub source: String,
}

/// What an export wrote.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ExportReport {
    pub out: PathBuf,
    pub bytes: u64,
    pub messages: usize,
    pub channels: Vec<ChannelReport>,
    pub sources: Vec<SourceReport>,
    /// One line each: damaged recordings, messages that failed validation, unusable run files.
    pub warnings: Vec<String>,
}

/// The recorded topics the export reads; every other topic is dropped on reading.
const READ_TOPICS: [&str; 9] = [
    topic::STATE.name,
    topic::GROUND_TRUTH.name,
    topic::SCAN.name,
    topic::PLAN.name,
    topic::OBSTACLES.name,
    topic::HEADINGS.name,
    topic::CMD_MOTORS.name,
    topic::CONTROL_STATUS.name,
    topic::DIAGNOSTICS.name,
];

/// The message type recorded on `topic`, for warnings.
fn type_of(topic: &str) -> &'static str {
    topic::all_topics()
        .iter()
        .find(|t| t.name == topic)
        .map_or("message type", |t| t.type_name)
}

/// A channel's messages before writing: (log time, encoded bytes). Encoded at once, since a
/// message struct takes several times the memory of its encoding.
struct Channel {
    topic: &'static str,
    schema: Schema,
    encoding: String,
    source: String,
    messages: Vec<(u64, Vec<u8>)>,
}

impl Channel {
    fn new<T: Encode>(
        topic: &'static str,
        source: String,
        messages: impl IntoIterator<Item = (u64, T)>,
    ) -> Self {
        Channel {
            topic,
            schema: T::get_schema().expect("every exported type has a schema"),
            encoding: T::get_message_encoding(),
            source,
            messages: messages.into_iter().map(|(t, m)| (t, encode(&m))).collect(),
        }
    }
}

/// Recorded messages left out per topic because they are not of the expected type and size or
/// fail its validation (a recording from another version of the message types, or damage).
type Skipped = BTreeMap<String, usize>;

/// Decodes `T` from recorded messages, counting in `skipped` those that do not decode or
/// validate.
fn decode_all<T: Message>(messages: &[&RecordedMessage], skipped: &mut Skipped) -> Vec<T> {
    let decoded: Vec<T> = messages.iter().filter_map(|m| sources::decode(m)).collect();
    if decoded.len() < messages.len() {
        *skipped.entry(messages[0].topic.clone()).or_default() += messages.len() - decoded.len();
    }
    decoded
}

/// Exports the run in `dir` to `out` (default `dir/foxglove.mcap`).
pub fn export_run(dir: &Path, out: Option<&Path>) -> Result<ExportReport, ExportError> {
    if !dir.is_dir() {
        return Err(ExportError::NotADirectory(dir.to_path_buf()));
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ExportError::Io { path, source }
    };
    let files = sources::find(dir).map_err(io(dir))?;
    if files.is_empty() {
        return Err(ExportError::NoRecording(dir.to_path_buf()));
    }
    let out = out.map_or_else(|| dir.join(DEFAULT_FILE), Path::to_path_buf);
    if let Ok(target) = out.canonicalize()
        && files
            .iter()
            .any(|f| f.path.canonicalize().is_ok_and(|p| p == target))
    {
        return Err(ExportError::WouldOverwrite(out));
    }
    let sources = Sources::read(&files, &READ_TOPICS);
    let mut warnings = sources.warnings.clone();
    let mut skipped = Skipped::new();
    let mut channels = recorded_channels(dir, &sources, &mut skipped, &mut warnings);
    // The converted channels hold all that is needed of the recordings from here on.
    let source_reports = sources.reports.clone();
    drop(sources);
    for (topic, n) in skipped {
        warnings.push(format!(
            "{n} recorded `{topic}` messages are not swivel's {} or fail its validation; left out",
            type_of(&topic)
        ));
    }
    let stamps = channels
        .iter()
        .flat_map(|c| c.messages.iter().map(|(t, _)| *t));
    let (first, last) = (stamps.clone().min().unwrap_or(0), stamps.max().unwrap_or(0));
    channels.extend(run_file_channels(dir, first, last, &mut warnings));
    channels.retain(|c| !c.messages.is_empty());
    if channels.is_empty() {
        return Err(ExportError::NothingReadable {
            dir: dir.to_path_buf(),
            reason: warnings
                .first()
                .cloned()
                .unwrap_or_else(|| "they hold no message".to_owned()),
        });
    }

    let bytes = write_mcap(&out, &channels)?;
    Ok(ExportReport {
        out,
        bytes,
        messages: channels.iter().map(|c| c.messages.len()).sum(),
        channels: channels
            .iter()
            .map(|c| ChannelReport {
                topic: c.topic,
                schema: c.schema.name.clone(),
                messages: c.messages.len(),
                source: c.source.clone(),
            })
            .collect(),
        sources: source_reports,
        warnings,
    })
}

/// The stems a topic is taken from, in preference order.
const CONTROL: &[&str] = &["control"];
const SIM: &[&str] = &["sim"];
const PLANNER_THEN_CONTROL: &[&str] = &["planner", "control"];
const CONTROL_THEN_SIM: &[&str] = &["control", "sim"];

/// Which stem of `stems` a channel's `topic` is taken from, for the report.
fn source_of(stems: &[&str], sources: &Sources, topic: &str) -> String {
    let stem = stems
        .iter()
        .find(|s| !sources.on(topic, &[s]).is_empty())
        .copied()
        .unwrap_or("none");
    format!("{stem}.mcap {topic}")
}

fn recorded_channels(
    dir: &Path,
    sources: &Sources,
    skipped: &mut Skipped,
    warnings: &mut Vec<String>,
) -> Vec<Channel> {
    let states: Vec<State> = decode_all(&sources.first_of(topic::STATE.name, CONTROL), skipped);
    let state_source = source_of(CONTROL, sources, topic::STATE.name);

    let recorded_truth: Vec<TruthPose> =
        decode_all::<GroundTruth>(&sources.first_of(topic::GROUND_TRUTH.name, SIM), skipped)
            .iter()
            .map(TruthPose::from)
            .collect();
    let (truth, truth_source) = if recorded_truth.is_empty() {
        (truth_csv(dir, warnings), "truth.csv".to_owned())
    } else {
        (
            recorded_truth,
            source_of(SIM, sources, topic::GROUND_TRUTH.name),
        )
    };

    let tf = states
        .iter()
        .flat_map(|s| convert::state_transforms(s).map(|m| (s.header.stamp_ns, m)))
        .chain(
            truth
                .iter()
                .flat_map(|g| convert::truth_transforms(g).map(|m| (g.stamp_ns, m))),
        );
    let tf_source = [
        (!states.is_empty()).then(|| state_source.clone()),
        (!truth.is_empty()).then(|| truth_source.clone()),
    ]
    .into_iter()
    .flatten()
    .collect::<Vec<_>>()
    .join(", ");

    let mut channels = vec![
        Channel::new("/tf", tf_source, tf),
        Channel::new(
            "/state/pose",
            state_source.clone(),
            states
                .iter()
                .map(|s| (s.header.stamp_ns, convert::state_pose(s))),
        ),
        Channel::new(
            "/state/merged",
            state_source,
            states
                .iter()
                .map(|s| (s.header.stamp_ns, convert::merged_pose(s))),
        ),
        Channel::new(
            "/ground_truth/pose",
            truth_source,
            truth.iter().map(|g| (g.stamp_ns, convert::truth_pose(g))),
        ),
    ];
    channels.push(from_topic::<Scan, _>(
        "/scan",
        topic::SCAN.name,
        SIM,
        sources,
        skipped,
        convert::scan,
    ));
    channels.push(from_topic::<Plan, _>(
        "/plan",
        topic::PLAN.name,
        PLANNER_THEN_CONTROL,
        sources,
        skipped,
        convert::plan,
    ));
    channels.push(from_topic::<Obstacles, _>(
        "/obstacles",
        topic::OBSTACLES.name,
        PLANNER_THEN_CONTROL,
        sources,
        skipped,
        convert::obstacles,
    ));
    channels.push(from_topic::<Headings, _>(
        "/headings",
        topic::HEADINGS.name,
        PLANNER_THEN_CONTROL,
        sources,
        skipped,
        convert::headings,
    ));
    channels.push(from_topic::<MotorCommand, _>(
        "/cmd/motors",
        topic::CMD_MOTORS.name,
        CONTROL_THEN_SIM,
        sources,
        skipped,
        convert::motor_command,
    ));
    channels.push(from_topic::<ControlStatus, _>(
        "/control/status",
        topic::CONTROL_STATUS.name,
        CONTROL,
        sources,
        skipped,
        convert::control_status,
    ));
    // Each process records only its own diagnostics, so every stem's are kept.
    let diagnostics: Vec<Diagnostics> = decode_all(
        &sources.on(topic::DIAGNOSTICS.name, &sources::STEMS),
        skipped,
    );
    channels.push(Channel::new::<records::Diagnostics>(
        "/diagnostics",
        format!("every recording's {}", topic::DIAGNOSTICS.name),
        diagnostics
            .iter()
            .map(|d| (d.header.stamp_ns, convert::diagnostics(d))),
    ));
    channels
}

/// A channel with one message per recorded message of type `T` on `topic`.
fn from_topic<T: Message, M: Encode>(
    out_topic: &'static str,
    topic: &str,
    stems: &[&str],
    sources: &Sources,
    skipped: &mut Skipped,
    convert: fn(&T) -> M,
) -> Channel {
    let messages = decode_all::<T>(&sources.first_of(topic, stems), skipped);
    Channel::new(
        out_topic,
        source_of(stems, sources, topic),
        messages.iter().map(|m| (m.header().stamp_ns, convert(m))),
    )
}

/// The ground truth of `truth.csv`, if the run has one that reads.
fn truth_csv(dir: &Path, warnings: &mut Vec<String>) -> Vec<TruthPose> {
    let path = dir.join("truth.csv");
    let Ok(file) = std::fs::File::open(&path) else {
        return Vec::new();
    };
    match eval::truth::read_truth_csv(BufReader::new(file)) {
        Ok(rows) => rows.iter().filter_map(TruthPose::from_row).collect(),
        Err(e) => {
            warnings.push(format!("truth.csv: {e}; /ground_truth left out"));
            Vec::new()
        }
    }
}

/// `/map` from `map.yaml` + `map.pgm` and `/slam/path` from `slam.tum`, each at `first` and
/// `last` (once if they are equal).
fn run_file_channels(
    dir: &Path,
    first: u64,
    last: u64,
    warnings: &mut Vec<String>,
) -> Vec<Channel> {
    let stamps: Vec<u64> = if first == last {
        vec![first]
    } else {
        vec![first, last]
    };
    let mut channels = Vec::new();
    let map_yaml = dir.join("map.yaml");
    if map_yaml.is_file() {
        match model::map_io::load(&map_yaml) {
            Ok(map) => channels.push(Channel::new(
                "/map",
                "map.yaml".to_owned(),
                stamps.iter().map(|&t| (t, convert::grid(&map.grid, t))),
            )),
            Err(e) => warnings.push(format!("{e}; /map left out")),
        }
    }
    let slam = dir.join("slam.tum");
    if slam.is_file() {
        match eval::read_tum(&slam) {
            Ok(poses) => channels.push(Channel::new(
                "/slam/path",
                "slam.tum".to_owned(),
                stamps.iter().map(|&t| (t, convert::tum_path(&poses, t))),
            )),
            Err(e) => warnings.push(format!("{e}; /slam/path left out")),
        }
    }
    channels
}

/// Writes `channels` (all non-empty) to `out` through a temporary file beside it, so an
/// interrupted export never leaves a half file under the final name; returns the file's size.
fn write_mcap(out: &Path, channels: &[Channel]) -> Result<u64, ExportError> {
    let mut tmp = out.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let written = write_file(&tmp, out, channels);
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

fn write_file(tmp: &Path, out: &Path, channels: &[Channel]) -> Result<u64, ExportError> {
    let io = |source| ExportError::Io {
        path: out.to_path_buf(),
        source,
    };
    let sdk = |source| ExportError::Foxglove {
        path: out.to_path_buf(),
        source,
    };
    let file = model::regular_file::create_regular(tmp).map_err(io)?;
    // A context of this export's own: nothing else logs into it, and dropping it ends it.
    let ctx = foxglove::Context::new();
    let options = foxglove::McapWriteOptions::new()
        .compression(None)
        .chunk_size(Some(CHUNK_SIZE));
    let writer = ctx
        .mcap_writer_with_options(options)
        .create(BufWriter::new(file))
        .map_err(sdk)?;
    let mut raw = Vec::with_capacity(channels.len());
    for c in channels {
        raw.push(
            ctx.channel_builder(c.topic)
                .schema(c.schema.clone())
                .message_encoding(c.encoding.clone())
                .build_raw()
                .map_err(sdk)?,
        );
    }
    // Messages in time order across channels; within a time, channel order, then each channel's.
    let mut order: Vec<(u64, usize, usize)> = channels
        .iter()
        .enumerate()
        .flat_map(|(c, ch)| {
            ch.messages
                .iter()
                .enumerate()
                .map(move |(k, (t, _))| (*t, c, k))
        })
        .collect();
    order.sort_unstable();
    for (t, c, k) in order {
        raw[c].log_with_meta(
            &channels[c].messages[k].1,
            PartialMetadata::with_log_time(t),
        );
    }
    let mut inner = writer.close().map_err(sdk)?;
    inner.flush().map_err(io)?;
    drop(inner);
    std::fs::rename(tmp, out).map_err(io)?;
    std::fs::metadata(out).map(|m| m.len()).map_err(io)
}
