//! wire-probe: inspect swivel's wire from the command line.
//!
//! `wire-probe topics` prints every topic with its message size and the shared memory its services
//! reserve; `wire-probe shm` creates one publisher and one subscriber per topic and measures what
//! that really takes in /dev/shm; `wire-probe echo --from RUN --to RUN` republishes every message of
//! one run on another, byte for byte (the cross-process round-trip test uses it).

use std::process::ExitCode;
use std::time::{Duration, Instant};

use publishers::Message;
use publishers::topic::{self, Topic, all_topics};
use publishers::transport::ipc::{IpcPublisher, IpcSubscriber, IpcTransport};
use publishers::transport::{Publisher, RunId, Subscriber, Transport, TransportError};

/// Inspect swivel's wire: its topics, their shared memory, and an echo between two runs.
#[derive(clap::Parser)]
#[command(name = "wire-probe", version)]
struct Cli {
    #[command(subcommand)]
    command: Probe,
}

#[derive(clap::Subcommand)]
enum Probe {
    /// Print every topic with its message size and the shared memory its services reserve
    Topics,
    /// Create one publisher and one subscriber per topic and measure what that takes in /dev/shm
    Shm,
    /// Republish every message of one run on another, byte for byte
    Echo(EchoOpts),
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let cli = match publishers::process::parse_command_line::<Cli>("wire-probe") {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    let result = match cli.command {
        Probe::Topics => {
            print_topics();
            Ok(())
        }
        Probe::Shm => measure_shm(),
        Probe::Echo(opts) => echo(&opts),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("wire-probe: {e}");
            ExitCode::from(1)
        }
    }
}

fn print_topics() {
    println!(
        "{:<16} {:<22} {:>8} {:>8} {:>12}",
        "topic", "type", "bytes", "samples", "shm/pub"
    );
    let mut total = 0;
    for t in all_topics() {
        let reserved = t.payload_bytes_per_publisher();
        total += reserved;
        println!(
            "{:<16} {:<22} {:>8} {:>8} {:>12}",
            t.name,
            t.type_name,
            t.payload_size,
            t.sizing.samples_per_publisher(),
            reserved
        );
    }
    println!("payload shared memory, one publisher per topic: {total} bytes");
}

/// Bytes allocated to files in /dev/shm (st_blocks, i.e. pages actually touched) and their nominal
/// sizes.
fn shm_usage() -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    let mut used = 0;
    let mut nominal = 0;
    if let Ok(dir) = std::fs::read_dir("/dev/shm") {
        for entry in dir.flatten() {
            if let Ok(meta) = entry.metadata() {
                used += meta.blocks() * 512;
                nominal += meta.size();
            }
        }
    }
    (used, nominal)
}

fn measure_shm() -> Result<(), TransportError> {
    let run = RunId::unique("shm")?;
    let (used0, nominal0) = shm_usage();
    let transport = IpcTransport::new(&run, "swivel-wire-probe")?;
    let ports = open_all(&transport, &transport)?;
    let (used1, nominal1) = shm_usage();
    println!(
        "{} topics, one publisher + one subscriber each: /dev/shm grew by {} bytes nominal, {} bytes touched",
        ports.len(),
        nominal1.saturating_sub(nominal0),
        used1.saturating_sub(used0)
    );
    Ok(())
}

#[derive(clap::Args)]
struct EchoOpts {
    /// The run whose messages are read
    #[arg(long, value_name = "RUN", value_parser = |v: &str| RunId::new(v).map_err(|e| e.to_string()))]
    from: RunId,
    /// The run they are published on
    #[arg(long, value_name = "RUN", value_parser = |v: &str| RunId::new(v).map_err(|e| e.to_string()))]
    to: RunId,
    /// Stop after this many messages (default: no limit)
    #[arg(long, value_name = "N", default_value_t = usize::MAX, hide_default_value = true)]
    count: usize,
    /// Give up after this many seconds
    #[arg(long = "timeout-s", value_name = "S", default_value = "30", value_parser = timeout)]
    timeout: Duration,
    /// Keep the publishers alive until stdin closes: iceoryx2 drops a publisher's unread samples
    /// with the publisher, so a child that exited right after forwarding would race its reader
    #[arg(long)]
    hold: bool,
}

fn timeout(v: &str) -> Result<Duration, String> {
    v.parse::<f64>()
        .ok()
        .filter(|s| s.is_finite() && *s > 0.0 && *s <= 1e7)
        .map(Duration::from_secs_f64)
        .ok_or_else(|| format!("expects seconds in (0, 1e7], got {v:?}"))
}

/// A subscriber on one run and a publisher of the same topic on another.
trait Pump {
    /// Forwards what is waiting; returns how many messages.
    fn pump(&mut self) -> Result<usize, TransportError>;
}

struct Relay<T: Message> {
    from: IpcSubscriber<T>,
    to: IpcPublisher<T>,
}

impl<T: Message> Pump for Relay<T> {
    fn pump(&mut self) -> Result<usize, TransportError> {
        let mut n = 0;
        // Copy out, then send: the received sample is released before the next loan.
        while let Some(msg) = self.from.try_recv()? {
            self.to.send(&msg)?;
            n += 1;
        }
        Ok(n)
    }
}

fn relay<T: Message>(
    from: &IpcTransport,
    to: &IpcTransport,
    topic: Topic<T>,
) -> Result<Box<dyn Pump>, TransportError> {
    Ok(Box::new(Relay {
        from: from.subscriber(topic)?,
        to: to.publisher(topic)?,
    }))
}

fn open_all(from: &IpcTransport, to: &IpcTransport) -> Result<Vec<Box<dyn Pump>>, TransportError> {
    Ok(vec![
        relay(from, to, topic::IMU_BASE)?,
        relay(from, to, topic::IMU_CAMERA)?,
        relay(from, to, topic::ENCODERS_WHEELS)?,
        relay(from, to, topic::ENCODERS_CAMERA)?,
        relay(from, to, topic::SCAN)?,
        relay(from, to, topic::CAMERA)?,
        relay(from, to, topic::GROUND_TRUTH)?,
        relay(from, to, topic::CMD_MOTORS)?,
        relay(from, to, topic::STATE)?,
        relay(from, to, topic::CONTROL_STATUS)?,
        relay(from, to, topic::ODOM_ICP)?,
        relay(from, to, topic::LOC_FIX)?,
        relay(from, to, topic::PLAN)?,
        relay(from, to, topic::HEADINGS)?,
        relay(from, to, topic::OBSTACLES)?,
        relay(from, to, topic::DIAGNOSTICS)?,
    ])
}

fn echo(opts: &EchoOpts) -> Result<(), TransportError> {
    let from = IpcTransport::new(&opts.from, "swivel-echo-in")?;
    let to = IpcTransport::new(&opts.to, "swivel-echo-out")?;
    let mut pumps = open_all(&from, &to)?;
    // The parent waits for this line before it publishes: our subscribers exist from here on.
    println!("ready");
    let deadline = Instant::now() + opts.timeout;
    let mut forwarded = 0;
    while forwarded < opts.count {
        let mut n = 0;
        for p in &mut pumps {
            n += p.pump()?;
        }
        forwarded += n;
        if Instant::now() > deadline {
            eprintln!("echo: timed out after {forwarded} messages");
            break;
        }
        if n == 0 {
            std::thread::sleep(Duration::from_micros(200));
        }
    }
    println!("forwarded {forwarded}");
    if opts.hold {
        // Read until EOF: the parent closes our stdin once it has read everything (or dies).
        let _ = std::io::copy(&mut std::io::stdin().lock(), &mut std::io::sink());
    }
    Ok(())
}
