//! The run's latency reports, written after the loop: `latency.json` (per histogram count, p50,
//! p90, p99, p99.9, max and mean in µs; the miss, skip, hold and safe-stop counts; the
//! privileges and the best-effort flag; the loop thread's allocations after warm-up) and one `.hgrm` percentile file per histogram.

use std::collections::BTreeMap;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use hdrhistogram::Histogram;
use serde::Serialize;

use super::control_loop::{LoopSettings, RunReport};
use super::hgrm;
use super::latency::{INPUTS, LatencyBook};
use super::ports::TransportCounters;
use super::privileges::Grants;
use super::rt_alloc::RtAllocCounts;

/// The JSON report's file name.
pub const LATENCY_JSON: &str = "latency.json";

/// ns per µs: histograms hold ns, reports show µs.
const NS_PER_US: f64 = 1000.0;

/// One histogram in `latency.json`. Percentiles are `null` for an empty histogram.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HistogramSummary {
    pub count: u64,
    pub p50_us: Option<f64>,
    pub p90_us: Option<f64>,
    pub p99_us: Option<f64>,
    pub p99_9_us: Option<f64>,
    pub max_us: Option<f64>,
    pub mean_us: Option<f64>,
    /// The percentile file beside `latency.json`.
    pub hgrm: String,
}

impl HistogramSummary {
    /// `h` in µs, its percentile file named `hgrm`.
    pub fn of(h: &Histogram<u64>, hgrm: String) -> Self {
        let us = |ns: u64| (!h.is_empty()).then_some(ns as f64 / NS_PER_US);
        Self {
            count: h.len(),
            p50_us: us(h.value_at_quantile(0.50)),
            p90_us: us(h.value_at_quantile(0.90)),
            p99_us: us(h.value_at_quantile(0.99)),
            p99_9_us: us(h.value_at_quantile(0.999)),
            max_us: us(h.max()),
            mean_us: (!h.is_empty()).then_some(h.mean() / NS_PER_US),
            hgrm,
        }
    }
}

/// Failures of the loop's own calls.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ErrorCounts {
    pub receive: u64,
    pub send: u64,
    pub connection: u64,
    pub sleep: u64,
}

/// What the subscribers counted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct TransportSummary {
    pub dropped: u64,
    pub rejected: u64,
    pub publisher_restarts: u64,
}

impl From<TransportCounters> for TransportSummary {
    fn from(t: TransportCounters) -> Self {
        Self {
            dropped: t.dropped,
            rejected: t.rejected,
            publisher_restarts: t.publisher_restarts,
        }
    }
}

/// `latency.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LatencyReport {
    pub node: &'static str,
    pub loop_rate_hz: f64,
    pub period_us: f64,
    /// Some privilege asked for was refused: these are not real-time numbers.
    pub best_effort: bool,
    pub privileges: Grants,
    /// Ticks executed.
    pub ticks: u64,
    /// Releases in the run: executed + skipped (the count of `wake`).
    pub releases: u64,
    /// Ticks that ended after the next release.
    pub deadline_misses: u64,
    /// Releases skipped after overruns (never run late).
    pub skipped_releases: u64,
    /// Ticks that republished the last command (after `miss_hold_count` misses in a row).
    pub holds: u64,
    /// Ticks that published zero (after `miss_safe_stop_count` misses in a row).
    pub safe_stops: u64,
    pub max_consecutive_misses: u64,
    pub miss_hold_count: u32,
    pub miss_safe_stop_count: u32,
    /// Wall time from release 0 to the end of the last tick, s.
    pub duration_s: f64,
    pub errors: ErrorCounts,
    pub transport: TransportSummary,
    /// Recorded messages lost to a full recorder ring.
    pub recorder_dropped: u64,
    /// The loop thread's allocations after warm-up: `pool_allocations` (served by its
    /// preallocated pool), `system_allocations` and `system_frees` (calls into the system
    /// allocator, which a real-time tick must not make: 0 is right). `null` when no pool served
    /// the thread (the process's global allocator is not the executive's `RtAllocator`).
    pub allocations_after_warm_up: Option<RtAllocCounts>,
    /// The control node's safety-layer interventions (ticks scaled, ticks stopped) and command
    /// smoothness (ticks, reversal ticks, Σ|Δu|/range) over the run.
    pub control: crate::safety::Totals,
    /// Messages per input stamped later than their receipt (not in the age histograms).
    pub future_stamps: BTreeMap<&'static str, u64>,
    /// `wake`, `estimation`, `nmpc`, `tick` and `age/<topic>` per input, in µs.
    pub histograms: BTreeMap<&'static str, HistogramSummary>,
}

