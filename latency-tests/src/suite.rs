//! `swivel bench`: which benchmarks, how long each runs (the profile), where the CPUs go, and the
//! run of all of them into one [`BenchReport`] and its files in the output directory:
//! `bench.json`, `bench.md` and one `.hgrm` percentile file per histogram.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use model::config::{Config, Scenario};

use crate::e2e::{self, E2eOptions};
use crate::histogram::{self, HgrmSet};
use crate::ipc::{self, IpcOptions, TransportKind, probe};
use crate::live;
use crate::loop_bench::{self, LoopOptions};
use crate::machine::{Machine, online_cpus};
use crate::nmpc::{self, NmpcOptions};
use crate::report::{BenchReport, FORMAT};
use crate::wakeup::{Load, Policy};

/// The report's file name.
pub const BENCH_JSON: &str = "bench.json";
/// The Markdown summary's file name.
pub const BENCH_MD: &str = "bench.md";

/// One of the four benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Ipc,
    Loop,
    Nmpc,
    E2e,
    /// The e2e run without and with a Foxglove client ([`crate::live`]); not part of `all`.
    Live,
}

impl Part {
    pub const ALL: [Part; 4] = [Part::Ipc, Part::Loop, Part::Nmpc, Part::E2e];
}

/// How long the benchmarks run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Profile {
    /// Seconds in all: enough samples for every field, for tests.
    Quick,
    /// About two minutes for everything: the default.
    Short,
    /// 10⁵ ticks per loop, 20 000 messages per channel, 2 min of NMPC per variant, 5 min end to
    /// end: about 80 minutes for everything.
    Long,
}

impl Profile {
    pub fn name(self) -> &'static str {
        match self {
            Profile::Quick => "quick",
            Profile::Short => "short",
            Profile::Long => "long",
        }
    }

    /// (ipc messages per channel, loop ticks at 100 Hz, at 1 kHz, NMPC s per variant, e2e s).
    fn lengths(self) -> (u64, u64, u64, f64, f64) {
        match self {
            Profile::Quick => (300, 50, 300, 0.5, 4.0),
            Profile::Short => (2_000, 800, 3_000, 10.0, 20.0),
            Profile::Long => (20_000, 100_000, 100_000, 120.0, 300.0),
        }
    }
}

/// Everything `swivel bench` was asked.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchOptions {
    pub parts: Vec<Part>,
    pub profile: Profile,
    /// Loop rates (100 and 1000 Hz by default).
    pub rates_hz: Vec<f64>,
    pub policies: Vec<Policy>,
    pub loads: Vec<Load>,
    /// The output directory (created).
    pub out: PathBuf,
    /// The `bench-peer` executable (ipc).
    pub peer: PathBuf,
    /// The `swivel` executable (e2e).
    pub swivel: PathBuf,
    /// The route file for e2e.
    pub route: PathBuf,
}

impl BenchOptions {
    /// Every part, rate, policy and load, `profile`'s lengths.
    pub fn all(
        profile: Profile,
        out: PathBuf,
        peer: PathBuf,
        swivel: PathBuf,
        route: PathBuf,
    ) -> Self {
        Self {
            parts: Part::ALL.to_vec(),
            profile,
            rates_hz: vec![100.0, 1000.0],
            policies: Policy::ALL.to_vec(),
            loads: Load::ALL.to_vec(),
            out,
            peer,
            swivel,
            route,
        }
    }
}

/// Where things run: with two CPUs or more, the measuring side on the last and everything else
/// (peer, hog) on the first; on one CPU all on it.
struct Cpus {
    first: usize,
    last: usize,
}

impl Cpus {
    fn detect() -> Self {
        Self {
            first: 0,
            last: online_cpus().saturating_sub(1),
        }
    }
}

