//! `swivel replay` on real runs: a real-time three-process recording replays bit-identical; a
//! replay from a keyframe agrees with the full one; a tampered payload is a divergence naming its
//! tick, topic and field (exit 1); a flipped byte is a corrupt chunk (exit 1); a truncated file
//! replays up to its last complete tick and says so (exit 0); bad input is exit 2 with one line,
//! and so is a run directory holding another run's recordings in a restart's place.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::{run_dir, start_run, swivel, wait_exit};
use publishers::msg::state::State;
use publishers::recorder::{RecordingEnd, RecordingWriter, read_recording, write_messages};

fn replay(args: &[&str], target: &Path) -> Output {
    Command::new(swivel())
        .arg("replay")
        .args(args)
        .arg(target)
        .output()
        .expect("run swivel replay")
}

fn json(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "no JSON on stdout ({e}): {}{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        )
    })
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A 12 s exploring run in process (two keyframes: ticks 0 and 1000), made once per test binary.
fn explored() -> &'static PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| {
        let dir = run_dir("replay-cli");
        let out = Command::new(swivel())
            .args(["explore", "--duration", "12", "--seed", "2", "--out"])
            .arg(&dir)
            .output()
            .expect("run swivel explore");
        assert!(out.status.success(), "{}", stderr(&out));
        dir
    })
}

/// A copy of `explored()`'s control recording under `name`, passed through `edit`.
fn copy_with(name: &str, edit: impl FnOnce(Vec<u8>) -> Vec<u8>) -> PathBuf {
    let bytes = std::fs::read(explored().join("control.mcap")).unwrap();
    let path = explored().parent().unwrap().join(name);
    std::fs::write(&path, edit(bytes)).unwrap();
    path
}

#[test]
fn a_full_replay_and_one_from_a_keyframe_are_bit_identical() {
    let out = replay(&["--json"], explored());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let full = json(&out);
    assert_eq!(full["identical"], true);
    assert_eq!(full["ticks"], 1200);
    assert_eq!(full["files"][0]["keyframes_matched"], 1);

    let out = replay(&["--from", "11.5", "--json"], explored());
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let from = json(&out);
    let f = &from["files"][0];
    assert_eq!(
        (f["start_tick"].as_u64(), f["start_s"].as_f64()),
        (Some(1000), Some(10.0))
    );
    assert_eq!(from["ticks"], 200);
    assert_eq!(from["identical"], true);

    let out = replay(&[], explored());
    assert_eq!(out.status.code(), Some(0));
    assert_eq!(
        String::from_utf8_lossy(&out.stdout),
        "replayed 1200 ticks: bit-identical\n"
    );
}

#[test]
fn a_tampered_state_is_the_first_divergence() {
    let path = copy_with("tampered.mcap", |bytes| {
        let mut messages = read_recording(&bytes).messages;
        let m = messages
            .iter_mut()
            .filter(|m| m.topic == "state")
            .nth(700)
            .unwrap();
        let mut s: State = bytemuck::pod_read_unaligned(&m.payload);
        s.camera_angle = -s.camera_angle - 1.0;
        m.payload = bytemuck::bytes_of(&s).to_vec();
        write_messages(&messages).unwrap()
    });
    let out = replay(&["--json"], &path);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let j = json(&out);
    assert_eq!(j["identical"], false);
    let d = &j["files"][0]["divergence"];
    assert_eq!(d["tick"], 700, "{j}");
    assert_eq!(d["topic"], "state");
    assert_eq!(d["field"], "camera_angle");
    assert!((d["time_s"].as_f64().unwrap() - 7.0).abs() < 1e-9, "{d}");
    let human = replay(&[], &path);
    assert_eq!(human.status.code(), Some(1));
    assert!(
        stderr(&human).contains("first divergence at tick 700 (7.000 s)"),
        "{}",
        stderr(&human)
    );
    assert!(human.stdout.is_empty());
}

