//! The safety layer between the NMPC and the motors (DESIGN §4): scales or stops the translational
//! command when the robot's disc, swept along the commanded velocity over its stopping distance,
//! meets an obstacle point; and the command-smoothness counters of the commands that go out.
//!
//! The reference has no such layer (`original-implementation.md` §2.2: the ACADO solution's first
//! control goes straight to the wheels): its only protection was the NMPC's soft obstacle
//! residuals and `min_dist` path constraint, which a solve cut by its budget, a plan solved
//! against an older obstacle list, or an obstacle the linearisation misses can violate. This layer is a last,
//! solver-independent check on every tick's command. It is deterministic (no clock, fixed
//! iteration order over the obstacle list) and allocation-free.
//!
//! # The check
//! The command's translation (vx, vy) is rotated to the odometry frame by the estimated θ: v. The
//! stopping distance at speed c is `s(c) = c·latency + c²/(2·deceleration)` and takes
//! `t(c) = latency + c/deceleration`. An obstacle point at q with velocity w (from the `obstacles`
//! message, odometry frame) is *met* when the segment its position relative to the robot sweeps
//! over the stop, from `d = q − p` to `d + w·t(|v|) − v̂·s(|v|)`, comes nearer than
//! `R = footprint_radius + margin` (the disc swept along v and the point predicted along w; the
//! relative path of a decelerating robot and a constant-velocity point is approximated by that
//! straight segment), widened sideways by `s(|v|)·sin δ` for the cone below. The actual direction
//! of motion may differ from the commanded one by up to δ (`direction_uncertainty`: the wheels'
//! lag while the command turns, slip, the yaw estimate's error), so the closing speed counted for
//! a point at angle φ from the command is the cone's fastest, `|v|·cos(max(0, φ − δ))`: a robot
//! sliding fast along a wall a few cm away is slowed, where with δ = 0 it counts as not
//! approaching at all. For a met point the robot's closing speed `c_r` is limited to the
//! largest `c` that still stops before the gap `g = |d| − R` closes, with the point's own closing
//! speed `c_o = max(0, −w·d̂)` eating the gap meanwhile:
//! `c·latency + c²/(2a) + c_o·(latency + c/a) ≤ g`. The translation is scaled by
//! `min(1, c_max / c_r)` over all met points: a uniform scale keeps the direction, so limiting one
//! point never raises the closing speed on another. A point the robot moves away from or along
//! (`c_r ≤ 0`) limits nothing, so motion away from a near point (even one inside the disc) is
//! allowed; a point inside the disc (or whose approach alone closes the gap within the latency)
//! gives `c_max = 0` and stops any motion towards it. Rotations (ω_r, ω_c) are never limited: the
//! disc is rotation-invariant.
//!
//! # Smoothness
//! Over the commands u = [vx, vy, ω_r, ω_c] the node sends (after this layer, one per tick, the
//! first compared with rest, u = 0), with `range_j = 2·limit_j` (`v_x_max`, `v_y_max`,
//! `v_yaw_rob_max`, `v_yaw_cam_max`): the *variation* is `Σ_ticks Σ_j |Δu_j| / range_j`
//! (dimensionless; divided by the path length in the metrics), and a tick is a *reversal tick*
//! when for some control j this tick's Δu_j and the previous tick's Δu_j have opposite signs and
//! each `|Δu_j| > 0.1·range_j` (a chatter: a jump one way and straight back).

use model::config::Config;
use publishers::msg::plan::Obstacle;

/// Below this closing speed, m/s, a command is treated as not moving towards a point (so that
/// rounding in the rotation to the world frame cannot count as an intervention).
const CLOSING_EPS: f64 = 1e-9;

/// Share of a control's range a Δu must exceed to take part in a reversal.
const REVERSAL_SHARE: f64 = 0.1;

/// The safety check's parameters (from `rt.safety` and `robot.footprint_radius`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SafetySettings {
    pub enabled: bool,
    /// Disc radius R: footprint radius + margin, m.
    pub radius: f64,
    /// Deceleration the stopping distance assumes, m/s².
    pub deceleration: f64,
    /// Time from the command to the start of braking, s.
    pub latency: f64,
    /// Largest angle between the commanded and the actual direction of motion, rad.
    pub direction_uncertainty: f64,
}

