//! The shipped worlds: the committed files are the generator's output bit for bit, they load by
//! name and by path alike, their free areas are as specified, and a robot reaches every room.

#[path = "../examples/make_worlds/plans.rs"]
mod plans;

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use model::grid::{Cell, CellIndex, OccupancyGrid};
use model::world::{World, shipped_names};

fn worlds_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../configs/worlds")
}

#[test]
fn committed_files_are_the_generators_output() {
    let plans = plans::shipped();
    let names: Vec<&str> = plans.iter().map(|p| p.name).collect();
    assert_eq!(names, shipped_names().collect::<Vec<_>>());
    for plan in &plans {
        let (yaml, pgm) = plan.files();
        let dir = worlds_dir();
        let committed_yaml = std::fs::read(dir.join(format!("{}.yaml", plan.name))).unwrap();
        let committed_pgm = std::fs::read(dir.join(format!("{}.pgm", plan.name))).unwrap();
        let stale = "regenerate with `cargo run -p model --example make_worlds`";
        assert!(
            committed_yaml == yaml.as_bytes(),
            "{}.yaml differs: {stale}",
            plan.name
        );
        assert!(committed_pgm == pgm, "{}.pgm differs: {stale}", plan.name);
        assert!(
            pgm.len() < 300_000,
            "{}.pgm is {} bytes",
            plan.name,
            pgm.len()
        );
    }
}

#[test]
fn shipped_worlds_load_by_name_and_by_path_to_the_planned_grid() {
    for plan in plans::shipped() {
        let by_name = World::load(plan.name).unwrap();
        let path = worlds_dir().join(format!("{}.yaml", plan.name));
        let by_path = World::load(path.to_str().unwrap()).unwrap();
        assert_eq!(by_name.grid(), &plan.grid, "{}", plan.name);
        assert_eq!(by_path.grid(), &plan.grid, "{}", plan.name);
        let [x, y, yaw] = plan.start;
        let start = by_name.start_pose(None).unwrap();
        assert_eq!((start.x, start.y, start.yaw), (x, y, yaw));
        assert_eq!(by_path.start, by_name.start);
    }
}

#[test]
fn free_areas_and_starts_are_as_specified() {
    for (name, lo, hi) in [("apartment", 150.0, 180.0), ("bistro", 160.0, 200.0)] {
        let world = World::load(name).unwrap();
        let g = world.grid();
        assert_eq!(g.resolution(), 0.05);
        let [free, occupied, _] = g.areas_m2();
        assert!((lo..=hi).contains(&free), "{name}: free {free} m²");
        assert!(occupied > 20.0, "{name}: occupied {occupied} m²");
        let start = world.start_pose(None).unwrap();
        assert_eq!(g.cell_at([start.x, start.y]), Cell::Free, "{name}");
    }
}

/// The cells whose centres are at least `radius` from every non-free cell's centre.
fn clear_of_obstacles(grid: &OccupancyGrid, radius: f64) -> Vec<bool> {
    let (w, h) = (grid.width(), grid.height());
    let reach = (radius / grid.resolution()).ceil() as i64;
    let r2 = (radius / grid.resolution()).powi(2);
    let mut clear = vec![true; w * h];
    for y in 0..h {
        for x in 0..w {
            if grid.get(CellIndex::new(x, y)) == Some(Cell::Free) {
                continue;
            }
            for dy in -reach..=reach {
                for dx in -reach..=reach {
                    let (cx, cy) = (x as i64 + dx, y as i64 + dy);
                    let inside = (0..w as i64).contains(&cx) && (0..h as i64).contains(&cy);
                    if inside && ((dx * dx + dy * dy) as f64) < r2 {
                        clear[cy as usize * w + cx as usize] = false;
                    }
                }
            }
        }
    }
    clear
}

#[test]
fn a_robot_wider_than_swivels_reaches_every_room_from_the_start() {
    // 0.3 m clearance (the robot's radius is 0.22 m): every door and passage is ≥ 0.6 m clear.
    for plan in plans::shipped() {
        let g = &plan.grid;
        let clear = clear_of_obstacles(g, 0.3);
        let w = g.width();
        let start = g.cell_of([plan.start[0], plan.start[1]]).unwrap();
        let mut seen = vec![false; clear.len()];
        let mut queue = VecDeque::from([start]);
        seen[start.y * w + start.x] = true;
        while let Some(c) = queue.pop_front() {
            let neighbours = [
                (c.x + 1, c.y),
                (c.x.wrapping_sub(1), c.y),
                (c.x, c.y + 1),
                (c.x, c.y.wrapping_sub(1)),
            ];
            for (x, y) in neighbours {
                let n = CellIndex::new(x, y);
                if g.contains(n) && clear[y * w + x] && !seen[y * w + x] {
                    seen[y * w + x] = true;
                    queue.push_back(n);
                }
            }
        }
        for (place, point) in &plan.places {
            let c = g.cell_of(*point).unwrap();
            assert!(
                seen[c.y * w + c.x],
                "{}: {place} {point:?} is not reachable",
                plan.name
            );
        }
        // Most of the free space is reachable: no sealed-off rooms.
        let reached = seen.iter().filter(|&&s| s).count();
        let free = g.counts().free;
        assert!(
            reached * 10 > free * 6,
            "{}: reached {reached} of {free} free cells",
            plan.name
        );
    }
}
