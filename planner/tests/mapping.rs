//! The log-odds grid, its map files and the costmap, on hand-made grids with hand-computed answers.

use std::f64::consts::PI;

use model::grid::{Cell, CellIndex, OccupancyGrid};
use planner::mapping::costmap::{INSCRIBED, LETHAL, UNKNOWN};
use planner::mapping::log_odds::entropy_bits;
use planner::mapping::{
    Costmap, CostmapParams, DepthRays, LogOddsGrid, LogOddsParams, MappingError, write_map,
};

fn grid() -> LogOddsGrid {
    // 1 m × 0.5 m at 0.05 m.
    LogOddsGrid::new(20, 10, 0.05, [0.0, 0.0], LogOddsParams::default()).unwrap()
}

fn c(x: usize, y: usize) -> CellIndex {
    CellIndex::new(x, y)
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-12
}

#[test]
fn a_hit_then_a_miss_gives_eight_elevenths() {
    let mut g = grid();
    assert_eq!(g.probability(c(3, 3)), Some(0.5));
    assert_eq!(g.state(c(3, 3)), Some(Cell::Unknown));
    g.update_cell(c(3, 3), true);
    assert!(close(g.probability(c(3, 3)).unwrap(), 0.8));
    g.update_cell(c(3, 3), false);
    // odds 4 · 2/3 = 8/3, p = (8/3) / (1 + 8/3) = 8/11
    assert!(close(g.probability(c(3, 3)).unwrap(), 8.0 / 11.0));
    assert_eq!(g.state(c(3, 3)), Some(Cell::Occupied));
    g.update_cell(c(3, 3), false);
    // odds 16/9 → p = 16/25 = 0.64, still above 0.55; one more miss: 32/27 → 32/59 ≈ 0.542, free
    assert!(close(g.probability(c(3, 3)).unwrap(), 0.64));
    g.update_cell(c(3, 3), false);
    assert!(close(g.probability(c(3, 3)).unwrap(), 32.0 / 59.0));
    assert_eq!(g.state(c(3, 3)), Some(Cell::Free));
    assert!(!g.update_cell(c(20, 0), true));
    assert_eq!(g.probability(c(20, 0)), None);
}

#[test]
fn probabilities_are_clamped_and_come_back_quickly() {
    let mut g = grid();
    for _ in 0..100 {
        g.update_cell(c(1, 1), true);
        g.update_cell(c(2, 2), false);
    }
    assert!(close(g.probability(c(1, 1)).unwrap(), 0.999));
    assert!(close(g.probability(c(2, 2)).unwrap(), 0.001));
    // Clamped at 0.999, one miss gives odds 999 · 2/3 = 666, not 4^100 · 2/3.
    g.update_cell(c(1, 1), false);
    assert!(close(g.probability(c(1, 1)).unwrap(), 666.0 / 667.0));
}

#[test]
fn a_ray_frees_the_cells_it_crosses_and_marks_its_end() {
    let mut g = grid();
    // From the centre of (0, 5) along +x for 0.5 m: the return lies in cell 10 ([0.5, 0.55)).
    g.insert_ray([0.025, 0.275], 0.0, 0.5, 4.0).unwrap();
    for x in 0..10 {
        assert!(close(g.probability(c(x, 5)).unwrap(), 0.4), "cell {x}");
    }
    assert!(close(g.probability(c(10, 5)).unwrap(), 0.8));
    assert_eq!(g.state(c(10, 5)), Some(Cell::Occupied));
    assert_eq!(g.state(c(11, 5)), Some(Cell::Unknown));
    assert_eq!(g.state(c(5, 4)), Some(Cell::Unknown));
    assert_eq!(g.known_cells(), 11);

    // Along −x ending exactly on the face x = 0.5, as the simulator reports a wall: the wall
    // is cell 9, the one the ray was entering, not cell 10 in front of it.
    let mut g = grid();
    g.insert_ray([0.975, 0.125], PI, 0.475, 4.0).unwrap();
    assert_eq!(g.state(c(9, 2)), Some(Cell::Occupied));
    for x in 10..20 {
        assert_eq!(g.state(c(x, 2)), Some(Cell::Free), "cell {x}");
    }
    assert_eq!(g.state(c(8, 2)), Some(Cell::Unknown));
}

#[test]
fn a_max_range_ray_marks_no_hit() {
    for depth in [f64::INFINITY, 0.9] {
        let mut g = grid();
        g.insert_ray([0.025, 0.275], 0.0, depth, 0.5).unwrap();
        // Cleared to 0.525 m: cells 0..=10, none occupied.
        for x in 0..=10 {
            assert_eq!(
                g.state(c(x, 5)),
                Some(Cell::Free),
                "depth {depth}, cell {x}"
            );
        }
        assert_eq!(g.state(c(11, 5)), Some(Cell::Unknown));
        assert_eq!(g.to_occupancy_grid().counts().occupied, 0);
    }
}

