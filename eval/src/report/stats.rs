//! Mean and standard deviation over a sweep's trials, as the paper's notebook computed them with
//! numpy (reference `original-implementation.md` §7.3): the **population** standard deviation,
//! `sqrt(Σ(x − mean)² / n)` (numpy's default `ddof = 0`), not the sample one (`n − 1`).

/// Mean and population std (ddof = 0) of the values that are present; `n` of them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stat {
    pub mean: f64,
    /// Population standard deviation (ddof = 0, numpy's default); 0 for a single value.
    pub std: f64,
    /// How many values the statistic is over.
    pub n: usize,
}

impl Stat {
    /// The statistic of the values that are `Some`; `None` when there is none. Values are summed
    /// in the order given, so the same values in the same order give the same bits.
    pub fn of(values: impl IntoIterator<Item = Option<f64>>) -> Option<Stat> {
        let values: Vec<f64> = values.into_iter().flatten().collect();
        if values.is_empty() {
            return None;
        }
        let n = values.len();
        let mean = values.iter().sum::<f64>() / n as f64;
        // Two passes: the spread around the computed mean, not Σx² − n·mean² (cancellation).
        let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n as f64;
        Some(Stat {
            mean,
            std: var.sqrt(),
            n,
        })
    }
}

/// `(value − reference) / reference`; `None` when the reference is 0 or either is not finite.
pub fn relative_difference(value: f64, reference: f64) -> Option<f64> {
    let d = (value - reference) / reference;
    (reference != 0.0 && d.is_finite()).then_some(d)
}
