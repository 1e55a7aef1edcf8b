//! `recorder::last_recorded`, what a restarted process resumes from: only a message a subscriber
//! would take (its type by name and size, valid) is taken from an earlier incarnation's recording.

use std::path::{Path, PathBuf};

use bytemuck::Zeroable;
use publishers::Message;
use publishers::msg::state::State;
use publishers::recorder::{RecordingWriter, last_recorded};

fn temp_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swivel-resume-validation-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn state_at(x: f64) -> State {
    let mut s = State::zeroed();
    s.robot_pose = [x, 0.0, 0.0];
    s
}

/// A recording at `path` with one message on topic `state`, registered as `type_name`.
fn record(path: &Path, type_name: &str, state: &State) {
    let mut w = RecordingWriter::create(path).unwrap();
    let id = w
        .add_topic("state", type_name, std::mem::size_of::<State>())
        .unwrap();
    w.write(id, 1, 0, state.as_bytes()).unwrap();
    w.finish().unwrap();
}

#[test]
fn an_invalid_or_foreign_message_is_not_resumed_from() {
    let dir = temp_dir();
    let good = dir.join("control.mcap");
    record(&good, State::TYPE_NAME, &state_at(1.5));
    assert!(state_at(1.5).validate().is_ok());
    let taken = |paths: &[PathBuf]| last_recorded::<State>(paths, "state").map(|s| s.robot_pose[0]);
    assert_eq!(taken(std::slice::from_ref(&good)), Some(1.5));

    // A later incarnation's state with a NaN pose: a subscriber would reject it, and so does
    // the resume, taking the earlier one.
    let nan = dir.join("control.1.mcap");
    record(&nan, State::TYPE_NAME, &state_at(f64::NAN));
    assert!(state_at(f64::NAN).validate().is_err());
    assert_eq!(taken(&[good.clone(), nan]), Some(1.5));

    // The same bytes under another type's name.
    let foreign = dir.join("control.2.mcap");
    record(&foreign, "swivel.Other", &state_at(7.0));
    assert_eq!(taken(&[good, foreign]), Some(1.5));
    std::fs::remove_dir_all(&dir).ok();
}
