//! What `swivel fuzz` feeds: every reader of input from outside the process, each with the valid
//! inputs its mutations start from. A reader answers accepted, or rejected with the kind of its
//! error (the error's variant, and its field where it names one), so that every reject is counted
//! by what caught it.

use std::borrow::Cow;

use model::config::{Config, Scenario};
use publishers::Message;
use publishers::msg::camera::CameraFrame;
use publishers::msg::clock::{ClockReply, ClockTick};
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::imu::Imu;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use publishers::recorder::{RecordingEnd, RecordingOptions, RecordingWriter, read_recording};
use publishers::topic;

use super::mutate::Shape;

/// Accepted, or rejected with a kind.
pub type Verdict = Result<(), String>;

/// A reader, called as the binaries call it.
pub type Reader = Box<dyn Fn(&[u8]) -> Verdict + Sync>;

/// One reader and where its inputs start.
pub struct Target {
    pub name: String,
    pub seeds: Vec<Vec<u8>>,
    pub shape: Shape,
    pub max_len: usize,
    pub read: Reader,
}

/// Every target: each message type through its subscriber's validation, the MCAP reader, the map
/// YAML and its PGM image, the configuration and the route loaders, and the start-pose syntax.
pub fn all() -> Vec<Target> {
    let mut targets = vec![
        message::<GroundTruth>(),
        message::<State>(),
        message::<WheelEncoders>(),
        message::<CameraEncoder>(),
        message::<MotorCommand>(),
        message::<ControlStatus>(),
        message::<ClockTick>(),
        message::<ClockReply>(),
        message::<Imu>(),
        message_like(camera_frame()),
        message_like(plan()),
        message::<Headings>(),
        message::<Obstacles>(),
        message_like(icp_odometry()),
        message::<LocFix>(),
        message_like(scan()),
        message::<Diagnostics>(),
    ];
    targets.extend([
        mcap_reader(),
        world_yaml(),
        world_pgm(),
        config_toml(),
        route_toml(),
        start_pose(),
    ]);
    targets
}

/// What a subscriber does with a sample: take its bytes as the type, then validate it. The seeds
/// are the empty message and one with a plausible stamp.
fn message<T: Message>() -> Target {
    message_like::<T>(bytemuck::Zeroable::zeroed())
}

/// [`message`], from `valid` (a message whose empty form is not valid, or whose arrays are
/// worth filling) and it stamped.
fn message_like<T: Message>(valid: T) -> Target {
    let mut stamped = valid;
    stamped.header_mut().stamp_ns = 12_340_000_000;
    stamped.header_mut().seq = 1234;
    Target {
        name: format!("msg:{}", T::TYPE_NAME.trim_start_matches("swivel.")),
        seeds: vec![valid.as_bytes().to_vec(), stamped.as_bytes().to_vec()],
        shape: Shape::Fixed,
        max_len: std::mem::size_of::<T>(),
        read: Box::new(|bytes| {
            let m: T = bytemuck::try_pod_read_unaligned(bytes).map_err(|e| format!("{e:?}"))?;
            m.validate().map_err(|e| kind(&format!("{e:?}")))
        }),
    }
}

fn camera_frame() -> CameraFrame {
    let mut m: CameraFrame = bytemuck::Zeroable::zeroed();
    m.fov = 1.0;
    m.depth_min = 0.2;
    m.depth_max = 5.0;
    m.ray_count = 8;
    m.ray_angle_min = -0.4;
    m.ray_angle_increment = 0.1;
    m.ray_depth[..8].copy_from_slice(&[2.0, 2.5, f64::INFINITY, 3.0, 1.0, 0.5, 4.0, 2.0]);
    m.feature_count = 3;
    m.feature_bearing[..3].copy_from_slice(&[-0.3, 0.0, 0.2]);
    m.feature_depth[..3].copy_from_slice(&[1.0, 2.0, 3.0]);
    m
}

fn plan() -> Plan {
    let mut m: Plan = bytemuck::Zeroable::zeroed();
    m.plan_id = 3;
    m.count = 3;
    for (i, w) in m.waypoints[..3].iter_mut().enumerate() {
        w.position = [i as f64, 0.5 * i as f64];
        w.heading = 0.3 * i as f64;
        w.must_reach_heading = u32::from(i == 2);
    }
    m
}

fn icp_odometry() -> IcpOdometry {
    let mut m: IcpOdometry = bytemuck::Zeroable::zeroed();
    m.interval = 0.1;
    m.twist = [0.2, -0.1, 0.05];
    m.twist_cov = [1e-3, 0.0, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 1e-4];
    m
}

fn scan() -> Scan {
    let mut m: Scan = bytemuck::Zeroable::zeroed();
    m.count = 90;
    m.angle_min = -std::f64::consts::PI;
    m.angle_increment = std::f64::consts::TAU / 90.0;
    m.range_min = 0.1;
    m.range_max = 10.0;
    for (i, r) in m.ranges[..90].iter_mut().enumerate() {
        *r = if i % 7 == 0 {
            f64::INFINITY
        } else {
            1.0 + 0.05 * i as f64
        };
    }
    m
}

