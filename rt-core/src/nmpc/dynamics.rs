//! The NMPC's prediction model: the kinematics f(x, u) of the omni base with its camera joint, and
//! one RK4 step with its exact forward sensitivities (A, B) for multiple shooting.
//!
//! State x = [p_x, p_y, θ, ψ_c] (world position, robot yaw, camera world yaw ψ_c = θ + γ), control
//! u = [v_x, v_y, ω_r, ω_c] (body velocities, robot yaw rate, joint rate relative to the base):
//!
//! ṗ_x = v_x cos θ − v_y sin θ,  ṗ_y = v_x sin θ + v_y cos θ,  θ̇ = ω_r,  ψ̇_c = ω_r + ω_c
//!
//! (reference §2.1; paper eqs. 1–6). Fixed-size matrices only, so results are bit-identical on
//! every CPU (DESIGN §2).

use nalgebra::{Matrix4, Vector4};

/// Number of states.
pub const NX: usize = 4;
/// Number of controls.
pub const NU: usize = 4;

/// A state or control as a column vector.
pub type Vec4 = Vector4<f64>;
/// A 4 × 4 block (∂x⁺/∂x or ∂x⁺/∂u).
pub type Mat4 = Matrix4<f64>;

/// The entries (row, column) of A = ∂Φ/∂x that can be nonzero: f depends on the state only
/// through θ, so A is the identity plus the θ column of the position rows — exactly, in RK4 too.
pub const A_ENTRIES: [(usize, usize); 6] = [(0, 0), (0, 2), (1, 1), (1, 2), (2, 2), (3, 3)];

/// The entries of B = ∂Φ/∂u that can be nonzero: the position moves with v_x, v_y and (through θ
/// within the step) ω_r; θ with ω_r; ψ_c with ω_r and ω_c.
pub const B_ENTRIES: [(usize, usize); 9] = [
    (0, 0),
    (0, 1),
    (0, 2),
    (1, 0),
    (1, 1),
    (1, 2),
    (2, 2),
    (3, 2),
    (3, 3),
];

/// One shooting interval: the end state and its sensitivities to the start state and control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// x⁺ = Φ(x, u).
    pub x_next: Vec4,
    /// A = ∂Φ/∂x.
    pub a: Mat4,
    /// B = ∂Φ/∂u.
    pub b: Mat4,
}

/// ẋ = f(x, u).
pub fn f(x: &Vec4, u: &Vec4) -> Vec4 {
    let (s, c) = x[2].sin_cos();
    Vec4::new(u[0] * c - u[1] * s, u[0] * s + u[1] * c, u[2], u[2] + u[3])
}

/// ∂f/∂x and ∂f/∂u at (x, u). Only θ enters f, through the body-to-world rotation.
fn jacobians(x: &Vec4, u: &Vec4) -> (Mat4, Mat4) {
    let (s, c) = x[2].sin_cos();
    let mut fx = Mat4::zeros();
    fx[(0, 2)] = -u[0] * s - u[1] * c;
    fx[(1, 2)] = u[0] * c - u[1] * s;
    #[rustfmt::skip]
    let fu = Mat4::new(
        c,  -s,  0.0, 0.0,
        s,   c,  0.0, 0.0,
        0.0, 0.0, 1.0, 0.0,
        0.0, 0.0, 1.0, 1.0,
    );
    (fx, fu)
}

