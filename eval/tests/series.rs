//! Map entropy and the paper's 2-second bucketing on hand-made series.

use eval::bucket::{
    Bucket, MapSample, PAD_AREA_M2, bucket, normalized_entropy, read_series_csv, write_series_csv,
};
use eval::entropy::{cell_entropy_bits, map_entropy, percent_map_entropy};

const CELL: f64 = 0.0025;

#[test]
fn a_uniform_half_map_has_one_bit_per_cell() {
    let e = map_entropy(std::iter::repeat_n(Some(0.5), 400));
    assert_eq!(e.known_cells, 400);
    assert!((e.total_bits - 400.0).abs() < 1e-12);
    assert!((e.normalized() - 1.0).abs() < 1e-15);
    // Unknown cells are left out, not counted as 1 bit.
    let e = map_entropy([Some(0.5), None, None, Some(0.5)]);
    assert_eq!((e.known_cells, e.total_bits), (2, 2.0));
}

#[test]
fn certain_cells_get_the_loggers_clamped_tiny_entropy() {
    // p = 0 → 1e-5: H ≈ 1.8e-4 bits, never exactly 0 and never NaN.
    let h0 = cell_entropy_bits(0.0);
    assert!(h0 > 1e-4 && h0 < 2e-4, "{h0}");
    assert!(cell_entropy_bits(1.0) > 0.0 && cell_entropy_bits(1.0) < 1e-11);
    assert!((cell_entropy_bits(0.25) - cell_entropy_bits(0.75)).abs() < 1e-15);
    assert!((cell_entropy_bits(0.25) - 0.811_278_124_459_132_9).abs() < 1e-12);
    // A percentage map: −1 unknown, 0 and 100 certain, 50 one bit.
    let e = percent_map_entropy(&[-1, 0, 100, 50, 50]);
    assert_eq!(e.known_cells, 4);
    assert!((e.total_bits - 2.0).abs() < 1e-3);
}

fn s(t: f64, area: f64, entropy: f64) -> MapSample {
    MapSample {
        time_s: t,
        path_length_m: t * 0.1,
        known_area_m2: area,
        entropy_bits: entropy,
    }
}

fn areas(b: &[Bucket]) -> Vec<f64> {
    b.iter().map(|b| b.known_area_m2).collect()
}

#[test]
fn each_bin_takes_its_largest_area_sample() {
    // Two samples in [0, 2): the later one has less area (a re-assembled map shrank), so the
    // first is taken, entropy and path length with it. Duplicated times are fine.
    let samples = [
        s(0.5, 10.0, 100.0),
        s(1.5, 9.0, 50.0),
        s(1.5, 9.0, 50.0),
        s(2.5, 12.0, 60.0),
    ];
    let b = bucket(&samples, 2.0, 2, CELL).unwrap();
    assert_eq!(areas(&b), vec![10.0, 12.0]);
    assert_eq!(b[0].entropy_bits, 100.0);
    assert!((b[0].path_length_m - 0.05).abs() < 1e-12);
    assert_eq!((b[0].time_s, b[1].time_s), (2.0, 4.0));
    assert!((b[0].normalized_entropy - 100.0 / (10.0 / CELL)).abs() < 1e-15);
    // Equal maxima: the first one (pandas idxmax).
    let b = bucket(&[s(0.1, 5.0, 1.0), s(0.2, 5.0, 2.0)], 2.0, 1, CELL).unwrap();
    assert_eq!(b[0].entropy_bits, 1.0);
}

#[test]
fn empty_bins_repeat_the_bin_before() {
    let samples = [s(0.0, 1.0, 1.0), s(7.0, 4.0, 2.0)];
    let b = bucket(&samples, 2.0, 4, CELL).unwrap();
    assert_eq!(areas(&b), vec![1.0, 1.0, 1.0, 4.0]);
    assert!(b.iter().all(|b| !b.padded));
    assert_eq!(b[2].time_s, 6.0);
}

#[test]
fn a_late_start_is_padded_in_front_and_a_long_run_keeps_its_last_bins() {
    // Samples from t = 6 s only: bins 3 and 4, padded to 5 with the paper's one-cell rows.
    let samples = [s(6.0, 3.0, 1.5), s(9.9, 5.0, 2.0)];
    let b = bucket(&samples, 2.0, 5, CELL).unwrap();
    assert_eq!(b.len(), 5);
    assert_eq!(
        areas(&b),
        vec![PAD_AREA_M2, PAD_AREA_M2, PAD_AREA_M2, 3.0, 5.0]
    );
    assert!(
        b[..3]
            .iter()
            .all(|b| b.padded && b.normalized_entropy == 1.0)
    );
    assert_eq!(b[2].time_s, 6.0, "padded labels continue backwards");
    assert_eq!(
        b.iter().map(|b| b.bin).collect::<Vec<_>>(),
        vec![0, 1, 2, 3, 4]
    );
    // More bins than asked: the last ones are kept.
    let samples: Vec<MapSample> = (0..10).map(|k| s(2.0 * k as f64, k as f64, 1.0)).collect();
    let b = bucket(&samples, 2.0, 3, CELL).unwrap();
    assert_eq!(areas(&b), vec![7.0, 8.0, 9.0]);
    // No samples: all padding.
    assert!(bucket(&[], 2.0, 3, CELL).unwrap().iter().all(|b| b.padded));
}

#[test]
fn unsorted_input_and_bad_values() {
    let b = bucket(&[s(3.0, 2.0, 1.0), s(1.0, 1.0, 1.0)], 2.0, 2, CELL).unwrap();
    assert_eq!(areas(&b), vec![1.0, 2.0]);
    assert!(bucket(&[s(f64::NAN, 1.0, 1.0)], 2.0, 2, CELL).is_err());
    assert!(bucket(&[s(1.0, -1.0, 1.0)], 2.0, 2, CELL).is_err());
    assert!(bucket(&[], 0.0, 2, CELL).is_err());
    assert!(bucket(&[], 2.0, 2, 0.0).is_err());
}

#[test]
fn normalised_entropy_and_series_csv() {
    assert_eq!(normalized_entropy(50.0, 0.25, CELL), 0.5);
    assert_eq!(normalized_entropy(50.0, 0.0, CELL), 0.0);
    let b = bucket(&[s(0.0, 1.0, 100.0), s(2.0, 2.0, 300.0)], 2.0, 3, CELL).unwrap();
    let mut text = Vec::new();
    write_series_csv(&b, &mut text).unwrap();
    let back = read_series_csv(std::io::Cursor::new(&text)).unwrap();
    assert_eq!(back.len(), 3);
    assert_eq!(areas(&back), areas(&b));
    assert_eq!(
        back.iter().map(|b| b.padded).collect::<Vec<_>>(),
        vec![true, false, false]
    );
    let bad = String::from_utf8(text).unwrap().replace(",0\n", ",2\n");
    assert!(read_series_csv(std::io::Cursor::new(bad)).is_err());
}
