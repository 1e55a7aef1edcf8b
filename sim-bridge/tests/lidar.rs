//! The lidar against analytic ranges in a known room; the accelerated caster against `model`'s
//! exact one; moving obstacles in the scan, in the camera's depth rays, and in the robot's way.

mod common;

use std::f64::consts::PI;

use common::{Driver, noise_free, pose, room};
use glam::DVec2;
use model::grid::Cell;
use model::raycast::{RangeLimits, Ray, RayHit, UnknownCells};
use model::world::World;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_bridge::SimNode;

/// Distance from `p` inside the box [0, w] × [0, h] along `angle` to its boundary.
fn to_box(p: [f64; 2], angle: f64, w: f64, h: f64) -> f64 {
    let (s, c) = angle.sin_cos();
    let tx = if c > 0.0 {
        (w - p[0]) / c
    } else if c < 0.0 {
        -p[0] / c
    } else {
        f64::INFINITY
    };
    let ty = if s > 0.0 {
        (h - p[1]) / s
    } else if s < 0.0 {
        -p[1] / s
    } else {
        f64::INFINITY
    };
    tx.min(ty)
}

#[test]
fn ranges_in_a_room_are_the_analytic_distances() {
    let mut config = noise_free();
    config.sensors.lidar.range_resolution = 0.0;
    let (p, yaw) = ([1.5, 1.2], 0.3);
    for resolution in [0.0, 0.01] {
        config.sensors.lidar.range_resolution = resolution;
        let node = SimNode::new(&config, &room(6.0, 4.0, ""), pose(p[0], p[1], yaw), 1).unwrap();
        let mut d = Driver::new(node);
        let mut scans = 0;
        d.idle(0.1, |tick| {
            let Some(scan) = tick.scan else { return };
            scans += 1;
            assert_eq!(scan.count, 360);
            assert_eq!(scan.angle_min, -PI);
            for (i, &r) in scan.ranges().iter().enumerate() {
                let want = to_box(p, yaw + scan.bearing(i), 6.0, 4.0);
                let tolerance = if resolution > 0.0 {
                    0.005 + 1e-12
                } else {
                    1e-9
                };
                assert!((r - want).abs() <= tolerance, "beam {i}: {r} vs {want}");
            }
            assert!(publishers::Message::validate(scan).is_ok());
        });
        assert_eq!(scans, 1);
    }
}

#[test]
fn the_accelerated_caster_agrees_with_models_exact_one() {
    let world = World::load("apartment").unwrap();
    let config = noise_free();
    let start = world.start_pose(None).unwrap();
    let node = SimNode::new(&config, &world, start, 1).unwrap();
    let caster = node.caster();
    let grid = world.grid();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let [ox, oy] = grid.origin();
    let [sx, sy] = grid.size_m();
    let mut hits = 0;
    for k in 0..20_000 {
        // Mostly free origins, some anywhere (in walls, outside the map).
        let o = loop {
            let o = [
                ox - 1.0 + rng.random::<f64>() * (sx + 2.0),
                oy - 1.0 + rng.random::<f64>() * (sy + 2.0),
            ];
            if k % 10 == 0 || grid.cell_at(o) == Cell::Free {
                break o;
            }
        };
        // Some rays along the axes and diagonals, where the closed-cell rule matters.
        let angle = if k % 7 == 0 {
            f64::from(k % 8) * PI / 4.0
        } else {
            rng.random::<f64>() * 2.0 * PI
        };
        let max = if k % 3 == 0 { 4.0 } else { 50.0 };
        let ray = Ray::from_angle(o, angle).unwrap();
        let exact = match grid.cast(
            &ray,
            RangeLimits::new(0.0, max).unwrap(),
            UnknownCells::Block,
        ) {
            RayHit::Hit(t) | RayHit::TooClose(t) => Some(t),
            RayHit::Miss => None,
        };
        let [dx, dy] = ray.direction();
        let fast = caster.grid_hit(DVec2::from(o), DVec2::new(dx, dy), max);
        match (exact, fast) {
            (Some(a), Some(b)) => {
                assert!(
                    (a - b).abs() < 1e-9,
                    "ray {k} from {o:?} at {angle}: {a} vs {b}"
                );
                hits += 1;
            }
            (None, None) => {}
            other => panic!("ray {k} from {o:?} at {angle}: {other:?}"),
        }
    }
    assert!(hits > 15_000, "{hits}");
}

