//! The camera pan joint: the reference's plugin PID (p 0.9, i 7, d 0, output clamped to ±1 rad/s;
//! reference §4.2), with a start-up delay.
//!
//! As in the plugin, the PID runs at every physics update with its fixed integration step
//! (`robot.camera_joint.pid_period`, the plugin's dt = 0.01 s), its output is the joint's rate,
//! set directly, and a zero command stops the joint at once. The plugin's feedback is the camera
//! EKF's rate; the simulator has no estimator in its loop, so the feedback is the joint's own rate,
//! which the output itself sets: the loop is solved in closed form,
//! u = (kp·c + ki·I + (kd/dt)(c − e₋)) / (1 + kp + kd/dt), which approaches the command c with a
//! time constant of (1 + kp)/(ki·dt) physics steps (27 ms with the reference's gains). Commands are
//! clamped to the output limit, as the plugin clamps them.
//!
//! Start-up delay: whenever the joint is at rest (zero command) and a non-zero command arrives,
//! it waits `start_delay` s before turning. Deviation from the plugin: its integral survives a
//! stop, so the next start would jump; here a zero command clears it.

use model::config::robot::CameraJoint as JointConfig;

/// The camera joint's controller and state.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraJoint {
    kp: f64,
    ki: f64,
    kd: f64,
    limit: f64,
    pid_dt: f64,
    start_delay: f64,
    /// Joint angle relative to the base, rad, unwrapped.
    angle: f64,
    /// Joint rate, rad/s.
    rate: f64,
    integral: f64,
    previous_error: f64,
    /// Time spent waiting since a non-zero command came while at rest, s; `None` at rest.
    waiting: Option<f64>,
}

impl CameraJoint {
    pub fn new(config: &JointConfig) -> Self {
        Self {
            kp: config.pid.kp,
            ki: config.pid.ki,
            kd: config.pid.kd,
            limit: config.pid.output_limit,
            pid_dt: config.pid_period,
            start_delay: config.start_delay,
            angle: 0.0,
            rate: 0.0,
            integral: 0.0,
            previous_error: 0.0,
            waiting: None,
        }
    }

    /// Joint angle relative to the base, rad, unwrapped (cumulative).
    pub fn angle(&self) -> f64 {
        self.angle
    }

    /// Stops the joint dead where it is.
    pub fn brake(&mut self) {
        self.rate = 0.0;
        self.integral = 0.0;
        self.previous_error = 0.0;
        self.waiting = None;
    }

    /// Puts the joint at rest at `angle` (unwrapped), as a resumed simulator starts.
    pub fn set_angle(&mut self, angle: f64) {
        self.angle = angle;
    }

    /// Joint rate relative to the base, rad/s.
    pub fn rate(&self) -> f64 {
        self.rate
    }

    /// Advances `dt` s tracking the commanded joint rate `command` (rad/s).
    pub fn step(&mut self, command: f64, dt: f64) {
        let c = command.clamp(-self.limit, self.limit);
        if c == 0.0 {
            self.rate = 0.0;
            self.integral = 0.0;
            self.previous_error = 0.0;
            self.waiting = None;
            return;
        }
        let waited = self.waiting.get_or_insert(0.0);
        if *waited < self.start_delay {
            *waited += dt;
            self.rate = 0.0;
            return;
        }
        let d = self.kd / self.pid_dt;
        // Closed-form output with the feedback equal to the output itself; the integral then
        // takes this step's error (and is held while the output saturates).
        let u = ((self.kp + d) * c + self.ki * self.integral - d * self.previous_error)
            / (1.0 + self.kp + d);
        let clamped = u.clamp(-self.limit, self.limit);
        let error = c - clamped;
        if clamped == u {
            self.integral += error * self.pid_dt;
        }
        self.previous_error = error;
        self.rate = clamped;
        self.angle += clamped * dt;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::config::Config;

    #[test]
    fn the_joint_follows_a_step_with_the_plugins_time_constant() {
        let config = Config::default().robot.camera_joint;
        let mut joint = CameraJoint::new(&config);
        let mut rates = Vec::new();
        for _ in 0..300 {
            joint.step(0.5, 1e-3);
            rates.push(joint.rate());
        }
        // First output kp/(1 + kp) of the command, then exponential, never overshooting.
        assert!((rates[0] - 0.5 * 0.9 / 1.9).abs() < 1e-12);
        assert!(
            rates
                .windows(2)
                .all(|w| w[1] >= w[0] && w[1] <= 0.5 + 1e-12)
        );
        let tau: f64 = (1.0 + 0.9) / (7.0 * 0.01);
        let expected = 0.5 - 0.5 / 1.9 * (1.0 - 0.07 / 1.9f64).powf(27.0);
        assert!(
            (rates[27] - expected).abs() < 1e-9,
            "{} vs {expected}",
            rates[27]
        );
        assert!((tau - 27.14).abs() < 0.01);
        assert!((rates[299] - 0.5).abs() < 1e-4);
        // A zero command stops it at once; the angle is the integral of the rate.
        let angle = joint.angle();
        joint.step(0.0, 1e-3);
        assert_eq!(joint.rate(), 0.0);
        assert_eq!(joint.angle(), angle);
        assert!((angle - rates.iter().sum::<f64>() * 1e-3).abs() < 1e-12);
    }

    #[test]
    fn commands_are_clamped_and_the_start_is_delayed() {
        let mut config = Config::default().robot.camera_joint;
        config.start_delay = 0.05;
        let mut joint = CameraJoint::new(&config);
        for k in 0..50 {
            joint.step(3.0, 1e-3);
            assert_eq!(joint.rate(), 0.0, "step {k}");
        }
        for _ in 0..500 {
            joint.step(3.0, 1e-3);
        }
        assert!((joint.rate() - 1.0).abs() < 1e-6, "{}", joint.rate());
        // Stopping and starting again waits again.
        joint.step(0.0, 1e-3);
        joint.step(-0.2, 1e-3);
        assert_eq!(joint.rate(), 0.0);
    }
}
