//! The benchmarks' histograms: rt-core's bounds and precision (1 ns to 10 s at 3 significant
//! figures, values in ns), its summary (count, p50, p90, p99, p99.9, max and mean in µs) and its
//! `.hgrm` writer, so a benchmark's numbers read exactly like a run's `latency.json`; plus the
//! byte form a peer process hands its histogram back in, and ratios between two summaries.

use std::path::Path;

use hdrhistogram::Histogram;
use hdrhistogram::serialization::{Deserializer, Serializer, V2Serializer};
use rt_core::executive::hgrm;
use rt_core::executive::latency::{MAX_TIME_NS, SIGFIG};
use serde::Serialize;

pub use rt_core::executive::report::HistogramSummary as Summary;

/// ns per µs: histograms hold ns, reports show µs.
pub const NS_PER_US: f64 = 1000.0;

/// An empty histogram with its counters allocated now (recording never allocates).
pub fn new_histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, MAX_TIME_NS, SIGFIG).expect("constant, valid bounds")
}

/// Records `ns`; 0 (a reading within the clock's resolution) counts as 1 ns, values beyond the
/// bounds as the bound, so every sample given is counted.
pub fn record(h: &mut Histogram<u64>, ns: u64) {
    h.saturating_record(ns.max(1));
}

/// `h` summarised, its percentile file named `hgrm_name`.
pub fn summary(h: &Histogram<u64>, hgrm_name: &str) -> Summary {
    Summary::of(h, hgrm_name.to_owned())
}

/// Writes `h`'s percentile distribution (µs) to `path` in HdrHistogram's `.hgrm` format.
pub fn write_hgrm(h: &Histogram<u64>, path: &Path) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    hgrm::write_percentiles(h, NS_PER_US, &mut w)?;
    std::io::Write::flush(&mut w)
}

/// `h` in HdrHistogram's V2 binary form, to hand it to another process.
pub fn to_bytes(h: &Histogram<u64>) -> Vec<u8> {
    let mut out = Vec::new();
    V2Serializer::new()
        .serialize(h, &mut out)
        .expect("serialising into memory cannot fail");
    out
}

/// The histogram [`to_bytes`] wrote.
pub fn from_bytes(bytes: &[u8]) -> Result<Histogram<u64>, String> {
    Deserializer::new()
        .deserialize(&mut &bytes[..])
        .map_err(|e| format!("not a V2 histogram: {e:?}"))
}

/// One summary's percentiles divided by another's (`null` where either is empty or zero, or
/// where there is no baseline).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Ratio {
    pub p50: Option<f64>,
    pub p99: Option<f64>,
    pub p99_9: Option<f64>,
    pub max: Option<f64>,
}

impl Ratio {
    /// `of` ÷ `base`, percentile by percentile.
    pub fn between(of: &Summary, base: &Summary) -> Self {
        let div = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) if b > 0.0 => Some(a / b),
            _ => None,
        };
        Self {
            p50: div(of.p50_us, base.p50_us),
            p99: div(of.p99_us, base.p99_us),
            p99_9: div(of.p99_9_us, base.p99_9_us),
            max: div(of.max_us, base.max_us),
        }
    }
}

/// The histograms of a benchmark run, each to be written as a `.hgrm` file under its name.
#[derive(Debug, Default)]
pub struct HgrmSet {
    files: Vec<(String, Histogram<u64>)>,
}

impl HgrmSet {
    /// Keeps `h` to be written as `name` (`.hgrm` appended) and returns its summary.
    pub fn add(&mut self, name: &str, h: Histogram<u64>) -> Summary {
        let file = format!("{name}.hgrm");
        let s = summary(&h, &file);
        self.files.push((file, h));
        s
    }

    /// File name and histogram, in the order added.
    pub fn files(&self) -> &[(String, Histogram<u64>)] {
        &self.files
    }
}
