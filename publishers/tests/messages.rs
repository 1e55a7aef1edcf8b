//! Every message type: its name is the same for iceoryx2 and for us, its samples validate, and a
//! broken copy of each is rejected for the right reason.

mod common;

use iceoryx2::prelude::ZeroCopySend;
use publishers::{Message, RejectKind};

fn same_type_name<T: Message>() {
    // SAFETY: `type_name` is unsafe only because a wrong name breaks cross-process type checks;
    // reading it is harmless.
    assert_eq!(unsafe { <T as ZeroCopySend>::type_name() }, T::TYPE_NAME);
}

fn rejected_as<T: Message>(sample: T, mutate: impl FnOnce(&mut T), kind: RejectKind) {
    assert_eq!(
        sample.validate(),
        Ok(()),
        "{}: sample must be valid",
        T::TYPE_NAME
    );
    let mut bad = sample;
    mutate(&mut bad);
    match bad.validate() {
        Err(reason) => assert_eq!(reason.kind(), kind, "{}: {reason}", T::TYPE_NAME),
        Ok(()) => panic!("{}: broken copy passed validation", T::TYPE_NAME),
    }
}

#[test]
fn type_names_agree_with_iceoryx2() {
    use publishers::msg::*;
    same_type_name::<imu::Imu>();
    same_type_name::<encoders::WheelEncoders>();
    same_type_name::<encoders::CameraEncoder>();
    same_type_name::<scan::Scan>();
    same_type_name::<camera::CameraFrame>();
    same_type_name::<ground_truth::GroundTruth>();
    same_type_name::<control::MotorCommand>();
    same_type_name::<control::ControlStatus>();
    same_type_name::<state::State>();
    same_type_name::<localization::IcpOdometry>();
    same_type_name::<localization::LocFix>();
    same_type_name::<plan::Plan>();
    same_type_name::<plan::Headings>();
    same_type_name::<plan::Obstacles>();
    same_type_name::<diagnostics::Diagnostics>();
}

#[test]
fn each_type_rejects_what_it_must() {
    use RejectKind::*;
    use common::*;
    rejected_as(imu(1), |m| m.accel[2] = f64::INFINITY, NonFinite);
    rejected_as(imu(1), |m| m.gyro[2] = 100.0, OutOfRange);
    rejected_as(scan(1), |m| m.ranges[5] = f64::NAN, NonFinite);
    rejected_as(scan(1), |m| m.ranges[5] = f64::NEG_INFINITY, NonFinite);
    rejected_as(scan(1), |m| m.ranges[5] = 0.05, OutOfRange);
    rejected_as(scan(1), |m| m.count = 400, OverCapacity);
    rejected_as(scan(1), |m| m.reserved = 1, ReservedNonZero);
    rejected_as(camera(1), |m| m.feature_count = 513, OverCapacity);
    rejected_as(camera(1), |m| m.ray_count = 257, OverCapacity);
    rejected_as(camera(1), |m| m.feature_bearing[3] = 1.0, OutOfRange);
    rejected_as(camera(1), |m| m.feature_depth[3] = f64::NAN, NonFinite);
    rejected_as(camera(1), |m| m.ray_depth[4] = 5.0, OutOfRange);
    rejected_as(ground_truth(1), |m| m.pose[2] = 4.0, OutOfRange);
    rejected_as(ground_truth(1), |m| m.wheel_rotation[0] = -1.0, OutOfRange);
    rejected_as(motor_command(1), |m| m.joint_rate = f64::NAN, NonFinite);
    rejected_as(motor_command(1), |m| m.wheel_rates[1] = 1.0e4, OutOfRange);
    // A command cannot answer a sample from after its own tick.
    rejected_as(
        motor_command(1),
        |m| m.source_stamp_ns = m.header.stamp_ns + 1,
        OutOfRange,
    );
    rejected_as(state(1), |m| m.merged_pose_cov[8] = -1.0, NotCovariance);
    rejected_as(state(1), |m| m.robot_pose_cov[1] = 0.3, NotCovariance);
    rejected_as(state(1), |m| m.camera_angle_var = f64::NAN, NonFinite);
    rejected_as(state(1), |m| m.slam_source = 2, UnknownVariant);
    rejected_as(control_status(1), |m| m.state = 6, UnknownVariant);
    rejected_as(control_status(1), |m| m.kkt = f64::NAN, NonFinite);
    rejected_as(icp_odometry(1), |m| m.twist_cov[4] = f64::NAN, NonFinite);
    rejected_as(icp_odometry(1), |m| m.inlier_ratio = 1.5, OutOfRange);
    rejected_as(loc_fix(1), |m| m.position[0] = f64::NAN, NonFinite);
    rejected_as(loc_fix(1), |m| m.position_cov[0] = -0.1, NotCovariance);
    rejected_as(plan(1), |m| m.count = 129, OverCapacity);
    rejected_as(plan(1), |m| m.waypoints[7].heading = f64::NAN, NonFinite);
    rejected_as(
        plan(1),
        |m| m.waypoints[7].must_reach_heading = 2,
        UnknownVariant,
    );
    rejected_as(headings(1), |m| m.count = 17, OverCapacity);
    rejected_as(headings(1), |m| m.headings[0] = 7.0, OutOfRange);
    rejected_as(obstacles(1), |m| m.count = 11, OverCapacity);
    rejected_as(
        obstacles(1),
        |m| m.obstacles[2].velocity[1] = 50.0,
        OutOfRange,
    );
    rejected_as(diagnostics(1), |m| m.node = 9, UnknownVariant);
    rejected_as(
        diagnostics(1),
        |m| m.command_variation = f64::NAN,
        NonFinite,
    );
    rejected_as(diagnostics(1), |m| m.command_variation = -1.0, OutOfRange);
}

#[test]
fn unused_capacity_is_not_validated() {
    // Entries past `count` are outside the message's meaning; a NaN there must not reject it.
    let mut s = common::scan(1);
    s.count = 10;
    s.ranges[200] = f64::NAN;
    assert_eq!(s.validate(), Ok(()));
}
