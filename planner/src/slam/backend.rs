//! The SLAM back end: keyframes from the camera's odometry pose, the pose graph with visual and
//! proximity loop closures, and the occupancy map at the optimised poses (DESIGN §6, RTAB-Map as
//! reference §2 describes it).
//!
//! Frames: the caller's **odometry frame** is jump-free and never corrected; the **map frame** is
//! the graph's, whose gauge is the first keyframe, placed at its odometry pose (so both frames
//! agree until the first closure). Nodes are camera poses `[x, y, θ + γ]`, what the paper's
//! merged estimate gives; the lidar sits on the base, so scans are matched in base frames and
//! converted with each keyframe's γ and timing ([`super::closures`]).
//!
//! Pure and deterministic (DESIGN §2): no clock (time is the frames' stamps), no hashed
//! collection, and the only randomness, the RANSAC of visual verification, is seeded from the
//! pair of keyframes it compares, so a result depends on those two keyframes only, not on the
//! history of draws. Identical frame sequences give bit-identical graphs, logs and maps.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use publishers::msg::camera::CameraFrame;
use publishers::msg::scan::Scan;

use crate::graph::{ClosureSettings, Edge, GraphError, Pose2, PoseGraph};
use crate::icp::{Icp, IcpSettings, IcpStatus, ScanPoints};
use crate::loops::{PlaceIndex, Rejection, Signature, Verification, VerifySettings, verify};
use crate::mapping::{DepthRays, LogOddsGrid, LogOddsParams};
use crate::utility::MappedFeature;

use super::closure_log::{ClosureKind, ClosureReason, ClosureRecord};
use super::closures::{
    implied_correction, proximity_edge, scan_prior, to_pose2, to_se2, visual_edge,
};
use super::error::SlamError;
use super::keyframe::{Keyframe, KeyframeInfo, KeyframeScan};
use super::keyframes::{KeyframeRule, KeyframeSelector};
use super::map_rays::map_rays;
use super::odometry::{OdometrySample, odometry_edge};
use super::proximity::{Adjacency, ProximityWindow, proximity_candidates};

/// Seed of the verification RANSAC, mixed with the two keyframe ids. Not a configuration key: the
/// configuration has no planner seed, and a fixed one keeps runs replayable; the sampler only has
/// to be deterministic, not varied between runs.
pub const RANSAC_SEED: u64 = 0x5357_4956_454c_0001;

/// Scan matches tried per keyframe for proximity closures, nearest candidates first; the first
/// accepted ends the search. Not in the configuration: RTAB-Map registers against the nearest
/// node(s) only, and a bound keeps a keyframe's cost bounded when many old nodes lie within the
/// radius (a robot that has crossed a room many times), since each match and each accepted
/// closure's optimisation costs time.
pub const MAX_PROXIMITY_ATTEMPTS: usize = 3;

/// How far, in cells, a keyframe may have moved (position plus heading × ray range, the most any
/// of its rays' cells moved) since it was drawn into the map before the map counts as stale. Not
/// a configuration key: it follows from the grid (half a cell, the grid's own rounding). Why:
/// during a revisit almost every keyframe closes a loop, and each of those closures nudges the
/// graph by millimetres; re-assembling for them (≈0.5 s for 1200 keyframes) would change the map
/// by less than its resolution, while a closure that removes real drift moves keyframes by many
/// cells and still triggers one.
pub const REASSEMBLY_TOLERANCE_CELLS: f64 = 0.5;

/// A camera frame offered to SLAM with the pose it was taken at.
#[derive(Debug, Clone, Copy)]
pub struct FrameInput<'a> {
    pub stamp_ns: u64,
    /// Camera pose `[x, y, θ + γ]` and its absolute covariance, in the planner's odometry frame (a
    /// jump-free frame the caller maintains; loop-closure fixes never move it).
    pub odometry: OdometrySample,
    /// The camera joint angle γ at that instant (base heading = camera heading − γ), rad.
    pub camera_angle: f64,
    /// In the camera frame (x along the optical axis, y left).
    pub camera: &'a CameraFrame,
    /// The latest lidar scan (base frame, lidar at the base centre) with the odometry-frame base
    /// pose it was taken at; `None` before the first scan.
    pub scan: Option<(&'a Scan, Pose2)>,
}

