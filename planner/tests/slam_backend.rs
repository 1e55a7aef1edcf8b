//! The SLAM back end on synthetic worlds: keyframes and odometry edges, a drifting square loop
//! that closes on return, aliased places that must not close, the run files, the map
//! re-assembly and determinism.

mod slam_world;

use std::f64::consts::FRAC_PI_2;

use model::config::Config;
use planner::graph::{EdgeKind, Pose2};
use planner::mapping::LogOddsGrid;
use planner::slam::{
    ClosureKind, ClosureReason, ClosureRecord, KeyframeInfo, SlamBackend, write_loops_csv,
    write_slam_tum,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use slam_world::{Drive, Move, Odometry, World, drive, pose_error, straight, turn};

/// The square-loop room: 5.2 m × 4.4 m, features every 5 cm on every wall with words drawn from
/// a vocabulary large enough that distinct stretches of wall look distinct.
fn loop_room() -> World {
    let (min, max) = ([-1.2, -1.2], [4.0, 3.2]);
    let mut w = World::room(min, max);
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let corners = [min, [max[0], min[1]], max, [min[0], max[1]]];
    for i in 0..4 {
        w.features_along(corners[i], corners[(i + 1) % 4], 0.05, |_| {
            rng.random_range(0..2000)
        });
    }
    w
}

/// Around the 2.8 m × 2 m square counter-clockwise from the origin, back to it, and 1.5 m along
/// the first side again.
fn loop_script() -> Vec<Move> {
    let (v, w) = (0.25, 0.5);
    vec![
        straight(2.8, v),
        turn(FRAC_PI_2, w),
        straight(2.0, v),
        turn(FRAC_PI_2, w),
        straight(2.8, v),
        turn(FRAC_PI_2, w),
        straight(2.0, v),
        turn(FRAC_PI_2, w),
        straight(1.5, v),
    ]
}

/// The heading drift of the loop's odometry, rad/s: ~0.1 rad over the run.
const LOOP_DRIFT: f64 = 0.005;

/// The loop, the camera at joint angle `gamma` (constant).
fn run_loop_with_camera(scans: bool, gamma: f64) -> (SlamBackend, Drive) {
    let config = Config::default();
    let mut backend = SlamBackend::new(&config, [0.0, 0.0, 0.0]).unwrap();
    let odometry = Odometry {
        heading_drift: LOOP_DRIFT,
        scans,
        ..Odometry::default()
    };
    let d = drive(
        &mut backend,
        &loop_room(),
        Pose2::IDENTITY,
        gamma,
        &loop_script(),
        odometry,
        5,
    );
    let mut csv = Vec::new();
    write_loops_csv(backend.closures(), &mut csv).unwrap();
    eprintln!("{}", String::from_utf8(csv).unwrap());
    (backend, d)
}

/// The loop with the camera looking ahead.
fn run_loop(scans: bool) -> (SlamBackend, Drive) {
    run_loop_with_camera(scans, 0.0)
}

/// Asserts that the last keyframe and map ← odometry agree with the truth within a few cm
/// although raw odometry is off by more than 20 cm.
fn assert_corrected(backend: &SlamBackend, d: &Drive) {
    let last = backend.keyframes().last().unwrap();
    let k = d.keyframes.last().unwrap();
    let (e, eth) = pose_error(&last.pose, &k.truth);
    let (raw, _) = pose_error(&k.odometry, &k.truth);
    eprintln!(
        "last keyframe: optimised error {e:.4} m {:.3}°, odometry {raw:.3} m",
        eth.to_degrees()
    );
    assert!(raw > 0.2, "the drift must matter: {raw}");
    assert!(e < 0.05 && eth < 0.02, "{e} m, {eth} rad");
    let corrected = backend.map_from_odometry().compose(&d.last_odometry);
    let (e, eth) = pose_error(&corrected, &d.last_truth);
    let (raw, _) = pose_error(&d.last_odometry, &d.last_truth);
    eprintln!(
        "last frame through map ← odometry: {e:.4} m {:.3}° (raw {raw:.3} m)",
        eth.to_degrees()
    );
    assert!(raw > 0.2 && e < 0.05 && eth < 0.02, "{e} m, {eth} rad");
}

#[test]
fn a_drifting_square_loop_closes_visually_on_return_and_corrects_the_pose() {
    let (mut backend, d) = run_loop(false);
    let n = d.keyframes.len();
    let (visual, proximity) = backend.accepted_closures();
    eprintln!("{n} keyframes, accepted visual {visual}, proximity {proximity}");
    assert!(visual > 0 && proximity == 0);
    // The first accepted closure comes on the return, near the start, against the first nodes.
    let first = backend.closures().iter().find(|r| r.accepted).unwrap();
    let at = d.keyframes[first.from as usize];
    assert!(
        at.truth.distance(&Pose2::IDENTITY) < 0.5 && first.from as usize > n * 3 / 4,
        "first closure at keyframe {} of {n}, {:?}",
        first.from,
        at.truth
    );
    assert_eq!(first.kind, ClosureKind::Visual);
    assert!(first.to < 5 && first.inliers >= 15, "{first:?}");
    // Every closure is in the graph as a loop-closure edge.
    let edges = backend.graph().edges().iter();
    assert_eq!(
        edges.filter(|e| e.kind == EdgeKind::LoopClosure).count(),
        visual as usize
    );
    assert_corrected(&backend, &d);
    // The last keyframe's features, carried into the map frame at its pose, are where the world's
    // features are seen from there: taken back through the true pose, each lands on one.
    let world = loop_room();
    let last = backend.keyframes().last().unwrap();
    let truth = d.keyframes.last().unwrap().truth;
    let mut mapped = 0;
    for f in backend.last_keyframe_features() {
        let seen = last
            .pose
            .inverse()
            .compose(&Pose2::new(f.position[0], f.position[1], 0.0));
        let p = truth.compose(&seen);
        let nearest = world
            .features
            .iter()
            .map(|(_, w)| (w[0] - p.x).hypot(w[1] - p.y))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 0.015, "{f:?} is {nearest} m from any feature");
        mapped += 1;
    }
    assert_eq!(mapped, backend.keyframes().last().unwrap().words);
    assert!(mapped >= 15);
    // The closures left the map to re-assemble; the next request does it.
    assert!(backend.map_dirty());
    backend.grid(d.last_stamp_ns, false).unwrap();
    assert!(!backend.map_dirty());
}

