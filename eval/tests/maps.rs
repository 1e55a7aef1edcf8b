//! BAC and explored share on hand-made grids with hand-counted confusion matrices.

mod common;

use eval::bac::bac;
use eval::explored::{ExploredError, explored};
use model::grid::{Cell, OccupancyGrid};

fn grid(rows: &[&str], resolution: f64, origin: [f64; 2]) -> OccupancyGrid {
    common::grid_from_rows(rows, resolution, origin)
}

// Truth: 4 free, 4 occupied, 8 unknown.
const TRUTH: [&str; 4] = [".OO.", ".FFO", ".FFO", "...."];
// Against TRUTH: free 3/4 right (one → unknown); occupied 2/4 (one → free, one → unknown);
// unknown 6/8 (two → free). Confusion (truth rows F, O, U × estimate F, O, U):
// [[3,0,1],[1,2,1],[2,0,6]]; BAC = (3/4 + 2/4 + 6/8)/3 = 2/3.
const ESTIMATE: [&str; 4] = [".O..", "FFFF", ".F.O", "..F."];

#[test]
fn bac_matches_the_hand_counted_confusion_matrix() {
    let truth = grid(&TRUTH, 0.5, [0.0, 0.0]);
    let est = grid(&ESTIMATE, 0.5, [0.0, 0.0]);
    let b = bac(&est, &truth).unwrap();
    assert_eq!(b.confusion, [[3, 0, 1], [1, 2, 1], [2, 0, 6]]);
    assert_eq!(b.recall_free, Some(0.75));
    assert_eq!(b.recall_occupied, Some(0.5));
    assert_eq!(b.recall_unknown, Some(0.75));
    assert!((b.bac - 2.0 / 3.0).abs() < 1e-15, "bac {}", b.bac);
}

#[test]
fn perfect_and_all_unknown_maps() {
    let truth = grid(&TRUTH, 0.5, [0.0, 0.0]);
    assert_eq!(bac(&truth, &truth).unwrap().bac, 1.0);
    // All unknown: recalls 0, 0, 1.
    let blank = OccupancyGrid::new(4, 4, 0.5, [0.0, 0.0], Cell::Unknown).unwrap();
    let b = bac(&blank, &truth).unwrap();
    assert!((b.bac - 1.0 / 3.0).abs() < 1e-15);
    // All free: recalls 1, 0, 0.
    let free = OccupancyGrid::new(4, 4, 0.5, [0.0, 0.0], Cell::Free).unwrap();
    assert!((bac(&free, &truth).unwrap().bac - 1.0 / 3.0).abs() < 1e-15);
}

#[test]
fn estimate_in_a_different_extent_is_compared_in_the_world_frame() {
    let truth = grid(&TRUTH, 0.5, [0.0, 0.0]);
    // ESTIMATE padded with one ring of cells, origin one cell lower-left: same world content,
    // the ring is outside the truth and is not scored, even though it is known.
    let padded = grid(
        &["OOOOOO", "O.O..O", "OFFFFO", "O.F.OO", "O..F.O", "OOOOOO"],
        0.5,
        [-0.5, -0.5],
    );
    let b = bac(&padded, &truth).unwrap();
    assert_eq!(b.confusion, [[3, 0, 1], [1, 2, 1], [2, 0, 6]]);

    // An estimate covering only the truth's left half (ESTIMATE's left 2×4): the right half,
    // where the estimate has no cells, counts as unknown. Cells as (x, y), y = 0 at the bottom.
    let left = grid(&[".O", "FF", ".F", ".."], 0.5, [0.0, 0.0]);
    let b = bac(&left, &truth).unwrap();
    // Truth free (1,1),(1,2),(2,1),(2,2): estimate F,F, unknown, unknown → 2/4.
    // Truth occupied (1,3),(2,3),(3,1),(3,2): estimate O, unknown ×3 → 1/4.
    // Truth unknown (8): (0,0..3) → ., F, ., . and (1..3,0) unknown, (3,3) unknown → 7/8.
    assert_eq!(b.confusion, [[2, 0, 2], [0, 1, 3], [1, 0, 7]]);
    assert!((b.bac - (0.5 + 0.25 + 0.875) / 3.0).abs() < 1e-15);
}

#[test]
fn a_class_absent_from_the_truth_is_left_out_of_the_mean() {
    // No occupied cell in the truth: BAC averages free and unknown recall only (scikit-learn).
    let truth = grid(&["FF", ".."], 1.0, [0.0, 0.0]);
    let est = grid(&["FO", ".."], 1.0, [0.0, 0.0]);
    let b = bac(&est, &truth).unwrap();
    assert_eq!(b.recall_occupied, None);
    assert_eq!(b.bac, (0.5 + 1.0) / 2.0);
}

#[test]
fn explored_share_and_free_coverage() {
    let truth = grid(&TRUTH, 0.5, [0.0, 0.0]);
    let est = grid(&ESTIMATE, 0.5, [0.0, 0.0]);
    // ESTIMATE knows 8 cells (6 free, 2 occupied) × 0.25 m² = 2 m²; the truth knows 8 cells too.
    let e = explored(&est, &truth, None).unwrap();
    assert_eq!(e.known_area_m2, 2.0);
    assert_eq!(e.reference_area_m2, 2.0);
    assert_eq!(e.share, 1.0);
    // 3 of the truth's 4 free cells are free in the estimate.
    assert_eq!(e.free_coverage, Some(0.75));

    // The paper's fixed denominator.
    let e = explored(&est, &truth, Some(8.0)).unwrap();
    assert_eq!(e.share, 0.25);

    // Known cells outside the truth still count as explored area (the logger counted the whole
    // map), but cannot raise the free coverage.
    let padded = grid(
        &["FFFFFF", "F.O..F", "FFFFFF", "F.F.OF", "F..F.F", "FFFFFF"],
        0.5,
        [-0.5, -0.5],
    );
    let e = explored(&padded, &truth, None).unwrap();
    assert_eq!(e.known_area_m2, (8 + 20) as f64 * 0.25);
    assert_eq!(e.share, 3.5);
    assert_eq!(e.free_coverage, Some(0.75));

    assert_eq!(
        explored(&est, &truth, Some(0.0)),
        Err(ExploredError::ReferenceArea(0.0))
    );
    let blank = OccupancyGrid::new(2, 2, 1.0, [0.0, 0.0], Cell::Unknown).unwrap();
    assert_eq!(
        explored(&est, &blank, None),
        Err(ExploredError::NoKnownTruth)
    );
    assert_eq!(
        explored(&blank, &truth, None).unwrap().free_coverage,
        Some(0.0)
    );
}
