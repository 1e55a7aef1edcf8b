//! Frontiers, paths, waypoints and heading windows on hand-drawn grids with hand-computed answers.

use model::grid::{Cell, CellIndex, OccupancyGrid};
use planner::explore::{
    ExploreError, FrontierParams, PathParams, WaypointParams, best_window, find_frontiers,
    plan_path, waypoints,
};
use planner::mapping::{Costmap, CostmapParams};

const R: f64 = 0.05;

/// A grid from ASCII rows, top row first: `.` free, `#` occupied, `?` unknown, `R` the robot
/// (free; its cell centre is returned).
fn draw(rows: &[&str]) -> (OccupancyGrid, [f64; 2]) {
    let (w, h) = (rows[0].len(), rows.len());
    let mut grid = OccupancyGrid::new(w, h, R, [0.0, 0.0], Cell::Free).unwrap();
    let mut robot = [0.0; 2];
    for (row, text) in rows.iter().enumerate() {
        let y = h - 1 - row;
        for (x, ch) in text.chars().enumerate() {
            let cell = CellIndex::new(x, y);
            match ch {
                '#' => grid.set(cell, Cell::Occupied),
                '?' => grid.set(cell, Cell::Unknown),
                'R' => {
                    robot = grid.cell_center(cell);
                    true
                }
                _ => true,
            };
        }
    }
    (grid, robot)
}

fn c(x: usize, y: usize) -> CellIndex {
    CellIndex::new(x, y)
}

fn near(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9
}

#[test]
fn frontiers_are_clustered_filtered_and_given_clear_goals() {
    #[rustfmt::skip]
    let (map, robot) = draw(&[
        "....................................????",
        "....................................????",
        "....................................????",
        "....................................????",
        "........??..........................????",
        "........??..........................????",
        "....................................????",
        "....................................????",
        "....................................????",
        "....R.........................#.....????",
        "....................................????",
        "....................................????",
        "....................................????",
        "....................................????",
        "....................................????",
        "....................................????",
        "......................?.............????",
        "....................................????",
        "....................................????",
        "............................?.......????",
    ]);
    let found = find_frontiers(&map, robot, FrontierParams::default()).unwrap();
    // Kept: column 35 along the unknown edge (20 cells) and the ring around the lone unknown
    // cell (22, 3) (8 cells). Dropped: the ring of 5 in-grid cells around (28, 0) (not > 5), and
    // the ring of 12 around the 2×2 unknown block, whose centroid (0.45, 0.75) is 0.225 m and
    // 0.225 m from the robot at (0.225, 0.525), inside the 0.8 m box.
    assert_eq!(found.len(), 2, "{found:?}");
    let edge = &found[0];
    assert_eq!(edge.cells, (0..20).map(|y| c(35, y)).collect::<Vec<_>>());
    assert!(near(edge.centroid, [1.775, 0.5]));
    // The obstacle (30, 10) is within ±8 cells of the centroid's cell (35, 10) and of every
    // column cell in rows 2..=18; of the clear rows 0, 1 and 19, row 1 (centre 0.075 m) is the
    // nearest to the centroid.
    assert_eq!(edge.goal_cell, c(35, 1));
    assert!(near(edge.goal, [1.775, 0.075]));
    let ring = &found[1];
    let mut expected: Vec<CellIndex> = (2..=4)
        .flat_map(|y| (21..=23).map(move |x| c(x, y)))
        .filter(|&cell| cell != c(22, 3))
        .collect();
    expected.sort_by_key(|cell| (cell.y, cell.x));
    assert_eq!(ring.cells, expected);
    assert!(near(ring.centroid, [1.125, 0.175]));
    // Only column 21 is more than 8 cells from the obstacle's column 30; (21, 3) is nearest.
    assert_eq!(ring.goal_cell, c(21, 3));
    assert!(near(ring.goal, [1.075, 0.175]));

    // The same map with a smaller minimum size keeps the 5-cell ring; a robot far away keeps
    // the 2×2 block's ring.
    let lax = FrontierParams {
        min_cells: 4,
        ..FrontierParams::default()
    };
    let found = find_frontiers(&map, robot, lax).unwrap();
    assert_eq!(found.len(), 3);
    assert_eq!(found[0].cells.len(), 5);
    let found = find_frontiers(&map, [1.9, 0.95], FrontierParams::default()).unwrap();
    assert_eq!(
        found.iter().map(|f| f.cells.len()).collect::<Vec<_>>(),
        [20, 8, 12]
    );
    assert!(matches!(
        find_frontiers(&map, [f64::NAN, 0.0], FrontierParams::default()),
        Err(ExploreError::OutsideMap { .. })
    ));
}

