//! The obstacle stage on simulator-like scans: a person-sized disc walking through a static room
//! is tracked, listed first and given its velocity; a robot driving along a wall past pillars and
//! table legs makes nothing move; the static list is the nearest point of each straight piece in
//! the odometry frame (isolated returns: the 10 nearest), so both jambs of a door and both walls of
//! a corner are on it where the 10 nearest raw returns all land on one; and the outputs repeat bit
//! for bit.

mod synthetic;

use model::config::{Config, Scenario};
use model::grid::Cell;
use planner::obstacles::ObstacleTracker;
use publishers::msg::plan::Obstacles;
use publishers::msg::scan::{SCAN_BEAMS, Scan};
use synthetic::{World, allocations};

const DT_NS: u64 = 100_000_000;
/// The message goes out a little after the scan it is built from.
const LAG_NS: u64 = 20_000_000;

fn tracker() -> ObstacleTracker {
    ObstacleTracker::new(&Config::default_for(Scenario::Hh)).unwrap()
}

/// One step of a walk: the scan's stamp, the disc's centre at the message's time, the output.
struct Step {
    now_ns: u64,
    disc_at_now: [f64; 2],
    out: Obstacles,
}

/// A disc of `radius` walking from `from` at `velocity` through `world` for `seconds`, seen by
/// a static robot at `robot`.
fn walk(
    world: &mut World,
    robot: [f64; 3],
    from: [f64; 2],
    velocity: [f64; 2],
    radius: f64,
    seconds: f64,
) -> (Vec<Step>, ObstacleTracker, std::time::Duration) {
    let mut t = tracker();
    let mut steps = vec![];
    let mut cost = std::time::Duration::ZERO;
    let n = (seconds * 10.0).round() as u64;
    for k in 0..=n {
        let s = k as f64 * 0.1;
        world.discs = vec![(
            [from[0] + velocity[0] * s, from[1] + velocity[1] * s],
            radius,
        )];
        let stamp = 1_000_000_000 + k * DT_NS;
        let scan = world.scan(robot, stamp, 1000 + k);
        let now = stamp + LAG_NS;
        let lag = LAG_NS as f64 * 1e-9;
        let started = std::time::Instant::now();
        t.offer_scan(&scan, robot);
        let out = t.obstacles(now, robot, []);
        cost += started.elapsed();
        steps.push(Step {
            now_ns: now,
            disc_at_now: [
                from[0] + velocity[0] * (s + lag),
                from[1] + velocity[1] * (s + lag),
            ],
            out,
        });
    }
    (steps, t, cost / (n as u32 + 1))
}

/// Checks the steps after `settle` s: the disc's points come first, tracked, on its surface (at
/// the message's time), with its velocity; nothing else is tracked. Returns the worst velocity
/// error.
fn check_walk(steps: &[Step], velocity: [f64; 2], radius: f64, settle: f64) -> f64 {
    let mut worst = 0.0f64;
    for (k, step) in steps.iter().enumerate() {
        let o = step.out.obstacles();
        let tracked = o.iter().filter(|p| p.tracked == 1).count();
        if (k as f64) * 0.1 < settle {
            continue;
        }
        assert!(
            (1..=2).contains(&tracked),
            "step {k}: {tracked} tracked in {o:?}"
        );
        assert!(
            o[..tracked].iter().all(|p| p.tracked == 1),
            "step {k}: tracked points must come first: {o:?}"
        );
        for p in &o[..tracked] {
            let c = step.disc_at_now;
            let off = (p.position[0] - c[0]).hypot(p.position[1] - c[1]) - radius;
            assert!(off.abs() < 0.05, "step {k}: {off} m off the disc: {p:?}");
            let e = (p.velocity[0] - velocity[0]).hypot(p.velocity[1] - velocity[1]);
            worst = worst.max(e);
            assert!(e < 0.1, "step {k}: velocity {:?}", p.velocity);
        }
        assert_eq!(o.len(), 10, "step {k}");
        assert_eq!(step.out.header.stamp_ns, step.now_ns);
    }
    worst
}