#[test]
fn with_scans_proximity_closures_refine_the_loop_too() {
    // The camera turned off the base's heading: scans (base frames) and nodes (camera frames)
    // differ by γ, which the proximity edges must undo.
    let (backend, d) = run_loop_with_camera(true, 0.6);
    let (visual, proximity) = backend.accepted_closures();
    eprintln!("accepted visual {visual}, proximity {proximity}");
    assert!(visual > 0 && proximity > 0);
    // Proximity closures only against nodes far enough behind in the graph.
    for r in backend
        .closures()
        .iter()
        .filter(|r| r.kind == ClosureKind::Proximity)
    {
        assert!(r.from >= r.to + 10, "{r:?}");
    }
    assert_corrected(&backend, &d);
}

/// A still base in the loop room with the camera turning at `wc` rad/s for 6 s, without scans.
fn turning_camera(merged: bool) -> (SlamBackend, Drive) {
    let mut backend = SlamBackend::new(&Config::default(), [0.0, 0.0, 0.0]).unwrap();
    let script = [Move {
        seconds: 6.0,
        v: 0.0,
        w: 0.0,
        wc: 0.5,
    }];
    let odometry = Odometry {
        merged,
        scans: false,
        ..Odometry::default()
    };
    let d = drive(
        &mut backend,
        &loop_room(),
        Pose2::IDENTITY,
        0.0,
        &script,
        odometry,
        1,
    );
    (backend, d)
}