/// What [`SlamBackend::offer`] did with a frame.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameOutcome {
    /// The keyframe id made from this frame, if it became one.
    pub keyframe: Option<u32>,
    /// Closures accepted with this keyframe (the graph was optimised).
    pub accepted: u32,
    /// Closures tried and rejected with this keyframe.
    pub rejected: u32,
}

/// The settings the back end runs with, from the configuration.
#[derive(Debug, Clone)]
struct Settings {
    verify: VerifySettings,
    closure: ClosureSettings,
    short_term_memory: usize,
    loop_score_threshold: f64,
    loop_candidates: usize,
    max_loop_closure_distance: f64,
    proximity: ProximityWindow,
    icp_covariance_scale: f64,
    cell_size: f64,
    range_max: f64,
    reassembly_interval_ns: u64,
}

/// Keyframes, pose graph, closures and map of one run.
#[derive(Debug, Clone)]
pub struct SlamBackend {
    settings: Settings,
    selector: KeyframeSelector,
    icp: Icp,
    graph: PoseGraph,
    adjacency: Adjacency,
    places: PlaceIndex,
    keyframes: Vec<Keyframe>,
    closures: Vec<ClosureRecord>,
    accepted_visual: u32,
    accepted_proximity: u32,
    grid: LogOddsGrid,
    /// A closure moved some keyframe by more than the tolerance since it was drawn.
    map_dirty: bool,
    last_reassembly_ns: Option<u64>,
}

impl SlamBackend {
    /// `origin`: the odometry-frame start pose; the map is a `grid.map_size` square centred on it.
    pub fn new(config: &model::config::Config, origin: [f64; 3]) -> Result<Self, SlamError> {
        if !origin.iter().all(|v| v.is_finite()) {
            return Err(SlamError::NotFinite {
                stamp_ns: 0,
                what: "origin",
            });
        }
        let slam = &config.planner.slam;
        let grid = &config.planner.grid;
        let bad = |field, message| SlamError::BadSettings { field, message };
        if !(slam.keyframe_rate_hz.is_finite() && slam.keyframe_rate_hz > 0.0) {
            return Err(bad("keyframe_rate_hz", "must be finite and > 0"));
        }
        if !(grid.reassembly_interval.is_finite() && grid.reassembly_interval >= 0.0) {
            return Err(bad("reassembly_interval", "must be finite and >= 0"));
        }
        let verify = VerifySettings {
            min_inliers: slam.min_inliers as usize,
            ..VerifySettings::default()
        };
        verify.validate()?;
        let closure = ClosureSettings {
            max_error_sigma: slam.optimize_max_error,
            ..ClosureSettings::default()
        };
        closure.validate()?;
        let hops = |n: usize| u32::try_from(n).unwrap_or(u32::MAX);
        let settings = Settings {
            verify,
            closure,
            short_term_memory: slam.short_term_memory,
            loop_score_threshold: slam.loop_score_threshold,
            loop_candidates: slam.loop_candidates,
            max_loop_closure_distance: slam.max_loop_closure_distance,
            proximity: ProximityWindow {
                radius: slam.proximity_radius,
                min_hops: hops(slam.proximity_min_graph_depth),
                max_hops: hops(slam.proximity_max_graph_depth),
            },
            icp_covariance_scale: slam.icp_covariance_scale,
            cell_size: grid.cell_size,
            range_max: grid.range_max,
            // Saturating: an interval beyond u64 ns (585 years) is "never".
            reassembly_interval_ns: (grid.reassembly_interval * 1e9).round() as u64,
        };
        let rule = KeyframeRule {
            min_period_ns: (1e9 / slam.keyframe_rate_hz).round() as u64,
            linear_update: slam.linear_update,
            angular_update: slam.angular_update,
        };
        let params = LogOddsParams {
            prob_hit: grid.prob_hit,
            prob_miss: grid.prob_miss,
            clamp_min: grid.clamp_min,
            clamp_max: grid.clamp_max,
            occupied_thresh: grid.occupancy_threshold,
        };
        let half = 0.5 * grid.map_size;
        let map = LogOddsGrid::covering(
            [origin[0] - half, origin[1] - half],
            [origin[0] + half, origin[1] + half],
            grid.cell_size,
            params,
        )?;
        Ok(Self {
            settings,
            selector: KeyframeSelector::new(rule),
            icp: Icp::new(IcpSettings::default())?,
            graph: PoseGraph::new(),
            adjacency: Adjacency::default(),
            places: PlaceIndex::new(),
            keyframes: Vec::new(),
            closures: Vec::new(),
            accepted_visual: 0,
            accepted_proximity: 0,
            grid: map,
            map_dirty: false,
            last_reassembly_ns: None,
        })
    }

