//! A sparse Cholesky factorisation on 3×3 blocks, for the pose graph's normal equations.
//!
//! Why hand-written: the Hessian of an SE(2) pose graph is block-sparse with one 3×3 block per
//! node and per edge. Keeping every operation on fixed-size `Matrix3`/`Vector3` keeps the results
//! bit-identical across machines (DESIGN §2: no runtime-dispatched dynamic kernels), and in node
//! order an odometry chain with a handful of closures factors with little fill-in, so no
//! reordering is needed for graphs of a few thousand nodes.
//!
//! Storage is the upper factor by block rows: row `k` holds its diagonal block first and then its
//! off-diagonal blocks `(k, j)`, `j > k`, sorted by `j`. The pattern (including fill) is computed
//! once by [`BlockCholesky::set_pattern`] and reused for every Gauss-Newton/LM iteration.

use nalgebra::{Matrix3, Vector3};

/// One block row: `(column, block)` pairs, the diagonal first, columns ascending.
type Row = Vec<(usize, Matrix3<f64>)>;

/// The factorisation's storage, reused between iterations and between optimisations.
#[derive(Debug, Default, Clone)]
pub struct BlockCholesky {
    rows: Vec<Row>,
    /// Lower Cholesky factor Lₖ of each diagonal pivot (Uₖₖ = Lₖᵀ).
    pivots: Vec<Matrix3<f64>>,
    rhs: Vec<Vector3<f64>>,
}

impl BlockCholesky {
    /// Sets the sparsity pattern for `n` block variables from the off-diagonal couplings `pairs`
    /// (each `(a, b)` with `a != b`, any order, duplicates allowed), adding the fill-in that
    /// elimination in natural order creates.
    pub fn set_pattern(&mut self, n: usize, pairs: impl Iterator<Item = (usize, usize)>) {
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (a, b) in pairs {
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
        for (row, c) in self.rows.iter_mut().zip(&cols) {
            row.clear();
            row.push((usize::MAX, Matrix3::zeros())); // the diagonal; its column is set below
            row.extend(c.iter().map(|&j| (j, Matrix3::zeros())));
        }
        for (k, row) in self.rows.iter_mut().enumerate() {
            row[0].0 = k;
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
        let b = self.block_mut(i, j);
        *b += m;
    }

    /// Adds `v` to the right-hand side of variable `i`.
    pub fn add_rhs(&mut self, i: usize, v: &Vector3<f64>) {
        self.rhs[i] += v;
    }

    /// The current diagonal block of variable `i` (before factorisation: the matrix's).
    pub fn diagonal(&self, i: usize) -> &Matrix3<f64> {
        &self.rows[i][0].1
    }

    /// Factorises in place and solves for the right-hand side, writing the solution into `out`.
    /// Returns the variable whose pivot is not positive definite, if any (the values are then
    /// garbage and must be rebuilt before another attempt).
    pub fn factor_and_solve(&mut self, out: &mut Vec<Vector3<f64>>) -> Result<(), usize> {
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
        // Backward: U x = y.
        out.clear();
        out.resize(n, Vector3::zeros());
        for k in (0..n).rev() {
            let mut acc = self.rhs[k];
            for &(j, ref ukj) in self.rows[k].iter().skip(1) {
                acc -= ukj * out[j];
            }
            out[k] = self.pivots[k]
                .transpose()
                .solve_upper_triangular(&acc)
                .ok_or(k)?;
        }
        Ok(())
    }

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
}
