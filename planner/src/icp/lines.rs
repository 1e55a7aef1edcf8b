//! Local line fits (anchor and unit normal) of the reference points, for point-to-line residuals.

/// Beams on each side of a point that may take part in its line fit.
const HALF_WINDOW: usize = 3;

/// The line through the neighbourhood of reference point `i`: its centroid and unit normal, or
/// `None` for a corner, clutter or an isolated point.
///
/// Neighbours are taken in beam order (wrapping around, as a full turn does) and kept only within
/// `radius` of the point, so the fit does not bridge an occlusion edge. The normal is the minor axis
/// of the scatter matrix; `max_spread` bounds minor over major eigenvalue, which rejects corners,
/// whose normal would be meaningless.
pub(crate) fn fit_line(
    points: &[[f64; 2]],
    i: usize,
    radius: f64,
    max_spread: f64,
) -> Option<([f64; 2], [f64; 2])> {
    let n = points.len();
    if n < 3 {
        return None;
    }
    let p = points[i];
    let r2 = radius * radius;
    let half = HALF_WINDOW.min((n - 1) / 2);
    let mut sel = [[0.0; 2]; 2 * HALF_WINDOW + 1];
    let mut m = 0;
    for k in 0..=2 * half {
        // Offsets −half..=half around i, in a fixed order.
        let j = (i + n - half + k) % n;
        let q = points[j];
        if (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) <= r2 {
            sel[m] = q;
            m += 1;
        }
    }
    if m < 3 {
        return None;
    }
    let inv = 1.0 / m as f64;
    let (mut cx, mut cy) = (0.0, 0.0);
    for q in &sel[..m] {
        cx += q[0];
        cy += q[1];
    }
    cx *= inv;
    cy *= inv;
    let (mut sxx, mut syy, mut sxy) = (0.0, 0.0, 0.0);
    for q in &sel[..m] {
        let (dx, dy) = (q[0] - cx, q[1] - cy);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    // Eigenvalues of [[sxx, sxy], [sxy, syy]] in closed form.
    let mean = 0.5 * (sxx + syy);
    let dev = (0.25 * (sxx - syy).powi(2) + sxy * sxy).sqrt();
    let (major, minor) = (mean + dev, mean - dev);
    if major.is_nan() || major <= 0.0 || minor > max_spread * major {
        return None;
    }
    let phi = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let (s, c) = phi.sin_cos();
    let mut normal = [-s, c];
    // Point the normal towards the sensor: the sign does not change the residual's square, but a
    // fixed convention keeps the Jacobian rows, and so the sums, identical between runs.
    if normal[0] * cx + normal[1] * cy > 0.0 {
        normal = [s, -c];
    }
    Some(([cx, cy], normal))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icp_lines_fit_a_wall_and_reject_a_corner() {
        // A wall y = 2 seen from the origin.
        let wall: Vec<[f64; 2]> = (0..9).map(|k| [-0.2 + 0.05 * k as f64, 2.0]).collect();
        let (anchor, n) = fit_line(&wall, 4, 0.3, 0.05).unwrap();
        assert!((anchor[1] - 2.0).abs() < 1e-12);
        assert!(n[0].abs() < 1e-12 && (n[1] + 1.0).abs() < 1e-12);
        // An L-shaped corner.
        let corner = [
            [1.0, 0.15],
            [1.0, 0.1],
            [1.0, 0.05],
            [1.0, 0.0],
            [0.95, 0.0],
            [0.9, 0.0],
            [0.85, 0.0],
        ];
        assert_eq!(fit_line(&corner, 3, 0.3, 0.05), None);
        // Neighbours beyond the radius do not count.
        let sparse = [[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]];
        assert_eq!(fit_line(&sparse, 1, 0.3, 0.05), None);
    }
}