#[test]
fn a_camera_turning_on_a_still_base_makes_keyframes_whose_yaw_information_depends_on_the_source() {
    let (merged, _) = turning_camera(true);
    let (nc, _) = turning_camera(false);
    // Frames every 66.7 ms from 66.7 ms to 6 s; a keyframe needs 0.5 s (8 frames, the camera has
    // turned 0.267 rad > 0.1 by then): frames 1, 9, …, 89.
    let ids: Vec<u64> = merged
        .keyframes()
        .map(|k| k.stamp_ns / 66_666_666)
        .collect();
    assert_eq!(ids, (0..12).map(|k| 1 + 8 * k).collect::<Vec<u64>>());
    assert_eq!(nc.keyframes().count(), 12);
    let dt = 16.0 * slam_world::STEP_NS as f64 * 1e-9;
    let odometry = |b: &SlamBackend| {
        let e: Vec<_> = b
            .graph()
            .edges()
            .iter()
            .filter(|e| e.kind == EdgeKind::Odometry)
            .cloned()
            .collect();
        e
    };
    let (em, en) = (odometry(&merged), odometry(&nc));
    assert_eq!(em.len(), 11);
    let q = Odometry::default();
    for (m, n) in em.iter().zip(&en) {
        // The base did not move: the edge is a pure camera turn of 0.5 rad/s × 0.533 s.
        assert!(m.measurement.x.abs() < 1e-12 && m.measurement.y.abs() < 1e-12);
        assert!(
            (m.measurement.theta - 0.5 * dt).abs() < 1e-9,
            "{:?}",
            m.measurement
        );
        assert_eq!(m.measurement, n.measurement);
        // Yaw information: 1 / growth; merged adds the camera's variance, _NC does not.
        let (im, inc) = (m.information()[(2, 2)], n.information()[(2, 2)]);
        let want_m = 1.0 / ((q.q_yaw + q.q_camera) * dt);
        let want_nc = 1.0 / (q.q_yaw * dt);
        assert!((im / want_m - 1.0).abs() < 1e-6, "{im} vs {want_m}");
        assert!((inc / want_nc - 1.0).abs() < 1e-6, "{inc} vs {want_nc}");
        // Translation information is the same either way.
        assert_eq!(m.information()[(0, 0)], n.information()[(0, 0)]);
    }
    // The optimised poses are the odometry's: no closure, the chain is exact.
    for k in merged.keyframes() {
        assert!(k.pose.x.abs() < 1e-12 && k.pose.y.abs() < 1e-12);
        assert!((k.camera_angle - k.pose.theta).abs() < 1e-12);
    }
}

/// A corridor along x with walls at y = ±1.5. The left wall has features with unique words
/// except two stretches, A (x ∈ [−1, 1]) and B (x ∈ [7, 9]), whose words are the same: in B at
/// the same offsets (`copy`) or shuffled (`!copy`).
fn aliased_corridor(copy: bool) -> World {
    let mut w = World::room([-2.0, -1.5], [12.0, 1.5]);
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let a_words: Vec<u32> = (0..=40).map(|_| rng.random_range(0..2000)).collect();
    let mut b_words = a_words.clone();
    if !copy {
        for i in (1..b_words.len()).rev() {
            b_words.swap(i, rng.random_range(0..=i));
        }
    }
    let mut unique = 2000u32;
    let mut fresh = |_| {
        unique += 1;
        unique
    };
    w.features_along([-2.0, 1.5], [-1.05, 1.5], 0.05, &mut fresh);
    w.features_along([-1.0, 1.5], [1.0, 1.5], 0.05, |k| a_words[k]);
    w.features_along([1.05, 1.5], [6.95, 1.5], 0.05, &mut fresh);
    w.features_along([7.0, 1.5], [9.0, 1.5], 0.05, |k| b_words[k]);
    w.features_along([9.05, 1.5], [12.0, 1.5], 0.05, &mut fresh);
    w
}

/// Drives the corridor from x = 0 to 8.5 with the camera looking left at the featured wall.
fn run_corridor(copy: bool) -> SlamBackend {
    let mut backend = SlamBackend::new(&Config::default(), [0.0, 0.0, 0.0]).unwrap();
    let odometry = Odometry {
        scans: false,
        ..Odometry::default()
    };
    drive(
        &mut backend,
        &aliased_corridor(copy),
        Pose2::IDENTITY,
        FRAC_PI_2,
        &[straight(8.5, 0.2)],
        odometry,
        3,
    );
    let mut csv = Vec::new();
    write_loops_csv(backend.closures(), &mut csv).unwrap();
    eprintln!("{}", String::from_utf8(csv).unwrap());
    backend
}

