//! The far end of a benchmark channel, run as its own process (`bench-peer`): it opens its end,
//! prints `ready <address>`, then for each message records its one-way latency (arrival − the
//! sender's stamp) and sends an equal-sized echo carrying the same header, until the end message;
//! then it writes its histogram (HdrHistogram V2) and prints `done <received> <lost> <fifo>`
//! (`fifo` 1 if it ran SCHED_FIFO).
//!
//! The busy-polling reader sleeps after each message until a quarter period before the next is
//! due, and spins from there: a SCHED_FIFO thread that spun all the time would be stopped by the
//! kernel's real-time throttling (50 ms in every second by default) and would take its CPU from
//! everyone else. A message is never missed by this: it waits in the queue, and one that came
//! while the reader slept counts with its whole latency.

use std::io::Write;
use std::path::PathBuf;

use model::config::RtConfig;
use publishers::process::monotonic_ns;
use publishers::transport::RunId;
use rt_core::executive::{RtSetup, clock};

use super::channel::AnyEndpoint;
use super::endpoint::{Endpoint, TransportKind};
use super::iceoryx::Side;
use super::probe::{Probe, for_size};
use crate::histogram;

/// How long the peer waits for a message before it gives up on a silent sender.
const SILENCE_NS: u64 = 10_000_000_000;

/// The peer's orders, from its command line.
#[derive(Debug, Clone, PartialEq)]
pub struct PeerArgs {
    pub transport: TransportKind,
    /// Message size, bytes (one of [`SIZES`](super::probe::SIZES)).
    pub bytes: usize,
    /// The run whose iceoryx2 services the channel uses.
    pub run: RunId,
    /// Where Unix sockets live.
    pub socket_dir: PathBuf,
    /// The sender's address.
    pub sender: String,
    /// The CPU to pin to.
    pub cpu: usize,
    /// The sender's rate, Hz (when the next message is due).
    pub rate_hz: f64,
    /// Messages with a smaller sequence number are echoed but not recorded.
    pub warm_up: u64,
    /// Where the one-way histogram goes.
    pub histogram: PathBuf,
    /// Ask for SCHED_FIFO (at `rt.sched_priority`), as the sender does.
    pub fifo: bool,
    /// Priority and memory settings.
    pub rt: RtConfig,
}

/// What the peer saw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PeerCounts {
    /// Messages received (the end message not counted).
    pub received: u64,
    /// Messages never received: gaps in the sequence numbers.
    pub lost: u64,
    /// The peer ran SCHED_FIFO.
    pub sched_fifo: bool,
}

/// Runs the peer on the calling thread; `out` gets the `ready` and `done` lines.
pub fn run_peer(args: &PeerArgs, out: &mut impl Write) -> Result<PeerCounts, String> {
    let rt = RtConfig {
        cpu_affinity: vec![args.cpu],
        lock_memory: false,
        ..args.rt.clone()
    };
    let setup = if args.fifo {
        RtSetup::acquire(&rt)
    } else {
        RtSetup::acquire_sched_other(&rt)
    };
    let fifo = setup.grants().sched_fifo.granted;
    for_size!(args.bytes, echo(args, fifo, out))
}

fn echo<T: Probe>(args: &PeerArgs, fifo: bool, out: &mut impl Write) -> Result<PeerCounts, String> {
    let mut end = AnyEndpoint::<T>::open(args.transport, Side::Peer, &args.run, &args.socket_dir)?;
    end.connect(&args.sender)?;
    let say = |out: &mut dyn Write, line: String| {
        writeln!(out, "{line}")
            .and_then(|()| out.flush())
            .map_err(|e| format!("cannot talk to the sender: {e}"))
    };
    say(out, format!("ready {}", end.address()?))?;
    let mut one_way = histogram::new_histogram();
    let mut reply = Box::new(T::filled());
    let (mut received, mut lost, mut next_seq) = (0u64, 0u64, 0u64);
    let period_ns = (1e9 / args.rate_hz).round() as u64;
    let mut last_arrival: Option<u64> = None;
    loop {
        if let (TransportKind::IceoryxPoll, Some(at)) = (args.transport, last_arrival) {
            let _ = clock::sleep_until_ns(at + period_ns - period_ns / 4);
        }
        let Some(a) = end.receive(monotonic_ns() + SILENCE_NS)? else {
            return Err("the sender went silent".to_owned());
        };
        last_arrival = Some(a.at_ns);
        lost += a.header.seq.saturating_sub(next_seq);
        next_seq = a.header.seq + 1;
        if a.end {
            break;
        }
        received += 1;
        if a.header.seq >= args.warm_up {
            histogram::record(&mut one_way, a.at_ns.saturating_sub(a.header.stamp_ns));
        }
        *reply.header_mut() = a.header;
        end.send(&reply)?;
    }
    std::fs::write(&args.histogram, histogram::to_bytes(&one_way))
        .map_err(|e| format!("{}: {e}", args.histogram.display()))?;
    say(out, format!("done {received} {lost} {}", u8::from(fifo)))?;
    Ok(PeerCounts {
        received,
        lost,
        sched_fifo: fifo,
    })
}
