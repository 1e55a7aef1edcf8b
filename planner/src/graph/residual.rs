//! The SE(2) between-residual of an edge and its analytic Jacobians.

use model::angle::wrap;
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

use super::pose::Pose2;

/// The error of measurement `z` for nodes at `xi` (from) and `xj` (to), in the measurement's frame:
/// `e = (z⁻¹ ⊕ (xi⁻¹ ⊕ xj))` as (x, y, θ) to first order, with θ wrapped so a closure across ±π is
/// a small error rather than a 2π one.
pub fn residual(xi: &Pose2, xj: &Pose2, z: &Pose2) -> Vector3<f64> {
    let rel_t = rot_t(xi.theta) * Vector2::new(xj.x - xi.x, xj.y - xi.y);
    let et = rot_t(z.theta) * (rel_t - Vector2::new(z.x, z.y));
    Vector3::new(et.x, et.y, wrap(xj.theta - xi.theta - z.theta))
}

/// The residual and its Jacobians with respect to the global (x, y, θ) of `xi` and of `xj`.
pub fn residual_and_jacobians(
    xi: &Pose2,
    xj: &Pose2,
    z: &Pose2,
) -> (Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
    let e = residual(xi, xj, z);
    let rz_t = rot_t(z.theta);
    let ri_t = rot_t(xi.theta);
    let dt = Vector2::new(xj.x - xi.x, xj.y - xi.y);
    let (s, c) = xi.theta.sin_cos();
    // d(Rᵢᵀ)/dθᵢ
    let dri_t = Matrix2::new(-s, c, -c, -s);
    let a = rz_t * ri_t;
    let d_theta_i = rz_t * dri_t * dt;

    let mut ji = Matrix3::zeros();
    ji.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-a));
    ji[(0, 2)] = d_theta_i.x;
    ji[(1, 2)] = d_theta_i.y;
    ji[(2, 2)] = -1.0;

    let mut jj = Matrix3::zeros();
    jj.fixed_view_mut::<2, 2>(0, 0).copy_from(&a);
    jj[(2, 2)] = 1.0;
    (e, ji, jj)
}

/// Rᵀ(θ): map-frame vectors into a frame rotated by θ.
fn rot_t(theta: f64) -> Matrix2<f64> {
    let (s, c) = theta.sin_cos();
    Matrix2::new(c, s, -s, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The analytic Jacobians against central differences, at a pose pair far from identity.
    #[test]
    fn jacobians_match_finite_differences() {
        let xi = Pose2::new(1.3, -0.4, 2.9);
        let xj = Pose2::new(-0.7, 2.2, -2.8);
        let z = Pose2::new(0.5, 1.5, 0.7);
        let (_, ji, jj) = residual_and_jacobians(&xi, &xj, &z);
        let h = 1e-6;
        for k in 0..3 {
            let bump = |p: &Pose2, d: f64| {
                let mut q = *p;
                match k {
                    0 => q.x += d,
                    1 => q.y += d,
                    _ => q.theta += d,
                }
                q
            };
            let ni =
                (residual(&bump(&xi, h), &xj, &z) - residual(&bump(&xi, -h), &xj, &z)) / (2.0 * h);
            let nj =
                (residual(&xi, &bump(&xj, h), &z) - residual(&xi, &bump(&xj, -h), &z)) / (2.0 * h);
            for r in 0..3 {
                assert!((ni[r] - ji[(r, k)]).abs() < 1e-6, "Ji[{r},{k}]");
                assert!((nj[r] - jj[(r, k)]).abs() < 1e-6, "Jj[{r},{k}]");
            }
        }
    }
}