/// The keyframes whose camera looked at stretch A (x within 0.5 m of 0).
fn looked_at_a(b: &SlamBackend) -> Vec<u32> {
    b.keyframes()
        .filter(|k| k.pose.x.abs() < 0.5)
        .map(|k| k.id)
        .collect()
}

/// The closure attempts made against the keyframes that looked at A.
fn closures_to_a(b: &SlamBackend) -> Vec<&ClosureRecord> {
    let a = looked_at_a(b);
    b.closures().iter().filter(|r| a.contains(&r.to)).collect()
}

#[test]
fn the_same_words_arranged_differently_are_rejected_by_verification_and_logged() {
    let b = run_corridor(false);
    let aliased = closures_to_a(&b);
    assert!(!aliased.is_empty(), "the look-alike stretch must be tried");
    for r in &aliased {
        assert_eq!(r.kind, ClosureKind::Visual);
        let by_geometry = matches!(
            r.reason,
            ClosureReason::TooFewInliers | ClosureReason::TooFewCorrespondences
        );
        assert!(!r.accepted && by_geometry, "{r:?}");
        assert!(r.score >= 0.3 && r.inliers < 15, "{r:?}");
        assert!(r.error_sigma.is_nan());
    }
    // Appearance alone would have closed it: the full view of B scores like a true revisit.
    assert!(
        aliased
            .iter()
            .any(|r| r.reason == ClosureReason::TooFewInliers && r.score > 0.8),
        "{aliased:?}"
    );
    assert_eq!(b.accepted_closures(), (0, 0));
    assert!(
        b.graph()
            .edges()
            .iter()
            .all(|e| e.kind == EdgeKind::Odometry)
    );
    assert!(!b.map_dirty());
}

#[test]
fn the_same_arrangement_at_another_place_is_rejected_as_too_far_and_logged() {
    let b = run_corridor(true);
    let aliased = closures_to_a(&b);
    assert!(!aliased.is_empty(), "the copied stretch must be tried");
    // The features agree, so verification passes; the 8 m it would move the robot does not.
    assert!(
        aliased
            .iter()
            .any(|r| r.inliers >= 15 && r.reason == ClosureReason::TooFar)
    );
    for r in &aliased {
        assert!(!r.accepted, "{r:?}");
    }
    assert_eq!(b.accepted_closures(), (0, 0));
    assert!(
        b.graph()
            .edges()
            .iter()
            .all(|e| e.kind == EdgeKind::Odometry)
    );
}

#[test]
fn loops_csv_and_slam_tum_have_the_documented_layout() {
    let records = [
        ClosureRecord {
            stamp_ns: 12_500_000_000,
            kind: ClosureKind::Visual,
            from: 40,
            to: 3,
            accepted: true,
            reason: ClosureReason::Accepted,
            score: 0.8125,
            inliers: 42,
            error_sigma: 1.25,
        },
        ClosureRecord {
            stamp_ns: 1_000_000_001,
            kind: ClosureKind::Proximity,
            from: 12,
            to: 1,
            accepted: false,
            reason: ClosureReason::IcpDegenerate,
            score: 0.5,
            inliers: 0,
            error_sigma: f64::NAN,
        },
    ];
    let mut csv = Vec::new();
    write_loops_csv(&records, &mut csv).unwrap();
    assert_eq!(
        String::from_utf8(csv).unwrap(),
        "stamp_s,kind,from,to,accepted,reason,score,inliers,error_sigma\n\
         12.500000000,visual,40,3,true,accepted,0.812500,42,1.250000\n\
         1.000000001,proximity,12,1,false,icp_degenerate,0.500000,0,NaN\n"
    );
    let info = |stamp_ns, x, y, theta| KeyframeInfo {
        id: 0,
        stamp_ns,
        pose: Pose2::new(x, y, theta),
        camera_angle: 0.0,
        words: 0,
    };
    let kfs = [
        info(1_500_000_000, 1.0, -2.0, FRAC_PI_2),
        info(2_000_000_007, 0.25, 0.0, -FRAC_PI_2),
        info(3_000_000_000, 0.0, 0.5, std::f64::consts::PI),
    ];
    let mut tum = Vec::new();
    write_slam_tum(kfs.into_iter(), &mut tum).unwrap();
    assert_eq!(
        String::from_utf8(tum).unwrap(),
        "1.500000000 1.000000000 -2.000000000 0 0 0 0.707106781 0.707106781\n\
         2.000000007 0.250000000 0.000000000 0 0 0 -0.707106781 0.707106781\n\
         3.000000000 0.000000000 0.500000000 0 0 0 1.000000000 0.000000000\n"
    );
}

