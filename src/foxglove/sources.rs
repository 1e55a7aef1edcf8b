//! The recordings of a run directory: each process's file (`control.mcap`, `sim.mcap`,
//! `planner.mcap`) and its restarts' (`<stem>.K.mcap`), read up to their first damage, keeping the
//! topics the export converts.

use std::collections::BTreeMap;
use std::io;
use std::path::{Path, PathBuf};

use publishers::Message;
use publishers::recorder::{RecordedMessage, Recording, RecordingEnd};
use serde::Serialize;

/// The processes that record, in the order their files are read.
pub const STEMS: [&str; 3] = ["control", "sim", "planner"];

/// One recording file found in the run directory.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SourceFile {
    pub stem: &'static str,
    pub incarnation: u32,
    pub path: PathBuf,
}

impl SourceFile {
    /// The file's name, as reports name it.
    pub fn name(&self) -> String {
        self.path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default()
    }
}

/// The recordings in `dir`: per stem in [`STEMS`] order, incarnations in order.
pub fn find(dir: &Path) -> io::Result<Vec<SourceFile>> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if let Some((stem, incarnation)) = parse_name(name)
            && entry.path().is_file()
        {
            found.push(SourceFile {
                stem,
                incarnation,
                path: entry.path(),
            });
        }
    }
    found.sort_by_key(|f| {
        let order = STEMS.iter().position(|s| *s == f.stem);
        (order, f.incarnation)
    });
    Ok(found)
}

/// `control.mcap` → (control, 0), `control.2.mcap` → (control, 2), anything else → `None`.
fn parse_name(name: &str) -> Option<(&'static str, u32)> {
    let base = name.strip_suffix(".mcap")?;
    STEMS.iter().find_map(|&stem| {
        let rest = base.strip_prefix(stem)?;
        if rest.is_empty() {
            return Some((stem, 0));
        }
        let k = rest.strip_prefix('.')?;
        // Digits only: `control.01.mcap` or `control.+1.mcap` are not the recorder's names.
        (!k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()) && !k.starts_with('0'))
            .then(|| k.parse().ok())
            .flatten()
            .map(|k| (stem, k))
    })
}

/// What reading one file gave.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SourceReport {
    pub file: String,
    /// Messages read (all topics, up to the first damage).
    pub messages: usize,
    /// `complete`, `truncated` or `damaged`.
    pub end: &'static str,
    /// The offset of the damage, if any.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub at_byte: Option<u64>,
}

/// The messages of every stem that the export may convert, in file order.
#[derive(Debug, Default)]
pub struct Sources {
    by_stem: BTreeMap<&'static str, Vec<RecordedMessage>>,
    pub reports: Vec<SourceReport>,
    /// One line per damaged or unreadable file.
    pub warnings: Vec<String>,
}

impl Sources {
    /// Reads `files`, keeping the messages whose topic is in `topics`.
    pub fn read(files: &[SourceFile], topics: &[&str]) -> Self {
        let mut sources = Sources::default();
        for file in files {
            let name = file.name();
            let recording = match Recording::open(&file.path) {
                Ok(r) => r,
                Err(e) => {
                    sources.warnings.push(format!("{e}; left out"));
                    continue;
                }
            };
            let count = recording.messages.len();
            let (end, at_byte) = match &recording.end {
                RecordingEnd::Complete => ("complete", None),
                RecordingEnd::Truncated { at_byte } => {
                    sources.warnings.push(format!(
                        "{name}: truncated at byte {at_byte}; exported the {count} messages before it"
                    ));
                    ("truncated", Some(*at_byte))
                }
                RecordingEnd::Corrupt { at_byte, reason } => {
                    sources.warnings.push(format!(
                        "{name}: damaged at byte {at_byte} ({reason}); exported the {count} messages before it"
                    ));
                    ("damaged", Some(*at_byte))
                }
            };
            sources.reports.push(SourceReport {
                file: name,
                messages: count,
                end,
                at_byte,
            });
            sources.by_stem.entry(file.stem).or_default().extend(
                recording
                    .messages
                    .into_iter()
                    .filter(|m| topics.contains(&m.topic.as_str())),
            );
        }
        sources
    }

    /// The messages on `topic` of the first stem in `stems` that recorded any.
    pub fn first_of<'a>(&'a self, topic: &str, stems: &[&str]) -> Vec<&'a RecordedMessage> {
        stems
            .iter()
            .map(|stem| self.on(topic, &[stem]))
            .find(|messages| !messages.is_empty())
            .unwrap_or_default()
    }

    /// The messages on `topic` of every stem in `stems`, stem after stem.
    pub fn on<'a>(&'a self, topic: &str, stems: &[&str]) -> Vec<&'a RecordedMessage> {
        let mut messages = Vec::new();
        for stem in stems {
            if let Some(recorded) = self.by_stem.get(*stem) {
                messages.extend(recorded.iter().filter(|m| m.topic == topic));
            }
        }
        messages
    }
}

/// A recorded message as `T`, if it has `T`'s type and size and passes `T`'s validation.
pub fn decode<T: Message>(m: &RecordedMessage) -> Option<T> {
    if m.type_name != T::TYPE_NAME || m.payload.len() != std::mem::size_of::<T>() {
        return None;
    }
    let msg: T = bytemuck::pod_read_unaligned(&m.payload);
    msg.validate().is_ok().then_some(msg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recording_names_give_stem_and_incarnation() {
        assert_eq!(parse_name("control.mcap"), Some(("control", 0)));
        assert_eq!(parse_name("sim.3.mcap"), Some(("sim", 3)));
        assert_eq!(parse_name("planner.12.mcap"), Some(("planner", 12)));
        for other in [
            "foxglove.mcap",
            "control.mcap.tmp",
            "control.01.mcap",
            "control.x.mcap",
            "control..mcap",
            "simulator.mcap",
            "control.tum",
        ] {
            assert_eq!(parse_name(other), None, "{other}");
        }
    }

    #[test]
    fn files_are_found_in_stem_then_incarnation_order() {
        let dir = std::env::temp_dir().join(format!("swivel-sources-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        for name in [
            "planner.mcap",
            "control.10.mcap",
            "control.2.mcap",
            "control.mcap",
            "sim.mcap",
            "foxglove.mcap",
        ] {
            std::fs::write(dir.join(name), b"").unwrap();
        }
        let names: Vec<String> = find(&dir).unwrap().iter().map(SourceFile::name).collect();
        assert_eq!(
            names,
            [
                "control.mcap",
                "control.2.mcap",
                "control.10.mcap",
                "sim.mcap",
                "planner.mcap"
            ]
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
