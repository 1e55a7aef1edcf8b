//! `bench.json` and its Markdown summary (`bench.md`, and what `swivel bench` prints): one table
//! per benchmark, times in µs.

use std::fmt::Write;

use serde::Serialize;

use crate::e2e::E2eSection;
use crate::histogram::{Ratio, Summary};
use crate::ipc::IpcSection;
use crate::live::LiveSection;
use crate::loop_bench::LoopSection;
use crate::machine::Machine;
use crate::nmpc::NmpcSection;

/// The version of `bench.json`'s layout.
pub const FORMAT: u32 = 1;

/// Everything one `swivel bench` run measured; a part not run is `null`.
#[derive(Debug, Clone, Serialize)]
pub struct BenchReport {
    pub format: u32,
    /// `quick`, `short` or `long`.
    pub profile: &'static str,
    pub machine: Machine,
    /// Wall time of the whole run, s.
    pub wall_s: f64,
    pub ipc: Option<IpcSection>,
    #[serde(rename = "loop")]
    pub loop_: Option<LoopSection>,
    pub nmpc: Option<NmpcSection>,
    pub e2e: Option<E2eSection>,
    pub live: Option<LiveSection>,
}

fn us(v: Option<f64>) -> String {
    match v {
        Some(v) if v >= 100.0 => format!("{v:.0}"),
        Some(v) if v >= 10.0 => format!("{v:.1}"),
        Some(v) => format!("{v:.2}"),
        None => "–".to_owned(),
    }
}

fn ratio(v: Option<f64>) -> String {
    v.map_or("–".to_owned(), |r| format!("{r:.1}×"))
}

/// `p50 | p90 | p99 | p99.9 | max` cells.
fn cells(s: &Summary) -> String {
    format!(
        "{} | {} | {} | {} | {}",
        us(s.p50_us),
        us(s.p90_us),
        us(s.p99_us),
        us(s.p99_9_us),
        us(s.max_us)
    )
}

fn json_cells(v: &serde_json::Value) -> String {
    let f = |k: &str| us(v[k].as_f64());
    format!(
        "{} | {} | {} | {} | {}",
        f("p50_us"),
        f("p90_us"),
        f("p99_us"),
        f("p99_9_us"),
        f("max_us")
    )
}

fn ratio_cells(r: &Ratio) -> String {
    format!("{} | {}", ratio(r.p50), ratio(r.p99))
}

