//! From swivel's messages and run files to Foxglove's messages: one pure function per message
//! kind, returning the official SDK's well-known types (`foxglove::messages`, protobuf) or
//! swivel's own records ([`super::records`]), for the export and for the live view alike.
//!
//! Frames: the estimate's odometry frame starts at the true start pose (rt-core's EKF and the
//! planner are given it), so it is drawn as `world`, the frame of the ground truth and the map.
//! The robot is `base_link` (x forward), the camera `camera` on its pan joint at the base centre;
//! the ground truth's frames are the same under `ground_truth/`. The lidar sits at the base
//! centre, x forward (sim-bridge's lidar), so scans are in `base_link`.

use eval::TumPose;
use eval::truth::TruthRow;
use foxglove::bytes::Bytes;
use foxglove::messages::{
    ArrowPrimitive, Color, Duration, FrameTransform, Grid, KeyValuePair, LaserScan,
    PackedElementField, Pose, PoseInFrame, PosesInFrame, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector2, Vector3, packed_element_field::NumericType,
};
use model::grid::{Cell, OccupancyGrid};
use publishers::Message;
use publishers::msg::control::{ControlState, ControlStatus, MotorCommand};
use publishers::msg::diagnostics::{Diagnostics, NodeId};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;

use super::records;

/// The fixed frame: the map's, the ground truth's and (from the start pose on) the estimate's.
pub const WORLD: &str = "world";
/// The robot base as estimated.
pub const BASE: &str = "base_link";
/// The camera as estimated, turned by the estimated joint angle.
pub const CAMERA: &str = "camera";
/// The true robot base.
pub const TRUTH_BASE: &str = "ground_truth/base_link";
/// The true camera.
pub const TRUTH_CAMERA: &str = "ground_truth/camera";

/// Diameter of the sphere drawn at an obstacle point, m (a marker size, not a physical radius).
const OBSTACLE_MARKER_M: f64 = 0.1;
/// Time over which an obstacle's velocity arrow extends, s: the arrow ends where the obstacle
/// would be after it.
const VELOCITY_ARROW_S: f64 = 1.0;

/// A stamp in nanoseconds as Foxglove's `{sec, nsec}`; saturates past 2106 (u32 seconds).
pub fn time(stamp_ns: u64) -> Timestamp {
    let sec = u32::try_from(stamp_ns / 1_000_000_000).unwrap_or(u32::MAX);
    Timestamp::new(sec, (stamp_ns % 1_000_000_000) as u32)
}

/// A stamp in seconds (TUM files, `truth.csv`) as nanoseconds; negative or non-finite gives none.
pub fn seconds_to_ns(t: f64) -> Option<u64> {
    let ns = (t * 1e9).round();
    (ns.is_finite() && ns >= 0.0 && ns < u64::MAX as f64).then_some(ns as u64)
}

fn vector3(x: f64, y: f64, z: f64) -> Vector3 {
    Vector3 { x, y, z }
}

/// The rotation by `yaw` about z.
fn yaw_quaternion(yaw: f64) -> Quaternion {
    let (s, c) = (0.5 * yaw).sin_cos();
    Quaternion {
        x: 0.0,
        y: 0.0,
        z: s,
        w: c,
    }
}