#[test]
fn obstacles_a_disc_walking_across_a_static_room_is_tracked_with_its_velocity_and_first() {
    let mut world = World::room();
    let (velocity, radius) = ([0.5, 0.0], 0.25);
    let (steps, mut t, cost) = walk(
        &mut world,
        [0.0, 1.2, 0.3],
        [-2.8, -0.6],
        velocity,
        radius,
        8.0,
    );
    // Not before the confirmation (two sightings for a velocity, then 5 with evidence).
    assert!(
        steps[..6]
            .iter()
            .all(|s| s.out.obstacles().iter().all(|p| p.tracked == 0))
    );
    let worst = check_walk(&steps, velocity, radius, 1.5);
    assert_eq!(t.moving_tracks(), 1);
    // A step with a moving track and a full history allocates nothing.
    let robot = [0.0, 1.2, 0.3];
    let scan = world.scan(robot, 1_000_000_000 + 81 * DT_NS, 9);
    let before = allocations();
    t.offer_scan(&scan, robot);
    let out = t.obstacles(1_000_000_000 + 81 * DT_NS + LAG_NS, robot, []);
    assert_eq!(allocations(), before, "offer_scan + obstacles allocated");
    assert_eq!(out.obstacles()[0].tracked, 1);
    eprintln!(
        "across: worst velocity error {worst:.3} m/s, {} tracks, {:.1} µs per scan",
        t.tracks(),
        cost.as_secs_f64() * 1e6
    );
}

#[test]
fn obstacles_a_disc_walking_straight_away_from_the_robot_is_tracked_too() {
    // Seen from behind, the disc only ever stands where the last scans saw it: the evidence is
    // the space it left, which the new scan sees through.
    let mut world = World::room();
    let (velocity, radius) = ([0.5, 0.0], 0.25);
    let (steps, t, _) = walk(
        &mut world,
        [-3.4, 1.5, 0.0],
        [-2.3, 1.5],
        velocity,
        radius,
        5.0,
    );
    let worst = check_walk(&steps, velocity, radius, 1.5);
    assert_eq!(t.moving_tracks(), 1);
    eprintln!("away: worst velocity error {worst:.3} m/s");
}

/// A 21 × 4.5 m hall: a long wall along y = −1, pillars, table legs and a box.
fn hall() -> World {
    let mut w = World::empty(24.0);
    let g = &mut w.grid;
    g.fill_rect([-10.6, -1.1], [10.6, -1.0], Cell::Occupied);
    g.fill_rect([-10.6, 3.5], [10.6, 3.6], Cell::Occupied);
    g.fill_rect([-10.6, -1.0], [-10.5, 3.5], Cell::Occupied);
    g.fill_rect([10.5, -1.0], [10.6, 3.5], Cell::Occupied);
    for c in [[-3.0, 1.0], [0.0, 1.8], [3.0, 1.0], [-6.0, 2.5]] {
        g.fill_disc(c, 0.15, Cell::Occupied);
    }
    for c in [[1.5, 0.3], [1.9, 0.3], [1.5, 0.7], [1.9, 0.7]] {
        g.fill_disc(c, 0.03, Cell::Occupied);
    }
    g.fill_rect([-1.4, 0.4], [-1.0, 0.8], Cell::Occupied);
    w
}

#[test]
fn obstacles_a_robot_driving_along_a_wall_past_furniture_makes_nothing_move() {
    let world = hall();
    // Base yaw along the wall, then crabbing at 40° to it (the omni base).
    for yaw in [0.0, 0.7] {
        let mut t = tracker();
        let mut most_tracks = 0;
        for k in 0..=50u64 {
            let s = k as f64 * 0.1;
            let truth = [-2.5 + 0.4 * s, -0.4, yaw];
            // The pose from the state estimate drifts: 1 cm/s along x, 0.2°/s in yaw.
            let pose = [
                truth[0] + 0.01 * s,
                truth[1],
                truth[2] + 0.2f64.to_radians() * s,
            ];
            let stamp = 1_000_000_000 + k * DT_NS;
            let scan = world.scan(truth, stamp, 2000 + k);
            t.offer_scan(&scan, pose);
            let out = t.obstacles(stamp + LAG_NS, pose, []);
            assert!(
                out.obstacles().iter().all(|p| p.tracked == 0),
                "yaw {yaw}, step {k}: {out:?}"
            );
            assert_eq!(t.moving_tracks(), 0, "yaw {yaw}, step {k}");
            assert_eq!(out.count, 10);
            most_tracks = most_tracks.max(t.tracks());
        }
        // The pillars, legs and box were followed all along; they just never moved.
        eprintln!("along the wall, yaw {yaw}: up to {most_tracks} tracks");
        assert!(most_tracks >= 4, "{most_tracks}");
    }
}

