//! `swivel view --run-id ID`: the live view of `swivel run --foxglove` on its own, for a run
//! whose processes were started some other way: on the robot, beside rt-core and the planner
//! (docs/robot.md). It subscribes to the run's topics over iceoryx2 and serves them to Foxglove
//! until SIGINT or SIGTERM, or for `--duration` seconds; the scene flags (`--config`,
//! `--scenario`, `--world`, `--start`) are the run's, and size its growing map as the planner's.

use std::process::ExitCode;
use std::time::{Duration, Instant};

use publishers::transport::RunId;

use super::scene::SceneArgs;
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
    #[command(flatten)]
    scene: SceneArgs,
}

pub fn run(args: &Args) -> ExitCode {
    let prepared = RunId::new(&args.run_id)
        .map_err(|e| format!("--run-id: {e}"))
        .and_then(|run| args.scene.resolve().map(|scene| (run, scene)));
    let (run, scene) = match prepared {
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
    let start = [scene.start.x, scene.start.y, scene.start.yaw];
    let view = match LiveView::start(&run, args.foxglove, &scene.config, start) {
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
    let until = Instant::now() + Duration::from_secs_f64(scene.duration_s);
    while !publishers::process::stop_requested() && Instant::now() < until {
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