#[test]
fn a_recording_from_other_sources_replays_with_a_warning() {
    use rt_core::executive::keyframe::{INFO_TOPIC, InfoRecord, SOURCE_HASH};
    let path = copy_with("other-sources.mcap", |bytes| {
        let mut messages = read_recording(&bytes).messages;
        let m = messages.iter_mut().find(|m| m.topic == INFO_TOPIC).unwrap();
        let record: InfoRecord = bytemuck::pod_read_unaligned(&m.payload);
        let mut info = record.decode().unwrap();
        assert_eq!(
            info.build.sources, SOURCE_HASH,
            "the build records its sources"
        );
        info.build.sources = "0123456789abcdef".to_owned();
        m.payload = bytemuck::bytes_of(&*InfoRecord::encode(&info).unwrap()).to_vec();
        write_messages(&messages).unwrap()
    });
    // Same binary, same bits: the replay is identical, and says the recording's code differs.
    let out = replay(&["--json"], &path);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let j = json(&out);
    assert_eq!(j["identical"], true);
    assert_eq!(j["files"][0]["build_matches"], false, "{j}");
    let err = stderr(&out);
    assert!(
        err.contains("bits may differ") && err.contains(&format!("sources {SOURCE_HASH}")),
        "{err}"
    );
    // And the binary names its sources.
    let v = Command::new(swivel()).arg("--version").output().unwrap();
    assert!(String::from_utf8_lossy(&v.stdout).contains(SOURCE_HASH));
}

/// `explored()`'s control recording with its info's incarnation set and, with `resumed`, its
/// start set to the last state that recording holds (as a restarted rt-core would start).
fn recorded_as(dir: &Path, name: &str, incarnation: u32, resumed: bool) {
    use publishers::recorder::last_recorded;
    use rt_core::executive::keyframe::{INFO_TOPIC, InfoRecord};
    let original = explored().join("control.mcap");
    let bytes = std::fs::read(&original).unwrap();
    let mut messages = read_recording(&bytes).messages;
    let m = messages.iter_mut().find(|m| m.topic == INFO_TOPIC).unwrap();
    let record: InfoRecord = bytemuck::pod_read_unaligned(&m.payload);
    let mut info = record.decode().unwrap();
    info.incarnation = incarnation;
    if resumed {
        let last: State = last_recorded(&[original], publishers::topic::STATE.name).unwrap();
        info.initial_pose = last.robot_pose;
        info.initial_camera_angle = last.camera_angle;
    }
    m.payload = bytemuck::bytes_of(&*InfoRecord::encode(&info).unwrap()).to_vec();
    std::fs::write(dir.join(name), write_messages(&messages).unwrap()).unwrap();
}

/// A run directory `name` holding `explored()`'s recording as control.mcap and, as
/// control.1.mcap, a copy labelled `incarnation` that starts where the first ends if `resumed`.
fn two_incarnations(name: &str, incarnation: u32, resumed: bool) -> PathBuf {
    let dir = explored().parent().unwrap().join(name);
    std::fs::create_dir_all(&dir).unwrap();
    recorded_as(&dir, "control.mcap", 0, false);
    recorded_as(&dir, "control.1.mcap", incarnation, resumed);
    dir
}

#[test]
fn a_run_directory_holding_another_runs_incarnation_is_refused() {
    // A second incarnation that starts where the first one's recording ends: replayed after it.
    let out = replay(&["--json"], &two_incarnations("same-run", 1, true));
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert_eq!(json(&out)["files"].as_array().unwrap().len(), 2);
    // Another run's recording in the place of a restart's: it starts where that run started,
    // not where this one's recording ends, and is not stitched to it.
    let out = replay(&[], &two_incarnations("mixed-runs", 1, false));
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    let err = stderr(&out);
    let last = err.trim_end().lines().last().unwrap_or_default();
    assert!(
        last.contains("control.1.mcap: starts at") && last.contains("mixes runs"),
        "{err}"
    );
    // A file in the place of another incarnation's.
    let out = replay(&[], &two_incarnations("shifted", 2, true));
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(stderr(&out).contains("incarnation 2 of its run, not 1"));
}

