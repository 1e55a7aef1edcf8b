//! `swivel bench [ipc|loop|nmpc|e2e|live|all]`: measures this machine with the `latency-tests`
//! benchmarks and prints a Markdown table (or `bench.json` with `--json`); the report, the
//! Markdown and one HdrHistogram `.hgrm` percentile file per histogram go into `--out` (default
//! `runs/bench-<id>`). The ipc benchmark's far end is `bench-peer`, found next to this binary;
//! e2e runs `swivel run --realtime` in route mode, so sim-bridge, rt-core and planner must be
//! there too.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use latency_tests::suite::{self, BenchOptions, Part, Profile};
use latency_tests::wakeup::{Load, Policy};
use publishers::transport::RunId;

use super::run::sibling;
use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};

/// The route e2e follows (route mode keeps the planner light, so the machine's two cores go to
/// the control loop and the simulator).
const ROUTE: &str = include_str!("../../configs/routes/apartment_tour.toml");

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Which {
    Ipc,
    Loop,
    Nmpc,
    E2e,
    /// The e2e run without and then with a Foxglove client watching (`--foxglove`); not in all
    Live,
    All,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum PolicyArg {
    Fifo,
    Other,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum LoadArg {
    Idle,
    Hog,
}

/// Measure this machine: IPC (iceoryx2, Unix socket, UDP), loop wake-up latency, NMPC timing,
/// sensor-to-command latency
#[derive(clap::Args)]
pub struct Args {
    /// Which benchmark to run
    #[arg(value_enum, default_value = "all")]
    which: Which,
    /// Print bench.json on stdout instead of the Markdown table
    #[arg(long)]
    json: bool,
    /// Long runs: 10^5 ticks per loop, 20 000 messages per channel (about 80 min for all; the
    /// default takes about 2 min)
    #[arg(long)]
    long: bool,
    /// Output directory; default runs/bench-<id>
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Loop rate, Hz (repeatable); default 100 and 1000
    #[arg(long = "rate", value_name = "HZ")]
    rates: Vec<f64>,
    /// Loop scheduling policy (repeatable); default both
    #[arg(long = "policy", value_enum)]
    policies: Vec<PolicyArg>,
    /// Loop load: idle, or a CPU hog on another core (repeatable); default both
    #[arg(long = "load", value_enum)]
    loads: Vec<LoadArg>,
    /// Seconds-long runs, enough to fill every field (for tests)
    #[arg(long, hide = true, conflicts_with = "long")]
    quick: bool,
}

pub fn run(args: &Args) -> ExitCode {
    let options = match prepare(args) {
        Ok(o) => o,
        Err(message) => {
            say(&format!("swivel bench: {message}"));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    say(&format!(
        "swivel bench: {} profile -> {}",
        options.profile.name(),
        options.out.display()
    ));
    let mut progress = |step: &str| say(&format!("swivel bench: {step}"));
    let report = match suite::run(&options, &mut progress) {
        Ok(r) => r,
        Err(message) => {
            say(&format!("swivel bench: {message}"));
            return ExitCode::from(EXIT_RUNTIME);
        }
    };
    let text = if args.json {
        serde_json::to_string(&report).unwrap_or_default() + "\n"
    } else {
        report.markdown()
    };
    let _ = std::io::stdout().lock().write_all(text.as_bytes());
    say(&format!(
        "swivel bench: done in {:.0} s -> {}",
        report.wall_s,
        options.out.join(suite::BENCH_JSON).display()
    ));
    ExitCode::SUCCESS
}

fn prepare(args: &Args) -> Result<BenchOptions, String> {
    if let Some(r) = args
        .rates
        .iter()
        .find(|r| !(r.is_finite() && (1.0..=10_000.0).contains(*r)))
    {
        return Err(format!("--rate expects 1 to 10000 Hz, got {r}"));
    }
    let profile = match (args.quick, args.long) {
        (true, _) => Profile::Quick,
        (false, true) => Profile::Long,
        (false, false) => Profile::Short,
    };
    let parts = match args.which {
        Which::Ipc => vec![Part::Ipc],
        Which::Loop => vec![Part::Loop],
        Which::Nmpc => vec![Part::Nmpc],
        Which::E2e => vec![Part::E2e],
        Which::Live => vec![Part::Live],
        Which::All => Part::ALL.to_vec(),
    };
    let out = match &args.out {
        Some(d) => d.clone(),
        None => {
            PathBuf::from("runs").join(RunId::unique("bench").map_err(|e| e.to_string())?.as_str())
        }
    };
    // Only what the chosen parts run must exist.
    let peer = if parts.contains(&Part::Ipc) {
        sibling("bench-peer")?
    } else {
        PathBuf::from("bench-peer")
    };
    let swivel = std::env::current_exe().map_err(|e| format!("cannot locate swivel: {e}"))?;
    let route = out.join("e2e-route.toml");
    if parts.contains(&Part::E2e) || parts.contains(&Part::Live) {
        for name in ["sim-bridge", "rt-core", "planner"] {
            sibling(name)?;
        }
        std::fs::create_dir_all(&out)
            .and_then(|()| model::regular_file::write_regular(&route, ROUTE))
            .map_err(|e| format!("cannot write {}: {e}", route.display()))?;
    }
    let mut options = BenchOptions::all(profile, out, peer, swivel, route);
    options.parts = parts;
    if !args.rates.is_empty() {
        options.rates_hz = args.rates.clone();
    }
    if !args.policies.is_empty() {
        options.policies = args
            .policies
            .iter()
            .map(|p| match p {
                PolicyArg::Fifo => Policy::Fifo,
                PolicyArg::Other => Policy::Other,
            })
            .collect();
    }
    if !args.loads.is_empty() {
        options.loads = args
            .loads
            .iter()
            .map(|l| match l {
                LoadArg::Idle => Load::Idle,
                LoadArg::Hog => Load::Hog,
            })
            .collect();
    }
    Ok(options)
}
