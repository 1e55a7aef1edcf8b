//! sim-throughput: how much faster than real time the simulator runs.
//!
//! Drives the robot for `--duration` simulated seconds (600 by default) around the rooms of a world
//! (`apartment` by default) with every sensor on, and prints the real-time factor and what each
//! sensor costs (ns per sample and share of the step time). The robot follows a breadth-first path
//! through cells clear of walls by 0.3 m from room to room, with a proportional waypoint follower
//! whose body twist becomes wheel rates through `model::kinematics`, at 100 Hz; the camera sweeps
//! back and forth. The run is made twice: once plain for the real-time factor, once with a timing
//! probe for the breakdown (the probe's own clock reads are in its numbers, not in the factor).
//!
//! `sim-throughput [--world NAME|PATH.yaml] [--duration S] [--seed N] [--json]`

use std::collections::VecDeque;
use std::process::ExitCode;
use std::time::Instant;

use glam::DVec2;
use model::config::Config;
use model::world::World;
use nalgebra::Vector3;
use publishers::Header;
use publishers::msg::control::MotorCommand;
use sim_bridge::{Probe, STEP_NS, SimCounters, SimNode, Stage};

/// Room centres the route visits, per shipped world.
fn places(world: &str) -> Vec<[f64; 2]> {
    match world {
        "bistro" | "bistro_people" => vec![
            [8.0, 4.0],
            [6.0, 8.6],
            [6.5, 11.5],
            [13.5, 10.2],
            [1.8, 4.4],
        ],
        _ => vec![
            [3.5, 4.5],
            [10.0, 3.5],
            [13.5, 4.0],
            [8.0, 8.1],
            [3.5, 10.5],
            [7.5, 10.5],
            [11.5, 11.0],
        ],
    }
}

/// Measures how fast the simulator steps: `--duration` simulated seconds of a scripted drive,
/// alone (no transport).
#[derive(clap::Parser)]
#[command(name = "sim-throughput", version)]
struct Options {
    /// A shipped world or a map_server YAML file
    #[arg(long, value_name = "NAME|PATH.yaml", default_value = "apartment")]
    world: String,
    /// Simulated seconds, in (0, 1e7]
    #[arg(long, value_name = "S", default_value_t = 600.0, value_parser = publishers::process::parse_duration_seconds, allow_hyphen_values = true)]
    duration: f64,
    /// Seed of the simulator's noise
    #[arg(
        long,
        value_name = "N",
        default_value_t = 1,
        allow_hyphen_values = true
    )]
    seed: u64,
    /// Print the result as one JSON object
    #[arg(long)]
    json: bool,
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let options = match publishers::process::parse_command_line::<Options>("sim-throughput") {
        Ok(o) => o,
        Err(code) => return code,
    };
    let world = match World::load(&options.world) {
        Ok(w) => w,
        Err(e) => {
            eprintln!("sim-throughput: {e}");
            return ExitCode::from(2);
        }
    };
    let config = Config::default();
    let plain = run(&config, &world, &options, &mut NoTiming);
    let mut timing = Timing::default();
    let probed = run(&config, &world, &options, &mut timing);
    report(&options, &plain, &probed, &timing);
    ExitCode::SUCCESS
}

struct Outcome {
    wall_s: f64,
    /// CPU time of the running thread, where the kernel says (Linux schedstat), s.
    cpu_s: Option<f64>,
    /// Features per camera frame, sorted.
    features: Vec<u32>,
    counters: SimCounters,
    travelled_m: f64,
}

/// The probe that measures nothing (the plain run).
struct NoTiming;
impl Probe for NoTiming {}

/// Time spent in each stage.
#[derive(Default)]
struct Timing {
    started: Option<Instant>,
    ns: [u64; Stage::ALL.len()],
}

impl Probe for Timing {
    fn begin(&mut self, _stage: Stage) {
        self.started = Some(Instant::now());
    }
    fn end(&mut self, stage: Stage) {
        if let Some(t) = self.started.take() {
            self.ns[stage as usize] += t.elapsed().as_nanos() as u64;
        }
    }
}