#[test]
fn a_flipped_byte_is_reported_as_corrupt_never_as_identical() {
    let path = copy_with("flipped.mcap", |mut bytes| {
        let i = bytes.len() / 2;
        bytes[i] ^= 0x01;
        bytes
    });
    assert!(matches!(
        read_recording(&std::fs::read(&path).unwrap()).end,
        RecordingEnd::Corrupt { .. }
    ));
    let out = replay(&["--json"], &path);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let j = json(&out);
    assert_eq!(j["identical"], false);
    assert_eq!(j["files"][0]["end"], "corrupt");
    assert!(j["files"][0]["end_at_byte"].is_u64());
    let human = replay(&[], &path);
    assert_eq!(human.status.code(), Some(1));
    assert!(
        stderr(&human).contains("corrupt at byte"),
        "{}",
        stderr(&human)
    );
}

#[test]
fn a_truncated_recording_replays_its_complete_ticks_and_says_so() {
    let path = copy_with("truncated.mcap", |bytes| {
        bytes[..bytes.len() * 3 / 5].to_vec()
    });
    let out = replay(&["--json"], &path);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let j = json(&out);
    let f = &j["files"][0];
    assert_eq!(f["end"], "truncated");
    assert_eq!(j["identical"], true);
    let ticks = j["ticks"].as_u64().unwrap();
    assert!(ticks > 300 && ticks < 1200, "{ticks}");
    assert!(
        stderr(&out).contains("truncated at byte"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn bad_input_is_exit_2_with_one_line() {
    let empty = explored().parent().unwrap().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let not_control = explored().parent().unwrap().join("not-control.mcap");
    {
        let mut w = RecordingWriter::create(&not_control).unwrap();
        let id = w.add_topic("scan", "swivel.Scan", 8).unwrap();
        w.write(id, 1, 0, &[0; 8]).unwrap();
        w.finish().unwrap();
    }
    let missing = explored().parent().unwrap().join("missing");
    let zeros = explored().parent().unwrap().join("zeros.mcap");
    std::fs::write(&zeros, [0u8; 4096]).unwrap();
    let nothing = explored().parent().unwrap().join("nothing.mcap");
    std::fs::write(&nothing, b"").unwrap();
    // Cut inside the first chunk: the header is there, no message is.
    let cut = copy_with("cut-in-first-chunk.mcap", |bytes| bytes[..200].to_vec());
    for (target, args, says) in [
        (
            &zeros,
            &[][..],
            "not an MCAP recording: bad magic at byte 0",
        ),
        (&nothing, &[][..], "the file is empty"),
        (&cut, &[][..], "before its first chunk is complete"),
        (&missing, &[][..], "no such run directory"),
        (&empty, &[][..], "no control recording"),
        (&not_control, &[][..], "not a replayable control recording"),
        (explored(), &["--from=-1"][..], "--from"),
    ] {
        let (out, rss) = common::output_with_peak_rss(
            Command::new(swivel()).arg("replay").args(args).arg(target),
        );
        assert!(
            rss < common::BAD_INPUT_RSS_MB,
            "{target:?}: peak RSS {rss:.1} MB"
        );
        eprintln!("peak RSS {rss:.1} MB: replay {target:?}");
        assert_eq!(out.status.code(), Some(2), "{target:?} {args:?}");
        let e = stderr(&out);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.starts_with("swivel replay: ") && e.contains(says), "{e}");
    }
}

#[test]
fn a_real_time_three_process_recording_replays_bit_identical() {
    let dir = run_dir("replay-realtime");
    let mut run = start_run(&dir, &["--realtime", "--duration", "4"]);
    assert_eq!(wait_exit(&mut run), Some(0));
    let out = replay(&["--json"], &dir);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let j = json(&out);
    assert_eq!(j["identical"], true, "{j}");
    let f = &j["files"][0];
    assert_eq!(f["clock"], "wall");
    // 100 Hz for about 4 s (the loop starts once the processes are up).
    let ticks = j["ticks"].as_u64().unwrap();
    assert!(ticks > 250, "{ticks} ticks");
    std::fs::remove_dir_all(dir.parent().unwrap()).ok();
}
