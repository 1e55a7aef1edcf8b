//! The `ipc` benchmark: one-way and round-trip latency between two processes, for each payload
//! size and transport in the same run, with the same pinning (sender on one CPU, peer on another),
//! the same priority (SCHED_FIFO where granted, else SCHED_OTHER with 1 ns timer slack, for both
//! ends and every transport; SCHED_OTHER when only one CPU is there to share) and the same send
//! rate; and each alternative's percentiles as a ratio
//! of iceoryx2's (busy-poll, swivel's path).

pub mod channel;
pub mod endpoint;
pub mod iceoryx;
pub mod peer;
pub mod probe;
pub mod sender;
pub mod socket;

use std::path::PathBuf;

use model::config::RtConfig;
use rt_core::executive::privileges::Grants;
use serde::Serialize;

pub use endpoint::TransportKind;
pub use sender::{ChannelOutcome, ChannelSpec, measure};

use crate::histogram::{HgrmSet, Ratio, Summary};

/// What to run.
#[derive(Debug, Clone, PartialEq)]
pub struct IpcOptions {
    pub rate_hz: f64,
    /// Messages recorded per channel.
    pub messages: u64,
    /// Messages sent before them, not recorded.
    pub warm_up: u64,
    pub transports: Vec<TransportKind>,
    /// Message sizes, bytes.
    pub sizes: Vec<usize>,
    pub sender_cpu: usize,
    pub peer_cpu: usize,
    /// The `bench-peer` executable.
    pub peer: PathBuf,
    /// Scratch space (Unix sockets, the peer's histogram).
    pub work_dir: PathBuf,
    pub rt: RtConfig,
}

/// One transport at one size.
#[derive(Debug, Clone, Serialize)]
pub struct ChannelResult {
    pub transport: TransportKind,
    pub payload_bytes: usize,
    pub one_way: Summary,
    pub round_trip: Summary,
    /// This transport's percentiles ÷ iceoryx2-poll's at the same size.
    pub one_way_ratio_to_iceoryx2: Ratio,
    pub round_trip_ratio_to_iceoryx2: Ratio,
    /// The sender's wake-up lateness against its schedule (every release, skipped ones too).
    pub send_lateness: Summary,
    /// Messages sent, the warm-up included.
    pub sent: u64,
    pub echoes_received: u64,
    pub peer_received: u64,
    /// Messages the peer never saw (sequence gaps).
    pub peer_lost: u64,
    pub skipped_sends: u64,
    /// The peer ran SCHED_FIFO (the sender's grants are the section's `privileges`).
    pub peer_sched_fifo: bool,
}

/// The `ipc` section of `bench.json`.
#[derive(Debug, Clone, Serialize)]
pub struct IpcSection {
    pub rate_hz: f64,
    pub messages: u64,
    pub warm_up: u64,
    pub sender_cpu: usize,
    pub peer_cpu: usize,
    /// The sender thread's real-time setup (the peer's is the same request).
    pub privileges: Grants,
    pub results: Vec<ChannelResult>,
}

/// Runs every transport at every size; `progress` hears about each channel as it starts.
pub fn run(
    options: &IpcOptions,
    hgrm: &mut HgrmSet,
    progress: &mut (dyn FnMut(&str) + Send),
) -> Result<IpcSection, String> {
    let mut results = Vec::new();
    let mut privileges = None;
    for &bytes in &options.sizes {
        let mut at_size: Vec<ChannelResult> = Vec::new();
        for &transport in &options.transports {
            progress(&format!("ipc: {} {bytes} B", transport.name()));
            let spec = ChannelSpec {
                transport,
                bytes,
                rate_hz: options.rate_hz,
                messages: options.messages,
                warm_up: options.warm_up,
                sender_cpu: options.sender_cpu,
                peer_cpu: options.peer_cpu,
                peer: options.peer.clone(),
                work_dir: options.work_dir.clone(),
                fifo: options.sender_cpu != options.peer_cpu,
                rt: options.rt.clone(),
            };
            let o =
                measure(&spec).map_err(|e| format!("ipc {} {bytes} B: {e}", transport.name()))?;
            let name = format!("ipc-{}-{bytes}", transport.name());
            privileges.get_or_insert(o.grants.clone());
            at_size.push(ChannelResult {
                transport,
                payload_bytes: bytes,
                one_way: hgrm.add(&format!("{name}-one-way"), o.one_way),
                round_trip: hgrm.add(&format!("{name}-round-trip"), o.round_trip),
                one_way_ratio_to_iceoryx2: Ratio::default(),
                round_trip_ratio_to_iceoryx2: Ratio::default(),
                send_lateness: hgrm.add(&format!("{name}-send-lateness"), o.send_lateness),
                sent: o.sent,
                echoes_received: o.echoes,
                peer_received: o.peer_received,
                peer_lost: o.peer_lost,
                skipped_sends: o.skipped_sends,
                peer_sched_fifo: o.peer_sched_fifo,
            });
        }
        let base = at_size
            .iter()
            .find(|r| r.transport == TransportKind::IceoryxPoll)
            .map(|r| (r.one_way.clone(), r.round_trip.clone()));
        if let Some((one_way, round_trip)) = base {
            for r in &mut at_size {
                r.one_way_ratio_to_iceoryx2 = Ratio::between(&r.one_way, &one_way);
                r.round_trip_ratio_to_iceoryx2 = Ratio::between(&r.round_trip, &round_trip);
            }
        }
        results.extend(at_size);
    }
    Ok(IpcSection {
        rate_hz: options.rate_hz,
        messages: options.messages,
        warm_up: options.warm_up,
        sender_cpu: options.sender_cpu,
        peer_cpu: options.peer_cpu,
        privileges: privileges.ok_or("no channel to measure")?,
        results,
    })
}