impl LatencyReport {
    pub fn new(settings: &LoopSettings, run: &RunReport, book: &LatencyBook) -> Self {
        let c = &run.counters;
        Self {
            node: "rt-core",
            loop_rate_hz: settings.loop_rate_hz(),
            period_us: settings.period_ns as f64 / NS_PER_US,
            best_effort: run.grants.best_effort(),
            privileges: run.grants.clone(),
            ticks: c.ticks,
            releases: c.ticks + c.skipped_releases,
            deadline_misses: c.deadline_misses,
            skipped_releases: c.skipped_releases,
            holds: c.hold_ticks,
            safe_stops: c.safe_stop_ticks,
            max_consecutive_misses: c.max_consecutive_misses,
            miss_hold_count: settings.miss_hold_count,
            miss_safe_stop_count: settings.miss_safe_stop_count,
            duration_s: run.end_ns.saturating_sub(run.t0_ns) as f64 * 1e-9,
            errors: ErrorCounts {
                receive: c.receive_errors,
                send: c.send_errors,
                connection: c.connection_errors,
                sleep: c.sleep_errors,
            },
            transport: run.transport.into(),
            recorder_dropped: run.recorder_dropped,
            allocations_after_warm_up: run.allocations_after_warm_up,
            control: run.control,
            future_stamps: INPUTS
                .iter()
                .map(|&i| (i.topic(), book.future_stamps[i as usize]))
                .collect(),
            histograms: book
                .metrics()
                .map(|(name, h)| (name, HistogramSummary::of(h, hgrm_file_name(name))))
                .collect(),
        }
    }

    /// One line: ticks, wake-up and tick percentiles, misses, the privileges.
    pub fn summary_line(&self) -> String {
        let f = |name: &str, pick: fn(&HistogramSummary) -> Option<f64>| {
            self.histograms
                .get(name)
                .and_then(pick)
                .map_or("-".to_owned(), |v| format!("{v:.0}"))
        };
        format!(
            "{} ticks at {} Hz: wake-up p50 {} p99 {} max {} µs, tick p50 {} p99 {} max {} µs, \
             {} deadline misses, {} skipped, {} holds, {} safe stops; {}",
            self.ticks,
            self.loop_rate_hz,
            f("wake", |h| h.p50_us),
            f("wake", |h| h.p99_us),
            f("wake", |h| h.max_us),
            f("tick", |h| h.p50_us),
            f("tick", |h| h.p99_us),
            f("tick", |h| h.max_us),
            self.deadline_misses,
            self.skipped_releases,
            self.holds,
            self.safe_stops,
            self.privileges.describe(),
        )
    }
}

/// `control-<metric>.hgrm`, with `/` as `-`.
pub fn hgrm_file_name(metric: &str) -> String {
    format!("control-{}.hgrm", metric.replace('/', "-"))
}

/// Writes `latency.json` and the `.hgrm` files into `dir` (which must exist); returns the paths
/// written.
pub fn write_reports(
    dir: &Path,
    report: &LatencyReport,
    book: &LatencyBook,
) -> io::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let json = dir.join(LATENCY_JSON);
    let mut w = BufWriter::new(model::regular_file::create_regular(&json)?);
    serde_json::to_writer_pretty(&mut w, report)?;
    writeln!(w)?;
    w.flush()?;
    written.push(json);
    for (name, h) in book.metrics() {
        let path = dir.join(hgrm_file_name(name));
        let mut w = BufWriter::new(model::regular_file::create_regular(&path)?);
        hgrm::write_percentiles(h, NS_PER_US, &mut w)?;
        w.flush()?;
        written.push(path);
    }
    Ok(written)
}
