//! The exploring planner on a transport: its ports and one executive step, the same under the
//! in-process lockstep executive, the multi-process lockstep barrier and the real-time loop of
//! the `planner` binary.

use publishers::msg::camera::CameraFrame;
use publishers::msg::control::ControlStatus;
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use publishers::topic;
use publishers::transport::{Publisher, Subscriber, Transport, TransportError};

use super::node::{ActiveInputs, ActiveOutputs, ActivePlanner};

/// The exploring planner with its subscribers (`scan`, `state`, `control/status`, `camera`) and
/// publishers (`plan`, `obstacles`, `headings`, `diagnostics`, `odom/icp`, `loc/fix`).
pub struct ActiveProcess<Tr: Transport> {
    planner: ActivePlanner,
    scan: Tr::Subscriber<Scan>,
    state: Tr::Subscriber<State>,
    status: Tr::Subscriber<ControlStatus>,
    camera: Tr::Subscriber<CameraFrame>,
    plan: Tr::Publisher<Plan>,
    obstacles: Tr::Publisher<Obstacles>,
    headings: Tr::Publisher<Headings>,
    diagnostics: Tr::Publisher<Diagnostics>,
    icp: Tr::Publisher<IcpOdometry>,
    fix: Tr::Publisher<LocFix>,
}

impl<Tr: Transport> ActiveProcess<Tr> {
    pub fn new(planner: ActivePlanner, transport: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            planner,
            scan: transport.subscriber(topic::SCAN)?,
            state: transport.subscriber(topic::STATE)?,
            status: transport.subscriber(topic::CONTROL_STATUS)?,
            camera: transport.subscriber(topic::CAMERA)?,
            plan: transport.publisher(topic::PLAN)?,
            obstacles: transport.publisher(topic::OBSTACLES)?,
            headings: transport.publisher(topic::HEADINGS)?,
            diagnostics: transport.publisher(topic::DIAGNOSTICS)?,
            icp: transport.publisher(topic::ODOM_ICP)?,
            fix: transport.publisher(topic::LOC_FIX)?,
        })
    }

    /// One step at executive time `now_ns`: the latest message of each input, the planner's
    /// step, its outputs published, then every publisher's connections updated so the latched
    /// `plan` reaches a subscriber that appeared since. Reads no clock.
    pub fn step(&mut self, now_ns: u64) -> Result<(), TransportError> {
        let scan = self.scan.latest()?;
        let state = self.state.latest()?;
        let status = self.status.latest()?;
        let camera = self.camera.latest()?;
        let out = self.planner.step(
            now_ns,
            ActiveInputs {
                scan: scan.as_ref(),
                state: state.as_ref(),
                status: status.as_ref(),
                camera: camera.as_ref(),
            },
        );
        if let Some(m) = &out.icp {
            self.icp.send(m)?;
        }
        if let Some(m) = &out.fix {
            self.fix.send(m)?;
        }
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
        self.icp.update_connections()?;
        self.fix.update_connections()?;
        Ok(())
    }

    /// What the last step published (for recording).
    pub fn outputs(&self) -> &ActiveOutputs {
        self.planner.outputs()
    }

    pub fn planner(&self) -> &ActivePlanner {
        &self.planner
    }

    pub fn planner_mut(&mut self) -> &mut ActivePlanner {
        &mut self.planner
    }
}
