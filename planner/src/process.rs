//! The planner node on a transport: the route-mode planner's ports and one executive step
//! ([`RouteProcess`]), the same under the in-process lockstep executive
//! ([`LocalTransport`](publishers::transport::local)), the multi-process lockstep barrier and the
//! real-time loop of the `planner` binary (iceoryx2); and [`PlannerProcess`], either mode behind
//! one step for the executives.

use publishers::transport::{Transport, TransportError};

use crate::active::ActiveProcess;
use crate::node::PlannerOutputs;
use crate::ports::{InputPorts, OutputPorts};
use crate::route_mode::{ResumePoint, RoutePlanner};

/// The route-mode planner with its subscribers (`scan`, `state`, `control/status`) and publishers
/// (`plan`, `obstacles`, `headings`, `diagnostics`).
pub struct RouteProcess<Tr: Transport> {
    planner: RoutePlanner,
    inputs: InputPorts<Tr>,
    outputs: OutputPorts<Tr>,
}

impl<Tr: Transport> RouteProcess<Tr> {
    /// `planner` with its ports on `transport`.
    pub fn new(planner: RoutePlanner, transport: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            planner,
            inputs: InputPorts::new(transport, false)?,
            outputs: OutputPorts::new(transport)?,
        })
    }

    /// Continues a previous incarnation's tour ([`RoutePlanner::with_resume`]).
    pub fn with_resume(mut self, resume: ResumePoint) -> Self {
        self.planner = self.planner.with_resume(resume);
        self
    }

    /// One step at executive time `now_ns`: the latest message of each input, the planner's step,
    /// its outputs published, then every publisher's connections updated, so that the latched
    /// `plan` (sent only on change) reaches a subscriber that appeared since (a restarted
    /// rt-core). Reads no clock; allocates nothing after the first step.
    pub fn step(&mut self, now_ns: u64) -> Result<(), TransportError> {
        let latest = self.inputs.latest()?;
        let out = self.planner.step(now_ns, latest.inputs());
        self.outputs.send(out)?;
        self.outputs.update_connections()
    }

    /// What the last step published (for recording).
    pub fn outputs(&self) -> &PlannerOutputs {
        self.planner.outputs()
    }

    /// The planner node.
    pub fn planner(&self) -> &RoutePlanner {
        &self.planner
    }
}

/// The planner in one of its two modes, as the executives step it.
pub enum PlannerProcess<Tr: Transport> {
    /// Following a fixed route (repeatable runs, `--route`); boxed, as the other, so the enum
    /// stays small (each holds a scan and its messages).
    Route(Box<RouteProcess<Tr>>),
    /// Exploring: SLAM and iRotate.
    Explore(Box<ActiveProcess<Tr>>),
}

impl<Tr: Transport> PlannerProcess<Tr> {
    /// One step at executive time `now_ns`.
    pub fn step(&mut self, now_ns: u64) -> Result<(), TransportError> {
        match self {
            Self::Route(p) => p.step(now_ns),
            Self::Explore(p) => p.step(now_ns),
        }
    }

    /// What the last step published (for recording).
    pub fn outputs(&self) -> &PlannerOutputs {
        match self {
            Self::Route(p) => p.outputs(),
            Self::Explore(p) => p.outputs(),
        }
    }

    /// Whether the planner has nothing left to do: the route's last waypoint reached, or
    /// exploration complete after recovery.
    pub fn done(&self) -> bool {
        match self {
            Self::Route(p) => p.planner().done(),
            Self::Explore(p) => p.planner().finished().is_some(),
        }
    }
}
