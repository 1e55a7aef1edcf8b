//! The wheel motors: the reference's velocity PID on each wheel's rate (P 4, I 0.1, D 0, effort
//! clamped to ±10; reference §6), driving an effective inertia (`robot.wheel_inertia`).
//!
//! Each step the PID turns the rate error into an effort τ, and the wheel accelerates at τ / J
//! (explicit Euler at 1 ms; `SimNode::new` requires J > kp·1 ms, so the rate approaches its
//! set-point without overshoot from the proportional term). The integral is held while the effort
//! saturates, so it cannot wind up. The wheels are decoupled: the base's mass is folded into J.
//! Like the reference's three independent joint controllers, they keep the commanded twist's
//! direction only while no effort saturates: a step command that saturates the wheels unequally
//! bends the path for a few tens of milliseconds (a 0.4 m/s sideways step drifts a few mm);
//! commands that ramp over ~0.1 s or more, as the NMPC's do, stay below the clamp.

use model::config::robot::Pid;

/// The three wheel motors.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelMotors {
    kp: f64,
    ki: f64,
    kd: f64,
    limit: f64,
    inertia: f64,
    /// Wheel rates, rad/s.
    rates: [f64; 3],
    integral: [f64; 3],
    previous_error: [f64; 3],
}

impl WheelMotors {
    pub fn new(pid: &Pid, inertia: f64) -> Self {
        Self {
            kp: pid.kp,
            ki: pid.ki,
            kd: pid.kd,
            limit: pid.output_limit,
            inertia,
            rates: [0.0; 3],
            integral: [0.0; 3],
            previous_error: [0.0; 3],
        }
    }

    /// Current wheel rates, rad/s.
    pub fn rates(&self) -> [f64; 3] {
        self.rates
    }

    /// The rates after `dt` s of tracking `setpoints` (rad/s), without committing them.
    pub fn propose(&self, setpoints: [f64; 3], dt: f64) -> MotorStep {
        let mut next = MotorStep {
            rates: self.rates,
            integral: self.integral,
            error: [0.0; 3],
        };
        for (i, setpoint) in setpoints.into_iter().enumerate() {
            let error = setpoint - self.rates[i];
            let integral = self.integral[i] + error * dt;
            let derivative = (error - self.previous_error[i]) / dt;
            let unclamped = self.kp * error + self.ki * integral + self.kd * derivative;
            let effort = unclamped.clamp(-self.limit, self.limit);
            if effort == unclamped {
                next.integral[i] = integral;
            }
            next.rates[i] = self.rates[i] + effort / self.inertia * dt;
            next.error[i] = error;
        }
        next
    }

    /// Takes a proposed step.
    pub fn commit(&mut self, step: &MotorStep) {
        self.rates = step.rates;
        self.integral = step.integral;
        self.previous_error = step.error;
    }

    /// The wheels are stopped dead (the base hit something): rates and controller state to zero.
    pub fn stop(&mut self) {
        self.rates = [0.0; 3];
        self.integral = [0.0; 3];
        self.previous_error = [0.0; 3];
    }
}

/// The motors' state after one proposed step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorStep {
    pub rates: [f64; 3],
    integral: [f64; 3],
    error: [f64; 3],
}

#[cfg(test)]
mod tests {
    use super::*;

    fn motors() -> WheelMotors {
        let pid = Pid {
            kp: 4.0,
            ki: 0.1,
            kd: 0.0,
            output_limit: 10.0,
        };
        WheelMotors::new(&pid, 0.02)
    }

    #[test]
    fn a_wheel_reaches_its_setpoint_without_overshoot() {
        let mut m = motors();
        let mut peak: f64 = 0.0;
        for _ in 0..200 {
            let step = m.propose([10.0, -5.0, 0.0], 1e-3);
            m.commit(&step);
            peak = peak.max(m.rates()[0]);
        }
        assert!((m.rates()[0] - 10.0).abs() < 1e-3, "{:?}", m.rates());
        assert!((m.rates()[1] + 5.0).abs() < 1e-3);
        // Only the slow integral term can carry it past, by a hair.
        assert!(peak <= 10.0 + 1e-3, "{peak}");
        // Saturated at first: 10 / 0.02 = 500 rad/s² for the first steps.
        let mut m = motors();
        let step = m.propose([10.0, 0.0, 0.0], 1e-3);
        m.commit(&step);
        assert!((m.rates()[0] - 0.5).abs() < 1e-12);
    }
}
