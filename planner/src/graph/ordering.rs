//! Fill-reducing elimination orderings of the block variables, for [`super::block_cholesky`].
//!
//! Why an ordering at all: revisit closures couple node ids a lap or more apart, and eliminating
//! in node order then fills in most of the band between them (`examples/graph_revisit.rs`, 1200
//! keyframes closing to random earlier laps: 4 s per optimisation in node order, 10 ms in AMD
//! order).
//!
//! Why approximate minimum degree from the `amd` crate (SuiteSparse AMD translated to Rust, no
//! `unsafe`, no hashed collections, no threads): it is the standard fill-reducing ordering, it is
//! already in the tree through `clarabel`, and it is a pure function of the pattern, so the
//! order, and the poses, are the same on every run and machine (DESIGN §2). Measured on that
//! benchmark at 1200 nodes against the alternatives: an exact minimum degree written here (ties
//! to the lowest index) gave the same fill (15 724 factor blocks against AMD's 15 612) but took
//! 4 ms to order against AMD's 0.7 ms, as much as a numeric factorisation; reverse Cuthill–McKee
//! only narrows a band, and revisits make the band as wide as a lap: twice the fill (29 522
//! blocks) and twice the time.

/// How [`super::block_cholesky::BlockCholesky`] orders its block variables before factorising.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VariableOrdering {
    /// Approximate minimum degree on the block graph.
    #[default]
    ApproximateMinimumDegree,
    /// Variable index order, as the solver factored before orderings existed: for tests that
    /// compare the two, and for benchmarks.
    Natural,
}

impl VariableOrdering {
    /// The elimination order of `n` variables coupled by `pairs` (`(a, b)`, `a != b`, any order,
    /// duplicates allowed): `order[position] = variable`.
    pub fn order(self, n: usize, pairs: &[(usize, usize)]) -> Vec<usize> {
        match self {
            VariableOrdering::Natural => (0..n).collect(),
            VariableOrdering::ApproximateMinimumDegree => approximate_minimum_degree(n, pairs),
        }
    }
}

fn approximate_minimum_degree(n: usize, pairs: &[(usize, usize)]) -> Vec<usize> {
    // The symmetric pattern in compressed columns, sorted and without duplicates, so that AMD
    // sees the same input whatever order the edges came in. The diagonal is included although
    // AMD ignores it: amd 0.2.2 computes `nz - n` unsigned in a debug assertion, which overflows
    // (and panics in debug builds) for a pattern with fewer entries than columns.
    let mut columns: Vec<Vec<usize>> = (0..n).map(|j| vec![j]).collect();
    for &(a, b) in pairs {
        columns[a].push(b);
        columns[b].push(a);
    }
    let mut starts = Vec::with_capacity(n + 1);
    let mut rows = Vec::with_capacity(n + 2 * pairs.len());
    starts.push(0);
    for column in &mut columns {
        column.sort_unstable();
        column.dedup();
        rows.extend_from_slice(column);
        starts.push(rows.len());
    }
    match amd::order(n, &starts, &rows, &amd::Control::default()) {
        Ok((order, _inverse, _info)) => order,
        // Only an invalid pattern is refused, and the one built above is valid by construction;
        // natural order is still a correct (if slow) answer.
        Err(_) => (0..n).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const AMD: VariableOrdering = VariableOrdering::ApproximateMinimumDegree;

    fn is_permutation(order: &[usize], n: usize) -> bool {
        let mut seen = vec![false; n];
        order.len() == n
            && order
                .iter()
                .all(|&v| v < n && !std::mem::replace(&mut seen[v], true))
    }

    #[test]
    fn a_star_eliminates_its_hub_last() {
        let pairs: Vec<(usize, usize)> = (1..6).map(|k| (0, k)).collect();
        let order = AMD.order(6, &pairs);
        assert!(is_permutation(&order, 6), "{order:?}");
        // Once one leaf is left, hub and leaf are interchangeable; before that the hub must wait.
        assert!(order[..4].iter().all(|&v| v != 0), "{order:?}");
    }

    #[test]
    fn tiny_and_edgeless_patterns_are_ordered() {
        assert_eq!(AMD.order(0, &[]), Vec::<usize>::new());
        assert_eq!(AMD.order(1, &[]), vec![0]);
        assert!(is_permutation(&AMD.order(4, &[]), 4));
        assert!(is_permutation(&AMD.order(5, &[(3, 4)]), 5));
        assert_eq!(VariableOrdering::Natural.order(3, &[(0, 2)]), vec![0, 1, 2]);
    }

    #[test]
    fn the_order_depends_on_the_pattern_only() {
        let n = 300;
        let mut pairs: Vec<(usize, usize)> = (1..n).map(|k| (k - 1, k)).collect();
        pairs.extend(
            (0..n)
                .step_by(3)
                .map(|k| (k, (k * 31 + 5) % n))
                .filter(|(a, b)| a != b),
        );
        let order = AMD.order(n, &pairs);
        assert!(is_permutation(&order, n));
        // Reversed, flipped and duplicated edges describe the same pattern.
        let mut shuffled: Vec<(usize, usize)> = pairs.iter().rev().map(|&(a, b)| (b, a)).collect();
        shuffled.extend_from_slice(&pairs[..50]);
        assert_eq!(AMD.order(n, &shuffled), order);
    }
}
