//! Overruns injected from the tick hook: a stall far longer than the 10 ms period is a deadline
//! miss with skipped releases and no burst; consecutive misses hold the last command, more stop
//! the robot, and one tick that meets its deadline recovers. The stalls are deterministic in count
//! (each is longer than the period), so only what they imply is asserted, never a timing.

use std::sync::atomic::AtomicBool;
use std::time::Duration;

mod executive_support;

use executive_support::{Driver, PlantFeed, start_pose};
use model::config::Config;
use publishers::msg::control::MotorCommand;
use publishers::transport::RunId;
use publishers::transport::local::LocalTransport;
use rt_core::executive::{ControlLoop, Mode, RunLimit, RunReport, TickRecord};
use rt_core::node::ControlNode;

const MS: u64 = 1_000_000;

/// What a run left.
struct Run {
    records: Vec<TickRecord>,
    /// Commands received on `cmd/motors`.
    wire: Vec<MotorCommand>,
    report: RunReport,
    /// Largest total tick time in the histogram, ns.
    tick_max: u64,
    /// Largest wake-up latency in the histogram, ns.
    wake_max: u64,
    period_ns: u64,
}

fn run(label: &str, ticks: u64, stalls: &[(u64, Duration)], closed_loop: bool) -> Run {
    let config = Config::default();
    let transport = LocalTransport::new(&RunId::new(label).unwrap());
    let node = ControlNode::new(&config, start_pose(), 0.0).unwrap();
    let mut control = ControlLoop::new(&config, node, &transport, None).unwrap();
    let feed = closed_loop.then(|| PlantFeed::new(&config, &transport));
    let mut driver = Driver::new(feed, ticks as usize).listening(&transport);
    driver.stalls = stalls.to_vec();
    let report = control.run(
        RunLimit {
            duration_ns: None,
            max_ticks: Some(ticks),
        },
        &AtomicBool::new(false),
        &mut driver,
    );
    Run {
        records: driver.records,
        wire: driver.wire,
        report,
        tick_max: control.latency().tick.max(),
        wake_max: control.latency().wake.max(),
        period_ns: control.settings().period_ns,
    }
}

/// Every tick runs at its release or at the first release after the previous tick ended: never
/// at a release that was already past (a burst), never skipping one that was still ahead.
fn assert_no_burst(records: &[TickRecord], period_ns: u64) {
    for w in records.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        assert_eq!(
            b.release_index,
            a.release_index + 1 + b.skipped_before,
            "tick {}: release indices do not account for the skipped releases",
            b.tick
        );
        assert!(
            b.wake_ns >= b.release_ns,
            "tick {} woke before its release",
            b.tick
        );
        assert_eq!(
            a.missed == 1,
            a.end_ns > a.release_ns + period_ns,
            "tick {}",
            a.tick
        );
        if b.skipped_before == 0 {
            assert!(
                a.end_ns <= b.release_ns,
                "tick {} ran for release {} that tick {} had already overrun",
                b.tick,
                b.release_index,
                a.tick
            );
        } else {
            assert!(
                b.release_ns > a.end_ns && b.release_ns - period_ns <= a.end_ns,
                "tick {}: release {} is not the first release after tick {} ended",
                b.tick,
                b.release_index,
                a.tick
            );
        }
    }
}

#[test]
fn a_50_ms_stall_is_a_miss_that_skips_releases_without_a_burst() {
    let stall_tick = 20;
    let Run {
        records,
        report,
        tick_max,
        wake_max,
        period_ns,
        ..
    } = run(
        "overrun",
        40,
        &[(stall_tick, Duration::from_millis(50))],
        false,
    );
    assert_eq!(period_ns, 10 * MS);
    let c = report.counters;
    assert!(c.deadline_misses >= 1, "{c:?}");
    assert!(c.skipped_releases >= 4, "{c:?}");
    assert!(
        tick_max >= 50 * MS,
        "largest tick in the histogram: {tick_max} ns"
    );
    // Each skipped release is recorded as waiting from its release to the next wake-up (no
    // coordinated omission): the first one waited at least 50 − 10 ms.
    assert!(
        wake_max >= 40 * MS,
        "largest wake-up latency: {wake_max} ns"
    );
    let stalled = &records[stall_tick as usize];
    let next = &records[stall_tick as usize + 1];
    assert_eq!(stalled.missed, 1);
    assert!(stalled.total_ns >= 50 * MS);
    assert!(next.skipped_before >= 4, "{next:?}");
    assert_no_burst(&records, period_ns);
    let recorded: u64 = records.iter().map(|r| r.skipped_before).sum();
    assert_eq!(recorded, c.skipped_releases);
    assert_eq!(
        records.iter().filter(|r| r.missed == 1).count() as u64,
        c.deadline_misses
    );
}

