//! The in-process lockstep executive (DESIGN §2): the simulation, control and planner nodes on one
//! thread over the in-process transport, stepped at the instants and in the order the multi-process
//! lockstep run uses (1 ms physics steps; at each, sim → rt-core → planner, each only when
//! [`StepSchedule`] says it is due), so that both give bit-identical control outputs. With
//! [`LockstepRun::record`] the simulator's and the planner's topics are recorded as their processes
//! record them, to the same bytes.

use model::config::Config;
use model::world::{StartPose, World};
use planner::active::{ActivePlanner, ActivePlannerError, ActiveProcess};
use planner::obstacles::ObstacleError;
use planner::process::{PlannerProcess, RouteProcess};
use planner::recording::PlannerRecording;
use planner::route::Route;
use planner::route_mode::RoutePlanner;
use publishers::lockstep::{MemberId, PHYSICS_STEP_NS, StepSchedule};
use publishers::msg::ground_truth::GroundTruth;
use publishers::recorder::RecordingError;
use publishers::transport::local::LocalTransport;
use publishers::transport::{RunId, TransportError};
use rt_core::executive::{ControlLoop, TickRecord, TickRecorder};
use rt_core::node::{ControlNode, ControlNodeError};
use sim_bridge::process::{SimProcess, SimProcessError};
use sim_bridge::recording::SimRecorder;
use sim_bridge::{SimError, SimNode};
use thiserror::Error;

/// Why a lockstep run could not be built or stepped.
#[derive(Debug, Error)]
pub enum LockstepError {
    #[error("simulator: {0}")]
    Sim(#[from] SimError),
    #[error("simulator: {0}")]
    SimStep(#[from] SimProcessError),
    #[error("control node: {0}")]
    Control(#[from] ControlNodeError),
    #[error("planner: {0}")]
    Planner(#[from] ActivePlannerError),
    #[error("planner: {0}")]
    RoutePlanner(#[from] ObstacleError),
    #[error("{0}")]
    Transport(#[from] TransportError),
    #[error("recording: {0}")]
    Recording(#[from] RecordingError),
}

/// What the planner node does in a run.
#[derive(Debug, Clone)]
pub enum PlannerMode {
    /// Follow this route (route mode).
    Route(Route),
    /// Explore: SLAM and iRotate.
    Explore,
}

/// What one physics step produced that a caller may want to keep.
#[derive(Debug, Clone, Copy)]
pub struct StepOutput {
    /// The sim's ground truth, when one was due.
    pub ground_truth: Option<GroundTruth>,
    /// The control tick, when the control node was due.
    pub control: Option<TickRecord>,
}

/// The three nodes on one in-process transport.
pub struct LockstepRun {
    sim: SimProcess<LocalTransport>,
    control: ControlLoop<LocalTransport>,
    planner: PlannerProcess<LocalTransport>,
    planner_recording: Option<PlannerRecording>,
    schedule: StepSchedule,
    now_ns: u64,
    /// The run's topics, for an observer's subscriber (the estimator check of `swivel explore`).
    transport: LocalTransport,
}

impl LockstepRun {
    /// The run in `world` from `start` with `config`, the planner in `mode`, and the sim's noise
    /// (and the explorer's random choices) from `seed`; the control ticks go to `recorder` if
    /// given (losslessly: the run waits for the writer).
    pub fn new(
        config: &Config,
        world: &World,
        start: StartPose,
        seed: u64,
        mode: PlannerMode,
        recorder: Option<TickRecorder>,
    ) -> Result<Self, LockstepError> {
        let transport = LocalTransport::new(&RunId::new("lockstep")?);
        // The same construction order as the processes: each node's ports exist before the first
        // step, so no early message is lost.
        let sim = SimProcess::new(SimNode::new(config, world, start, seed)?, &transport)?;
        let node = ControlNode::new(config, [start.x, start.y, start.yaw], 0.0)?;
        let mut control = ControlLoop::new(config, node, &transport, recorder)?;
        control.set_lossless_recording(true);
        let planner = match mode {
            PlannerMode::Route(route) => {
                let node = RoutePlanner::new(config, route)?;
                PlannerProcess::Route(Box::new(RouteProcess::new(node, &transport)?))
            }
            PlannerMode::Explore => {
                let node = ActivePlanner::new(config, [start.x, start.y, start.yaw], seed)?;
                PlannerProcess::Explore(Box::new(ActiveProcess::new(node, &transport)?))
            }
        };
        Ok(Self {
            sim,
            control,
            planner,
            planner_recording: None,
            schedule: StepSchedule::new(config.rt.loop_rate_hz),
            now_ns: 0,
            transport,
        })
    }

    /// Records every step from now on: the simulator's topics and commands to `sim` (give it a
    /// lossless one: the run then waits for its writer), the planner's to `planner`.
    pub fn record(&mut self, sim: Option<SimRecorder>, planner: Option<PlannerRecording>) {
        if let Some(sim) = sim {
            self.sim.record_to(sim);
        }
        self.planner_recording = planner;
    }

    /// Ends the simulator's and the planner's recordings, finishing their files.
    pub fn finish_recordings(&mut self) -> Result<(), LockstepError> {
        if let Some(sim) = self.sim.take_recorder() {
            sim.finish()?;
        }
        if let Some(planner) = self.planner_recording.take() {
            planner.finish()?;
        }
        Ok(())
    }

    /// Advances the run by one physics step.
    pub fn step(&mut self) -> Result<StepOutput, LockstepError> {
        self.now_ns += PHYSICS_STEP_NS;
        let now_ns = self.now_ns;
        let ground_truth = self.sim.step(now_ns)?.ground_truth;
        let control = self
            .schedule
            .due(MemberId::Control, now_ns)
            .then(|| self.control.step_simulated(now_ns));
        if self.schedule.due(MemberId::Planner, now_ns) {
            self.planner.step(now_ns)?;
            if let Some(r) = &mut self.planner_recording {
                r.record(self.planner.outputs())?;
            }
        }
        Ok(StepOutput {
            ground_truth,
            control,
        })
    }

    pub fn sim(&self) -> &SimProcess<LocalTransport> {
        &self.sim
    }

    pub fn control(&self) -> &ControlLoop<LocalTransport> {
        &self.control
    }

    pub fn planner(&self) -> &PlannerProcess<LocalTransport> {
        &self.planner
    }

    pub fn planner_mut(&mut self) -> &mut PlannerProcess<LocalTransport> {
        &mut self.planner
    }

    /// The run's in-process topics: an observer subscribes here before the first step.
    pub fn transport(&self) -> &LocalTransport {
        &self.transport
    }

    /// Simulated time, ns.
    pub fn now_ns(&self) -> u64 {
        self.now_ns
    }
}
