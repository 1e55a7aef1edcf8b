//! The paper's 2-second bucketing of a run's map series (reference `original-implementation.md`
//! §7.3 item "resampling", `slam-and-metrics.md` §3.4), which turns the irregular map samples into
//! the fixed-length curves that are averaged over runs and plotted.
//!
//! As the notebook does it with pandas:
//! 1. samples fall into bins of `bin_s` seconds of run time (bin k covers [k·bin_s, (k+1)·bin_s));
//!    in each bin the sample with the **largest explored area** is taken (`idxmax`: the first
//!    of equal maxima), its area, entropy and path length together;
//! 2. bins from the first sample's bin to the last sample's bin that hold no sample repeat the bin
//!    before (forward fill);
//! 3. rows with area 0.0025 m² (one cell), entropy 1 bit and path length 1e-5 m are put in front
//!    until there are `bins` of them (300 for 600 s), and only the last `bins` are kept.
//!
//! Where the reference is silent: the notebook buckets the path length on its own (its own
//! `idxmax`); here it travels with the max-area sample, because both come from one row of
//! `map_samples.csv` and the path length never decreases, so the two agree except inside a bin.
//! A bucket is labelled with its bin's end time, `(k + 1)·bin_s`, so the last of a 600 s run is
//! at 600 s; padded rows continue the labels backwards.

use std::io::{BufRead, Write};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::csv_table::{CsvError, Table};

/// One map sample of a run: the planner's grid statistics at one instant, with the true path
/// length up to then.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapSample {
    pub time_s: f64,
    pub path_length_m: f64,
    /// Known (observed) area, m².
    pub known_area_m2: f64,
    /// Σ of the binary entropy over the known cells, bits.
    pub entropy_bits: f64,
}

/// One 2-second bucket: a row of `series.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Bucket {
    /// Index in the run's fixed-length series, 0-based.
    pub bin: usize,
    /// The bin's end time, s (negative or early for padded rows of a late start).
    pub time_s: f64,
    pub path_length_m: f64,
    pub known_area_m2: f64,
    pub entropy_bits: f64,
    /// `entropy_bits / (known_area_m2 / cell_area)`: mean entropy per known cell, bits.
    pub normalized_entropy: f64,
    /// A row put in front to reach the fixed length, not measured.
    pub padded: bool,
}

/// The paper's padding row: one cell of area and one bit of entropy.
pub const PAD_AREA_M2: f64 = 0.0025;
pub const PAD_ENTROPY_BITS: f64 = 1.0;
pub const PAD_PATH_M: f64 = 1e-5;

