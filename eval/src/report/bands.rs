//! The curves of the report's figures: for each scenario of a world, the mean ± population std
//! over its trials at each 2 s bucket of `series.csv` (the paper's plots, reference
//! `original-implementation.md` §7.3 item 5), against time or against the mean path length.

use super::collect::Collected;
use super::stats::Stat;
use crate::bucket::Bucket;

/// A figure's quantity and axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Curve {
    /// Normalised entropy against the mean path length at the bucket.
    EntropyVsPath,
    /// Normalised entropy against time.
    EntropyVsTime,
    /// Known (explored) area against time.
    KnownAreaVsTime,
}

impl Curve {
    pub const ALL: [Curve; 3] = [
        Curve::EntropyVsPath,
        Curve::EntropyVsTime,
        Curve::KnownAreaVsTime,
    ];

    /// The file name's stem before the world: `entropy_vs_path` → `entropy_vs_path_<world>.svg`.
    pub fn stem(self) -> &'static str {
        match self {
            Curve::EntropyVsPath => "entropy_vs_path",
            Curve::EntropyVsTime => "entropy_vs_time",
            Curve::KnownAreaVsTime => "known_area_vs_time",
        }
    }

    /// What the figure shows, for its title and link.
    pub fn describe(self) -> &'static str {
        match self {
            Curve::EntropyVsPath => "normalised entropy vs path length",
            Curve::EntropyVsTime => "normalised entropy vs time",
            Curve::KnownAreaVsTime => "explored (known) area vs time",
        }
    }

    pub fn x_label(self) -> &'static str {
        match self {
            Curve::EntropyVsPath => "path length [m]",
            Curve::EntropyVsTime | Curve::KnownAreaVsTime => "time [s]",
        }
    }

    pub fn y_label(self) -> &'static str {
        match self {
            Curve::EntropyVsPath | Curve::EntropyVsTime => "normalised entropy [bits/cell]",
            Curve::KnownAreaVsTime => "known area [m²]",
        }
    }

    /// The bucket's x value.
    pub fn x(self, b: &Bucket) -> f64 {
        match self {
            Curve::EntropyVsPath => b.path_length_m,
            Curve::EntropyVsTime | Curve::KnownAreaVsTime => b.time_s,
        }
    }

    /// The bucket's y value.
    pub fn y(self, b: &Bucket) -> f64 {
        match self {
            Curve::EntropyVsPath | Curve::EntropyVsTime => b.normalized_entropy,
            Curve::KnownAreaVsTime => b.known_area_m2,
        }
    }
}

/// One point of a band: at one bucket index, over the trials that have it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandStat {
    /// Mean x over the trials (the bucket's time, or the mean path length then).
    pub x: f64,
    pub mean: f64,
    /// Population std (ddof = 0) of y; 0 for one trial.
    pub std: f64,
    /// Trials that have this bucket.
    pub n: usize,
}

/// The band of `curve` over `series` (one per trial): point `i` is over the trials' `i`-th rows
/// (padded ones included, as the paper plotted them); a series shorter than others leaves the
/// later points to the rest.
pub fn band(series: &[&[Bucket]], curve: Curve) -> Vec<BandStat> {
    let len = series.iter().map(|s| s.len()).max().unwrap_or(0);
    (0..len)
        .filter_map(|i| {
            let rows: Vec<&Bucket> = series.iter().filter_map(|s| s.get(i)).collect();
            let x = Stat::of(rows.iter().map(|b| Some(curve.x(b))))?;
            let y = Stat::of(rows.iter().map(|b| Some(curve.y(b))))?;
            Some(BandStat {
                x: x.mean,
                mean: y.mean,
                std: y.std,
                n: y.n,
            })
        })
        .collect()
}

/// One band per scenario of `world`, in scenario order: (scenario, band).
pub fn world_bands(
    collected: &Collected,
    world: &str,
    curve: Curve,
) -> Vec<(String, Vec<BandStat>)> {
    collected
        .scenarios(world)
        .into_iter()
        .map(|scenario| {
            let series: Vec<&[Bucket]> = collected
                .of(world, scenario)
                .map(|r| r.series.as_slice())
                .collect();
            (scenario.to_owned(), band(&series, curve))
        })
        .collect()
}
