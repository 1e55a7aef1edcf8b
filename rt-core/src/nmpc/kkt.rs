//! The SQP's stopping measure, after ACADO's `getKKT` (reference §2.2: stop when it is < 0.01).
//!
//! ACADO computes |gᵀΔz| + Σ_i |λ_i · (bound_i − c_i(z̄))| over the QP's active bounds: the
//! predicted cost decrease of the step plus the complementarity of the multipliers with the
//! constraint margins at the linearisation point. On our QP (`Ax + s = b`, b = the margins at z̄):
//!
//! KKT = |qᵀΔz| + Σ_{zero and nonnegative rows} |y_i · b_i| + Σ_{speed cones K} |y_Kᵀ b_K|
//!
//! with q the cost gradient at z̄ (½Σw·r² convention), y Clarabel's multipliers and b the QP's
//! right-hand side. The zero-cone rows add |λ·gap| for the multiple-shooting gaps (ACADO condensed
//! them away); a cone contributes its inner product, which is its complementarity.

use super::layout::Layout;
use super::problem::{COST_SCALE, QpData};

/// The KKT value of the step `dz` with multipliers `y` on the QP `data`, in the NMPC's cost units
/// (the QP's gradient and multipliers are both [`COST_SCALE`] times those).
pub fn kkt_value(layout: &Layout, data: &QpData, dz: &[f64], y: &[f64]) -> f64 {
    let gradient: f64 = data.q.iter().zip(dz).map(|(q, d)| q * d).sum();
    let linear_rows = layout.cone_rows_at();
    let mut complementarity: f64 = y[..linear_rows]
        .iter()
        .zip(&data.b[..linear_rows])
        .map(|(y, b)| (y * b).abs())
        .sum();
    for k in (linear_rows..layout.m()).step_by(3) {
        let inner: f64 = (k..k + 3).map(|r| y[r] * data.b[r]).sum();
        complementarity += inner.abs();
    }
    (gradient.abs() + complementarity) / COST_SCALE
}