    /// Keyframe test (the camera pose against the last keyframe's), then for a keyframe: the node
    /// and its odometry edge, visual closures, proximity closures and the map update.
    ///
    /// A frame with a non-finite pose, camera angle, covariance or scan pose, or with depth rays
    /// the map cannot take, is refused with an error and changes nothing; so does a frame whose
    /// odometry edge is not a valid uncertainty. A frame that is not a keyframe returns the
    /// default outcome.
    pub fn offer(&mut self, input: &FrameInput<'_>) -> Result<FrameOutcome, SlamError> {
        let stamp_ns = input.stamp_ns;
        check_input(input)?;
        let mut selector = self.selector.clone();
        if !selector.offer(stamp_ns, input.odometry.camera) {
            return Ok(FrameOutcome::default());
        }
        let rays = map_rays(
            input.camera,
            self.settings.cell_size,
            self.settings.range_max,
        );
        check_rays(&rays).map_err(|what| SlamError::Rays { stamp_ns, what })?;
        let id = u32::try_from(self.keyframes.len()).map_err(|_| GraphError::TooManyNodes {
            nodes: self.keyframes.len(),
        })?;
        let edge = match self.keyframes.last() {
            Some(prev) => Some(odometry_edge(prev.id, id, &prev.odometry, &input.odometry)?),
            None => None,
        };
        let pose = self.map_from_odometry().compose(&input.odometry.camera);
        if !pose.is_finite() {
            return Err(SlamError::NotFinite {
                stamp_ns,
                what: "map-frame camera pose",
            });
        }

        // Nothing below fails on this frame's input: commit.
        self.selector = selector;
        self.graph.add_node(pose, stamp_ns)?;
        self.adjacency.add_node(id);
        if let Some(edge) = edge {
            self.adjacency.add_edge(edge.from, edge.to);
            self.graph.add_edge(edge)?;
        }
        self.keyframes.push(Keyframe {
            id,
            stamp_ns,
            odometry: input.odometry,
            camera_angle: input.camera_angle,
            signature: Signature::from_frame(input.camera),
            rays,
            drawn: pose,
            scan: input.scan.map(|(scan, base)| KeyframeScan {
                points: ScanPoints::from_scan(scan),
                in_camera: input.odometry.camera.between(&base),
            }),
        });

        let mut outcome = FrameOutcome {
            keyframe: Some(id),
            ..FrameOutcome::default()
        };
        self.visual_closures(id, &mut outcome)?;
        self.places
            .add(id, &self.keyframes[id as usize].signature)?;
        if outcome.accepted == 0 {
            self.proximity_closures(id, &mut outcome);
        }

        // At the pose after this keyframe's closures; if they moved the graph, the rest of the map
        // is re-assembled by `grid`.
        let p = self.node_pose(id);
        self.grid
            .insert_frame([p.x, p.y, p.theta], &self.keyframes[id as usize].rays)?;
        self.keyframes[id as usize].drawn = p;
        if outcome.accepted > 0 && !self.map_dirty {
            self.map_dirty = self.moved_beyond_tolerance();
        }
        Ok(outcome)
    }

    /// map ← odometry: the optimised pose of the last keyframe ⊕ its odometry pose⁻¹ (identity
    /// before the first keyframe). The caller maps odometry-frame poses into the map frame with it.
    pub fn map_from_odometry(&self) -> Pose2 {
        match self.keyframes.last() {
            Some(k) => self.node_pose(k.id).compose(&k.odometry.camera.inverse()),
            None => Pose2::IDENTITY,
        }
    }

