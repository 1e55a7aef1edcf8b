//! The ICP's kd-tree against `kiddo` on real scans: build time, nearest-neighbour query time,
//! allocations, and whether the two find the same neighbour (ties included).
//!
//! The scans are the `scan` messages of a recording (`sim.mcap` of a run made with the scan topic
//! recorded, e.g. `swivel explore … --duration 30 --out DIR`), given as the first argument or in
//! `SWIVEL_KDTREE_SCANS`. Each consecutive pair is matched as the ICP matches it: a tree over the
//! older scan's points, and the nearest one within the ICP's correspondence distance for each
//! point of the newer scan. Prints a table and one JSON line (`"bench":"kdtree"`).
//!
//! `cargo bench -p planner --bench kdtree -- DIR/sim.mcap`

use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use kiddo::{ImmutableKdTree, SquaredEuclidean};
use planner::icp::kdtree::KdTree;
use planner::icp::{IcpSettings, ScanPoints};
use publishers::msg::scan::Scan;
use publishers::recorder::Recording;

type Point = [f64; 2];

/// Counts every allocation (and reallocation) the process makes.
struct Counting;

static ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
static ALLOCATED_BYTES: AtomicU64 = AtomicU64::new(0);

// SAFETY: every call is passed straight to the system allocator; the counters only add.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        ALLOCATED_BYTES.fetch_add(layout.size() as u64, Ordering::Relaxed);
        // SAFETY: the caller's contract is the system allocator's.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` with `layout`.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        ALLOCATED_BYTES.fetch_add(new_size as u64, Ordering::Relaxed);
        // SAFETY: as for `alloc` and `dealloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Allocations and bytes so far.
fn allocations() -> (u64, u64) {
    (
        ALLOCATIONS.load(Ordering::Relaxed),
        ALLOCATED_BYTES.load(Ordering::Relaxed),
    )
}

/// Times over the rounds: the build of every pair's tree, and per pair the mean time of one query.
#[derive(Default)]
struct Samples {
    build_ns: Vec<f64>,
    query_ns: Vec<f64>,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let k = ((sorted.len() - 1) as f64 * p).round() as usize;
    sorted[k]
}

fn summary(v: &mut [f64]) -> [f64; 3] {
    v.sort_by(f64::total_cmp);
    [0.5, 0.9, 0.99].map(|p| percentile(v, p))
}

