//! The robot EKF's motion model: robot_localization's omnidirectional 2-D model on the state
//! [x, y, θ, vx, vy, ω, ax, ay], its analytic Jacobian and its (dynamic) process noise.
//!
//! Pose is in the odometry frame, velocities and accelerations in the body frame. Over Δt:
//! position += R(θ)·v·Δt + ½R(θ)·a·Δt², θ += ω·Δt, v += a·Δt, with ω and a constant. With
//! rotating-frame coupling on, v += (a − ω×v)·Δt instead: a is then the specific force an IMU on
//! the base measures (the world acceleration seen in the body frame), for which the position
//! formula above is already the exact second-order step, and a base driving a circle at constant
//! speed has a = ω×v ≠ 0 with a constant body velocity.

use model::config::estimation::RobotEkf as RobotEkfConfig;
use nalgebra::{SMatrix, SVector};

use super::ekf::ProcessModel;
use super::fusion::{Gaussian, symmetric};
use model::angle::wrap;

/// State dimension.
pub const N: usize = 8;
pub const X: usize = 0;
pub const Y: usize = 1;
pub const YAW: usize = 2;
pub const VX: usize = 3;
pub const VY: usize = 4;
pub const VYAW: usize = 5;
pub const AX: usize = 6;
pub const AY: usize = 7;
/// The only angle in the state.
pub const ANGLES: [bool; N] = [false, false, true, false, false, false, false, false];

pub type State = SVector<f64, N>;
pub type Jacobian = SMatrix<f64, N, N>;

/// The motion model with its process noise.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotMotion {
    /// Diagonal of Q, squared state units per second (negative or non-finite values become 0).
    q: [f64; N],
    /// Scale Q's pose block by ‖(vx, vy, ω)‖² (robot_localization's dynamic process noise).
    dynamic_noise: bool,
    /// v̇ = a − ω×v instead of v̇ = a.
    rotating_frame: bool,
}

impl RobotMotion {
    pub fn new(q: [f64; N], dynamic_noise: bool, rotating_frame: bool) -> Self {
        Self {
            q: q.map(|v| if v.is_finite() { v.max(0.0) } else { 0.0 }),
            dynamic_noise,
            rotating_frame,
        }
    }

    pub fn from_config(cfg: &RobotEkfConfig) -> Self {
        let q = &cfg.process_noise;
        Self::new(
            [q.x, q.y, q.yaw, q.vx, q.vy, q.vyaw, q.ax, q.ay],
            cfg.dynamic_process_noise,
            cfg.rotating_frame_coupling,
        )
    }

    /// f(x, Δt); θ wrapped.
    pub fn transition(&self, x: &State, dt: f64) -> State {
        let (s, c) = x[YAW].sin_cos();
        let (vx, vy, w, ax, ay) = (x[VX], x[VY], x[VYAW], x[AX], x[AY]);
        let half_dt2 = 0.5 * dt * dt;
        let mut out = *x;
        out[X] += (c * vx - s * vy) * dt + (c * ax - s * ay) * half_dt2;
        out[Y] += (s * vx + c * vy) * dt + (s * ax + c * ay) * half_dt2;
        out[YAW] = wrap(x[YAW] + w * dt);
        let (dvx, dvy) = if self.rotating_frame {
            (ax + w * vy, ay - w * vx)
        } else {
            (ax, ay)
        };
        out[VX] += dvx * dt;
        out[VY] += dvy * dt;
        out
    }

    /// ∂f/∂x at (x, Δt).
    pub fn jacobian(&self, x: &State, dt: f64) -> Jacobian {
        let (s, c) = x[YAW].sin_cos();
        let (vx, vy, w, ax, ay) = (x[VX], x[VY], x[VYAW], x[AX], x[AY]);
        let half_dt2 = 0.5 * dt * dt;
        let mut f = Jacobian::identity();
        f[(X, YAW)] = (-s * vx - c * vy) * dt + (-s * ax - c * ay) * half_dt2;
        f[(X, VX)] = c * dt;
        f[(X, VY)] = -s * dt;
        f[(X, AX)] = c * half_dt2;
        f[(X, AY)] = -s * half_dt2;
        f[(Y, YAW)] = (c * vx - s * vy) * dt + (c * ax - s * ay) * half_dt2;
        f[(Y, VX)] = s * dt;
        f[(Y, VY)] = c * dt;
        f[(Y, AX)] = s * half_dt2;
        f[(Y, AY)] = c * half_dt2;
        f[(YAW, VYAW)] = dt;
        f[(VX, AX)] = dt;
        f[(VY, AY)] = dt;
        if self.rotating_frame {
            f[(VX, VY)] = w * dt;
            f[(VX, VYAW)] = vy * dt;
            f[(VY, VX)] = -w * dt;
            f[(VY, VYAW)] = -vx * dt;
        }
        f
    }