    /// The occupancy grid in the map frame for planning at `now_ns`: re-assembled at the optimised
    /// poses first if a closure moved keyframes since the last assembly (by more than
    /// [`REASSEMBLY_TOLERANCE_CELLS`]) and `reassembly_interval` has passed since the last
    /// re-assembly, or whenever `force` (e.g. for the map written at the end of a run, which
    /// should not carry even sub-tolerance staleness). A re-assembly redraws every keyframe at its
    /// optimised pose, in id order: the result is [`LogOddsGrid::rebuild`] at those poses.
    pub fn grid(&mut self, now_ns: u64, force: bool) -> Result<&LogOddsGrid, SlamError> {
        let due = match self.last_reassembly_ns {
            None => true,
            Some(t) => now_ns.saturating_sub(t) >= self.settings.reassembly_interval_ns,
        };
        if force || (self.map_dirty && due) {
            for k in &mut self.keyframes {
                k.drawn = self.graph.pose(k.id).unwrap_or(k.drawn);
            }
            let poses: Vec<[f64; 3]> = self.grid_frames().map(|(p, _)| p).collect();
            let frames = poses.iter().zip(self.keyframes.iter().map(|k| &k.rays));
            self.grid = LogOddsGrid::rebuild(&self.grid, frames)?;
            self.map_dirty = false;
            self.last_reassembly_ns = Some(now_ns);
        }
        Ok(&self.grid)
    }

    /// The grid as it is, without re-assembly (for statistics every second).
    pub fn current_grid(&self) -> &LogOddsGrid {
        &self.grid
    }

    /// Whether the next [`Self::grid`] call that is due will re-assemble the map.
    pub fn map_dirty(&self) -> bool {
        self.map_dirty
    }

