//! bench-peer: the far end of one `swivel bench ipc` channel, started by the benchmark, never by
//! hand (see `latency_tests::ipc::peer`).
//!
//! ```text
//! bench-peer --transport iceoryx2-poll|iceoryx2-event|uds|udp --bytes N --run-id ID
//!            --socket-dir DIR --sender ADDRESS --cpu C --rate HZ --warm-up N --fifo 0|1
//!            --histogram FILE
//! ```
//!
//! Exit status: 0 done, 2 bad arguments, 1 runtime failure (one line on stderr).

use std::path::PathBuf;
use std::process::ExitCode;

use latency_tests::ipc::TransportKind;
use latency_tests::ipc::peer::{PeerArgs, run_peer};
use model::config::Config;
use publishers::transport::RunId;

const USAGE: &str = "usage: bench-peer --transport iceoryx2-poll|iceoryx2-event|uds|udp \
                     --bytes N --run-id ID --socket-dir DIR --sender ADDRESS --cpu C \
                     --rate HZ --warm-up N --fifo 0|1 --histogram FILE";

fn parse(args: &[String]) -> Result<PeerArgs, String> {
    let get = |name: &str| -> Result<String, String> {
        let i = args
            .iter()
            .position(|a| a == name)
            .ok_or_else(|| format!("{name} is required; {USAGE}"))?;
        args.get(i + 1)
            .cloned()
            .ok_or_else(|| format!("{name} needs a value; {USAGE}"))
    };
    let number = |name: &str, v: String| {
        v.parse::<u64>()
            .map_err(|_| format!("{name} expects a non-negative integer, got {v:?}"))
    };
    let transport = get("--transport")?;
    Ok(PeerArgs {
        transport: TransportKind::from_name(&transport)
            .ok_or_else(|| format!("unknown transport {transport:?}; {USAGE}"))?,
        bytes: number("--bytes", get("--bytes")?)? as usize,
        run: RunId::new(&get("--run-id")?).map_err(|e| e.to_string())?,
        socket_dir: PathBuf::from(get("--socket-dir")?),
        sender: get("--sender")?,
        cpu: number("--cpu", get("--cpu")?)? as usize,
        rate_hz: {
            let v = get("--rate")?;
            v.parse::<f64>()
                .ok()
                .filter(|r| r.is_finite() && *r > 0.0)
                .ok_or_else(|| format!("--rate expects a positive number of Hz, got {v:?}"))?
        },
        warm_up: number("--warm-up", get("--warm-up")?)?,
        fifo: match get("--fifo")?.as_str() {
            "1" => true,
            "0" => false,
            other => return Err(format!("--fifo expects 0 or 1, got {other:?}")),
        },
        histogram: PathBuf::from(get("--histogram")?),
        rt: Config::default().rt,
    })
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "-h" || a == "--help") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let args = match parse(&args) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("bench-peer: {e}");
            return ExitCode::from(2);
        }
    };
    match run_peer(&args, &mut std::io::stdout().lock()) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("bench-peer: {e}");
            ExitCode::from(1)
        }
    }
}
