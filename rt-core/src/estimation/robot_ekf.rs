//! The robot EKF: robot_localization's 2-D filter on [x, y, θ, vx, vy, ω, ax, ay], fusing wheel
//! odometry, ICP odometry, the base IMU, the camera IMU's accelerations and loop-closure fixes.
//!
//! Each input measures fixed state entries (its slots) and fuses those its configured mask
//! selects; it has its own Mahalanobis gate and counters. Measurements may arrive out of order
//! across streams (each stream is in order): see [`super::ekf`] for the policy. In short, newer
//! than the filter's time → predict to the stamp and correct (`Fused`); older but within
//! `max_measurement_lag` → correct at the filter's time without prediction (`Late`); older still
//! → dropped (`TooOld`). The filter's time is the newest stamp fused in order, and
//! [`RobotEkf::estimate_at`] predicts a copy to the control tick without changing the filter.
//!
//! What is observable: the fused inputs measure the twist and accelerations directly; the pose is
//! their integral (dead reckoning) until a loop-closure fix measures x, y. θ is never measured:
//! its uncertainty grows with the integrated yaw-rate error, as in the reference.

use model::config::estimation::RobotEkf as RobotEkfConfig;
use model::config::estimation::{EkfInput as EkfInputConfig, StateField};
use nalgebra::{Matrix2, Matrix3, SMatrix};

use super::ekf::{Filter, Input};
use super::fusion::{EkfCounters, FuseOutcome, Gaussian, Selection, floored_variance};
use super::robot_model::{self as m, RobotMotion};
use model::angle::wrap;

/// The robot EKF's inputs, for per-input counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RobotInput {
    WheelOdometry,
    IcpOdometry,
    ImuBase,
    ImuCamera,
    LocFix,
}

impl RobotInput {
    pub const ALL: [RobotInput; 5] = [
        RobotInput::WheelOdometry,
        RobotInput::IcpOdometry,
        RobotInput::ImuBase,
        RobotInput::ImuCamera,
        RobotInput::LocFix,
    ];
}

/// The robot estimate at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotEstimate {
    /// The instant the estimate holds for, ns.
    pub stamp_ns: u64,
    /// x, y (m) in the odometry frame, θ (rad) wrapped to (−π, π].
    pub pose: [f64; 3],
    /// Covariance of `pose`, row-major 3×3.
    pub pose_cov: [f64; 9],
    /// Body twist vx, vy (m/s), ω (rad/s).
    pub twist: [f64; 3],
    /// Covariance of `twist`, row-major 3×3.
    pub twist_cov: [f64; 9],
    /// Body acceleration ax, ay (m/s²): the specific force with rotating-frame coupling on.
    pub accel: [f64; 2],
    /// Covariance of `accel`, row-major 2×2.
    pub accel_cov: [f64; 4],
}

/// The robot EKF.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotEkf {
    filter: Filter<{ m::N }, RobotMotion>,
    wheel_odom: Input<3>,
    icp_odom: Input<3>,
    imu_base: Input<3>,
    imu_camera: Input<2>,
    loc_fix: Input<2>,
    wheel_odom_variance: f64,
    imu_gyro_variance: f64,
    imu_accel_variance: f64,
}

const TWIST_SLOTS: [StateField; 3] = [StateField::Vx, StateField::Vy, StateField::Vyaw];
const TWIST_INDEX: [usize; 3] = [m::VX, m::VY, m::VYAW];

impl RobotEkf {
    /// A filter at `initial_pose` [x, y, θ] with zero twist and acceleration and covariance
    /// `initial_covariance`·I. The configuration is expected validated (`Config::load` does so);
    /// should it not be, non-finite pose entries start at 0 and variances below
    /// [`MIN_VARIANCE`](super::fusion::MIN_VARIANCE) are raised to it, so that the state is finite whatever it holds.
    pub fn new(cfg: &RobotEkfConfig, initial_pose: [f64; 3]) -> Self {
        let finite_or_zero = |v: f64| if v.is_finite() { v } else { 0.0 };
        let mut mean = m::State::zeros();
        mean[m::X] = finite_or_zero(initial_pose[0]);
        mean[m::Y] = finite_or_zero(initial_pose[1]);
        mean[m::YAW] = wrap(finite_or_zero(initial_pose[2]));
        let initial = Gaussian {
            mean,
            cov: m::Jacobian::identity() * floored_variance(cfg.initial_covariance),
        };
        Self {
            filter: Filter::new(
                initial,
                RobotMotion::from_config(cfg),
                m::ANGLES,
                cfg.max_measurement_lag,
            ),
            wheel_odom: input(TWIST_SLOTS, TWIST_INDEX, &cfg.wheel_odom),
            icp_odom: input(TWIST_SLOTS, TWIST_INDEX, &cfg.icp_odom),
            imu_base: input(
                [StateField::Vyaw, StateField::Ax, StateField::Ay],
                [m::VYAW, m::AX, m::AY],
                &cfg.imu_base,
            ),
            imu_camera: input(
                [StateField::Ax, StateField::Ay],
                [m::AX, m::AY],
                &cfg.imu_camera,
            ),
            loc_fix: input([StateField::X, StateField::Y], [m::X, m::Y], &cfg.loc_fix),
            wheel_odom_variance: floored_variance(cfg.wheel_odom_variance),
            imu_gyro_variance: floored_variance(cfg.imu_gyro_variance),
            imu_accel_variance: floored_variance(cfg.imu_accel_variance),
        }
    }