/// Why a series could not be bucketed or read.
#[derive(Debug, Error)]
pub enum BucketError {
    #[error("bin width must be finite and > 0 s, got {0}")]
    BinWidth(f64),
    #[error("cell area must be finite and > 0 m², got {0}")]
    CellArea(f64),
    #[error("sample {index} has a negative or non-finite time or value")]
    BadSample { index: usize },
    #[error("{0}")]
    Csv(#[from] CsvError),
}

/// Normalised entropy of a total over an area: `entropy_bits / (known_area_m2 / cell_area_m2)`,
/// the mean binary entropy per known cell (reference §3.3); 0 for an empty area.
pub fn normalized_entropy(entropy_bits: f64, known_area_m2: f64, cell_area_m2: f64) -> f64 {
    let cells = known_area_m2 / cell_area_m2;
    if cells > 0.0 {
        entropy_bits / cells
    } else {
        0.0
    }
}

/// Buckets `samples` (in any order; sorted by time here) into exactly `bins` buckets of `bin_s`
/// seconds; `cell_area_m2` is the map's cell area for the normalised entropy. No samples at all
/// give `bins` padding rows.
pub fn bucket(
    samples: &[MapSample],
    bin_s: f64,
    bins: usize,
    cell_area_m2: f64,
) -> Result<Vec<Bucket>, BucketError> {
    if !(bin_s.is_finite() && bin_s > 0.0) {
        return Err(BucketError::BinWidth(bin_s));
    }
    if !(cell_area_m2.is_finite() && cell_area_m2 > 0.0) {
        return Err(BucketError::CellArea(cell_area_m2));
    }
    for (index, s) in samples.iter().enumerate() {
        let ok = [s.time_s, s.path_length_m, s.known_area_m2, s.entropy_bits]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0);
        if !ok {
            return Err(BucketError::BadSample { index });
        }
    }
    let mut sorted: Vec<&MapSample> = samples.iter().collect();
    sorted.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));

    // (bin index, chosen sample) for every bin from the first to the last sample's.
    let mut measured: Vec<(u64, MapSample)> = Vec::new();
    for s in sorted {
        let k = (s.time_s / bin_s).floor() as u64;
        match measured.last_mut() {
            Some((last, best)) if *last == k => {
                if s.known_area_m2 > best.known_area_m2 {
                    *best = *s;
                }
            }
            Some((last, best)) => {
                let fill = *best;
                for gap in *last + 1..k {
                    measured.push((gap, fill));
                }
                measured.push((k, *s));
            }
            None => measured.push((k, *s)),
        }
    }
    let keep = measured.len().min(bins);
    let measured = &measured[measured.len() - keep..];
    let first_bin = measured.first().map_or(0, |(k, _)| *k as i64);
    let pads = bins - keep;
    let mut out = Vec::with_capacity(bins);
    for i in 0..pads {
        let k = first_bin - (pads - i) as i64;
        out.push(Bucket {
            bin: i,
            time_s: (k + 1) as f64 * bin_s,
            path_length_m: PAD_PATH_M,
            known_area_m2: PAD_AREA_M2,
            entropy_bits: PAD_ENTROPY_BITS,
            normalized_entropy: normalized_entropy(PAD_ENTROPY_BITS, PAD_AREA_M2, PAD_AREA_M2),
            padded: true,
        });
    }
    for (k, s) in measured {
        out.push(Bucket {
            bin: out.len(),
            time_s: (*k + 1) as f64 * bin_s,
            path_length_m: s.path_length_m,
            known_area_m2: s.known_area_m2,
            entropy_bits: s.entropy_bits,
            normalized_entropy: normalized_entropy(s.entropy_bits, s.known_area_m2, cell_area_m2),
            padded: false,
        });
    }
    Ok(out)
}

/// The header of `series.csv`.
pub const SERIES_HEADER: &str =
    "bin,time_s,path_length_m,known_area_m2,entropy_bits,normalized_entropy,padded";

/// Writes buckets as `series.csv` through the `csv` crate, fixed formatting: time with three
/// decimals, the normalised entropy with nine, the other numbers with six, `padded` as 0 or 1.
pub fn write_series_csv(buckets: &[Bucket], out: &mut impl Write) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(SERIES_HEADER.split(','))?;
    for b in buckets {
        w.write_record([
            b.bin.to_string(),
            format!("{:.3}", b.time_s),
            format!("{:.6}", b.path_length_m),
            format!("{:.6}", b.known_area_m2),
            format!("{:.6}", b.entropy_bits),
            format!("{:.9}", b.normalized_entropy),
            u8::from(b.padded).to_string(),
        ])?;
    }
    w.flush()
}

/// Reads `series.csv` as [`write_series_csv`] wrote it.
pub fn read_series_csv(input: impl BufRead) -> Result<Vec<Bucket>, BucketError> {
    let t = Table::read(input)?;
    let [bin, time, path, area, entropy, normalized, padded] = t.columns([
        "bin",
        "time_s",
        "path_length_m",
        "known_area_m2",
        "entropy_bits",
        "normalized_entropy",
        "padded",
    ])?;
    t.rows
        .iter()
        .map(|row| {
            Ok(Bucket {
                bin: row.parse(bin)?,
                time_s: row.number(time)?,
                path_length_m: row.number(path)?,
                known_area_m2: row.number(area)?,
                entropy_bits: row.number(entropy)?,
                normalized_entropy: row.number(normalized)?,
                padded: match row.text(padded)? {
                    "0" => false,
                    "1" => true,
                    other => {
                        return Err(row
                            .error(format!("padded: expected 0 or 1, got `{other}`"))
                            .into());
                    }
                },
            })
        })
        .collect()
}
