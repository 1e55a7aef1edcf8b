//! What a tick publishes, from the node's outputs and the executive's state: the command the miss
//! policy chooses and the diagnostics with the executive's counters filled in. One function for
//! the loop and for replay, so that replay re-executes exactly what the loop did.

use bytemuck::{Pod, Zeroable};

use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::state::State;

use super::miss_policy::Mode;
use crate::node::ControlOutputs;

/// The executive's counters that go into the diagnostics message.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct DiagnosticsCounts {
    /// Messages lost on the subscribers' queues so far.
    pub dropped: u64,
    /// Messages the subscribers rejected so far (added to the node's own rejections).
    pub rejected: u64,
    /// Deadline misses so far.
    pub deadline_misses: u64,
}

/// The messages one tick publishes.
#[derive(Debug, Clone, Copy)]
pub struct Published {
    pub command: MotorCommand,
    pub state: State,
    pub status: ControlStatus,
    pub diagnostics: Option<Diagnostics>,
}

/// The messages for `out` in `mode`. `held` is the command a hold repeats: a normal tick replaces
/// it with its own. `source_stamp_ns` is the newest sensor stamp the tick took in
/// ([`ControlInputs::newest_sensor_stamp_ns`](crate::node::ControlInputs::newest_sensor_stamp_ns)).
pub fn publishable(
    out: &ControlOutputs,
    mode: Mode,
    held: &mut [f64; 4],
    counts: &DiagnosticsCounts,
    source_stamp_ns: u64,
) -> Published {
    let mut command = out.command;
    // Clamped: a sensor stamped ahead of this clock must not get the command rejected.
    command.source_stamp_ns = source_stamp_ns.min(command.header.stamp_ns);
    match mode {
        Mode::Normal => *held = rates(&command),
        Mode::Hold => set_rates(&mut command, *held),
        Mode::SafeStop => set_rates(&mut command, [0.0; 4]),
    }
    let mut diagnostics = out.diagnostics;
    if let Some(d) = &mut diagnostics {
        d.dropped = counts.dropped;
        d.rejected += counts.rejected;
        d.deadline_misses = counts.deadline_misses;
    }
    Published {
        command,
        state: out.state,
        status: out.status,
        diagnostics,
    }
}

/// The command's three wheel rates and joint rate.
pub fn rates(c: &MotorCommand) -> [f64; 4] {
    [
        c.wheel_rates[0],
        c.wheel_rates[1],
        c.wheel_rates[2],
        c.joint_rate,
    ]
}

fn set_rates(c: &mut MotorCommand, r: [f64; 4]) {
    c.wheel_rates = [r[0], r[1], r[2]];
    c.joint_rate = r[3];
}
