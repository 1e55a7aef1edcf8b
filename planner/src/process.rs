//! The planner node on a transport: the route-mode planner's ports and one executive step
//! ([`RouteProcess`]), the same under the in-process lockstep executive
//! ([`LocalTransport`](publishers::transport::local)), the multi-process lockstep barrier and the
//! real-time loop of the `planner` binary (iceoryx2); and [`PlannerProcess`], either mode behind
//! one step for the executives.

use publishers::msg::control::ControlStatus;
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use publishers::topic;
use publishers::transport::{Publisher, Subscriber, Transport, TransportError};

use crate::active::ActiveProcess;
use crate::route_mode::{ResumePoint, RouteInputs, RouteOutputs, RoutePlanner};

/// The route-mode planner with its subscribers (`scan`, `state`, `control/status`) and publishers
/// (`plan`, `obstacles`, `headings`, `diagnostics`).
pub struct RouteProcess<Tr: Transport> {
    planner: RoutePlanner,
    scan: Tr::Subscriber<Scan>,
    state: Tr::Subscriber<State>,
    status: Tr::Subscriber<ControlStatus>,
    plan: Tr::Publisher<Plan>,
    obstacles: Tr::Publisher<Obstacles>,
    headings: Tr::Publisher<Headings>,
    diagnostics: Tr::Publisher<Diagnostics>,
}

impl<Tr: Transport> RouteProcess<Tr> {
    /// `planner` with its ports on `transport`.
    pub fn new(planner: RoutePlanner, transport: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            planner,
            scan: transport.subscriber(topic::SCAN)?,
            state: transport.subscriber(topic::STATE)?,
            status: transport.subscriber(topic::CONTROL_STATUS)?,
            plan: transport.publisher(topic::PLAN)?,
            obstacles: transport.publisher(topic::OBSTACLES)?,
            headings: transport.publisher(topic::HEADINGS)?,
            diagnostics: transport.publisher(topic::DIAGNOSTICS)?,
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
        let scan = self.scan.latest()?;
        let state = self.state.latest()?;
        let status = self.status.latest()?;
        let out = self.planner.step(
            now_ns,
            RouteInputs {
                scan: scan.as_ref(),
                state: state.as_ref(),
                status: status.as_ref(),
            },
        );
        if let Some(m) = &out.plan {
            self.plan.send(m)?;
        }
        if let Some(m) = &out.obstacles {
            self.obstacles.send(m)?;
        }
        if let Some(m) = &out.headings {
            self.headings.send(m)?;
        }
        if let Some(m) = &out.diagnostics {
            self.diagnostics.send(m)?;
        }
        self.plan.update_connections()?;
        self.obstacles.update_connections()?;
        self.headings.update_connections()?;
        self.diagnostics.update_connections()?;
        Ok(())
    }

    /// What the last step published (for recording).
    pub fn outputs(&self) -> &RouteOutputs {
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

    /// Whether the planner has nothing left to do: the route's last waypoint reached, or
    /// exploration complete after recovery.
    pub fn done(&self) -> bool {
        match self {
            Self::Route(p) => p.planner().done(),
            Self::Explore(p) => p.planner().finished().is_some(),
        }
    }
}
