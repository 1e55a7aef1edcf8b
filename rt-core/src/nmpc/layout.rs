//! The sparse multiple-shooting QP's layout: decision-vector ordering, row blocks and cones, the
//! fixed CSC patterns of P and A with every structural zero stored, and the routines that write
//! one block's values into them.
//!
//! Decision vector (x₀ is the measurement, eliminated): z = [Δu₀, Δx₁, Δu₁, Δx₂, …, Δu_{N−1}, Δx_N],
//! n = 8N, Δ relative to the linearisation point. Rows, in this order (Clarabel's `Ax + s = b`):
//!
//! | block | rows | cone | meaning |
//! |---|---|---|---|
//! | dynamics | 4N | zero | Δx_{k+1} − A_k Δx_k − B_k Δu_k = Φ(x̄_k, ū_k) − x̄_{k+1} |
//! | fixed controls | N per zero limit | zero | Δu_j = −ū_j (that control is 0) |
//! | boxes | 2N per boxed control | nonnegative | ±Δu_j ≤ bound_j ∓ ū_j |
//! | rotation budget | 4N if needed | nonnegative | ±Δω_r ± Δω_c ≤ v_rot ∓ ω̄_r ∓ ω̄_c |
//! | obstacles | 10N, stages 1..=N | nonnegative | −∇d·Δp ≤ d(p̄) − min_dist; absent: 0·z ≤ 1 |
//! | speed budget | 3N if needed | N × SOC(3) | (v_tr, v̄_x + Δv_x, v̄_y + Δv_y) ∈ SOC |
//!
//! Clarabel keeps the symbolic factorisation from `new`, so the patterns never change: a value that
//! happens to be 0 (sin θ at θ = 0, an absent obstacle) is still stored (nmpc-notes §2.1). Only the
//! entries of A_k and B_k that the model can make nonzero are in the pattern ([`A_ENTRIES`],
//! [`B_ENTRIES`]: 15 of 32 per stage), which keeps the KKT factorisation small.

use clarabel::solver::SupportedConeT;

use super::dynamics::{A_ENTRIES, B_ENTRIES, NU, NX, Step};
use super::limits::Limits;
use super::settings::MAX_OBSTACLES;

/// Decision variables per stage (Δu_k then Δx_{k+1}).
const STAGE: usize = NU + NX;

/// Entries of one state block of P (upper triangle): (p_x,p_x), (p_x,p_y), (p_y,p_y), (θ,θ), (θ,ψ_c),
/// (ψ_c,ψ_c). Position couples with position (obstacles), θ with ψ_c (the γ term), nothing else.
pub const STATE_HESSIAN_ENTRIES: usize = 6;

/// Which logical value a stored nonzero holds; only used while building.
#[derive(Clone, Copy, Debug)]
enum Slot {
    Const(f64),
    /// Entry e of [`B_ENTRIES`] at stage k.
    NegB {
        k: usize,
        e: usize,
    },
    /// Entry e of [`A_ENTRIES`] at stage k.
    NegA {
        k: usize,
        e: usize,
    },
    Obstacle {
        k: usize,
        o: usize,
        c: usize,
    },
    ControlWeight {
        k: usize,
        j: usize,
    },
    StateWeight {
        k: usize,
        e: usize,
    },
}

/// One CSC pattern with the slot each nonzero belongs to.
struct Pattern {
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    slots: Vec<Slot>,
}

fn build_pattern(mut columns: Vec<Vec<(usize, Slot)>>) -> Pattern {
    let mut colptr = Vec::with_capacity(columns.len() + 1);
    let mut rowval = Vec::new();
    let mut slots = Vec::new();
    colptr.push(0);
    for column in &mut columns {
        column.sort_by_key(|&(row, _)| row);
        for w in column.windows(2) {
            assert!(w[0].0 < w[1].0, "duplicate row {} in a column", w[0].0);
        }
        for &(row, slot) in column.iter() {
            rowval.push(row);
            slots.push(slot);
        }
        colptr.push(rowval.len());
    }
    Pattern {
        colptr,
        rowval,
        slots,
    }
}

