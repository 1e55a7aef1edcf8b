//! `swivel sweep`: the paper's experiment grid, worlds × scenarios × trials, each trial one
//! `swivel explore` run (seed = trial index) in its own directory `OUT/<world>/<scenario>/
//! trial-<NN>/`, `--jobs` at a time, with a progress bar.
//!
//! Resumable: a trial whose directory holds `summary.json` (the last file a run writes) is done
//! and skipped; an unfinished one is run again from scratch. Every trial is independent, so
//! `--shard I/N` takes every N-th trial of the grid (in world, scenario, trial order) starting at
//! the I-th: N machines (a Slurm array, GNU parallel) each run one shard into their own or a
//! shared directory, and `swivel report DIR...` merges them.
//!
//! Each trial runs as a child process of this same binary, so a crash or a hang of one run
//! cannot take the sweep down and the trials share no state. Its stdout and stderr go to
//! `explore.log` in its directory.

use std::collections::BTreeSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use eval::trial::{COMPLETE_FILE, TRIAL_FILE, TrialSpec};
use model::config::Scenario;
use serde::Serialize;

use super::scene::SceneArgs;
use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};

/// Run the paper's experiment grid: worlds × scenarios × trials, resumable and shardable
#[derive(clap::Args)]
pub struct Args {
    /// Worlds, comma-separated: a shipped name or a map_server YAML, each optionally with its
    /// start pose as NAME@X,Y,YAW
    #[arg(
        long,
        value_name = "W1,W2",
        required = true,
        allow_hyphen_values = true
    )]
    worlds: String,
    /// `all` or a comma-separated list of a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc
    #[arg(long, value_name = "all|LIST", default_value = "all")]
    scenarios: String,
    /// Trials per world and scenario (seeds 0..N)
    #[arg(long, value_name = "N", default_value_t = 20)]
    trials: u32,
    /// Simulated seconds per trial
    #[arg(
        long,
        value_name = "S",
        default_value_t = 600.0,
        allow_negative_numbers = true
    )]
    duration: f64,
    /// Trials run at once; default: the number of CPUs
    #[arg(long, value_name = "J")]
    jobs: Option<usize>,
    /// The sweep's directory
    #[arg(long, value_name = "DIR", required = true)]
    out: PathBuf,
    /// Run only shard I of N (1-based): every N-th trial of the grid, starting at the I-th
    #[arg(long, value_name = "I/N", default_value = "1/1")]
    shard: String,
    /// Section or scenario files passed to every trial (as `swivel explore --config`)
    #[arg(long = "config", value_name = "FILE")]
    configs: Vec<PathBuf>,
    /// Keep each trial's control recording (`control.mcap`, ~100 MB per 600 s trial)
    #[arg(long)]
    record: bool,
    /// Print the outcome as one JSON object on stdout
    #[arg(long)]
    json: bool,
}

/// One world of the sweep as given.
#[derive(Debug, Clone)]
struct WorldSpec {
    label: String,
    source: String,
    start: Option<String>,
    start_pose: Option<[f64; 3]>,
}

/// A trial to run: its spec and where.
#[derive(Debug, Clone)]
struct Job {
    spec: TrialSpec,
    start: Option<String>,
    dir: PathBuf,
}

/// What `--json` prints.
#[derive(Debug, Serialize)]
struct Outcome {
    out: String,
    shard: [usize; 2],
    /// Trials in this shard.
    trials: usize,
    /// Already complete before this call.
    skipped: usize,
    ran: usize,
    failed: Vec<String>,
    wall_s: f64,
}

