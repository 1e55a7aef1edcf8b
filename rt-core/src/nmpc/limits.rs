//! The control limits of one configuration, how each becomes QP rows, and the clamp that makes
//! every returned control satisfy them exactly.
//!
//! A variant is a set of limits (DESIGN §4): a zero limit fixes that control at 0 with an equality
//! row (never a zero-width box: its two slacks would have to reach 0 together, an avoidable IPM
//! degeneracy, nmpc-notes §3.5); a budget that only one free control can use is folded into that
//! control's box; a budget that no box combination can exceed is left out; a box that its budget
//! already implies (|v_x| ≤ v_tr follows from ‖(v_x, v_y)‖ ≤ v_tr) is left out. Each row left out
//! is one less in every interior-point iteration's factorisation.

/// Limits on u = [v_x, v_y, ω_r, ω_c] and how the QP encodes them; decided once per configuration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Configured |u_j| bounds (m/s, m/s, rad/s, rad/s).
    pub max: [f64; 4],
    /// Translational speed budget √(v_x² + v_y²) ≤ v_tr, m/s.
    pub v_tr: f64,
    /// Rotation budget |ω_r| + |ω_c| ≤ v_rot, rad/s.
    pub v_rot: f64,
    /// Control j is fixed at 0 (its limit is 0): one equality row per stage.
    pub fixed: [bool; 4],
    /// Half-width of each control's box |u_j| ≤ bound_j: its limit, tightened by its budget; 0 for
    /// fixed controls.
    pub bound: [f64; 4],
    /// Control j has its own pair of box rows (free, and its box not implied by a budget's rows).
    pub box_rows: [bool; 4],
    /// The speed budget needs its own second-order cone per stage (both v_x and v_y are free and
    /// the budget is below the box corner).
    pub speed_cone: bool,
    /// The rotation budget needs its own four rows ±ω_r ± ω_c ≤ v_rot per stage.
    pub rotation_rows: bool,
}

impl Limits {
    /// Limits from the configured maxima (all finite and ≥ 0, checked by the settings).
    pub fn new(max: [f64; 4], v_tr: f64, v_rot: f64) -> Self {
        let fixed = max.map(|m| m == 0.0);
        let mut bound = max;
        let speed_cone = !fixed[0] && !fixed[1] && v_tr < max[0].hypot(max[1]);
        let rotation_rows = !fixed[2] && !fixed[3] && v_rot < max[2] + max[3];
        // Either budget bounds each of its controls on its own, too: the box is never looser.
        for j in 0..2 {
            bound[j] = bound[j].min(v_tr);
        }
        for j in 2..4 {
            bound[j] = bound[j].min(v_rot);
        }
        for j in 0..4 {
            if fixed[j] {
                bound[j] = 0.0;
            }
        }
        let mut box_rows = fixed.map(|f| !f);
        for j in 0..4 {
            let (budget_rows, budget) = if j < 2 {
                (speed_cone, v_tr)
            } else {
                (rotation_rows, v_rot)
            };
            if budget_rows && bound[j] >= budget {
                box_rows[j] = false;
            }
        }
        Limits {
            max,
            v_tr,
            v_rot,
            fixed,
            bound,
            box_rows,
            speed_cone,
            rotation_rows,
        }
    }

    /// Number of fixed controls (equality rows per stage).
    pub fn n_fixed(&self) -> usize {
        self.fixed.iter().filter(|&&f| f).count()
    }

    /// Number of controls with box rows (two rows per stage each).
    pub fn n_boxed(&self) -> usize {
        self.box_rows.iter().filter(|&&b| b).count()
    }

    /// The nearest-by-scaling control that satisfies every limit: NaN → 0, fixed → 0, each box,
    /// then the speed and rotation budgets by scaling their pair down (which keeps the boxes).
    /// Interior-point iterates are only approximately feasible, so every control that leaves the
    /// NMPC goes through here.
    pub fn clamp(&self, u: [f64; 4]) -> [f64; 4] {
        let mut c = [0.0; 4];
        for j in 0..4 {
            let v = if u[j].is_nan() { 0.0 } else { u[j] };
            c[j] = v.clamp(-self.bound[j], self.bound[j]);
        }
        let speed = c[0].hypot(c[1]);
        if speed > self.v_tr {
            let s = if speed > 0.0 { self.v_tr / speed } else { 0.0 };
            c[0] *= s;
            c[1] *= s;
        }
        let rot = c[2].abs() + c[3].abs();
        if rot > self.v_rot {
            let s = if rot > 0.0 { self.v_rot / rot } else { 0.0 };
            c[2] *= s;
            c[3] *= s;
        }
        c
    }

    /// The largest amount by which `u` breaks a configured limit (0 when it satisfies all).
    pub fn violation(&self, u: [f64; 4]) -> f64 {
        let mut worst: f64 = 0.0;
        for j in 0..4 {
            worst = worst.max(u[j].abs() - self.max[j]);
        }
        worst = worst.max(u[0].hypot(u[1]) - self.v_tr);
        worst = worst.max(u[2].abs() + u[3].abs() - self.v_rot);
        if u.iter().any(|v| !v.is_finite()) {
            f64::INFINITY
        } else {
            worst.max(0.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_limits_fix_and_redundant_budgets_drop_out() {
        // A: camera locked; the rotation budget only bounds ω_r then.
        let a = Limits::new([1.0, 1.0, 1.0, 0.0], 1.0, 1.0);
        assert_eq!(a.fixed, [false, false, false, true]);
        assert!(a.speed_cone && !a.rotation_rows);
        assert_eq!(a.box_rows, [false, false, true, false]);
        // HH: the joint budget binds.
        let hh = Limits::new([1.0, 1.0, 1.0, 1.0], 1.0, 1.0);
        assert!(hh.rotation_rows && hh.speed_cone);
        // Every box is implied by a budget at these limits.
        assert_eq!(hh.box_rows, [false; 4]);
        let loose = Limits::new([0.5, 1.0, 1.0, 0.3], 0.8, 1.0);
        // v_x's box is tighter than its budget; v_y's and ω_r's are implied by theirs.
        assert_eq!(loose.box_rows, [true, false, false, true]);
        assert!(loose.rotation_rows && loose.speed_cone);
        // Y0: v_y fixed, the speed budget is just v_x's box.
        let y0 = Limits::new([1.0, 0.0, 1.0, 1.0], 0.8, 1.0);
        assert!(!y0.speed_cone && y0.bound[0] == 0.8 && y0.n_fixed() == 1);
    }

    #[test]
    fn clamp_satisfies_every_limit() {
        let l = Limits::new([1.0, 1.0, 1.0, 1.0], 1.0, 1.0);
        for u in [
            [3.0, -3.0, 2.0, 2.0],
            [0.9, 0.9, 0.9, -0.9],
            [f64::NAN, 0.5, f64::NAN, 0.2],
            [1.0 + 1e-9, 0.0, -1.0 - 1e-9, 0.0],
        ] {
            let c = l.clamp(u);
            assert!(l.violation(c) <= 1e-12, "{u:?} -> {c:?}");
        }
        assert_eq!(l.clamp([0.3, 0.2, 0.1, -0.4]), [0.3, 0.2, 0.1, -0.4]);
        let oc = Limits::new([1.0, 1.0, 0.0, 1.0], 1.0, 1.0);
        assert_eq!(oc.clamp([0.0, 0.0, 0.7, 0.2])[2], 0.0);
    }
}
