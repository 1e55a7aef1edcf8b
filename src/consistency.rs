//! The estimator check of an exploring run (issue 17): every published `state` against the
//! ground truth at its stamp, through `eval`'s NEES tracks, written as
//! `estimator_consistency.json` for `metrics.json`. `swivel explore` collects the states from a
//! subscriber as the run goes; `swivel run` reads them back from rt-core's recording. Both pair
//! them with the truth here, so the two executives write the same file.
//!
//! Observing only subscribes: the nodes, their topics and the control hash are untouched.

use std::path::Path;

use eval::{ConsistencyTrack, EstimateSample, EstimatorConsistency, TrueSample};
use publishers::Message;
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::state::State;
use publishers::recorder::{Recording, incarnation_file};
use publishers::topic;
use publishers::transport::local::LocalTransport;
use publishers::transport::{Subscriber, Transport, TransportError};

/// Largest |stamp difference| at which a state is compared with a truth sample, ns (half the
/// 100 Hz truth period).
const MAX_PAIRING_NS: u64 = 5_000_000;

/// A published estimate: its stamp and what the check compares.
#[derive(Debug, Clone, Copy)]
pub struct StampedEstimate {
    pub stamp_ns: u64,
    pub estimate: EstimateSample,
}

impl StampedEstimate {
    pub fn from_state(s: &State) -> Self {
        Self {
            stamp_ns: s.header.stamp_ns,
            estimate: EstimateSample {
                robot_pose: s.robot_pose,
                robot_pose_cov: s.robot_pose_cov,
                camera_angle: s.camera_angle,
                camera_angle_var: s.camera_angle_var,
                camera_heading_var: s.merged_pose_cov[8],
                robot_twist: s.robot_twist,
                robot_twist_cov: s.robot_twist_cov,
                camera_rate: s.camera_rate,
                camera_rate_var: s.camera_rate_var,
            },
        }
    }
}

/// Collects the states `swivel explore` publishes.
pub struct StateObserver {
    state: <LocalTransport as Transport>::Subscriber<State>,
    seen: Vec<StampedEstimate>,
}

impl StateObserver {
    pub fn new(transport: &LocalTransport) -> Result<Self, TransportError> {
        Ok(Self {
            state: transport.subscriber(topic::STATE)?,
            seen: Vec::new(),
        })
    }

    /// Takes every state published since the last call.
    pub fn step(&mut self) -> Result<(), TransportError> {
        while let Some(s) = self.state.recv_with(StampedEstimate::from_state)? {
            self.seen.push(s);
        }
        Ok(())
    }

    pub fn into_estimates(self) -> Vec<StampedEstimate> {
        self.seen
    }
}

/// The states rt-core recorded in `dir` (`control.mcap`, then each restart's `control.K.mcap`),
/// in stamp order; `Ok(None)` when the run recorded none.
pub fn recorded_estimates(dir: &Path) -> Result<Option<Vec<StampedEstimate>>, String> {
    let mut out: Vec<StampedEstimate> = Vec::new();
    for k in 0.. {
        let path = incarnation_file(dir, "control", k);
        if !path.is_file() {
            if k == 0 {
                return Ok(None);
            }
            break;
        }
        let recording = Recording::open(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        for m in &recording.messages {
            if m.topic != topic::STATE.name {
                continue;
            }
            let s = (m.type_name == State::TYPE_NAME)
                .then(|| bytemuck::try_pod_read_unaligned::<State>(&m.payload).ok())
                .flatten()
                .ok_or_else(|| {
                    format!(
                        "{}: a state message at {} ns is no {}",
                        path.display(),
                        m.stamp_ns,
                        State::TYPE_NAME
                    )
                })?;
            if out.last().is_none_or(|l| s.header.stamp_ns > l.stamp_ns) {
                out.push(StampedEstimate::from_state(&s));
            }
        }
    }
    Ok(Some(out))
}

/// Each estimate against the truth sample nearest its stamp (`truth` in stamp order). An
/// estimate with none within 5 ms (a real-time run's states before the simulator's first or
/// after its last sample) is counted in `unpaired` and left out.
pub fn estimator_consistency(
    truth: &[GroundTruth],
    estimates: &[StampedEstimate],
) -> EstimatorConsistency {
    let mut track = ConsistencyTrack::default();
    let mut unpaired = 0u64;
    for e in estimates {
        let k = truth.partition_point(|g| g.header.stamp_ns < e.stamp_ns);
        let nearest = [k.checked_sub(1), Some(k)]
            .into_iter()
            .flatten()
            .filter_map(|i| truth.get(i))
            .min_by_key(|g| g.header.stamp_ns.abs_diff(e.stamp_ns));
        match nearest {
            Some(g) if g.header.stamp_ns.abs_diff(e.stamp_ns) <= MAX_PAIRING_NS => {
                track.push(
                    &e.estimate,
                    &TrueSample {
                        stamp_ns: e.stamp_ns,
                        pose: g.pose,
                        twist: g.twist,
                        camera_angle: g.camera_angle,
                        camera_rate: g.camera_rate,
                    },
                );
            }
            _ => unpaired += 1,
        }
    }
    EstimatorConsistency {
        unpaired,
        ..track.stats()
    }
}

/// Writes `estimator_consistency.json` into `dir`.
pub fn write_estimator_consistency(dir: &Path, c: &EstimatorConsistency) -> Result<(), String> {
    let path = dir.join(eval::ESTIMATOR_CONSISTENCY_JSON);
    let json = serde_json::to_string_pretty(c).map_err(|e| e.to_string())? + "\n";
    model::regular_file::write_regular(&path, json).map_err(|e| format!("{}: {e}", path.display()))
}
