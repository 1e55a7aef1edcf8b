//! The measuring end of a benchmark channel: it starts the peer process, sends one message per
//! release of a fixed-rate schedule and waits for each echo until the next release, recording the
//! round trip (echo arrival − send stamp) and its own lateness against the schedule; then it
//! collects the peer's one-way histogram.
//!
//! Coordinated omission: the sender never waits for an echo past the next release, so a slow echo
//! does not delay or thin out later sends (a late echo is still matched by its sequence number and
//! recorded with its whole latency); echoes that never come are counted. A sender stall is not
//! hidden either: its lateness, including every release it skipped, is in `send_lateness`, and
//! the skipped releases are counted.

use std::io::{BufRead, BufReader};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use hdrhistogram::Histogram;
use model::config::RtConfig;
use publishers::Header;
use publishers::process::monotonic_ns;
use publishers::transport::RunId;
use rt_core::executive::privileges::Grants;
use rt_core::executive::{RtSetup, Schedule, clock};

use super::channel::AnyEndpoint;
use super::endpoint::{Endpoint, TransportKind};
use super::iceoryx::Side;
use super::probe::{Probe, for_size};
use crate::histogram;

/// How long after the last send the sender still waits for late echoes.
const LATE_ECHO_NS: u64 = 100_000_000;
/// How long the peer gets to start and to finish.
const PEER_PATIENCE: Duration = Duration::from_secs(20);

/// One channel to measure.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelSpec {
    pub transport: TransportKind,
    /// Message size, bytes.
    pub bytes: usize,
    /// Sends per second.
    pub rate_hz: f64,
    /// Messages recorded (after the warm-up).
    pub messages: u64,
    /// Messages sent first and not recorded (page faults, connections, caches).
    pub warm_up: u64,
    pub sender_cpu: usize,
    pub peer_cpu: usize,
    /// The `bench-peer` executable.
    pub peer: PathBuf,
    /// Scratch space for Unix sockets and the peer's histogram (short path: socket paths are
    /// limited to 107 bytes).
    pub work_dir: PathBuf,
    /// Both ends ask for SCHED_FIFO (at `rt.sched_priority`); never when they share a CPU, where a
    /// spinning SCHED_FIFO reader would keep the writer from ever running.
    pub fifo: bool,
    /// Priority and memory settings.
    pub rt: RtConfig,
}

/// What one channel measured.
#[derive(Debug, Clone)]
pub struct ChannelOutcome {
    /// Peer arrival − send stamp, ns.
    pub one_way: Histogram<u64>,
    /// Echo arrival − send stamp, ns.
    pub round_trip: Histogram<u64>,
    /// Sender wake-up − release, for every release (executed or skipped), ns.
    pub send_lateness: Histogram<u64>,
    /// Messages sent (warm-up included, the end message not).
    pub sent: u64,
    /// Echoes received.
    pub echoes: u64,
    /// Messages the peer received.
    pub peer_received: u64,
    /// Messages the peer never saw (sequence gaps).
    pub peer_lost: u64,
    /// The peer ran SCHED_FIFO.
    pub peer_sched_fifo: bool,
    /// Releases the sender skipped after overruns.
    pub skipped_sends: u64,
    /// The sender thread's real-time setup.
    pub grants: Grants,
}

/// Measures `spec` on a fresh thread (pinned, SCHED_FIFO if asked and granted) with the peer as
/// a child process.
pub fn measure(spec: &ChannelSpec) -> Result<ChannelOutcome, String> {
    std::thread::scope(|s| {
        s.spawn(|| for_size!(spec.bytes, measure_typed(spec)))
            .join()
            .map_err(|_| "the sender thread panicked".to_owned())?
    })
}

fn measure_typed<T: Probe>(spec: &ChannelSpec) -> Result<ChannelOutcome, String> {
    let rt = RtConfig {
        cpu_affinity: vec![spec.sender_cpu],
        lock_memory: false,
        ..spec.rt.clone()
    };
    let setup = if spec.fifo {
        RtSetup::acquire(&rt)
    } else {
        RtSetup::acquire_sched_other(&rt)
    };
    let run =
        RunId::unique(&format!("bench-{}", spec.transport.name())).map_err(|e| e.to_string())?;
    let result = with_peer::<T>(spec, &run, setup.grants().clone());
    let _ = publishers::transport::run_files::remove_run_files(&run);
    result
}

fn with_peer<T: Probe>(
    spec: &ChannelSpec,
    run: &RunId,
    grants: Grants,
) -> Result<ChannelOutcome, String> {
    std::fs::create_dir_all(&spec.work_dir)
        .map_err(|e| format!("{}: {e}", spec.work_dir.display()))?;
    let mut end = AnyEndpoint::<T>::open(spec.transport, Side::Sender, run, &spec.work_dir)?;
    let histogram_file = spec.work_dir.join("peer.hist");
    let _ = std::fs::remove_file(&histogram_file);
    let mut peer = Peer::start(spec, run, &end.address()?, &histogram_file)?;
    let address = peer.line("ready")?;
    end.connect(&address)?;
    let mut outcome = exchange(spec, &mut end, grants)?;
    let done = peer.line("done")?;
    peer.finish()?;
    let counts: Vec<u64> = done
        .split(' ')
        .map(str::parse)
        .collect::<Result<_, _>>()
        .map_err(|_| format!("bench-peer said `done {done}`"))?;
    let [received, lost, fifo] = counts[..] else {
        return Err(format!("bench-peer said `done {done}`"));
    };
    outcome.peer_received = received;
    outcome.peer_lost = lost;
    outcome.peer_sched_fifo = fifo == 1;
    let bytes =
        std::fs::read(&histogram_file).map_err(|e| format!("{}: {e}", histogram_file.display()))?;
    outcome.one_way = histogram::from_bytes(&bytes)?;
    let _ = std::fs::remove_file(&histogram_file);
    Ok(outcome)
}

