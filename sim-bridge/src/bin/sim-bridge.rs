//! sim-bridge: the simulation node as a process. It steps a [`SimNode`] in 1 ms steps, publishes
//! every sensor topic and `ground_truth` over iceoryx2, and applies the newest `cmd/motors`
//! command at each step.
//!
//! ```text
//! sim-bridge --run-id ID [--world NAME|PATH.yaml] [--start X,Y,YAW] [--seed N] [--duration S]
//!            [--realtime] [--config FILE]... [--scenario NAME] [--tum FILE]
//! ```
//!
//! Without `--realtime` it runs as fast as it can; with it, step n waits for n ms of wall clock
//! since the start. Stamps are simulated time from 0 either way. It exits 0 after `--duration`
//! simulated seconds (600 by default). `--config` loads a section file (`sensors.toml`, …) or a
//! scenario file (a run's resolved `config.toml`) over the compiled-in defaults; `--tum` writes
//! the camera's ground-truth trajectory there at the end. Bad arguments, configuration, world or
//! start: one line on stderr, exit 2; a transport failure: one line, exit 1.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use model::config::{Config, ConfigFileKind, ConfigSources, Scenario, ScenarioSource};
use model::world::{StartPose, World, parse_start};
use publishers::msg::ground_truth::GroundTruth;
use publishers::topic;
use publishers::transport::ipc::IpcTransport;
use publishers::transport::{Publisher, RunId, Subscriber, Transport, TransportError};
use sim_bridge::ground_truth::{TumFrame, write_tum};
use sim_bridge::{STEP_NS, SimNode};

const USAGE: &str = "usage: sim-bridge --run-id ID [--world NAME|PATH.yaml] [--start X,Y,YAW] \
                     [--seed N] [--duration S] [--realtime] [--config FILE]... [--scenario NAME] \
                     [--tum FILE]";

struct Options {
    run_id: RunId,
    world: String,
    start: Option<StartPose>,
    seed: u64,
    duration_s: f64,
    realtime: bool,
    configs: Vec<PathBuf>,
    scenario: Option<Scenario>,
    tum: Option<PathBuf>,
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--help" || a == "-h") {
        println!("{USAGE}");
        return ExitCode::SUCCESS;
    }
    let setup = parse(&args).and_then(|options| {
        let (config, world, start) = load(&options)?;
        let node = SimNode::new(&config, &world, start, options.seed).map_err(|e| e.to_string())?;
        Ok((options, node))
    });
    let (options, node) = match setup {
        Ok(ready) => ready,
        Err(message) => {
            eprintln!("sim-bridge: {message}");
            return ExitCode::from(2);
        }
    };
    match run(&options, node) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("sim-bridge: {message}");
            ExitCode::from(1)
        }
    }
}

fn parse(args: &[String]) -> Result<Options, String> {
    let mut run_id = None;
    let mut options = Options {
        run_id: RunId::new("unset").expect("a valid id"),
        world: model::world::DEFAULT_WORLD.to_owned(),
        start: None,
        seed: 1,
        duration_s: 600.0,
        realtime: false,
        configs: Vec::new(),
        scenario: None,
        tum: None,
    };
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let mut value = || {
            it.next()
                .ok_or_else(|| format!("{flag} needs a value ({USAGE})"))
        };
        match flag.as_str() {
            "--run-id" => run_id = Some(RunId::new(value()?).map_err(|e| e.to_string())?),
            "--world" => options.world = value()?.clone(),
            "--start" => options.start = Some(parse_start(value()?).map_err(|e| e.to_string())?),
            "--seed" => {
                let v = value()?;
                options.seed = v
                    .parse()
                    .map_err(|_| format!("--seed expects a non-negative integer, got {v:?}"))?;
            }
            "--duration" => {
                let v = value()?;
                options.duration_s = v
                    .parse::<f64>()
                    .ok()
                    .filter(|d| d.is_finite() && *d > 0.0 && *d <= 1e7)
                    .ok_or_else(|| format!("--duration expects seconds in (0, 1e7], got {v:?}"))?;
            }
            "--realtime" => options.realtime = true,
            "--config" => options.configs.push(PathBuf::from(value()?)),
            "--scenario" => {
                let v = value()?;
                options.scenario =
                    Some(Scenario::from_name(v).ok_or_else(|| format!("unknown scenario {v:?}"))?);
            }
            "--tum" => options.tum = Some(PathBuf::from(value()?)),
            other => return Err(format!("unknown argument {other:?} ({USAGE})")),
        }
    }
    options.run_id = run_id.ok_or_else(|| format!("--run-id is required ({USAGE})"))?;
    Ok(options)
}

