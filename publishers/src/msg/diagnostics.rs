//! Health counters every node publishes once a second (`diagnostics`).

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::{Invalid, in_range, reserved_zero};

/// Which node a diagnostics message comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum NodeId {
    Sim = 0,
    Control = 1,
    Planner = 2,
}

impl NodeId {
    /// The wire value.
    pub fn from_wire(v: u32) -> Option<Self> {
        match v {
            0 => Some(NodeId::Sim),
            1 => Some(NodeId::Control),
            2 => Some(NodeId::Planner),
            _ => None,
        }
    }
}

/// Cumulative counters of one node since it started.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Diagnostics")]
pub struct Diagnostics {
    pub header: Header,
    /// [`NodeId`] wire value.
    pub node: u32,
    pub reserved: u32,
    /// Messages received on all subscriptions.
    pub received: u64,
    /// Messages rejected by validation.
    pub rejected: u64,
    /// Messages lost to overflow before they were read (sequence gaps).
    pub dropped: u64,
    /// Measurements rejected by Mahalanobis gating.
    pub gated: u64,
    /// Ticks that finished after the next release.
    pub deadline_misses: u64,
    /// Failed or late solves.
    pub solver_failures: u64,
    /// Ticks on which a motor-critical input was stale.
    pub stale_inputs: u64,
    /// Restarts of the node's process.
    pub restarts: u64,
    /// Control ticks on which the safety layer scaled the translation down (not to zero). The
    /// remaining fields are the control node's (rt-core's `safety` module defines them), 0 from
    /// the other nodes.
    pub safety_scaled: u64,
    /// Control ticks on which the safety layer stopped the translation.
    pub safety_stopped: u64,
    /// Commands counted by the smoothness counters (one per control tick).
    pub command_ticks: u64,
    /// Ticks on which some control's Δu reversed the previous tick's, both above 10 % of its
    /// range.
    pub command_reversals: u64,
    /// Σ over ticks and the four body controls of |Δu| / range (range = 2 × the control's limit),
    /// dimensionless, ≥ 0.
    pub command_variation: f64,
}

impl Diagnostics {
    fn check(&self) -> Result<(), Invalid> {
        reserved_zero("reserved", self.reserved)?;
        in_range(
            "command_variation",
            &[self.command_variation],
            0.0,
            f64::MAX,
        )?;
        match NodeId::from_wire(self.node) {
            Some(_) => Ok(()),
            None => Err(Invalid::UnknownVariant {
                field: "node",
                value: u64::from(self.node),
            }),
        }
    }
}
impl_message!(Diagnostics, "swivel.Diagnostics");
