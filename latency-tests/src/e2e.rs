//! The `e2e` benchmark: sensor sample → command, through the three real processes in real time
//! (`swivel run --realtime` in route mode: sim-bridge, rt-core and the planner over iceoryx2).
//!
//! How a command is tied to the sample it answers: rt-core stamps each command with the newest
//! IMU or encoder stamp its tick took in (`MotorCommand::source_stamp_ns`), and sim-bridge logs,
//! for every command it takes, when it took it (`command_latency.csv`). All three stamps are on
//! `CLOCK_MONOTONIC`, so per command:
//!
//! - `e2e` = taken by the sim − the sample's stamp: the whole loop, sensor to actuator;
//! - `sensor_to_tick` = the command's stamp (its tick's start of computing, after the drain) − the
//!   sample's stamp: the sensor IPC plus the wait for the tick (release phase, wake-up, drain);
//! - `tick_to_sim` = taken − the command's stamp: the compute (estimation + NMPC), the command IPC
//!   and the sim's wait for its next 1 ms step, which is when it reads commands.
//!
//! So `e2e = sensor_to_tick + tick_to_sim` exactly, sample by sample; rt-core's own `latency.json`
//! of the same run splits them further (its wake-up latency, tick and NMPC times, and the age of
//! each input at the drain). The sample's stamp is the instant the sim's schedule sampled it, not
//! when the sim got round to publishing it, so a late sim shows in the latency (coordinated
//! omission); a command overwritten before the sim took it is counted (`commands_not_taken`), and
//! so are rt-core's misses and skipped releases.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use serde::Serialize;
use serde_json::Value;
use sim_bridge::command_latency::{self, CommandTaken};

use crate::foxglove_client::{self, ClientCounts};
use crate::histogram::{self, HgrmSet, Summary};

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct E2eOptions {
    /// The `swivel` executable (its siblings sim-bridge, rt-core and planner are run).
    pub swivel: PathBuf,
    /// The route file the planner follows.
    pub route: PathBuf,
    /// Seconds of real time.
    pub duration_s: f64,
    /// Commands taken in the first seconds are not recorded (processes starting, connecting).
    pub warm_up_s: f64,
    /// The run directory (created by `swivel run`).
    pub run_dir: PathBuf,
    /// Serve the run to Foxglove (`--foxglove 127.0.0.1:0`) and watch it with a client
    /// subscribed to every channel ([`crate::foxglove_client`]).
    pub foxglove_client: bool,
    /// Prefix of this run's `.hgrm` files (two runs in one bench must not share names).
    pub hgrm_prefix: &'static str,
}

/// rt-core's view of the same run, from its `latency.json` (µs; `.hgrm` files in the run
/// directory).
#[derive(Debug, Clone, Serialize)]
pub struct RtCoreParts {
    pub best_effort: bool,
    pub privileges: Value,
    pub ticks: u64,
    pub deadline_misses: u64,
    pub skipped_releases: u64,
    pub wake: Value,
    pub tick: Value,
    pub estimation: Value,
    pub nmpc: Value,
    pub age_imu_base: Value,
    pub age_encoders_wheels: Value,
}

/// The `e2e` section of `bench.json`.
#[derive(Debug, Clone, Serialize)]
pub struct E2eSection {
    pub duration_s: f64,
    pub warm_up_s: f64,
    pub route: String,
    pub run_dir: String,
    /// Restarts of the three processes (a clean run has none).
    pub restarts: u64,
    /// Commands recorded: after the warm-up, answering a sample.
    pub commands: u64,
    /// Commands after the warm-up whose tick took no sensor sample.
    pub commands_without_sample: u64,
    /// Commands the sim never took (overwritten first): gaps in their sequence numbers.
    pub commands_not_taken: u64,
    pub e2e: Summary,
    pub sensor_to_tick: Summary,
    pub tick_to_sim: Summary,
    pub rt_core: RtCoreParts,
    /// With a Foxglove client: what it received.
    pub foxglove_client: Option<ClientCounts>,
}

/// The per-command histograms of a run's command log.
#[derive(Debug)]
pub struct CommandLatencies {
    pub e2e: hdrhistogram::Histogram<u64>,
    pub sensor_to_tick: hdrhistogram::Histogram<u64>,
    pub tick_to_sim: hdrhistogram::Histogram<u64>,
    pub commands: u64,
    pub without_sample: u64,
    pub not_taken: u64,
}

/// Splits every command taken `warm_up_ns` after the first into its parts.
pub fn command_latencies(rows: &[CommandTaken], warm_up_ns: u64) -> CommandLatencies {
    let mut c = CommandLatencies {
        e2e: histogram::new_histogram(),
        sensor_to_tick: histogram::new_histogram(),
        tick_to_sim: histogram::new_histogram(),
        commands: 0,
        without_sample: 0,
        not_taken: 0,
    };
    let Some(first) = rows.first() else {
        return c;
    };
    let from_ns = first.received_ns + warm_up_ns;
    let mut last_seq: Option<u64> = None;
    for r in rows.iter().filter(|r| r.received_ns >= from_ns) {
        if let Some(prev) = last_seq {
            c.not_taken += r.seq.saturating_sub(prev + 1);
        }
        last_seq = Some(r.seq);
        if r.source_stamp_ns == 0 {
            c.without_sample += 1;
            continue;
        }
        c.commands += 1;
        histogram::record(&mut c.e2e, r.received_ns.saturating_sub(r.source_stamp_ns));
        histogram::record(
            &mut c.sensor_to_tick,
            r.command_stamp_ns.saturating_sub(r.source_stamp_ns),
        );
        histogram::record(
            &mut c.tick_to_sim,
            r.received_ns.saturating_sub(r.command_stamp_ns),
        );
    }
    c
}