impl SafetySettings {
    pub fn from_config(config: &Config) -> Self {
        let s = &config.rt.safety;
        Self {
            enabled: s.enabled,
            radius: config.robot.footprint_radius + s.margin,
            deceleration: s.deceleration,
            latency: s.latency,
            direction_uncertainty: s.direction_uncertainty,
        }
    }

    /// Stopping distance from speed `c`, m.
    pub fn stopping_distance(&self, c: f64) -> f64 {
        c * self.latency + c * c / (2.0 * self.deceleration)
    }

    /// Stopping time from speed `c`, s.
    pub fn stopping_time(&self, c: f64) -> f64 {
        self.latency + c / self.deceleration
    }

    /// The largest closing speed that stops within `gap` while the point closes at `c_o` ≥ 0.
    pub fn max_closing_speed(&self, gap: f64, c_o: f64) -> f64 {
        let (a, tau) = (self.deceleration, self.latency);
        // c²/(2a) + c·(τ + c_o/a) + (c_o·τ − g) ≤ 0, the positive root.
        let rest = gap - c_o * tau;
        if rest <= 0.0 {
            return 0.0;
        }
        let b = tau + c_o / a;
        a * ((b * b + 2.0 * rest / a).sqrt() - b)
    }
}

/// What the check did to a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Intervention {
    None,
    /// The translation was scaled down, not to zero.
    Scaled,
    /// The translation was stopped.
    Stopped,
}

/// Limits the body command `u` = [vx, vy, ω_r, ω_c] of a robot at `pose` (x, y, θ) against
/// `obstacles`; returns what it did. Only vx and vy change.
pub fn limit(
    settings: &SafetySettings,
    pose: [f64; 3],
    u: &mut [f64; 4],
    obstacles: &[Obstacle],
) -> Intervention {
    if !settings.enabled {
        return Intervention::None;
    }
    let (s, c) = pose[2].sin_cos();
    let v = [c * u[0] - s * u[1], s * u[0] + c * u[1]];
    let speed = v[0].hypot(v[1]);
    if speed <= CLOSING_EPS {
        return Intervention::None;
    }
    let dir = [v[0] / speed, v[1] / speed];
    let reach = settings.stopping_distance(speed);
    let horizon = settings.stopping_time(speed);
    let r = settings.radius;
    let delta = settings.direction_uncertainty;
    // The cone of directions the robot may actually take spreads this far sideways at the end of
    // the stop.
    let spread = reach * delta.min(std::f64::consts::FRAC_PI_2).sin();
    let mut scale: f64 = 1.0;
    for o in obstacles {
        let d = [o.position[0] - pose[0], o.position[1] - pose[1]];
        let rho = d[0].hypot(d[1]);
        if rho <= CLOSING_EPS {
            continue;
        }
        let n = [d[0] / rho, d[1] / rho];
        // The fastest approach of any direction within `delta` of the commanded one:
        // speed·cos(max(0, φ − δ)), φ the angle between the command and the point.
        let phi = (dir[0] * n[0] + dir[1] * n[1]).clamp(-1.0, 1.0).acos();
        // Past a right angle the cosine is ≤ 0: no direction in the cone approaches the point.
        let closing = speed * (phi - delta).max(0.0).cos();
        if closing <= CLOSING_EPS {
            continue;
        }
        let end = [
            d[0] + o.velocity[0] * horizon - dir[0] * reach,
            d[1] + o.velocity[1] * horizon - dir[1] * reach,
        ];
        if segment_distance(d, end) >= r + spread {
            continue;
        }
        let c_o = (-(o.velocity[0] * n[0] + o.velocity[1] * n[1])).max(0.0);
        let allowed = settings.max_closing_speed(rho - r, c_o);
        scale = scale.min(allowed / closing);
    }
    if scale >= 1.0 {
        return Intervention::None;
    }
    u[0] *= scale;
    u[1] *= scale;
    if scale <= 0.0 {
        // Exactly zero, never −0.0 from a negative component.
        u[0] = 0.0;
        u[1] = 0.0;
        Intervention::Stopped
    } else {
        Intervention::Scaled
    }
}