impl BenchReport {
    /// The Markdown summary.
    pub fn markdown(&self) -> String {
        let mut md = String::new();
        let _ = writeln!(
            md,
            "# swivel bench ({} profile)\n\nMachine: {}. Wall time {:.0} s. Times in µs.\n",
            self.profile,
            self.machine.describe(),
            self.wall_s
        );
        if let Some(ipc) = &self.ipc {
            let _ = writeln!(
                md,
                "## IPC, two processes ({} Hz, {} messages each after {} warm-up; sender on CPU {}, \
                 peer on CPU {}, {})\n",
                ipc.rate_hz,
                ipc.messages,
                ipc.warm_up,
                ipc.sender_cpu,
                ipc.peer_cpu,
                ipc.privileges.describe()
            );
            let _ = writeln!(
                md,
                "| transport | payload | one-way p50 | p90 | p99 | p99.9 | max | ×iox2 p50 | ×iox2 p99 \
                 | round-trip p50 | p90 | p99 | p99.9 | max | ×iox2 p50 | ×iox2 p99 | lost |"
            );
            let _ = writeln!(md, "|{}", "---|".repeat(17));
            for r in &ipc.results {
                let _ = writeln!(
                    md,
                    "| {} | {} B | {} | {} | {} | {} | {} |",
                    r.transport.name(),
                    r.payload_bytes,
                    cells(&r.one_way),
                    ratio_cells(&r.one_way_ratio_to_iceoryx2),
                    cells(&r.round_trip),
                    ratio_cells(&r.round_trip_ratio_to_iceoryx2),
                    r.peer_lost + (r.sent - r.echoes_received.min(r.sent))
                );
            }
            let _ = writeln!(md);
        }
        if let Some(l) = &self.loop_ {
            let _ = writeln!(
                md,
                "## Fixed-rate loop, wake-up latency against the schedule\n\n\
                 | rate | policy (granted) | load | ticks | p50 | p90 | p99 | p99.9 | max | misses | skipped |\n\
                 |---|---|---|---|---|---|---|---|---|---|---|"
            );
            for r in &l.results {
                let _ = writeln!(
                    md,
                    "| {} Hz | {} | {} | {} | {} | {} | {} |",
                    r.rate_hz,
                    r.privileges.describe(),
                    r.load.name(),
                    r.ticks,
                    cells(&r.wake),
                    r.deadline_misses,
                    r.skipped_releases
                );
            }
            let _ = writeln!(md);
        }
        if let Some(n) = &self.nmpc {
            let _ = writeln!(
                md,
                "## NMPC, control step per scenario variant (closed loop, {} s simulated each, CPU {})\n\n\
                 | scenario | solves | step p50 | p90 | p99 | p99.9 | max | NMPC p50 | p99 | SQP mean | fallbacks |\n\
                 |---|---|---|---|---|---|---|---|---|---|---|",
                n.duration_s, n.cpu
            );
            for v in &n.variants {
                let _ = writeln!(
                    md,
                    "| {} | {} | {} | {} | {} | {:.2} | {} |",
                    v.scenario,
                    v.solves,
                    cells(&v.control_step),
                    us(v.nmpc.p50_us),
                    us(v.nmpc.p99_us),
                    v.mean_sqp_iterations,
                    v.fallbacks
                );
            }
            let _ = writeln!(md);
        }
        if let Some(e) = &self.e2e {
            let _ = writeln!(
                md,
                "## End to end: sensor sample → command taken by the sim ({} s real time, three \
                 processes, {} commands, {} without a sample, {} not taken, {} restarts; rt-core {}, \
                 {} misses)\n\n\
                 | part | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|",
                e.duration_s,
                e.commands,
                e.commands_without_sample,
                e.commands_not_taken,
                e.restarts,
                if e.rt_core.best_effort {
                    "best effort"
                } else {
                    "real time"
                },
                e.rt_core.deadline_misses
            );
            let rows: [(&str, String); 8] = [
                ("e2e: sample → command taken", cells(&e.e2e)),
                (
                    "sample → tick (sensor IPC + wait for the tick)",
                    cells(&e.sensor_to_tick),
                ),
                (
                    "tick → taken (compute + command IPC + sim's 1 ms step)",
                    cells(&e.tick_to_sim),
                ),
                ("rt-core wake-up", json_cells(&e.rt_core.wake)),
                (
                    "rt-core tick (drain to publish)",
                    json_cells(&e.rt_core.tick),
                ),
                ("rt-core NMPC", json_cells(&e.rt_core.nmpc)),
                (
                    "rt-core age of imu/base at the drain",
                    json_cells(&e.rt_core.age_imu_base),
                ),
                (
                    "rt-core age of encoders/wheels at the drain",
                    json_cells(&e.rt_core.age_encoders_wheels),
                ),
            ];
            for (name, c) in rows {
                let _ = writeln!(md, "| {name} | {c} |");
            }
            let _ = writeln!(md);
        }
        if let Some(l) = &self.live {
            let received: u64 = l
                .with_client
                .foxglove_client
                .as_ref()
                .map_or(0, |c| c.messages.values().sum());
            let _ = writeln!(
                md,
                "## rt-core with and without a Foxglove client ({} s each, real time; the client \
                 received {received} messages on {} channels; p99 ratio wake-up {}, tick {})\n\n\
                 | rt-core | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|",
                l.with_client.duration_s,
                l.with_client
                    .foxglove_client
                    .as_ref()
                    .map_or(0, |c| c.messages.len()),
                l.wake_p99_ratio
                    .map_or("–".to_owned(), |r| format!("{r:.2}")),
                l.tick_p99_ratio
                    .map_or("–".to_owned(), |r| format!("{r:.2}"))
            );
            for (name, e) in [("without", &l.without_client), ("with", &l.with_client)] {
                let _ = writeln!(md, "| wake-up, {name} | {} |", json_cells(&e.rt_core.wake));
                let _ = writeln!(md, "| tick, {name} | {} |", json_cells(&e.rt_core.tick));
            }
            let _ = writeln!(md);
        }
        md
    }
}
