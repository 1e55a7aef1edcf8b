//! The keyframe heading error: zero for a trajectory that is a rigid motion of the truth, the
//! offset for keyframes turned against their positions, wrapped across ±180°.

use eval::{TumPose, ate, heading_error};

fn yaw_pose(t: f64, x: f64, y: f64, yaw: f64) -> TumPose {
    let h = 0.5 * yaw;
    TumPose {
        t,
        p: [x, y, 0.0],
        q: [0.0, 0.0, h.sin(), h.cos()],
    }
}

/// A lap of a 4 × 3 m ellipse, heading along the path, 0.1 s apart.
fn truth() -> Vec<TumPose> {
    (0..200)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 200.0;
            yaw_pose(k as f64 * 0.1, 4.0 * a.cos(), 3.0 * a.sin(), a + 2.9)
        })
        .collect()
}

/// `truth` moved rigidly by (`rot`, `dx`, `dy`), each yaw then offset by `offset(k)`.
fn moved(
    truth: &[TumPose],
    rot: f64,
    dx: f64,
    dy: f64,
    offset: impl Fn(usize) -> f64,
) -> Vec<TumPose> {
    truth
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let (s, c) = rot.sin_cos();
            let yaw = 2.0 * p.q[2].atan2(p.q[3]);
            yaw_pose(
                p.t,
                c * p.p[0] - s * p.p[1] + dx,
                s * p.p[0] + c * p.p[1] + dy,
                yaw + rot + offset(k),
            )
        })
        .collect()
}

#[test]
fn a_rigidly_moved_trajectory_has_no_heading_error() {
    let truth = truth();
    let est = moved(&truth, 0.7, 3.0, -2.0, |_| 0.0);
    let fit = ate(&truth, &est, 0.01).unwrap();
    let h = heading_error(&truth, &est, 0.01, &fit).unwrap();
    assert_eq!(h.matched, 200);
    assert!(h.rmse_deg < 1e-9 && h.max_deg < 1e-9, "{h:?}");
}

#[test]
fn keyframes_turned_against_their_positions_show_the_turn() {
    let truth = truth();
    // Positions exact up to a rigid motion; the heading drifts linearly to 30° at the end.
    let est = moved(&truth, -2.0, 1.0, 1.0, |k| {
        (30.0f64 * k as f64 / 199.0).to_radians()
    });
    let fit = ate(&truth, &est, 0.01).unwrap();
    assert!(fit.rmse < 1e-9, "positions fit exactly: {}", fit.rmse);
    let h = heading_error(&truth, &est, 0.01, &fit).unwrap();
    // RMSE of a ramp 0..30°: 30/√3 (for 200 samples, within 0.1°).
    assert!((h.rmse_deg - 30.0 / 3f64.sqrt()).abs() < 0.1, "{h:?}");
    assert!(
        (h.max_deg - 30.0).abs() < 1e-9 && (h.final_deg - 30.0).abs() < 1e-9,
        "{h:?}"
    );
}

#[test]
fn heading_error_wraps_across_half_a_turn() {
    let truth = truth();
    // −179° and +179° are 2° apart, not 358°.
    let est = moved(&truth, 0.0, 0.0, 0.0, |k| {
        if k % 2 == 0 {
            1.0f64.to_radians()
        } else {
            -1.0f64.to_radians()
        }
    });
    let fit = ate(&truth, &est, 0.01).unwrap();
    let h = heading_error(&truth, &est, 0.01, &fit).unwrap();
    assert!(
        (h.rmse_deg - 1.0).abs() < 1e-9 && (h.max_deg - 1.0).abs() < 1e-9,
        "{h:?}"
    );
}