pub fn run(args: &Args) -> ExitCode {
    let jobs = match plan(args) {
        Ok(j) => j,
        Err(message) => {
            say(&format!("swivel sweep: {message}"));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let (shard, of) = parse_shard(&args.shard).unwrap_or((1, 1));
    let exe = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            say(&format!("swivel sweep: cannot locate swivel: {e}"));
            return ExitCode::from(EXIT_RUNTIME);
        }
    };
    let started = Instant::now();
    let (done, todo): (Vec<Job>, Vec<Job>) = jobs
        .into_iter()
        .partition(|j| j.dir.join(COMPLETE_FILE).is_file());
    let total = done.len() + todo.len();
    let workers = args
        .jobs
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
        .clamp(1, 64)
        .min(todo.len().max(1));
    say(&format!(
        "swivel sweep: shard {shard}/{of}: {total} trials, {} already complete, {} to run on {workers} jobs -> {}",
        done.len(),
        todo.len(),
        args.out.display()
    ));

    let bar = indicatif::ProgressBar::new(todo.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} trials  {elapsed_precise} elapsed, ETA {eta_precise}  {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let next = AtomicUsize::new(0);
    let failed = Mutex::new(Vec::<String>::new());
    let finished = AtomicUsize::new(0);
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let k = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = todo.get(k) else { break };
                    let t0 = Instant::now();
                    let result = run_trial(&exe, job, args);
                    let n = finished.fetch_add(1, Ordering::Relaxed) + 1;
                    let name = format!(
                        "{}/{}/trial-{:02}",
                        job.spec.world, job.spec.scenario, job.spec.trial
                    );
                    let line = match &result {
                        Ok(()) => format!(
                            "swivel sweep: [{n}/{}] {name} done in {:.0} s",
                            todo.len(),
                            t0.elapsed().as_secs_f64()
                        ),
                        Err(e) => format!("swivel sweep: [{n}/{}] {name} FAILED: {e}", todo.len()),
                    };
                    if result.is_err() {
                        failed.lock().unwrap_or_else(|p| p.into_inner()).push(name);
                    }
                    if bar.is_hidden() {
                        say(&line);
                    } else {
                        bar.println(line);
                    }
                    bar.inc(1);
                }
            });
        }
    });
    bar.finish_and_clear();
    let mut failed = failed.into_inner().unwrap_or_else(|p| p.into_inner());
    failed.sort();
    let outcome = Outcome {
        out: args.out.display().to_string(),
        shard: [shard, of],
        trials: total,
        skipped: done.len(),
        ran: todo.len() - failed.len(),
        failed,
        wall_s: started.elapsed().as_secs_f64(),
    };
    say(&format!(
        "swivel sweep: {} ran, {} skipped (complete), {} failed in {:.0} s -> {}",
        outcome.ran,
        outcome.skipped,
        outcome.failed.len(),
        outcome.wall_s,
        outcome.out
    ));
    if args.json {
        let line = serde_json::to_string(&outcome).unwrap_or_default();
        let _ = writeln!(std::io::stdout().lock(), "{line}");
    }
    if outcome.failed.is_empty() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(EXIT_RUNTIME)
    }
}

