//! The simulation node: one 1 ms physics step per call, and the sensor samples due at that
//! instant.
//!
//! # Time
//! The node starts at t₀ (0 unless [`SimNode::starting_at`] says otherwise), at rest at its start
//! pose; step n advances it to t₀ + n ms and must be handed exactly that time. Which samples a step
//! produces follows [`crate::timing`]: each sensor's sample k is due at the step nearest
//! t₀ + k/rate, and is stamped with that step's time (IMUs add their jitter). Both IMUs share one
//! rate and sample at the same steps, each with its own jitter.
//!
//! # Commands
//! `step` takes the motor command received at this step, if any. A command is rejected (and
//! counted) if [`Message::validate`] fails (NaN, ±∞, beyond the message's physical range) or if a
//! wheel rate exceeds `robot.wheel_rate_limit`; a command whose header equals the last accepted
//! one's is a repeat, not a new command. The plant keeps applying the last accepted command until
//! `robot.motor_watchdog` has passed since it was received; then the wheels and the joint brake to
//! a dead stop and stay commanded to zero (counted once per stop) until a new valid command
//! arrives.
//!
//! # Ground truth
//! [`SimNode::ground_truth`] is the true state after the last step; the `ground_truth` topic
//! carries it at `sensors.ground_truth.rate_hz`.

use glam::DVec2;
use model::angle::{nearest_branch, wrap};
use model::config::Config;
use model::kinematics::{MotorRates, RotationOdometer};
use model::world::{StartPose, World, swept_disc_contact};
use publishers::Message;
use publishers::header::Header;
use publishers::msg::camera::CameraFrame;
use publishers::msg::control::MotorCommand;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::imu::Imu;
use publishers::msg::scan::Scan;

use crate::cast::Caster;
use crate::error::{SimError, StepError};
use crate::movers::Movers;
use crate::plant::Plant;
use crate::rng::{self, Stream};
use crate::sensors::camera::CameraModel;
use crate::sensors::encoders::EncoderModel;
use crate::sensors::imu::ImuModel;
use crate::sensors::lidar::LidarModel;
use crate::texture::Texture;
use crate::timing::SampleClock;
use crate::{PHYSICS_RATE_HZ, STEP_NS, STEP_S};

/// The fewest lidar beams a scan message can describe (its angle increment is at most 4°).
const MIN_SCAN_BEAMS: usize = 90;

/// A stage of a step, for [`Probe`]s.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Commands, movers, motors, joint, pose and collisions.
    Physics,
    ImuBase,
    ImuCamera,
    WheelEncoders,
    CameraEncoder,
    Lidar,
    Camera,
    GroundTruth,
}

impl Stage {
    pub const ALL: [Stage; 8] = [
        Stage::Physics,
        Stage::ImuBase,
        Stage::ImuCamera,
        Stage::WheelEncoders,
        Stage::CameraEncoder,
        Stage::Lidar,
        Stage::Camera,
        Stage::GroundTruth,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Stage::Physics => "physics",
            Stage::ImuBase => "imu_base",
            Stage::ImuCamera => "imu_camera",
            Stage::WheelEncoders => "wheel_encoders",
            Stage::CameraEncoder => "camera_encoder",
            Stage::Lidar => "lidar",
            Stage::Camera => "camera",
            Stage::GroundTruth => "ground_truth",
        }
    }
}

/// Told when each stage of a step begins and ends: how a benchmark times the node without the
/// node reading a clock. [`NoProbe`] compiles to nothing.
pub trait Probe {
    fn begin(&mut self, _stage: Stage) {}
    fn end(&mut self, _stage: Stage) {}
}

/// The probe that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProbe;

impl Probe for NoProbe {}

/// What the sensors produce at one step; each message lives in the node until the next step.
#[derive(Debug, Clone, Copy)]
pub struct SimTick<'a> {
    pub imu_base: Option<&'a Imu>,
    pub imu_camera: Option<&'a Imu>,
    pub wheel_encoders: Option<&'a WheelEncoders>,
    pub camera_encoder: Option<&'a CameraEncoder>,
    pub scan: Option<&'a Scan>,
    pub camera: Option<&'a CameraFrame>,
    pub ground_truth: Option<&'a GroundTruth>,
}

