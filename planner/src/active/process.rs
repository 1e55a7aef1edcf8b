//! The exploring planner on a transport: its ports and one executive step, the same under the
//! in-process lockstep executive, the multi-process lockstep barrier and the real-time loop of
//! the `planner` binary.

use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::topic;
use publishers::transport::{Publisher, Transport, TransportError};

use super::node::ActivePlanner;
use crate::node::PlannerOutputs;
use crate::ports::{InputPorts, OutputPorts};

/// The exploring planner with its subscribers (`scan`, `state`, `control/status`, `camera`) and
/// publishers (`plan`, `obstacles`, `headings`, `diagnostics`, `odom/icp`, `loc/fix`).
pub struct ActiveProcess<Tr: Transport> {
    planner: ActivePlanner,
    inputs: InputPorts<Tr>,
    outputs: OutputPorts<Tr>,
    icp: Tr::Publisher<IcpOdometry>,
    fix: Tr::Publisher<LocFix>,
}

impl<Tr: Transport> ActiveProcess<Tr> {
    pub fn new(planner: ActivePlanner, transport: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            planner,
            inputs: InputPorts::new(transport, true)?,
            outputs: OutputPorts::new(transport)?,
            icp: transport.publisher(topic::ODOM_ICP)?,
            fix: transport.publisher(topic::LOC_FIX)?,
        })
    }

    /// One step at executive time `now_ns`: the latest message of each input, the planner's
    /// step, its outputs published, then every publisher's connections updated so the latched
    /// `plan` reaches a subscriber that appeared since. Reads no clock.
    pub fn step(&mut self, now_ns: u64) -> Result<(), TransportError> {
        let latest = self.inputs.latest()?;
        let out = self.planner.step(now_ns, latest.inputs());
        if let Some(m) = &out.icp {
            self.icp.send(m)?;
        }
        if let Some(m) = &out.fix {
            self.fix.send(m)?;
        }
        self.outputs.send(out)?;
        self.outputs.update_connections()?;
        self.icp.update_connections()?;
        self.fix.update_connections()?;
        Ok(())
    }

    /// What the last step published (for recording).
    pub fn outputs(&self) -> &PlannerOutputs {
        self.planner.outputs()
    }

    pub fn planner(&self) -> &ActivePlanner {
        &self.planner
    }

    pub fn planner_mut(&mut self) -> &mut ActivePlanner {
        &mut self.planner
    }
}