fn load(options: &Options) -> Result<(Config, World, StartPose), String> {
    let mut sources = ConfigSources::default();
    for path in &options.configs {
        sources = match ConfigFileKind::of(path).map_err(|e| e.to_string())? {
            ConfigFileKind::Section(section) => sources.with_section_file(section, path),
            ConfigFileKind::Scenario => sources.with_scenario(ScenarioSource::File(path.clone())),
        };
    }
    if let Some(scenario) = options.scenario {
        if matches!(sources.scenario, Some(ScenarioSource::File(_))) {
            return Err("--scenario and a scenario --config file exclude each other".into());
        }
        sources = sources.with_scenario(ScenarioSource::Named(scenario));
    }
    let config = Config::load(&sources).map_err(|e| e.to_string())?;
    let world = World::load(&options.world).map_err(|e| e.to_string())?;
    let start = world.start_pose(options.start).map_err(|e| e.to_string())?;
    Ok((config, world, start))
}

fn run(options: &Options, mut node: SimNode) -> Result<(), String> {
    let fail = |e: TransportError| e.to_string();
    let transport = IpcTransport::new(&options.run_id, "swivel-sim").map_err(fail)?;
    let mut imu_base = transport.publisher(topic::IMU_BASE).map_err(fail)?;
    let mut imu_camera = transport.publisher(topic::IMU_CAMERA).map_err(fail)?;
    let mut wheels = transport.publisher(topic::ENCODERS_WHEELS).map_err(fail)?;
    let mut joint = transport.publisher(topic::ENCODERS_CAMERA).map_err(fail)?;
    let mut scan = transport.publisher(topic::SCAN).map_err(fail)?;
    let mut camera = transport.publisher(topic::CAMERA).map_err(fail)?;
    let mut ground_truth = transport.publisher(topic::GROUND_TRUTH).map_err(fail)?;
    let mut commands = transport.subscriber(topic::CMD_MOTORS).map_err(fail)?;

    let steps = (options.duration_s * 1000.0).round() as u64;
    let mut trajectory: Vec<GroundTruth> = Vec::new();
    let started = Instant::now();
    for n in 1..=steps {
        if options.realtime {
            let deadline = started + Duration::from_millis(n);
            let now = Instant::now();
            if deadline > now {
                std::thread::sleep(deadline - now);
            }
        }
        let command = commands.latest().map_err(fail)?;
        let tick = node
            .step(n * STEP_NS, command.as_ref())
            .map_err(|e| e.to_string())?;
        if let Some(m) = tick.imu_base {
            imu_base.send(m).map_err(fail)?;
        }
        if let Some(m) = tick.imu_camera {
            imu_camera.send(m).map_err(fail)?;
        }
        if let Some(m) = tick.wheel_encoders {
            wheels.send(m).map_err(fail)?;
        }
        if let Some(m) = tick.camera_encoder {
            joint.send(m).map_err(fail)?;
        }
        if let Some(m) = tick.scan {
            scan.send(m).map_err(fail)?;
        }
        if let Some(m) = tick.camera {
            camera.send(m).map_err(fail)?;
        }
        if let Some(m) = tick.ground_truth {
            ground_truth.send(m).map_err(fail)?;
            if options.tum.is_some() {
                trajectory.push(*m);
            }
        }
    }
    if let Some(path) = &options.tum {
        let write = || -> std::io::Result<()> {
            let mut out = std::io::BufWriter::new(std::fs::File::create(path)?);
            write_tum(&mut out, &trajectory, TumFrame::Camera)?;
            std::io::Write::flush(&mut out)
        };
        write().map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    }
    let c = node.counters();
    eprintln!(
        "sim-bridge: {} s simulated in {:.2} s; {} commands taken, {} rejected, {} watchdog stops, \
         {} collisions",
        options.duration_s,
        started.elapsed().as_secs_f64(),
        c.commands_accepted,
        c.commands_invalid + c.commands_over_limit,
        c.watchdog_stops,
        c.collisions
    );
    Ok(())
}
