//! Encoder counts of the three wheels and of the camera joint (`encoders/wheels`, `encoders/camera`).

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::Invalid;

/// Cumulative tick counts of the three omni wheels, wheel i at α_i = i·2π/3. Counts are 64-bit and
/// start at 0 when the sensor starts, so they never wrap in a run.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.WheelEncoders")]
pub struct WheelEncoders {
    pub header: Header,
    /// Ticks per wheel, positive for positive wheel rotation (paper eq. 5 sign convention).
    pub ticks: [i64; 3],
}

impl WheelEncoders {
    fn check(&self) -> Result<(), Invalid> {
        Ok(())
    }
}
impl_message!(WheelEncoders, "swivel.WheelEncoders");

/// Cumulative tick count of the camera joint (1000 ticks per revolution, 0.36° per tick, by default).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.CameraEncoder")]
pub struct CameraEncoder {
    pub header: Header,
    /// Ticks, positive counter-clockwise (camera turning left relative to the base).
    pub ticks: i64,
}

impl CameraEncoder {
    fn check(&self) -> Result<(), Invalid> {
        Ok(())
    }
}
impl_message!(CameraEncoder, "swivel.CameraEncoder");
