//! The `nmpc` benchmark: the control step's timing distribution per scenario variant, from rt-core's
//! closed-loop timing harness (the node against the exact plant on the post-lined course, in
//! lockstep), on one pinned thread at the control process's SCHED_FIFO priority where granted,
//! resting after each tick as long as it took: a SCHED_FIFO thread that never sleeps is stopped
//! by the kernel's real-time throttling (50 ms in every second by default), which would show as
//! a stall that is not the NMPC's.

use model::config::{RtConfig, Scenario};
use rt_core::executive::RtSetup;
use rt_core::executive::privileges::Grants;
use rt_core::harness::{TimingOptions, time_closed_loop};
use serde::Serialize;

use crate::histogram::{self, HgrmSet, Summary};

/// Sleeps as long as the tick took (at least 100 µs): half the CPU, well inside the throttle.
fn rest(tick_ns: u64) {
    std::thread::sleep(std::time::Duration::from_nanos(tick_ns.max(100_000)));
}

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct NmpcOptions {
    pub scenarios: Vec<Scenario>,
    /// Simulated seconds per variant.
    pub duration_s: f64,
    pub cpu: usize,
    pub rt: RtConfig,
}

/// One variant's timings.
#[derive(Debug, Clone, Serialize)]
pub struct VariantResult {
    pub scenario: &'static str,
    pub ticks: usize,
    pub solves: usize,
    /// Estimation + control, per tick that solved.
    pub control_step: Summary,
    /// The control half (the NMPC solve is almost all of it).
    pub nmpc: Summary,
    pub estimation: Summary,
    pub mean_sqp_iterations: f64,
    pub max_sqp_iterations: u32,
    pub mean_ipm_iterations: f64,
    pub fallbacks: usize,
}

/// The `nmpc` section of `bench.json`.
#[derive(Debug, Clone, Serialize)]
pub struct NmpcSection {
    pub duration_s: f64,
    pub cpu: usize,
    pub privileges: Grants,
    pub variants: Vec<VariantResult>,
}

/// Times every variant; `progress` hears about each as it starts.
pub fn run(
    options: &NmpcOptions,
    hgrm: &mut HgrmSet,
    progress: &mut (dyn FnMut(&str) + Send),
) -> Result<NmpcSection, String> {
    let rt = RtConfig {
        cpu_affinity: vec![options.cpu],
        lock_memory: false,
        ..options.rt.clone()
    };
    let (privileges, runs) = std::thread::scope(|s| {
        s.spawn(|| {
            let setup = RtSetup::acquire(&rt);
            let mut runs = Vec::new();
            for &scenario in &options.scenarios {
                progress(&format!(
                    "nmpc: {} ({} s simulated)",
                    scenario.name(),
                    options.duration_s
                ));
                let timing = TimingOptions {
                    duration_s: options.duration_s,
                    max_sqp: None,
                };
                runs.push(
                    time_closed_loop(scenario, &timing, rest)
                        .map_err(|e| format!("nmpc {}: {e}", scenario.name()))?,
                );
            }
            Ok::<_, String>((setup.grants().clone(), runs))
        })
        .join()
        .map_err(|_| "the timing thread panicked".to_owned())?
    })?;
    let mut variants = Vec::new();
    for run in runs {
        let name = run.scenario.name();
        let (mut step, mut nmpc, mut estimation) = (
            histogram::new_histogram(),
            histogram::new_histogram(),
            histogram::new_histogram(),
        );
        for t in &run.solves {
            histogram::record(&mut step, t.step_ns());
            histogram::record(&mut nmpc, t.control_ns);
            histogram::record(&mut estimation, t.estimate_ns);
        }
        let n = run.solves.len().max(1) as f64;
        variants.push(VariantResult {
            scenario: name,
            ticks: run.ticks,
            solves: run.solves.len(),
            control_step: hgrm.add(&format!("nmpc-{name}-control-step"), step),
            nmpc: hgrm.add(&format!("nmpc-{name}-nmpc"), nmpc),
            estimation: hgrm.add(&format!("nmpc-{name}-estimation"), estimation),
            mean_sqp_iterations: run
                .solves
                .iter()
                .map(|t| f64::from(t.sqp_iterations))
                .sum::<f64>()
                / n,
            max_sqp_iterations: run
                .solves
                .iter()
                .map(|t| t.sqp_iterations)
                .max()
                .unwrap_or(0),
            mean_ipm_iterations: run
                .solves
                .iter()
                .map(|t| f64::from(t.ipm_iterations))
                .sum::<f64>()
                / n,
            fallbacks: run.solves.iter().filter(|t| t.fallback).count(),
        });
    }
    Ok(NmpcSection {
        duration_s: options.duration_s,
        cpu: options.cpu,
        privileges,
        variants,
    })
}