/// A scan with returns only on the given (bearing in degrees, range) beams.
fn sparse_scan(stamp_ns: u64, returns: &[(i32, f64)]) -> Scan {
    let mut s = World::empty(4.0).scan([0.0; 3], stamp_ns, 0);
    s.ranges = [f64::INFINITY; SCAN_BEAMS];
    for &(deg, r) in returns {
        s.ranges[(180 + deg) as usize] = r;
    }
    s
}

#[test]
fn obstacles_static_points_are_the_ten_nearest_in_the_odometry_frame() {
    let mut t = tracker();
    let empty = t.obstacles(5, [0.0; 3], []);
    assert_eq!((empty.count, empty.header.stamp_ns), (0, 5));
    // Twelve isolated returns, at bearings whose sines and cosines are known by heart: each is a
    // piece of its own, more than the filler spacing from the others, so the list is the 10
    // nearest.
    let returns = [
        (0, 0.5),
        (90, 1.0),
        (-90, 1.5),
        (-180, 2.0),
        (30, 2.5),
        (-30, 3.0),
        (45, 3.5),
        (-45, 4.0),
        (120, 4.5),
        (-120, 5.0),
        (150, 5.5),
        (-150, 6.0),
    ];
    // The wall of the empty world is 2 m away; the scan's own returns replace it. The robot
    // stands at (1, 2) facing +y.
    let pose = [1.0, 2.0, std::f64::consts::FRAC_PI_2];
    t.offer_scan(&sparse_scan(1_000, &returns), pose);
    let out = t.obstacles(2_000, pose, []);
    // Beam at bearing b and range r lands at (1 − r·sin b, 2 + r·cos b).
    const H: f64 = std::f64::consts::FRAC_1_SQRT_2;
    /// √3/2 = sin 60° = cos 30°.
    const S3: f64 = 0.866_025_403_784_438_6;
    let expected = [
        [1.0, 2.5],
        [0.0, 2.0],
        [2.5, 2.0],
        [1.0, 0.0],
        [-0.25, 2.0 + 2.5 * S3],
        [2.5, 2.0 + 3.0 * S3],
        [1.0 - 3.5 * H, 2.0 + 3.5 * H],
        [1.0 + 4.0 * H, 2.0 + 4.0 * H],
        [1.0 - 4.5 * S3, -0.25],
        [1.0 + 5.0 * S3, -0.5],
    ];
    assert_eq!(out.count, 10);
    assert_eq!(out.header.stamp_ns, 2_000);
    for (k, (o, e)) in out.obstacles().iter().zip(&expected).enumerate() {
        assert!(
            (o.position[0] - e[0]).abs() < 1e-9 && (o.position[1] - e[1]).abs() < 1e-9,
            "{k}: {:?} vs {e:?}",
            o.position
        );
        assert_eq!((o.velocity, o.tracked), ([0.0; 2], 0));
    }
    // Asked from elsewhere, the same points are sorted by the distance from there.
    let there = [4.0, 0.0, -1.0];
    let out = t.obstacles(2_000, there, []);
    let d = |p: [f64; 2]| (p[0] - there[0]).hypot(p[1] - there[1]);
    let got: Vec<f64> = out.obstacles().iter().map(|o| d(o.position)).collect();
    assert!(got.windows(2).all(|w| w[0] <= w[1]), "{got:?}");
    // Brute force: the 10 nearest of all 12 returns, in the odometry frame.
    let mut all: Vec<f64> = returns
        .iter()
        .map(|&(deg, r)| {
            let b = (deg as f64).to_radians();
            d([1.0 - r * b.sin(), 2.0 + r * b.cos()])
        })
        .collect();
    all.sort_by(f64::total_cmp);
    for (g, a) in got.iter().zip(&all[..10]) {
        assert!((g - a).abs() < 1e-9, "{got:?} vs {all:?}");
    }
    // A scan failing validation changes nothing.
    let mut bad = sparse_scan(3_000, &returns);
    bad.ranges[3] = f64::NAN;
    t.offer_scan(&bad, pose);
    assert_eq!(t.obstacles(2_000, there, []), out);
}

