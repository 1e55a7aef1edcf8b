//! Collisions: the robot's disc never overlaps a wall, even at the wheel-rate limit; a step that
//! would collide is not taken, and pushing against a wall counts as one collision.

mod common;

use common::{Driver, noise_free, pose, room, world_from};
use model::grid::{Cell, OccupancyGrid};
use model::world::swept_disc_contact;
use sim_bridge::SimNode;

#[test]
fn driving_into_a_wall_stops_outside_it_and_counts_one_collision() {
    let config = noise_free();
    let radius = config.robot.footprint_radius;
    let world = room(6.0, 4.0, "");
    let node = SimNode::new(&config, &world, pose(3.0, 2.0, 0.0), 1).unwrap();
    let mut d = Driver::new(node);
    let mut max_x: f64 = 0.0;
    // 0.5 m/s forward for 10 s: the wall face at x = 6 is 3 m away.
    d.drive([0.5, 0.0, 0.0], 0.4, 10.0, |tick| {
        if let Some(gt) = tick.ground_truth {
            max_x = max_x.max(gt.pose[0]);
        }
    });
    let gt = *d.node.ground_truth();
    assert!(max_x <= 6.0 - radius, "{max_x}");
    // Stopped within a step's travel (0.5 mm) of touching, and pushing on is one collision.
    assert!(6.0 - radius - max_x < 1e-3, "{:?}", gt.pose);
    let c = d.node.counters();
    assert_eq!(c.collisions, 1, "{c:?}");
    // The ground truth carries the count too (eval reads it from there).
    assert_eq!(gt.collisions, 1);
    assert!(c.blocked_steps > 1000, "{c:?}");
    // The base stood still; the camera kept turning.
    assert_eq!(gt.twist, [0.0; 3]);
    assert!(gt.camera_rate > 0.3);
    // Backing off and driving in again is a second collision.
    d.drive([-0.5, 0.0, 0.0], 0.0, 1.0, |_| {});
    d.drive([0.5, 0.0, 0.0], 0.0, 3.0, |_| {});
    assert_eq!(d.node.counters().collisions, 2);
    assert_eq!(d.node.ground_truth().collisions, 2);
    assert!(d.node.ground_truth().pose[0] <= 6.0 - radius);
}

#[test]
fn no_tunnelling_through_a_thin_wall_at_the_wheel_rate_limit() {
    // One-cell (5 cm) walls across the room at x = 4 and, diagonally, a pillar's corner.
    let mut grid = OccupancyGrid::new(180, 100, 0.05, [-0.5, -0.5], Cell::Unknown).unwrap();
    grid.fill_rect([-0.1, -0.1], [8.1, 4.1], Cell::Occupied);
    grid.fill_rect([0.0, 0.0], [8.0, 4.0], Cell::Free);
    grid.fill_rect([4.0, 0.0], [4.05, 4.0], Cell::Occupied);
    let world = world_from(grid, "");
    let config = noise_free();
    let radius = config.robot.footprint_radius;
    let limit = config.robot.wheel_rate_limit;
    // Wheel rates (0, −limit, +limit) drive straight ahead at 1.85 m/s, the fastest the limit
    // allows: 1.85 mm per step, far more than the wall leaves to the disc's edge.
    for (start, yaw) in [([1.0, 2.0], 0.0), ([1.0, 0.6], 0.5), ([1.0, 3.4], -0.9)] {
        let node = SimNode::new(&config, &world, pose(start[0], start[1], yaw), 2).unwrap();
        let mut d = Driver::new(node);
        let mut closest = f64::INFINITY;
        for i in 0..4000 {
            let command = (i % 10 == 0).then(|| d.command([0.0, -limit, limit], 0.0));
            d.step += 1;
            let now = d.now();
            d.node.step(now, command.as_ref()).unwrap();
            let p = d.node.ground_truth().pose;
            assert!(p[0] < 4.0, "through the wall: {p:?}");
            let grid = d.node.caster().grid();
            assert_eq!(
                swept_disc_contact(grid, [p[0], p[1]], [p[0], p[1]], radius),
                None
            );
            closest = closest.min(4.0 - p[0]);
        }
        let c = d.node.counters();
        assert!(c.collisions >= 1, "{c:?}");
        assert!(c.blocked_steps > 1000, "{c:?}");
        // Head-on it stops touching the wall (within one step's travel).
        if yaw == 0.0 {
            assert!(closest - radius < 2e-3, "{closest}");
            assert_eq!(c.collisions, 1);
        }
    }
}