/// `swivel replay`'s and every resume's reader: the MCAP walk (magic, records, chunk CRCs,
/// summary), then each message of a known type through its validation, as a resume takes it.
fn mcap_reader() -> Target {
    Target {
        name: "mcap".into(),
        seeds: vec![recording(40, 512), recording(0, 512), recording(12, 4096)],
        shape: Shape::Bytes,
        max_len: 64 * 1024,
        read: Box::new(|bytes| {
            let r = read_recording(bytes);
            for m in &r.messages {
                let valid = match m.type_name.as_str() {
                    Imu::TYPE_NAME => payload::<Imu>(&m.payload),
                    WheelEncoders::TYPE_NAME => payload::<WheelEncoders>(&m.payload),
                    MotorCommand::TYPE_NAME => payload::<MotorCommand>(&m.payload),
                    _ => Ok(()),
                };
                valid.map_err(|e| format!("payload {e}"))?;
            }
            match r.end {
                RecordingEnd::Complete => Ok(()),
                RecordingEnd::Truncated { .. } => Err("truncated".into()),
                RecordingEnd::Corrupt { reason, .. } => Err(format!("corrupt: {}", words(&reason))),
            }
        }),
    }
}

fn payload<T: Message>(bytes: &[u8]) -> Verdict {
    let m: T = bytemuck::try_pod_read_unaligned(bytes).map_err(|e| format!("{e:?}"))?;
    m.validate().map_err(|e| kind(&format!("{e:?}")))
}

/// A finished recording of `n` messages over three topics, in chunks of `chunk` bytes.
fn recording(n: u64, chunk: u64) -> Vec<u8> {
    let mut w = RecordingWriter::with_options(
        std::io::Cursor::new(Vec::new()),
        RecordingOptions {
            chunk_size: chunk,
            chunk_period_ns: Some(100_000_000),
        },
    )
    .expect("an in-memory recording starts");
    let imu = w.add_message_topic(&topic::IMU_BASE).expect("topic");
    let wheels = w.add_message_topic(&topic::ENCODERS_WHEELS).expect("topic");
    let cmd = w.add_message_topic(&topic::CMD_MOTORS).expect("topic");
    for k in 0..n {
        let stamp = 10_000_000 * k;
        let mut m: Imu = bytemuck::Zeroable::zeroed();
        m.header.stamp_ns = stamp;
        m.gyro[2] = 0.01 * k as f64;
        w.write(imu, stamp, k, m.as_bytes()).expect("write");
        let mut e: WheelEncoders = bytemuck::Zeroable::zeroed();
        e.header.stamp_ns = stamp;
        e.ticks = [k as i64, -(k as i64), 2 * k as i64];
        w.write(wheels, stamp, k, e.as_bytes()).expect("write");
        if k % 3 == 0 {
            let mut c: MotorCommand = bytemuck::Zeroable::zeroed();
            c.header.stamp_ns = stamp;
            c.wheel_rates = [1.0, -0.5, 0.25];
            w.write(cmd, stamp, k / 3, c.as_bytes()).expect("write");
        }
    }
    w.finish().expect("finish").into_inner()
}

/// A 48 × 40 map: walls round the edge, a block inside, unknown in one corner.
fn pgm_pixels() -> (usize, usize, Vec<u8>) {
    let (w, h) = (48, 40);
    let mut px = vec![254u8; w * h];
    for y in 0..h {
        for x in 0..w {
            let wall = x == 0 || y == 0 || x == w - 1 || y == h - 1;
            let block = (20..26).contains(&x) && (15..22).contains(&y);
            if wall || block {
                px[y * w + x] = 0;
            } else if x > 40 && y > 32 {
                px[y * w + x] = 205;
            }
        }
    }
    (w, h, px)
}

fn pgm_p5() -> Vec<u8> {
    let (w, h, px) = pgm_pixels();
    let mut out = format!("P5\n# fuzz seed\n{w} {h}\n255\n").into_bytes();
    out.extend(px);
    out
}

fn pgm_p2() -> Vec<u8> {
    let (w, h, px) = pgm_pixels();
    let mut out = format!("P2\n{w} {h}\n255\n");
    for row in px.chunks(w) {
        let line: Vec<String> = row.iter().map(u8::to_string).collect();
        out.push_str(&line.join(" "));
        out.push('\n');
    }
    out.into_bytes()
}