/// Sign pairs (σ_r, σ_c) of the four rotation-budget rows.
pub const ROTATION_SIGNS: [(f64, f64); 4] = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)];

/// The fixed structure of the QP for one horizon and one set of limits.
#[derive(Clone, Debug)]
pub struct Layout {
    horizon: usize,
    limits: Limits,
    n: usize,
    m: usize,
    fixed_rows_at: usize,
    box_rows_at: usize,
    rotation_rows_at: usize,
    obstacle_rows_at: usize,
    cone_rows_at: usize,
    /// For each control, its ordinal among the fixed (or the boxed) ones.
    ordinal: [usize; NU],
    n_fixed: usize,
    n_boxed: usize,
    cones: Vec<SupportedConeT<f64>>,
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    /// nz index of P's diagonal entry of each control, per stage.
    p_control: Vec<[usize; NU]>,
    /// nz indices of each state block of P, for x₁..x_N (index k − 1).
    p_state: Vec<[usize; STATE_HESSIAN_ENTRIES]>,
    /// nz index of −B_k at each of [`B_ENTRIES`], per stage k.
    a_neg_b: Vec<[usize; B_ENTRIES.len()]>,
    /// nz index of −A_k at each of [`A_ENTRIES`], per stage k ≥ 1; index 0 unused.
    a_neg_a: Vec<[usize; A_ENTRIES.len()]>,
    /// nz index of −∂d_o/∂p_c, for x₁..x_N (index k − 1).
    a_obstacle: Vec<[[usize; 2]; MAX_OBSTACLES]>,
    /// The ±1 entries, written once.
    a_constants: Vec<(usize, f64)>,
}

impl Layout {
    /// The layout of an N-stage QP under `limits`.
    pub fn new(horizon: usize, limits: &Limits) -> Self {
        let n_fixed = limits.n_fixed();
        let n_boxed = limits.n_boxed();
        let mut ordinal = [0; NU];
        let (mut nf, mut nb) = (0, 0);
        for j in 0..NU {
            if limits.fixed[j] {
                ordinal[j] = nf;
                nf += 1;
            } else if limits.box_rows[j] {
                ordinal[j] = nb;
                nb += 1;
            }
        }
        let fixed_rows_at = NX * horizon;
        let box_rows_at = fixed_rows_at + n_fixed * horizon;
        let rotation_rows_at = box_rows_at + 2 * n_boxed * horizon;
        let obstacle_rows_at =
            rotation_rows_at + if limits.rotation_rows { 4 * horizon } else { 0 };
        let cone_rows_at = obstacle_rows_at + MAX_OBSTACLES * horizon;
        let m = cone_rows_at + if limits.speed_cone { 3 * horizon } else { 0 };
        let n = STAGE * horizon;

        let mut cones = vec![
            SupportedConeT::ZeroConeT(box_rows_at),
            SupportedConeT::NonnegativeConeT(cone_rows_at - box_rows_at),
        ];
        if limits.speed_cone {
            cones.extend((0..horizon).map(|_| SupportedConeT::SecondOrderConeT(3)));
        }

        let mut layout = Layout {
            horizon,
            limits: *limits,
            n,
            m,
            fixed_rows_at,
            box_rows_at,
            rotation_rows_at,
            obstacle_rows_at,
            cone_rows_at,
            ordinal,
            n_fixed,
            n_boxed,
            cones,
            p_colptr: Vec::new(),
            p_rowval: Vec::new(),
            a_colptr: Vec::new(),
            a_rowval: Vec::new(),
            p_control: vec![[0; NU]; horizon],
            p_state: vec![[0; STATE_HESSIAN_ENTRIES]; horizon],
            a_neg_b: vec![[0; B_ENTRIES.len()]; horizon],
            a_neg_a: vec![[0; A_ENTRIES.len()]; horizon],
            a_obstacle: vec![[[0; 2]; MAX_OBSTACLES]; horizon],
            a_constants: Vec::new(),
        };
        layout.build_a();
        layout.build_p();
        layout
    }

