//! The Shannon entropy of one map cell, in bits, as iRotate's `cost_function` computes it
//! (reference §3.2 "Per-cell utility": H(p) = −[(1−p)·log₂(1−p) + p·log₂ p], 0 at p = 0 and 1).

use crate::mapping::log_odds::entropy_bits;

/// H(p) in bits: 1 at p = 0.5 (an unknown cell, which the reference maps to 0.5), 0 at 0 and 1.
/// `p` is clamped into [0, 1]; NaN counts as 0.5, the "no information" value, so a corrupt cell
/// reads as unexplored rather than poisoning the sums.
pub fn cell_entropy(p: f64) -> f64 {
    let p = if p.is_nan() { 0.5 } else { p.clamp(0.0, 1.0) };
    entropy_bits(p)
}
