//! The limits `model`'s configuration checks against are the message capacities `publishers`
//! defines (`model` may not depend on `publishers`, so this keeps the two copies equal).

use model::config::robot::MAX_COMMAND_WHEEL_RATE;
use model::config::sensors::{MAX_CAMERA_DEPTH, MAX_CAMERA_RAYS, MAX_SCAN_BEAMS, MAX_SCAN_RANGE};
use publishers::msg::camera::{CAMERA_MAX_RAYS, MAX_CAMERA_DEPTH as WIRE_DEPTH};
use publishers::msg::control::MAX_WHEEL_RATE;
use publishers::msg::scan::{MAX_SCAN_RANGE as WIRE_RANGE, SCAN_BEAMS};

#[test]
fn config_limits_are_the_wire_limits() {
    assert_eq!(MAX_COMMAND_WHEEL_RATE, MAX_WHEEL_RATE);
    assert_eq!(MAX_CAMERA_RAYS, CAMERA_MAX_RAYS);
    assert_eq!(MAX_CAMERA_DEPTH, WIRE_DEPTH);
    assert_eq!(MAX_SCAN_BEAMS, SCAN_BEAMS);
    assert_eq!(MAX_SCAN_RANGE, WIRE_RANGE);
}