    fn build_a(&mut self) {
        let n_stages = self.horizon;
        let mut columns = vec![Vec::new(); self.n];
        for k in 0..n_stages {
            for j in 0..NU {
                let col = &mut columns[self.u_col(k, j)];
                for (e, &(i, jj)) in B_ENTRIES.iter().enumerate() {
                    if jj == j {
                        col.push((self.dynamics_row(k, i), Slot::NegB { k, e }));
                    }
                }
                if self.limits.fixed[j] {
                    col.push((self.fixed_row(k, j), Slot::Const(1.0)));
                } else if self.limits.box_rows[j] {
                    let upper = self.box_row(k, j);
                    col.push((upper, Slot::Const(1.0)));
                    col.push((upper + 1, Slot::Const(-1.0)));
                }
                if self.limits.rotation_rows && j >= 2 {
                    for (r, &(sr, sc)) in ROTATION_SIGNS.iter().enumerate() {
                        let sign = if j == 2 { sr } else { sc };
                        col.push((self.rotation_row(k, r), Slot::Const(sign)));
                    }
                }
                if self.limits.speed_cone && j < 2 {
                    // s = b − A z must be the velocity itself: A = −1, b = v̄.
                    col.push((self.cone_row(k) + 1 + j, Slot::Const(-1.0)));
                }
            }
            let stage = k + 1;
            for i in 0..NX {
                let col = &mut columns[self.x_col(stage, i)];
                col.push((self.dynamics_row(k, i), Slot::Const(1.0)));
                if stage < n_stages {
                    for (e, &(r, ii)) in A_ENTRIES.iter().enumerate() {
                        if ii == i {
                            col.push((self.dynamics_row(stage, r), Slot::NegA { k: stage, e }));
                        }
                    }
                }
                if i < 2 {
                    for o in 0..MAX_OBSTACLES {
                        col.push((
                            self.obstacle_row(stage, o),
                            Slot::Obstacle { k: stage, o, c: i },
                        ));
                    }
                }
            }
        }
        let pattern = build_pattern(columns);
        for (nz, slot) in pattern.slots.iter().enumerate() {
            match *slot {
                Slot::Const(v) => self.a_constants.push((nz, v)),
                Slot::NegB { k, e } => self.a_neg_b[k][e] = nz,
                Slot::NegA { k, e } => self.a_neg_a[k][e] = nz,
                Slot::Obstacle { k, o, c } => self.a_obstacle[k - 1][o][c] = nz,
                Slot::ControlWeight { .. } | Slot::StateWeight { .. } => unreachable!(),
            }
        }
        self.a_colptr = pattern.colptr;
        self.a_rowval = pattern.rowval;
    }

    fn build_p(&mut self) {
        let mut columns = vec![Vec::new(); self.n];
        for k in 0..self.horizon {
            for j in 0..NU {
                let c = self.u_col(k, j);
                columns[c].push((c, Slot::ControlWeight { k, j }));
            }
            let stage = k + 1;
            let col = |i| self.x_col(stage, i);
            let w = |e| Slot::StateWeight { k: stage, e };
            columns[col(0)].push((col(0), w(0)));
            columns[col(1)].push((col(0), w(1)));
            columns[col(1)].push((col(1), w(2)));
            columns[col(2)].push((col(2), w(3)));
            columns[col(3)].push((col(2), w(4)));
            columns[col(3)].push((col(3), w(5)));
        }
        let pattern = build_pattern(columns);
        for (nz, slot) in pattern.slots.iter().enumerate() {
            match *slot {
                Slot::ControlWeight { k, j } => self.p_control[k][j] = nz,
                Slot::StateWeight { k, e } => self.p_state[k - 1][e] = nz,
                _ => unreachable!(),
            }
        }
        self.p_colptr = pattern.colptr;
        self.p_rowval = pattern.rowval;
    }