/// Every cell's log-odds state, as bits: observed flag and probability.
fn cells(g: &LogOddsGrid) -> Vec<(bool, u64)> {
    let mut out = Vec::with_capacity(g.width() * g.height());
    for y in 0..g.height() {
        for x in 0..g.width() {
            let c = model::grid::CellIndex::new(x, y);
            out.push((
                g.is_observed(c).unwrap(),
                g.probability(c).unwrap().to_bits(),
            ));
        }
    }
    out
}

/// The grid rebuilt from scratch from what the back end says it drew.
fn rebuilt(b: &SlamBackend) -> LogOddsGrid {
    let frames: Vec<([f64; 3], &planner::mapping::DepthRays)> = b.grid_frames().collect();
    LogOddsGrid::rebuild(b.current_grid(), frames.iter().map(|(p, r)| (p, *r))).unwrap()
}

/// The grid rebuilt from scratch at the optimised poses.
fn rebuilt_at_optimised(b: &SlamBackend) -> LogOddsGrid {
    let poses: Vec<[f64; 3]> = b
        .keyframes()
        .map(|k| [k.pose.x, k.pose.y, k.pose.theta])
        .collect();
    let rays = b.grid_frames().map(|(_, r)| r);
    LogOddsGrid::rebuild(b.current_grid(), poses.iter().zip(rays)).unwrap()
}

#[test]
fn the_reassembled_grid_is_the_rebuild_at_the_optimised_poses_and_is_rate_limited() {
    let config = Config::default();
    let mut b = SlamBackend::new(&config, [0.0, 0.0, 0.0]).unwrap();
    let odometry = Odometry {
        heading_drift: LOOP_DRIFT,
        scans: false,
        ..Odometry::default()
    };
    let script = loop_script();
    // Three sides: no closure yet. A forced assembly starts the interval's clock.
    let d1 = drive(
        &mut b,
        &loop_room(),
        Pose2::IDENTITY,
        0.0,
        &script[..6],
        odometry,
        5,
    );
    assert_eq!(b.accepted_closures(), (0, 0));
    assert!(!b.map_dirty());
    let t = d1.last_stamp_ns;
    let before = cells(b.current_grid());
    assert_eq!(cells(b.grid(t, true).unwrap()), before, "nothing moved yet");
    assert_eq!(before, cells(&rebuilt(&b)));

    // The return closes the loop and moves the early keyframes by many cells.
    let d2 = slam_world::drive_from(&mut b, &loop_room(), d1.end, &script[6..], odometry, 6);
    assert!(b.accepted_closures().0 > 0);
    assert!(b.map_dirty());
    // The grid is still what was drawn, at the poses of the time, not the optimised ones.
    assert_eq!(cells(b.current_grid()), cells(&rebuilt(&b)));
    assert_ne!(cells(b.current_grid()), cells(&rebuilt_at_optimised(&b)));
    // 1 s after the last assembly: within the 2 s interval, the grid is returned as it is.
    let stale = cells(b.current_grid());
    assert_eq!(cells(b.grid(t + 1_000_000_000, false).unwrap()), stale);
    assert!(b.map_dirty());
    // Once the interval has passed it is re-assembled: the rebuild at the optimised poses.
    let g = cells(b.grid(t + 2_000_000_000, false).unwrap());
    assert!(!b.map_dirty());
    assert_eq!(g, cells(&rebuilt_at_optimised(&b)));

    // Driving on along the first side closes against it at every keyframe, but those closures
    // move the graph by less than the tolerance: no re-assembly is owed.
    let d3 = slam_world::drive_from(
        &mut b,
        &loop_room(),
        d2.end,
        &[straight(0.4, 0.25)],
        odometry,
        7,
    );
    assert!(d3.keyframes.iter().all(|k| k.outcome.accepted > 0));
    let moved = b
        .keyframes()
        .zip(b.grid_frames())
        .map(|(k, (p, _))| {
            let d = Pose2::new(p[0], p[1], p[2]);
            let (e, th) = pose_error(&k.pose, &d);
            (e + 4.0 * th, k.id)
        })
        .fold((0.0, 0), |a, b| if b.0 > a.0 { b } else { a });
    eprintln!(
        "largest move since drawn: {:.4} m (keyframe {})",
        moved.0, moved.1
    );
    assert!(!b.map_dirty());
    assert_eq!(cells(b.current_grid()), cells(&rebuilt(&b)));
    // A forced assembly redraws at the optimised poses all the same.
    let g = cells(b.grid(d3.last_stamp_ns, true).unwrap());
    assert_eq!(g, cells(&rebuilt_at_optimised(&b)));
}