/// 2 m × 1.5 m with a wall in column 20: unknown in rows 0..=9, a gap in rows 10..=20,
/// occupied in rows 21..=29 (or occupied all along when `sealed`).
fn walled(sealed: bool) -> Costmap {
    walled_with(sealed, Cell::Unknown)
}

fn walled_with(sealed: bool, below: Cell) -> Costmap {
    let mut map = OccupancyGrid::new(40, 30, R, [0.0, 0.0], Cell::Free).unwrap();
    for y in 0..30 {
        let cell = match y {
            _ if sealed => Cell::Occupied,
            0..=9 => below,
            10..=20 => Cell::Free,
            _ => Cell::Occupied,
        };
        map.set(c(20, y), cell);
    }
    Costmap::new(&map, CostmapParams::default()).unwrap()
}

fn check_clear(cm: &Costmap, cells: &[CellIndex]) {
    let map = cm.map();
    for &cell in cells {
        assert_ne!(map.get(cell), Some(Cell::Unknown), "{cell:?} is unknown");
        let p = map.cell_center(cell);
        for y in 0..map.height() {
            for x in 0..map.width() {
                if map.get(c(x, y)) == Some(Cell::Occupied) {
                    let q = map.cell_center(c(x, y));
                    assert!(
                        (p[0] - q[0]).hypot(p[1] - q[1]) > 0.22,
                        "{cell:?} near ({x}, {y})"
                    );
                }
            }
        }
    }
}

#[test]
fn the_path_goes_through_the_gap_not_the_unknown() {
    let cm = walled(false);
    let (start, goal) = (
        cm.map().cell_center(c(10, 5)),
        cm.map().cell_center(c(30, 5)),
    );
    let shortest = plan_path(&cm, start, goal, PathParams { cost_weight: 0.0 })
        .unwrap()
        .unwrap();
    // Straight through the unknown would be 1 m. The lowest free cell of the wall column is
    // (20, 10), unknown cells do not inflate and no step cuts an unknown corner: 5 diagonal and
    // 5 straight steps up to it, the same down: (10 + 10√2) cells = 1.2071 m.
    let optimum = (10.0 + 10.0 * 2f64.sqrt()) * R;
    assert!(
        (shortest.length - optimum).abs() < R * 2f64.sqrt(),
        "{}",
        shortest.length
    );
    assert!(shortest.cells.contains(&c(20, 10)));
    check_clear(&cm, &shortest.cells);
    assert_eq!(shortest.points.first(), Some(&start));
    assert_eq!(shortest.points.last(), Some(&goal));

    let weighted = plan_path(&cm, start, goal, PathParams::default())
        .unwrap()
        .unwrap();
    check_clear(&cm, &weighted.cells);
    assert!(weighted.length >= shortest.length - 1e-12);
    assert!(
        weighted
            .cells
            .iter()
            .any(|cell| cell.x == 20 && (10..=20).contains(&cell.y))
    );
}

#[test]
fn the_path_through_a_symmetric_gap_is_straight() {
    // Occupied above and below the gap: the inflation is symmetric about row 15.
    let cm = walled_with(false, Cell::Occupied);
    let (start, goal) = (
        cm.map().cell_center(c(10, 15)),
        cm.map().cell_center(c(30, 15)),
    );
    let path = plan_path(&cm, start, goal, PathParams::default())
        .unwrap()
        .unwrap();
    assert!((path.length - 1.0).abs() < 1e-9, "{}", path.length);
    assert!(path.cells.iter().all(|cell| cell.y == 15));
    assert_eq!(path.cells.len(), 21);
    check_clear(&cm, &path.cells);
}

#[test]
fn unreachable_goals_have_no_path() {
    let sealed = walled(true);
    let (start, goal) = (
        sealed.map().cell_center(c(10, 15)),
        sealed.map().cell_center(c(30, 15)),
    );
    assert_eq!(
        plan_path(&sealed, start, goal, PathParams::default()),
        Ok(None)
    );
    let cm = walled(false);
    let in_unknown = cm.map().cell_center(c(20, 5));
    assert_eq!(
        plan_path(&cm, start, in_unknown, PathParams::default()),
        Ok(None)
    );
    let by_wall = cm.map().cell_center(c(22, 25));
    assert_eq!(
        plan_path(&cm, start, by_wall, PathParams::default()),
        Ok(None)
    );
    assert!(matches!(
        plan_path(&cm, start, [5.0, 0.0], PathParams::default()),
        Err(ExploreError::OutsideMap { what: "goal", .. })
    ));
    let same = plan_path(&cm, start, start, PathParams::default())
        .unwrap()
        .unwrap();
    assert_eq!((same.cells.len(), same.length), (1, 0.0));
}