    /// Horizon N.
    pub fn horizon(&self) -> usize {
        self.horizon
    }
    /// The limits this layout encodes.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }
    /// Number of decision variables.
    pub fn n(&self) -> usize {
        self.n
    }
    /// Number of constraint rows.
    pub fn m(&self) -> usize {
        self.m
    }
    /// Rows of the zero cone (dynamics and fixed controls).
    pub fn n_equalities(&self) -> usize {
        self.box_rows_at
    }
    /// First row of the speed-budget cones (= m when there are none).
    pub fn cone_rows_at(&self) -> usize {
        self.cone_rows_at
    }
    /// The cones, in row order.
    pub fn cones(&self) -> &[SupportedConeT<f64>] {
        &self.cones
    }
    /// P's pattern (upper triangle): column pointers and row indices.
    pub fn p_pattern(&self) -> (&[usize], &[usize]) {
        (&self.p_colptr, &self.p_rowval)
    }
    /// A's pattern: column pointers and row indices.
    pub fn a_pattern(&self) -> (&[usize], &[usize]) {
        (&self.a_colptr, &self.a_rowval)
    }
    /// Stored nonzeros of P.
    pub fn p_nnz(&self) -> usize {
        self.p_rowval.len()
    }
    /// Stored nonzeros of A.
    pub fn a_nnz(&self) -> usize {
        self.a_rowval.len()
    }

    /// Column of Δu_k[j], k in 0..N.
    pub fn u_col(&self, k: usize, j: usize) -> usize {
        STAGE * k + j
    }
    /// Column of Δx_k[i], k in 1..=N.
    pub fn x_col(&self, k: usize, i: usize) -> usize {
        STAGE * (k - 1) + NU + i
    }
    /// Row of the dynamics equation defining x_{k+1}, component i.
    pub fn dynamics_row(&self, k: usize, i: usize) -> usize {
        NX * k + i
    }
    /// Row fixing control j (a fixed one) at stage k.
    pub fn fixed_row(&self, k: usize, j: usize) -> usize {
        self.fixed_rows_at + k * self.n_fixed + self.ordinal[j]
    }
    /// Upper box row of control j (one with box rows) at stage k; the lower row follows it.
    pub fn box_row(&self, k: usize, j: usize) -> usize {
        self.box_rows_at + 2 * (k * self.n_boxed + self.ordinal[j])
    }
    /// Rotation-budget row r (signs [`ROTATION_SIGNS`]\[r\]) at stage k.
    pub fn rotation_row(&self, k: usize, r: usize) -> usize {
        self.rotation_rows_at + 4 * k + r
    }
    /// Row of obstacle o's distance constraint at state x_k, k in 1..=N.
    pub fn obstacle_row(&self, k: usize, o: usize) -> usize {
        self.obstacle_rows_at + MAX_OBSTACLES * (k - 1) + o
    }
    /// First row (the budget) of stage k's speed cone; v_x and v_y follow.
    pub fn cone_row(&self, k: usize) -> usize {
        self.cone_rows_at + 3 * k
    }

    /// Writes the ±1 entries of A; every other A entry is rewritten on each fill.
    pub fn write_constants(&self, a: &mut [f64]) {
        for &(nz, v) in &self.a_constants {
            a[nz] = v;
        }
    }

    /// Writes −B_k and, for k ≥ 1, −A_k into A's values (their structurally nonzero entries).
    pub fn write_dynamics(&self, a: &mut [f64], k: usize, step: &Step) {
        for (e, &(i, j)) in B_ENTRIES.iter().enumerate() {
            a[self.a_neg_b[k][e]] = -step.b[(i, j)];
        }
        if k >= 1 {
            for (e, &(r, i)) in A_ENTRIES.iter().enumerate() {
                a[self.a_neg_a[k][e]] = -step.a[(r, i)];
            }
        }
    }

