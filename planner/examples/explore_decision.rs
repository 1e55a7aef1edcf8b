//! Cost of one level-1 decision (a new goal) on the default map size: 640 × 640 cells (32 m at
//! 5 cm), an apartment of rooms half explored. Prints percentiles of the whole `Explorer::step`
//! and of its stages; a benchmark, not a test (DESIGN §10).
//!
//! `cargo run -p planner --example explore_decision [runs]`

use std::time::{Duration, Instant};

use model::config::{Config, Scenario};
use model::grid::CellIndex;
use planner::explore::candidates::{CandidateFilter, candidate_paths};
use planner::explore::goal::{best_candidate, level2_heading};
use planner::explore::{
    Explorer, ExplorerInputs, FrontierParams, PathParams, Reach, find_frontiers,
};
use planner::mapping::{Costmap, CostmapParams, LogOddsGrid, LogOddsParams};
use planner::utility::DirectionUtility;

/// The apartment: 24 × 16 m of 4 × 4 m rooms (walls 0.1 m, a 1 m door in the middle of every
/// wall) inside a 32 m map; `None` outside it.
fn apartment(x: f64, y: f64) -> Option<bool> {
    if !(-12.0..=12.0).contains(&x) || !(-8.0..=8.0).contains(&y) {
        return None;
    }
    let on_wall = |v: f64| {
        let m = (v + 12.0).rem_euclid(4.0);
        !(0.05..=3.95).contains(&m)
    };
    let in_door = |v: f64| ((v + 12.0).rem_euclid(4.0) - 2.0).abs() < 0.5;
    let edge = x.abs() > 11.95 || y.abs() > 7.95;
    let wall = (on_wall(x) && !in_door(y)) || (on_wall(y) && !in_door(x));
    Some(edge || wall)
}

fn build_map() -> LogOddsGrid {
    let mut g = LogOddsGrid::new(640, 640, 0.05, [-16.0, -16.0], LogOddsParams::default()).unwrap();
    for y in 0..640 {
        for x in 0..640 {
            let c = CellIndex::new(x, y);
            let p = g.geometry().cell_center(c);
            // Explored: the western half of the apartment and one room beyond it.
            let known = p[0] < 0.0 || (p[0] < 4.0 && p[1].abs() < 4.0);
            if !known {
                continue;
            }
            if let Some(occupied) = apartment(p[0], p[1]) {
                for _ in 0..20 {
                    g.update_cell(c, occupied);
                }
            }
        }
    }
    g
}

/// Prints the percentiles of `d`, each divided by `per` (1 for the plain figures).
fn percentiles(name: &str, mut d: Vec<Duration>, per: usize) {
    d.sort();
    let at = |q: f64| {
        d[((d.len() - 1) as f64 * q).round() as usize].as_secs_f64() * 1e3 / per.max(1) as f64
    };
    println!(
        "{name:<28} p50 {:8.2} ms   p90 {:8.2} ms   max {:8.2} ms",
        at(0.5),
        at(0.9),
        at(1.0)
    );
}

fn main() {
    let runs: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(10);
    let config = Config::default_for(Scenario::Hh);
    let grid = build_map();
    let robot = [-6.0, -2.0, 0.0];
    let xy = [robot[0], robot[1]];
    let mut stages: [Vec<Duration>; 5] = Default::default();
    let mut whole = Vec::new();
    let mut summary = String::new();
    let mut viewpoints = 0;
    for _ in 0..runs {
        let t = Instant::now();
        let trinary = grid.to_occupancy_grid();
        let costmap = Costmap::new(&trinary, CostmapParams::default()).unwrap();
        stages[0].push(t.elapsed());
        let t = Instant::now();
        let reach = Reach::new(&costmap, xy, PathParams::default()).unwrap();
        stages[1].push(t.elapsed());
        let t = Instant::now();
        let frontiers = find_frontiers(&trinary, xy, FrontierParams::default()).unwrap();
        stages[2].push(t.elapsed());
        let t = Instant::now();
        let e = &config.planner.exploration;
        let filter = CandidateFilter {
            min_distance: e.frontier_min_distance,
            last_end: None,
            last_end_radius: 0.5,
            goal_tolerance: e.goal_tolerance,
            spacing: e.waypoint_spacing,
            max_paths: e.max_paths,
        };
        let cands = candidate_paths(&frontiers, &reach, &costmap, xy, &filter).unwrap();
        stages[3].push(t.elapsed());
        let t = Instant::now();
        let mut utility =
            DirectionUtility::new(Explorer::new(&config).unwrap().settings().utility).unwrap();
        let best = best_candidate(&cands.paths, &mut utility, &grid).unwrap();
        stages[4].push(t.elapsed());

        let mut explorer = Explorer::new(&config).unwrap();
        let inputs = ExplorerInputs {
            now_ns: 0,
            grid: &grid,
            robot,
            camera_heading: 0.0,
            status: None,
            revisit: &[],
            laser: &[],
        };
        let t = Instant::now();
        let out = explorer.step(&inputs).unwrap();
        whole.push(t.elapsed());
        let p = out.plan.expect("a plan");
        let evaluated: usize = cands
            .paths
            .iter()
            .map(|c| c.waypoints.len().div_ceil(2))
            .sum();
        viewpoints = evaluated;
        summary = format!(
            "{} frontiers, {} candidates ({} viewpoints scored, lengths {:?} m), {} unreachable; \
             chose #{} → goal ({:.2}, {:.2}), {} waypoints, {:?}",
            frontiers.len(),
            cands.paths.len(),
            evaluated,
            cands
                .paths
                .iter()
                .map(|c| (c.path.length * 10.0).round() / 10.0)
                .collect::<Vec<_>>(),
            cands.unreachable,
            best.map_or(0, |b| b.0),
            p.goal[0],
            p.goal[1],
            p.waypoints.len(),
            p.reason
        );
    }
    println!("640 × 640 cells, {runs} runs: {summary}");
    // Level 2 on the same map: how far the fresh heading at each 1 m waypoint is from the planned
    // one (planned headings discount cells seen from earlier waypoints; level 2 does not).
    let mut explorer = Explorer::new(&config).unwrap();
    let inputs = ExplorerInputs {
        now_ns: 0,
        grid: &grid,
        robot,
        camera_heading: 0.0,
        status: None,
        revisit: &[],
        laser: &[],
    };
    let plan = explorer.step(&inputs).unwrap().plan.unwrap();
    let mut utility = DirectionUtility::new(explorer.settings().utility).unwrap();
    let t = Instant::now();
    let diffs: Vec<f64> = (2..plan.waypoints.len())
        .step_by(2)
        .map(|k| {
            let h = level2_heading(&mut utility, &grid, &plan.waypoints, k).unwrap();
            (model::angle::wrap(h - plan.waypoints[k].heading)
                .abs()
                .to_degrees()
                * 10.0)
                .round()
                / 10.0
        })
        .collect();
    let per = t.elapsed().as_secs_f64() * 1e3 / diffs.len().max(1) as f64;
    println!(
        "level 2 on the unchanged map, |Δheading| at waypoints 2, 4, … (deg): {diffs:?}; {per:.1} ms each"
    );
    percentiles("trinary + costmap", stages[0].clone(), 1);
    percentiles("Dijkstra from the robot", stages[1].clone(), 1);
    percentiles("frontiers", stages[2].clone(), 1);
    percentiles("candidate paths + waypoints", stages[3].clone(), 1);
    percentiles("utility scoring", stages[4].clone(), 1);
    percentiles("  per viewpoint", stages[4].clone(), viewpoints);
    percentiles("Explorer::step (new goal)", whole, 1);
}
