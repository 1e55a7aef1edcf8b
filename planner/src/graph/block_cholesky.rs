//! A sparse Cholesky factorisation on 3×3 blocks, for the pose graph's normal equations.
//!
//! Why hand-written: the Hessian of an SE(2) pose graph is block-sparse with one 3×3 block per
//! node and per edge. Keeping every operation on fixed-size `Matrix3`/`Vector3` keeps the results
//! bit-identical across machines (DESIGN §2: no runtime-dispatched dynamic kernels).
//!
//! The variables are factored in a fill-reducing order ([`VariableOrdering`], approximate
//! minimum degree by default) chosen by [`BlockCholesky::set_pattern`]: revisit closures span
//! node ids far apart, and in node order their fill-in grows with the square of the graph. The
//! permutation stays inside: callers address blocks, right-hand sides and solutions by their own
//! variable indices.
//!
//! Storage is the upper factor by block rows in elimination order: row `k` (the variable at
//! position `k`) holds its diagonal block first and then its off-diagonal blocks `(k, j)`, `j > k`,
//! sorted by `j`. The pattern (including fill) and the ordering are computed once by
//! [`BlockCholesky::set_pattern`] and reused for every Gauss-Newton/LM iteration.

use nalgebra::{Matrix3, Vector3};

use super::ordering::VariableOrdering;

/// One block row: `(column, block)` pairs, the diagonal first, columns ascending (positions).
type Row = Vec<(usize, Matrix3<f64>)>;

/// The factorisation's storage, reused between iterations and between optimisations.
#[derive(Debug, Default, Clone)]
pub struct BlockCholesky {
    ordering: VariableOrdering,
    /// `variable_at[position]`: the elimination order.
    variable_at: Vec<usize>,
    /// `position_of[variable]`: its inverse.
    position_of: Vec<usize>,
    rows: Vec<Row>,
    /// Lower Cholesky factor Lₖ of each diagonal pivot (Uₖₖ = Lₖᵀ), by position.
    pivots: Vec<Matrix3<f64>>,
    /// By position.
    rhs: Vec<Vector3<f64>>,
}

impl BlockCholesky {
    /// An empty solver that will order its variables by `ordering`.
    pub fn with_ordering(ordering: VariableOrdering) -> Self {
        BlockCholesky {
            ordering,
            ..BlockCholesky::default()
        }
    }

    /// The ordering the next [`Self::set_pattern`] uses.
    pub fn ordering(&self) -> VariableOrdering {
        self.ordering
    }

    /// Chooses the ordering; it takes effect at the next [`Self::set_pattern`].
    pub fn set_ordering(&mut self, ordering: VariableOrdering) {
        self.ordering = ordering;
    }

    /// Sets the sparsity pattern for `n` block variables from the off-diagonal couplings `pairs`
    /// (each `(a, b)` with `a != b`, any order, duplicates allowed): chooses the elimination
    /// order and adds the fill-in that elimination in that order creates.
    pub fn set_pattern(&mut self, n: usize, pairs: impl Iterator<Item = (usize, usize)>) {
        let pairs: Vec<(usize, usize)> = pairs.collect();
        self.variable_at = self.ordering.order(n, &pairs);
        self.position_of.clear();
        self.position_of.resize(n, 0);
        for (k, &v) in self.variable_at.iter().enumerate() {
            self.position_of[v] = k;
        }
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (a, b) in pairs {
            let (a, b) = (self.position_of[a], self.position_of[b]);
            let (lo, hi) = if a < b { (a, b) } else { (b, a) };
            cols[lo].push(hi);
        }
        // Symbolic elimination: row k's structure (minus its first entry, the elimination-tree
        // parent) is inherited by the parent row. Rows are sorted before use, so the result does
        // not depend on the order edges were given in.
        for k in 0..n {
            cols[k].sort_unstable();
            cols[k].dedup();
            if let Some((&parent, rest)) = cols[k].split_first() {
                let inherited = rest.to_vec();
                cols[parent].extend(inherited);
            }
        }
        self.rows.resize_with(n, Vec::new);
        self.rows.truncate(n);
        for (k, (row, c)) in self.rows.iter_mut().zip(&cols).enumerate() {
            row.clear();
            row.push((k, Matrix3::zeros())); // the diagonal
            row.extend(c.iter().map(|&j| (j, Matrix3::zeros())));
        }
        self.pivots.clear();
        self.pivots.resize(n, Matrix3::zeros());
        self.rhs.clear();
        self.rhs.resize(n, Vector3::zeros());
    }

    /// Number of block variables of the current pattern.
    pub fn variables(&self) -> usize {
        self.rows.len()
    }