#[test]
fn obstacles_are_bit_identical_between_runs() {
    let run = || {
        let mut world = World::room();
        let (steps, _, _) = walk(
            &mut world,
            [0.0, 1.2, 0.3],
            [-2.8, -0.6],
            [0.5, 0.0],
            0.25,
            4.0,
        );
        steps
            .iter()
            .flat_map(|s| {
                let mut bits = vec![u64::from(s.out.count)];
                for o in s.out.obstacles() {
                    bits.extend(o.position.iter().chain(&o.velocity).map(|v| v.to_bits()));
                    bits.push(u64::from(o.tracked));
                }
                bits
            })
            .collect::<Vec<_>>()
    };
    let a = run();
    assert!(a.len() > 40 * 10 * 5);
    assert_eq!(a, run());
}

/// The old rule, for comparison: the 10 nearest returns of `scan` taken at `pose`, in the world.
fn ten_nearest_raw(scan: &Scan, pose: [f64; 3]) -> Vec<[f64; 2]> {
    let mut all: Vec<(f64, [f64; 2])> = scan
        .ranges()
        .iter()
        .enumerate()
        .filter(|(_, r)| r.is_finite())
        .map(|(i, &r)| {
            let a = pose[2] + scan.bearing(i);
            (r, [pose[0] + r * a.cos(), pose[1] + r * a.sin()])
        })
        .collect();
    all.sort_by(|a, b| a.0.total_cmp(&b.0));
    all.iter().take(10).map(|&(_, p)| p).collect()
}

/// A door 0.8 m wide in a 0.1 m wall along y ∈ [0, 0.1]: the left jamb ends at x = 0, the right
/// one starts at x = 0.8.
fn door() -> World {
    let mut w = World::empty(8.0);
    w.grid.fill_rect([-3.0, 0.0], [0.0, 0.1], Cell::Occupied);
    w.grid.fill_rect([0.8, 0.0], [3.0, 0.1], Cell::Occupied);
    w
}

/// The static points of the message for one scan of `world` from `pose`.
fn static_points(world: &World, pose: [f64; 3]) -> Vec<[f64; 2]> {
    let mut t = tracker();
    t.offer_scan(&world.scan(pose, 1_000_000_000, 7), pose);
    let out = t.obstacles(1_000_000_000 + LAG_NS, pose, []);
    assert!(out.obstacles().iter().all(|o| o.tracked == 0), "{out:?}");
    out.obstacles().iter().map(|o| o.position).collect()
}