const WORLD_YAML: &str = "image: fuzz.pgm
resolution: 0.05
origin: [-0.5, -0.5, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
mode: trinary
start: [0.0, 0.0, 0.0]
movers:
  - radius: 0.2
    speed: 0.5
    path: [[-0.1, 1.1], [1.3, 1.1]]
";

const WORLD_YAML_PLAIN: &str = "image: fuzz.pgm
resolution: 0.1
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.6
free_thresh: 0.2
";

/// `--world PATH.yaml` up to the world the simulator runs: YAML, image, start and movers
/// checked against the map.
fn load_world(yaml: &str, image: &[u8]) -> Verdict {
    let map = model::map_io::parse("fuzz.yaml", yaml, |_| Ok(Cow::Borrowed(image)))
        .map_err(|e| kind(&format!("{e:?}")))?;
    model::world::World::from_map("fuzz", map).map_err(|e| kind(&format!("{e:?}")))?;
    Ok(())
}

fn world_yaml() -> Target {
    let image = pgm_p5();
    Target {
        name: "world:yaml".into(),
        seeds: vec![WORLD_YAML.into(), WORLD_YAML_PLAIN.into()],
        shape: Shape::Text,
        max_len: 8 * 1024,
        read: Box::new(move |bytes| {
            let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8".to_owned())?;
            load_world(text, &image)
        }),
    }
}

fn world_pgm() -> Target {
    Target {
        name: "world:pgm".into(),
        seeds: vec![pgm_p5(), pgm_p2()],
        shape: Shape::Text,
        max_len: 16 * 1024,
        read: Box::new(|bytes| load_world(WORLD_YAML_PLAIN, bytes)),
    }
}

/// A resolved configuration (what `--config` files and a recording's info come to), parsed and
/// range-checked.
fn config_toml() -> Target {
    Target {
        name: "config".into(),
        seeds: [Scenario::Hh, Scenario::ANc, Scenario::Oc]
            .iter()
            .map(|&s| Config::default_for(s).to_toml_string().into_bytes())
            .collect(),
        shape: Shape::Text,
        max_len: 64 * 1024,
        read: Box::new(|bytes| {
            let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8".to_owned())?;
            Config::from_resolved_toml("fuzz.toml", text)
                .map(drop)
                .map_err(|e| kind(&format!("{e:?}")))
        }),
    }
}

fn route_toml() -> Target {
    Target {
        name: "route".into(),
        seeds: vec![
            include_bytes!("../../configs/routes/apartment_tour.toml").to_vec(),
            include_bytes!("../../configs/routes/bistro_loop.toml").to_vec(),
        ],
        shape: Shape::Text,
        max_len: 16 * 1024,
        read: Box::new(|bytes| {
            let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8".to_owned())?;
            planner::route::Route::parse("fuzz.toml", text)
                .map(drop)
                .map_err(|e| kind(&format!("{e:?}")))
        }),
    }
}

/// `--start X,Y,YAW`.
fn start_pose() -> Target {
    Target {
        name: "start".into(),
        seeds: vec![b"2.5,3.6,0.0".to_vec(), b"-1,0.25,3.14159".to_vec()],
        shape: Shape::Text,
        max_len: 256,
        read: Box::new(|bytes| {
            let text = std::str::from_utf8(bytes).map_err(|_| "not UTF-8".to_owned())?;
            model::world::parse_start(text)
                .map(drop)
                .map_err(|e| kind(&format!("{e:?}")))
        }),
    }
}

/// An error's kind from its `Debug`: the variant's name, and the `field` it names if any
/// (`OutOfRange { field: "kkt", .. }` is `OutOfRange kkt`); nested variants are followed once.
pub fn kind(debug: &str) -> String {
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let variant = ident(debug);
    let rest = &debug[variant.len()..];
    let inner = rest
        .strip_prefix('(')
        .map(ident)
        .filter(|s| s.chars().next().is_some_and(|c| c.is_ascii_uppercase()));
    let field = debug
        .split_once("field: \"")
        .and_then(|(_, r)| r.split_once('"'))
        .map(|(f, _)| f);
    let mut out = variant;
    if let Some(i) = inner {
        out = format!("{out}::{i}");
    }
    if let Some(f) = field {
        out = format!("{out} {f}");
    }
    out
}

/// The first words of a message, digits dropped, so that messages differing only by an offset
/// count as one kind.
fn words(message: &str) -> String {
    let cleaned: String = message.chars().filter(|c| !c.is_ascii_digit()).collect();
    cleaned
        .split_whitespace()
        .take(4)
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_seed_is_accepted() {
        for t in all() {
            for (i, s) in t.seeds.iter().enumerate() {
                assert_eq!((t.read)(s), Ok(()), "{} seed {i}", t.name);
                assert!(s.len() <= t.max_len, "{} seed {i}", t.name);
            }
        }
    }

    #[test]
    fn kinds_name_the_variant_and_the_field() {
        assert_eq!(
            kind("OutOfRange { field: \"kkt\", value: 1.0, min: 0.0, max: 2.0 }"),
            "OutOfRange kkt"
        );
        assert_eq!(kind("Yaml(Syntax { line: 3 })"), "Yaml::Syntax");
        assert_eq!(kind("UnknownName"), "UnknownName");
    }
}