#[test]
fn consecutive_misses_hold_then_stop_and_a_met_deadline_recovers() {
    let config = Config::default();
    let (hold, stop) = (config.rt.miss_hold_count, config.rt.miss_safe_stop_count);
    assert_eq!((hold, stop), (3, 10));
    // Stall 12 ticks in a row once the robot is moving, each by more than two periods.
    let first = 80u64;
    let stalled = 12u64;
    let stalls: Vec<(u64, Duration)> = (first..first + stalled)
        .map(|t| (t, Duration::from_millis(25)))
        .collect();
    let Run {
        records,
        wire,
        report,
        period_ns,
        ..
    } = run("hold-stop", first + stalled + 30, &stalls, true);
    assert_no_burst(&records, period_ns);
    // One command per tick on the wire, exactly the recorded one, with this tick's header.
    assert_eq!(wire.len(), records.len());
    for (w, rec) in wire.iter().zip(&records) {
        let rates = [
            w.wheel_rates[0],
            w.wheel_rates[1],
            w.wheel_rates[2],
            w.joint_rate,
        ];
        assert_eq!(rates, rec.command, "tick {}", rec.tick);
        assert_eq!(w.header.seq, rec.tick + 1, "tick {}", rec.tick);
    }
    let r = |t: u64| &records[t as usize];
    let before = r(first - 1);
    assert_eq!(before.mode(), Mode::Normal);
    assert!(
        before.command.iter().any(|&w| w != 0.0),
        "the robot is not moving before the stalls: {before:?}"
    );
    let m0 = r(first).misses_before;
    for t in first..first + stalled {
        assert_eq!(r(t).missed, 1, "stalled tick {t} met its deadline");
        assert_eq!(r(t).misses_before, m0 + (t - first), "tick {t}");
    }
    // The last command published in normal mode, at each tick.
    let mut last_normal = records[..first as usize]
        .iter()
        .rev()
        .find(|r| r.mode() == Mode::Normal)
        .unwrap()
        .command;
    let mut seen = [false; 3];
    for t in first..records.len() as u64 {
        let rec = r(t);
        let expected = if rec.misses_before >= u64::from(stop) {
            Mode::SafeStop
        } else if rec.misses_before >= u64::from(hold) {
            Mode::Hold
        } else {
            Mode::Normal
        };
        assert_eq!(rec.mode(), expected, "tick {t}: {rec:?}");
        seen[rec.mode as usize] = true;
        match rec.mode() {
            Mode::Normal => last_normal = rec.command,
            Mode::Hold => assert_eq!(rec.command, last_normal, "tick {t} did not hold"),
            Mode::SafeStop => assert_eq!(rec.command, [0.0; 4], "tick {t} did not stop"),
        }
    }
    assert_eq!(seen, [true, true, true], "not every mode occurred");
    // The holds and stops the stalls force, whatever the misses before them.
    assert_eq!(r(first + u64::from(hold)).mode(), Mode::Hold);
    assert_eq!(r(first + u64::from(stop)).mode(), Mode::SafeStop);
    // Recovery: the tick after the first one that meets its deadline is normal again.
    let met = (first + stalled..records.len() as u64)
        .find(|&t| r(t).missed == 0)
        .expect("no tick met its deadline after the stalls");
    assert_eq!(
        r(met).mode(),
        Mode::SafeStop,
        "the first tick after the stalls"
    );
    assert_eq!(r(met + 1).mode(), Mode::Normal);
    let c = report.counters;
    assert!(c.hold_ticks >= u64::from(stop - hold));
    assert!(c.safe_stop_ticks > stalled - u64::from(stop));
    assert!(c.max_consecutive_misses >= stalled);
}
