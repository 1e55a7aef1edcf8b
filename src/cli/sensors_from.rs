//! `swivel run --sensors-from RUN_DIR`: what a sensor replay takes from the recorded run (its
//! configuration, where its log starts, how long it plays), checked before any process starts.

use std::path::{Path, PathBuf};

use model::world::StartPose;
use publishers::msg::ground_truth::GroundTruth;
use sim_bridge::recording::SimTopic;
use sim_bridge::replay::load_recorded_run;

use super::scene::{Scene, SceneArgs};

/// Above this the camera does not start where rt-core's camera estimate starts (at 0), rad: half
/// an encoder tick (0.36°).
const CAMERA_ANGLE_TOLERANCE: f64 = 0.5 * 0.36 * std::f64::consts::PI / 180.0;

/// A recorded run to play the sensors of.
#[derive(Debug)]
pub struct SensorReplay {
    pub dir: PathBuf,
    /// The recorded run's resolved configuration, if it left one.
    config: Option<PathBuf>,
    /// Its first ground truth: where the log starts.
    first_truth: Option<GroundTruth>,
    /// Recorded time from the first played message to the last, s.
    pub span_s: f64,
    /// What to tell the user before the run starts: damaged files, notes.
    pub notes: Vec<String>,
}

impl SensorReplay {
    /// Reads the recordings of `dir` (the player reads them again; this makes a bad one an error
    /// of `swivel run` before anything starts).
    pub fn open(dir: &Path) -> Result<Self, String> {
        let recorded = load_recorded_run(dir).map_err(|e| e.to_string())?;
        let mut notes: Vec<String> = recorded.damage.iter().map(ToString::to_string).collect();
        let first_truth = recorded
            .schedule
            .first(SimTopic::GroundTruth)
            .map(|e| bytemuck::pod_read_unaligned::<GroundTruth>(&e.payload));
        match &first_truth {
            Some(g) if g.camera_angle.abs() > CAMERA_ANGLE_TOLERANCE => notes.push(format!(
                "the log starts with the camera at {:.3} rad; rt-core starts its camera estimate at \
                 0 and the joint encoder corrects it",
                g.camera_angle
            )),
            Some(_) => {}
            None => notes.push(
                "the recording has no ground truth: the odometry frame starts at --start (or the \
                 world's start), and the run cannot be scored"
                    .to_owned(),
            ),
        }
        let config = Some(dir.join("config.toml")).filter(|p| p.is_file());
        if config.is_none() {
            notes.push(format!(
                "{} has no config.toml: rt-core and the planner run on the configuration given here",
                dir.display()
            ));
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            config,
            first_truth,
            span_s: recorded.schedule.span_from_ns(0) as f64 * 1e-9,
            notes,
        })
    }

    /// The scene of the replay: the recorded run's configuration first, the files given on the
    /// command line over it.
    pub fn scene_args(&self, args: &SceneArgs) -> Result<SceneArgs, String> {
        if self.first_truth.is_some() && args.start.is_some() {
            return Err(
                "--start and --sensors-from exclude each other: the run starts where the \
                        recording's ground truth starts"
                    .to_owned(),
            );
        }
        let mut args = args.clone();
        if let Some(config) = &self.config {
            args.configs.insert(0, config.clone());
        }
        Ok(args)
    }

    /// Where the odometry frame starts: the first recorded ground truth's pose, which must be a
    /// valid start in the scene's world (else the world is not the recorded one); without a
    /// ground truth, the scene's start.
    pub fn start(&self, scene: &Scene) -> Result<StartPose, String> {
        let Some(g) = &self.first_truth else {
            return Ok(scene.start);
        };
        let pose = StartPose {
            x: g.pose[0],
            y: g.pose[1],
            yaw: g.pose[2],
        };
        scene.world.start_pose(Some(pose)).map_err(|e| {
            format!(
                "the recording starts at ({:.3}, {:.3}), which is no start in this world ({e}): \
                 give the recorded run's --world",
                pose.x, pose.y
            )
        })
    }
}
