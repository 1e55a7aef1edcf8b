//! iRotate's information utility, path scoring and level-3 feature headings on hand-drawn
//! log-odds maps with hand-computed answers.

use model::grid::CellIndex;
use planner::explore::best_window;
use planner::mapping::{LogOddsGrid, LogOddsParams};
use planner::utility::{
    DirectionUtility, FeatureParams, MappedFeature, PathPosition, PathScore, UtilityError,
    UtilityKind, UtilityParams, best_of_paths, cell_entropy, feature_headings, score_path,
};

/// Entropy of a cell driven to the log-odds clamp (0.001 or 0.999), bits.
fn h_known() -> f64 {
    cell_entropy(0.001)
}

/// A log-odds map from ASCII rows, top row first: `.` free (clamped at p = 0.001), `#` occupied
/// (clamped at 0.999), `?` unknown.
fn draw(rows: &[&str], res: f64) -> LogOddsGrid {
    let (w, h) = (rows[0].len(), rows.len());
    let mut map = LogOddsGrid::new(w, h, res, [0.0, 0.0], LogOddsParams::default()).unwrap();
    for (row, text) in rows.iter().enumerate() {
        for (x, ch) in text.chars().enumerate() {
            let cell = CellIndex::new(x, h - 1 - row);
            for _ in 0..40 {
                match ch {
                    '.' => map.update_cell(cell, false),
                    '#' => map.update_cell(cell, true),
                    _ => true,
                };
            }
        }
    }
    map
}

/// A w × h map at `res`, free except where `f(x, y)` says otherwise.
fn grid(w: usize, h: usize, res: f64, f: impl Fn(usize, usize) -> char) -> LogOddsGrid {
    let rows: Vec<String> = (0..h)
        .rev()
        .map(|y| (0..w).map(|x| f(x, y)).collect())
        .collect();
    let refs: Vec<&str> = rows.iter().map(String::as_str).collect();
    draw(&refs, res)
}