/// A planar pose `[x, y, yaw]` in 3-D.
fn planar_pose(pose: [f64; 3]) -> Pose {
    Pose {
        position: Some(vector3(pose[0], pose[1], 0.0)),
        orientation: Some(yaw_quaternion(pose[2])),
    }
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Color {
    Color { r, g, b, a }
}

/// `foxglove.FrameTransform`: `child` at planar `pose` in `parent`.
pub fn frame_transform(stamp_ns: u64, parent: &str, child: &str, pose: [f64; 3]) -> FrameTransform {
    FrameTransform {
        timestamp: Some(time(stamp_ns)),
        parent_frame_id: parent.to_owned(),
        child_frame_id: child.to_owned(),
        translation: Some(vector3(pose[0], pose[1], 0.0)),
        rotation: Some(yaw_quaternion(pose[2])),
    }
}

/// `foxglove.PoseInFrame` of a planar pose.
pub fn pose_in_frame(stamp_ns: u64, frame: &str, pose: [f64; 3]) -> PoseInFrame {
    PoseInFrame {
        timestamp: Some(time(stamp_ns)),
        frame_id: frame.to_owned(),
        pose: Some(planar_pose(pose)),
    }
}

/// The estimate's transforms: world → base_link (the robot EKF), base_link → camera (the camera
/// EKF's joint angle γ).
pub fn state_transforms(s: &State) -> [FrameTransform; 2] {
    let t = s.header.stamp_ns;
    [
        frame_transform(t, WORLD, BASE, s.robot_pose),
        frame_transform(t, BASE, CAMERA, [0.0, 0.0, s.camera_angle]),
    ]
}

/// The robot estimate `[x, y, θ]`.
pub fn state_pose(s: &State) -> PoseInFrame {
    pose_in_frame(s.header.stamp_ns, WORLD, s.robot_pose)
}

/// The merged estimate x_sum `[x, y, θ+γ]`: the camera's pose, as SLAM is fed it.
pub fn merged_pose(s: &State) -> PoseInFrame {
    pose_in_frame(s.header.stamp_ns, WORLD, s.merged_pose)
}

/// The true base pose and camera angle at one instant, from the simulator's `ground_truth`
/// messages or from `truth.csv`'s rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthPose {
    pub stamp_ns: u64,
    /// x, y (m), θ (rad).
    pub pose: [f64; 3],
    /// γ, rad.
    pub camera_angle: f64,
}

impl From<&GroundTruth> for TruthPose {
    fn from(g: &GroundTruth) -> Self {
        TruthPose {
            stamp_ns: g.header.stamp_ns,
            pose: g.pose,
            camera_angle: g.camera_angle,
        }
    }
}

impl TruthPose {
    /// A row of `truth.csv`; `None` if its time or numbers are not usable.
    pub fn from_row(r: &TruthRow) -> Option<Self> {
        let finite = [r.x, r.y, r.yaw, r.camera_angle]
            .iter()
            .all(|v| v.is_finite());
        Some(TruthPose {
            stamp_ns: seconds_to_ns(r.time_s).filter(|_| finite)?,
            pose: [r.x, r.y, r.yaw],
            camera_angle: r.camera_angle,
        })
    }
}

/// The ground truth's transforms: world → ground_truth/base_link → ground_truth/camera.
pub fn truth_transforms(g: &TruthPose) -> [FrameTransform; 2] {
    [
        frame_transform(g.stamp_ns, WORLD, TRUTH_BASE, g.pose),
        frame_transform(
            g.stamp_ns,
            TRUTH_BASE,
            TRUTH_CAMERA,
            [0.0, 0.0, g.camera_angle],
        ),
    ]
}

/// The true base pose.
pub fn truth_pose(g: &TruthPose) -> PoseInFrame {
    pose_in_frame(g.stamp_ns, WORLD, g.pose)
}

/// `foxglove.LaserScan` in `base_link`. A beam with no return (`+∞`) is written as range 0,
/// which Foxglove leaves undrawn, where it would draw a point at any finite range.
pub fn scan(s: &Scan) -> LaserScan {
    let ranges: Vec<f64> = s
        .ranges()
        .iter()
        .map(|&r| if r.is_finite() { r } else { 0.0 })
        .collect();
    let last = ranges.len().saturating_sub(1);
    LaserScan {
        timestamp: Some(time(s.header.stamp_ns)),
        frame_id: BASE.to_owned(),
        pose: Some(planar_pose([0.0; 3])),
        start_angle: s.angle_min,
        end_angle: s.bearing(last),
        ranges,
        intensities: Vec::new(),
    }
}

/// `foxglove.PosesInFrame`: the plan's waypoints, each with its desired camera heading.
pub fn plan(p: &Plan) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(time(p.header.stamp_ns)),
        frame_id: WORLD.to_owned(),
        poses: p
            .waypoints()
            .iter()
            .map(|w| planar_pose([w.position[0], w.position[1], w.heading]))
            .collect(),
    }
}