    /// Off-diagonal blocks of the factor, fill-in included: what the ordering keeps small.
    pub fn factor_blocks(&self) -> usize {
        self.rows.iter().map(|r| r.len() - 1).sum()
    }

    /// Zeroes the matrix and right-hand side, keeping the pattern.
    pub fn clear_values(&mut self) {
        for row in &mut self.rows {
            for (_, b) in row.iter_mut() {
                *b = Matrix3::zeros();
            }
        }
        for r in &mut self.rhs {
            *r = Vector3::zeros();
        }
    }

    /// Adds `m` to the block `(i, j)` of the symmetric matrix, `i <= j` (the upper triangle);
    /// `(i, j)` must be in the pattern.
    pub fn add_block(&mut self, i: usize, j: usize, m: &Matrix3<f64>) {
        let (pi, pj) = (self.position_of[i], self.position_of[j]);
        // Block (j, i) of the symmetric matrix is (i, j)ᵀ: store in the upper triangle of the
        // permuted matrix.
        if pi <= pj {
            *self.block_mut(pi, pj) += m;
        } else {
            *self.block_mut(pj, pi) += m.transpose();
        }
    }

    /// Adds `v` to the right-hand side of variable `i`.
    pub fn add_rhs(&mut self, i: usize, v: &Vector3<f64>) {
        self.rhs[self.position_of[i]] += v;
    }

    /// The current diagonal block of variable `i` (before factorisation: the matrix's).
    pub fn diagonal(&self, i: usize) -> &Matrix3<f64> {
        &self.rows[self.position_of[i]][0].1
    }

    /// Factorises in place and solves for the right-hand side, writing the solution into `out`
    /// (indexed by variable). Returns the variable whose pivot is not positive definite, if any
    /// (the values are then garbage and must be rebuilt before another attempt).
    pub fn factor_and_solve(&mut self, out: &mut Vec<Vector3<f64>>) -> Result<(), usize> {
        self.factor_and_solve_by_position(out)
            .map_err(|k| self.variable_at[k])
    }

    /// [`Self::factor_and_solve`], the failing pivot given by its position.
    fn factor_and_solve_by_position(&mut self, out: &mut Vec<Vector3<f64>>) -> Result<(), usize> {
        let n = self.rows.len();
        for k in 0..n {
            let l = self.rows[k][0].1.cholesky().ok_or(k)?.l();
            let l_inv = l.try_inverse().ok_or(k)?;
            self.pivots[k] = l;
            // Uₖⱼ = Lₖ⁻¹ Aₖⱼ for the row's off-diagonal blocks.
            for e in self.rows[k].iter_mut().skip(1) {
                e.1 = l_inv * e.1;
            }
            // Schur complement update of the rows below: A_ij -= Uₖᵢᵀ Uₖⱼ for i <= j in row k.
            let row = std::mem::take(&mut self.rows[k]);
            for (a, &(i, ref uki)) in row.iter().enumerate().skip(1) {
                let uki_t = uki.transpose();
                for &(j, ref ukj) in &row[a..] {
                    let upd = uki_t * ukj;
                    *self.block_mut(i, j) -= upd;
                }
            }
            self.rows[k] = row;
        }
        // Forward: Uᵀ y = b.
        for k in 0..n {
            let y = self.pivots[k]
                .solve_lower_triangular(&self.rhs[k])
                .ok_or(k)?;
            self.rhs[k] = y;
            for &(j, ref ukj) in self.rows[k].iter().skip(1) {
                let d = ukj.transpose() * y;
                self.rhs[j] -= d;
            }
        }
        // Backward: U x = y, each position's solution written straight to its variable.
        out.clear();
        out.resize(n, Vector3::zeros());
        for k in (0..n).rev() {
            let mut acc = self.rhs[k];
            for &(j, ref ukj) in self.rows[k].iter().skip(1) {
                acc -= ukj * out[self.variable_at[j]];
            }
            out[self.variable_at[k]] = self.pivots[k]
                .transpose()
                .solve_upper_triangular(&acc)
                .ok_or(k)?;
        }
        Ok(())
    }

