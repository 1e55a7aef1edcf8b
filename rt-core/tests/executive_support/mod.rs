//! Shared by the executive tests: a closed loop through the transport. A [`PlantFeed`] plays sim
//! and planner on the loop thread (from the tick hook, before the drain): it applies the last
//! `cmd/motors` the loop published to an exact plant, publishes the plant's sensor samples up to
//! the wake-up with `CLOCK_MONOTONIC` stamps, the course's plan once, obstacles and headings at
//! 10 Hz and a true position fix at 1 Hz. After its first ticks it does not allocate.

#![allow(dead_code)]

use std::path::PathBuf;

use model::config::Config;
use publishers::Header;
use publishers::msg::control::MotorCommand;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::imu::Imu;
use publishers::msg::localization::LocFix;
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::topic;
use publishers::transport::{Publisher, Subscriber, Transport};
use rt_core::executive::{TickHook, TickRecord, TickStart};
use rt_core::harness::{Course, ExactPlant, PlannerStandIn, SensorBatch};

/// The start pose the node must be built with for a [`PlantFeed`].
pub fn start_pose() -> [f64; 3] {
    Course::standard().start_pose()
}

/// Sim and planner stand-ins publishing into the loop's transport.
pub struct PlantFeed<Tr: Transport> {
    plant: ExactPlant,
    batch: SensorBatch,
    /// `CLOCK_MONOTONIC` of the plant's time 0.
    origin_ns: Option<u64>,
    planner: PlannerStandIn,
    imu_base: Tr::Publisher<Imu>,
    imu_camera: Tr::Publisher<Imu>,
    wheels: Tr::Publisher<WheelEncoders>,
    camera: Tr::Publisher<CameraEncoder>,
    plan_pub: Tr::Publisher<Plan>,
    headings: Tr::Publisher<Headings>,
    obstacles: Tr::Publisher<Obstacles>,
    loc_fix: Tr::Publisher<LocFix>,
    commands: Tr::Subscriber<MotorCommand>,
}

impl<Tr: Transport> PlantFeed<Tr> {
    /// Create after the loop, so that its subscribers exist when the feed first publishes.
    pub fn new(config: &Config, transport: &Tr) -> Self {
        let course = Course::standard();
        let start = course.start_pose();
        Self {
            plant: ExactPlant::new(config, start, 0.0),
            planner: PlannerStandIn::new(course, 3),
            batch: SensorBatch::with_capacity(64),
            origin_ns: None,
            imu_base: transport.publisher(topic::IMU_BASE).unwrap(),
            imu_camera: transport.publisher(topic::IMU_CAMERA).unwrap(),
            wheels: transport.publisher(topic::ENCODERS_WHEELS).unwrap(),
            camera: transport.publisher(topic::ENCODERS_CAMERA).unwrap(),
            plan_pub: transport.publisher(topic::PLAN).unwrap(),
            headings: transport.publisher(topic::HEADINGS).unwrap(),
            obstacles: transport.publisher(topic::OBSTACLES).unwrap(),
            loc_fix: transport.publisher(topic::LOC_FIX).unwrap(),
            commands: transport.subscriber(topic::CMD_MOTORS).unwrap(),
        }
    }

    /// Everything the sim and the planner would have published up to `now_ns`.
    pub fn feed(&mut self, now_ns: u64) {
        let origin = *self.origin_ns.get_or_insert(now_ns - 1_000_000);
        if let Some(cmd) = self.commands.latest().unwrap() {
            self.plant.apply(&cmd);
        }
        let t = now_ns - origin;
        self.batch.clear();
        self.plant.advance_to(t, &mut self.batch);
        let shift = |h: &mut Header| h.stamp_ns += origin;
        for m in &self.batch.imu_base {
            let mut m = *m;
            shift(&mut m.header);
            self.imu_base.send(&m).unwrap();
        }
        for m in &self.batch.imu_camera {
            let mut m = *m;
            shift(&mut m.header);
            self.imu_camera.send(&m).unwrap();
        }
        for m in &self.batch.wheel_encoders {
            let mut m = *m;
            shift(&mut m.header);
            self.wheels.send(&m).unwrap();
        }
        for m in &self.batch.camera_encoder {
            let mut m = *m;
            shift(&mut m.header);
            self.camera.send(&m).unwrap();
        }
        let truth = self.plant.state();
        let xy = [truth.pose[0], truth.pose[1]];
        let due = self.planner.step(t, now_ns, xy);
        if let Some(plan) = due.plan {
            self.plan_pub.send(plan).unwrap();
        }
        if let (Some(obstacles), Some(headings)) = (due.obstacles, due.headings) {
            self.obstacles.send(obstacles).unwrap();
            self.headings.send(headings).unwrap();
        }
        if let Some(fix) = due.fix {
            self.loc_fix.send(fix).unwrap();
        }
        // Latched topics reach late subscribers only through a live publisher (iceoryx2's rule).
        for r in [
            self.plan_pub.update_connections(),
            self.headings.update_connections(),
            self.obstacles.update_connections(),
        ] {
            r.unwrap();
        }
    }
}

/// A hook that feeds the plant, optionally stalls chosen ticks, and keeps every tick record.
pub struct Driver<Tr: Transport> {
    pub feed: Option<PlantFeed<Tr>>,
    /// Ticks to stall, and for how long.
    pub stalls: Vec<(u64, std::time::Duration)>,
    pub records: Vec<TickRecord>,
    /// What went out on `cmd/motors` after each tick, if a subscriber listens.
    pub wire: Vec<MotorCommand>,
    commands: Option<Tr::Subscriber<MotorCommand>>,
}

impl<Tr: Transport> Driver<Tr> {
    pub fn new(feed: Option<PlantFeed<Tr>>, capacity: usize) -> Self {
        Self {
            feed,
            stalls: Vec::new(),
            records: Vec::with_capacity(capacity),
            wire: Vec::with_capacity(capacity),
            commands: None,
        }
    }

    /// Also collects every command the loop publishes on `transport`.
    pub fn listening(mut self, transport: &Tr) -> Self {
        self.commands = Some(transport.subscriber(topic::CMD_MOTORS).unwrap());
        self
    }
}

impl<Tr: Transport> TickHook for Driver<Tr> {
    fn before_drain(&mut self, tick: &TickStart) {
        if let Some(f) = &mut self.feed {
            f.feed(tick.wake_ns);
        }
        if let Some(&(_, d)) = self.stalls.iter().find(|(t, _)| *t == tick.tick) {
            std::thread::sleep(d);
        }
    }

    fn after_tick(&mut self, record: &TickRecord) {
        self.records.push(*record);
        if let Some(sub) = &mut self.commands {
            let wire = &mut self.wire;
            sub.drain(usize::MAX, |m| wire.push(*m)).unwrap();
        }
    }
}

/// A fresh directory under the system's temporary directory.
pub fn temp_dir(label: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap()
        .as_nanos();
    let dir = std::env::temp_dir().join(format!("swivel-{label}-{}-{nanos:x}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
