//! Where a restarted process picks up: the recordings its earlier incarnations left in the run
//! directory (`<stem>.mcap`, then `<stem>.1.mcap`, `<stem>.2.mcap`, …) and the last message of a
//! topic in them, read up to each file's last intact chunk (a killed process leaves no footer).

use std::path::{Path, PathBuf};

use crate::message::Message;
use crate::recorder::Recording;

/// The recording file of incarnation `incarnation` (0: the first start) of process `stem`.
pub fn incarnation_file(dir: &Path, stem: &str, incarnation: u32) -> PathBuf {
    if incarnation == 0 {
        dir.join(format!("{stem}.mcap"))
    } else {
        dir.join(format!("{stem}.{incarnation}.mcap"))
    }
}

/// The recordings of the incarnations before `incarnation` that exist, oldest first.
pub fn earlier_incarnations(dir: &Path, stem: &str, incarnation: u32) -> Vec<PathBuf> {
    (0..incarnation)
        .map(|k| incarnation_file(dir, stem, k))
        .filter(|p| p.is_file())
        .collect()
}

/// The last message recorded on `topic` in `paths` (later files win) that a subscriber would take:
/// of type `T` by name and size, and valid ([`Message::validate`]). Files that cannot be read are
/// skipped, and so is every other message.
pub fn last_recorded<T: Message>(paths: &[PathBuf], topic: &str) -> Option<T> {
    paths.iter().rev().find_map(|path| {
        let recording = Recording::open(path).ok()?;
        recording.messages.iter().rev().find_map(|m| {
            (m.topic == topic && m.type_name == T::TYPE_NAME)
                .then(|| bytemuck::try_pod_read_unaligned::<T>(&m.payload).ok())
                .flatten()
                .filter(|t| t.validate().is_ok())
        })
    })
}

/// Every message on `topic` of type `T` that the incarnations of process `stem` recorded in `dir`,
/// oldest file first, each with its recorded stamp: the whole run's stream, for judging a run
/// (drills, tests). A file that cannot be read is skipped; the first missing incarnation ends the
/// list.
pub fn run_messages<T: Message>(dir: &Path, stem: &str, topic: &str) -> Vec<(u64, T)> {
    let mut out = Vec::new();
    for k in 0.. {
        let path = incarnation_file(dir, stem, k);
        if !path.is_file() {
            break;
        }
        let Ok(recording) = Recording::open(&path) else {
            continue;
        };
        out.extend(
            recording
                .messages
                .iter()
                .filter(|m| m.topic == topic && m.type_name == T::TYPE_NAME)
                .filter_map(|m| {
                    bytemuck::try_pod_read_unaligned::<T>(&m.payload)
                        .ok()
                        .map(|v| (m.stamp_ns, v))
                }),
        );
    }
    out
}
