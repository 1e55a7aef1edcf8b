//! The camera's world-heading reference ψ*: the reference's blend of the planned waypoint heading and
//! the best feature heading (original-implementation.md §2.2, `computeBestHead` + `computeFinalYaw`).

use std::f64::consts::TAU;

use model::angle::{nearest_branch, wrap};
use model::config::nmpc::FeatureHeadingPick;

/// Weights of the blend ψ* = (φ_t·e^(−near·d) + φ_opt·e^(−far/d)) / (e^(−near·d) + e^(−far/d)):
/// far from the waypoint the feature heading dominates, close to it the planned heading does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingBlend {
    near: f64,
    far: f64,
}

/// Distances below this are treated as this, m: e^(−far/d) → 0 smoothly without dividing by zero.
const MIN_DISTANCE: f64 = 1e-9;

impl HeadingBlend {
    /// `near` in 1/m, `far` in m (config `heading_blend_near`, `heading_blend_far`; reference 6, 0.5).
    pub fn new(near: f64, far: f64) -> Self {
        Self { near, far }
    }

    /// φ_opt: the feature heading `pick` chooses for the current camera yaw, or `None` without
    /// headings. Ties keep the first.
    ///
    /// [`FeatureHeadingPick::Signed`] is the reference's `computeBestHead` (§2.2 step 1, a quirk
    /// listed in §8): it keeps the smallest signed difference h − ψ_c with both angles in
    /// [0, 2π), so of tied windows the lowest direction wins whatever the camera's yaw.
    /// [`FeatureHeadingPick::Nearest`] compares the wrapped absolute difference, which is what
    /// the reference's comment ("closest to the current camera yaw") says.
    pub fn best_feature_heading(
        headings: &[f64],
        camera_yaw: f64,
        pick: FeatureHeadingPick,
    ) -> Option<f64> {
        let camera = camera_yaw.rem_euclid(TAU);
        let mut best: Option<(f64, f64)> = None;
        for &h in headings {
            let diff = match pick {
                FeatureHeadingPick::Signed => h.rem_euclid(TAU) - camera,
                FeatureHeadingPick::Nearest => wrap(h - camera_yaw).abs(),
            };
            if best.is_none_or(|(_, d)| diff < d) {
                best = Some((h, diff));
            }
        }
        best.map(|(h, _)| h)
    }

    /// ψ* on the 2π branch nearest `camera_yaw`, from the target heading `phi_t` (the waypoint's),
    /// the feature heading `phi_opt` and the distance `d` to the waypoint that `phi_t` belongs to.
    pub fn reference(&self, phi_t: f64, phi_opt: f64, d: f64, camera_yaw: f64) -> f64 {
        // The reference turns the waypoint heading to the branch nearest the camera, then blends
        // φ_opt and φ_opt ∓ 2π and keeps the result nearest φ_t: that is the branch of φ_opt
        // nearest φ_t, since ψ* − φ_t is a positive multiple of φ_opt − φ_t.
        let phi_t = nearest_branch(phi_t, camera_yaw);
        let phi_opt = nearest_branch(phi_opt, phi_t);
        let d = if d.is_finite() {
            d.max(MIN_DISTANCE)
        } else {
            f64::MAX
        };
        let w_t = (-self.near * d).exp();
        let w_opt = (-self.far / d).exp();
        let sum = w_t + w_opt;
        if sum > 0.0 {
            (phi_t * w_t + phi_opt * w_opt) / sum
        } else {
            phi_t
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn blend() -> HeadingBlend {
        HeadingBlend::new(6.0, 0.5)
    }

    #[test]
    fn near_the_waypoint_the_planned_heading_wins_far_away_the_feature_heading() {
        let b = blend();
        let at = b.reference(1.0, -1.0, 0.0, 0.0);
        assert!((at - 1.0).abs() < 1e-12, "{at}");
        let far = b.reference(1.0, -1.0, 20.0, 0.0);
        assert!((far + 1.0).abs() < 0.03, "{far}");
        // The hand-computed blend at d = 0.3 m.
        let (wt, wo) = ((-6.0f64 * 0.3).exp(), (-0.5f64 / 0.3).exp());
        let want = (1.0 * wt - 1.0 * wo) / (wt + wo);
        assert!((b.reference(1.0, -1.0, 0.3, 0.0) - want).abs() < 1e-12);
    }

    #[test]
    fn the_blend_takes_the_short_way_across_pi() {
        // φ_t = 3.0 and φ_opt = −3.0 are 0.28 rad apart across ±π: the blend must stay near π.
        let psi = blend().reference(3.0, -3.0, 0.3, 3.0);
        assert!(psi > 3.0 && psi < 2.0 * PI - 3.0, "{psi}");
        // And it is returned on the camera's branch.
        let psi = blend().reference(0.5, 0.5, 1.0, 4.0 * PI);
        assert!((psi - (4.0 * PI + 0.5)).abs() < 1e-12, "{psi}");
    }

    #[test]
    fn nearest_pick_is_the_nearest_in_absolute_wrapped_angle() {
        let hs = [1.0, -0.2, 3.1];
        let pick = FeatureHeadingPick::Nearest;
        assert_eq!(
            HeadingBlend::best_feature_heading(&hs, 0.0, pick),
            Some(-0.2)
        );
        assert_eq!(
            HeadingBlend::best_feature_heading(&hs, -3.1, pick),
            Some(3.1)
        );
        assert_eq!(HeadingBlend::best_feature_heading(&[], 0.0, pick), None);
    }

    #[test]
    fn signed_pick_is_the_lowest_direction_in_zero_to_two_pi_as_the_reference() {
        // In [0, 2π): 1.0, 6.08 (= −0.2), 3.1. The lowest is 1.0, whatever the camera's yaw,
        // although −0.2 is nearer a camera at 0 and 3.1 nearer one at −3.1.
        let hs = [1.0, -0.2, 3.1];
        let pick = FeatureHeadingPick::Signed;
        assert_eq!(
            HeadingBlend::best_feature_heading(&hs, 0.0, pick),
            Some(1.0)
        );
        assert_eq!(
            HeadingBlend::best_feature_heading(&hs, -3.1, pick),
            Some(1.0)
        );
        assert_eq!(
            HeadingBlend::best_feature_heading(&hs, 2.0 * PI + 0.5, pick),
            Some(1.0)
        );
        assert_eq!(HeadingBlend::best_feature_heading(&[], 0.0, pick), None);
    }
}
