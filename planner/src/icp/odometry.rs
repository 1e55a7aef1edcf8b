//! Turns a converged scan match into the `odom/icp` message for the robot EKF.

use nalgebra::Matrix3;
use publishers::Header;
use publishers::message::Message;
use publishers::msg::localization::IcpOdometry;

use super::align::IcpResult;
use super::se2::Se2;

/// Step of the central differences for the Jacobian of the SE(2) logarithm.
const LOG_JACOBIAN_STEP: f64 = 1e-6;

/// The average body twist over `interval_s` implied by `result`, with its covariance, stamped
/// `stamp_ns`. `None` unless the result converged and the message validates (positive interval,
/// twist within the message bounds): a failed match must not reach the filter.
///
/// The twist is `log(T)/Δt` (constant-twist motion over the interval); its covariance is
/// `J·Σ·Jᵀ/Δt²` with `J` the Jacobian of the logarithm at `T`.
pub fn to_odometry(result: &IcpResult, interval_s: f64, stamp_ns: u64) -> Option<IcpOdometry> {
    if !(result.is_converged() && interval_s.is_finite() && interval_s > 0.0) {
        return None;
    }
    let t = result.transform;
    let log = t.log();
    // Central differences: smooth function, three evaluations a side, deterministic.
    let mut jac = Matrix3::zeros();
    for k in 0..3 {
        let mut plus = [t.x, t.y, t.theta];
        let mut minus = plus;
        plus[k] += LOG_JACOBIAN_STEP;
        minus[k] -= LOG_JACOBIAN_STEP;
        let (lp, lm) = (
            Se2::new(plus[0], plus[1], plus[2]).log(),
            Se2::new(minus[0], minus[1], minus[2]).log(),
        );
        for r in 0..3 {
            jac[(r, k)] = (lp[r] - lm[r]) / (2.0 * LOG_JACOBIAN_STEP);
        }
    }
    let cov = jac * result.covariance * jac.transpose() / (interval_s * interval_s);
    let cov = (cov + cov.transpose()) * 0.5;
    let mut twist_cov = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            twist_cov[r * 3 + c] = cov[(r, c)];
        }
    }
    let msg = IcpOdometry {
        header: Header { stamp_ns, seq: 0 },
        twist: [
            log[0] / interval_s,
            log[1] / interval_s,
            log[2] / interval_s,
        ],
        twist_cov,
        interval: interval_s,
        inlier_ratio: result.inlier_ratio.clamp(0.0, 1.0),
    };
    msg.validate().ok().map(|()| msg)
}
