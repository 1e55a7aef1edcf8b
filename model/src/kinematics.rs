//! Kinematics of the three-omni-wheel base with a camera on its own joint (paper §III-A, eqs. 1–6):
//! the single source of truth that the control node inverts, the plant integrates and evaluation
//! uses for wheel rotation.
//!
//! Frames: the global twist is ẋ_G = [ẋ, ẏ, θ̇] in the world; the body twist is [vx, vy, ω] in the
//! base frame (x forward, y left). Wheel i sits at α_i = i·2π/3 (i = 0, 1, 2) at distance D from the
//! centre; its rate is positive when it drives its rim along the +tangent (−sin α_i, cos α_i).
//! The camera turns relative to the base at γ̇, so its world heading ψ_c = θ + γ turns at θ̇ + γ̇.
//!
//! All matrices are fixed-size nalgebra types, so results are bit-identical on every CPU (dynamic
//! products above 5×5 would dispatch to run-time-selected SIMD kernels).

use std::f64::consts::PI;

use nalgebra::{Matrix3, Matrix4, Vector3, Vector4};

use crate::config::robot::RobotConfig;

/// Geometry of the base and camera joint.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct OmniKinematics {
    /// Wheel radius r, m.
    wheel_radius: f64,
    /// Centre-to-wheel distance D, m.
    base_radius: f64,
    /// S_L (eq. 2) scaled by G (1/r): body twist → wheel rates.
    body_to_wheels: Matrix3<f64>,
    /// Its inverse: wheel rates → body twist (forward kinematics, wheel odometry).
    wheels_to_body: Matrix3<f64>,
}

/// Set-points of the four motors: three wheel rates and the camera joint's rate relative to the
/// base, rad/s (what `cmd/motors` carries).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorRates {
    pub wheels: [f64; 3],
    pub joint: f64,
}

impl OmniKinematics {
    /// Geometry with wheel radius r and centre-to-wheel distance D (both > 0, finite).
    pub fn new(wheel_radius: f64, base_radius: f64) -> Self {
        let s_l = Self::s_l(base_radius);
        let body_to_wheels = Self::g(wheel_radius) * s_l;
        // S_L of three wheels 120° apart has determinant 3√3/2·D ≠ 0 for every D > 0; the inverse
        // is written out rather than computed numerically.
        let d3 = 3.0 * base_radius;
        let (s, c): ([f64; 3], [f64; 3]) = {
            let a = wheel_angles();
            (a.map(f64::sin), a.map(f64::cos))
        };
        let s_l_inv = Matrix3::new(
            -2.0 * s[0] / 3.0,
            -2.0 * s[1] / 3.0,
            -2.0 * s[2] / 3.0,
            2.0 * c[0] / 3.0,
            2.0 * c[1] / 3.0,
            2.0 * c[2] / 3.0,
            1.0 / d3,
            1.0 / d3,
            1.0 / d3,
        );
        let wheels_to_body = s_l_inv * Matrix3::from_diagonal_element(wheel_radius);
        OmniKinematics {
            wheel_radius,
            base_radius,
            body_to_wheels,
            wheels_to_body,
        }
    }

    /// The robot section's geometry.
    pub fn from_config(robot: &RobotConfig) -> Self {
        Self::new(robot.wheel_radius, robot.base_radius)
    }

    /// Wheel radius r, m.
    pub fn wheel_radius(&self) -> f64 {
        self.wheel_radius
    }

    /// Centre-to-wheel distance D, m.
    pub fn base_radius(&self) -> f64 {
        self.base_radius
    }

