//! `swivel run --realtime --foxglove` with a real WebSocket client (`swivel bench live`'s,
//! tungstenite speaking Foxglove's WebSocket protocol as the Foxglove app does): the server advertises every channel
//! of the export under the SDK's schemas, the client subscribes to all of them, and each one
//! delivers messages that decode under the schema it was advertised with, at stamps of the run's
//! clock. A bad address is one line and exit 2.

mod common;

#[path = "support/protobuf_json.rs"]
mod protobuf_json;

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use latency_tests::foxglove_client::{Client, Event};
use serde_json::Value;

/// The channels the view must serve, with their schema names.
const CHANNELS: [(&str, &str); 12] = [
    ("/tf", "foxglove.FrameTransform"),
    ("/state/pose", "foxglove.PoseInFrame"),
    ("/state/merged", "foxglove.PoseInFrame"),
    ("/ground_truth/pose", "foxglove.PoseInFrame"),
    ("/scan", "foxglove.LaserScan"),
    ("/plan", "foxglove.PosesInFrame"),
    ("/obstacles", "foxglove.SceneUpdate"),
    ("/map", "foxglove.Grid"),
    ("/headings", "headings.Headings"),
    ("/cmd/motors", "motorcommand.MotorCommand"),
    ("/control/status", "controlstatus.ControlStatus"),
    ("/diagnostics", "diagnostics.Diagnostics"),
];

/// One advertised channel.
struct Advertised {
    topic: String,
    schema_name: String,
}

/// Connects to `addr` with the `live` bench's client (it subscribes to every channel advertised)
/// and reads until each topic of `want` has delivered a message (or a minute passed, or the
/// server closed). Every channel must be protobuf; every message must decode under its
/// channel's schema, and carry as its timestamp the time it was logged at. Returns the channels
/// and, per topic, the messages received and the last log time.
fn watch(addr: &str, want: &[&str]) -> (Vec<Advertised>, BTreeMap<String, (usize, u64)>) {
    let mut client = Client::connect(addr).expect("the view accepts a client");
    let mut schemas: BTreeMap<u64, protobuf_json::Schema> = BTreeMap::new();
    let mut received: BTreeMap<String, (usize, u64)> = BTreeMap::new();
    let deadline = Instant::now() + Duration::from_secs(60);
    while !want.iter().all(|t| received.contains_key(*t)) && Instant::now() < deadline {
        let Some(event) = client.read() else {
            break;
        };
        let Event::Message {
            channel: c,
            log_time,
            payload,
        } = event
        else {
            continue;
        };
        assert_eq!(
            (c.encoding.as_str(), c.schema_encoding.as_str()),
            ("protobuf", "protobuf"),
            "{}",
            c.topic
        );
        let schema = schemas.entry(c.id).or_insert_with(|| {
            protobuf_json::Schema::parse(&c.schema_name, &c.schema)
                .unwrap_or_else(|e| panic!("{}: {e}", c.topic))
        });
        let value = schema.decode(payload).unwrap_or_else(|e| {
            panic!(
                "{}: a message does not decode under its schema: {e}",
                c.topic
            )
        });
        // Logged at the message's own stamp (the run's clock).
        if let Some(t) = value.get("timestamp").filter(|t| t.is_object()) {
            let ns = t["seconds"].as_u64().unwrap() * 1_000_000_000 + t["nanos"].as_u64().unwrap();
            assert_eq!(ns, log_time, "{}", c.topic);
        }
        let e = received.entry(c.topic.clone()).or_default();
        e.0 += 1;
        e.1 = log_time;
    }
    let channels = client
        .channels()
        .map(|c| Advertised {
            topic: c.topic.clone(),
            schema_name: c.schema_name.clone(),
        })
        .collect();
    (channels, received)
}