/// Where a restarted simulator picks up (see [`SimNode::resume`]).
#[derive(Debug, Clone, Copy)]
pub struct SimResume {
    /// The last ground truth the earlier simulator recorded.
    pub truth: GroundTruth,
    /// Its last wheel-encoder ticks, if recorded.
    pub wheel_ticks: Option<[i64; 3]>,
    /// Its last camera-joint ticks, if recorded.
    pub joint_ticks: Option<i64>,
}

/// What the node has done and refused, since it was built.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SimCounters {
    /// Physics steps taken.
    pub steps: u64,
    /// Motor commands taken.
    pub commands_accepted: u64,
    /// Motor commands whose `validate()` failed (NaN, ±∞, beyond the message's range).
    pub commands_invalid: u64,
    /// Motor commands with a wheel rate beyond `robot.wheel_rate_limit`.
    pub commands_over_limit: u64,
    /// Motor commands handed again (same header as the last accepted one), ignored.
    pub commands_repeated: u64,
    /// Times the motor watchdog stopped the robot.
    pub watchdog_stops: u64,
    /// Collisions: pushing on against a wall is one; backing off (more than 1 cm) and hitting
    /// again is another.
    pub collisions: u64,
    /// Steps the base could not take.
    pub blocked_steps: u64,
    /// Mover-steps held back to keep clear of the robot.
    pub mover_holds: u64,
    /// Samples of each IMU.
    pub imu_samples: u64,
    pub wheel_encoder_samples: u64,
    pub camera_encoder_samples: u64,
    pub scans: u64,
    pub camera_frames: u64,
    /// Features reported, over all frames.
    pub camera_features: u64,
    /// Features detected beyond a frame's capacity and dropped as the weakest.
    pub camera_features_capped: u64,
    /// Detections beyond the candidate buffer, dropped unseen.
    pub camera_candidates_overflow: u64,
    pub ground_truth_samples: u64,
}

/// The sample clocks of the sensors.
#[derive(Debug, Clone)]
struct Clocks {
    imu: SampleClock,
    wheel_encoders: SampleClock,
    camera_encoder: SampleClock,
    lidar: SampleClock,
    camera: SampleClock,
    ground_truth: SampleClock,
}

/// The motor-command state: the last accepted command and the watchdog.
#[derive(Debug, Clone)]
struct CommandState {
    wheel_rate_limit: f64,
    watchdog_ns: u64,
    active: MotorRates,
    accepted_at: Option<u64>,
    last_header: Option<Header>,
    stopped: bool,
}

/// The simulation node.
pub struct SimNode {
    caster: Caster,
    texture: Texture,
    movers: Movers,
    plant: Plant,
    camera_yaw_offset: f64,
    imu_base: ImuModel,
    imu_camera: ImuModel,
    wheel_encoders: EncoderModel<3>,
    camera_encoder: EncoderModel<1>,
    /// The camera-joint encoder's resolution, for resuming on the right branch.
    joint_ticks_per_rev: u32,
    lidar: LidarModel,
    camera: CameraModel,
    clocks: Clocks,
    command: CommandState,
    out_imu_base: Imu,
    out_imu_camera: Imu,
    out_wheel_encoders: WheelEncoders,
    out_camera_encoder: CameraEncoder,
    out_scan: Box<Scan>,
    out_camera: Box<CameraFrame>,
    out_ground_truth: GroundTruth,
    ground_truth_seq: u64,
    start_ns: u64,
    now_ns: u64,
    step: u64,
    counters: SimCounters,
}

