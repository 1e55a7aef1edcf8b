//! `Recording::open` checks a file before reading it (issue 18 item 5): only regular files, at
//! most `MAX_RECORDING_BYTES`, and the magic before the rest.

use std::fs::{self, File};
use std::io::{ErrorKind, Write};
use std::path::{Path, PathBuf};

use mcap::MAGIC;
use publishers::recorder::{
    MAX_RECORDING_BYTES, RecordedMessage, Recording, RecordingEnd, RecordingError, read_recording,
    write_messages,
};

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("recording_open_limits")
        .join(test);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// A sparse file of `len` bytes starting with `head` (the rest reads as zeros, costing no disk).
fn sparse(path: &Path, head: &[u8], len: u64) {
    let mut file = File::create(path).unwrap();
    file.write_all(head).unwrap();
    file.set_len(len).unwrap();
}

#[test]
fn sixty_four_megabytes_of_zeros_are_bad_magic() {
    let dir = scratch("zeros");
    let path = dir.join("control.mcap");
    sparse(&path, &[], 64 << 20);
    let recording = Recording::open(&path).unwrap();
    assert!(recording.messages.is_empty());
    assert_eq!(
        recording.end,
        RecordingEnd::Corrupt {
            at_byte: 0,
            reason: "bad magic".into()
        }
    );
}

#[test]
fn a_file_above_the_size_limit_is_refused_before_it_is_read() {
    let dir = scratch("too_large");
    let path = dir.join("control.mcap");
    let len = MAX_RECORDING_BYTES + 1;
    sparse(&path, MAGIC, len);
    match Recording::open(&path).unwrap_err() {
        RecordingError::TooLarge {
            path: named,
            len: got,
            limit,
        } => {
            assert_eq!(named, path);
            assert_eq!(got, len);
            assert_eq!(limit, MAX_RECORDING_BYTES);
        }
        other => panic!("expected TooLarge, got {other}"),
    }
    let _ = fs::remove_file(&path);
}

#[test]
fn what_is_not_a_regular_file_is_refused() {
    let dir = scratch("not_regular");
    let mut paths = vec![dir.clone()];
    if Path::new("/dev/zero").exists() {
        paths.push("/dev/zero".into());
    }
    for path in paths {
        match Recording::open(&path).unwrap_err() {
            RecordingError::Open { source, .. } => {
                assert_eq!(source.kind(), ErrorKind::InvalidInput);
                assert!(
                    source.to_string().starts_with("not a regular file"),
                    "{source}"
                );
            }
            other => panic!("{}: expected Open, got {other}", path.display()),
        }
    }
}

#[test]
fn open_reads_as_read_recording_does() {
    let messages: Vec<RecordedMessage> = (0..2000u64)
        .map(|k| RecordedMessage {
            topic: "t".into(),
            type_name: "T".into(),
            stamp_ns: 1000 * k,
            seq: k,
            payload: vec![k as u8; 64],
        })
        .collect();
    let bytes = write_messages(&messages).unwrap();
    let dir = scratch("alike");
    let cases: [(&str, &[u8]); 5] = [
        ("whole", &bytes),
        ("cut", &bytes[..bytes.len() / 2]),
        ("magic_only", &bytes[..MAGIC.len()]),
        ("short_magic", &bytes[..3]),
        ("empty", &[]),
    ];
    for (name, case) in cases {
        let path = dir.join(format!("{name}.mcap"));
        fs::write(&path, case).unwrap();
        assert_eq!(
            Recording::open(&path).unwrap(),
            read_recording(case),
            "{name}"
        );
    }
    let whole = Recording::open(dir.join("whole.mcap")).unwrap();
    assert_eq!(whole.end, RecordingEnd::Complete);
    assert_eq!(whole.messages, messages);
    let short = Recording::open(dir.join("short_magic.mcap")).unwrap();
    assert_eq!(short.end, RecordingEnd::Truncated { at_byte: 0 });
}