fn main() {
    let path = std::env::args()
        .skip(1)
        .find(|a| !a.starts_with('-'))
        .or_else(|| std::env::var("SWIVEL_KDTREE_SCANS").ok());
    let Some(path) = path else {
        println!(
            "kdtree bench: no recording given; pass a sim.mcap with the scan topic (an argument \
             after `--`, or SWIVEL_KDTREE_SCANS)"
        );
        return;
    };
    let recording = Recording::open(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let scans: Vec<Vec<[f64; 2]>> = recording
        .messages
        .iter()
        .filter(|m| m.topic == publishers::topic::SCAN.name && m.payload.len() == size_of::<Scan>())
        .map(|m| {
            let scan = bytemuck::pod_read_unaligned::<Scan>(&m.payload);
            ScanPoints::from_scan(&scan).as_slice().to_vec()
        })
        .collect();
    assert!(scans.len() >= 2, "{path}: fewer than two scans");
    let max_d2 = IcpSettings::default().max_correspondence_distance.powi(2);
    let pairs: Vec<(&[Point], &[Point])> = scans
        .windows(2)
        .map(|w| (w[0].as_slice(), w[1].as_slice()))
        .collect();
    let queries: usize = pairs.iter().map(|p| p.1.len()).sum();
    let points = pairs.iter().map(|p| p.0.len()).sum::<usize>() as f64 / pairs.len() as f64;

    // Agreement, and ties: the same query answered by both trees.
    let (mut same, mut tie, mut different, mut ties_seen) = (0u64, 0u64, 0u64, 0u64);
    for &(reference, current) in &pairs {
        let ours = KdTree::build(reference);
        let theirs = ImmutableKdTree::<f64, 2>::new_from_slice(reference).unwrap();
        for &q in current {
            let a = ours.nearest(reference, q, max_d2);
            let r = theirs
                .query(&q)
                .nearest_one::<SquaredEuclidean<f64>>()
                .execute();
            let b = (r.distance < max_d2).then_some((r.item as usize, r.distance));
            let tied = a.is_some_and(|(i, d)| {
                reference
                    .iter()
                    .enumerate()
                    .any(|(j, p)| j != i && (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) == d)
            });
            ties_seen += u64::from(tied);
            match (a, b) {
                (x, y) if x == y => same += 1,
                (Some((_, d)), Some((_, e))) if d == e => tie += 1,
                _ => different += 1,
            }
        }
    }
    // Equidistant points in both orders: which one does each tree give?
    let square = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
    let mut reversed = square;
    reversed.reverse();
    let tie_pick = |pts: &[[f64; 2]]| {
        let ours = KdTree::build(pts)
            .nearest(pts, [0.0, 0.0], 4.0)
            .map(|x| x.0);
        let theirs = ImmutableKdTree::<f64, 2>::new_from_slice(pts)
            .unwrap()
            .query(&[0.0, 0.0])
            .nearest_one::<SquaredEuclidean<f64>>()
            .execute()
            .item;
        (ours, theirs)
    };
    let (square_ours, square_kiddo) = tie_pick(&square);
    let (reversed_ours, reversed_kiddo) = tie_pick(&reversed);

    // Allocations: one build and one pair's queries of each.
    let (reference, current) = pairs[pairs.len() / 2];
    let before = allocations();
    let ours = black_box(KdTree::build(reference));
    let after_build = allocations();
    for &q in current {
        black_box(ours.nearest(reference, q, max_d2));
    }
    let after_queries = allocations();
    let theirs = black_box(ImmutableKdTree::<f64, 2>::new_from_slice(reference).unwrap());
    let after_kiddo_build = allocations();
    for &q in current {
        black_box(
            theirs
                .query(&q)
                .nearest_one::<SquaredEuclidean<f64>>()
                .execute(),
        );
    }
    let after_kiddo_queries = allocations();
    let delta = |a: (u64, u64), b: (u64, u64)| (b.0 - a.0, b.1 - a.1);
    let ours_build_alloc = delta(before, after_build);
    let ours_query_alloc = delta(after_build, after_queries);
    let kiddo_build_alloc = delta(after_queries, after_kiddo_build);
    let kiddo_query_alloc = delta(after_kiddo_build, after_kiddo_queries);
    drop(theirs);

    // Timing: rounds alternate which tree goes first, so a slow spell of the shared machine falls
    // on both.
    let rounds = 10;
    let (mut ours_t, mut kiddo_t) = (Samples::default(), Samples::default());
    for round in 0..rounds {
        for &(reference, current) in &pairs {
            let run_ours = |s: &mut Samples| {
                let t0 = Instant::now();
                let tree = black_box(KdTree::build(black_box(reference)));
                let t1 = Instant::now();
                for &q in current {
                    black_box(tree.nearest(reference, black_box(q), max_d2));
                }
                let t2 = Instant::now();
                s.build_ns.push((t1 - t0).as_nanos() as f64);
                s.query_ns
                    .push((t2 - t1).as_nanos() as f64 / current.len().max(1) as f64);
            };
            let run_kiddo = |s: &mut Samples| {
                let t0 = Instant::now();
                let tree = black_box(
                    ImmutableKdTree::<f64, 2>::new_from_slice(black_box(reference)).unwrap(),
                );
                let t1 = Instant::now();
                for &q in current {
                    let r = tree
                        .query(black_box(&q))
                        .nearest_one::<SquaredEuclidean<f64>>()
                        .execute();
                    black_box((r.distance < max_d2).then_some(r.item));
                }
                let t2 = Instant::now();
                s.build_ns.push((t1 - t0).as_nanos() as f64);
                s.query_ns
                    .push((t2 - t1).as_nanos() as f64 / current.len().max(1) as f64);
            };
            if round % 2 == 0 {
                run_ours(&mut ours_t);
                run_kiddo(&mut kiddo_t);
            } else {
                run_kiddo(&mut kiddo_t);
                run_ours(&mut ours_t);
            }
        }
    }
    let ob = summary(&mut ours_t.build_ns);
    let oq = summary(&mut ours_t.query_ns);
    let kb = summary(&mut kiddo_t.build_ns);
    let kq = summary(&mut kiddo_t.query_ns);

    println!(
        "kdtree bench: {} scans, {} pairs, {points:.0} points per tree, {queries} queries per round, {rounds} rounds",
        scans.len(),
        pairs.len()
    );
    println!("                 build p50/p90/p99 (µs)      query p50/p90/p99 (ns)");
    for (name, b, q) in [("ours", ob, oq), ("kiddo", kb, kq)] {
        println!(
            "  {name:<6} {:>9.2} {:>9.2} {:>9.2}   {:>9.1} {:>9.1} {:>9.1}",
            b[0] / 1e3,
            b[1] / 1e3,
            b[2] / 1e3,
            q[0],
            q[1],
            q[2]
        );
    }
    println!(
        "  median ratio kiddo/ours: build {:.2}, query {:.2}",
        kb[0] / ob[0],
        kq[0] / oq[0]
    );
    println!(
        "  allocations (count, bytes): ours build {ours_build_alloc:?}, queries {ours_query_alloc:?}; kiddo build {kiddo_build_alloc:?}, queries {kiddo_query_alloc:?} (one tree, {} queries)",
        current.len()
    );
    println!(
        "  answers: {same} the same, {tie} a different point at the same distance, {different} different; queries with an equidistant other point: {ties_seen}"
    );
    println!(
        "  equidistant square: ours picks {square_ours:?} then {reversed_ours:?} (reversed), kiddo {square_kiddo} then {reversed_kiddo}"
    );
    println!(
        "{{\"bench\":\"kdtree\",\"scans\":{},\"points_per_tree\":{points:.1},\"ours\":{{\"build_ns\":{ob:?},\"query_ns\":{oq:?},\"build_allocations\":{},\"query_allocations\":{}}},\"kiddo\":{{\"build_ns\":{kb:?},\"query_ns\":{kq:?},\"build_allocations\":{},\"query_allocations\":{}}},\"same\":{same},\"tie_differs\":{tie},\"different\":{different}}}",
        scans.len(),
        ours_build_alloc.0,
        ours_query_alloc.0,
        kiddo_build_alloc.0,
        kiddo_query_alloc.0
    );
}
