//! The robot plant: three omni wheels driven through their motors, wheel slip, the camera joint,
//! the base's pose and its collisions, advanced in 1 ms steps.
//!
//! # Motion
//! The motors ([`wheels`]) turn the commanded wheel rates into actual wheel rates; each wheel's
//! ground speed is its rate × (1 + s) with s its slip; the base's body twist is the forward
//! kinematics of the ground rates ([`OmniKinematics::body_twist_from_wheel_rates`], the same
//! function wheel odometry inverts), held constant over the step and integrated exactly on SE(2).
//! The wheels' encoders see the wheel rates, not the ground rates: slip is the difference between
//! wheel odometry and the true motion.
//!
//! # Collisions
//! The robot is a disc of `robot.footprint_radius`. A step is taken only if the disc swept along
//! the straight path of its centre over the step comes no closer than the radius to any occupied
//! or unknown cell (or the outside of the map) and to any mover: it may touch, never overlap.
//! Checking the swept path (not only the end pose) at every 1 ms step leaves no room for
//! tunnelling at any speed. A step that would collide is not taken: the base stays where it was,
//! and the wheels stop dead (rates and motor controllers to zero), as against a wall. Pushing on
//! counts as one collision: after a blocked step, the next one starts a new collision only if the
//! base has meanwhile moved more than [`CONTACT_RELEASE`] from where it was blocked. The camera
//! joint turns regardless.

pub mod joint;
pub mod wheels;

use glam::DVec2;
use model::config::robot::RobotConfig;
use model::kinematics::{MotorRates, OmniKinematics, RotationOdometer};
use model::world::swept_disc_contact;
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;

use crate::cast::Caster;
use crate::movers::Movers;
use crate::rng;
use joint::CameraJoint;
use wheels::WheelMotors;

/// The slip of the three wheels: first-order Gauss–Markov processes, s ← a·s + σ√(1 − a²)·N
/// with a = exp(−dt/τ) per step, so that s keeps its stationary σ.
#[derive(Debug, Clone)]
struct Slip {
    sigma: f64,
    correlation_time: f64,
    /// a and σ√(1 − a²) for the step they were computed for.
    step_dt: f64,
    decay: f64,
    kick: f64,
    values: [f64; 3],
    rng: ChaCha8Rng,
}

impl Slip {
    fn step(&mut self, dt: f64) {
        if self.sigma == 0.0 {
            return;
        }
        if dt != self.step_dt {
            self.step_dt = dt;
            self.decay = (-dt / self.correlation_time).exp();
            self.kick = self.sigma * (1.0 - self.decay * self.decay).sqrt();
        }
        for s in &mut self.values {
            *s = self.decay * *s + self.kick * rng::normal(&mut self.rng);
        }
    }
}

/// How far the base must move away from where it was last blocked before a blocked step counts as
/// a new collision, m.
pub const CONTACT_RELEASE: f64 = 0.01;

/// What one step did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepOutcome {
    /// The base could not move this step.
    pub blocked: bool,
    /// This step began a new collision.
    pub new_contact: bool,
}

/// The robot's true physical state.
#[derive(Debug, Clone)]
pub struct Plant {
    kinematics: OmniKinematics,
    motors: WheelMotors,
    joint: CameraJoint,
    slip: Slip,
    radius: f64,
    position: DVec2,
    /// Base yaw, rad, unwrapped.
    yaw: f64,
    /// Body twist [vx, vy, ω] of the last step.
    twist: [f64; 3],
    /// Acceleration of the base centre over the last step, world frame, m/s².
    acceleration: DVec2,
    /// Cumulative wheel angles, rad (what the encoders measure).
    wheel_angles: [f64; 3],
    odometer: RotationOdometer,
    /// Where the base was when a step was last blocked.
    last_blocked_at: Option<DVec2>,
}

impl Plant {
    /// The plant at rest at `position`, `yaw`; its slip draws from `slip_rng`.
    pub fn new(robot: &RobotConfig, position: DVec2, yaw: f64, slip_rng: ChaCha8Rng) -> Self {
        Self {
            kinematics: OmniKinematics::from_config(robot),
            motors: WheelMotors::new(&robot.wheel_pid, robot.wheel_inertia),
            joint: CameraJoint::new(&robot.camera_joint),
            slip: Slip {
                sigma: robot.wheel_slip.sigma,
                correlation_time: robot.wheel_slip.correlation_time,
                step_dt: 0.0,
                decay: 0.0,
                kick: 0.0,
                values: [0.0; 3],
                rng: slip_rng,
            },
            radius: robot.footprint_radius,
            position,
            yaw,
            twist: [0.0; 3],
            acceleration: DVec2::ZERO,
            wheel_angles: [0.0; 3],
            odometer: RotationOdometer::default(),
            last_blocked_at: None,
        }
    }