/// Everything a run produced that should repeat bit for bit.
fn fingerprint(b: &mut SlamBackend, t: u64) -> (Vec<u64>, Vec<String>, Vec<(bool, u64)>) {
    let poses = b
        .keyframes()
        .flat_map(|k| [k.pose.x, k.pose.y, k.pose.theta])
        .map(f64::to_bits)
        .collect();
    let log = b
        .closures()
        .iter()
        .map(|r| format!("{r:?} {} {}", r.score.to_bits(), r.error_sigma.to_bits()))
        .collect();
    let grid = cells(b.grid(t, true).unwrap());
    (poses, log, grid)
}

#[test]
fn the_same_input_sequence_gives_bit_identical_results() {
    let (mut a, da) = run_loop(true);
    let (mut b, db) = run_loop(true);
    assert!(a.accepted_closures().0 > 0 && a.accepted_closures().1 > 0);
    assert_eq!(
        fingerprint(&mut a, da.last_stamp_ns),
        fingerprint(&mut b, db.last_stamp_ns)
    );
}

/// Not a test: the cost of a map re-assembly with 1200 keyframes of 256 rays.
/// `cargo test -p planner --release --test slam_backend -- --ignored --nocapture cost`
#[test]
#[ignore]
fn cost_of_reassembly() {
    use std::time::Instant;
    let config = Config::default();
    // 1200 camera frames at random poses in a 10 m × 8 m room: most rays return within 4 m.
    let room = World::room([-5.0, -4.0], [5.0, 4.0]);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let frames: Vec<([f64; 3], publishers::msg::camera::CameraFrame)> = (0..1200)
        .map(|_| {
            let p = Pose2::new(
                rng.random_range(-4.0..4.0),
                rng.random_range(-3.0..3.0),
                rng.random_range(-3.1..3.1),
            );
            ([p.x, p.y, p.theta], room.camera_frame(p, 0, 0.0, &mut rng))
        })
        .collect();
    let grid = SlamBackend::new(&config, [0.0; 3])
        .unwrap()
        .current_grid()
        .clone();
    let full: Vec<planner::mapping::DepthRays> = frames
        .iter()
        .map(|(_, f)| planner::mapping::DepthRays::from_camera_frame(f))
        .collect();
    let thinned: Vec<planner::mapping::DepthRays> = frames
        .iter()
        .map(|(_, f)| planner::slam::map_rays(f, 0.05, 4.0))
        .collect();
    for (name, rays) in [("256 rays", &full), ("map_rays", &thinned)] {
        let mut times = Vec::new();
        for _ in 0..5 {
            let t = Instant::now();
            let g =
                LogOddsGrid::rebuild(&grid, frames.iter().map(|f| &f.0).zip(rays.iter())).unwrap();
            times.push(t.elapsed().as_secs_f64() * 1e3);
            std::hint::black_box(g);
        }
        times.sort_by(f64::total_cmp);
        eprintln!(
            "re-assembly, 1200 frames, {name} ({} per frame): min {:.1} ms, median {:.1} ms, max {:.1} ms",
            rays[0].depths.len(),
            times[0],
            times[2],
            times[4]
        );
    }
}