    /// What the current grid is assembled from, in keyframe order: the camera pose `[x, y, θ + γ]`
    /// each keyframe was drawn at (its optimised pose at its creation or at the last
    /// re-assembly) and the rays it contributes. The grid is always
    /// [`LogOddsGrid::rebuild`] of these.
    pub fn grid_frames(&self) -> impl Iterator<Item = ([f64; 3], &DepthRays)> + '_ {
        self.keyframes
            .iter()
            .map(|k| ([k.drawn.x, k.drawn.y, k.drawn.theta], &k.rays))
    }

    /// Keyframes in id order: id, stamp, optimised camera pose, γ, word count.
    pub fn keyframes(&self) -> impl Iterator<Item = KeyframeInfo> + '_ {
        self.keyframes.iter().map(|k| KeyframeInfo {
            id: k.id,
            stamp_ns: k.stamp_ns,
            pose: self.node_pose(k.id),
            camera_angle: k.camera_angle,
            words: k.signature.len(),
        })
    }

    /// Every closure attempt so far, in order.
    pub fn closures(&self) -> &[ClosureRecord] {
        &self.closures
    }

    /// Accepted closures so far: (visual, proximity).
    pub fn accepted_closures(&self) -> (u32, u32) {
        (self.accepted_visual, self.accepted_proximity)
    }

    /// The pose graph (nodes are keyframe ids).
    pub fn graph(&self) -> &PoseGraph {
        &self.graph
    }

    /// The last keyframe's features as map-frame points (for level-3 headings).
    pub fn last_keyframe_features(&self) -> impl Iterator<Item = MappedFeature> + '_ {
        let last = self.keyframes.last();
        let pose = last.map_or(Pose2::IDENTITY, |k| self.node_pose(k.id));
        last.into_iter()
            .flat_map(|k| k.signature.features())
            .map(move |f| {
                let p = pose.compose(&Pose2::new(f.point[0], f.point[1], 0.0));
                MappedFeature {
                    position: [p.x, p.y],
                }
            })
    }

    /// A keyframe's current optimised pose; every keyframe is a node.
    fn node_pose(&self, id: u32) -> Pose2 {
        self.graph.pose(id).unwrap_or(Pose2::IDENTITY)
    }

    /// Appearance candidates of keyframe `id` outside the short-term memory, best first, verified
    /// on the features and tried as closures until one is accepted.
    fn visual_closures(&mut self, id: u32, outcome: &mut FrameOutcome) -> Result<(), SlamError> {
        let s = &self.settings;
        let query = &self.keyframes[id as usize].signature;
        let candidates: Vec<(u32, f64)> = self
            .places
            .query(query, s.short_term_memory)
            .into_iter()
            .take_while(|&(_, score)| score >= s.loop_score_threshold)
            .take(s.loop_candidates)
            .collect();
        for (older, score) in candidates {
            let mut rng =
                ChaCha8Rng::seed_from_u64(RANSAC_SEED ^ (u64::from(id) << 32 | u64::from(older)));
            let verification = verify(
                &self.keyframes[id as usize].signature,
                &self.keyframes[older as usize].signature,
                &self.settings.verify,
                &mut rng,
            )?;
            let stamp_ns = self.keyframes[id as usize].stamp_ns;
            let mut record =
                ClosureRecord::attempt(stamp_ns, ClosureKind::Visual, id, older, score, 0);
            match verification {
                Verification::Rejected(why) => {
                    record.reason = match why {
                        Rejection::TooFewFeatures { .. } => ClosureReason::TooFewFeatures,
                        Rejection::TooFewCorrespondences { .. } => {
                            ClosureReason::TooFewCorrespondences
                        }
                        Rejection::TooFewInliers { inliers, .. } => {
                            record.inliers = u32::try_from(inliers).unwrap_or(u32::MAX);
                            ClosureReason::TooFewInliers
                        }
                        Rejection::Degenerate => ClosureReason::Degenerate,
                    };
                    self.log(record, outcome);
                }
                Verification::Accepted(m) => {
                    record.inliers = u32::try_from(m.inliers).unwrap_or(u32::MAX);
                    if self.try_closure(visual_edge(older, id, &m), record, outcome) {
                        break;
                    }
                }
            }
        }
        Ok(())
    }

    /// Scan matches of keyframe `id` against the older keyframes near it; stops at the first
    /// accepted closure or after [`MAX_PROXIMITY_ATTEMPTS`].
    fn proximity_closures(&mut self, id: u32, outcome: &mut FrameOutcome) {
        if self.keyframes[id as usize].scan.is_none() {
            return;
        }
        let poses: Vec<Pose2> = self.graph.nodes().iter().map(|n| n.pose).collect();
        let candidates =
            proximity_candidates(&poses, &mut self.adjacency, id, &self.settings.proximity);
        let mut attempts = 0;
        for (older, _) in candidates {
            if attempts == MAX_PROXIMITY_ATTEMPTS {
                break;
            }
            // A visual closure of this keyframe may have linked the two already.
            if self.adjacency.linked(older, id) {
                continue;
            }
            let (Some(old_scan), Some(new_scan)) = (
                &self.keyframes[older as usize].scan,
                &self.keyframes[id as usize].scan,
            ) else {
                continue;
            };
            attempts += 1;
            let (s_old, s_new) = (old_scan.in_camera, new_scan.in_camera);
            let prior = scan_prior(&poses[older as usize], &s_old, &poses[id as usize], &s_new);
            let result = self
                .icp
                .align(&old_scan.points, &new_scan.points, to_se2(&prior));
            let mut record = ClosureRecord::attempt(
                self.keyframes[id as usize].stamp_ns,
                ClosureKind::Proximity,
                id,
                older,
                result.inlier_ratio,
                result.inliers,
            );
            let failed = match result.status {
                IcpStatus::Converged => None,
                IcpStatus::Degenerate { .. } => Some(ClosureReason::IcpDegenerate),
                IcpStatus::TooFewPoints { .. } => Some(ClosureReason::IcpTooFewPoints),
                IcpStatus::CorrectionTooLarge { .. } => Some(ClosureReason::IcpCorrectionTooLarge),
                IcpStatus::NotConverged => Some(ClosureReason::IcpNotConverged),
                IcpStatus::InvalidPrior => Some(ClosureReason::IcpInvalidPrior),
            };
            if let Some(reason) = failed {
                record.reason = reason;
                self.log(record, outcome);
                continue;
            }
            let cov = result.covariance * self.settings.icp_covariance_scale;
            let edge = proximity_edge(
                older,
                id,
                &s_old,
                &s_new,
                &to_pose2(&result.transform),
                &cov,
            );
            if self.try_closure(edge, record, outcome) {
                break;
            }
        }
    }

    /// Gates a closure edge on the correction it implies, then adds it if the optimised graph
    /// still fits within `optimize_max_error` σ; logs the attempt. Whether it was accepted.
    fn try_closure(
        &mut self,
        edge: Result<Edge, GraphError>,
        mut record: ClosureRecord,
        outcome: &mut FrameOutcome,
    ) -> bool {
        let Ok(edge) = edge else {
            record.reason = ClosureReason::BadCovariance;
            self.log(record, outcome);
            return false;
        };
        let (older, newer) = (self.node_pose(edge.from), self.node_pose(edge.to));
        if implied_correction(&older, &newer, &edge.measurement)
            > self.settings.max_loop_closure_distance
        {
            record.reason = ClosureReason::TooFar;
            self.log(record, outcome);
            return false;
        }
        let (from, to) = (edge.from, edge.to);
        match self.graph.try_add_closure(edge, &self.settings.closure) {
            Ok(verdict) => {
                record.error_sigma = verdict.worst_error_sigma;
                if verdict.accepted {
                    record.accepted = true;
                    self.adjacency.add_edge(from, to);
                    match record.kind {
                        ClosureKind::Visual => self.accepted_visual += 1,
                        ClosureKind::Proximity => self.accepted_proximity += 1,
                    }
                } else {
                    record.reason = ClosureReason::MaxError;
                }
            }
            // The graph is left as it was; the attempt is logged, the run goes on.
            Err(_) => record.reason = ClosureReason::OptimizationFailed,
        }
        self.log(record, outcome);
        record.accepted
    }

    /// Whether some keyframe's optimised pose is farther from where it was drawn than the
    /// tolerance: translation plus heading change × ray range bounds how far its cells moved.
    fn moved_beyond_tolerance(&self) -> bool {
        let tolerance = REASSEMBLY_TOLERANCE_CELLS * self.settings.cell_size;
        self.keyframes.iter().any(|k| {
            let now = self.node_pose(k.id);
            let turn = model::angle::wrap(now.theta - k.drawn.theta).abs();
            now.distance(&k.drawn) + turn * k.rays.max_range > tolerance
        })
    }

    fn log(&mut self, record: ClosureRecord, outcome: &mut FrameOutcome) {
        if record.accepted {
            outcome.accepted += 1;
        } else {
            outcome.rejected += 1;
        }
        self.closures.push(record);
    }
}