#[test]
fn obstacles_in_front_of_a_door_both_jambs_are_listed() {
    // Standing before the door, off its centre: the right jamb's corner is 0.40 m away, the left
    // one's 0.69 m.
    let world = door();
    let pose = [0.6, -0.35, 0.3];
    let scan = world.scan(pose, 1_000_000_000, 7);
    let on_left = |p: &[f64; 2]| p[0] <= 0.05 && (-0.05..=0.15).contains(&p[1]);
    let on_right = |p: &[f64; 2]| p[0] >= 0.75 && (-0.05..=0.15).contains(&p[1]);
    // The old rule: all ten on the right jamb.
    let old = ten_nearest_raw(&scan, pose);
    assert!(old.iter().all(on_right), "{old:?}");
    // One point per piece: both jambs, the left one at its corner.
    let new = static_points(&world, pose);
    assert_eq!(new.len(), 10, "{new:?}");
    assert!(new.iter().any(on_right), "{new:?}");
    let left_corner = new
        .iter()
        .filter(|p| on_left(p))
        .map(|p| p[0].hypot(p[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(
        left_corner < 0.08,
        "{left_corner} m from the corner: {new:?}"
    );
    // The nearest point overall is the same under both rules (to rounding: the planner projects
    // the beam through the pose differently), and comes first.
    assert!(
        (new[0][0] - old[0][0]).hypot(new[0][1] - old[0][1]) < 1e-9,
        "{new:?} {old:?}"
    );
}

#[test]
fn obstacles_in_a_room_corner_both_walls_are_listed() {
    // Walls along x = 0 and y = 0 meeting at the origin; the robot 0.5 m from the first and
    // 0.9 m from the second.
    let mut world = World::empty(8.0);
    world
        .grid
        .fill_rect([-0.1, -0.1], [0.0, 3.0], Cell::Occupied);
    world
        .grid
        .fill_rect([-0.1, -0.1], [3.0, 0.0], Cell::Occupied);
    let pose = [0.5, 0.9, -0.4];
    let scan = world.scan(pose, 1_000_000_000, 7);
    let on_side = |p: &[f64; 2]| p[0].abs() < 0.05 && p[1] > 0.05;
    let on_floor = |p: &[f64; 2]| p[1].abs() < 0.05 && p[0] > 0.05;
    let old = ten_nearest_raw(&scan, pose);
    assert!(old.iter().all(on_side), "{old:?}");
    let new = static_points(&world, pose);
    assert!(new.iter().any(on_side), "{new:?}");
    // The second wall's point is its nearest: the foot of the perpendicular at (0.5, 0).
    let floor = new
        .iter()
        .filter(|p| on_floor(p))
        .map(|p| (p[0] - 0.5).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(floor < 0.05, "{floor}: {new:?}");
    // Filler points keep their spacing.
    for (i, p) in new.iter().enumerate() {
        for q in &new[..i] {
            let d = (p[0] - q[0]).hypot(p[1] - q[1]);
            assert!(d >= 0.05, "{p:?} and {q:?} are {d} m apart");
        }
    }
}

/// A corridor 1.2 m wide along x with a 5 cm step in its lower wall from x = 0.5 on (the lower
/// wall's face at y = 0, then y = 0.05) and four pillars along the upper wall.
fn corridor_with_a_step() -> World {
    let mut w = World::empty(8.0);
    w.grid.fill_rect([-3.0, -0.1], [3.0, 0.0], Cell::Occupied);
    w.grid.fill_rect([0.5, 0.0], [3.0, 0.05], Cell::Occupied);
    w.grid.fill_rect([-3.0, 1.2], [3.0, 1.3], Cell::Occupied);
    for x in [-1.0, -0.4, 0.3, 1.0] {
        w.grid.fill_rect([x, 1.0], [x + 0.1, 1.2], Cell::Occupied);
    }
    w
}

#[test]
fn obstacles_a_robot_sliding_along_a_wall_gets_the_step_ahead_of_it_on_its_path() {
    // 0.245 m from the wall, 0.25 m before the step: its own nearest points are abeam, and the
    // step's face, which the disc (0.22 m) would hit, is 0.195 m from its line of motion.
    let world = corridor_with_a_step();
    let pose = [0.25, 0.245, 0.0];
    let mut t = tracker();
    t.offer_scan(&world.scan(pose, 1_000_000_000, 7), pose);
    let on_step_ahead = |o: &[f64; 2]| (0.5..=1.3).contains(&o[0]) && (0.03..=0.07).contains(&o[1]);
    let still = t.obstacles(1_000_000_000 + LAG_NS, pose, []);
    let still: Vec<[f64; 2]> = still.obstacles().iter().map(|o| o.position).collect();
    assert_eq!(still.len(), 10, "{still:?}");
    assert!(!still.iter().any(on_step_ahead), "{still:?}");
    // A plan along the wall: the step's face 0.5 m and 1 m ahead on the path is listed.
    let along = t.obstacles(1_000_000_000 + LAG_NS, pose, [[1.25, 0.245], [2.5, 0.245]]);
    let along: Vec<[f64; 2]> = along.obstacles().iter().map(|o| o.position).collect();
    assert!(along.iter().any(on_step_ahead), "{along:?}");
    // The same through a waypoint 2 cm ahead: the walk goes on along the next segment.
    let bent = t.obstacles(1_000_000_000 + LAG_NS, pose, [[0.27, 0.245], [2.5, 0.245]]);
    let bent: Vec<[f64; 2]> = bent.obstacles().iter().map(|o| o.position).collect();
    assert!(bent.iter().any(on_step_ahead), "{bent:?}");
    // The same pose with the plan leading back the other way: the step is not listed. The
    // look-ahead follows the path, whatever the robot faces.
    let back = t.obstacles(1_000_000_000 + LAG_NS, pose, [[-1.0, 0.245]]);
    let back: Vec<[f64; 2]> = back.obstacles().iter().map(|o| o.position).collect();
    assert!(!back.iter().any(on_step_ahead), "{back:?}");
}