/// Not a test: the cost of a long run, laps of the loop room until 1200 keyframes, with scans.
#[test]
#[ignore]
fn cost_of_a_long_run() {
    use std::time::Instant;
    let config = Config::default();
    let mut backend = SlamBackend::new(&config, [0.0; 3]).unwrap();
    let odometry = Odometry {
        heading_drift: LOOP_DRIFT,
        ..Odometry::default()
    };
    let mut state = slam_world::DriveState::at(Pose2::IDENTITY, 0.3);
    let lap = {
        let mut s = loop_script();
        s.pop(); // end each lap at the start, facing the first side again
        s
    };
    let t = Instant::now();
    let mut lap_ms = Vec::new();
    let mut seed = 100;
    let target: usize = std::env::var("SLAM_COST_KEYFRAMES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1200);
    while backend.keyframes().count() < target {
        let l = Instant::now();
        let d = slam_world::drive_from(&mut backend, &loop_room(), state, &lap, odometry, seed);
        lap_ms.push((backend.keyframes().count(), l.elapsed().as_secs_f64() * 1e3));
        state = d.end;
        seed += 1;
    }
    let n = backend.keyframes().count();
    eprintln!(
        "long run: {n} keyframes, {} closure attempts, accepted {:?}, {:.0} ms in all",
        backend.closures().len(),
        backend.accepted_closures(),
        t.elapsed().as_secs_f64() * 1e3
    );
    for (k, ms) in &lap_ms {
        eprintln!("  lap ending at {k} keyframes: {ms:.0} ms");
    }
    let t = Instant::now();
    backend.grid(u64::MAX, true).unwrap();
    eprintln!(
        "  its re-assembly: {:.1} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
}

#[test]
fn a_frame_with_non_finite_or_unmappable_input_is_refused_and_changes_nothing() {
    use planner::slam::{FrameInput, OdometrySample, SlamError};
    let mut b = SlamBackend::new(&Config::default(), [0.0, 0.0, 0.0]).unwrap();
    let world = loop_room();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let frame = world.camera_frame(Pose2::IDENTITY, 0, 0.0, &mut rng);
    let scan = world.scan(Pose2::IDENTITY, 0, 0.0, &mut rng);
    let good = OdometrySample {
        camera: Pose2::IDENTITY,
        covariance: [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4],
    };
    let input = |odometry, camera_angle, scan_pose| FrameInput {
        stamp_ns: 1_000,
        odometry,
        camera_angle,
        camera: &frame,
        scan: Some((&scan, scan_pose)),
    };
    let mut nan_cov = good;
    nan_cov.covariance[4] = f64::NAN;
    let nan_pose = OdometrySample {
        camera: Pose2 {
            x: f64::NAN,
            ..Pose2::IDENTITY
        },
        ..good
    };
    for bad in [
        input(nan_pose, 0.0, Pose2::IDENTITY),
        input(nan_cov, 0.0, Pose2::IDENTITY),
        input(good, f64::INFINITY, Pose2::IDENTITY),
        input(good, 0.0, Pose2::new(0.0, f64::NAN, 0.0)),
    ] {
        assert!(matches!(b.offer(&bad), Err(SlamError::NotFinite { .. })));
    }
    let mut bad_rays = frame;
    bad_rays.ray_depth[4] = -1.0;
    let bad = FrameInput {
        camera: &bad_rays,
        ..input(good, 0.0, Pose2::IDENTITY)
    };
    assert!(matches!(b.offer(&bad), Err(SlamError::Rays { .. })));
    assert_eq!(b.keyframes().count(), 0);
    assert_eq!(cells(b.current_grid()), cells(&rebuilt(&b)));
    assert_eq!(b.current_grid().known_cells(), 0);
    // The refused frames did not advance the keyframe rule: the same stamp still makes the first.
    let outcome = b.offer(&input(good, 0.0, Pose2::IDENTITY)).unwrap();
    assert_eq!(outcome.keyframe, Some(0));
    assert!(b.current_grid().known_cells() > 0);
}