    /// Writes obstacle o's row at x_k (k in 1..=N): −∂d/∂p (zeros for an absent obstacle).
    pub fn write_obstacle_row(&self, a: &mut [f64], k: usize, o: usize, grad: [f64; 2]) {
        let nz = self.a_obstacle[k - 1][o];
        a[nz[0]] = -grad[0];
        a[nz[1]] = -grad[1];
    }

    /// Writes the diagonal P entries of the controls at stage k.
    pub fn write_control_hessian(&self, p: &mut [f64], k: usize, w: &[f64; NU]) {
        for j in 0..NU {
            p[self.p_control[k][j]] = w[j];
        }
    }

    /// Writes the state block of P at x_k (k in 1..=N), in [`STATE_HESSIAN_ENTRIES`] order.
    pub fn write_state_hessian(&self, p: &mut [f64], k: usize, h: &[f64; STATE_HESSIAN_ENTRIES]) {
        for (e, &v) in h.iter().enumerate() {
            p[self.p_state[k - 1][e]] = v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_csc(colptr: &[usize], rowval: &[usize], m: usize, upper: bool) {
        for c in 0..colptr.len() - 1 {
            let rows = &rowval[colptr[c]..colptr[c + 1]];
            assert!(rows.windows(2).all(|w| w[0] < w[1]), "column {c} unsorted");
            assert!(rows.iter().all(|&r| r < m));
            if upper {
                assert!(
                    rows.iter().all(|&r| r <= c),
                    "column {c} below the diagonal"
                );
            }
        }
    }

    #[test]
    fn patterns_are_valid_csc_of_the_expected_size() {
        for (max, v_tr, v_rot) in [
            ([1.0, 1.0, 1.0, 1.0], 1.0, 1.0),
            ([1.0, 1.0, 1.0, 0.0], 1.0, 1.0),
            ([1.0, 0.0, 1.0, 1.0], 1.0, 1.0),
            ([1.0, 1.0, 0.0, 1.0], 1.0, 1.0),
        ] {
            let limits = Limits::new(max, v_tr, v_rot);
            let l = Layout::new(20, &limits);
            let (pc, pr) = l.p_pattern();
            check_csc(pc, pr, l.n(), true);
            let (ac, ar) = l.a_pattern();
            check_csc(ac, ar, l.m(), false);
            assert_eq!(l.n(), 160);
            let nf = limits.n_fixed();
            let expected_m = 80
                + 20 * nf
                + 40 * limits.n_boxed()
                + if limits.rotation_rows { 80 } else { 0 }
                + 200
                + if limits.speed_cone { 60 } else { 0 };
            assert_eq!(l.m(), expected_m, "{max:?}");
            let cone_rows: usize = l
                .cones()
                .iter()
                .map(|c| match c {
                    SupportedConeT::ZeroConeT(n) | SupportedConeT::NonnegativeConeT(n) => *n,
                    SupportedConeT::SecondOrderConeT(n) => *n,
                    _ => unreachable!(),
                })
                .sum();
            assert_eq!(cone_rows, l.m());
            // Every P and A value is owned by exactly one slot.
            assert_eq!(l.p_nnz(), 20 * (4 + 6));
            let mut seen = vec![0u8; l.a_nnz()];
            for &(nz, _) in &l.a_constants {
                seen[nz] += 1;
            }
            for k in 0..20 {
                l.a_neg_b[k].iter().for_each(|&nz| seen[nz] += 1);
                if k >= 1 {
                    l.a_neg_a[k].iter().for_each(|&nz| seen[nz] += 1);
                }
                l.a_obstacle[k]
                    .iter()
                    .flatten()
                    .for_each(|&nz| seen[nz] += 1);
            }
            assert!(seen.iter().all(|&s| s == 1));
        }
    }
}
