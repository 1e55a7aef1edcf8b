//! The differential IMU's pairing: nearest partner within the tolerance, one-to-one, decided
//! only once the base stream has moved past, independent of how samples are split across calls;
//! overflowing rings drop and count the oldest samples.

mod estimation_support;

use estimation_support::{MS, S, imu};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rt_core::estimation::DifferentialImu;
use rt_core::estimation::imu_pairing::CAPACITY;

/// (stamp, yaw rate) samples of one stream.
type Stream = Vec<(u64, f64)>;

/// Two jittered 150 Hz streams, with a few samples missing from each.
fn streams(seed: u64) -> (Stream, Stream) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut base, mut camera) = (Vec::new(), Vec::new());
    for k in 0..600u64 {
        let t = 10 * MS + k * S / 150;
        let jitter =
            |rng: &mut ChaCha8Rng| (t as i64 + rng.random_range(-500_000..=500_000)) as u64;
        if rng.random_range(0..50) != 0 {
            base.push((jitter(&mut rng), 0.1 * (k % 50) as f64));
        }
        if rng.random_range(0..50) != 0 {
            camera.push((jitter(&mut rng), 0.1 * (k % 50) as f64 + 0.25));
        }
    }
    (base, camera)
}

/// Feeds the streams, `chunk` samples of one stream at a time alternating (base first), and
/// returns all pairs and the unpaired count after a flush.
fn pair(base: &[(u64, f64)], camera: &[(u64, f64)], chunk: usize) -> (Vec<(u64, u64)>, u64) {
    let mut p = DifferentialImu::new(2 * MS);
    let mut out = Vec::new();
    let (mut b, mut c) = (base.chunks(chunk), camera.chunks(chunk));
    loop {
        let (nb, nc) = (b.next(), c.next());
        if nb.is_none() && nc.is_none() {
            break;
        }
        for &(t, w) in nb.unwrap_or(&[]) {
            p.push_base(&imu(t, w, [0.0; 2]));
        }
        for &(t, w) in nc.unwrap_or(&[]) {
            p.push_camera(&imu(t, w, [0.0; 2]));
        }
        while let Some((t, d)) = p.pop_pair() {
            out.push((t, d.to_bits()));
        }
    }
    p.flush();
    while let Some((t, d)) = p.pop_pair() {
        out.push((t, d.to_bits()));
    }
    assert_eq!((p.invalid(), p.dropped_pairs()), (0, 0));
    (out, p.unpaired())
}

#[test]
fn pairs_do_not_depend_on_how_samples_are_split_across_calls() {
    let (base, camera) = streams(3);
    let one_by_one = pair(&base, &camera, 1);
    for chunk in [2, 5, 17, CAPACITY - 1] {
        assert_eq!(pair(&base, &camera, chunk), one_by_one, "chunk {chunk}");
    }
    let (pairs, unpaired) = one_by_one;
    eprintln!(
        "{} pairs, {unpaired} unpaired of {} + {}",
        pairs.len(),
        base.len(),
        camera.len()
    );
    // Every pair is the same-instant partner: the difference is exactly the 0.25 offset, and
    // every sample is either paired or counted.
    assert!(pairs.len() > 500);
    for &(_, d) in &pairs {
        assert!(
            (f64::from_bits(d) - 0.25).abs() < 1e-9,
            "{}",
            f64::from_bits(d)
        );
    }
    assert_eq!(
        2 * pairs.len() as u64 + unpaired,
        (base.len() + camera.len()) as u64
    );
    // In stamp order.
    assert!(pairs.windows(2).all(|w| w[0].0 <= w[1].0));
}

#[test]
fn nearest_base_sample_wins_ties_go_to_the_earlier_and_each_pairs_once() {
    let mut p = DifferentialImu::new(3 * MS);
    // Base at 10, 12, 14 ms; camera at 12.5 ms pairs with 12 (0.5 ms), not 14 (1.5 ms).
    for (t, w) in [(10, 1.0), (12, 2.0), (14, 3.0)] {
        p.push_base(&imu(t * MS, w, [0.0; 2]));
    }
    p.push_camera(&imu(12 * MS + 500_000, 10.0, [0.0; 2]));
    // Not decided yet: a base sample up to 15.5 ms could still be nearer.
    assert_eq!(p.pop_pair(), None);
    p.push_base(&imu(16 * MS, 4.0, [0.0; 2]));
    assert_eq!(p.pop_pair(), Some((12 * MS + 500_000, 8.0)));
    // Camera at 13 ms: 12 is taken; 14 is the nearest free one.
    p.push_camera(&imu(13 * MS, 10.0, [0.0; 2]));
    p.push_base(&imu(17 * MS, 5.0, [0.0; 2]));
    assert_eq!(p.pop_pair(), Some((13 * MS, 7.0)));
    // Camera at 21 ms: 20 and 22 are 1 ms away; the earlier wins.
    p.push_base(&imu(20 * MS, 6.0, [0.0; 2]));
    p.push_base(&imu(22 * MS, 7.0, [0.0; 2]));
    p.push_camera(&imu(21 * MS, 10.0, [0.0; 2]));
    p.push_base(&imu(25 * MS, 8.0, [0.0; 2]));
    assert_eq!(p.pop_pair(), Some((21 * MS, 4.0)));
    assert_eq!(p.pop_pair(), None);
    // Never paired: 10, 16, 17, 22 and 25 ms (the last ones once the streams end).
    p.flush();
    assert_eq!(p.unpaired(), 5);
}

#[test]
fn a_full_ring_drops_and_counts_its_oldest_sample() {
    let mut p = DifferentialImu::new(2 * MS);
    // No camera sample ever: base samples cannot be retired, the ring overflows.
    let n = CAPACITY as u64 + 8;
    for k in 0..n {
        p.push_base(&imu(k * 7 * MS, 0.0, [0.0; 2]));
    }
    assert_eq!(p.unpaired(), 8);
    // Camera samples running far ahead of a silent base stream overflow likewise.
    let mut q = DifferentialImu::new(2 * MS);
    for k in 0..n {
        q.push_camera(&imu(k * 7 * MS, 0.0, [0.0; 2]));
    }
    assert_eq!(q.unpaired(), 8);
    q.flush();
    assert_eq!(q.unpaired(), n);
}

#[test]
fn unread_pairs_are_overwritten_and_counted() {
    let mut p = DifferentialImu::new(2 * MS);
    let n = CAPACITY as u64 + 5;
    for k in 0..n + 1 {
        p.push_base(&imu(k * 7 * MS, 0.0, [0.0; 2]));
        p.push_camera(&imu(k * 7 * MS, 1.0, [0.0; 2]));
    }
    assert_eq!(p.dropped_pairs(), 5);
    // The oldest survivor is pair 5.
    assert_eq!(p.pop_pair(), Some((5 * 7 * MS, 1.0)));
}
