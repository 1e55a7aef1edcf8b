//! `swivel drill`: issue 18's fault drills on the real binaries ([`crate::drill`]): kill -9 and
//! SIGSTOP 2 s / 5 s of each process, lockstep and real time, `--runs` times each; prints a
//! Markdown table (or JSON) and writes `drills.json` into `--out`. Exit 0 when every drill
//! passed, 1 when one failed, 2 for bad arguments.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use serde::Serialize;

use super::run::sibling;
use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};
use crate::drill::{self, Drill, Fault, Outcome, Victim};

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Lockstep,
    Realtime,
    Both,
}

/// Fault drills: kill -9 and SIGSTOP 2 s / 5 s of each process, lockstep and real time
#[derive(clap::Args)]
pub struct Args {
    /// Repetitions of each drill
    #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(1..=100))]
    runs: u32,
    /// Simulated seconds of each run
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u64).range(8..=600))]
    duration: u64,
    /// Which executives
    #[arg(long, value_enum, default_value = "both")]
    mode: Mode,
    /// Only drills on this process (sim-bridge, rt-core, planner); repeatable
    #[arg(long, value_name = "NAME")]
    only: Vec<String>,
    /// The longest the robot may take to stand once its controller is gone, ms
    #[arg(long, default_value_t = 110.0)]
    stop_limit_ms: f64,
    /// Output directory (one run directory per drill, and drills.json); default runs/drill-<id>
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the outcomes as JSON on stdout instead of the table
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report<'a> {
    passed: usize,
    drills: usize,
    outcomes: &'a [Outcome],
}

pub fn run(args: &Args) -> ExitCode {
    let victims: Vec<Victim> = Victim::ALL
        .into_iter()
        .filter(|v| args.only.is_empty() || args.only.iter().any(|o| o == v.name()))
        .collect();
    if victims.is_empty() {
        say(&format!(
            "swivel drill: no process is named {:?}",
            args.only
        ));
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let modes: &[bool] = match args.mode {
        Mode::Lockstep => &[false],
        Mode::Realtime => &[true],
        Mode::Both => &[false, true],
    };
    let root = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("runs/drill-{}", std::process::id())));
    let route = root.join("route.toml");
    let prepared = std::fs::create_dir_all(&root)
        .and_then(|()| model::regular_file::write_regular(&route, drill::ROUTE));
    if let Err(e) = prepared {
        say(&format!(
            "swivel drill: cannot prepare {}: {e}",
            root.display()
        ));
        return ExitCode::from(EXIT_RUNTIME);
    }
    let swivel = match sibling("swivel") {
        Ok(p) => p,
        Err(e) => {
            say(&format!("swivel drill: {e}"));
            return ExitCode::from(EXIT_RUNTIME);
        }
    };
    let mut outcomes = Vec::new();
    for &realtime in modes {
        for &victim in &victims {
            for fault in Fault::ALL {
                for run in 0..args.runs {
                    let d = Drill {
                        realtime,
                        victim,
                        fault,
                        duration_s: args.duration,
                        at_s: 4,
                    };
                    let dir = drill::drill_dir(&root, &d, run);
                    let _ = std::fs::remove_dir_all(&dir);
                    let o = drill::run_drill(&swivel, &route, &dir, d, run, args.stop_limit_ms);
                    if !args.json {
                        say(&format!(
                            "swivel drill: {} {} {} #{run}: {}",
                            if realtime { "real time" } else { "lockstep" },
                            victim.name(),
                            fault.label(),
                            o.failure.as_deref().unwrap_or("ok")
                        ));
                    }
                    outcomes.push(o);
                }
            }
        }
    }
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    let report = Report {
        passed,
        drills: outcomes.len(),
        outcomes: &outcomes,
    };
    let json = serde_json::to_string_pretty(&report).unwrap_or_default();
    if let Err(e) = model::regular_file::write_regular(root.join("drills.json"), &json) {
        say(&format!("swivel drill: cannot write drills.json: {e}"));
        return ExitCode::from(EXIT_RUNTIME);
    }
    let mut out = std::io::stdout().lock();
    let written = if args.json {
        writeln!(out, "{json}")
    } else {
        write_table(&mut out, &outcomes)
    };
    if let Err(e) = written {
        say(&format!("swivel drill: cannot write the report: {e}"));
        return ExitCode::from(EXIT_RUNTIME);
    }
    if passed == outcomes.len() {
        ExitCode::SUCCESS
    } else {
        say(&format!(
            "swivel drill: {} of {} drills failed",
            outcomes.len() - passed,
            outcomes.len()
        ));
        ExitCode::from(EXIT_RUNTIME)
    }
}

/// One row per (mode, process, fault), over its runs.
fn write_table(out: &mut impl Write, outcomes: &[Outcome]) -> std::io::Result<()> {
    writeln!(
        out,
        "| executive | process | fault | passed | stood after (ms), max | recording lost (ms), max | last waypoint | left in /dev/shm | wall s, max |"
    )?;
    writeln!(out, "|---|---|---|---:|---:|---:|---|---:|---:|")?;
    let mut rows: Vec<Vec<&Outcome>> = Vec::new();
    for o in outcomes {
        let same = |r: &&Outcome| {
            r.drill.realtime == o.drill.realtime
                && r.drill.victim == o.drill.victim
                && r.drill.fault == o.drill.fault
        };
        match rows.iter_mut().find(|row| row.first().is_some_and(same)) {
            Some(row) => row.push(o),
            None => rows.push(vec![o]),
        }
    }
    for row in rows {
        let d = row[0].drill;
        let stood = row
            .iter()
            .filter_map(|o| o.stopped_after_ms)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        let lost = row
            .iter()
            .filter_map(|o| o.recording_lost_ms)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        let waypoints: Vec<String> = row
            .iter()
            .map(|o| o.last_waypoint.map_or("-".into(), |w| w.to_string()))
            .collect();
        writeln!(
            out,
            "| {} | {} | {} | {}/{} | {} | {} | {} | {} | {:.0} |",
            if d.realtime { "real time" } else { "lockstep" },
            d.victim.name(),
            d.fault.label(),
            row.iter().filter(|o| o.passed()).count(),
            row.len(),
            stood.map_or("-".into(), |v| format!("{v:.0}")),
            lost.map_or("-".into(), |v| format!("{v:.0}")),
            waypoints.join(", "),
            row.iter().map(|o| o.shm_left).sum::<usize>(),
            row.iter().map(|o| o.wall_s).fold(0.0, f64::max)
        )?;
    }
    Ok(())
}
