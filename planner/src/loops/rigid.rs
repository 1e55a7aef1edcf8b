//! Planar rigid fits: the 2-point SE(2) hypothesis and closed-form 2-D Procrustes.
//!
//! Both estimate `T` with `c ≈ T ⊕ q` (rotate q by θ, then translate), i.e. `T` is the query
//! camera's pose in the candidate camera's frame.

use crate::graph::Pose2;

/// `T ⊕ p` for a point.
pub fn apply(t: &Pose2, p: [f64; 2]) -> [f64; 2] {
    let (s, c) = t.theta.sin_cos();
    [t.x + c * p[0] - s * p[1], t.y + s * p[0] + c * p[1]]
}

/// Squared distance between `T ⊕ q` and `c`.
pub fn residual2(t: &Pose2, q: [f64; 2], c: [f64; 2]) -> f64 {
    let m = apply(t, q);
    let (dx, dy) = (m[0] - c[0], m[1] - c[1]);
    dx * dx + dy * dy
}

/// The least-squares rigid transform taking the `q` points onto the `c` points (2-D Procrustes /
/// Umeyama without scale): centre both sets, the rotation is the angle of
/// `Σ (q̃·c̃, q̃×c̃)`, the translation carries the rotated query centroid onto the candidate's.
///
/// `None` with fewer than two pairs or when the centred points carry no rotation information
/// (all pairs at one point).
pub fn procrustes(pairs: impl Iterator<Item = ([f64; 2], [f64; 2])> + Clone) -> Option<Pose2> {
    let mut n = 0usize;
    let (mut qx, mut qy, mut cx, mut cy) = (0.0, 0.0, 0.0, 0.0);
    for (q, c) in pairs.clone() {
        n += 1;
        qx += q[0];
        qy += q[1];
        cx += c[0];
        cy += c[1];
    }
    if n < 2 {
        return None;
    }
    let k = n as f64;
    let (qx, qy, cx, cy) = (qx / k, qy / k, cx / k, cy / k);
    let (mut dot, mut cross) = (0.0, 0.0);
    for (q, c) in pairs {
        let (ax, ay) = (q[0] - qx, q[1] - qy);
        let (bx, by) = (c[0] - cx, c[1] - cy);
        dot += ax * bx + ay * by;
        cross += ax * by - ay * bx;
    }
    // Scale-free degeneracy test: compare against the spread of the sets themselves.
    if dot.hypot(cross) <= f64::EPSILON * k || !(dot.is_finite() && cross.is_finite()) {
        return None;
    }
    let theta = cross.atan2(dot);
    let (s, co) = theta.sin_cos();
    let t = Pose2::new(cx - (co * qx - s * qy), cy - (s * qx + co * qy), theta);
    t.is_finite().then_some(t)
}

/// The exact rigid transform of a 2-point sample (Procrustes on two pairs).
pub fn from_two(q0: [f64; 2], q1: [f64; 2], c0: [f64; 2], c1: [f64; 2]) -> Option<Pose2> {
    procrustes([(q0, c0), (q1, c1)].into_iter())
}