    /// T_R (eq. 1): rotates a global twist into the base frame.
    pub fn t_r(theta: f64) -> Matrix3<f64> {
        let (s, c) = theta.sin_cos();
        Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// S_L (eq. 2): body twist → wheel rim speeds.
    pub fn s_l(base_radius: f64) -> Matrix3<f64> {
        let a = wheel_angles();
        Matrix3::new(
            -a[0].sin(),
            a[0].cos(),
            base_radius,
            -a[1].sin(),
            a[1].cos(),
            base_radius,
            -a[2].sin(),
            a[2].cos(),
            base_radius,
        )
    }

    /// G: the diagonal of 1/r, rim speed → wheel rate.
    pub fn g(wheel_radius: f64) -> Matrix3<f64> {
        Matrix3::from_diagonal_element(1.0 / wheel_radius)
    }

    /// T'_R (eq. 4): T_R extended with the camera; the last row adds the base's rotation to the
    /// camera's, giving the camera's world yaw rate.
    pub fn t_r_extended(theta: f64) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&Self::t_r(theta));
        m[(3, 2)] = 1.0;
        m[(3, 3)] = 1.0;
        m
    }

    /// S'_L (eq. 5): S_L extended with a unit entry for the camera, which does not move the base.
    pub fn s_l_extended(base_radius: f64) -> Matrix4<f64> {
        let mut m = Matrix4::zeros();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Self::s_l(base_radius));
        m[(3, 3)] = 1.0;
        m
    }

    /// G' : G with a unit gear ratio for the camera joint (its rate is commanded in rad/s of the
    /// joint itself).
    pub fn g_extended(wheel_radius: f64) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&Self::g(wheel_radius));
        m
    }

    /// Eq. 3: wheel rates from the global twist at heading θ.
    pub fn wheel_rates_from_global(&self, theta: f64, global_twist: &Vector3<f64>) -> Vector3<f64> {
        self.body_to_wheels * (Self::t_r(theta) * global_twist)
    }

    /// Wheel rates from the body twist [vx, vy, ω].
    pub fn wheel_rates_from_body(&self, body_twist: &Vector3<f64>) -> Vector3<f64> {
        self.body_to_wheels * body_twist
    }

    /// Forward kinematics: the body twist the wheel rates produce (wheel odometry).
    pub fn body_twist_from_wheel_rates(&self, wheel_rates: &Vector3<f64>) -> Vector3<f64> {
        self.wheels_to_body * wheel_rates
    }

    /// Eq. 6: ω' = G'·S'_L·T'_R·ẋ'_G for ẋ'_G = [ẋ, ẏ, θ̇, γ̇]: the three wheel rates and, last,
    /// the camera's world yaw rate θ̇ + γ̇.
    pub fn extended_rates(&self, theta: f64, global_twist: &Vector4<f64>) -> Vector4<f64> {
        Self::g_extended(self.wheel_radius)
            * Self::s_l_extended(self.base_radius)
            * Self::t_r_extended(theta)
            * global_twist
    }

    /// Motor set-points for a body twist and a camera rate relative to the base: the wheels from
    /// eq. 3, the joint at γ̇ (the joint turns relative to the base, so the base's rotation is not
    /// added to it; eq. 6's last row is the camera's resulting world rate).
    pub fn motor_rates(&self, body_twist: &Vector3<f64>, camera_rate: f64) -> MotorRates {
        let w = self.wheel_rates_from_body(body_twist);
        MotorRates {
            wheels: [w.x, w.y, w.z],
            joint: camera_rate,
        }
    }
}

/// Wheel positions α_i = i·2π/3.
pub fn wheel_angles() -> [f64; 3] {
    [0.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0]
}

/// Cumulative |rotation| of each wheel and of the camera joint: the paper's energy metric (wheel
/// rotation per travelled metre) integrates these.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RotationOdometer {
    /// Σ|Δφ_i| per wheel, rad.
    pub wheels: [f64; 3],
    /// Σ|Δγ| of the joint, rad.
    pub joint: f64,
}

impl RotationOdometer {
    /// Adds `dt` seconds at the given rates.
    pub fn accumulate(&mut self, rates: &MotorRates, dt: f64) {
        for (sum, rate) in self.wheels.iter_mut().zip(rates.wheels) {
            *sum += rate.abs() * dt;
        }
        self.joint += rates.joint.abs() * dt;
    }

