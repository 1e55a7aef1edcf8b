//! Ray casting against analytic distances: walls and boxes at known positions, thousands of
//! directions from points inside cells, on grid lines and on corners, and the special cases the
//! module doc defines (grid lines, corners, starting inside or on a face, ranges, unknown cells).

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI, TAU};
use std::ops::ControlFlow;

use model::grid::{Cell, CellIndex, OccupancyGrid};
use model::raycast::{CellVisit, RangeLimits, Ray, RayHit, UnknownCells};

const RES: f64 = 0.05;
const ORIGIN: [f64; 2] = [-3.0, -2.0];
const TOL: f64 = 1e-9;
/// The oracle counts a touch within this of a box (the caster snaps within 5·10⁻¹¹ m).
const ORACLE_TOL: f64 = 1e-11;

/// A closed axis-aligned box in world coordinates: [x0, x1] × [y0, y1].
#[derive(Clone, Copy, Debug)]
struct Box2 {
    lo: [f64; 2],
    hi: [f64; 2],
}

/// The box of cells [x0, x1) × [y0, y1) (cell indices) of a grid at ORIGIN and RES.
fn cells_box(x0: i64, y0: i64, x1: i64, y1: i64) -> Box2 {
    let at = |i: i64, o: f64| o + i as f64 * RES;
    Box2 {
        lo: [at(x0, ORIGIN[0]), at(y0, ORIGIN[1])],
        hi: [at(x1, ORIGIN[0]), at(y1, ORIGIN[1])],
    }
}

/// inf { t > 0 : origin + t·dir ∈ box }, by the slab method on the closed box.
fn slab(origin: [f64; 2], dir: [f64; 2], b: &Box2) -> Option<f64> {
    let mut t_in = f64::NEG_INFINITY;
    let mut t_out = f64::INFINITY;
    for axis in 0..2 {
        let (p, d) = (origin[axis], dir[axis]);
        if d == 0.0 {
            if p < b.lo[axis] - ORACLE_TOL || p > b.hi[axis] + ORACLE_TOL {
                return None;
            }
        } else {
            let a = (b.lo[axis] - p) / d;
            let c = (b.hi[axis] - p) / d;
            t_in = t_in.max(a.min(c));
            t_out = t_out.min(a.max(c));
        }
    }
    (t_out > ORACLE_TOL && t_in <= t_out + ORACLE_TOL).then(|| t_in.max(0.0))
}

fn nearest(origin: [f64; 2], dir: [f64; 2], boxes: &[Box2]) -> Option<f64> {
    boxes
        .iter()
        .filter_map(|b| slab(origin, dir, b))
        .min_by(f64::total_cmp)
}

/// Four boxes around the grid's rectangle: its outside, which blocks under UnknownCells::Block.
fn outside(grid: &OccupancyGrid) -> [Box2; 4] {
    let [ox, oy] = grid.origin();
    let [sx, sy] = grid.size_m();
    let big = 1e6;
    [
        Box2 {
            lo: [ox - big, -big],
            hi: [ox, big],
        },
        Box2 {
            lo: [ox + sx, -big],
            hi: [ox + sx + big, big],
        },
        Box2 {
            lo: [-big, oy - big],
            hi: [big, oy],
        },
        Box2 {
            lo: [-big, oy + sy],
            hi: [big, oy + sy + big],
        },
    ]
}

fn paint(grid: &mut OccupancyGrid, cells: (i64, i64, i64, i64), state: Cell) {
    let (x0, y0, x1, y1) = cells;
    for x in x0..x1 {
        for y in y0..y1 {
            assert!(grid.set(CellIndex::new(x as usize, y as usize), state));
        }
    }
}