/// `foxglove.PosesInFrame` of TUM poses (`slam.tum`: the optimised keyframes), at `stamp_ns`.
pub fn tum_path(poses: &[TumPose], stamp_ns: u64) -> PosesInFrame {
    PosesInFrame {
        timestamp: Some(time(stamp_ns)),
        frame_id: WORLD.to_owned(),
        poses: poses
            .iter()
            .map(|p| Pose {
                position: Some(vector3(p.p[0], p.p[1], p.p[2])),
                orientation: Some(Quaternion {
                    x: p.q[0],
                    y: p.q[1],
                    z: p.q[2],
                    w: p.q[3],
                }),
            })
            .collect(),
    }
}

/// `foxglove.SceneUpdate`: the NMPC's obstacle points as spheres (red static, orange tracked)
/// and each tracked velocity as an arrow, in one entity that replaces the previous list.
pub fn obstacles(o: &Obstacles) -> SceneUpdate {
    let list = o.obstacles();
    let tracked_color = color(1.0, 0.55, 0.0, 1.0);
    let spheres = list
        .iter()
        .map(|ob| SpherePrimitive {
            pose: Some(planar_pose([ob.position[0], ob.position[1], 0.0])),
            size: Some(vector3(
                OBSTACLE_MARKER_M,
                OBSTACLE_MARKER_M,
                OBSTACLE_MARKER_M,
            )),
            color: Some(if ob.tracked == 1 {
                tracked_color
            } else {
                color(0.9, 0.1, 0.1, 1.0)
            }),
        })
        .collect();
    let arrows = list
        .iter()
        .filter(|ob| ob.tracked == 1 && ob.velocity[0].hypot(ob.velocity[1]) > 0.0)
        .map(|ob| {
            let [vx, vy] = ob.velocity;
            let length = vx.hypot(vy) * VELOCITY_ARROW_S;
            ArrowPrimitive {
                pose: Some(planar_pose([ob.position[0], ob.position[1], vy.atan2(vx)])),
                shaft_length: 0.8 * length,
                shaft_diameter: 0.02,
                head_length: 0.2 * length,
                head_diameter: 0.06,
                color: Some(tracked_color),
            }
        })
        .collect();
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![SceneEntity {
            timestamp: Some(time(o.header.stamp_ns)),
            frame_id: WORLD.to_owned(),
            id: "obstacles".to_owned(),
            lifetime: Some(Duration::new(0, 0)),
            frame_locked: false,
            metadata: vec![KeyValuePair {
                key: "count".to_owned(),
                value: list.len().to_string(),
            }],
            arrows,
            spheres,
            ..Default::default()
        }],
    }
}

/// swivel's `Headings` record.
pub fn headings(h: &Headings) -> records::Headings {
    let n = h.headings().len();
    records::Headings {
        timestamp: time(h.header.stamp_ns),
        seq: h.header.seq,
        headings: h.headings().to_vec(),
        scores: h.scores[..n].to_vec(),
    }
}

/// swivel's `MotorCommand` record.
pub fn motor_command(c: &MotorCommand) -> records::MotorCommand {
    records::MotorCommand {
        timestamp: time(c.header.stamp_ns),
        seq: c.header.seq,
        wheel_rates: c.wheel_rates.to_vec(),
        joint_rate: c.joint_rate,
    }
}

fn state_name(wire: u32) -> &'static str {
    match ControlState::from_wire(wire) {
        Some(ControlState::Operating) => "OPERATING",
        Some(ControlState::Received) => "RECEIVED",
        Some(ControlState::Reached) => "REACHED",
        Some(ControlState::Oscillating) => "OSCILLATING",
        Some(ControlState::Invalid) => "INVALID",
        Some(ControlState::Waiting) => "WAITING",
        None => "UNKNOWN",
    }
}

