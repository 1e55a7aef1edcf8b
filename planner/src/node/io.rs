//! What a planner node's step takes and gives, whichever the mode: the latest message of each
//! input, and what to publish. Route mode ignores `camera` (it does not subscribe to it) and never
//! fills `odom/icp` or `loc/fix`.

use publishers::msg::camera::CameraFrame;
use publishers::msg::control::ControlStatus;
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;

/// The latest message on each input this step (`None`: nothing new).
#[derive(Debug, Clone, Copy, Default)]
pub struct PlannerInputs<'a> {
    pub scan: Option<&'a Scan>,
    pub state: Option<&'a State>,
    pub status: Option<&'a ControlStatus>,
    pub camera: Option<&'a CameraFrame>,
}

/// What to publish after a step (`None`: nothing on that topic this step).
#[derive(Debug, Clone, Default)]
pub struct PlannerOutputs {
    pub plan: Option<Plan>,
    pub obstacles: Option<Obstacles>,
    pub headings: Option<Headings>,
    pub diagnostics: Option<Diagnostics>,
    pub icp: Option<IcpOdometry>,
    pub fix: Option<LocFix>,
}