/// A 6 m × 4 m room: a wall ring with a door to the edge of the map, a thin wall, a pillar, two
/// cells touching only at a corner, a lone cell, and an unknown patch. Returns the grid and the
/// boxes of its occupied and of its unknown cells.
fn room() -> (OccupancyGrid, Vec<Box2>, Vec<Box2>) {
    let mut grid = OccupancyGrid::new(120, 80, RES, ORIGIN, Cell::Free).unwrap();
    let occupied = [
        (0, 0, 120, 2),     // bottom wall
        (0, 78, 120, 80),   // top wall
        (0, 2, 2, 78),      // left wall
        (118, 2, 120, 30),  // right wall below the door
        (118, 48, 120, 78), // right wall above the door (cells 30..48 open to the map's edge)
        (30, 20, 31, 60),   // a one-cell-thick wall
        (70, 40, 78, 46),   // a pillar
        (50, 10, 51, 11),   // two cells meeting at a corner
        (51, 11, 52, 12),
        (90, 65, 91, 66), // a lone cell
    ];
    let unknown = [(95, 10, 105, 20)];
    for &c in &occupied {
        paint(&mut grid, c, Cell::Occupied);
    }
    for &c in &unknown {
        paint(&mut grid, c, Cell::Unknown);
    }
    let boxes = |list: &[(i64, i64, i64, i64)]| {
        list.iter()
            .map(|&(a, b, c, d)| cells_box(a, b, c, d))
            .collect::<Vec<_>>()
    };
    (grid, boxes(&occupied), boxes(&unknown))
}

/// Start points: a cell centre, points on a vertical and a horizontal grid line, on a grid corner,
/// an arbitrary point, next to the corner pair and on the face of the thin wall.
fn starts() -> Vec<[f64; 2]> {
    let line = |i: i64, o: f64| o + i as f64 * RES;
    vec![
        [line(40, ORIGIN[0]) + 0.025, line(30, ORIGIN[1]) + 0.025],
        [line(60, ORIGIN[0]), 0.123_456],
        [0.987_654, line(50, ORIGIN[1])],
        [line(20, ORIGIN[0]), line(60, ORIGIN[1])],
        [1.234_567, -0.765_432],
        [line(52, ORIGIN[0]), line(10, ORIGIN[1])],
        [line(31, ORIGIN[0]), line(25, ORIGIN[1]) + 0.01],
        [line(100, ORIGIN[0]), line(30, ORIGIN[1])],
    ]
}

fn assert_close(got: RayHit, want: Option<f64>, what: &str) {
    match (got, want) {
        (RayHit::Hit(t), Some(w)) => assert!((t - w).abs() <= TOL, "{what}: got {t}, want {w}"),
        (RayHit::Miss, None) => {}
        _ => panic!("{what}: got {got:?}, want {want:?}"),
    }
}

fn no_limits() -> RangeLimits {
    RangeLimits::new(0.0, f64::INFINITY).unwrap()
}

#[test]
fn thousands_of_directions_match_the_analytic_distance() {
    let (grid, occupied, unknown) = room();
    let mut blocking = occupied.clone();
    blocking.extend(&unknown);
    blocking.extend(outside(&grid));
    let mut passing = occupied.clone();
    let mut hits = 0;
    for (s, &start) in starts().iter().enumerate() {
        for k in 0..3600 {
            let angle = f64::from(k) * TAU / 3600.0;
            let ray = Ray::from_angle(start, angle).unwrap();
            let dir = ray.direction();
            let want = nearest(start, dir, &blocking);
            let got = grid.cast(&ray, no_limits(), UnknownCells::Block);
            assert_close(got, want, &format!("start {s} {start:?}, ray {k} (block)"));
            assert!(want.is_some(), "the room is closed under Block");
            hits += 1;
            let want = nearest(start, dir, &passing);
            let got = grid.cast(&ray, no_limits(), UnknownCells::PassThrough);
            assert_close(got, want, &format!("start {s} {start:?}, ray {k} (pass)"));
        }
    }
    assert_eq!(hits, 8 * 3600);
    // Through the door, a ray leaves the map: a miss when unknown passes, the map's edge otherwise.
    passing.clear();
    let door = Ray::new([0.0, starts()[7][1] + 0.4], [1.0, 0.0]).unwrap();
    assert_eq!(
        grid.cast(&door, no_limits(), UnknownCells::PassThrough),
        RayHit::Miss
    );
    assert_close(
        grid.cast(&door, no_limits(), UnknownCells::Block),
        Some(ORIGIN[0] + 6.0),
        "through the door",
    );
}

/// A cheap deterministic generator for random maps (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