/// swivel's `ControlStatus` record.
pub fn control_status(s: &ControlStatus) -> records::ControlStatus {
    records::ControlStatus {
        timestamp: time(s.header.stamp_ns),
        seq: s.header.seq,
        plan_id: s.plan_id,
        waypoint_index: s.waypoint_index,
        state: s.state,
        state_name: state_name(s.state).to_owned(),
        solver_iterations: s.solver_iterations,
        consecutive_failures: s.consecutive_failures,
        kkt: s.kkt,
        distance_to_waypoint: s.distance_to_waypoint,
    }
}

/// swivel's `Diagnostics` record.
pub fn diagnostics(d: &Diagnostics) -> records::Diagnostics {
    let node = match NodeId::from_wire(d.node) {
        Some(NodeId::Sim) => "sim",
        Some(NodeId::Control) => "control",
        Some(NodeId::Planner) => "planner",
        None => "unknown",
    };
    records::Diagnostics {
        timestamp: time(d.header().stamp_ns),
        seq: d.header().seq,
        node: node.to_owned(),
        received: d.received,
        rejected: d.rejected,
        dropped: d.dropped,
        gated: d.gated,
        deadline_misses: d.deadline_misses,
        solver_failures: d.solver_failures,
        stale_inputs: d.stale_inputs,
        restarts: d.restarts,
        safety_scaled: d.safety_scaled,
        safety_stopped: d.safety_stopped,
        command_ticks: d.command_ticks,
        command_reversals: d.command_reversals,
        command_variation: d.command_variation,
    }
}

/// Cell values in the grid's one INT8 field: ROS's occupancy convention (free 0, occupied 100,
/// unknown −1), so Foxglove's colour maps and ROS users read it the same way.
fn occupancy(cell: Cell) -> u8 {
    match cell {
        Cell::Free => 0,
        Cell::Occupied => 100,
        Cell::Unknown => (-1i8) as u8,
    }
}

