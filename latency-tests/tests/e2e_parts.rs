//! The end-to-end split of a command log: after the warm-up, each command answering a sample
//! gives e2e = taken − sample, sensor_to_tick = command stamp − sample and tick_to_sim = taken −
//! command stamp (so the two parts add up to the whole); commands without a sample and commands
//! the sim never took are counted, not recorded.

use latency_tests::e2e::command_latencies;
use sim_bridge::command_latency::CommandTaken;

fn row(received_ns: u64, command_stamp_ns: u64, source_stamp_ns: u64, seq: u64) -> CommandTaken {
    CommandTaken {
        received_ns,
        command_stamp_ns,
        source_stamp_ns,
        seq,
    }
}

#[test]
fn commands_split_into_their_parts_after_the_warm_up() {
    let rows = [
        // In the warm-up (first 1 ms): not recorded.
        row(1_000_000, 900_000, 800_000, 1),
        row(2_000_000, 1_900_000, 1_700_000, 2),
        // seq 3 was never taken.
        row(4_000_000, 3_950_000, 3_000_000, 4),
        // No sample that tick.
        row(5_000_000, 4_960_000, 0, 5),
        row(6_000_000, 5_990_000, 5_980_000, 6),
    ];
    let c = command_latencies(&rows, 1_000_000);
    assert_eq!(c.commands, 3);
    assert_eq!(c.without_sample, 1);
    assert_eq!(c.not_taken, 1);
    assert_eq!(c.e2e.len(), 3);
    // e2e 300, 1000, 20 µs; sensor_to_tick 200, 950, 10 µs; tick_to_sim 100, 50, 10 µs.
    let near =
        |h: &hdrhistogram::Histogram<u64>, ns: u64| h.equivalent(h.value_at_quantile(1.0), ns);
    assert!(near(&c.e2e, 1_000_000));
    assert!(c.e2e.equivalent(c.e2e.min(), 20_000));
    assert!(near(&c.sensor_to_tick, 950_000));
    assert!(c.sensor_to_tick.equivalent(c.sensor_to_tick.min(), 10_000));
    assert!(near(&c.tick_to_sim, 100_000));
    assert!(c.tick_to_sim.equivalent(c.tick_to_sim.min(), 10_000));
    let sum = |h: &hdrhistogram::Histogram<u64>| h.mean() * h.len() as f64;
    let whole = sum(&c.e2e);
    let parts = sum(&c.sensor_to_tick) + sum(&c.tick_to_sim);
    assert!((whole - parts).abs() <= whole * 2e-3, "{whole} vs {parts}");
}

#[test]
fn an_empty_log_records_nothing() {
    let c = command_latencies(&[], 0);
    assert_eq!((c.commands, c.without_sample, c.not_taken), (0, 0, 0));
    assert!(c.e2e.is_empty());
}
