//! The harness's histograms record exactly what they are given: counts, percentiles and the
//! maximum within HdrHistogram's 0.1 %, zero and out-of-range values counted, the `.hgrm` file
//! and the V2 bytes a peer sends back describing the same samples.

use latency_tests::histogram::{self, HgrmSet, Ratio};

/// Within HdrHistogram's 3 significant figures.
fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= want * 1e-3 + 1e-9
}

#[test]
fn recorded_values_come_back_as_counts_percentiles_and_max() {
    let mut h = histogram::new_histogram();
    // 1 µs … 1000 µs, one each, in a scrambled order.
    for i in 0..1000u64 {
        histogram::record(&mut h, ((i * 389) % 1000 + 1) * 1000);
    }
    let s = histogram::summary(&h, "x.hgrm");
    assert_eq!(s.count, 1000);
    assert!(close(s.p50_us.unwrap(), 500.0), "{s:?}");
    assert!(close(s.p90_us.unwrap(), 900.0), "{s:?}");
    assert!(close(s.p99_us.unwrap(), 990.0), "{s:?}");
    assert!(close(s.p99_9_us.unwrap(), 999.0), "{s:?}");
    assert!(close(s.max_us.unwrap(), 1000.0), "{s:?}");
    assert!(close(s.mean_us.unwrap(), 500.5), "{s:?}");
    assert_eq!(s.hgrm, "x.hgrm");

    // A zero reading and one beyond the 10 s bound are counted, not dropped.
    histogram::record(&mut h, 0);
    histogram::record(&mut h, u64::MAX);
    assert_eq!(h.len(), 1002);
    assert_eq!(h.min(), 1);
    assert!(h.max() >= 10_000_000_000);
}

#[test]
fn an_empty_histogram_has_no_percentiles() {
    let s = histogram::summary(&histogram::new_histogram(), "e.hgrm");
    assert_eq!(s.count, 0);
    assert_eq!((s.p50_us, s.p99_us, s.max_us), (None, None, None));
}

#[test]
fn the_bytes_a_peer_sends_are_the_same_histogram() {
    let mut h = histogram::new_histogram();
    for v in [700, 800, 1_000, 25_000, 3_000_000] {
        histogram::record(&mut h, v);
    }
    let back = histogram::from_bytes(&histogram::to_bytes(&h)).unwrap();
    assert_eq!(back, h);
    assert!(histogram::from_bytes(b"not a histogram").is_err());
}

#[test]
fn the_hgrm_file_holds_every_sample() {
    let dir = std::env::temp_dir().join(format!("latency-hgrm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut h = histogram::new_histogram();
    for v in 1..=250u64 {
        histogram::record(&mut h, v * 4_000);
    }
    let mut set = HgrmSet::default();
    let s = set.add("loop-test", h);
    assert_eq!(s.hgrm, "loop-test.hgrm");
    let (name, kept) = &set.files()[0];
    let path = dir.join(name);
    histogram::write_hgrm(kept, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    // The last percentile row's total count is every sample; the footer's max is 1000 µs.
    let last_row: Vec<&str> = text
        .lines()
        .rfind(|l| !l.starts_with('#') && !l.trim().is_empty())
        .unwrap()
        .split_whitespace()
        .collect();
    assert_eq!(last_row[2], "250", "{text}");
    let max_line = text.lines().find(|l| l.starts_with("#[Max")).unwrap();
    assert!(
        max_line.contains("Total count    =          250"),
        "{max_line}"
    );
    let max: f64 = max_line
        .split(['=', ','])
        .nth(1)
        .unwrap()
        .trim()
        .parse()
        .unwrap();
    assert!(close(max, 1000.0), "{max_line}");
}

#[test]
fn ratios_divide_percentile_by_percentile() {
    let mut a = histogram::new_histogram();
    let mut b = histogram::new_histogram();
    for v in 1..=100u64 {
        histogram::record(&mut a, v * 1_000);
        histogram::record(&mut b, v * 5_000);
    }
    let r = Ratio::between(&histogram::summary(&b, "b"), &histogram::summary(&a, "a"));
    for x in [r.p50, r.p99, r.p99_9, r.max] {
        assert!(close(x.unwrap(), 5.0), "{r:?}");
    }
    let none = Ratio::between(
        &histogram::summary(&b, "b"),
        &histogram::summary(&histogram::new_histogram(), "empty"),
    );
    assert_eq!(none, Ratio::default());
}
