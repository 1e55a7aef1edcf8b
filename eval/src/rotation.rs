//! Rotation per metre travelled: the paper's energy measure (wheel rotation per metre, Tables
//! II/III) and the ECMR notebook's robot and camera yaw per metre (reference
//! `original-implementation.md` §7.1, §7.3, §7.4; `slam-and-metrics.md` §3.4).
//!
//! - wheel rotation per metre = Σ over the 3 wheels of Σ|Δ wheel angle| (rad) / path length (m);
//!   the Gazebo plugin integrated |ω|·Δt per wheel, our simulator does the same at 1 kHz and
//!   reports the cumulative totals, so the sum over a run is the last total minus the first;
//! - robot rotation per metre = Σ|Δθ| of the base yaw (wrapped steps) / path length;
//! - camera rotation per metre = Σ|Δ(ψ_camera − θ)| / path length: the joint's own travel, the
//!   ECMR notebook's "camera yaw per metre";
//! - camera heading rotation per metre = Σ|Δψ_camera| / path length, the world heading the NMPC
//!   steers (an extra diagnostic, not in the paper's tables).
//!
//! The path length is the planar ground-truth path (see [`crate::loops`]).

use model::angle::wrap;

/// Σ|Δ| over a sequence of unwrapped (continuous) angles, rad: wheel angles or cumulative totals.
pub fn unwrapped_travel(angles: impl IntoIterator<Item = f64>) -> f64 {
    let mut it = angles.into_iter();
    let Some(mut last) = it.next() else {
        return 0.0;
    };
    let mut total = 0.0;
    for a in it {
        total += (a - last).abs();
        last = a;
    }
    total
}

/// Σ|wrap(Δ)| over a sequence of wrapped yaw angles, rad (each step taken the short way, so the
/// samples must be close enough that no step exceeds π).
pub fn yaw_travel(yaws: impl IntoIterator<Item = f64>) -> f64 {
    let mut it = yaws.into_iter();
    let Some(mut last) = it.next() else {
        return 0.0;
    };
    let mut total = 0.0;
    for a in it {
        total += wrap(a - last).abs();
        last = a;
    }
    total
}

/// Σ over the wheels of each wheel's [`unwrapped_travel`], rad: the paper's `tot_wheel`.
pub fn wheel_rotation<const N: usize>(wheel_angles: &[[f64; N]]) -> f64 {
    (0..N)
        .map(|i| unwrapped_travel(wheel_angles.iter().map(|w| w[i])))
        .sum()
}

/// `total / path_length_m`, or `None` for a path of zero (or non-finite) length, where a rate
/// per metre means nothing.
pub fn per_metre(total: f64, path_length_m: f64) -> Option<f64> {
    (path_length_m.is_finite() && path_length_m > 0.0 && total.is_finite())
        .then(|| total / path_length_m)
}
