//! The loop benchmark does not hide a stall: a tick that takes 5 ms at 1 kHz is a deadline miss,
//! the releases it overran are skipped and counted, and each of them is in the wake-up histogram
//! with its own lateness, so the maximum shows the stall (coordinated omission). Bounds follow
//! from the injected stall alone, never from how fast the machine is.

use latency_tests::wakeup::{Load, LoopSpec, Policy, run_loop};
use model::config::Config;

const STALL_TICK: u64 = 10;
const STALL: std::time::Duration = std::time::Duration::from_millis(5);

fn spec(load: Load) -> LoopSpec {
    LoopSpec {
        rate_hz: 1000.0,
        policy: Policy::Other,
        load,
        ticks: 40,
        cpu: 0,
        hog_cpu: 0,
        rt: Config::default().rt,
    }
}

#[test]
fn an_injected_5_ms_stall_is_a_miss_with_skipped_releases_and_the_max_latency() {
    let o = run_loop(&spec(Load::Idle), |tick| {
        if tick == STALL_TICK {
            std::thread::sleep(STALL);
        }
    });
    assert_eq!(o.ticks, 40);
    assert!(o.deadline_misses >= 1, "{o:?}");
    // The tick released at r ends after r + 5 ms, so releases r + 1 ms … r + 5 ms are past.
    assert!(o.skipped_releases >= 5, "{o:?}");
    assert_eq!(o.releases(), o.ticks + o.skipped_releases);
    assert_eq!(
        o.wake.len(),
        o.releases(),
        "every release is in the histogram"
    );
    // The first skipped release is served at r + 6 ms at the earliest: 5 ms late.
    assert!(o.wake.max() >= 4_990_000, "max {} ns", o.wake.max());
    assert!(!o.grants.sched_fifo.requested);
    assert!(o.grants.timer_slack_1ns);
}

#[test]
fn without_a_stall_every_release_is_still_recorded_once() {
    let o = run_loop(&spec(Load::Hog), |_| {});
    assert_eq!(o.ticks, 40);
    assert_eq!(o.wake.len(), o.releases());
    assert!(o.grants.cpu_affinity.requested);
}
