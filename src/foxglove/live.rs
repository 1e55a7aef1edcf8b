//! `swivel run --foxglove [ADDR]`: the run as it happens, served to Foxglove by the SDK's
//! WebSocket server, from a thread of the supervisor that subscribes to the run's topics over
//! iceoryx2 like any other consumer.
//!
//! rt-core does not know the view exists: the view is one more subscriber on topics whose
//! services admit a monitor (`publishers::topic::ServiceSizing::max_subscribers`), with safe
//! overflow, so a slow or stalled view loses its own oldest samples (counted in its report) and
//! never holds a publisher back. Its channels are the export's ([`super::export`]), converted by
//! the same functions ([`super::convert`]), logged at their messages' stamps:
//! `/tf`, `/state/pose`, `/state/merged`, `/ground_truth/pose`, `/scan`, `/plan`, `/obstacles`,
//! `/headings`, `/cmd/motors`, `/control/status`, `/diagnostics`, and `/map`.
//!
//! `/map` grows as the run goes: the camera's depth rays (`camera`, cut and thinned as the planner
//! does, `planner::slam::map_rays`) inserted at the merged estimate (x_sum, the camera pose SLAM
//! is fed) into a log-odds grid of the planner's own size and parameters (`[planner.grid]`,
//! RTAB-Map's Grid from the camera, reference `original-implementation.md` §5), sent once a
//! second. It is the map at the estimate, without the loop-closure corrections the planner's
//! graph applies; the planner's optimised map is the export's `/map`.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use foxglove::messages::{FrameTransform, Grid, LaserScan, PoseInFrame, PosesInFrame, SceneUpdate};
use foxglove::{Channel, Context, Encode, WebSocketServer, WebSocketServerHandle};
use planner::mapping::{LogOddsGrid, LogOddsParams};
use planner::slam::map_rays::map_rays;
use publishers::Message;
use publishers::msg::camera::CameraFrame;
use publishers::msg::state::State;
use publishers::topic::{self, Topic};
use publishers::transport::ipc::IpcTransport;
use publishers::transport::{RunId, Subscriber, Transport};
use serde::Serialize;
use thiserror::Error;

use super::convert::{self, TruthPose};
use super::records;

/// Where the view listens unless told otherwise: loopback, Foxglove's default port.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";
/// How often the view looks for new messages: well under a frame of Foxglove's, and cheap.
const POLL: Duration = Duration::from_millis(10);
/// How often the growing map is sent.
const MAP_PERIOD: Duration = Duration::from_secs(1);
/// Messages taken off one topic per poll at most, so one flooding topic cannot starve the rest.
const DRAIN_MAX: usize = 4096;

/// Why the live view could not start.
#[derive(Debug, Error)]
pub enum LiveError {
    #[error("--foxglove {addr}: cannot serve there: {source}")]
    Bind {
        addr: SocketAddr,
        source: foxglove::FoxgloveError,
    },
    #[error("--foxglove: cannot start the view's thread: {0}")]
    Thread(std::io::Error),
}

/// What the view saw, per channel, when it stopped.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LiveReport {
    /// Messages logged per channel (sent to every subscribed client).
    pub logged: std::collections::BTreeMap<&'static str, u64>,
    /// Samples the view's subscribers lost to overflow (it fell behind; the run did not), per
    /// topic. Not counted for `diagnostics`: three processes publish it, each with its own
    /// sequence, so its gaps are not losses.
    pub dropped: std::collections::BTreeMap<&'static str, u64>,
    /// Topics it could not subscribe to, with the reason.
    pub unavailable: Vec<String>,
}

/// A running live view; [`LiveView::stop`] ends it.
pub struct LiveView {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<LiveReport>>,
    server: Option<WebSocketServerHandle>,
    addr: SocketAddr,
}

impl LiveView {
    /// Serves run `run` on `addr` (port 0: any free port, see [`LiveView::addr`]); `config` and
    /// the start pose `start` size the growing map as the planner sizes its own.
    pub fn start(
        run: &RunId,
        addr: SocketAddr,
        config: &model::config::Config,
        start: [f64; 3],
    ) -> Result<Self, LiveError> {
        let ctx = Context::new();
        let server = WebSocketServer::new()
            .name("swivel")
            .bind(addr.ip().to_string(), addr.port())
            .context(&ctx)
            .start_blocking()
            .map_err(|source| LiveError::Bind { addr, source })?;
        let bound = SocketAddr::new(addr.ip(), server.port());
        let stop = Arc::new(AtomicBool::new(false));
        let (run, world) = (run.clone(), MapSettings::of(config, start));
        let thread = std::thread::Builder::new()
            .name("foxglove-live".to_owned())
            .spawn({
                let stop = stop.clone();
                move || serve(&run, &ctx, world, &stop)
            })
            .map_err(LiveError::Thread)?;
        Ok(LiveView {
            stop,
            thread: Some(thread),
            server: Some(server),
            addr: bound,
        })
    }