    /// Total wheel rotation, rad.
    pub fn wheels_total(&self) -> f64 {
        self.wheels.iter().sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.04;
    const D: f64 = 0.17;

    fn close(a: &[f64], b: &[f64], tol: f64) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= tol, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn pure_forward_translation_by_hand() {
        // Rim speed of wheel i is −sin(α_i)·vx: 0, −sin 120°, −sin 240° for vx = 1 m/s.
        let k = OmniKinematics::new(R, D);
        let w = k.wheel_rates_from_body(&Vector3::new(1.0, 0.0, 0.0));
        let s = 3f64.sqrt() / 2.0;
        close(w.as_slice(), &[0.0, -s / R, s / R], 1e-12);
    }

    #[test]
    fn pure_lateral_translation_by_hand() {
        let k = OmniKinematics::new(R, D);
        let w = k.wheel_rates_from_body(&Vector3::new(0.0, 0.5, 0.0));
        close(w.as_slice(), &[0.5 / R, -0.25 / R, -0.25 / R], 1e-12);
    }

    #[test]
    fn pure_rotation_by_hand() {
        // Every rim moves at D·ω.
        let k = OmniKinematics::new(R, D);
        let w = k.wheel_rates_from_body(&Vector3::new(0.0, 0.0, 2.0));
        close(w.as_slice(), &[2.0 * D / R; 3], 1e-12);
    }

    #[test]
    fn camera_only_turn_moves_no_wheel() {
        let k = OmniKinematics::new(R, D);
        let m = k.motor_rates(&Vector3::zeros(), 0.7);
        assert_eq!(m.wheels, [0.0; 3]);
        assert_eq!(m.joint, 0.7);
        let e = k.extended_rates(1.3, &Vector4::new(0.0, 0.0, 0.0, 0.7));
        close(e.as_slice(), &[0.0, 0.0, 0.0, 0.7], 1e-12);
    }

    #[test]
    fn extended_map_adds_base_rotation_to_the_camera() {
        let k = OmniKinematics::new(R, D);
        let e = k.extended_rates(0.0, &Vector4::new(0.0, 0.0, 0.5, -0.2));
        close(
            e.as_slice(),
            &[0.5 * D / R, 0.5 * D / R, 0.5 * D / R, 0.3],
            1e-12,
        );
    }

    #[test]
    fn global_twist_is_rotated_into_the_body_frame() {
        // Facing +y (θ = π/2), moving along world +y is driving forward.
        let k = OmniKinematics::new(R, D);
        let from_global = k.wheel_rates_from_global(PI / 2.0, &Vector3::new(0.0, 1.0, 0.0));
        let from_body = k.wheel_rates_from_body(&Vector3::new(1.0, 0.0, 0.0));
        close(from_global.as_slice(), from_body.as_slice(), 1e-12);
        let ext = k.extended_rates(PI / 2.0, &Vector4::new(0.0, 1.0, 0.0, 0.0));
        close(&ext.as_slice()[..3], from_body.as_slice(), 1e-12);
    }

    #[test]
    fn forward_after_inverse_is_identity() {
        let k = OmniKinematics::new(R, D);
        for (i, twist) in [
            Vector3::new(0.3, -0.2, 0.9),
            Vector3::new(-1.0, 1.0, -1.0),
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1e-3, 5.0, 1e2),
        ]
        .iter()
        .enumerate()
        {
            let back = k.body_twist_from_wheel_rates(&k.wheel_rates_from_body(twist));
            let scale = twist.amax().max(1.0);
            close(back.as_slice(), twist.as_slice(), 1e-12 * scale);
            // And the other way round.
            let w = Vector3::new(1.0 + i as f64, -2.0, 0.5);
            let w2 = k.wheel_rates_from_body(&k.body_twist_from_wheel_rates(&w));
            close(w2.as_slice(), w.as_slice(), 1e-12);
        }
    }

    #[test]
    fn explicit_inverse_matches_a_numerical_one() {
        let k = OmniKinematics::new(R, D);
        let numeric = (OmniKinematics::g(R) * OmniKinematics::s_l(D))
            .try_inverse()
            .unwrap();
        close(k.wheels_to_body.as_slice(), numeric.as_slice(), 1e-12);
    }

    #[test]
    fn odometer_sums_absolute_rotation() {
        let mut o = RotationOdometer::default();
        o.accumulate(
            &MotorRates {
                wheels: [1.0, -2.0, 0.0],
                joint: -0.5,
            },
            0.1,
        );
        o.accumulate(
            &MotorRates {
                wheels: [-1.0, 2.0, 0.0],
                joint: 0.5,
            },
            0.1,
        );
        close(&o.wheels, &[0.2, 0.4, 0.0], 1e-15);
        close(&[o.joint, o.wheels_total()], &[0.1, 0.6], 1e-15);
    }
}