/// `foxglove.Grid` of an occupancy grid at `stamp_ns`: one INT8 `occupancy` field per cell,
/// rows from the grid's origin corner (its lower left) upwards.
pub fn grid(g: &OccupancyGrid, stamp_ns: u64) -> Grid {
    let data: Vec<u8> = g.cells().iter().map(|&c| occupancy(c)).collect();
    let [ox, oy] = g.origin();
    let width = u32::try_from(g.width()).unwrap_or(u32::MAX);
    Grid {
        timestamp: Some(time(stamp_ns)),
        frame_id: WORLD.to_owned(),
        pose: Some(planar_pose([ox, oy, 0.0])),
        column_count: width,
        cell_size: Some(Vector2 {
            x: g.resolution(),
            y: g.resolution(),
        }),
        row_stride: width,
        cell_stride: 1,
        fields: vec![PackedElementField {
            name: "occupancy".to_owned(),
            offset: 0,
            r#type: NumericType::Int8 as i32,
        }],
        data: Bytes::from(data),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;
    use publishers::Header;
    use publishers::msg::plan::{Obstacle, Waypoint};

    fn header(stamp_ns: u64) -> Header {
        Header { stamp_ns, seq: 7 }
    }

    fn yaw_of(q: &Option<Quaternion>) -> f64 {
        let q = q.as_ref().unwrap();
        2.0 * q.z.atan2(q.w)
    }

    fn position(p: &Option<Pose>) -> [f64; 3] {
        let v = p.as_ref().unwrap().position.as_ref().unwrap();
        [v.x, v.y, v.z]
    }

    #[test]
    fn time_splits_seconds_and_nanoseconds() {
        let t = time(12_345_678_901);
        assert_eq!((t.sec(), t.nsec()), (12, 345_678_901));
        assert_eq!(time(0), Timestamp::new(0, 0));
        assert_eq!(time(u64::MAX).sec(), u32::MAX);
        assert_eq!(seconds_to_ns(0.067), Some(67_000_000));
        assert_eq!(seconds_to_ns(-1.0), None);
        assert_eq!(seconds_to_ns(f64::NAN), None);
    }

    #[test]
    fn state_gives_robot_merged_and_camera_frames() {
        let mut s = State::zeroed();
        s.header = header(2_500_000_000);
        s.robot_pose = [1.25, -3.5, 0.75];
        s.camera_angle = -0.5;
        s.merged_pose = [1.25, -3.5, 0.25];
        let pose = state_pose(&s);
        assert_eq!(position(&pose.pose), [1.25, -3.5, 0.0]);
        assert!((yaw_of(&pose.pose.as_ref().unwrap().orientation) - 0.75).abs() < 1e-12);
        assert_eq!(pose.timestamp, Some(Timestamp::new(2, 500_000_000)));
        assert_eq!(pose.frame_id, WORLD);
        let merged = merged_pose(&s);
        assert!((yaw_of(&merged.pose.as_ref().unwrap().orientation) - 0.25).abs() < 1e-12);
        let [world_base, base_camera] = state_transforms(&s);
        assert_eq!(
            (
                world_base.parent_frame_id.as_str(),
                world_base.child_frame_id.as_str()
            ),
            (WORLD, BASE)
        );
        assert_eq!(base_camera.child_frame_id, CAMERA);
        assert_eq!(base_camera.translation, Some(vector3(0.0, 0.0, 0.0)));
        assert!((yaw_of(&base_camera.rotation) + 0.5).abs() < 1e-12);
    }

    #[test]
    fn truth_frames_have_their_own_prefix() {
        let mut g = GroundTruth::zeroed();
        g.header = header(10_000_000);
        g.pose = [2.5, 3.6, -1.0];
        g.camera_angle = 0.3;
        let t = TruthPose::from(&g);
        let [base, camera] = truth_transforms(&t);
        assert_eq!(base.child_frame_id, TRUTH_BASE);
        assert_eq!(camera.parent_frame_id, TRUTH_BASE);
        assert_eq!(camera.child_frame_id, TRUTH_CAMERA);
        assert_eq!(position(&truth_pose(&t).pose)[0], 2.5);
        let row = TruthRow {
            time_s: 0.11,
            x: 1.0,
            y: 2.0,
            yaw: 0.5,
            camera_angle: 0.1,
            path_length_m: 0.0,
            robot_rotation_rad: 0.0,
            camera_heading_rotation_rad: 0.0,
            joint_rotation_rad: 0.0,
            wheel_rotation_rad: [0.0; 3],
            collisions: 0,
        };
        let from_row = TruthPose::from_row(&row).unwrap();
        assert_eq!(from_row.stamp_ns, 110_000_000);
        assert_eq!(from_row.pose, [1.0, 2.0, 0.5]);
        assert!(TruthPose::from_row(&TruthRow { x: f64::NAN, ..row }).is_none());
    }

    #[test]
    fn scan_writes_no_return_as_zero_and_spans_its_beams() {
        let mut s = Scan::zeroed();
        s.header = header(100_000_000);
        s.angle_min = -std::f64::consts::PI;
        s.angle_increment = std::f64::consts::TAU / 360.0;
        s.range_min = 0.1;
        s.range_max = 50.0;
        s.count = 360;
        for (i, r) in s.ranges.iter_mut().enumerate() {
            *r = if i % 2 == 0 {
                1.0 + i as f64 * 0.01
            } else {
                f64::INFINITY
            };
        }
        let v = scan(&s);
        assert_eq!(v.ranges.len(), 360);
        assert_eq!((v.ranges[0], v.ranges[1]), (1.0, 0.0));
        assert_eq!(v.start_angle, -std::f64::consts::PI);
        assert_eq!(v.end_angle, s.bearing(359));
        assert_eq!(v.frame_id, BASE);
    }

    #[test]
    fn plan_waypoints_become_poses_with_their_heading() {
        let mut p = Plan::zeroed();
        p.header = header(3_000_000_000);
        p.plan_id = 4;
        p.count = 2;
        p.waypoints[0] = Waypoint {
            position: [1.0, 2.0],
            heading: 1.5,
            must_reach_heading: 0,
            reserved: 0,
        };
        p.waypoints[1] = Waypoint {
            position: [3.0, -1.0],
            heading: -2.0,
            must_reach_heading: 1,
            reserved: 0,
        };
        let v = plan(&p);
        assert_eq!(v.poses.len(), 2);
        assert_eq!(v.poses[1].position.as_ref().unwrap().x, 3.0);
        assert!((yaw_of(&v.poses[1].orientation) + 2.0).abs() < 1e-12);
        p.count = 0;
        assert!(plan(&p).poses.is_empty());
    }

    #[test]
    fn obstacles_are_spheres_and_tracked_velocities_arrows() {
        let mut o = Obstacles::zeroed();
        o.header = header(5);
        o.count = 2;
        o.obstacles[0] = Obstacle {
            position: [1.0, 1.0],
            velocity: [0.0, 0.0],
            tracked: 0,
            reserved: 0,
        };
        o.obstacles[1] = Obstacle {
            position: [2.0, 0.0],
            velocity: [0.0, 0.5],
            tracked: 1,
            reserved: 0,
        };
        let v = obstacles(&o);
        let entity = &v.entities[0];
        assert_eq!(entity.spheres.len(), 2);
        assert_eq!(entity.arrows.len(), 1);
        let arrow = &entity.arrows[0];
        let orientation = &arrow.pose.as_ref().unwrap().orientation;
        assert!((yaw_of(orientation) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((arrow.shaft_length + arrow.head_length - 0.5).abs() < 1e-12);
        assert_eq!(entity.metadata[0].value, "2");
    }

    #[test]
    fn plain_records_keep_their_numbers() {
        let mut c = MotorCommand::zeroed();
        c.header = header(1);
        c.wheel_rates = [1.0, -2.0, 3.0];
        c.joint_rate = 0.25;
        let v = motor_command(&c);
        assert_eq!(v.wheel_rates, [1.0, -2.0, 3.0]);
        assert_eq!((v.seq, v.joint_rate), (7, 0.25));

        let mut s = ControlStatus::zeroed();
        s.state = 3;
        assert_eq!(control_status(&s).state_name, "OSCILLATING");

        let mut h = Headings::zeroed();
        h.count = 2;
        h.headings[..2].copy_from_slice(&[0.5, -0.5]);
        h.scores[..2].copy_from_slice(&[10.0, 10.0]);
        let v = headings(&h);
        assert_eq!((v.headings, v.scores), (vec![0.5, -0.5], vec![10.0, 10.0]));

        let mut d = Diagnostics::zeroed();
        d.node = 2;
        d.rejected = 3;
        let v = diagnostics(&d);
        assert_eq!((v.node.as_str(), v.rejected), ("planner", 3));
    }

    #[test]
    fn grid_cells_are_int8_occupancy_from_the_origin_row() {
        use model::grid::CellIndex;
        let mut g = OccupancyGrid::new(3, 2, 0.05, [-1.0, 2.0], Cell::Unknown).unwrap();
        g.set(CellIndex::new(0, 0), Cell::Free);
        g.set(CellIndex::new(2, 1), Cell::Occupied);
        let v = grid(&g, 9);
        assert_eq!(&v.data[..], &[0, 255, 255, 255, 255, 100]);
        assert_eq!(v.column_count, 3);
        assert_eq!(v.cell_size, Some(Vector2 { x: 0.05, y: 0.05 }));
        assert_eq!(position(&v.pose), [-1.0, 2.0, 0.0]);
        assert_eq!(v.fields[0].r#type, NumericType::Int8 as i32);
    }

    #[test]
    fn tum_path_keeps_the_file_quaternions() {
        let poses = [TumPose {
            t: 0.5,
            p: [1.0, 2.0, 0.0],
            q: [0.0, 0.0, 0.6, 0.8],
        }];
        let v = tum_path(&poses, 42);
        assert_eq!(v.poses[0].orientation.as_ref().unwrap().z, 0.6);
        assert_eq!(v.timestamp, Some(time(42)));
    }
}