    /// The address the server listens on (the port it was given, or the one it got for 0).
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Stops the thread and the server; what the view logged.
    pub fn stop(mut self) -> LiveReport {
        self.shut_down().unwrap_or_default()
    }

    /// Raises the stop flag, joins the thread and stops the server (once; later calls do
    /// nothing and give `None`).
    fn shut_down(&mut self) -> Option<LiveReport> {
        self.stop.store(true, Ordering::Relaxed);
        let report = self.thread.take().and_then(|t| t.join().ok());
        if let Some(server) = self.server.take() {
            server.stop().wait_blocking();
        }
        report
    }
}

impl Drop for LiveView {
    fn drop(&mut self) {
        self.shut_down();
    }
}

/// The growing map's geometry and parameters: the planner's (`planner::slam::backend`).
#[derive(Debug, Clone, Copy)]
struct MapSettings {
    min: [f64; 2],
    max: [f64; 2],
    cell_size: f64,
    range_max: f64,
    params: LogOddsParams,
}

impl MapSettings {
    fn of(config: &model::config::Config, start: [f64; 3]) -> Self {
        let grid = &config.planner.grid;
        let half = 0.5 * grid.map_size;
        MapSettings {
            min: [start[0] - half, start[1] - half],
            max: [start[0] + half, start[1] + half],
            cell_size: grid.cell_size,
            range_max: grid.range_max,
            params: LogOddsParams {
                prob_hit: grid.prob_hit,
                prob_miss: grid.prob_miss,
                clamp_min: grid.clamp_min,
                clamp_max: grid.clamp_max,
                occupied_thresh: grid.occupancy_threshold,
            },
        }
    }
}

/// One channel of the view and its message count.
struct Out<M: Encode> {
    channel: Channel<M>,
    topic: &'static str,
    logged: u64,
}

impl<M: Encode> Out<M> {
    fn new(ctx: &Arc<Context>, topic: &'static str) -> Self {
        Out {
            channel: ctx.channel_builder(topic).build(),
            topic,
            logged: 0,
        }
    }

    fn log(&mut self, stamp_ns: u64, message: &M) {
        self.channel.log_with_time(message, stamp_ns);
        self.logged += 1;
    }
}

/// A subscription of the view, or why there is none.
struct In<S> {
    subscriber: Option<S>,
}

fn subscribe<T: Message>(
    transport: &IpcTransport,
    topic: Topic<T>,
    unavailable: &mut Vec<String>,
) -> In<<IpcTransport as Transport>::Subscriber<T>> {
    match transport.subscriber(topic) {
        Ok(s) => In {
            subscriber: Some(s),
        },
        Err(e) => {
            unavailable.push(format!("{}: {e}", topic.name));
            In { subscriber: None }
        }
    }
}

impl<S> In<S> {
    /// Every waiting message, up to [`DRAIN_MAX`], handed to `read`.
    fn drain<T: Message>(&mut self, read: impl FnMut(&T))
    where
        S: Subscriber<T>,
    {
        if let Some(s) = &mut self.subscriber {
            // A transport error on one topic leaves the others served; the next poll retries.
            let _ = s.drain(DRAIN_MAX, read);
        }
    }

    fn dropped<T: Message>(&self) -> u64
    where
        S: Subscriber<T>,
    {
        self.subscriber.as_ref().map_or(0, |s| s.stats().dropped)
    }
}