fn near(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn entropy_is_largest_at_one_half_and_about_zero_for_known_cells() {
    assert_eq!(cell_entropy(0.5), 1.0);
    for i in 0..=100 {
        assert!(cell_entropy(i as f64 / 100.0) <= 1.0);
    }
    assert_eq!(cell_entropy(0.0), 0.0);
    assert_eq!(cell_entropy(1.0), 0.0);
    // −0.001·log₂0.001 − 0.999·log₂0.999 = 0.009966 + 0.001442.
    assert!(near(h_known(), 0.011408, 1e-6), "{}", h_known());
    assert!(near(cell_entropy(0.999), h_known(), 1e-15));
    assert_eq!(cell_entropy(f64::NAN), 1.0);
    assert_eq!(cell_entropy(-3.0), 0.0);
}

/// One row of 1 m cells, viewpoint at the centre of cell 0: cells 1–4 lie at 1, 2, 3, 4 m
/// (in range), cell 5 at 5 m (out), all at bearing 0.
#[test]
fn a_row_of_unknown_cells_counts_up_to_four_metres_and_stops_at_a_wall() {
    let mut u = DirectionUtility::new(UtilityParams::default()).unwrap();
    let open = draw(&["??????"], 1.0);
    let s = u
        .scores(&open, [0.5, 0.5], PathPosition::default())
        .unwrap()
        .to_vec();
    assert_eq!(s.len(), 360);
    assert_eq!(s[0], 4.0);
    assert_eq!(s.iter().sum::<f64>(), 4.0);
    // An occupied cell at 2 m is seen (its own entropy), the cells behind it are not.
    let wall = draw(&["??#???"], 1.0);
    let s = u
        .scores(&wall, [0.5, 0.5], PathPosition::default())
        .unwrap();
    assert!(near(s[0], 1.0 + h_known(), 1e-12), "{}", s[0]);
}

#[test]
fn the_best_window_points_at_the_unknown_region_and_a_wall_hides_it() {
    let res = 0.1;
    // 10 × 4.1 m; x ≥ 4 m unknown; the viewpoint at (2.05, 2.05).
    let east = grid(100, 41, res, |x, _| if x >= 40 { '?' } else { '.' });
    let mut u = DirectionUtility::new(UtilityParams::default()).unwrap();
    let fov = UtilityParams::default().fov;
    let open = best_window(
        u.scores(&east, [2.05, 2.05], PathPosition::default())
            .unwrap(),
        fov,
    )
    .unwrap();
    assert!(open.heading.abs() <= 2f64.to_radians(), "{}", open.heading);
    // Tens of unknown cells at 1 bit each are in view.
    assert!(open.score > 50.0, "{}", open.score);
    // A wall at x = 3.0–3.1 m across the whole map.
    let walled = grid(100, 41, res, |x, _| match x {
        30 => '#',
        x if x >= 40 => '?',
        _ => '.',
    });
    let hidden = u
        .scores(&walled, [2.05, 2.05], PathPosition::default())
        .unwrap();
    // Only known cells remain in view, each worth h_known; no unknown one gets through.
    let visible_cells = (40 * 41) as f64; // an upper bound on the cells west of the wall
    assert!(hidden.iter().sum::<f64>() <= visible_cells * h_known() + 1e-9);
    let shut = best_window(hidden, fov).unwrap();
    assert!(
        shut.score < 0.02 * open.score,
        "{} vs {}",
        shut.score,
        open.score
    );
}

#[test]
fn path_distance_weights_by_exp_minus_quarter_and_range_cuts_at_four_metres() {
    let mut u = DirectionUtility::new(UtilityParams::default()).unwrap();
    let res = 0.1;
    let base = grid(100, 41, res, |_, _| '.');
    // One unknown cell whose centre is 3.9 m east of the viewpoint, one at 4.1 m.
    let inside = grid(
        100,
        41,
        res,
        |x, y| if (x, y) == (59, 20) { '?' } else { '.' },
    );
    let outside = grid(
        100,
        41,
        res,
        |x, y| if (x, y) == (61, 20) { '?' } else { '.' },
    );
    let at = |dist| PathPosition { dist, length: 10.0 };
    let vp = [2.05, 2.05];
    let sum = |u: &mut DirectionUtility, m: &LogOddsGrid, d: f64| -> f64 {
        u.scores(m, vp, at(d)).unwrap().iter().sum()
    };
    let b1 = sum(&mut u, &base, 1.0);
    let gain1 = sum(&mut u, &inside, 1.0) - b1;
    let gain4 = sum(&mut u, &inside, 4.0) - sum(&mut u, &base, 4.0);
    // The unknown cell replaces a known one: (1 − h_known)·e^(−0.25·dist).
    assert!(
        near(gain1, (1.0 - h_known()) * (-0.25f64).exp(), 1e-9),
        "{gain1}"
    );
    assert!(
        near(gain1 / gain4, (0.75f64).exp(), 1e-9),
        "{}",
        gain1 / gain4
    );
    // The whole score array scales the same way.
    assert!(near(b1 / sum(&mut u, &base, 4.0), (0.75f64).exp(), 1e-9));
    // Beyond 4 m: no change at all.
    assert_eq!(sum(&mut u, &outside, 1.0), b1);
}

fn score(utility: f64) -> PathScore {
    PathScore {
        utility,
        total: utility,
        evaluated: Vec::new(),
        headings: Vec::new(),
    }
}

/// The row of six unknown 1 m cells, path (0.5, 0.5) → (1.5, 0.5) in 0.5 m steps. Waypoint 0 at
/// dist 0 sees cells 1–4 (4 bits, bin 0). Waypoint 2 at dist 1 sees cells 0 and 5 anew (cells
/// 2–4 were counted before): 1 bit each at 180° and 0°, weight e^(−0.25); one window holds one.
#[test]
fn a_path_sums_its_best_windows_and_weighted_avg_divides_by_the_weights() {
    let map = draw(&["??????"], 1.0);
    let path = [[0.5, 0.5], [1.0, 0.5], [1.5, 0.5]];
    let w = (-0.25f64).exp();
    let mut plain = DirectionUtility::new(UtilityParams {
        weighted_avg: false,
        ..UtilityParams::default()
    })
    .unwrap();
    let s = score_path(&mut plain, &path, &map).unwrap();
    assert_eq!(s.evaluated.len(), 2);
    assert_eq!((s.evaluated[0].index, s.evaluated[1].index), (0, 2));
    assert_eq!(s.evaluated[0].window.score, 4.0);
    assert!(near(s.evaluated[1].window.score, w, 1e-12));
    assert!(near(s.total, 4.0 + w, 1e-12));
    assert_eq!(s.utility, s.total);
    // Tied windows: the last start wins (bin 359, holding bin 0): centre 359 + 34 = 33°.
    for h in &s.headings {
        assert!(near(*h, 33f64.to_radians(), 1e-12), "{h}");
    }
    let mut avg = DirectionUtility::new(UtilityParams::default()).unwrap();
    let a = score_path(&mut avg, &path, &map).unwrap();
    assert!(
        near(a.utility, (4.0 + w) / (1.0 + w), 1e-12),
        "{}",
        a.utility
    );
    // Same input, same bits.
    assert_eq!(score_path(&mut avg, &path, &map).unwrap(), a);
}

#[test]
fn other_kinds_switch_the_cell_value() {
    let map = draw(&["?..???"], 1.0);
    let at = PathPosition::default();
    let u = |kind| {
        DirectionUtility::new(UtilityParams {
            kind,
            ..UtilityParams::default()
        })
        .unwrap()
        .scores(&map, [0.5, 0.5], at)
        .unwrap()[0]
    };
    // Cells 1, 2 free (p = 0.001), 3, 4 unknown.
    assert_eq!(u(UtilityKind::NumberOfCells), 4.0);
    assert!(near(u(UtilityKind::Baseline), 2.0 * 0.999 + 2.0, 1e-9));
    // length 0, dist 0: remaining 0 ≤ 1.5 → k_s = 0.2: known ×0.2, unknown ×0.8.
    assert!(near(
        u(UtilityKind::StaticWeight),
        2.0 * 0.2 * h_known() + 2.0 * 0.8,
        1e-12
    ));
}

#[test]
fn best_of_paths_takes_the_first_of_ties_and_only_the_four_shortest() {
    let p = |v: &[f64]| v.iter().map(|&u| score(u)).collect::<Vec<_>>();
    assert_eq!(best_of_paths(&p(&[1.0, 3.0, 3.0, 2.0])).unwrap(), 1);
    assert_eq!(best_of_paths(&p(&[2.0, 2.0])).unwrap(), 0);
    assert_eq!(best_of_paths(&p(&[1.0, 1.0, 1.0, 1.0, 9.0])).unwrap(), 0);
    assert_eq!(best_of_paths(&p(&[f64::NAN, 0.5])).unwrap(), 1);
    assert_eq!(best_of_paths(&[]), Err(UtilityError::NoPaths));
}

/// 20 × 20 m free map at 0.1 m, target (10.05, 10.05). Three features 3 m north (bearings
/// 80.5°, 90°, 99.5° → bins 81, 90, 99), five 3 m south, ten 10.5 m east.
#[test]
fn feature_headings_count_visible_features_within_ten_metres() {
    let target = [10.05, 10.05];
    let mut features = Vec::new();
    for dx in [-0.5, 0.0, 0.5] {
        features.push(MappedFeature {
            position: [10.05 + dx, 13.05],
        });
    }
    for dx in [-0.4, -0.2, 0.0, 0.2, 0.4] {
        features.push(MappedFeature {
            position: [10.05 + dx, 7.05],
        });
    }
    for dy in 0..10 {
        features.push(MappedFeature {
            position: [20.55 - 0.01, 10.05 + 0.01 * dy as f64],
        });
    }
    let p = FeatureParams::default();
    // Without a wall the south wins: 5 features.
    let open = grid(200, 200, 0.1, |_, _| '.');
    let h = feature_headings(target, &features, &open, p).unwrap();
    assert!(h.count > 0);
    assert_eq!(h.scores[0], 5.0);
    for &a in h.headings() {
        assert!(near(a, -90f64.to_radians(), 35f64.to_radians()), "{a}");
    }
    // A wall at y = 9.0–9.1 m hides the south ones; north wins with 3. Windows starting at
    // 31°…81° all hold bins 81–99: 51 ties, 16 kept evenly, centres 65° … 115°.
    let walled = grid(200, 200, 0.1, |x, y| {
        if y == 90 && (80..120).contains(&x) {
            '#'
        } else {
            '.'
        }
    });
    let h = feature_headings(target, &features, &walled, p).unwrap();
    assert_eq!(h.count, 16);
    assert!(h.scores[..16].iter().all(|&s| s == 3.0));
    assert!(
        near(h.headings[0], 65f64.to_radians(), 1e-12),
        "{}",
        h.headings[0]
    );
    assert!(near(h.headings[15], 115f64.to_radians(), 1e-12));
    assert!(h.headings().windows(2).all(|w| w[0] < w[1]));
    // Nothing visible: no headings.
    let only_far = &features[8..];
    assert_eq!(
        feature_headings(target, only_far, &walled, p)
            .unwrap()
            .count,
        0
    );
}

#[test]
fn bad_input_is_refused() {
    assert!(matches!(
        DirectionUtility::new(UtilityParams {
            range: f64::NAN,
            ..UtilityParams::default()
        }),
        Err(UtilityError::Param { name: "range", .. })
    ));
    let map = draw(&["??????"], 1.0);
    let mut u = DirectionUtility::new(UtilityParams::default()).unwrap();
    assert!(
        u.scores(&map, [f64::NAN, 0.0], PathPosition::default())
            .is_err()
    );
    assert_eq!(score_path(&mut u, &[], &map), Err(UtilityError::EmptyPath));
    assert!(matches!(
        score_path(&mut u, &[[0.5, 0.5], [f64::INFINITY, 0.5]], &map),
        Err(UtilityError::Point { index: 1, .. })
    ));
    let f = [MappedFeature {
        position: [f64::NAN, 0.0],
    }];
    assert!(feature_headings([0.5, 0.5], &f, &map, FeatureParams::default()).is_err());
    // A viewpoint far outside the map sees nothing and does not panic.
    let s = u
        .scores(&map, [1e300, -1e300], PathPosition::default())
        .unwrap();
    assert!(s.iter().all(|&v| v == 0.0));
}