#[test]
fn bad_rays_are_errors_and_change_nothing() {
    let mut g = grid();
    assert!(matches!(
        g.insert_ray([0.1, 0.1], 0.0, f64::NAN, 4.0),
        Err(MappingError::Depth { .. })
    ));
    assert!(matches!(
        g.insert_ray([0.1, 0.1], 0.0, -1.0, 4.0),
        Err(MappingError::Depth { .. })
    ));
    assert!(matches!(
        g.insert_ray([f64::NAN, 0.1], 0.0, 1.0, 4.0),
        Err(MappingError::Pose(..))
    ));
    assert!(matches!(
        g.insert_ray([0.1, 0.1], 0.0, 1.0, 0.0),
        Err(MappingError::Param { .. })
    ));
    let rays = DepthRays {
        angle_min: -0.1,
        angle_increment: 0.1,
        max_range: 4.0,
        depths: vec![0.3, f64::NAN],
    };
    assert!(matches!(
        g.insert_frame([0.1, 0.1, 0.0], &rays),
        Err(MappingError::Depth { index: 1, .. })
    ));
    assert_eq!(g.known_cells(), 0);
    let bad = LogOddsParams {
        prob_hit: 0.4,
        ..LogOddsParams::default()
    };
    assert!(LogOddsGrid::new(2, 2, 0.05, [0.0; 2], bad).is_err());
    assert!(LogOddsGrid::new(0, 2, 0.05, [0.0; 2], LogOddsParams::default()).is_err());
}

#[test]
fn a_frame_updates_each_cell_once_and_the_rebuild_matches() {
    let rays = DepthRays {
        angle_min: -0.3,
        angle_increment: 0.3,
        max_range: 4.0,
        depths: vec![0.4, 0.5, f64::INFINITY],
    };
    let pose = [0.025, 0.275, 0.0];
    let mut g = grid();
    g.insert_frame(pose, &rays).unwrap();
    // Three rays leave the camera's cell; it is updated once.
    assert!(close(g.probability(c(0, 5)).unwrap(), 0.4));
    assert_eq!(g.state(c(10, 5)), Some(Cell::Occupied));
    let second = ([0.975, 0.275, PI], rays.clone());
    g.insert_frame(second.0, &second.1).unwrap();
    let frames = [(pose, rays.clone()), second];
    let rebuilt = LogOddsGrid::rebuild(&g, frames.iter().map(|(p, r)| (p, r))).unwrap();
    assert_eq!(rebuilt.to_occupancy_grid(), g.to_occupancy_grid());
    for y in 0..10 {
        for x in 0..20 {
            assert_eq!(rebuilt.probability(c(x, y)), g.probability(c(x, y)));
        }
    }
}

#[test]
fn entropy_counts_known_cells_only() {
    let mut g = grid();
    assert_eq!(
        (g.entropy_sum(), g.known_area_m2(), g.normalized_entropy()),
        (0.0, 0.0, 0.0)
    );
    g.update_cell(c(0, 0), false);
    g.update_cell(c(1, 0), true);
    // H(0.4) = H(0.6) = 0.97095…; H(0.8) = 0.72193…
    let h = entropy_bits(0.4) + entropy_bits(0.8);
    assert!((entropy_bits(0.4) - 0.970_950_594_454_668_5).abs() < 1e-12);
    assert!((entropy_bits(0.8) - 0.721_928_094_887_362_3).abs() < 1e-12);
    assert!((g.entropy_sum() - h).abs() < 1e-12);
    assert!((g.known_area_m2() - 2.0 * 0.0025).abs() < 1e-15);
    assert!((g.normalized_entropy() - h / 2.0).abs() < 1e-12);
}

#[test]
fn the_map_files_read_back_as_the_same_grid() {
    let mut g = grid();
    g.insert_ray([0.025, 0.275], 0.0, 0.5, 4.0).unwrap();
    let trinary = g.to_occupancy_grid();
    let dir = std::env::temp_dir().join(format!("swivel-mapping-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    write_map(&trinary, &dir, "test map").unwrap();
    let loaded = model::map_io::load(&dir.join("map.yaml")).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(loaded.grid, trinary);
    assert!(matches!(
        write_map(&trinary, &dir.join("missing"), "x"),
        Err(MappingError::Write { .. })
    ));
}

#[test]
fn costmap_inflation_at_known_distances() {
    let mut map = OccupancyGrid::new(25, 21, 0.05, [0.0, 0.0], Cell::Free).unwrap();
    map.set(c(10, 10), Cell::Occupied);
    map.set(c(11, 10), Cell::Unknown);
    let cm = Costmap::new(&map, CostmapParams::default()).unwrap();
    let cost = |x, y| cm.cost(c(x, y)).unwrap();
    assert_eq!(cost(10, 10), LETHAL);
    assert_eq!(
        cost(11, 10),
        UNKNOWN,
        "unknown stays unknown next to a wall"
    );
    assert_eq!(cost(14, 10), INSCRIBED, "0.20 m ≤ robot radius");
    assert_eq!(cost(10, 6), INSCRIBED);
    // 252 · e^(−5.58 (d − 0.22)), truncated
    assert_eq!(cost(15, 10), 213, "0.25 m");
    assert_eq!(cost(13, 14), 213, "0.25 m on a 3-4-5 diagonal");
    assert_eq!(cost(16, 10), 161, "0.30 m");
    assert_eq!(cost(19, 10), 69, "0.45 m");
    assert_eq!(cost(20, 10), 52, "0.50 m, the inflation radius");
    assert_eq!(cost(21, 10), 0, "0.55 m");
    assert!(cm.is_traversable(c(15, 10)));
    assert!(!cm.is_traversable(c(14, 10)));
    assert!(!cm.is_traversable(c(11, 10)));
    let bad = CostmapParams {
        inflation_radius: 0.1,
        ..CostmapParams::default()
    };
    assert!(Costmap::new(&map, bad).is_err());
}