/// The view's loop: subscribe, then until `stop`, move every new message to its channel.
fn serve(run: &RunId, ctx: &Arc<Context>, world: MapSettings, stop: &AtomicBool) -> LiveReport {
    let mut report = LiveReport::default();
    let transport = match IpcTransport::new(run, "swivel-view") {
        Ok(t) => t,
        Err(e) => {
            report.unavailable.push(format!("every topic: {e}"));
            return report;
        }
    };
    let u = &mut report.unavailable;
    let mut state_in = subscribe(&transport, topic::STATE, u);
    let mut truth_in = subscribe(&transport, topic::GROUND_TRUTH, u);
    let mut scan_in = subscribe(&transport, topic::SCAN, u);
    let mut camera_in = subscribe(&transport, topic::CAMERA, u);
    let mut plan_in = subscribe(&transport, topic::PLAN, u);
    let mut obstacles_in = subscribe(&transport, topic::OBSTACLES, u);
    let mut headings_in = subscribe(&transport, topic::HEADINGS, u);
    let mut motors_in = subscribe(&transport, topic::CMD_MOTORS, u);
    let mut status_in = subscribe(&transport, topic::CONTROL_STATUS, u);
    let mut diagnostics_in = subscribe(&transport, topic::DIAGNOSTICS, u);

    let mut tf: Out<FrameTransform> = Out::new(ctx, "/tf");
    let mut state_pose: Out<PoseInFrame> = Out::new(ctx, "/state/pose");
    let mut merged_pose: Out<PoseInFrame> = Out::new(ctx, "/state/merged");
    let mut truth_pose: Out<PoseInFrame> = Out::new(ctx, "/ground_truth/pose");
    let mut scan: Out<LaserScan> = Out::new(ctx, "/scan");
    let mut plan: Out<PosesInFrame> = Out::new(ctx, "/plan");
    let mut obstacles: Out<SceneUpdate> = Out::new(ctx, "/obstacles");
    let mut headings: Out<records::Headings> = Out::new(ctx, "/headings");
    let mut motors: Out<records::MotorCommand> = Out::new(ctx, "/cmd/motors");
    let mut status: Out<records::ControlStatus> = Out::new(ctx, "/control/status");
    let mut diagnostics: Out<records::Diagnostics> = Out::new(ctx, "/diagnostics");
    let mut map: Out<Grid> = Out::new(ctx, "/map");

    let mut grid = LogOddsGrid::covering(world.min, world.max, world.cell_size, world.params)
        .map_err(|e| report.unavailable.push(format!("/map: {e}")))
        .ok();
    let mut last_state: Option<State> = None;
    // The newest camera frame of a poll (boxed: a frame is 12 kB), and whether it is unused.
    let mut newest_frame: Box<CameraFrame> = Box::new(bytemuck::Zeroable::zeroed());
    let mut frame_waiting = false;
    let mut last_stamp = 0u64;
    let mut map_due = Instant::now() + MAP_PERIOD;
    let mut map_changed = false;

    while !stop.load(Ordering::Relaxed) {
        state_in.drain(|s: &State| {
            let t = s.header.stamp_ns;
            for m in convert::state_transforms(s) {
                tf.log(t, &m);
            }
            state_pose.log(t, &convert::state_pose(s));
            merged_pose.log(t, &convert::merged_pose(s));
            last_state = Some(*s);
            last_stamp = last_stamp.max(t);
        });
        truth_in.drain(|g| {
            let g = TruthPose::from(g);
            for m in convert::truth_transforms(&g) {
                tf.log(g.stamp_ns, &m);
            }
            truth_pose.log(g.stamp_ns, &convert::truth_pose(&g));
        });
        scan_in.drain(|s| scan.log(s.header.stamp_ns, &convert::scan(s)));
        plan_in.drain(|p| plan.log(p.header.stamp_ns, &convert::plan(p)));
        obstacles_in.drain(|o| obstacles.log(o.header.stamp_ns, &convert::obstacles(o)));
        headings_in.drain(|h| headings.log(h.header.stamp_ns, &convert::headings(h)));
        motors_in.drain(|c| motors.log(c.header.stamp_ns, &convert::motor_command(c)));
        status_in.drain(|s| status.log(s.header.stamp_ns, &convert::control_status(s)));
        diagnostics_in.drain(|d: &publishers::msg::diagnostics::Diagnostics| {
            diagnostics.log(d.header.stamp_ns, &convert::diagnostics(d))
        });
        // Only the newest frame of a poll goes into the map: a lockstep run can outpace the
        // ray casting, and the map only needs to keep up with the eye.
        camera_in.drain(|f: &CameraFrame| {
            *newest_frame = *f;
            frame_waiting = true;
        });
        if let (Some(g), true, Some(s)) = (&mut grid, frame_waiting, &last_state) {
            frame_waiting = false;
            // The newest frame at the newest estimate of the same poll: close in time, not
            // matched by stamp (a viewer's map, not the planner's).
            let rays = map_rays(&newest_frame, world.cell_size, world.range_max);
            if g.insert_frame(s.merged_pose, &rays).is_ok() {
                map_changed = true;
            }
        }
        if Instant::now() >= map_due {
            map_due += MAP_PERIOD;
            if let Some(g) = grid.as_ref().filter(|_| map_changed) {
                map.log(
                    last_stamp,
                    &convert::grid(&g.to_occupancy_grid(), last_stamp),
                );
                map_changed = false;
            }
        }
        std::thread::sleep(POLL);
    }

    report.dropped = [
        (topic::STATE.name, state_in.dropped()),
        (topic::GROUND_TRUTH.name, truth_in.dropped()),
        (topic::SCAN.name, scan_in.dropped()),
        (topic::CAMERA.name, camera_in.dropped()),
        (topic::PLAN.name, plan_in.dropped()),
        (topic::OBSTACLES.name, obstacles_in.dropped()),
        (topic::HEADINGS.name, headings_in.dropped()),
        (topic::CMD_MOTORS.name, motors_in.dropped()),
        (topic::CONTROL_STATUS.name, status_in.dropped()),
    ]
    .into_iter()
    .collect();
    report.logged = [
        (tf.topic, tf.logged),
        (state_pose.topic, state_pose.logged),
        (merged_pose.topic, merged_pose.logged),
        (truth_pose.topic, truth_pose.logged),
        (scan.topic, scan.logged),
        (plan.topic, plan.logged),
        (obstacles.topic, obstacles.logged),
        (headings.topic, headings.logged),
        (motors.topic, motors.logged),
        (status.topic, status.logged),
        (diagnostics.topic, diagnostics.logged),
        (map.topic, map.logged),
    ]
    .into_iter()
    .collect();
    report
}
