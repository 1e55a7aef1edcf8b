//! Where a restarted planner picks up: the last plan in the recordings of its earlier incarnations
//! in the run directory, turned into a [`ResumePoint`] on the route.

use std::path::{Path, PathBuf};

use publishers::Message;
use publishers::msg::plan::Plan;
use publishers::recorder::{Recording, RecordingError, incarnation_file};
use publishers::topic;
use thiserror::Error;

use crate::route::Route;
use crate::route_mode::ResumePoint;

/// The planner's recording of incarnation `incarnation` in `dir`: `planner.mcap` for the first,
/// `planner.K.mcap` after the K-th restart.
pub fn recording_path(dir: &Path, incarnation: u32) -> PathBuf {
    incarnation_file(dir, "planner", incarnation)
}

/// The recording at `path` as [`Recording::open`] reads it (a regular file within its size
/// limit, read only past its magic), or `None` if there is none: an incarnation that died before
/// creating it.
fn earlier_recording(path: &Path) -> Result<Option<Recording>, ResumeError> {
    match Recording::open(path) {
        Ok(recording) => Ok(Some(recording)),
        Err(RecordingError::Open { source, .. })
            if source.kind() == std::io::ErrorKind::NotFound =>
        {
            Ok(None)
        }
        Err(e) => Err(e.into()),
    }
}

/// The latest stamp the incarnations before `incarnation` recorded in `dir`, ns (0: none): in
/// lockstep, the restarted planner does not take the steps up to it again.
pub fn last_recorded_ns(dir: &Path, incarnation: u32) -> Result<u64, ResumeError> {
    let mut last = 0;
    for k in 0..incarnation {
        let Some(recording) = earlier_recording(&recording_path(dir, k))? else {
            continue;
        };
        let newest = recording.messages.iter().map(|m| m.stamp_ns).max();
        last = last.max(newest.unwrap_or(0));
    }
    Ok(last)
}

/// Why no resume point could be found.
#[derive(Debug, Error)]
pub enum ResumeError {
    #[error(transparent)]
    Read(#[from] RecordingError),
    #[error(
        "{}: plan {plan_id} does not start at a waypoint of route {route:?}: a different route?",
        path.display()
    )]
    NotOnRoute {
        path: PathBuf,
        plan_id: u64,
        route: String,
    },
}

/// The last plan the incarnations before `incarnation` recorded in `dir`, and the route index of
/// its first waypoint. `None` when none recorded a plan (start the tour afresh). A recording cut
/// short by a crash is read up to its last intact chunk; a missing one (an incarnation that died
/// before creating it) is skipped.
pub fn resume_point(
    dir: &Path,
    incarnation: u32,
    route: &Route,
) -> Result<Option<ResumePoint>, ResumeError> {
    let mut last: Option<(Plan, PathBuf)> = None;
    for k in 0..incarnation {
        let path = recording_path(dir, k);
        let Some(recording) = earlier_recording(&path)? else {
            continue;
        };
        let newest = recording
            .messages
            .iter()
            .filter(|m| m.topic == topic::PLAN.name && m.type_name == Plan::TYPE_NAME)
            .filter_map(|m| bytemuck::try_pod_read_unaligned::<Plan>(&m.payload).ok())
            .filter(|p| p.validate().is_ok())
            .max_by_key(|p| p.plan_id);
        if let Some(plan) = newest
            && last.as_ref().is_none_or(|(l, _)| plan.plan_id >= l.plan_id)
        {
            last = Some((plan, path));
        }
    }
    let Some((plan, path)) = last else {
        return Ok(None);
    };
    // The plan was made from this route by `to_plan_from(id, start)`: the start whose plan has
    // exactly these waypoints is the one (comparing all of them, not just the first, in case the
    // route passes a point twice).
    let start = (0..route.waypoints.len()).find(|&i| {
        let candidate = route.to_plan_from(plan.plan_id, i);
        candidate.waypoints() == plan.waypoints()
    });
    match start {
        Some(route_index) => Ok(Some(ResumePoint {
            last_plan_id: plan.plan_id,
            route_index,
        })),
        None => Err(ResumeError::NotOnRoute {
            path,
            plan_id: plan.plan_id,
            route: route.name.clone(),
        }),
    }
}