/// Distance from the origin to the segment from `a` to `b`.
fn segment_distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (-(a[0] * ab[0] + a[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a[0] + t * ab[0]).hypot(a[1] + t * ab[1])
}

/// The name of the file the executives write [`Totals`] to at the end of a run (the evaluation
/// reads it into `metrics.json`).
pub const CONTROL_COUNTERS_JSON: &str = "control_counters.json";

/// The safety layer's interventions and the smoothness counters, as `diagnostics`,
/// `latency.json` and `control_counters.json` report them.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Totals {
    /// Ticks on which the translation was scaled down, not to zero.
    pub safety_scaled: u64,
    /// Ticks on which it was stopped.
    pub safety_stopped: u64,
    /// Commands counted.
    pub command_ticks: u64,
    /// Reversal ticks.
    pub command_reversals: u64,
    /// Σ|Δu|/range over ticks and controls.
    pub command_variation: f64,
    /// Encoder steps dropped as outliers (wheels and camera joint; `estimation::wheel_odometry`).
    pub encoder_outliers: u64,
}

/// The command-smoothness counters (see the module doc), cumulative since the node started.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Smoothness {
    /// 2 × each control's limit.
    range: [f64; 4],
    previous_u: [f64; 4],
    previous_du: [f64; 4],
    /// Σ_ticks Σ_j |Δu_j| / range_j.
    pub variation: f64,
    /// Ticks with a reversal.
    pub reversal_ticks: u64,
    /// Commands counted.
    pub ticks: u64,
}

impl Smoothness {
    /// Counters for controls limited to ±`limits` (vx, vy, ω_r, ω_c).
    pub fn new(limits: [f64; 4]) -> Self {
        Self {
            range: limits.map(|l| 2.0 * l),
            previous_u: [0.0; 4],
            previous_du: [0.0; 4],
            variation: 0.0,
            reversal_ticks: 0,
            ticks: 0,
        }
    }

    /// Counters for the NMPC's limits in `config`.
    pub fn from_config(config: &Config) -> Self {
        let n = &config.nmpc;
        Self::new([n.v_x_max, n.v_y_max, n.v_yaw_rob_max, n.v_yaw_cam_max])
    }