impl SimNode {
    /// A node simulating `world` with `config`, the robot at rest at `start`, its noise from
    /// `seed`. Fails if the configuration asks for what the simulator cannot do, or the robot's
    /// disc at `start` overlaps a wall, unknown space or a mover.
    pub fn new(
        config: &Config,
        world: &World,
        start: StartPose,
        seed: u64,
    ) -> Result<Self, SimError> {
        check_config(config)?;
        let grid = world.grid();
        let position = DVec2::new(start.x, start.y);
        let radius = config.robot.footprint_radius;
        let bad_start = |message: String| SimError::Start {
            x: start.x,
            y: start.y,
            message,
        };
        if !(start.x.is_finite() && start.y.is_finite() && start.yaw.is_finite()) {
            return Err(bad_start("the pose must be finite".into()));
        }
        if let Some(cell) = swept_disc_contact(grid, [start.x, start.y], [start.x, start.y], radius)
        {
            return Err(bad_start(format!(
                "the robot's {radius} m disc overlaps the blocked cell at ({:.3}, {:.3})",
                cell[0], cell[1]
            )));
        }
        let movers = Movers::new(&world.movers);
        if movers.overlaps_sweep(position, position, radius) {
            return Err(bad_start(format!(
                "the robot's {radius} m disc overlaps a mover's starting position"
            )));
        }
        let sensors = &config.sensors;
        let zeroed_imu = bytemuck::Zeroable::zeroed();
        let mut node = Self {
            caster: Caster::new(grid),
            texture: Texture::generate(grid, &sensors.texture, seed),
            movers,
            plant: Plant::new(
                &config.robot,
                position,
                start.yaw,
                rng::stream(seed, Stream::Slip),
            ),
            camera_yaw_offset: sensors.imu.camera_yaw_offset,
            imu_base: ImuModel::new(
                &sensors.imu,
                sensors.imu.gyro_noise_base,
                rng::stream(seed, Stream::ImuBase),
            ),
            imu_camera: ImuModel::new(
                &sensors.imu,
                sensors.imu.gyro_noise_camera,
                rng::stream(seed, Stream::ImuCamera),
            ),
            wheel_encoders: EncoderModel::new(
                &sensors.wheel_encoders,
                rng::stream(seed, Stream::WheelEncoders),
            ),
            joint_ticks_per_rev: sensors.camera_encoder.ticks_per_rev,
            camera_encoder: EncoderModel::new(
                &sensors.camera_encoder,
                rng::stream(seed, Stream::CameraEncoder),
            ),
            lidar: LidarModel::new(&sensors.lidar, rng::stream(seed, Stream::Lidar)),
            camera: CameraModel::new(&sensors.camera, rng::stream(seed, Stream::Camera)),
            clocks: Clocks {
                imu: SampleClock::new(sensors.imu.rate_hz),
                wheel_encoders: SampleClock::new(sensors.wheel_encoders.rate_hz),
                camera_encoder: SampleClock::new(sensors.camera_encoder.rate_hz),
                lidar: SampleClock::new(sensors.lidar.rate_hz),
                camera: SampleClock::new(sensors.camera.rate_hz),
                ground_truth: SampleClock::new(sensors.ground_truth.rate_hz),
            },
            command: CommandState {
                wheel_rate_limit: config.robot.wheel_rate_limit,
                watchdog_ns: (config.robot.motor_watchdog * 1e9).round() as u64,
                active: zero_rates(),
                accepted_at: None,
                last_header: None,
                stopped: false,
            },
            out_imu_base: zeroed_imu,
            out_imu_camera: zeroed_imu,
            out_wheel_encoders: bytemuck::Zeroable::zeroed(),
            out_camera_encoder: bytemuck::Zeroable::zeroed(),
            out_scan: bytemuck::zeroed_box(),
            out_camera: bytemuck::zeroed_box(),
            out_ground_truth: bytemuck::Zeroable::zeroed(),
            ground_truth_seq: 0,
            start_ns: 0,
            now_ns: 0,
            step: 0,
            counters: SimCounters::default(),
        };
        node.refresh_ground_truth();
        Ok(node)
    }

    /// The same node with its clock starting at `start_ns` instead of 0; the first step is then
    /// to `start_ns` + 1 ms. Only before the first step.
    pub fn starting_at(mut self, start_ns: u64) -> Self {
        if self.step == 0 {
            self.start_ns = start_ns;
            self.now_ns = start_ns;
            self.refresh_ground_truth();
        }
        self
    }

