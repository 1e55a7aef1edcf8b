//! Every transport carries every benchmark message between this process and a real `bench-peer`
//! process, and the counts add up: what the peer received and lost is what was sent, each
//! recorded latency belongs to a message past the warm-up, and every round trip is longer than
//! the shortest one-way trip (it contains one). No timing is asserted.

use latency_tests::ipc::probe::SIZES;
use latency_tests::ipc::{ChannelSpec, TransportKind, measure};
use model::config::Config;

const WARM_UP: u64 = 5;
const MESSAGES: u64 = 40;

#[test]
fn each_transport_and_size_echoes_and_accounts_for_every_message() {
    let work_dir = std::env::temp_dir().join(format!("lt-ipc-{}", std::process::id()));
    let peer_cpu = usize::from(latency_tests::machine::online_cpus() > 1);
    for transport in TransportKind::ALL {
        for bytes in SIZES {
            let spec = ChannelSpec {
                transport,
                bytes,
                rate_hz: 1000.0,
                messages: MESSAGES,
                warm_up: WARM_UP,
                sender_cpu: 0,
                peer_cpu,
                peer: env!("CARGO_BIN_EXE_bench-peer").into(),
                work_dir: work_dir.clone(),
                fifo: peer_cpu != 0,
                rt: Config::default().rt,
            };
            let what = format!("{} {bytes} B", transport.name());
            let o = measure(&spec).unwrap_or_else(|e| panic!("{what}: {e}"));
            assert_eq!(o.sent, WARM_UP + MESSAGES, "{what}");
            assert_eq!(o.peer_received + o.peer_lost, o.sent, "{what}: {o:?}");
            assert!(o.echoes <= o.peer_received, "{what}: {o:?}");
            let recorded = o.one_way.len();
            assert!(
                recorded <= MESSAGES && recorded + o.peer_lost >= MESSAGES,
                "{what}: {recorded} one-way samples"
            );
            assert!(o.round_trip.len() <= recorded, "{what}");
            assert!(!o.round_trip.is_empty(), "{what}: no echo came back");
            assert!(o.round_trip.min() > o.one_way.min(), "{what}");
            assert_eq!(o.send_lateness.len(), MESSAGES + o.skipped_sends, "{what}");
        }
    }
    let _ = std::fs::remove_dir_all(&work_dir);
}

#[test]
fn a_bad_peer_command_line_is_exit_2_with_one_line() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bench-peer"))
        .args(["--transport", "pigeon"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("unknown transport \"pigeon\""), "{err}");
}

#[test]
fn a_negative_rate_is_read_as_a_value_and_refused() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bench-peer"))
        .args([
            "--transport",
            "udp",
            "--bytes",
            "64",
            "--run-id",
            "peer-neg",
            "--socket-dir",
            "/tmp",
            "--sender",
            "127.0.0.1:9",
            "--cpu",
            "0",
            "--rate",
            "-1",
            "--warm-up",
            "0",
            "--fifo",
            "0",
            "--histogram",
            "/tmp/peer-neg.hgrm",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("--rate") && err.contains("positive number of Hz"),
        "{err}"
    );
}

#[test]
fn the_peer_help_comes_from_clap_and_lists_every_flag() {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bench-peer"))
        .arg("--help")
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "--transport",
        "--bytes",
        "--run-id",
        "--socket-dir",
        "--sender",
        "--cpu",
        "--rate",
        "--warm-up",
        "--fifo",
        "--histogram",
        "--version",
    ] {
        assert!(help.contains(flag), "{flag}: {help}");
    }
}