    /// The stored block at positions `(i, j)`, `i <= j`.
    fn block_mut(&mut self, i: usize, j: usize) -> &mut Matrix3<f64> {
        let row = &mut self.rows[i];
        if j == i {
            return &mut row[0].1;
        }
        // Pattern invariant: (i, j) exists; callers only address blocks set_pattern created.
        let at = row[1..]
            .binary_search_by_key(&j, |e| e.0)
            .map(|p| p + 1)
            .unwrap_or_else(|_| unreachable!("block ({i}, {j}) outside the pattern"));
        &mut row[at].1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4-variable cycle (the fill case) against a dense solve of the same system.
    #[test]
    fn solves_a_cycle_like_a_dense_solver() {
        let pairs = [(0usize, 1usize), (1, 2), (2, 3), (3, 0)];
        let mut bc = BlockCholesky::default();
        bc.set_pattern(4, pairs.iter().copied());
        let mut dense = nalgebra::DMatrix::<f64>::zeros(12, 12);
        let mut b = nalgebra::DVector::<f64>::zeros(12);
        for (n, &(a, c)) in pairs.iter().enumerate() {
            let off = Matrix3::from_fn(|r, k| 0.1 * (r as f64 + 1.0) - 0.05 * (k + n) as f64);
            let (lo, hi) = (a.min(c), a.max(c));
            bc.add_block(lo, hi, &off);
            dense.view_mut((3 * lo, 3 * hi), (3, 3)).copy_from(&off);
            dense
                .view_mut((3 * hi, 3 * lo), (3, 3))
                .copy_from(&off.transpose());
        }
        for i in 0..4 {
            let d = Matrix3::from_diagonal(&Vector3::new(4.0, 5.0, 6.0 + i as f64));
            bc.add_block(i, i, &d);
            dense.view_mut((3 * i, 3 * i), (3, 3)).copy_from(&d);
            let v = Vector3::new(1.0, -2.0, 0.5 * i as f64);
            bc.add_rhs(i, &v);
            b.rows_mut(3 * i, 3).copy_from(&v);
        }
        let want = dense.lu().solve(&b).unwrap();
        let mut got = Vec::new();
        bc.factor_and_solve(&mut got).unwrap();
        for i in 0..4 {
            for r in 0..3 {
                assert!((got[i][r] - want[3 * i + r]).abs() < 1e-12);
            }
        }
    }

    /// A random sparse system in both orders against a dense solve: the permutation, including
    /// the transposed storage of blocks whose variables swap sides, is invisible to the caller.
    #[test]
    fn a_permuted_factorisation_solves_like_a_dense_solver() {
        let n = 14;
        // A chain plus long couplings, given in a jumbled order with a duplicate.
        let mut pairs: Vec<(usize, usize)> = (1..n).map(|k| (k, k - 1)).collect();
        pairs.extend([(0, 13), (2, 9), (11, 4), (7, 1), (12, 3), (2, 9)]);
        let mut seed = 0x9e37_79b9_u64;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let offdiag: Vec<Matrix3<f64>> = pairs
            .iter()
            .map(|_| Matrix3::from_fn(|_, _| next()))
            .collect();
        let rhs: Vec<Vector3<f64>> = (0..n).map(|_| Vector3::from_fn(|_, _| next())).collect();
        let mut dense = nalgebra::DMatrix::<f64>::zeros(3 * n, 3 * n);
        let mut b = nalgebra::DVector::<f64>::zeros(3 * n);
        let mut solutions = Vec::new();
        for ordering in [
            VariableOrdering::ApproximateMinimumDegree,
            VariableOrdering::Natural,
        ] {
            let mut bc = BlockCholesky::with_ordering(ordering);
            bc.set_pattern(n, pairs.iter().copied());
            dense.fill(0.0);
            for (&(p, q), m) in pairs.iter().zip(&offdiag) {
                // Callers give the upper triangle: block (lo, hi) of the symmetric matrix.
                let (lo, hi, m) = if p < q {
                    (p, q, *m)
                } else {
                    (q, p, m.transpose())
                };
                bc.add_block(lo, hi, &m);
                let mut v = dense.view_mut((3 * lo, 3 * hi), (3, 3));
                v += m;
                let mut v = dense.view_mut((3 * hi, 3 * lo), (3, 3));
                v += m.transpose();
            }
            for (i, r) in rhs.iter().enumerate() {
                // Diagonally dominant: positive definite.
                let d = Matrix3::from_diagonal(&Vector3::new(8.0, 9.0, 10.0 + i as f64));
                bc.add_block(i, i, &d);
                let mut v = dense.view_mut((3 * i, 3 * i), (3, 3));
                v += d;
                bc.add_rhs(i, r);
                b.rows_mut(3 * i, 3).copy_from(r);
            }
            let want = dense.clone().lu().solve(&b).unwrap();
            let mut got = Vec::new();
            bc.factor_and_solve(&mut got).unwrap();
            for i in 0..n {
                for r in 0..3 {
                    assert!((got[i][r] - want[3 * i + r]).abs() < 1e-12, "{ordering:?}");
                }
            }
            solutions.push(got);
        }
        // The test is only worth something if the order really is a permutation.
        let amd = VariableOrdering::ApproximateMinimumDegree.order(n, &pairs);
        assert_ne!(amd, VariableOrdering::Natural.order(n, &pairs));
        for (a, b) in solutions[0].iter().zip(&solutions[1]) {
            assert!((a - b).amax() < 1e-12);
        }
    }
}
