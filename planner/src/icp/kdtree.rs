//! A fixed-capacity 2-D kd-tree for the nearest reference point of each current point.
//!
//! An implicit balanced tree: a permutation of the point indices in which every range `[lo, hi)`
//! has its splitting node at the middle, the smaller keys before it and the larger after. No
//! allocation, and the order is total (ties broken by index), so the tree and every answer are
//! the same on every run and machine.
//!
//! # Why not `kiddo`
//! Measured against `kiddo` 6.3 (`ImmutableKdTree<f64, 2>`, `nearest_one`, default features
//! off) by `benches/kdtree.rs` on the 300 scans of a 30 s `small_house` run (360 points per
//! tree, every pair of consecutive scans matched as the ICP matches them; a 2-core shared VM,
//! medians of 10 rounds, two runs within 2 %): `kiddo` is faster, building in 6.7 µs against
//! 17.2 µs and answering a query in 77 ns against 132 ns. A scan match builds one tree and asks
//! a few thousand queries, so that is about 0.4 ms of the planner's time per match. We keep ours
//! all the same, because it is the ICP's two other requirements that `kiddo` does not meet:
//! - **No allocation.** Every `kiddo` build allocated (8 allocations, 10 kB per 360-point
//!   tree); ours allocates nothing, as the whole ICP must not (DESIGN §2).
//! - **The same neighbour on a tie.** Over 107,640 queries the two agreed on all but one, where
//!   `kiddo` returned a different point at exactly the same distance: its tie order is an
//!   implementation detail, ours is the lowest index by contract. A different neighbour is a
//!   different line residual, so the ICP's output, and with it `control.mcap` and the replay
//!   check, would no longer be bit-identical to what the runs so far recorded.

use super::points::MAX_POINTS;

/// Nearest-neighbour index over up to [`MAX_POINTS`] points.
#[derive(Debug, Clone)]
pub struct KdTree {
    /// Point indices in tree order.
    perm: [u16; MAX_POINTS],
    /// Splitting axis (0 = x, 1 = y) of the node at each tree position.
    axis: [u8; MAX_POINTS],
    len: usize,
}

impl KdTree {
    /// A tree over `points` (at most [`MAX_POINTS`]; any beyond are ignored).
    pub fn build(points: &[[f64; 2]]) -> Self {
        let len = points.len().min(MAX_POINTS);
        let mut tree = Self {
            perm: [0; MAX_POINTS],
            axis: [0; MAX_POINTS],
            len,
        };
        for (i, slot) in tree.perm[..len].iter_mut().enumerate() {
            *slot = i as u16;
        }
        tree.build_range(points, 0, len);
        tree
    }

    fn build_range(&mut self, points: &[[f64; 2]], lo: usize, hi: usize) {
        if hi <= lo {
            return;
        }
        let mid = lo + (hi - lo) / 2;
        // Split along the wider extent: a room scan is far from square, and the wider axis keeps
        // the cells compact so the search prunes more.
        let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for &i in &self.perm[lo..hi] {
            let p = points[i as usize];
            for d in 0..2 {
                min[d] = min[d].min(p[d]);
                max[d] = max[d].max(p[d]);
            }
        }
        let axis = usize::from(max[1] - min[1] > max[0] - min[0]);
        self.perm[lo..hi].select_nth_unstable_by(mid - lo, |&a, &b| {
            points[a as usize][axis]
                .total_cmp(&points[b as usize][axis])
                .then(a.cmp(&b))
        });
        self.axis[mid] = axis as u8;
        self.build_range(points, lo, mid);
        self.build_range(points, mid + 1, hi);
    }

    /// Index and squared distance of the point nearest to `q` among those closer than
    /// `sqrt(max_d2)`; the lowest index wins a tie. `points` must be the slice the tree was built on.
    pub fn nearest(&self, points: &[[f64; 2]], q: [f64; 2], max_d2: f64) -> Option<(usize, f64)> {
        let mut best = None;
        let mut best_d2 = max_d2;
        self.search(points, q, 0, self.len, &mut best, &mut best_d2);
        best.map(|i| (i, best_d2))
    }

    fn search(
        &self,
        points: &[[f64; 2]],
        q: [f64; 2],
        lo: usize,
        hi: usize,
        best: &mut Option<usize>,
        best_d2: &mut f64,
    ) {
        if hi <= lo {
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let i = self.perm[mid] as usize;
        let p = points[i];
        let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
        if d2 < *best_d2 || (d2 == *best_d2 && best.is_some_and(|b| i < b)) {
            *best = Some(i);
            *best_d2 = d2;
        }
        let axis = self.axis[mid] as usize;
        let diff = q[axis] - p[axis];
        let (near, far) = if diff < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.search(points, q, near.0, near.1, best, best_d2);
        if diff * diff <= *best_d2 {
            self.search(points, q, far.0, far.1, best, best_d2);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icp_kdtree_matches_brute_force() {
        // A deterministic scatter (golden-angle spiral) with duplicates.
        let mut pts = Vec::new();
        for i in 0..300 {
            let a = i as f64 * 2.399_963;
            let r = (i as f64).sqrt() * 0.3;
            pts.push([r * a.cos(), r * a.sin()]);
        }
        pts.push(pts[10]);
        let tree = KdTree::build(&pts);
        for j in 0..200 {
            let q = [(j as f64 * 0.37).sin() * 5.0, (j as f64 * 0.53).cos() * 5.0];
            let brute = pts
                .iter()
                .enumerate()
                .map(|(i, p)| (i, (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)))
                .filter(|&(_, d2)| d2 < 1.0)
                .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
            assert_eq!(tree.nearest(&pts, q, 1.0), brute, "query {q:?}");
        }
    }
}