    /// The same node continuing where an earlier simulator of this run stopped (a restart after a
    /// crash): built at `resume.truth`'s pose, it takes over that sample's clock, joint angle
    /// (on the branch the joint encoder's ticks say), cumulative rotations and collision count,
    /// and its encoders carry on from the last ticks reported, so the control node sees no jump.
    /// The robot starts at rest. Only before the first step.
    pub fn resume(mut self, resume: &SimResume) -> Self {
        if self.step != 0 {
            return self;
        }
        let truth = &resume.truth;
        let joint_angle = match resume.joint_ticks {
            Some(ticks) => {
                let per_rad = f64::from(self.joint_ticks_per_rev) / std::f64::consts::TAU;
                nearest_branch(truth.camera_angle, (ticks as f64 + 0.5) / per_rad)
            }
            None => truth.camera_angle,
        };
        self.plant.resume(
            joint_angle,
            RotationOdometer {
                wheels: truth.wheel_rotation,
                joint: truth.joint_rotation,
            },
        );
        if let Some(ticks) = resume.wheel_ticks {
            self.wheel_encoders.resume(ticks, self.plant.wheel_angles());
        }
        if let Some(ticks) = resume.joint_ticks {
            self.camera_encoder.resume([ticks], [joint_angle]);
        }
        self.counters.collisions = truth.collisions;
        self.starting_at(truth.header.stamp_ns)
    }

