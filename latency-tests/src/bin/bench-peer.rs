//! bench-peer: the far end of one `swivel bench ipc` channel, started by the benchmark, never by
//! hand (see `latency_tests::ipc::peer`).
//!
//! ```text
//! bench-peer --transport iceoryx2-poll|iceoryx2-event|uds|udp --bytes N --run-id ID
//!            --socket-dir DIR --sender ADDRESS --cpu C --rate HZ --warm-up N --fifo 0|1
//!            --histogram FILE
//! ```
//!
//! Exit status: 0 done, 2 bad arguments, 1 runtime failure (one line on stderr). The command
//! line is clap's, with swivel's conventions (`publishers::process::parse_command_line`).

use std::path::PathBuf;
use std::process::ExitCode;

use latency_tests::ipc::TransportKind;
use latency_tests::ipc::peer::{PeerArgs, run_peer};
use model::config::Config;
use publishers::transport::RunId;

/// The far end of one `swivel bench ipc` channel (started by the benchmark, not by hand)
#[derive(clap::Parser)]
#[command(name = "bench-peer", version, allow_negative_numbers = true)]
struct Cli {
    /// iceoryx2-poll, iceoryx2-event, uds or udp
    #[arg(long, value_parser = transport)]
    transport: TransportKind,
    /// Message size, bytes
    #[arg(long, value_name = "N")]
    bytes: usize,
    /// The run whose iceoryx2 services the channel uses
    #[arg(long, value_name = "ID", value_parser = run_id)]
    run_id: RunId,
    /// Where Unix sockets live
    #[arg(long, value_name = "DIR")]
    socket_dir: PathBuf,
    /// The sender's address
    #[arg(long, value_name = "ADDRESS")]
    sender: String,
    /// The CPU to pin to
    #[arg(long, value_name = "C")]
    cpu: usize,
    /// The sender's rate, Hz
    #[arg(long, value_name = "HZ", value_parser = rate)]
    rate: f64,
    /// Messages with a smaller sequence number are echoed but not recorded
    #[arg(long, value_name = "N")]
    warm_up: u64,
    /// Ask for SCHED_FIFO, as the sender does: 0 or 1
    #[arg(long, value_name = "0|1", value_parser = clap::builder::PossibleValuesParser::new(["0", "1"]))]
    fifo: String,
    /// Where the one-way histogram goes
    #[arg(long, value_name = "FILE")]
    histogram: PathBuf,
}

fn transport(v: &str) -> Result<TransportKind, String> {
    TransportKind::from_name(v).ok_or_else(|| format!("unknown transport {v:?}"))
}

fn run_id(v: &str) -> Result<RunId, String> {
    RunId::new(v).map_err(|e| e.to_string())
}

fn rate(v: &str) -> Result<f64, String> {
    v.parse::<f64>()
        .ok()
        .filter(|r| r.is_finite() && *r > 0.0)
        .ok_or_else(|| format!("expects a positive number of Hz, got {v:?}"))
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let cli = match publishers::process::parse_command_line::<Cli>("bench-peer") {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    let args = PeerArgs {
        transport: cli.transport,
        bytes: cli.bytes,
        run: cli.run_id,
        socket_dir: cli.socket_dir,
        sender: cli.sender,
        cpu: cli.cpu,
        rate_hz: cli.rate,
        warm_up: cli.warm_up,
        fifo: cli.fifo == "1",
        histogram: cli.histogram,
        rt: Config::default().rt,
    };
    match run_peer(&args, &mut std::io::stdout().lock()) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench-peer: {e}");
            ExitCode::from(1)
        }
    }
}