/// Checks every argument and lists this shard's trials.
fn plan(args: &Args) -> Result<Vec<Job>, String> {
    let (shard, of) = parse_shard(&args.shard)?;
    if args.trials == 0 {
        return Err("--trials must be at least 1".to_owned());
    }
    if args.jobs == Some(0) {
        return Err("--jobs must be at least 1".to_owned());
    }
    let scenarios: Vec<Scenario> = if args.scenarios == "all" {
        Scenario::ALL.to_vec()
    } else {
        let mut list = Vec::new();
        for name in args.scenarios.split(',').map(str::trim) {
            let s = Scenario::from_name(name).ok_or_else(|| {
                format!("--scenarios: unknown scenario {name:?} (a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc or all)")
            })?;
            if list.contains(&s) {
                return Err(format!("--scenarios: {name} given twice"));
            }
            list.push(s);
        }
        list
    };
    let mut worlds = Vec::new();
    let mut labels = BTreeSet::new();
    for item in args.worlds.split(',').map(str::trim) {
        // X,Y,YAW also holds commas: an item without '@' that parses as a number belongs to the
        // start pose of the world before it.
        if let Some(last) = worlds.last_mut().filter(|_| item.parse::<f64>().is_ok()) {
            let w: &mut WorldSpec = last;
            if let Some(start) = &mut w.start {
                start.push(',');
                start.push_str(item);
                continue;
            }
        }
        if item.is_empty() {
            return Err("--worlds: empty world name".to_owned());
        }
        let (source, start) = match item.split_once('@') {
            Some((s, p)) => (s.to_owned(), Some(p.to_owned())),
            None => (item.to_owned(), None),
        };
        let label = Path::new(&source)
            .file_stem()
            .map_or_else(|| source.clone(), |s| s.to_string_lossy().into_owned());
        if !labels.insert(label.clone()) {
            return Err(format!(
                "--worlds: two worlds are both labelled {label:?}; their trials would share directories"
            ));
        }
        worlds.push(WorldSpec {
            label,
            source,
            start,
            start_pose: None,
        });
    }
    // Every world, start and scenario must load before anything runs.
    for w in &mut worlds {
        for s in &scenarios {
            let scene = SceneArgs {
                world: w.source.clone(),
                start: w.start.clone(),
                scenario: s.name().to_owned(),
                configs: args.configs.clone(),
                seed: 0,
                duration: args.duration,
                route: None,
            }
            .resolve()
            .map_err(|e| format!("{} ({}): {e}", w.source, s.name()))?;
            if w.start.is_some() {
                w.start_pose = Some([scene.start.x, scene.start.y, scene.start.yaw]);
            }
        }
    }
    let mut jobs = Vec::new();
    let mut index = 0usize;
    for w in &worlds {
        for s in &scenarios {
            for trial in 0..args.trials {
                if index % of == shard - 1 {
                    let spec = TrialSpec {
                        world: w.label.clone(),
                        world_source: w.source.clone(),
                        start: w.start_pose,
                        scenario: s.name().to_owned(),
                        trial,
                        seed: u64::from(trial),
                        duration_s: args.duration,
                    };
                    let dir = spec.dir_in(&args.out);
                    jobs.push(Job {
                        spec,
                        start: w.start.clone(),
                        dir,
                    });
                }
                index += 1;
            }
        }
    }
    Ok(jobs)
}

/// `I/N` with 1 ≤ I ≤ N.
fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard expects I/N with 1 <= I <= N, got {text:?}");
    let (i, n) = text.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Runs one trial: a fresh directory, `trial.json`, then `swivel explore` into it.
fn run_trial(exe: &Path, job: &Job, args: &Args) -> Result<(), String> {
    // A directory without summary.json is an interrupted run: start it again from nothing.
    if job.dir.exists() {
        std::fs::remove_dir_all(&job.dir)
            .map_err(|e| format!("cannot clear {}: {e}", job.dir.display()))?;
    }
    std::fs::create_dir_all(&job.dir)
        .map_err(|e| format!("cannot create {}: {e}", job.dir.display()))?;
    let spec = job.spec.to_json().map_err(|e| e.to_string())?;
    model::regular_file::write_regular(job.dir.join(TRIAL_FILE), spec + "\n")
        .map_err(|e| format!("cannot write {}: {e}", job.dir.join(TRIAL_FILE).display()))?;
    let log_path = job.dir.join("explore.log");
    let log = model::regular_file::create_regular(&log_path)
        .map_err(|e| format!("cannot create {}: {e}", log_path.display()))?;
    let log_err = log
        .try_clone()
        .map_err(|e| format!("{}: {e}", log_path.display()))?;
    let mut command = Command::new(exe);
    command
        .arg("explore")
        .args(["--world", &job.spec.world_source])
        .args(["--scenario", &job.spec.scenario])
        .args(["--seed", &job.spec.seed.to_string()])
        .args(["--duration", &job.spec.duration_s.to_string()])
        .arg("--out")
        .arg(&job.dir);
    if let Some(start) = &job.start {
        command.arg(format!("--start={start}"));
    }
    for c in &args.configs {
        command.arg("--config").arg(c);
    }
    if !args.record {
        command.arg("--no-record");
    }
    let status = command
        .stdin(Stdio::null())
        .stdout(log)
        .stderr(log_err)
        .status()
        .map_err(|e| format!("cannot start {}: {e}", exe.display()))?;
    if status.success() && job.dir.join(COMPLETE_FILE).is_file() {
        Ok(())
    } else {
        Err(format!("{status}; see {}", log_path.display()))
    }
}