    /// Advances the physics by one 1 ms step to `now_ns`, which must be the previous step's time
    /// plus 1 ms, applying `command` if it is a new valid motor command (else the last valid one,
    /// until the watchdog stops it), and returns the sensor samples due at this instant.
    pub fn step(
        &mut self,
        now_ns: u64,
        command: Option<&MotorCommand>,
    ) -> Result<SimTick<'_>, StepError> {
        self.step_probed(now_ns, command, &mut NoProbe)
    }

    /// [`step`](Self::step), telling `probe` when each stage begins and ends.
    pub fn step_probed<P: Probe>(
        &mut self,
        now_ns: u64,
        command: Option<&MotorCommand>,
        probe: &mut P,
    ) -> Result<SimTick<'_>, StepError> {
        let expected = self.now_ns.checked_add(STEP_NS);
        if expected != Some(now_ns) {
            return Err(StepError {
                now_ns: self.now_ns,
                expected_ns: expected.unwrap_or(u64::MAX),
                got_ns: now_ns,
            });
        }
        self.now_ns = now_ns;
        self.step += 1;
        let step = self.step;
        self.counters.steps += 1;

        probe.begin(Stage::Physics);
        if let Some(command) = command {
            self.take(command);
        }
        let rates = self.command_now();
        let (position, radius) = (self.plant.position(), self.plant.radius());
        self.counters.mover_holds += self.movers.advance(STEP_S, position, radius);
        let outcome = self.plant.step(&rates, &self.caster, &self.movers, STEP_S);
        if outcome.blocked {
            self.counters.blocked_steps += 1;
        }
        if outcome.new_contact {
            self.counters.collisions += 1;
        }
        self.refresh_ground_truth();
        probe.end(Stage::Physics);

        let position = self.plant.position();
        let yaw = self.plant.yaw();
        let joint_angle = self.plant.joint().angle();
        let twist = self.plant.twist();

        let imu = self.clocks.imu.due(step);
        if imu {
            let acceleration = self.plant.acceleration();
            probe.begin(Stage::ImuBase);
            self.imu_base
                .sample(&mut self.out_imu_base, now_ns, twist[2], yaw, acceleration);
            probe.end(Stage::ImuBase);
            probe.begin(Stage::ImuCamera);
            self.imu_camera.sample(
                &mut self.out_imu_camera,
                now_ns,
                twist[2] + self.plant.joint().rate(),
                yaw + joint_angle + self.camera_yaw_offset,
                acceleration,
            );
            probe.end(Stage::ImuCamera);
            self.counters.imu_samples += 1;
        }
        let wheels = self.clocks.wheel_encoders.due(step);
        if wheels {
            probe.begin(Stage::WheelEncoders);
            let (ticks, seq) = self.wheel_encoders.sample(self.plant.wheel_angles());
            self.out_wheel_encoders = WheelEncoders {
                header: Header {
                    stamp_ns: now_ns,
                    seq,
                },
                ticks,
            };
            probe.end(Stage::WheelEncoders);
            self.counters.wheel_encoder_samples += 1;
        }
        let joint = self.clocks.camera_encoder.due(step);
        if joint {
            probe.begin(Stage::CameraEncoder);
            let ([ticks], seq) = self.camera_encoder.sample([joint_angle]);
            self.out_camera_encoder = CameraEncoder {
                header: Header {
                    stamp_ns: now_ns,
                    seq,
                },
                ticks,
            };
            probe.end(Stage::CameraEncoder);
            self.counters.camera_encoder_samples += 1;
        }
        let scan = self.clocks.lidar.due(step);
        if scan {
            probe.begin(Stage::Lidar);
            self.lidar.scan(
                &mut self.out_scan,
                now_ns,
                &self.caster,
                &self.movers,
                position,
                yaw,
            );
            probe.end(Stage::Lidar);
            self.counters.scans += 1;
        }
        let camera = self.clocks.camera.due(step);
        if camera {
            probe.begin(Stage::Camera);
            let stats = self.camera.frame(
                &mut self.out_camera,
                now_ns,
                &self.caster,
                &self.movers,
                &self.texture,
                position,
                yaw + joint_angle,
            );
            probe.end(Stage::Camera);
            self.counters.camera_frames += 1;
            self.counters.camera_features += stats.features;
            self.counters.camera_features_capped += stats.capped;
            self.counters.camera_candidates_overflow += stats.overflow;
        }
        let ground_truth = self.clocks.ground_truth.due(step);
        if ground_truth {
            probe.begin(Stage::GroundTruth);
            self.ground_truth_seq += 1;
            probe.end(Stage::GroundTruth);
            self.counters.ground_truth_samples += 1;
        }
        Ok(SimTick {
            imu_base: imu.then_some(&self.out_imu_base),
            imu_camera: imu.then_some(&self.out_imu_camera),
            wheel_encoders: wheels.then_some(&self.out_wheel_encoders),
            camera_encoder: joint.then_some(&self.out_camera_encoder),
            scan: scan.then_some(&*self.out_scan),
            camera: camera.then_some(&*self.out_camera),
            ground_truth: ground_truth.then_some(&self.out_ground_truth),
        })
    }

    /// Takes `command` if it is new and valid; counts it either way.
    fn take(&mut self, command: &MotorCommand) {
        let state = &mut self.command;
        if state.last_header == Some(command.header) {
            self.counters.commands_repeated += 1;
            return;
        }
        if command.validate().is_err() {
            self.counters.commands_invalid += 1;
            return;
        }
        if command
            .wheel_rates
            .iter()
            .any(|w| w.abs() > state.wheel_rate_limit)
        {
            self.counters.commands_over_limit += 1;
            return;
        }
        state.active = MotorRates {
            wheels: command.wheel_rates,
            joint: command.joint_rate,
        };
        state.accepted_at = Some(self.now_ns);
        state.last_header = Some(command.header);
        state.stopped = false;
        self.counters.commands_accepted += 1;
    }

    /// The set-points in force now: the last accepted command, or zero once the watchdog fired.
    fn command_now(&mut self) -> MotorRates {
        let state = &mut self.command;
        match state.accepted_at {
            Some(at) if self.now_ns - at < state.watchdog_ns => state.active,
            Some(_) => {
                if !state.stopped {
                    state.stopped = true;
                    self.counters.watchdog_stops += 1;
                    // A motor driver's watchdog brakes: the wheels and the joint stop dead
                    // rather than coast down under their speed controllers.
                    self.plant.brake();
                }
                zero_rates()
            }
            None => zero_rates(),
        }
    }

    fn refresh_ground_truth(&mut self) {
        let joint = self.plant.joint();
        let odometer = self.plant.odometer();
        let p = self.plant.position();
        self.out_ground_truth = GroundTruth {
            header: Header {
                stamp_ns: self.now_ns,
                seq: self.ground_truth_seq,
            },
            pose: [p.x, p.y, wrap(self.plant.yaw())],
            twist: self.plant.twist(),
            camera_angle: wrap(joint.angle()),
            camera_rate: joint.rate(),
            wheel_rotation: odometer.wheels,
            joint_rotation: odometer.joint,
            collisions: self.counters.collisions,
        };
    }

    /// The true state after the last step (stamped with its time).
    pub fn ground_truth(&self) -> &GroundTruth {
        &self.out_ground_truth
    }

    pub fn counters(&self) -> SimCounters {
        self.counters
    }

    /// The motor set-points in force at the last step: the last accepted command, or zero before
    /// the first and after the watchdog stopped the robot.
    pub fn command_in_force(&self) -> MotorRates {
        match self.command.accepted_at {
            Some(at) if self.now_ns - at < self.command.watchdog_ns => self.command.active,
            _ => zero_rates(),
        }
    }

    /// The time of the last step (the start time before the first), ns.
    pub fn now_ns(&self) -> u64 {
        self.now_ns
    }

    /// The time the node started at, ns.
    pub fn start_ns(&self) -> u64 {
        self.start_ns
    }

    /// The robot plant (true state).
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The world's visual texture.
    pub fn texture(&self) -> &Texture {
        &self.texture
    }

    /// The moving obstacles.
    pub fn movers(&self) -> &Movers {
        &self.movers
    }

    /// The grid the sensors cast against.
    pub fn caster(&self) -> &Caster {
        &self.caster
    }

    /// Gyro biases of the base and camera IMUs, rad/s.
    pub fn gyro_biases(&self) -> ([f64; 3], [f64; 3]) {
        (self.imu_base.bias(), self.imu_camera.bias())
    }

    /// Replaces the world's texture (tests and tools that need known features).
    pub fn set_texture(&mut self, texture: Texture) {
        self.texture = texture;
    }
}