/// One classical RK4 step of length `h` without sensitivities (the plan's tail extension).
pub fn rk4(x: &Vec4, u: &Vec4, h: f64) -> Vec4 {
    let k1 = f(x, u);
    let k2 = f(&(x + k1 * (0.5 * h)), u);
    let k3 = f(&(x + k2 * (0.5 * h)), u);
    let k4 = f(&(x + k3 * h), u);
    x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// One RK4 step of length `h` with its forward sensitivities, propagated through the four stages
/// exactly as the integrator computes them (acados' ERK does the same): with the stage points
/// x_i = x + a_i·h·k_{i−1}, ∂k_i/∂x = f_x(x_i)(I + a_i h ∂k_{i−1}/∂x) and
/// ∂k_i/∂u = f_x(x_i) a_i h ∂k_{i−1}/∂u + f_u(x_i). So A and B are the derivatives of the discrete
/// map the QP is built on, not of the continuous flow.
pub fn rk4_step(x: &Vec4, u: &Vec4, h: f64) -> Step {
    let eye = Mat4::identity();

    let k1 = f(x, u);
    let (fx1, fu1) = jacobians(x, u);
    let (kx1, ku1) = (fx1, fu1);

    let x2 = x + k1 * (0.5 * h);
    let k2 = f(&x2, u);
    let (fx2, fu2) = jacobians(&x2, u);
    let kx2 = fx2 * (eye + kx1 * (0.5 * h));
    let ku2 = fx2 * (ku1 * (0.5 * h)) + fu2;

    let x3 = x + k2 * (0.5 * h);
    let k3 = f(&x3, u);
    let (fx3, fu3) = jacobians(&x3, u);
    let kx3 = fx3 * (eye + kx2 * (0.5 * h));
    let ku3 = fx3 * (ku2 * (0.5 * h)) + fu3;

    let x4 = x + k3 * h;
    let k4 = f(&x4, u);
    let (fx4, fu4) = jacobians(&x4, u);
    let kx4 = fx4 * (eye + kx3 * h);
    let ku4 = fx4 * (ku3 * h) + fu4;

    let w = h / 6.0;
    Step {
        x_next: x + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * w,
        a: eye + (kx1 + kx2 * 2.0 + kx3 * 2.0 + kx4) * w,
        b: (ku1 + ku2 * 2.0 + ku3 * 2.0 + ku4) * w,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_without_sensitivities_matches_the_full_step() {
        let x = Vec4::new(0.3, -1.2, 2.9, -7.0);
        let u = Vec4::new(0.7, -0.4, 0.9, -0.3);
        assert_eq!(rk4(&x, &u, 0.1), rk4_step(&x, &u, 0.1).x_next);
    }

    #[test]
    fn sensitivities_vanish_outside_the_declared_entries() {
        // Deterministic spread of states and controls, including θ = 0 where sin θ = 0.
        for s in 0..50 {
            let t = s as f64;
            let x = Vec4::new(t.sin() * 3.0, t.cos(), 0.37 * t - 9.0, -0.2 * t);
            let u = Vec4::new(
                (1.3 * t).cos(),
                (0.7 * t).sin(),
                (2.1 * t).sin(),
                (0.3 * t).cos(),
            );
            let step = rk4_step(&x, &u, 0.1);
            for r in 0..NX {
                for c in 0..NX {
                    if !A_ENTRIES.contains(&(r, c)) {
                        assert_eq!(step.a[(r, c)], 0.0, "A[{r}][{c}]");
                    }
                    if !B_ENTRIES.contains(&(r, c)) {
                        assert_eq!(step.b[(r, c)], 0.0, "B[{r}][{c}]");
                    }
                }
            }
        }
    }

    #[test]
    fn straight_line_and_pure_rotation_are_exact() {
        let x = Vec4::new(1.0, 2.0, 0.0, 0.5);
        let s = rk4_step(&x, &Vec4::new(0.5, 0.0, 0.0, 0.0), 0.1);
        assert!((s.x_next - Vec4::new(1.05, 2.0, 0.0, 0.5)).norm() < 1e-15);
        let s = rk4_step(&x, &Vec4::new(0.0, 0.0, 0.4, -0.1), 0.1);
        assert!((s.x_next - Vec4::new(1.0, 2.0, 0.04, 0.53)).norm() < 1e-15);
    }

    #[test]
    fn constant_twist_follows_the_circular_arc() {
        // v = 1 m/s forward at ω = 1 rad/s: a circle of radius 1; RK4's error is O(h⁵).
        let x = Vec4::zeros();
        let u = Vec4::new(1.0, 0.0, 1.0, 0.0);
        let s = rk4_step(&x, &u, 0.1);
        let exact = Vec4::new(0.1f64.sin(), 1.0 - 0.1f64.cos(), 0.1, 0.1);
        assert!((s.x_next - exact).norm() < 1e-7);
    }
}