#[test]
fn random_maps_match_every_occupied_cell_as_a_box() {
    let mut rng = Rng(0x5eed_1234_abcd_0001);
    for map in 0..4 {
        let (w, h) = (40, 30);
        let mut grid = OccupancyGrid::new(w, h, RES, ORIGIN, Cell::Free).unwrap();
        let mut boxes = Vec::new();
        for x in 0..w {
            for y in 0..h {
                if rng.unit() < 0.15 {
                    grid.set(CellIndex::new(x, y), Cell::Occupied);
                    boxes.push(cells_box(x as i64, y as i64, x as i64 + 1, y as i64 + 1));
                }
            }
        }
        boxes.extend(outside(&grid));
        for s in 0..12 {
            // Half the starts on a grid line or corner (of free or occupied cells alike).
            let mut start = [
                ORIGIN[0] + rng.unit() * w as f64 * RES,
                ORIGIN[1] + rng.unit() * h as f64 * RES,
            ];
            if s % 2 == 0 {
                start[0] = ORIGIN[0] + (start[0] - ORIGIN[0]).div_euclid(RES) * RES;
            }
            if s % 4 == 0 {
                start[1] = ORIGIN[1] + (start[1] - ORIGIN[1]).div_euclid(RES) * RES;
            }
            for k in 0..720 {
                let angle = f64::from(k) * TAU / 720.0 + 1e-3 * f64::from(s);
                let ray = Ray::from_angle(start, angle).unwrap();
                let want = nearest(start, ray.direction(), &boxes);
                let got = grid.cast(&ray, no_limits(), UnknownCells::Block);
                assert_close(got, want, &format!("map {map} start {start:?} ray {k}"));
            }
        }
    }
}

/// A 10 × 10 free grid at the origin (0, 0) with the given occupied cells.
fn small(occupied: &[(usize, usize)]) -> OccupancyGrid {
    let mut grid = OccupancyGrid::new(10, 10, 1.0, [0.0, 0.0], Cell::Free).unwrap();
    for &(x, y) in occupied {
        grid.set(CellIndex::new(x, y), Cell::Occupied);
    }
    grid
}

fn cast(grid: &OccupancyGrid, origin: [f64; 2], dir: [f64; 2]) -> RayHit {
    grid.cast(
        &Ray::new(origin, dir).unwrap(),
        no_limits(),
        UnknownCells::Block,
    )
}

#[test]
fn axis_aligned_rays_along_grid_lines_touch_both_sides() {
    // A wall of cells (4..7, 2): its top face is the line y = 3.
    let grid = small(&[(4, 2), (5, 2), (6, 2)]);
    // Along the wall's top face: stops where the wall begins, from either end.
    assert_eq!(cast(&grid, [1.0, 3.0], [1.0, 0.0]), RayHit::Hit(3.0));
    assert_eq!(cast(&grid, [9.0, 3.0], [-1.0, 0.0]), RayHit::Hit(2.0));
    // Along its bottom face likewise, and one line further away it passes to the map's edge.
    assert_eq!(cast(&grid, [0.5, 2.0], [1.0, 0.0]), RayHit::Hit(3.5));
    assert_eq!(cast(&grid, [0.5, 4.0], [1.0, 0.0]), RayHit::Hit(9.5));
    // Vertical rays along the wall's end faces x = 4 and x = 7, from below and from above.
    assert_eq!(cast(&grid, [4.0, 0.5], [0.0, 1.0]), RayHit::Hit(1.5));
    assert_eq!(cast(&grid, [7.0, 9.5], [0.0, -1.0]), RayHit::Hit(6.5));
    // Rays built from the angles π/2 and π run along the lines too (cos π/2 ≠ 0 in floating point).
    let up = Ray::from_angle([4.0, 0.5], FRAC_PI_2).unwrap();
    assert_eq!(up.direction(), [0.0, 1.0]);
    assert_eq!(
        grid.cast(&up, no_limits(), UnknownCells::Block),
        RayHit::Hit(1.5)
    );
    let left = Ray::from_angle([9.0, 3.0], PI).unwrap();
    assert_eq!(
        grid.cast(&left, no_limits(), UnknownCells::Block),
        RayHit::Hit(2.0)
    );
    // Along the map's own edge the outside (unknown) is touched at once; inside it is not.
    assert_eq!(cast(&grid, [0.0, 5.0], [0.0, 1.0]), RayHit::Hit(0.0));
    let pass = Ray::new([0.0, 5.0], [0.0, 1.0]).unwrap();
    assert_eq!(
        grid.cast(&pass, no_limits(), UnknownCells::PassThrough),
        RayHit::Miss
    );
}

