//! The direction bin of a vector, `round(atan2(dy, dx) / w) mod bins` with `w = 2π / bins`,
//! without the `atan2` except near a bin edge: the edges' [`pseudo_angle`]s are tabled once, and
//! a vector whose pseudo-angle is more than [`EDGE_TOL`] from every edge lies in the bin between
//! them. Its true bearing is then at least as far from the edge (the pseudo-angle's slope is at
//! most 1), far beyond the rounding of `atan2` and of the division, so the formula gives the same
//! bin; closer than that, the formula itself is used.

use std::f64::consts::TAU;

use super::occlusion::pseudo_angle;

/// How close to an edge (in pseudo-angle) the formula decides.
const EDGE_TOL: f64 = 1e-9;
/// Lookup slots per bin.
const SLOTS_PER_BIN: usize = 4;

#[derive(Debug, Clone)]
pub(crate) struct BearingBins {
    bins: usize,
    width: f64,
    /// Pseudo-angles of the edges `(k + ½)·w`, `k = 0 … bins − 1`, rising in (0, 4).
    edges: Vec<f64>,
    /// Per slot of the pseudo-angle range `[0, 4)`: how many edges lie below its start.
    below: Vec<usize>,
    slots_per_unit: f64,
}

impl BearingBins {
    pub(crate) fn new(bins: usize) -> Self {
        let width = TAU / bins as f64;
        let edges: Vec<f64> = (0..bins)
            .map(|k| {
                let a = (k as f64 + 0.5) * width;
                pseudo_angle(a.cos(), a.sin())
            })
            .collect();
        let slots = SLOTS_PER_BIN * bins;
        let slots_per_unit = slots as f64 / 4.0;
        let below = (0..slots)
            .map(|s| {
                let start = s as f64 / slots_per_unit;
                edges.partition_point(|&e| e < start)
            })
            .collect();
        Self {
            bins,
            width,
            edges,
            below,
            slots_per_unit,
        }
    }

    /// The formula, as the reference rounds bearings.
    pub(crate) fn exact(&self, dx: f64, dy: f64) -> usize {
        // round(θ/w) for θ in [−π, π] is in [−bins/2, bins/2]: one wrap at most.
        let bins = self.bins as i64;
        let bin = (dy.atan2(dx) / self.width).round() as i64;
        let bin = if bin < 0 { bin + bins } else { bin };
        (if bin >= bins { bin - bins } else { bin }) as usize
    }

    /// The bin of `(dx, dy)` ≠ 0, whose pseudo-angle is `q`.
    pub(crate) fn bin(&self, dx: f64, dy: f64, q: f64) -> usize {
        let slot = ((q * self.slots_per_unit) as usize).min(self.below.len() - 1);
        let mut j = self.below[slot];
        while j < self.bins && self.edges[j] < q {
            j += 1;
        }
        let lower = if j == 0 {
            self.edges[self.bins - 1] - 4.0
        } else {
            self.edges[j - 1]
        };
        let upper = if j == self.bins {
            self.edges[0] + 4.0
        } else {
            self.edges[j]
        };
        if q - lower <= EDGE_TOL || upper - q <= EDGE_TOL {
            return self.exact(dx, dy);
        }
        if j == self.bins { 0 } else { j }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_gives_the_formulas_bin_everywhere_and_on_the_edges() {
        for bins in [1, 2, 3, 7, 360, 361, 3600] {
            let t = BearingBins::new(bins);
            let check = |dx: f64, dy: f64| {
                let (q, want) = (pseudo_angle(dx, dy), t.exact(dx, dy));
                assert_eq!(t.bin(dx, dy, q), want, "bins {bins}: ({dx}, {dy})");
            };
            let n = 20_000;
            for k in 0..n {
                let a = TAU * k as f64 / n as f64;
                check(a.cos(), a.sin());
                check(3.7 * a.cos(), -0.2 * a.sin());
            }
            // On and next to every edge, and along the axes and diagonals.
            for k in 0..bins {
                let a = (k as f64 + 0.5) * t.width;
                for e in [-1e-12, 0.0, 1e-12, 1e-9, 1e-7] {
                    check((a + e).cos(), (a + e).sin());
                }
            }
            for (dx, dy) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (1.0, 1.0)] {
                check(dx, dy);
                check(-dx, -dy);
                check(dx, -0.0);
            }
        }
    }
}
