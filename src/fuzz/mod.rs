//! `swivel fuzz`: every reader of outside input given a seeded stream of mutated inputs, counting
//! what it accepts, what it rejects and why, and what makes it panic or hang (issue 18).
//!
//! A seeded mutation fuzzer rather than cargo-fuzz: cargo-fuzz needs a nightly toolchain and
//! libFuzzer, which this tree's machines (one stable toolchain) do not have, and a bounded,
//! reproducible run is what CI can hold anyway. The readers are the real ones, called as the
//! binaries call them; what coverage guidance would find, the seeds (valid inputs of every kind)
//! and the boundary values of [`mutate`] go after directly.

pub mod mutate;
pub mod targets;

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use serde::Serialize;

use mutate::Mutator;
use targets::Target;

/// An input that takes this long is a hang: the run stops, naming it.
pub const HANG: Duration = Duration::from_secs(10);

/// What one reader did with its inputs.
#[derive(Debug, Clone, Serialize)]
pub struct TargetReport {
    pub name: String,
    pub inputs: u64,
    pub accepted: u64,
    pub rejected: u64,
    /// Rejects by kind (the error's variant and field), every reject in one of them.
    pub rejects_by_kind: BTreeMap<String, u64>,
    pub panics: u64,
    /// Index of the first input that panicked (regenerate it with the same seed).
    pub first_panic: Option<u64>,
    /// The slowest input, µs.
    pub slowest_us: f64,
    /// Wall time over all inputs, s.
    pub seconds: f64,
}

/// A whole fuzzing run.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub seed: u64,
    pub inputs_per_target: u64,
    pub targets: Vec<TargetReport>,
    /// Peak resident memory of the process, MB.
    pub peak_rss_mb: f64,
}

impl Report {
    pub fn panics(&self) -> u64 {
        self.targets.iter().map(|t| t.panics).sum()
    }
}

/// Feeds `inputs` inputs to each of `targets`, from `seed`. A panicking input is caught and
/// counted (the panic message is not printed); an input still running after [`HANG`] ends the
/// process with exit 1 and a line naming the target and the input.
pub fn run(targets: &[Target], inputs: u64, seed: u64, mut progress: impl FnMut(&str)) -> Report {
    // Milliseconds since `epoch` at which the current input began, 0 when none runs.
    let epoch = Instant::now();
    let busy_since = Arc::new(AtomicU64::new(0));
    let current = Arc::new(std::sync::Mutex::new(String::new()));
    spawn_hang_watch(epoch, Arc::clone(&busy_since), Arc::clone(&current));

    let quiet = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut reports = Vec::with_capacity(targets.len());
    let mut input = Vec::new();
    for (number, target) in targets.iter().enumerate() {
        progress(&target.name);
        let mutator = Mutator::new(&target.seeds, target.shape, target.max_len);
        let key = seed ^ ((number as u64 + 1) << 40);
        let mut report = TargetReport {
            name: target.name.clone(),
            inputs,
            accepted: 0,
            rejected: 0,
            rejects_by_kind: BTreeMap::new(),
            panics: 0,
            first_panic: None,
            slowest_us: 0.0,
            seconds: 0.0,
        };
        let started = Instant::now();
        for i in 0..inputs {
            mutator.input(key, i, &mut input);
            if let Ok(mut c) = current.lock() {
                c.clear();
                c.push_str(&format!("{} input {i} (seed {seed})", target.name));
            }
            let t0 = Instant::now();
            busy_since.store((t0 - epoch).as_millis() as u64 + 1, Ordering::Relaxed);
            let verdict = catch_unwind(AssertUnwindSafe(|| (target.read)(&input)));
            let took = t0.elapsed();
            busy_since.store(0, Ordering::Relaxed);
            report.slowest_us = report.slowest_us.max(took.as_secs_f64() * 1e6);
            match verdict {
                Ok(Ok(())) => report.accepted += 1,
                Ok(Err(kind)) => {
                    report.rejected += 1;
                    *report.rejects_by_kind.entry(kind).or_default() += 1;
                }
                Err(_) => {
                    report.panics += 1;
                    report.first_panic.get_or_insert(i);
                }
            }
        }
        report.seconds = started.elapsed().as_secs_f64();
        reports.push(report);
    }
    std::panic::set_hook(quiet);
    Report {
        seed,
        inputs_per_target: inputs,
        targets: reports,
        peak_rss_mb: peak_rss_mb(),
    }
}

fn spawn_hang_watch(
    epoch: Instant,
    busy_since: Arc<AtomicU64>,
    current: Arc<std::sync::Mutex<String>>,
) {
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(200));
            let since = busy_since.load(Ordering::Relaxed);
            if since == 0 {
                continue;
            }
            let now = epoch.elapsed().as_millis() as u64 + 1;
            if now.saturating_sub(since) > HANG.as_millis() as u64 {
                let what = current.lock().map(|c| c.clone()).unwrap_or_default();
                crate::cli::say(&format!(
                    "swivel fuzz: {what} has run for {} s: a hang",
                    HANG.as_secs()
                ));
                std::process::exit(1);
            }
        }
    });
}

/// The process's peak resident set, MB (`getrusage`; 0 if it fails).
fn peak_rss_mb() -> f64 {
    // SAFETY: getrusage fills a zeroed struct it is given.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let rc = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut usage) };
    if rc == 0 {
        usage.ru_maxrss as f64 / 1024.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::mutate::Shape;
    use super::*;

    /// The harness itself: a reader that panics on some inputs is caught, counted and named.
    #[test]
    fn a_panicking_reader_is_counted_not_fatal() {
        let targets = vec![Target {
            name: "fragile".into(),
            seeds: vec![vec![1, 2, 3, 4]],
            shape: Shape::Bytes,
            max_len: 16,
            read: Box::new(|b| match b.first() {
                Some(0) => panic!("zero"),
                Some(1) => Ok(()),
                _ => Err("other".into()),
            }),
        }];
        let r = run(&targets, 2000, 3, |_| {});
        let t = &r.targets[0];
        assert!(t.panics > 0);
        assert_eq!(t.accepted + t.rejected + t.panics, 2000);
        assert_eq!(t.rejects_by_kind.get("other"), Some(&t.rejected));
        let first = t.first_panic.unwrap();
        let mut input = Vec::new();
        Mutator::new(&targets[0].seeds, Shape::Bytes, 16).input(3 ^ (1 << 40), first, &mut input);
        assert_eq!(
            input.first(),
            Some(&0),
            "the named input is the one that panicked"
        );
    }
}