/// Rejects a frame whose poses, angle or covariance are not finite.
fn check_input(input: &FrameInput<'_>) -> Result<(), SlamError> {
    let fail = |what| {
        Err(SlamError::NotFinite {
            stamp_ns: input.stamp_ns,
            what,
        })
    };
    if !input.odometry.camera.is_finite() {
        return fail("odometry camera pose");
    }
    if !input.odometry.covariance.iter().all(|v| v.is_finite()) {
        return fail("odometry covariance");
    }
    if !input.camera_angle.is_finite() {
        return fail("camera angle");
    }
    if let Some((_, base)) = &input.scan
        && !base.is_finite()
    {
        return fail("scan base pose");
    }
    Ok(())
}

/// The checks [`LogOddsGrid::insert_frame`] makes, done before anything is committed, so that a
/// keyframe whose rays the map would refuse never enters the graph.
fn check_rays(rays: &DepthRays) -> Result<(), &'static str> {
    if !(rays.max_range.is_finite() && rays.max_range > 0.0) {
        return Err("max range must be finite and > 0");
    }
    if !(rays.angle_min.is_finite()
        && rays.angle_increment.is_finite()
        && rays.angle_increment >= 0.0)
    {
        return Err("bearings must be finite with a step >= 0");
    }
    if !rays.depths.iter().all(|&d| d > 0.0) {
        return Err("every depth must be > 0 or +inf");
    }
    Ok(())
}