#[test]
fn diagonal_cells_seal_their_corner_and_corners_are_touched() {
    // Cells (3, 4) and (4, 3) meet at the corner (4, 4) only.
    let grid = small(&[(3, 4), (4, 3)]);
    let d = [1.0, 1.0];
    // The 45° ray from (1, 1) runs through the corner (4, 4): it must not slip through.
    let want = 3.0 * 2f64.sqrt();
    match cast(&grid, [1.0, 1.0], d) {
        RayHit::Hit(t) => assert!((t - want).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
    // From inside a cell, through the same corner, and from the far side.
    match cast(&grid, [2.5, 2.5], d) {
        RayHit::Hit(t) => assert!((t - 1.5 * 2f64.sqrt()).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
    match cast(&grid, [7.0, 7.0], [-1.0, -1.0]) {
        RayHit::Hit(t) => assert!((t - want).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
    // The other diagonal of the corner is sealed the same way (a mirrored pair).
    let mirrored = small(&[(3, 3), (4, 4)]);
    match cast(&mirrored, [1.0, 7.0], [1.0, -1.0]) {
        RayHit::Hit(t) => assert!((t - want).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
    // A ray from the angle π/4 (cos and sin differ by an ulp) hits the same corner.
    let ray = Ray::from_angle([1.0, 1.0], FRAC_PI_4).unwrap();
    match grid.cast(&ray, no_limits(), UnknownCells::Block) {
        RayHit::Hit(t) => assert!((t - want).abs() < 1e-9, "{t}"),
        other => panic!("{other:?}"),
    }
    // Grazing a lone cell's corner counts as touching it.
    let lone = small(&[(5, 2)]);
    match cast(&lone, [2.0, 0.0], [1.0, 1.0]) {
        RayHit::Hit(t) => assert!((t - 3.0 * 2f64.sqrt()).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
    // Just off the corner, by 10⁻⁶ m, the ray passes between the two cells... on the free side.
    let off = small(&[(3, 4)]);
    assert!(matches!(cast(&off, [1.000_001, 1.0], d), RayHit::Hit(t) if t > 7.0));
}

#[test]
fn starting_inside_or_on_a_face() {
    let grid = small(&[(5, 5)]);
    // Inside an occupied cell: 0, whatever the direction; with a minimum range, too close.
    for k in 0..8 {
        let ray = Ray::from_angle([5.5, 5.3], f64::from(k) * FRAC_PI_4).unwrap();
        assert_eq!(
            grid.cast(&ray, no_limits(), UnknownCells::Block),
            RayHit::Hit(0.0)
        );
        let limits = RangeLimits::new(0.1, 50.0).unwrap();
        assert_eq!(
            grid.cast(&ray, limits, UnknownCells::Block),
            RayHit::TooClose(0.0)
        );
    }
    // On the cell's left face x = 5: into it hits at 0, away from it does not.
    assert_eq!(cast(&grid, [5.0, 5.5], [1.0, 0.0]), RayHit::Hit(0.0));
    assert_eq!(cast(&grid, [5.0, 5.5], [-1.0, 0.0]), RayHit::Hit(5.0));
    let slanted = [-1.0f64, 0.3];
    let want = 5.0 * slanted[0].hypot(slanted[1]);
    assert!(matches!(cast(&grid, [5.0, 5.5], slanted), RayHit::Hit(t) if (t - want).abs() < 1e-12));
    // On its corner (6, 6), pointing away (up-right) or along the top face (left): the cell is
    // behind or beside the ray — along the face it is touched at once.
    assert!(matches!(cast(&grid, [6.0, 6.0], [1.0, 1.0]), RayHit::Hit(t) if t > 5.0));
    assert_eq!(cast(&grid, [6.0, 6.0], [-1.0, 0.0]), RayHit::Hit(0.0));
    assert_eq!(cast(&grid, [6.0, 6.0], [-1.0, -1.0]), RayHit::Hit(0.0));
}

#[test]
fn minimum_and_maximum_range() {
    let grid = small(&[(5, 0), (5, 1), (5, 2), (5, 3), (5, 4)]);
    let ray = Ray::new([1.5, 2.5], [1.0, 0.0]).unwrap();
    let cast = |min, max| {
        grid.cast(
            &ray,
            RangeLimits::new(min, max).unwrap(),
            UnknownCells::Block,
        )
    };
    assert_eq!(cast(0.1, 50.0), RayHit::Hit(3.5));
    assert_eq!(
        cast(0.1, 3.5),
        RayHit::Hit(3.5),
        "a hit at exactly the maximum counts"
    );
    assert_eq!(cast(0.1, 3.4), RayHit::Miss);
    assert_eq!(cast(0.0, 0.0), RayHit::Miss);
    assert_eq!(cast(4.0, 50.0), RayHit::TooClose(3.5));
    assert_eq!(cast(3.5, 50.0), RayHit::Hit(3.5));
    assert_eq!(RayHit::TooClose(3.5).range(), None);
    assert_eq!(RayHit::Hit(3.5).range(), Some(3.5));
    assert!(RangeLimits::new(-0.1, 1.0).is_none());
    assert!(RangeLimits::new(2.0, 1.0).is_none());
    assert!(RangeLimits::new(f64::NAN, 1.0).is_none());
    assert!(RangeLimits::new(0.0, f64::NAN).is_none());
    assert!(Ray::new([0.0, 0.0], [0.0, 0.0]).is_none());
    assert!(Ray::new([f64::NAN, 0.0], [1.0, 0.0]).is_none());
    assert!(Ray::new([0.0, 0.0], [f64::INFINITY, 0.0]).is_none());
}

#[test]
fn unknown_cells_block_or_pass_as_asked() {
    let mut grid = small(&[(8, 5)]);
    grid.set(CellIndex::new(4, 5), Cell::Unknown);
    let ray = Ray::new([0.5, 5.5], [1.0, 0.0]).unwrap();
    assert_eq!(
        grid.cast(&ray, no_limits(), UnknownCells::Block),
        RayHit::Hit(3.5)
    );
    assert_eq!(
        grid.cast(&ray, no_limits(), UnknownCells::PassThrough),
        RayHit::Hit(7.5)
    );
    assert_eq!(UnknownCells::default(), UnknownCells::Block);
    // From outside the grid: in the unknown at once, or entering the grid and going on.
    let outside = Ray::new([-2.0, 5.5], [1.0, 0.0]).unwrap();
    assert_eq!(
        grid.cast(&outside, no_limits(), UnknownCells::Block),
        RayHit::Hit(0.0)
    );
    assert_eq!(
        grid.cast(&outside, no_limits(), UnknownCells::PassThrough),
        RayHit::Hit(10.0)
    );
    let away = Ray::new([-2.0, 5.5], [-1.0, 0.0]).unwrap();
    assert_eq!(
        grid.cast(&away, no_limits(), UnknownCells::PassThrough),
        RayHit::Miss
    );
    // Entering exactly at a grid corner on the map's edge touches the cell behind that line too.
    let edge = small(&[(2, 0)]);
    let ray = Ray::new([1.0, -1.0], [1.0, 1.0]).unwrap();
    match edge.cast(&ray, no_limits(), UnknownCells::PassThrough) {
        RayHit::Hit(t) => assert!((t - 2f64.sqrt()).abs() < 1e-12, "{t}"),
        other => panic!("{other:?}"),
    }
}

fn visits(grid: &OccupancyGrid, ray: &Ray, max: f64) -> Vec<CellVisit> {
    let mut out = Vec::new();
    grid.visit_cells(ray, max, |v| {
        out.push(*v);
        ControlFlow::Continue(())
    });
    out
}

#[test]
fn the_visitor_yields_the_traversed_cells_in_order() {
    let grid = small(&[(3, 1)]);
    // A shallow ray from (0.5, 0.5): cells (0,0), (1,0), then up into row 1 at x = 2.
    let ray = Ray::new([0.5, 0.5], [2.0, 1.0]).unwrap();
    let got = visits(&grid, &ray, f64::INFINITY);
    let cells: Vec<(usize, usize)> = got.iter().map(|v| (v.cell.x, v.cell.y)).collect();
    assert_eq!(&cells[..5], &[(0, 0), (1, 0), (1, 1), (2, 1), (3, 1)]);
    let n = 5f64.sqrt();
    let enters = [0.0, 0.5 * n / 2.0, n / 2.0, 1.5 * n / 2.0, 2.5 * n / 2.0];
    for (v, want) in got.iter().zip(enters) {
        assert!((v.enter - want).abs() < 1e-12, "{v:?} enter {want}");
        assert!(!v.grazed);
    }
    for pair in got.windows(2) {
        assert_eq!(pair[0].exit, pair[1].enter, "{pair:?}");
    }
    assert_eq!(got[4].state, Cell::Occupied);
    // The last cell is the one the ray leaves the grid from.
    let last = got.last().unwrap();
    assert!(last.cell.x == 9 || last.cell.y == 9, "{last:?}");
    // A diagonal through corners yields the two side cells as grazed, with enter == exit.
    let diag = visits(
        &grid,
        &Ray::new([0.0, 0.0], [1.0, 1.0]).unwrap(),
        2.0f64.sqrt() * 2.0,
    );
    let cells: Vec<(usize, usize, bool)> = diag
        .iter()
        .map(|v| (v.cell.x, v.cell.y, v.grazed))
        .collect();
    assert_eq!(
        cells,
        [
            (0, 0, false),
            (1, 0, true),
            (0, 1, true),
            (1, 1, false),
            (2, 1, true),
            (1, 2, true),
            (2, 2, false)
        ]
    );
    assert_eq!(diag[1].enter, diag[1].exit);
    // Along a grid line both rows are yielded, grazed; the range cuts the last exit.
    let along = visits(&grid, &Ray::new([0.5, 3.0], [1.0, 0.0]).unwrap(), 1.0);
    let cells: Vec<(usize, usize, bool)> = along
        .iter()
        .map(|v| (v.cell.x, v.cell.y, v.grazed))
        .collect();
    assert_eq!(
        cells,
        [(0, 2, true), (0, 3, true), (1, 2, true), (1, 3, true)]
    );
    assert_eq!(along.last().unwrap().exit, 1.0);
    // Break stops the walk: the first occupied cell ends it.
    let mut seen = 0;
    grid.visit_cells(&ray, f64::INFINITY, |v| {
        seen += 1;
        if v.state == Cell::Occupied {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    });
    assert_eq!(seen, 5);
    // From outside, the visit starts where the ray enters; a ray that misses yields nothing.
    let entering = visits(&grid, &Ray::new([-3.0, 0.5], [1.0, 0.0]).unwrap(), 4.0);
    assert_eq!(entering[0].cell, CellIndex::new(0, 0));
    assert_eq!(entering[0].enter, 3.0);
    // A cell entered at exactly the maximum range is still touched (the range is closed).
    let at_max: Vec<(usize, f64, f64)> = entering
        .iter()
        .map(|v| (v.cell.x, v.enter, v.exit))
        .collect();
    assert_eq!(at_max, [(0, 3.0, 4.0), (1, 4.0, 4.0)]);
    assert!(visits(&grid, &Ray::new([-3.0, 0.5], [0.0, 1.0]).unwrap(), 100.0).is_empty());
}

#[test]
fn odd_inputs_give_answers_not_panics() {
    let (grid, _, _) = room();
    let origins = [
        [1e300, -1e300],
        [-1e15, 0.3],
        [0.3, 1e15],
        [ORIGIN[0], ORIGIN[1]],
        [ORIGIN[0] + 6.0, ORIGIN[1] + 4.0],
        [f64::MIN_POSITIVE, -f64::MIN_POSITIVE],
    ];
    let directions = [
        [1.0, 0.0],
        [-1.0, 1e-13],
        [1e-300, -1.0],
        [3.0, -4.0],
        [-1e-11, 1.0],
    ];
    for origin in origins {
        for dir in directions {
            let ray = Ray::new(origin, dir).unwrap();
            for max in [0.0, 1e-12, 5.0, f64::INFINITY] {
                let limits = RangeLimits::new(0.0, max).unwrap();
                for unknown in [UnknownCells::Block, UnknownCells::PassThrough] {
                    match grid.cast(&ray, limits, unknown) {
                        RayHit::Hit(t) => assert!(t >= 0.0 && t <= max, "{origin:?} {dir:?}: {t}"),
                        RayHit::TooClose(_) => panic!("no minimum range was set"),
                        RayHit::Miss => {}
                    }
                }
            }
            for max in [f64::NAN, -1.0, 0.0, f64::INFINITY] {
                let mut last = f64::NEG_INFINITY;
                grid.visit_cells(&ray, max, |v| {
                    assert!(
                        v.enter >= last && v.exit >= v.enter,
                        "{origin:?} {dir:?}: {v:?}"
                    );
                    last = v.enter;
                    ControlFlow::Continue(())
                });
            }
        }
    }
}
