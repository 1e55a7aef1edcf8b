//! The shipped routes parse and keep the robot's clearance in the worlds they were drawn for.

use std::path::PathBuf;

use model::world::World;
use planner::route::Route;

const CLEARANCE: f64 = 0.3;

fn route_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../configs/routes")
        .join(file)
}

fn check(file: &str, world: &str, start: [f64; 2]) {
    let route = Route::load(&route_path(file)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(route.world.as_deref(), Some(world));
    assert!((6..=12).contains(&route.waypoints.len()) || world != "apartment");
    let w = World::load(world).unwrap();
    let p = route.waypoints[0].position;
    assert!(
        (p[0] - start[0]).hypot(p[1] - start[1]) < 0.5,
        "{file} starts at {p:?}, far from the world's start {start:?}"
    );
    route
        .check_against(&w, CLEARANCE)
        .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn apartment_tour_is_free_with_clearance() {
    check("apartment_tour.toml", "apartment", [2.5, 3.6]);
}

#[test]
fn bistro_loop_is_free_with_clearance() {
    check("bistro_loop.toml", "bistro", [2.0, 8.0]);
}

#[test]
fn check_against_finds_a_blocked_leg() {
    // Straight across the apartment from the living room into the hallway wall.
    let text = "name = \"bad\"\n[[waypoint]]\nx = 2.5\ny = 3.6\n[[waypoint]]\nx = 6.0\ny = 8.1\n";
    let route = Route::parse("bad.toml", text).unwrap();
    let err = route
        .check_against(&World::load("apartment").unwrap(), CLEARANCE)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("bad.toml:5:1: waypoint[1] leg from waypoint[0]"),
        "{err}"
    );
    assert!(!err.contains('\n'));
}

#[test]
fn check_against_finds_a_blocked_waypoint() {
    // (0.1, 0.1) is inside the outer wall.
    let text = "name = \"bad\"\n[[waypoint]]\nx = 2.5\ny = 3.6\n[[waypoint]]\nx = 0.1\ny = 0.1\n";
    let route = Route::parse("bad.toml", text).unwrap();
    let err = route
        .check_against(&World::load("apartment").unwrap(), CLEARANCE)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("bad.toml:5:1: waypoint[1] at (0.100, 0.100)"),
        "{err}"
    );
}
