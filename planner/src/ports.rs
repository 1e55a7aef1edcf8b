//! The ports both planner modes have on a transport: the subscribers `scan`, `state` and
//! `control/status` (and `camera`, exploring), and the publishers `plan`, `obstacles`, `headings`
//! and `diagnostics`, each set read or sent in that order.

use publishers::msg::camera::CameraFrame;
use publishers::msg::control::ControlStatus;
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use publishers::topic;
use publishers::transport::{Publisher, Subscriber, Transport, TransportError};

use crate::node::{PlannerInputs, PlannerOutputs};

/// The subscribers `scan`, `state`, `control/status` and, exploring, `camera`.
pub(crate) struct InputPorts<Tr: Transport> {
    scan: Tr::Subscriber<Scan>,
    state: Tr::Subscriber<State>,
    status: Tr::Subscriber<ControlStatus>,
    camera: Option<Tr::Subscriber<CameraFrame>>,
}

/// The latest message on each of them (`None`: nothing new, or no such input).
pub(crate) struct Latest {
    scan: Option<Scan>,
    state: Option<State>,
    status: Option<ControlStatus>,
    camera: Option<CameraFrame>,
}

impl Latest {
    /// The node's inputs.
    pub fn inputs(&self) -> PlannerInputs<'_> {
        PlannerInputs {
            scan: self.scan.as_ref(),
            state: self.state.as_ref(),
            status: self.status.as_ref(),
            camera: self.camera.as_ref(),
        }
    }
}

impl<Tr: Transport> InputPorts<Tr> {
    /// The subscribers, with `camera` if `with_camera`.
    pub fn new(transport: &Tr, with_camera: bool) -> Result<Self, TransportError> {
        Ok(Self {
            scan: transport.subscriber(topic::SCAN)?,
            state: transport.subscriber(topic::STATE)?,
            status: transport.subscriber(topic::CONTROL_STATUS)?,
            camera: match with_camera {
                true => Some(transport.subscriber(topic::CAMERA)?),
                false => None,
            },
        })
    }

    /// The latest message of each input.
    pub fn latest(&mut self) -> Result<Latest, TransportError> {
        Ok(Latest {
            scan: self.scan.latest()?,
            state: self.state.latest()?,
            status: self.status.latest()?,
            camera: match &mut self.camera {
                Some(camera) => camera.latest()?,
                None => None,
            },
        })
    }
}

/// The publishers `plan`, `obstacles`, `headings` and `diagnostics`.
pub(crate) struct OutputPorts<Tr: Transport> {
    plan: Tr::Publisher<Plan>,
    obstacles: Tr::Publisher<Obstacles>,
    headings: Tr::Publisher<Headings>,
    diagnostics: Tr::Publisher<Diagnostics>,
}

impl<Tr: Transport> OutputPorts<Tr> {
    pub fn new(transport: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            plan: transport.publisher(topic::PLAN)?,
            obstacles: transport.publisher(topic::OBSTACLES)?,
            headings: transport.publisher(topic::HEADINGS)?,
            diagnostics: transport.publisher(topic::DIAGNOSTICS)?,
        })
    }

    /// Sends what `out` has on these four topics.
    pub fn send(&mut self, out: &PlannerOutputs) -> Result<(), TransportError> {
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
        Ok(())
    }

    /// Updates every publisher's connections, so that the latched `plan` (sent only on change)
    /// reaches a subscriber that appeared since.
    pub fn update_connections(&mut self) -> Result<(), TransportError> {
        self.plan.update_connections()?;
        self.obstacles.update_connections()?;
        self.headings.update_connections()?;
        self.diagnostics.update_connections()
    }
}