fn run<P: Probe>(config: &Config, world: &World, options: &Options, probe: &mut P) -> Outcome {
    let start = world
        .start_pose(None)
        .expect("the shipped world has a start");
    let mut node = SimNode::new(config, world, start, options.seed).expect("the world simulates");
    let mut route = Route::new(&node, places(&options.world));
    let steps = (options.duration * 1000.0).round() as u64;
    let kinematics = *node.plant().kinematics();
    let mut travelled = 0.0;
    let mut last = node.plant().position();
    let mut features = Vec::with_capacity((options.duration * 15.0) as usize + 1);
    let cpu0 = thread_cpu_ns();
    let t0 = Instant::now();
    for n in 1..=steps {
        let now = n * STEP_NS;
        let fresh = if n % 10 == 1 {
            let gt = node.ground_truth();
            let (body, camera_rate) = route.control(&node, gt.pose, now);
            let rates = kinematics.motor_rates(&body, camera_rate);
            Some(MotorCommand {
                header: Header {
                    stamp_ns: now,
                    seq: n / 10,
                },
                wheel_rates: rates.wheels,
                joint_rate: rates.joint,
                source_stamp_ns: 0,
            })
        } else {
            None
        };
        let tick = node
            .step_probed(now, fresh.as_ref(), probe)
            .expect("steps are 1 ms apart");
        if let Some(frame) = tick.camera {
            features.push(frame.feature_count);
        }
        let p = node.plant().position();
        travelled += p.distance(last);
        last = p;
    }
    let wall_s = t0.elapsed().as_secs_f64();
    let cpu_s = match (cpu0, thread_cpu_ns()) {
        (Some(a), Some(b)) => Some((b - a) as f64 * 1e-9),
        _ => None,
    };
    features.sort_unstable();
    Outcome {
        wall_s,
        cpu_s,
        features,
        counters: node.counters(),
        travelled_m: travelled,
    }
}