fn zero_rates() -> MotorRates {
    MotorRates {
        wheels: [0.0; 3],
        joint: 0.0,
    }
}

/// What the configuration (valid by its own rules) asks that the simulator cannot do.
fn check_config(config: &Config) -> Result<(), SimError> {
    let s = &config.sensors;
    for (key, rate) in [
        ("sensors.imu.rate_hz", s.imu.rate_hz),
        ("sensors.wheel_encoders.rate_hz", s.wheel_encoders.rate_hz),
        ("sensors.camera_encoder.rate_hz", s.camera_encoder.rate_hz),
        ("sensors.lidar.rate_hz", s.lidar.rate_hz),
        ("sensors.camera.rate_hz", s.camera.rate_hz),
        ("sensors.ground_truth.rate_hz", s.ground_truth.rate_hz),
    ] {
        if !(rate > 0.0 && rate <= PHYSICS_RATE_HZ) {
            return Err(SimError::Config {
                key,
                message: format!(
                    "must be in (0, {PHYSICS_RATE_HZ}] Hz (one sample per 1 ms physics step at \
                     most), got {rate}"
                ),
            });
        }
    }
    if s.lidar.beams < MIN_SCAN_BEAMS {
        return Err(SimError::Config {
            key: "sensors.lidar.beams",
            message: format!(
                "must be >= {MIN_SCAN_BEAMS} (a scan message's beams are at most 4° apart), got {}",
                s.lidar.beams
            ),
        });
    }
    let r = &config.robot;
    if r.wheel_pid.kp * STEP_S >= r.wheel_inertia {
        return Err(SimError::Config {
            key: "robot.wheel_inertia",
            message: format!(
                "must be > robot.wheel_pid.kp × 1 ms ({} kg·m²) for the wheel PID to settle \
                 without oscillating at the simulator's 1 ms step, got {}",
                r.wheel_pid.kp * STEP_S,
                r.wheel_inertia
            ),
        });
    }
    Ok(())
}
