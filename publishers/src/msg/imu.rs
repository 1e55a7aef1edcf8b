//! IMU samples of the base and of the camera (`imu/base`, `imu/camera`).

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::{Invalid, in_range};

/// Largest angular rate an IMU may report, rad/s (±2000 °/s, a common gyro full scale).
pub const MAX_GYRO: f64 = 35.0;
/// Largest acceleration an IMU may report, m/s² (±16 g).
pub const MAX_ACCEL: f64 = 160.0;

/// One IMU sample in the sensor's own frame. The camera IMU turns with the camera and is not aligned
/// with the base IMU; the estimator must not assume it is.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Imu")]
pub struct Imu {
    pub header: Header,
    /// Angular rate about x, y, z, rad/s.
    pub gyro: [f64; 3],
    /// Specific force along x, y, z, m/s² (gravity removed, as the reference's EKF input).
    pub accel: [f64; 3],
}

impl Imu {
    fn check(&self) -> Result<(), Invalid> {
        in_range("gyro", &self.gyro, -MAX_GYRO, MAX_GYRO)?;
        in_range("accel", &self.accel, -MAX_ACCEL, MAX_ACCEL)
    }
}
impl_message!(Imu, "swivel.Imu");
