//! nmpc-timing: closed-loop timing of the control node per scenario variant.
//!
//! Runs the control node against the exact kinematic plant on the post-lined test course (10
//! obstacles active nearly all the time) in lockstep at the control rate, and times every tick's
//! two halves with the monotonic clock: `nmpc` is the control half (plan following, obstacle
//! selection, the SQP/RTI solve and the motor mapping; the solve is almost all of it), `control_step`
//! is estimation + control. Prints a table, or JSON with `--json`.
//!
//! Usage: nmpc-timing [--json] [--duration S] [--scenarios all|LIST] [--max-sqp K]
//!
//! `--max-sqp 1` runs pure RTI (one QP per tick) instead of the reference's up to 5 SQP iterations.

use std::process::ExitCode;

use model::config::Scenario;
use rt_core::harness::stats::{Summary, summarize};
use rt_core::harness::{SolveTiming, TimingOptions, time_closed_loop};

/// Times the NMPC in closed loop on the standard course, per scenario, as percentiles.
#[derive(clap::Parser)]
#[command(name = "nmpc-timing", version)]
struct Options {
    /// Print the results as JSON
    #[arg(long)]
    json: bool,
    /// Simulated seconds per scenario, in (0, 86400]
    #[arg(long = "duration", value_name = "S", default_value_t = 60.0, value_parser = day_seconds, allow_hyphen_values = true)]
    duration_s: f64,
    /// Scenarios to time: `all`, or a comma-separated list (a, hh, oc, y0, ...); default: the four
    /// distinct NMPCs (the _NC variants share theirs)
    #[arg(long, value_name = "all|a,hh,...", default_value = "a,hh,oc,y0", value_parser = scenario_list)]
    scenarios: Scenarios,
    /// At most K SQP iterations per tick, 1..=50 (1: pure RTI)
    #[arg(long = "max-sqp", value_name = "K", value_parser = clap::value_parser!(u32).range(1..=50), allow_hyphen_values = true)]
    max_sqp: Option<u32>,
}

fn day_seconds(v: &str) -> Result<f64, String> {
    v.parse::<f64>()
        .ok()
        .filter(|d| d.is_finite() && *d > 0.0 && *d <= 86_400.0)
        .ok_or_else(|| format!("expects seconds in (0, 86400], got {v:?}"))
}

/// One `--scenarios` value (a list; a bare `Vec` field would make clap expect one per flag).
#[derive(Clone)]
struct Scenarios(Vec<Scenario>);

fn scenario_list(v: &str) -> Result<Scenarios, String> {
    if v == "all" {
        return Ok(Scenarios(Scenario::ALL.to_vec()));
    }
    v.split(',')
        .map(|n| Scenario::from_name(n).ok_or_else(|| format!("unknown scenario {n:?}")))
        .collect::<Result<_, _>>()
        .map(Scenarios)
}

struct VariantResult {
    scenario: Scenario,
    ticks: usize,
    solves: usize,
    nmpc: Summary,
    step: Summary,
    mean_sqp: f64,
    max_sqp: u32,
    mean_ipm: f64,
    max_ipm: u32,
    fallbacks: usize,
    mean_obstacles: f64,
    full_obstacle_share: f64,
    waypoints_reached: u32,
}

fn run(scenario: Scenario, o: &Options) -> Result<VariantResult, String> {
    let timed = time_closed_loop(
        scenario,
        &TimingOptions {
            duration_s: o.duration_s,
            max_sqp: o.max_sqp,
        },
        |_| {},
    )
    .map_err(|e| e.to_string())?;
    let s = &timed.solves;
    let mut nmpc: Vec<f64> = s.iter().map(|t| t.control_ns as f64 / 1e3).collect();
    let mut step: Vec<f64> = s.iter().map(|t| t.step_ns() as f64 / 1e3).collect();
    let per = |x: f64| {
        if s.is_empty() {
            f64::NAN
        } else {
            x / s.len() as f64
        }
    };
    let sum = |f: fn(&SolveTiming) -> u64| s.iter().map(f).sum::<u64>() as f64;
    Ok(VariantResult {
        scenario,
        ticks: timed.ticks,
        solves: s.len(),
        nmpc: summarize(&mut nmpc),
        step: summarize(&mut step),
        mean_sqp: per(sum(|t| u64::from(t.sqp_iterations))),
        max_sqp: s.iter().map(|t| t.sqp_iterations).max().unwrap_or(0),
        mean_ipm: per(sum(|t| u64::from(t.ipm_iterations))),
        max_ipm: s.iter().map(|t| t.ipm_iterations).max().unwrap_or(0),
        fallbacks: s.iter().filter(|t| t.fallback).count(),
        mean_obstacles: per(sum(|t| t.active_obstacles as u64)),
        full_obstacle_share: per(s.iter().filter(|t| t.active_obstacles == 10).count() as f64),
        waypoints_reached: timed.waypoint_index_reached,
    })
}