    /// Advances `dt` s towards the motor set-points `command`.
    pub fn step(
        &mut self,
        command: &MotorRates,
        caster: &Caster,
        movers: &Movers,
        dt: f64,
    ) -> StepOutcome {
        self.joint.step(command.joint, dt);
        let proposal = self.motors.propose(command.wheels, dt);
        self.slip.step(dt);
        let ground = Vector3::from_fn(|i, _| proposal.rates[i] * (1.0 + self.slip.values[i]));
        let twist = self.kinematics.body_twist_from_wheel_rates(&ground);
        let (vx, vy, w) = (twist.x, twist.y, twist.z);
        let heading = DVec2::from_angle(self.yaw);
        let target = self.position + heading.rotate(self.local_displacement(vx, vy, w, dt));

        let blocked = self.collides(self.position, target, caster, movers);
        let old_velocity = heading.rotate(DVec2::new(self.twist[0], self.twist[1]));
        let rates = if blocked {
            self.motors.stop();
            self.twist = [0.0; 3];
            [0.0; 3]
        } else {
            self.motors.commit(&proposal);
            self.position = target;
            self.yaw += w * dt;
            self.twist = [vx, vy, w];
            for (angle, rate) in self.wheel_angles.iter_mut().zip(proposal.rates) {
                *angle += rate * dt;
            }
            proposal.rates
        };
        let heading = if blocked || w == 0.0 {
            heading
        } else {
            DVec2::from_angle(self.yaw)
        };
        let velocity = heading.rotate(DVec2::new(self.twist[0], self.twist[1]));
        self.acceleration = (velocity - old_velocity) / dt;
        self.odometer.accumulate(
            &MotorRates {
                wheels: rates,
                joint: self.joint.rate(),
            },
            dt,
        );
        let new_contact = blocked && self.last_blocked_at.is_none();
        if blocked {
            self.last_blocked_at = Some(self.position);
        } else if self
            .last_blocked_at
            .is_some_and(|p| p.distance(self.position) > CONTACT_RELEASE)
        {
            self.last_blocked_at = None;
        }
        StepOutcome {
            blocked,
            new_contact,
        }
    }

    /// The displacement, in the body frame at the step's start, of a constant body twist over `dt`.
    fn local_displacement(&self, vx: f64, vy: f64, w: f64, dt: f64) -> DVec2 {
        let turn = w * dt;
        if turn.abs() < 1e-12 {
            return DVec2::new(vx, vy) * dt;
        }
        let (s, c) = turn.sin_cos();
        DVec2::new(vx * s - vy * (1.0 - c), vx * (1.0 - c) + vy * s) / w
    }

    /// Whether the disc moving from `from` to `to` would overlap a blocking cell or a mover.
    fn collides(&self, from: DVec2, to: DVec2, caster: &Caster, movers: &Movers) -> bool {
        let travel = from.distance(to);
        if travel == 0.0 {
            // Turning in place sweeps nothing new, and movers yield to a robot at rest.
            return false;
        }
        let walls = caster.field().clearance(from) <= self.radius + travel
            && swept_disc_contact(caster.grid(), from.into(), to.into(), self.radius).is_some();
        walls || movers.overlaps_sweep(from, to, self.radius)
    }

    pub fn position(&self) -> DVec2 {
        self.position
    }

    /// Base yaw, rad, unwrapped.
    pub fn yaw(&self) -> f64 {
        self.yaw
    }

    /// Body twist [vx, vy, ω] of the last step.
    pub fn twist(&self) -> [f64; 3] {
        self.twist
    }

    /// Acceleration of the base centre over the last step, world frame, m/s².
    pub fn acceleration(&self) -> DVec2 {
        self.acceleration
    }

    /// Actual wheel rates, rad/s.
    pub fn wheel_rates(&self) -> [f64; 3] {
        self.motors.rates()
    }

    /// Cumulative wheel angles, rad.
    pub fn wheel_angles(&self) -> [f64; 3] {
        self.wheel_angles
    }

    /// Stops the wheels and the joint dead (the motor watchdog's brake).
    pub fn brake(&mut self) {
        self.motors.stop();
        self.joint.brake();
        self.twist = [0.0; 3];
    }

    /// Resumes an earlier simulator's joint angle (unwrapped) and cumulative rotations, at rest.
    pub fn resume(&mut self, joint_angle: f64, odometer: RotationOdometer) {
        self.joint.set_angle(joint_angle);
        self.odometer = odometer;
    }

    pub fn joint(&self) -> &CameraJoint {
        &self.joint
    }

    pub fn odometer(&self) -> &RotationOdometer {
        &self.odometer
    }

    pub fn radius(&self) -> f64 {
        self.radius
    }

    pub fn kinematics(&self) -> &OmniKinematics {
        &self.kinematics
    }
}

/// `v` rotated by `angle`.
pub(crate) fn rotate(v: DVec2, angle: f64) -> DVec2 {
    DVec2::from_angle(angle).rotate(v)
}
