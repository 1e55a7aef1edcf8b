//! The estimator check of `swivel explore` (issue 17): every published `state` against the
//! ground truth at its stamp, through `eval`'s NEES tracks, written as
//! `estimator_consistency.json` for `metrics.json`.
//!
//! It only subscribes: the nodes, their topics and the control hash are untouched.

use std::collections::VecDeque;

use eval::{ConsistencyTrack, EstimateSample};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::state::State;
use publishers::topic;
use publishers::transport::local::LocalTransport;
use publishers::transport::{Subscriber, Transport, TransportError};

/// Truth samples kept for pairing: the state of a tick is published after the step's truth, so
/// a few 10 ms samples suffice.
const TRUTH_WINDOW: usize = 8;

/// Largest |stamp difference| at which a state is compared with a truth sample, ns (half the
/// 100 Hz truth period).
const MAX_PAIRING_NS: u64 = 5_000_000;

/// Subscribes to `state` and pairs it with the ground truth as the run goes.
pub struct ConsistencyObserver {
    state: <LocalTransport as Transport>::Subscriber<State>,
    truth: VecDeque<GroundTruth>,
    track: ConsistencyTrack,
    unpaired: u64,
}

impl ConsistencyObserver {
    pub fn new(transport: &LocalTransport) -> Result<Self, TransportError> {
        Ok(Self {
            state: transport.subscriber(topic::STATE)?,
            truth: VecDeque::with_capacity(TRUTH_WINDOW),
            track: ConsistencyTrack::default(),
            unpaired: 0,
        })
    }

    /// Takes a step's ground truth, if any, then every state published since the last call.
    pub fn step(&mut self, truth: Option<&GroundTruth>) -> Result<(), TransportError> {
        if let Some(g) = truth {
            if self.truth.len() == TRUTH_WINDOW {
                self.truth.pop_front();
            }
            self.truth.push_back(*g);
        }
        while let Some(s) = self.state.try_recv()? {
            let stamp = s.header.stamp_ns;
            let nearest = self
                .truth
                .iter()
                .min_by_key(|g| g.header.stamp_ns.abs_diff(stamp));
            match nearest {
                Some(g) if g.header.stamp_ns.abs_diff(stamp) <= MAX_PAIRING_NS => {
                    self.track.push(
                        &EstimateSample {
                            robot_pose: s.robot_pose,
                            robot_pose_cov: s.robot_pose_cov,
                            camera_angle: s.camera_angle,
                            camera_angle_var: s.camera_angle_var,
                            camera_heading_var: s.merged_pose_cov[8],
                        },
                        g.pose,
                        g.camera_angle,
                    );
                }
                _ => self.unpaired += 1,
            }
        }
        Ok(())
    }

    /// States that found no truth sample within 5 ms (0 in a sound run).
    pub fn unpaired(&self) -> u64 {
        self.unpaired
    }

    pub fn stats(&self) -> eval::EstimatorConsistency {
        self.track.stats()
    }
}
