//! Which older keyframes a new one tries proximity closures against: near it in space at the
//! current optimised poses, and neither too near nor too far in the graph (RTAB-Map's
//! `RGBD/ProximityBySpace` with `RGBD/LocalRadius` and `RGBD/ProximityMaxGraphDepth`, reference
//! §2.3).
//!
//! Graph depth is the number of edges on the shortest path, closures included, as RTAB-Map counts
//! it: after a visual closure the nodes around the matched place are a few hops away, which is
//! what lets proximity refine a loop that appearance closed. Too near (fewer than the minimum
//! hops) means odometry already links them; too far means the drift between them may exceed what
//! a scan match from the graph's prior can correct.

use std::collections::VecDeque;

use crate::graph::Pose2;

/// Undirected adjacency of the graph's nodes, in the order edges were added.
#[derive(Debug, Clone, Default)]
pub struct Adjacency {
    neighbours: Vec<Vec<u32>>,
    /// Scratch of the breadth-first search: hops from the start, `u32::MAX` = not reached.
    hops: Vec<u32>,
    queue: VecDeque<u32>,
}

impl Adjacency {
    /// Makes room for node `id` (nodes are added in id order).
    pub fn add_node(&mut self, id: u32) {
        let n = id as usize + 1;
        if self.neighbours.len() < n {
            self.neighbours.resize_with(n, Vec::new);
        }
    }

    pub fn add_edge(&mut self, a: u32, b: u32) {
        self.add_node(a.max(b));
        self.neighbours[a as usize].push(b);
        self.neighbours[b as usize].push(a);
    }

    /// Whether an edge joins `a` and `b`.
    pub fn linked(&self, a: u32, b: u32) -> bool {
        self.neighbours
            .get(a as usize)
            .is_some_and(|n| n.contains(&b))
    }

    /// Hops from `start` to every node within `max_hops` (`u32::MAX` beyond), by id. Neighbours
    /// are visited in insertion order, but hop counts do not depend on that order.
    pub fn hops_from(&mut self, start: u32, max_hops: u32) -> &[u32] {
        self.hops.clear();
        self.hops.resize(self.neighbours.len(), u32::MAX);
        self.queue.clear();
        if let Some(h) = self.hops.get_mut(start as usize) {
            *h = 0;
            self.queue.push_back(start);
        }
        while let Some(n) = self.queue.pop_front() {
            let h = self.hops[n as usize];
            if h >= max_hops {
                continue;
            }
            for &m in &self.neighbours[n as usize] {
                if self.hops[m as usize] == u32::MAX {
                    self.hops[m as usize] = h + 1;
                    self.queue.push_back(m);
                }
            }
        }
        &self.hops
    }
}

/// The window of a proximity search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProximityWindow {
    /// m, between positions.
    pub radius: f64,
    pub min_hops: u32,
    pub max_hops: u32,
}

/// Nodes within the window around node `current` (at `poses[current]`), nearest first, ties to
/// the lower id, with their distances.
pub fn proximity_candidates(
    poses: &[Pose2],
    adjacency: &mut Adjacency,
    current: u32,
    window: &ProximityWindow,
) -> Vec<(u32, f64)> {
    let Some(here) = poses.get(current as usize) else {
        return Vec::new();
    };
    let hops = adjacency.hops_from(current, window.max_hops);
    let mut out: Vec<(u32, f64)> = poses
        .iter()
        .enumerate()
        .filter_map(|(id, p)| {
            let h = hops.get(id).copied().unwrap_or(u32::MAX);
            let d = p.distance(here);
            (h >= window.min_hops && h <= window.max_hops && d <= window.radius)
                .then_some((id as u32, d))
        })
        .collect();
    out.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A chain 0–1–…–9 with a closure 9–2: node 3 is 2 hops from 9 through the closure, not 6.
    #[test]
    fn hops_count_closures_and_the_window_filters_by_hops_and_radius() {
        let mut adj = Adjacency::default();
        for i in 1..10 {
            adj.add_edge(i - 1, i);
        }
        adj.add_edge(2, 9);
        let hops = adj.hops_from(9, 50).to_vec();
        assert_eq!(hops, [3, 2, 1, 2, 3, 4, 3, 2, 1, 0]);
        let poses: Vec<Pose2> = (0..10)
            .map(|i| Pose2::new(0.1 * i as f64, 0.0, 0.0))
            .collect();
        let window = ProximityWindow {
            radius: 0.55,
            min_hops: 3,
            max_hops: 3,
        };
        // 3 hops: nodes 0, 4 and 6; within 0.55 m of node 9 (x = 0.9): only 4 (0.5 m) and 6.
        let got = proximity_candidates(&poses, &mut adj, 9, &window);
        let ids: Vec<u32> = got.iter().map(|c| c.0).collect();
        assert_eq!(ids, [6, 4]);
        assert!(adj.linked(9, 2) && adj.linked(2, 9) && !adj.linked(9, 3));
    }
}