#[test]
fn every_channel_reaches_a_websocket_client() {
    let dir = common::run_dir("foxglove-live");
    let mut run = Command::new(common::swivel())
        .args([
            "run",
            "--realtime",
            "--duration",
            "12",
            "--foxglove",
            "127.0.0.1:0",
            "--json",
            "--out",
        ])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start swivel run");
    let mut stderr = BufReader::new(run.stderr.take().unwrap());
    let mut addr = None;
    let mut line = String::new();
    while addr.is_none() && stderr.read_line(&mut line).unwrap() > 0 {
        if let Some(rest) = line.trim().split("Foxglove live view on ws://").nth(1) {
            addr = Some(rest.to_owned());
        }
        line.clear();
    }
    let addr = addr.expect("swivel run says where the view listens");
    let topics: Vec<&str> = CHANNELS.iter().map(|(t, _)| *t).collect();
    let (channels, received) = watch(&addr, &topics);
    let status = run.wait().unwrap();
    let mut out = String::new();
    std::io::Read::read_to_string(&mut run.stdout.take().unwrap(), &mut out).unwrap();
    assert!(status.success(), "{out}");

    for (topic, schema) in CHANNELS {
        let c = channels
            .iter()
            .find(|c| c.topic == topic)
            .unwrap_or_else(|| panic!("{topic} was not advertised"));
        assert_eq!(c.schema_name, schema, "{topic}");
        assert!(
            received.contains_key(topic),
            "{topic}: no message; got {received:?}"
        );
    }
    // The view's own report agrees: it logged on every channel.
    let report: Value = serde_json::from_str(out.lines().last().unwrap()).unwrap();
    for (topic, _) in CHANNELS {
        assert!(
            report["foxglove"]["logged"][topic].as_u64().unwrap() > 0,
            "{topic}: {report}"
        );
    }
}

#[test]
fn a_bad_address_is_one_line_and_exit_2() {
    for addr in ["not-an-address", "127.0.0.1:99999", "localhost"] {
        let dir = common::run_dir("foxglove-bad");
        let out = Command::new(common::swivel())
            .args(["run", "--duration", "1", "--foxglove", addr, "--out"])
            .arg(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{addr}: {err}");
        assert_eq!(err.lines().count(), 1, "{addr}: {err}");
        assert!(
            err.starts_with("swivel: ") && err.contains("--foxglove"),
            "{err}"
        );
    }
    // A port another server holds: the run stops before it starts any process.
    let taken = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let dir = common::run_dir("foxglove-taken");
    let out = Command::new(common::swivel())
        .args(["run", "--duration", "1", "--foxglove", &addr, "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.lines().last().unwrap().contains("cannot serve there"),
        "{err}"
    );
    assert!(!dir.join("processes.json").exists(), "{err}");
}

#[test]
fn swivel_view_serves_a_run_started_elsewhere() {
    // The processes of a run, as on the robot: here `swivel run`'s, watched by a separate viewer.
    let dir = common::run_dir("foxglove-view");
    let mut run = Command::new(common::swivel())
        .args(["run", "--realtime", "--duration", "15", "--out"])
        .arg(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start swivel run");
    let mut first = String::new();
    BufReader::new(run.stderr.as_mut().unwrap())
        .read_line(&mut first)
        .unwrap();
    // "swivel run: <run id> (real time) -> <dir>"
    let run_id = first.split_whitespace().nth(2).unwrap().to_owned();
    let mut view = Command::new(common::swivel())
        .args([
            "view",
            "--run-id",
            &run_id,
            "--foxglove",
            "127.0.0.1:0",
            "--duration",
            "10",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .expect("start swivel view");
    let mut line = String::new();
    BufReader::new(view.stderr.as_mut().unwrap())
        .read_line(&mut line)
        .unwrap();
    let addr = line
        .trim()
        .split("Foxglove live view on ws://")
        .nth(1)
        .unwrap_or_else(|| panic!("{line}"))
        .to_owned();
    let want = ["/tf", "/state/pose", "/cmd/motors", "/control/status"];
    let (_, received) = watch(&addr, &want);
    for topic in want {
        assert!(received.contains_key(topic), "{topic}: {received:?}");
    }
    assert!(view.wait().unwrap().success());
    assert!(run.wait().unwrap().success());
}
