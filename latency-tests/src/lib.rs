//! swivel's latency benchmarks (`swivel bench`): IPC between two processes on iceoryx2 and the
//! alternatives, the fixed-rate loop's wake-up jitter, the NMPC's timing in closed loop and the
//! sensor-to-command latency through the three real processes, reported with hdrhistogram
//! (`bench.json`, `.hgrm` percentile files, a Markdown table).
//!
//! - [`ipc`]: channels between this process and `bench-peer` on four transports
//! - [`wakeup`] and [`loop_bench`]: the cyclictest-style loop and its grid; [`hog`]: the load
//! - [`nmpc`]: rt-core's closed-loop timing harness per scenario variant
//! - [`e2e`]: `swivel run --realtime`, sample to command
//! - [`histogram`], [`machine`], [`report`], [`suite`]: the numbers, the machine, the outputs and
//!   the run of it all

pub mod e2e;
pub mod foxglove_client;
pub mod histogram;
pub mod hog;
pub mod ipc;
pub mod live;
pub mod loop_bench;
pub mod machine;
pub mod nmpc;
pub mod report;
pub mod suite;
pub mod wakeup;
