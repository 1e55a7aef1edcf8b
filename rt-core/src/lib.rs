//! swivel's control node and real-time executive: robot and camera EKFs, the merged estimate, the
//! NMPC on Clarabel and plan following (DESIGN §4).

pub mod estimation;
pub mod executive;
pub mod follower;
pub mod harness;
pub mod nmpc;
pub mod node;
pub mod obstacle_select;
pub mod replay;
pub mod safety;