    /// Counts the command `u` sent this tick.
    pub fn push(&mut self, u: [f64; 4]) {
        let mut reversed = false;
        let controls = u.iter().zip(&self.previous_u).zip(&self.range);
        for (((&now, &before), &range), prev) in controls.zip(&mut self.previous_du) {
            let du = now - before;
            if range > 0.0 {
                self.variation += du.abs() / range;
            }
            let big = REVERSAL_SHARE * range;
            if du.abs() > big && prev.abs() > big && (du > 0.0) != (*prev > 0.0) {
                reversed = true;
            }
            *prev = du;
        }
        self.previous_u = u;
        self.ticks += 1;
        self.reversal_ticks += u64::from(reversed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings() -> SafetySettings {
        SafetySettings {
            enabled: true,
            radius: 0.24,
            deceleration: 2.0,
            latency: 0.03,
            direction_uncertainty: 0.0,
        }
    }

    fn point(x: f64, y: f64) -> Obstacle {
        moving(x, y, 0.0, 0.0)
    }

    fn moving(x: f64, y: f64, vx: f64, vy: f64) -> Obstacle {
        Obstacle {
            position: [x, y],
            velocity: [vx, vy],
            tracked: 0,
            reserved: 0,
        }
    }

    #[test]
    fn a_point_ahead_within_the_stopping_distance_scales_the_speed() {
        let s = settings();
        // 1 m/s stops in 0.03 + 0.25 = 0.28 m; the gap to a point 0.4 m ahead is 0.16 m.
        let mut u = [1.0, 0.0, 0.3, -0.2];
        assert_eq!(
            limit(&s, [0.0, 0.0, 0.0], &mut u, &[point(0.4, 0.0)]),
            Intervention::Scaled
        );
        let allowed = s.max_closing_speed(0.16, 0.0);
        assert!((u[0] - allowed).abs() < 1e-12, "{u:?} vs {allowed}");
        assert!(u[0] > 0.0 && u[0] < 1.0);
        // The scaled speed stops exactly at the gap; rotations untouched.
        assert!((s.stopping_distance(u[0]) - 0.16).abs() < 1e-12);
        assert_eq!([u[1], u[2], u[3]], [0.0, 0.3, -0.2]);
        // The same in a rotated frame: body +x is world +y at θ = π/2.
        let mut u = [1.0, 0.0, 0.0, 0.0];
        let pose = [1.0, 2.0, std::f64::consts::FRAC_PI_2];
        assert_eq!(
            limit(&s, pose, &mut u, &[point(1.0, 2.4)]),
            Intervention::Scaled
        );
        assert!((u[0] - allowed).abs() < 1e-9);
    }

    #[test]
    fn a_point_beyond_the_stopping_distance_behind_or_beside_does_not() {
        let s = settings();
        let pose = [0.0, 0.0, 0.0];
        for p in [
            point(0.6, 0.0),   // ahead, beyond 0.28 m + R
            point(-0.3, 0.0),  // behind, near
            point(0.0, 0.3),   // beside, near
            point(0.2, 0.26),  // ahead-beside, outside the swept disc
            point(-0.1, -0.2), // behind-beside, inside the disc
        ] {
            let mut u = [1.0, 0.0, 0.5, 0.5];
            assert_eq!(limit(&s, pose, &mut u, &[p]), Intervention::None, "{p:?}");
            assert_eq!(u, [1.0, 0.0, 0.5, 0.5]);
        }
        // A point ahead-beside inside the swept disc is met.
        let mut u = [1.0, 0.0, 0.0, 0.0];
        assert_eq!(
            limit(&s, pose, &mut u, &[point(0.3, 0.2)]),
            Intervention::Scaled
        );
    }

    #[test]
    fn sliding_along_a_near_wall_is_slowed_by_the_direction_cone() {
        let cone = SafetySettings {
            direction_uncertainty: 0.17,
            ..settings()
        };
        let pose = [0.0, 0.0, 0.0];
        // A wall point abeam, 5 mm outside the disc; the robot slides along at 0.9 m/s.
        let wall = [point(0.0, 0.245)];
        let mut u = [0.9, 0.0, 0.0, 0.0];
        assert_eq!(limit(&settings(), pose, &mut u, &wall), Intervention::None);
        assert_eq!(
            limit(&cone, pose, &mut u, &wall),
            Intervention::Scaled,
            "{u:?}"
        );
        // The counted approach, |v|·sin δ, is the largest that stops within the 5 mm gap.
        let allowed = cone.max_closing_speed(0.005, 0.0);
        assert!((u[0] * 0.17f64.sin() - allowed).abs() < 1e-12, "{u:?}");
        // Inside the disc, sliding along stops; moving away beyond the cone is free.
        let inside = [point(0.0, 0.235)];
        let mut u = [0.9, 0.0, 0.0, 0.0];
        assert_eq!(limit(&cone, pose, &mut u, &inside), Intervention::Stopped);
        let mut u = [0.5, -0.9, 0.0, 0.0];
        assert_eq!(limit(&cone, pose, &mut u, &inside), Intervention::None);
        // 5 cm outside the disc it leaves the slide alone.
        let mut u = [0.9, 0.0, 0.0, 0.0];
        assert_eq!(
            limit(&cone, pose, &mut u, &[point(0.0, 0.29)]),
            Intervention::None
        );
    }

    #[test]
    fn moving_away_from_a_near_point_is_allowed_moving_towards_it_stops() {
        let s = settings();
        let pose = [0.0, 0.0, 0.0];
        // Inside the disc, 0.2 m ahead.
        let near = [point(0.2, 0.0)];
        let mut away = [-0.8, 0.3, 0.0, 0.0];
        assert_eq!(limit(&s, pose, &mut away, &near), Intervention::None);
        assert_eq!(away, [-0.8, 0.3, 0.0, 0.0]);
        let mut along = [0.0, 0.5, 0.0, 0.0];
        assert_eq!(limit(&s, pose, &mut along, &near), Intervention::None);
        let mut towards = [0.3, 0.3, 1.0, 0.0];
        assert_eq!(limit(&s, pose, &mut towards, &near), Intervention::Stopped);
        assert_eq!(towards, [0.0, 0.0, 1.0, 0.0]);
    }

    #[test]
    fn a_moving_point_approaching_is_seen() {
        let s = settings();
        let pose = [0.0, 0.0, 0.0];
        // 0.6 m ahead is clear of a static point at 0.5 m/s (stop 0.078 m)...
        let mut u = [0.5, 0.0, 0.0, 0.0];
        assert_eq!(
            limit(&s, pose, &mut u, &[point(0.6, 0.0)]),
            Intervention::None
        );
        // ... not of one coming at 1.5 m/s.
        let mut u = [0.5, 0.0, 0.0, 0.0];
        assert_eq!(
            limit(&s, pose, &mut u, &[moving(0.6, 0.0, -1.5, 0.0)]),
            Intervention::Scaled
        );
        assert!(u[0] < 0.5);
        // One moving away is not.
        let mut u = [0.5, 0.0, 0.0, 0.0];
        assert_eq!(
            limit(&s, pose, &mut u, &[moving(0.35, 0.0, 1.0, 0.0)]),
            Intervention::None
        );
    }

    #[test]
    fn disabled_or_several_points_take_the_strictest() {
        let mut s = settings();
        let pts = [point(0.5, 0.0), point(0.35, 0.05), point(-0.3, 0.0)];
        let mut u = [1.0, 0.0, 0.0, 0.0];
        assert_eq!(limit(&s, [0.0; 3], &mut u, &pts), Intervention::Scaled);
        let mut one = [1.0, 0.0, 0.0, 0.0];
        limit(&s, [0.0; 3], &mut one, &pts[1..2]);
        assert_eq!(u, one);
        s.enabled = false;
        let mut u = [1.0, 0.0, 0.0, 0.0];
        assert_eq!(limit(&s, [0.0; 3], &mut u, &pts), Intervention::None);
        assert_eq!(u[0], 1.0);
    }

    #[test]
    fn smoothness_counts_the_hand_computed_variation_and_reversals() {
        // Ranges 2, 2, 4, 1.
        let mut m = Smoothness::new([1.0, 1.0, 2.0, 0.5]);
        let seq = [
            [0.5, 0.0, 0.0, 0.0], // Δ vx +0.5: |.|/2 = 0.25
            [0.0, 0.0, 0.0, 0.0], // Δ vx −0.5 after +0.5, both > 0.2: reversal; 0.25
            [0.0, 0.1, 0.0, 0.0], // Δ vy +0.1: 0.05
            [0.0, 0.0, 0.0, 0.0], // Δ vy −0.1: 0.05, both ≤ 0.2: no reversal
            [0.0, 0.0, 1.0, 0.0], // Δ ω_r +1: 0.25
            [0.0, 0.0, 1.0, 0.2], // Δ ω_c +0.2: 0.2; Δ ω_r 0 (no reversal of ω_r next)
            [0.0, 0.0, 0.0, 0.0], // Δ ω_r −1 after 0: no; Δ ω_c −0.2 after +0.2, 0.2 > 0.1: reversal; 0.25 + 0.2
            [0.0, 0.0, 0.0, 0.0], // nothing
        ];
        for u in seq {
            m.push(u);
        }
        let expected = 0.25 + 0.25 + 0.05 + 0.05 + 0.25 + 0.2 + 0.25 + 0.2;
        assert!((m.variation - expected).abs() < 1e-12, "{}", m.variation);
        assert_eq!(m.reversal_ticks, 2);
        assert_eq!(m.ticks, 8);
    }
}