    /// Wheel odometry: body twist [vx, vy, ω] with variance `wheel_odom_variance` on each.
    pub fn fuse_wheel_odometry(&mut self, stamp_ns: u64, twist: [f64; 3]) -> FuseOutcome {
        let r = Matrix3::from_diagonal_element(self.wheel_odom_variance);
        self.filter.fuse(&mut self.wheel_odom, stamp_ns, &twist, &r)
    }

    /// ICP odometry: body twist [vx, vy, ω] with its row-major 3×3 covariance; the block of the
    /// fused entries is used whole, correlations included.
    pub fn fuse_icp_odometry(
        &mut self,
        stamp_ns: u64,
        twist: [f64; 3],
        cov: &[f64; 9],
    ) -> FuseOutcome {
        let r = Matrix3::from_row_slice(cov);
        self.filter.fuse(&mut self.icp_odom, stamp_ns, &twist, &r)
    }

    /// Base IMU: yaw rate (rad/s) and x/y specific force (m/s²) in the base frame.
    pub fn fuse_imu_base(
        &mut self,
        stamp_ns: u64,
        yaw_rate: f64,
        accel_xy: [f64; 2],
    ) -> FuseOutcome {
        let (g, a) = (self.imu_gyro_variance, self.imu_accel_variance);
        let r = Matrix3::new(g, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, a);
        let z = [yaw_rate, accel_xy[0], accel_xy[1]];
        self.filter.fuse(&mut self.imu_base, stamp_ns, &z, &r)
    }

    /// Camera IMU: x/y specific force, already rotated into the base frame by the caller (its
    /// yaw rate includes the joint's and is never fused here).
    pub fn fuse_imu_camera(&mut self, stamp_ns: u64, accel_xy_in_base: [f64; 2]) -> FuseOutcome {
        let r = Matrix2::from_diagonal_element(self.imu_accel_variance);
        self.filter
            .fuse(&mut self.imu_camera, stamp_ns, &accel_xy_in_base, &r)
    }

    /// Loop-closure fix: position [x, y] in the odometry frame with its row-major 2×2 covariance.
    pub fn fuse_loc_fix(
        &mut self,
        stamp_ns: u64,
        position: [f64; 2],
        cov: &[f64; 4],
    ) -> FuseOutcome {
        let r = Matrix2::from_row_slice(cov);
        self.filter.fuse(&mut self.loc_fix, stamp_ns, &position, &r)
    }

    /// The estimate predicted to `now_ns` (a copy; the filter is unchanged). If `now_ns` is not
    /// after the filter's time, the current estimate, stamped with the filter's time.
    pub fn estimate_at(&self, now_ns: u64) -> RobotEstimate {
        let (stamp_ns, g) = self.filter.predicted(now_ns);
        let x = &g.mean;
        RobotEstimate {
            stamp_ns,
            pose: [x[m::X], x[m::Y], x[m::YAW]],
            pose_cov: block3(&g.cov, m::X),
            twist: [x[m::VX], x[m::VY], x[m::VYAW]],
            twist_cov: block3(&g.cov, m::VX),
            accel: [x[m::AX], x[m::AY]],
            accel_cov: {
                let b = g.cov.fixed_view::<2, 2>(m::AX, m::AX);
                [b[(0, 0)], b[(0, 1)], b[(1, 0)], b[(1, 1)]]
            },
        }
    }

    /// The full state [x, y, θ, vx, vy, ω, ax, ay] and its row-major covariance, at the filter's
    /// time.
    pub fn state(&self) -> ([f64; m::N], [f64; m::N * m::N]) {
        let g = self.filter.estimate();
        let mut cov = [0.0; m::N * m::N];
        for i in 0..m::N {
            for j in 0..m::N {
                cov[i * m::N + j] = g.cov[(i, j)];
            }
        }
        (g.mean.into(), cov)
    }

    /// The newest stamp fused in order, if any.
    pub fn filter_time_ns(&self) -> Option<u64> {
        self.filter.time_ns()
    }

    /// Outcomes summed over all inputs.
    pub fn counters(&self) -> EkfCounters {
        RobotInput::ALL
            .iter()
            .fold(EkfCounters::default(), |sum, &i| {
                sum.plus(self.input_counters(i))
            })
    }

    /// Outcomes of one input.
    pub fn input_counters(&self, input: RobotInput) -> EkfCounters {
        match input {
            RobotInput::WheelOdometry => self.wheel_odom.counters,
            RobotInput::IcpOdometry => self.icp_odom.counters,
            RobotInput::ImuBase => self.imu_base.counters,
            RobotInput::ImuCamera => self.imu_camera.counters,
            RobotInput::LocFix => self.loc_fix.counters,
        }
    }
}

/// An input measuring state entries `index` (fields `slots`), configured by `cfg`.
fn input<const M: usize>(
    slots: [StateField; M],
    index: [usize; M],
    cfg: &EkfInputConfig,
) -> Input<M> {
    Input::new(
        Selection::from_mask(slots, index, &cfg.fuse),
        cfg.mahalanobis_threshold,
    )
}

/// The 3×3 diagonal block starting at `start`, row-major.
fn block3(cov: &SMatrix<f64, { m::N }, { m::N }>, start: usize) -> [f64; 9] {
    let mut out = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            out[i * 3 + j] = cov[(start + i, start + j)];
        }
    }
    out
}
