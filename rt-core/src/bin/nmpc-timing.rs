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

use model::config::{Config, Scenario};
use rt_core::harness::stats::{Summary, summarize};
use rt_core::harness::{ClosedLoop, Course};
use rt_core::nmpc::{SolveBudget, SolveStatus};

struct Options {
    json: bool,
    duration_s: f64,
    scenarios: Vec<Scenario>,
    max_sqp: Option<u32>,
}

const USAGE: &str =
    "usage: nmpc-timing [--json] [--duration S] [--scenarios all|a,hh,oc,y0,...] [--max-sqp K]";

fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options {
        json: false,
        duration_s: 60.0,
        // The NC variants share their NMPC with the merged ones: the four distinct NMPCs.
        scenarios: vec![Scenario::A, Scenario::Hh, Scenario::Oc, Scenario::Y0],
        max_sqp: None,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--json" => o.json = true,
            "--duration" => {
                let v = it.next().ok_or("--duration needs a value")?;
                o.duration_s = v
                    .parse::<f64>()
                    .ok()
                    .filter(|d| d.is_finite() && *d > 0.0 && *d <= 86_400.0)
                    .ok_or_else(|| format!("bad --duration {v}"))?;
            }
            "--scenarios" => {
                let v = it.next().ok_or("--scenarios needs a value")?;
                o.scenarios = if v == "all" {
                    Scenario::ALL.to_vec()
                } else {
                    v.split(',')
                        .map(|n| {
                            Scenario::from_name(n).ok_or_else(|| format!("unknown scenario {n}"))
                        })
                        .collect::<Result<_, _>>()?
                };
            }
            "--max-sqp" => {
                let v = it.next().ok_or("--max-sqp needs a value")?;
                o.max_sqp = Some(
                    v.parse::<u32>()
                        .ok()
                        .filter(|k| (1..=50).contains(k))
                        .ok_or_else(|| format!("bad --max-sqp {v} (1..=50)"))?,
                );
            }
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown option {other}")),
        }
    }
    Ok(o)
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
    let duration_s = o.duration_s;
    let mut config = Config::default_for(scenario);
    if let Some(k) = o.max_sqp {
        config.nmpc.max_sqp_iterations = k;
    }
    let mut lp = ClosedLoop::new(&config, Course::standard(), 10)
        .map_err(|e| e.to_string())?
        .timed(true);
    let ticks = (duration_s * config.rt.loop_rate_hz).round() as usize;
    let budget = SolveBudget {
        max_ipm_iterations: None,
        wall: None,
        replays_deadline: false,
    };
    let (mut nmpc, mut step) = (Vec::with_capacity(ticks), Vec::with_capacity(ticks));
    let (mut sqp_sum, mut max_sqp, mut ipm_sum, mut max_ipm) = (0u64, 0u32, 0u64, 0u32);
    let (mut fallbacks, mut obstacles, mut full) = (0usize, 0usize, 0usize);
    let mut last_index = 0;
    for _ in 0..ticks {
        let r = lp.tick(&budget);
        let Some(s) = r.outputs.solve else { continue };
        nmpc.push(r.control_ns as f64 / 1e3);
        step.push((r.estimate_ns + r.control_ns) as f64 / 1e3);
        sqp_sum += u64::from(s.sqp_iterations);
        max_sqp = max_sqp.max(s.sqp_iterations);
        ipm_sum += u64::from(s.ipm_iterations);
        max_ipm = max_ipm.max(s.ipm_iterations);
        fallbacks += usize::from(matches!(s.status, SolveStatus::Fallback(_)));
        obstacles += r.outputs.active_obstacles;
        full += usize::from(r.outputs.active_obstacles == 10);
        last_index = r.outputs.status.waypoint_index;
    }
    let solves = nmpc.len();
    let per = |x: f64| {
        if solves == 0 {
            f64::NAN
        } else {
            x / solves as f64
        }
    };
    Ok(VariantResult {
        scenario,
        ticks,
        solves,
        nmpc: summarize(&mut nmpc),
        step: summarize(&mut step),
        mean_sqp: per(sqp_sum as f64),
        max_sqp,
        mean_ipm: per(ipm_sum as f64),
        max_ipm,
        fallbacks,
        mean_obstacles: per(obstacles as f64),
        full_obstacle_share: per(full as f64),
        waypoints_reached: last_index,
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
    let args: Vec<String> = std::env::args().skip(1).collect();
    let opts = match parse(&args) {
        Ok(o) => o,
        Err(e) => {
            eprintln!("nmpc-timing: {e}");
            return ExitCode::from(2);
        }
    };
    let mut results = Vec::new();
    for &s in &opts.scenarios {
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