fn summary_json(s: &Summary) -> String {
    format!(
        "{{\"median_us\": {:.1}, \"p99_us\": {:.1}, \"max_us\": {:.1}, \"mean_us\": {:.1}}}",
        s.median, s.p99, s.max, s.mean
    )
}

fn print_json(results: &[VariantResult], o: &Options) {
    let max_sqp = o.max_sqp.map_or("null".to_string(), |k| k.to_string());
    println!("{{");
    println!("  \"duration_s\": {},", o.duration_s);
    println!("  \"max_sqp_override\": {max_sqp},");
    println!("  \"variants\": [");
    for (i, r) in results.iter().enumerate() {
        println!("    {{");
        println!("      \"scenario\": \"{}\",", r.scenario.name());
        println!("      \"ticks\": {}, \"solves\": {},", r.ticks, r.solves);
        println!("      \"nmpc\": {},", summary_json(&r.nmpc));
        println!("      \"control_step\": {},", summary_json(&r.step));
        println!(
            "      \"median_us\": {:.1}, \"p99_us\": {:.1}, \"max_us\": {:.1},",
            r.nmpc.median, r.nmpc.p99, r.nmpc.max
        );
        println!(
            "      \"mean_iterations\": {:.3}, \"max_iterations\": {},",
            r.mean_sqp, r.max_sqp
        );
        println!(
            "      \"mean_ipm_iterations\": {:.2}, \"max_ipm_iterations\": {},",
            r.mean_ipm, r.max_ipm
        );
        println!(
            "      \"fallbacks\": {}, \"mean_active_obstacles\": {:.2}, \"share_with_10_obstacles\": {:.3}, \"waypoint_index_reached\": {}",
            r.fallbacks, r.mean_obstacles, r.full_obstacle_share, r.waypoints_reached
        );
        println!("    }}{}", if i + 1 < results.len() { "," } else { "" });
    }
    println!("  ]");
    println!("}}");
}

fn print_table(results: &[VariantResult]) {
    println!(
        "{:<6} {:>7} {:>11} {:>10} {:>10} {:>11} {:>10} {:>6} {:>6} {:>6} {:>5}",
        "scen",
        "solves",
        "nmpc p50us",
        "p99us",
        "maxus",
        "step p50us",
        "p99us",
        "sqp",
        "ipm",
        "obst",
        "fb"
    );
    for r in results {
        println!(
            "{:<6} {:>7} {:>11.1} {:>10.1} {:>10.1} {:>11.1} {:>10.1} {:>6.2} {:>6.1} {:>6.2} {:>5}",
            r.scenario.name(),
            r.solves,
            r.nmpc.median,
            r.nmpc.p99,
            r.nmpc.max,
            r.step.median,
            r.step.p99,
            r.mean_sqp,
            r.mean_ipm,
            r.mean_obstacles,
            r.fallbacks
        );
    }
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let opts = match publishers::process::parse_command_line::<Options>("nmpc-timing") {
        Ok(o) => o,
        Err(code) => return code,
    };
    let mut results = Vec::new();
    for &s in &opts.scenarios.0 {
        match run(s, &opts) {
            Ok(r) => results.push(r),
            Err(e) => {
                eprintln!("nmpc-timing: {}: {e}", s.name());
                return ExitCode::from(1);
            }
        }
    }
    if opts.json {
        print_json(&results, &opts);
    } else {
        print_table(&results);
    }
    ExitCode::SUCCESS
}
