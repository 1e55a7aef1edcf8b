//! What the planner asks of the control node: the waypoint plan (`plan`), feature-based camera
//! headings (`headings`, iRotate level 3) and the nearest obstacles (`obstacles`).

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::msg::ground_truth::MAX_COORD;
use crate::validate::{ANGLE_BOUND, Invalid, count, flag, in_range, reserved_zero};

/// Waypoint capacity of a plan.
pub const PLAN_MAX_WAYPOINTS: usize = 128;
/// Obstacle capacity (the NMPC's 10 nearest).
pub const MAX_OBSTACLES: usize = 10;
/// Heading capacity.
pub const MAX_HEADINGS: usize = 16;
/// Fastest obstacle the NMPC is told about, m/s.
pub const MAX_OBSTACLE_SPEED: f64 = 10.0;

/// One waypoint of a plan, in the odometry frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Waypoint")]
pub struct Waypoint {
    /// x, y, m.
    pub position: [f64; 2],
    /// Desired camera heading in the world at this waypoint, rad, wrapped.
    pub heading: f64,
    /// 1: the waypoint is reached only when the camera heading is within tolerance too (the
    /// reference's flag −1); 0: pass-through, position only.
    pub must_reach_heading: u32,
    pub reserved: u32,
}

/// A plan: waypoints to follow in order.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Plan")]
pub struct Plan {
    pub header: Header,
    /// Increases with every new plan; 0 means "no plan, hold still".
    pub plan_id: u64,
    /// Waypoints in use.
    pub count: u32,
    pub reserved: u32,
    pub waypoints: [Waypoint; PLAN_MAX_WAYPOINTS],
}

impl Plan {
    fn check(&self) -> Result<(), Invalid> {
        reserved_zero("reserved", self.reserved)?;
        let n = count("count", self.count, PLAN_MAX_WAYPOINTS)?;
        for w in &self.waypoints[..n] {
            in_range("waypoints.position", &w.position, -MAX_COORD, MAX_COORD)?;
            in_range("waypoints.heading", &[w.heading], -ANGLE_BOUND, ANGLE_BOUND)?;
            flag("waypoints.must_reach_heading", w.must_reach_heading)?;
            reserved_zero("waypoints.reserved", w.reserved)?;
        }
        Ok(())
    }

    /// The waypoints in use.
    pub fn waypoints(&self) -> &[Waypoint] {
        &self.waypoints[..(self.count as usize).min(PLAN_MAX_WAYPOINTS)]
    }
}
impl_message!(Plan, "swivel.Plan");

/// Best camera headings from the features the camera has seen (iRotate level 3): every window centre
/// with the top score, as the reference publishes all ties.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Headings")]
pub struct Headings {
    pub header: Header,
    /// Headings in use.
    pub count: u32,
    pub reserved: u32,
    /// World camera headings, rad, wrapped.
    pub headings: [f64; MAX_HEADINGS],
    /// Score of each heading (feature count in the window), ≥ 0.
    pub scores: [f64; MAX_HEADINGS],
}

impl Headings {
    fn check(&self) -> Result<(), Invalid> {
        reserved_zero("reserved", self.reserved)?;
        let n = count("count", self.count, MAX_HEADINGS)?;
        in_range("headings", &self.headings[..n], -ANGLE_BOUND, ANGLE_BOUND)?;
        in_range("scores", &self.scores[..n], 0.0, f64::MAX)
    }

    /// The headings in use.
    pub fn headings(&self) -> &[f64] {
        &self.headings[..(self.count as usize).min(MAX_HEADINGS)]
    }
}
impl_message!(Headings, "swivel.Headings");

/// One obstacle point for the NMPC, in the odometry frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Obstacle")]
pub struct Obstacle {
    /// x, y, m.
    pub position: [f64; 2],
    /// Velocity vx, vy, m/s (0 unless tracked).
    pub velocity: [f64; 2],
    /// 1 if the velocity comes from tracking, 0 for a static point.
    pub tracked: u32,
    pub reserved: u32,
}

/// The nearest obstacle points.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Obstacles")]
pub struct Obstacles {
    pub header: Header,
    /// Obstacles in use.
    pub count: u32,
    /// The [`State::fixes`](super::state::State) of the estimate whose frame the positions are
    /// in: the control node moves them by the jumps of the fixes it has taken since.
    pub fixes: u32,
    pub obstacles: [Obstacle; MAX_OBSTACLES],
}

impl Obstacles {
    fn check(&self) -> Result<(), Invalid> {
        let n = count("count", self.count, MAX_OBSTACLES)?;
        for o in &self.obstacles[..n] {
            in_range("obstacles.position", &o.position, -MAX_COORD, MAX_COORD)?;
            in_range(
                "obstacles.velocity",
                &o.velocity,
                -MAX_OBSTACLE_SPEED,
                MAX_OBSTACLE_SPEED,
            )?;
            flag("obstacles.tracked", o.tracked)?;
            reserved_zero("obstacles.reserved", o.reserved)?;
        }
        Ok(())
    }

    /// The obstacles in use.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles[..(self.count as usize).min(MAX_OBSTACLES)]
    }
}
impl_message!(Obstacles, "swivel.Obstacles");