/// The scheduled sends and the echoes.
fn exchange<T: Probe>(
    spec: &ChannelSpec,
    end: &mut AnyEndpoint<T>,
    grants: Grants,
) -> Result<ChannelOutcome, String> {
    let period_ns = (1e9 / spec.rate_hz).round() as u64;
    let total = spec.warm_up + spec.messages;
    let mut msg = Box::new(T::filled());
    let mut round_trip = histogram::new_histogram();
    let mut lateness = histogram::new_histogram();
    let (mut sent, mut echoes, mut skipped) = (0u64, 0u64, 0u64);
    let mut record_echo = |a: super::endpoint::Arrival, echoes: &mut u64| {
        *echoes += 1;
        if a.header.seq >= spec.warm_up {
            histogram::record(&mut round_trip, a.at_ns.saturating_sub(a.header.stamp_ns));
        }
    };
    let mut schedule = Schedule::new(clock::now_ns() + period_ns, period_ns);
    let mut skipped_before = 0;
    while sent < total {
        let k = schedule.next_index();
        let release = schedule.release_ns(k);
        let _ = clock::sleep_until_ns(release);
        let woke = clock::now_ns();
        if sent >= spec.warm_up {
            histogram::record(&mut lateness, woke.saturating_sub(release));
            for j in k - skipped_before..k {
                histogram::record(&mut lateness, woke - schedule.release_ns(j));
            }
            skipped += skipped_before;
        }
        *msg.header_mut() = Header {
            stamp_ns: monotonic_ns(),
            seq: sent,
        };
        end.send(&msg)?;
        sent += 1;
        let next_release = schedule.release_ns(k + 1);
        while let Some(a) = end.receive(next_release)? {
            let this_one = a.header.seq + 1 == sent;
            record_echo(a, &mut echoes);
            if this_one {
                break;
            }
        }
        skipped_before = schedule.after_tick(clock::now_ns()).skipped;
    }
    let last = monotonic_ns() + LATE_ECHO_NS;
    while echoes < sent {
        match end.receive(last)? {
            Some(a) => record_echo(a, &mut echoes),
            None => break,
        }
    }
    msg.set_end(true);
    *msg.header_mut() = Header {
        stamp_ns: monotonic_ns(),
        seq: sent,
    };
    end.send(&msg)?;
    Ok(ChannelOutcome {
        one_way: histogram::new_histogram(),
        round_trip,
        send_lateness: lateness,
        sent,
        echoes,
        peer_received: 0,
        peer_lost: 0,
        peer_sched_fifo: false,
        skipped_sends: skipped,
        grants,
    })
}

/// The peer process and its stdout.
struct Peer {
    child: Child,
    lines: BufReader<std::process::ChildStdout>,
}

impl Peer {
    fn start(
        spec: &ChannelSpec,
        run: &RunId,
        sender: &str,
        histogram: &std::path::Path,
    ) -> Result<Self, String> {
        let mut child = Command::new(&spec.peer)
            .args(["--transport", spec.transport.name()])
            .args(["--bytes", &spec.bytes.to_string()])
            .args(["--run-id", run.as_str()])
            .arg("--socket-dir")
            .arg(&spec.work_dir)
            .args(["--sender", sender])
            .args(["--cpu", &spec.peer_cpu.to_string()])
            .args(["--rate", &spec.rate_hz.to_string()])
            .args(["--fifo", if spec.fifo { "1" } else { "0" }])
            .args(["--warm-up", &spec.warm_up.to_string()])
            .arg("--histogram")
            .arg(histogram)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .spawn()
            .map_err(|e| format!("cannot start {}: {e}", spec.peer.display()))?;
        let stdout = child.stdout.take().expect("stdout is piped");
        Ok(Self {
            child,
            lines: BufReader::new(stdout),
        })
    }

    /// The rest of the peer's next line after `word `.
    fn line(&mut self, word: &str) -> Result<String, String> {
        let mut line = String::new();
        let n = self
            .lines
            .read_line(&mut line)
            .map_err(|e| format!("bench-peer: {e}"))?;
        let line = line.trim_end();
        match line.strip_prefix(word).and_then(|r| r.strip_prefix(' ')) {
            Some(rest) if n > 0 => Ok(rest.to_owned()),
            _ => {
                let status = self.child.wait().map_err(|e| e.to_string())?;
                Err(format!(
                    "bench-peer said {line:?} instead of `{word} …` and exited with {status}"
                ))
            }
        }
    }

    /// Waits for the peer to exit 0 (killing it after [`PEER_PATIENCE`]).
    fn finish(mut self) -> Result<(), String> {
        let start = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().map_err(|e| e.to_string())? {
                return if status.success() {
                    Ok(())
                } else {
                    Err(format!("bench-peer exited with {status}"))
                };
            }
            if start.elapsed() > PEER_PATIENCE {
                let _ = self.child.kill();
                let _ = self.child.wait();
                return Err("bench-peer did not exit".to_owned());
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }
}

impl Drop for Peer {
    fn drop(&mut self) {
        // A failure before `finish` must not leave the peer running.
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}
