//! `swivel view --run-id ID`: the live view of `swivel run --foxglove` on its own, for a run
//! whose processes were started some other way: on the robot, beside rt-core and the planner
//! (docs/robot.md). It subscribes to the run's topics over iceoryx2 and serves them to Foxglove
//! until SIGINT or SIGTERM, or for `--duration` seconds. `--config`, `--scenario` and `--start`
//! are the planner's, so the growing map has the planner's size and parameters; no world is
//! needed.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use publishers::transport::RunId;

use model::world::parse_start;

use super::scene::load_config;
use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};
use crate::foxglove::live::{DEFAULT_ADDR, LiveView};

/// Serve a running run's topics to Foxglove (the live view of `swivel run --foxglove`)
#[derive(clap::Args)]
pub struct Args {
    /// The run to watch: its processes' --run-id
    #[arg(long, value_name = "ID")]
    run_id: String,
    /// Where to serve, host:port (loopback unless told otherwise; port 0 takes any free port)
    #[arg(long, value_name = "ADDR", default_value = DEFAULT_ADDR)]
    foxglove: std::net::SocketAddr,
    /// The planner's start pose, x,y,yaw (the growing map is centred on it)
    #[arg(
        long,
        value_name = "X,Y,YAW",
        allow_hyphen_values = true,
        default_value = "0,0,0"
    )]
    start: String,
    /// The planner's scenario
    #[arg(long, value_name = "NAME", default_value = "hh")]
    scenario: String,
    /// The planner's configuration files (repeatable)
    #[arg(long = "config", value_name = "FILE")]
    configs: Vec<std::path::PathBuf>,
    /// Stop after this many seconds (default: at SIGINT or SIGTERM)
    #[arg(long, value_name = "S", value_parser = publishers::process::parse_duration_seconds)]
    duration: Option<f64>,
}

pub fn run(args: &Args) -> ExitCode {
    let (run, config, start) = match prepare(args) {
        Ok(p) => p,
        Err(message) => {
            say(&format!("swivel view: {message}"));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    if let Err(message) = publishers::process::install_stop_handlers() {
        say(&format!("swivel view: {message}"));
        return ExitCode::from(EXIT_RUNTIME);
    }
    let view = match LiveView::start(&run, args.foxglove, &config, start) {
        Ok(v) => v,
        Err(e) => {
            say(&format!("swivel view: {e}"));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    say(&format!(
        "swivel view: {} -> Foxglove live view on ws://{}",
        run.as_str(),
        view.addr()
    ));
    let until = args
        .duration
        .map(|s| Instant::now() + Duration::from_secs_f64(s));
    while !publishers::process::stop_requested() && until.is_none_or(|u| Instant::now() < u) {
        std::thread::sleep(Duration::from_millis(50));
    }
    let report = view.stop();
    let logged: u64 = report.logged.values().sum();
    say(&format!(
        "swivel view: logged {logged} messages on {} channels ({} samples dropped)",
        report.logged.values().filter(|n| **n > 0).count(),
        report.dropped.values().sum::<u64>()
    ));
    ExitCode::SUCCESS
}

/// The run id, the planner's configuration and its start pose, from the command line.
fn prepare(args: &Args) -> Result<(RunId, model::config::Config, [f64; 3]), String> {
    let run = RunId::new(&args.run_id).map_err(|e| format!("--run-id: {e}"))?;
    let config = load_config(&args.configs, &args.scenario)?;
    let start = parse_start(&args.start).map_err(|e| format!("--start: {e}"))?;
    Ok((run, config, [start.x, start.y, start.yaw]))
}