#[test]
fn a_standing_mover_appears_in_the_scan_and_the_depth_rays() {
    let movers = "  - {radius: 0.3, speed: 1.0, path: [[5.0, 2.0]]}\n";
    let config = noise_free();
    let mut lidar_config = config.clone();
    lidar_config.sensors.lidar.range_resolution = 0.0;
    let node = SimNode::new(
        &lidar_config,
        &room(8.0, 4.0, movers),
        pose(2.0, 2.0, 0.0),
        1,
    )
    .unwrap();
    let mut d = Driver::new(node);
    let (mut scans, mut frames) = (0, 0);
    d.idle(0.2, |tick| {
        if let Some(scan) = tick.scan {
            scans += 1;
            // Beam 180 points straight ahead, at the disc's near edge.
            assert!(
                (scan.ranges[180] - 2.7).abs() < 1e-9,
                "{}",
                scan.ranges[180]
            );
            // Beams that miss the disc reach the far wall.
            assert!((scan.ranges[170] - 6.0 / 10f64.to_radians().cos()).abs() < 1e-9);
        }
        if let Some(frame) = tick.camera {
            frames += 1;
            let mid = frame.rays().len() / 2;
            let angle = frame.ray_angle_min + mid as f64 * frame.ray_angle_increment;
            // Ray through the disc at `angle` from the axis: the nearer root of the chord.
            let b = 3.0 * angle.cos();
            let want = b - (b * b - 9.0 + 0.09).sqrt();
            assert!(
                (frame.rays()[mid] - want).abs() < 1e-9,
                "{} vs {want}",
                frame.rays()[mid]
            );
        }
    });
    assert_eq!((scans, frames), (2, 3));
}

#[test]
fn a_walking_mover_is_seen_where_it_is() {
    // A person pacing across the room in front of the robot.
    let movers = "  - {radius: 0.25, speed: 1.0, path: [[4.0, 0.5], [4.0, 3.5]]}\n";
    let mut config = noise_free();
    config.sensors.lidar.range_resolution = 0.0;
    let node = SimNode::new(&config, &room(8.0, 4.0, movers), pose(1.0, 2.0, 0.0), 1).unwrap();
    let mut d = Driver::new(node);
    let robot = DVec2::new(1.0, 2.0);
    let mut seen = 0;
    for _ in 0..6000 {
        d.step += 1;
        let now = d.now();
        let Some(scan) = d.node.step(now, None).unwrap().scan.copied() else {
            continue;
        };
        // The scan was taken after the movers moved this step: where they are now.
        let (centre, r) = d.node.movers().discs().next().unwrap();
        let mut hits = 0;
        for (i, &range) in scan.ranges().iter().enumerate() {
            let dir = DVec2::from_angle(scan.bearing(i));
            let f = robot - centre;
            let b = f.dot(dir);
            let disc = b * b - (f.length_squared() - r * r);
            let wall = to_box([1.0, 2.0], scan.bearing(i), 8.0, 4.0);
            let want = if disc > 0.0 && b < 0.0 {
                (-b - disc.sqrt()).min(wall)
            } else {
                wall
            };
            assert!((range - want).abs() < 1e-9, "beam {i}: {range} vs {want}");
            hits += usize::from(want < wall);
        }
        // 0.25 m at about 3 m spans a handful of 1° beams.
        assert!(
            (4..=12).contains(&hits),
            "{hits} beams on the disc at {centre}"
        );
        seen += 1;
    }
    assert_eq!(seen, 60);
}

#[test]
fn a_mover_blocks_the_robot() {
    let movers = "  - {radius: 0.3, speed: 1.0, path: [[6.5, 2.0]]}\n";
    let config = noise_free();
    let node = SimNode::new(&config, &room(8.0, 4.0, movers), pose(1.0, 2.0, 0.0), 1).unwrap();
    let mut d = Driver::new(node);
    let mut closest = f64::INFINITY;
    d.drive([0.5, 0.0, 0.0], 0.0, 15.0, |tick| {
        if let Some(gt) = tick.ground_truth {
            closest = closest.min((6.5 - gt.pose[0]).hypot(2.0 - gt.pose[1]));
        }
    });
    let reach = 0.3 + config.robot.footprint_radius;
    assert!(closest >= reach - 1e-12, "{closest}");
    assert!(closest < reach + 1e-3, "{closest}");
    assert_eq!(d.node.counters().collisions, 1);
    assert!(d.node.counters().blocked_steps > 1000);
}

#[test]
fn movers_that_would_walk_into_the_robot_wait() {
    // A person pacing through the robot's spot: it stops at the robot's disc, never overlapping.
    let movers = "  - {radius: 0.25, speed: 1.0, path: [[3.0, 0.5], [3.0, 3.5]]}\n";
    let config = noise_free();
    let node = SimNode::new(&config, &room(6.0, 4.0, movers), pose(3.0, 2.0, 0.0), 1).unwrap();
    let mut d = Driver::new(node);
    let reach = 0.25 + config.robot.footprint_radius;
    for _ in 0..3000 {
        d.idle(0.001, |_| {});
        let (centre, _) = d.node.movers().discs().next().unwrap();
        assert!(centre.distance(DVec2::new(3.0, 2.0)) >= reach - 1e-12);
    }
    // It reaches the robot after about 1 s and waits there for the rest of the 3 s.
    assert!(d.node.counters().mover_holds > 1800);
}
