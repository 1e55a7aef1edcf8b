//! The `loop` benchmark's grid: every rate × policy × load asked for, one [`wakeup`] loop each, in
//! the same run with the same pinning (the loop on the last CPU, the hog on the first).

use model::config::RtConfig;
use rt_core::executive::privileges::Grants;
use serde::Serialize;

use crate::histogram::{HgrmSet, Summary};
use crate::wakeup::{Load, LoopSpec, Policy, run_loop};

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopOptions {
    pub rates_hz: Vec<f64>,
    pub policies: Vec<Policy>,
    pub loads: Vec<Load>,
    /// Releases per loop at each rate: `ticks(rate)`.
    pub ticks_at_100hz: u64,
    pub ticks_at_1khz: u64,
    pub cpu: usize,
    pub hog_cpu: usize,
    pub rt: RtConfig,
}

impl LoopOptions {
    fn ticks(&self, rate_hz: f64) -> u64 {
        if rate_hz >= 1000.0 {
            self.ticks_at_1khz
        } else {
            self.ticks_at_100hz
        }
    }
}

/// One loop's result.
#[derive(Debug, Clone, Serialize)]
pub struct LoopResult {
    pub rate_hz: f64,
    /// The policy asked for (whether it was granted: `privileges.sched_fifo.granted`).
    pub policy: Policy,
    pub load: Load,
    pub ticks: u64,
    /// Executed + skipped releases (the count of `wake`).
    pub releases: u64,
    /// Wake-up − release, every release.
    pub wake: Summary,
    pub deadline_misses: u64,
    pub skipped_releases: u64,
    pub cpu: usize,
    /// The hog's CPU (`null` idle).
    pub hog_cpu: Option<usize>,
    pub privileges: Grants,
}

/// The `loop` section of `bench.json`.
#[derive(Debug, Clone, Serialize)]
pub struct LoopSection {
    pub results: Vec<LoopResult>,
}

/// Runs the grid; `progress` hears about each loop as it starts.
pub fn run(
    options: &LoopOptions,
    hgrm: &mut HgrmSet,
    progress: &mut (dyn FnMut(&str) + Send),
) -> LoopSection {
    let mut results = Vec::new();
    for &rate_hz in &options.rates_hz {
        for &policy in &options.policies {
            for &load in &options.loads {
                let ticks = options.ticks(rate_hz);
                progress(&format!(
                    "loop: {rate_hz} Hz, {}, {}, {ticks} ticks",
                    policy.name(),
                    load.name()
                ));
                let spec = LoopSpec {
                    rate_hz,
                    policy,
                    load,
                    ticks,
                    cpu: options.cpu,
                    hog_cpu: options.hog_cpu,
                    rt: options.rt.clone(),
                };
                let o = run_loop(&spec, |_| {});
                let name = format!("loop-{rate_hz}hz-{}-{}", policy.name(), load.name());
                results.push(LoopResult {
                    rate_hz,
                    policy,
                    load,
                    ticks: o.ticks,
                    releases: o.releases(),
                    wake: hgrm.add(&name, o.wake),
                    deadline_misses: o.deadline_misses,
                    skipped_releases: o.skipped_releases,
                    cpu: options.cpu,
                    hog_cpu: (load == Load::Hog).then_some(options.hog_cpu),
                    privileges: o.grants,
                });
            }
        }
    }
    LoopSection { results }
}