/// CPU time of this thread so far, ns (the first field of /proc/thread-self/schedstat).
fn thread_cpu_ns() -> Option<u64> {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// A breadth-first path from room to room over cells clear of walls, and a follower.
struct Route {
    places: Vec<[f64; 2]>,
    next_place: usize,
    path: VecDeque<DVec2>,
    stuck_since: u64,
}

impl Route {
    fn new(node: &SimNode, places: Vec<[f64; 2]>) -> Self {
        let mut route = Self {
            places,
            next_place: 0,
            path: VecDeque::new(),
            stuck_since: 0,
        };
        route.plan(node);
        route
    }

    /// Plans to the next reachable place.
    fn plan(&mut self, node: &SimNode) {
        for _ in 0..self.places.len() {
            let goal = self.places[self.next_place];
            self.next_place = (self.next_place + 1) % self.places.len();
            if let Some(path) = bfs(node, node.plant().position(), DVec2::from(goal)) {
                self.path = path;
                return;
            }
        }
        self.path.clear();
    }

    /// Body twist and camera rate towards the next waypoint.
    fn control(&mut self, node: &SimNode, pose: [f64; 3], now: u64) -> (Vector3<f64>, f64) {
        let p = DVec2::new(pose[0], pose[1]);
        while let Some(w) = self.path.front() {
            if w.distance(p) < 0.15 && self.path.len() > 1 {
                self.path.pop_front();
            } else {
                break;
            }
        }
        let done = self.path.len() <= 1 && self.path.front().is_none_or(|w| w.distance(p) < 0.15);
        if done || now - self.stuck_since > 60_000_000_000 {
            self.stuck_since = now;
            self.plan(node);
        }
        let Some(&target) = self.path.front() else {
            return (Vector3::zeros(), 0.0);
        };
        let to = target - p;
        let speed = (1.5 * to.length()).min(0.5);
        let world_v = to.normalize_or_zero() * speed;
        let body_v = DVec2::from_angle(-pose[2]).rotate(world_v);
        // Face the direction of travel, and sweep the camera ±1 rad/s every 4 s.
        let heading_error = model::angle::wrap(world_v.to_angle() - pose[2]);
        let w = if speed > 0.05 {
            (1.5 * heading_error).clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let t = now as f64 * 1e-9;
        let camera_rate = 0.8 * (std::f64::consts::TAU * t / 4.0).sin();
        (Vector3::new(body_v.x, body_v.y, w), camera_rate)
    }
}

/// Cell-centre waypoints from `from` to `to` through cells at least 0.3 m clear, if any.
fn bfs(node: &SimNode, from: DVec2, to: DVec2) -> Option<VecDeque<DVec2>> {
    let grid = node.caster().grid();
    let field = node.caster().field();
    let (w, h) = (grid.width(), grid.height());
    let index = |p: DVec2| grid.cell_of([p.x, p.y]).map(|c| c.y * w + c.x);
    let (start, goal) = (index(from)?, index(to)?);
    let centre = |i: usize| {
        let c = grid.cell_center(model::grid::CellIndex::new(i % w, i / w));
        DVec2::new(c[0], c[1])
    };
    let clear = |i: usize| field.clearance(centre(i)) >= 0.3;
    if !clear(goal) {
        return None;
    }
    let mut parent = vec![usize::MAX; w * h];
    parent[start] = start;
    let mut queue = VecDeque::from([start]);
    while let Some(i) = queue.pop_front() {
        if i == goal {
            break;
        }
        let (x, y) = ((i % w) as i64, (i / w) as i64);
        for (dx, dy) in [
            (1, 0),
            (-1, 0),
            (0, 1),
            (0, -1),
            (1, 1),
            (1, -1),
            (-1, 1),
            (-1, -1),
        ] {
            let (nx, ny) = (x + dx, y + dy);
            if nx < 0 || ny < 0 || nx >= w as i64 || ny >= h as i64 {
                continue;
            }
            let j = ny as usize * w + nx as usize;
            if parent[j] == usize::MAX && clear(j) {
                parent[j] = i;
                queue.push_back(j);
            }
        }
    }
    if parent[goal] == usize::MAX {
        return None;
    }
    let mut cells = vec![goal];
    while *cells.last().unwrap() != start {
        cells.push(parent[*cells.last().unwrap()]);
    }
    cells.reverse();
    // Every fourth cell (0.2 m apart), and the goal.
    let mut path: VecDeque<DVec2> = cells.iter().step_by(4).map(|&i| centre(i)).collect();
    path.push_back(centre(goal));
    Some(path)
}

fn report(options: &Options, plain: &Outcome, probed: &Outcome, timing: &Timing) {
    let factor = options.duration / plain.wall_s;
    let total: u64 = timing.ns.iter().sum();
    let probed_total_ns = (probed.wall_s * 1e9) as u64;
    let c = &probed.counters;
    let samples = |stage: Stage| match stage {
        Stage::Physics => c.steps,
        Stage::ImuBase | Stage::ImuCamera => c.imu_samples,
        Stage::WheelEncoders => c.wheel_encoder_samples,
        Stage::CameraEncoder => c.camera_encoder_samples,
        Stage::Lidar => c.scans,
        Stage::Camera => c.camera_frames,
        Stage::GroundTruth => c.ground_truth_samples,
    };
    let stages: Vec<String> = Stage::ALL
        .iter()
        .map(|&stage| {
            let ns = timing.ns[stage as usize];
            let n = samples(stage).max(1);
            format!(
                "\"{}\": {{\"samples\": {}, \"ns_per_sample\": {:.1}, \"share\": {:.4}}}",
                stage.name(),
                samples(stage),
                ns as f64 / n as f64,
                ns as f64 / probed_total_ns.max(1) as f64
            )
        })
        .collect();
    let pc = &plain.counters;
    let cpu_factor = plain.cpu_s.map_or("null".to_owned(), |cpu| {
        format!("{:.1}", options.duration / cpu)
    });
    let pct = |q: f64| {
        let f = &plain.features;
        f.get(((f.len() as f64 - 1.0) * q).round() as usize)
            .copied()
            .unwrap_or(0)
    };
    let json = format!(
        "{{\"world\": \"{}\", \"sim_seconds\": {}, \"wall_seconds\": {:.3}, \"realtime_factor\": {:.1}, \
         \"cpu_realtime_factor\": {cpu_factor}, \"ns_per_step\": {:.1}, \"stages\": {{{}}}, \
         \"probed_wall_seconds\": {:.3}, \"probed_stage_share\": {:.4}, \"travelled_m\": {:.1}, \
         \"collisions\": {}, \"features_per_frame\": {{\"mean\": {:.1}, \"p10\": {}, \"p50\": {}, \
         \"p90\": {}, \"max\": {}}}, \"frames_capped\": {}}}",
        options.world,
        options.duration,
        plain.wall_s,
        factor,
        plain.wall_s * 1e9 / pc.steps.max(1) as f64,
        stages.join(", "),
        probed.wall_s,
        total as f64 / probed_total_ns.max(1) as f64,
        plain.travelled_m,
        pc.collisions,
        pc.camera_features as f64 / pc.camera_frames.max(1) as f64,
        pct(0.1),
        pct(0.5),
        pct(0.9),
        pct(1.0),
        pc.camera_features_capped,
    );
    if options.json {
        println!("{json}");
    } else {
        eprintln!(
            "{} s simulated in {:.2} s: {factor:.0}× real time; travelled {:.0} m; {:.0} features per frame",
            options.duration,
            plain.wall_s,
            plain.travelled_m,
            pc.camera_features as f64 / pc.camera_frames.max(1) as f64,
        );
        println!("{json}");
    }
}