/// Runs what `options` asks, writes the files, returns the report; `progress` hears each step.
pub fn run(
    options: &BenchOptions,
    progress: &mut (dyn FnMut(&str) + Send),
) -> Result<BenchReport, String> {
    let start = Instant::now();
    std::fs::create_dir_all(&options.out)
        .map_err(|e| format!("cannot create {}: {e}", options.out.display()))?;
    let rt = Config::default().rt;
    let cpus = Cpus::detect();
    let (messages, ticks_100, ticks_1k, nmpc_s, e2e_s) = options.profile.lengths();
    let mut hgrm = HgrmSet::default();
    let wants = |p: Part| options.parts.contains(&p);
    let work_dir = std::env::temp_dir().join(format!("swivel-bench-{}", std::process::id()));

    let ipc = if wants(Part::Ipc) {
        let o = IpcOptions {
            rate_hz: 1000.0,
            messages,
            warm_up: (messages / 10).min(100),
            transports: TransportKind::ALL.to_vec(),
            sizes: probe::SIZES.to_vec(),
            sender_cpu: cpus.last,
            peer_cpu: cpus.first,
            peer: options.peer.clone(),
            work_dir: work_dir.clone(),
            rt: rt.clone(),
        };
        let r = ipc::run(&o, &mut hgrm, progress);
        let _ = std::fs::remove_dir_all(&work_dir);
        Some(r?)
    } else {
        None
    };
    let loop_ = wants(Part::Loop).then(|| {
        let o = LoopOptions {
            rates_hz: options.rates_hz.clone(),
            policies: options.policies.clone(),
            loads: options.loads.clone(),
            ticks_at_100hz: ticks_100,
            ticks_at_1khz: ticks_1k,
            cpu: cpus.last,
            hog_cpu: cpus.first,
            rt: rt.clone(),
        };
        loop_bench::run(&o, &mut hgrm, progress)
    });
    let nmpc = if wants(Part::Nmpc) {
        let o = NmpcOptions {
            // The _nc variants share their NMPC with the merged ones: the four distinct NMPCs.
            scenarios: vec![Scenario::A, Scenario::Hh, Scenario::Oc, Scenario::Y0],
            duration_s: nmpc_s,
            cpu: cpus.last,
            rt: rt.clone(),
        };
        Some(nmpc::run(&o, &mut hgrm, progress)?)
    } else {
        None
    };
    let e2e = if wants(Part::E2e) {
        progress(&format!("e2e: swivel run --realtime, {e2e_s} s"));
        let o = E2eOptions {
            swivel: options.swivel.clone(),
            route: options.route.clone(),
            duration_s: e2e_s,
            warm_up_s: (e2e_s / 10.0).min(2.0),
            run_dir: options.out.join("e2e-run"),
            foxglove_client: false,
            hgrm_prefix: "",
        };
        Some(e2e::run(&o, &mut hgrm)?)
    } else {
        None
    };
    let live = if wants(Part::Live) {
        progress(&format!(
            "live: swivel run --realtime, {e2e_s} s without and {e2e_s} s with a Foxglove client"
        ));
        let o = E2eOptions {
            swivel: options.swivel.clone(),
            route: options.route.clone(),
            duration_s: e2e_s,
            warm_up_s: (e2e_s / 10.0).min(2.0),
            run_dir: options.out.join("live-run"),
            foxglove_client: true,
            hgrm_prefix: "live-",
        };
        Some(live::run(&o, &mut hgrm)?)
    } else {
        None
    };
    let report = BenchReport {
        format: FORMAT,
        profile: options.profile.name(),
        machine: Machine::detect(),
        wall_s: start.elapsed().as_secs_f64(),
        ipc,
        loop_,
        nmpc,
        e2e,
        live,
    };
    write_files(&options.out, &report, &hgrm)?;
    Ok(report)
}

/// `bench.json`, `bench.md` and the `.hgrm` files into `dir`.
fn write_files(dir: &Path, report: &BenchReport, hgrm: &HgrmSet) -> Result<(), String> {
    let fail = |p: &Path, e: std::io::Error| format!("cannot write {}: {e}", p.display());
    let json = dir.join(BENCH_JSON);
    let mut text = serde_json::to_string_pretty(report).map_err(|e| e.to_string())?;
    text.push('\n');
    std::fs::write(&json, text).map_err(|e| fail(&json, e))?;
    let md = dir.join(BENCH_MD);
    std::fs::File::create(&md)
        .and_then(|mut f| f.write_all(report.markdown().as_bytes()))
        .map_err(|e| fail(&md, e))?;
    for (name, h) in hgrm.files() {
        let path = dir.join(name);
        histogram::write_hgrm(h, &path).map_err(|e| fail(&path, e))?;
    }
    Ok(())
}