/// Runs the three processes and measures.
pub fn run(options: &E2eOptions, hgrm: &mut HgrmSet) -> Result<E2eSection, String> {
    let dir = &options.run_dir;
    if let Some(parent) = dir.parent() {
        std::fs::create_dir_all(parent).map_err(|e| format!("{}: {e}", parent.display()))?;
    }
    let log = dir.with_extension("log");
    let mut stderr = std::fs::File::create(&log).map_err(|e| format!("{}: {e}", log.display()))?;
    let mut command = Command::new(&options.swivel);
    command
        .args(["run", "--realtime", "--json"])
        .arg("--route")
        .arg(&options.route)
        .args(["--duration", &options.duration_s.to_string()])
        .arg("--out")
        .arg(dir)
        // The bench's own run directory, written over at every bench.
        .arg("--force")
        .stdin(Stdio::null())
        .stdout(Stdio::piped());
    if options.foxglove_client {
        command
            .args(["--foxglove", "127.0.0.1:0"])
            .stderr(Stdio::piped());
    } else {
        command.stderr(
            stderr
                .try_clone()
                .map_err(|e| format!("{}: {e}", log.display()))?,
        );
    }
    let mut child = command
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", options.swivel.display()))?;
    // With a client: swivel's stderr goes to the log through this thread, which starts the
    // client once swivel says where the view listens.
    let client = child.stderr.take().map(|pipe| {
        std::thread::spawn(move || -> Option<Result<ClientCounts, String>> {
            use std::io::{BufRead, Write};
            let mut watcher = None;
            for line in std::io::BufReader::new(pipe).lines().map_while(Result::ok) {
                let _ = writeln!(stderr, "{line}");
                if let Some(addr) = line.split("Foxglove live view on ws://").nth(1) {
                    let addr = addr.trim().to_owned();
                    watcher = Some(std::thread::spawn(move || foxglove_client::watch(&addr)));
                }
            }
            watcher.map(|w| {
                w.join()
                    .unwrap_or_else(|_| Err("the client panicked".into()))
            })
        })
    });
    let output = child
        .wait_with_output()
        .map_err(|e| format!("cannot wait for {}: {e}", options.swivel.display()))?;
    let foxglove_client = match client.map(|t| t.join()) {
        None => None,
        Some(Ok(Some(Ok(counts)))) => Some(counts),
        Some(Ok(Some(Err(e)))) => return Err(format!("the Foxglove client: {e}")),
        Some(Ok(None)) => {
            return Err(format!(
                "swivel run --foxglove never said where it listens; see {}",
                log.display()
            ));
        }
        Some(Err(_)) => return Err("the stderr reader panicked".to_owned()),
    };
    if !output.status.success() {
        return Err(format!(
            "swivel run --realtime exited with {}; see {}",
            output.status,
            log.display()
        ));
    }
    let summary: Value = serde_json::from_slice(&output.stdout)
        .map_err(|e| format!("swivel run --json printed no JSON: {e}"))?;
    let restarts = summary["restarts"]
        .as_object()
        .map_or(0, |m| m.values().filter_map(Value::as_u64).sum());

    let csv_path = command_latency::file_path(dir, 0);
    let text =
        std::fs::read_to_string(&csv_path).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let rows =
        command_latency::parse_csv(&text).map_err(|e| format!("{}: {e}", csv_path.display()))?;
    let c = command_latencies(&rows, (options.warm_up_s * 1e9) as u64);
    Ok(E2eSection {
        duration_s: options.duration_s,
        warm_up_s: options.warm_up_s,
        route: options.route.display().to_string(),
        run_dir: dir.display().to_string(),
        restarts,
        commands: c.commands,
        commands_without_sample: c.without_sample,
        commands_not_taken: c.not_taken,
        e2e: hgrm.add(&format!("{}e2e", options.hgrm_prefix), c.e2e),
        sensor_to_tick: hgrm.add(
            &format!("{}e2e-sensor-to-tick", options.hgrm_prefix),
            c.sensor_to_tick,
        ),
        tick_to_sim: hgrm.add(
            &format!("{}e2e-tick-to-sim", options.hgrm_prefix),
            c.tick_to_sim,
        ),
        rt_core: rt_core_parts(dir)?,
        foxglove_client,
    })
}

fn rt_core_parts(dir: &Path) -> Result<RtCoreParts, String> {
    let path = dir.join(rt_core::executive::LATENCY_JSON);
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let h = |name: &str| v["histograms"][name].clone();
    let n = |name: &str| {
        v[name]
            .as_u64()
            .ok_or_else(|| format!("{}: no {name}", path.display()))
    };
    Ok(RtCoreParts {
        best_effort: v["best_effort"].as_bool().unwrap_or(true),
        privileges: v["privileges"].clone(),
        ticks: n("ticks")?,
        deadline_misses: n("deadline_misses")?,
        skipped_releases: n("skipped_releases")?,
        wake: h("wake"),
        tick: h("tick"),
        estimation: h("estimation"),
        nmpc: h("nmpc"),
        age_imu_base: h("age/imu/base"),
        age_encoders_wheels: h("age/encoders/wheels"),
    })
}