fn xs(points: &[[f64; 2]]) -> Vec<f64> {
    points.iter().map(|p| (p[0] * 1e9).round() / 1e9).collect()
}

#[test]
fn waypoints_every_half_metre_odd_count_end_kept() {
    let wp = |end: f64| waypoints(&[[0.0, 0.0], [end, 0.0]], WaypointParams::default()).unwrap();
    // 2.0 m: 0, 0.5, 1, 1.5 and the end.
    assert_eq!(xs(&wp(2.0)), [0.0, 0.5, 1.0, 1.5, 2.0]);
    // 2.2 m: the sample at 2.0 is 0.2 m < 0.25 m from the end and goes.
    assert_eq!(xs(&wp(2.2)), [0.0, 0.5, 1.0, 1.5, 2.2]);
    // 2.3 m: 0.3 m from the end, kept; six points, so the last leg's midpoint is added.
    assert_eq!(xs(&wp(2.3)), [0.0, 0.5, 1.0, 1.5, 2.0, 2.15, 2.3]);
    assert_eq!(xs(&wp(0.1)), [0.0, 0.05, 0.1]);
    assert_eq!(xs(&wp(0.0)), [0.0]);
    for end in [0.3, 0.74, 1.0, 1.26, 3.7, 4.05] {
        let points = wp(end);
        assert_eq!(points.len() % 2, 1, "{end}");
        assert_eq!(points.last(), Some(&[end, 0.0]));
        let legs: Vec<f64> = points.windows(2).map(|p| p[1][0] - p[0][0]).collect();
        let n = legs.len();
        for leg in &legs[..n.saturating_sub(2)] {
            assert!((leg - 0.5).abs() < 1e-9, "{end}: {legs:?}");
        }
        // With the sample before the end dropped, the final leg is up to spacing + min_last.
        assert!(legs.iter().all(|&l| l > 0.0 && l < 0.75), "{end}: {legs:?}");
    }
    // Around a corner, spacing is measured along the path.
    let l = waypoints(
        &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.2]],
        WaypointParams::default(),
    )
    .unwrap();
    let expect = [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.5], [1.0, 1.2]];
    assert_eq!(l.len(), expect.len());
    assert!(l.iter().zip(&expect).all(|(a, b)| near(*a, *b)), "{l:?}");
    assert_eq!(
        waypoints(&[], WaypointParams::default()),
        Err(ExploreError::EmptyPath)
    );
    assert_eq!(
        waypoints(&[[0.0, 0.0], [f64::NAN, 0.0]], WaypointParams::default()),
        Err(ExploreError::PathPoint(1))
    );
}

#[test]
fn the_best_69_degree_window() {
    let fov = 69.4_f64.to_radians();
    let mut scores = vec![0.0; 360];
    for s in &mut scores[100..=168] {
        *s = 1.0;
    }
    scores[99] = 0.5;
    scores[300] = 10.0;
    let best = best_window(&scores, fov).unwrap();
    // Windows are 69 bins; 100..=168 holds 69, 99..=167 only 68.5, any holding bin 300 only 10.
    assert_eq!(
        (best.start_bin, best.width_bins, best.score),
        (100, 69, 69.0)
    );
    assert!((best.heading - 134f64.to_radians()).abs() < 1e-12);

    // Around the wrap: 330..=359 and 0..=38.
    let mut scores = vec![0.0; 360];
    for i in (330..360).chain(0..=38) {
        scores[i] = 1.0;
    }
    let best = best_window(&scores, fov).unwrap();
    assert_eq!((best.start_bin, best.score), (330, 69.0));
    assert!((best.heading - 4f64.to_radians()).abs() < 1e-12);

    // All tied: the last start wins (as the reference keeps the last tie): 359 + 34 = 33°.
    let best = best_window(&[0.0; 360], fov).unwrap();
    assert_eq!(best.start_bin, 359);
    assert!((best.heading - 33f64.to_radians()).abs() < 1e-12);

    assert_eq!(best_window(&[], fov), Err(ExploreError::NoBins));
    assert_eq!(
        best_window(&[0.0, f64::NAN], fov),
        Err(ExploreError::Score(1))
    );
    assert!(best_window(&[0.0; 4], 0.0).is_err());
}