    /// Δt·Q at state x: the pose block scaled by ‖(vx, vy, ω)‖² when dynamic noise is on, so
    /// that a robot at rest gains no pose uncertainty (robot_localization scales by the same
    /// squared norm, there of the 6-D twist).
    pub fn noise(&self, x: &State, dt: f64) -> Jacobian {
        let scale = if self.dynamic_noise {
            x[VX] * x[VX] + x[VY] * x[VY] + x[VYAW] * x[VYAW]
        } else {
            1.0
        };
        let mut q = Jacobian::zeros();
        for (i, &v) in self.q.iter().enumerate() {
            let pose = i <= YAW;
            q[(i, i)] = v * dt * if pose { scale } else { 1.0 };
        }
        q
    }
}

impl ProcessModel<N> for RobotMotion {
    fn predict(&self, estimate: &Gaussian<N>, dt: f64) -> Gaussian<N> {
        let f = self.jacobian(&estimate.mean, dt);
        Gaussian {
            mean: self.transition(&estimate.mean, dt),
            cov: symmetric(&(f * estimate.cov * f.transpose() + self.noise(&estimate.mean, dt))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state() -> State {
        State::from_column_slice(&[1.0, -2.0, 2.9, 0.7, -0.3, 0.6, 0.4, -0.25])
    }

    #[test]
    fn jacobian_matches_central_finite_differences() {
        for rotating_frame in [false, true] {
            let model = RobotMotion::new([0.0; N], true, rotating_frame);
            for dt in [0.01, 0.3] {
                let x = state();
                let analytic = model.jacobian(&x, dt);
                let h = 1e-6;
                for j in 0..N {
                    let mut plus = x;
                    let mut minus = x;
                    plus[j] += h;
                    minus[j] -= h;
                    let (fp, fm) = (model.transition(&plus, dt), model.transition(&minus, dt));
                    for i in 0..N {
                        // θ may wrap between the two evaluations.
                        let diff = if i == YAW {
                            wrap(fp[i] - fm[i])
                        } else {
                            fp[i] - fm[i]
                        };
                        let numeric = diff / (2.0 * h);
                        assert!(
                            (numeric - analytic[(i, j)]).abs() < 1e-7,
                            "∂f{i}/∂x{j} (dt {dt}, rotating {rotating_frame}): \
                             {numeric} vs {}",
                            analytic[(i, j)]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn moves_along_the_heading_and_wraps_yaw() {
        let model = RobotMotion::new([0.0; N], false, false);
        let mut x = State::zeros();
        x[YAW] = std::f64::consts::FRAC_PI_2;
        x[VX] = 2.0;
        x[AX] = 1.0;
        let y = model.transition(&x, 0.5);
        // Facing +y: 2·0.5 + ½·1·0.25 along y.
        assert!(y[X].abs() < 1e-12 && (y[Y] - 1.125).abs() < 1e-12, "{y}");
        assert!((y[VX] - 2.5).abs() < 1e-12);
        x[YAW] = 3.1;
        x[VYAW] = 1.0;
        let y = model.transition(&x, 0.1);
        assert!((y[YAW] - (3.2 - std::f64::consts::TAU)).abs() < 1e-12);
    }

    #[test]
    fn circling_at_constant_speed_keeps_the_body_velocity_with_coupling() {
        // Driving forward at 0.5 m/s while turning at 0.5 rad/s, the IMU reads a = ω×v = (0, ωv).
        let coupled = RobotMotion::new([0.0; N], false, true);
        let plain = RobotMotion::new([0.0; N], false, false);
        let mut x = State::zeros();
        x[VX] = 0.5;
        x[VYAW] = 0.5;
        x[AY] = 0.25;
        let (mut a, mut b) = (x, x);
        for _ in 0..100 {
            a = coupled.transition(&a, 0.01);
            b = plain.transition(&b, 0.01);
        }
        // After 1 s the coupled model keeps vy ≈ 0 (first-order error only); the plain one has
        // turned the centripetal reading into 0.25 m/s of sideways speed.
        assert!(a[VY].abs() < 0.01, "{}", a[VY]);
        assert!((b[VY] - 0.25).abs() < 1e-9, "{}", b[VY]);
    }

    #[test]
    fn dynamic_noise_vanishes_at_rest_and_scales_with_speed_squared() {
        let q = [0.002, 0.002, 0.005, 0.005, 0.005, 0.005, 0.001, 0.001];
        let model = RobotMotion::new(q, true, true);
        let rest = model.noise(&State::zeros(), 0.1);
        assert_eq!(
            (rest[(X, X)], rest[(Y, Y)], rest[(YAW, YAW)]),
            (0.0, 0.0, 0.0)
        );
        assert!((rest[(VX, VX)] - 0.0005).abs() < 1e-15);
        let mut moving = State::zeros();
        moving[VX] = 0.6;
        moving[VYAW] = 0.8;
        let n = model.noise(&moving, 0.1);
        assert!((n[(X, X)] - 0.002 * 0.1 * 1.0).abs() < 1e-15);
        assert!((n[(YAW, YAW)] - 0.005 * 0.1 * 1.0).abs() < 1e-15);
        let fixed = RobotMotion::new(q, false, true).noise(&State::zeros(), 0.1);
        assert!((fixed[(X, X)] - 0.0002).abs() < 1e-15);
    }
}
