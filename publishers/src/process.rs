//! What every swivel process shares besides the wire: the clock of a real-time run
//! (`CLOCK_MONOTONIC`, which every message of such a run is stamped with, and absolute sleeps on
//! it) and one stop flag raised by SIGINT and SIGTERM.

use std::sync::atomic::{AtomicBool, Ordering};

static STOP: AtomicBool = AtomicBool::new(false);

extern "C" fn request_stop(_signal: libc::c_int) {
    STOP.store(true, Ordering::Relaxed);
}

/// The process's stop flag: raised by SIGINT or SIGTERM once [`install_stop_handlers`] ran.
pub fn stop_flag() -> &'static AtomicBool {
    &STOP
}

/// Whether a stop was asked for.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Makes SIGINT and SIGTERM raise [`stop_flag`] instead of killing the process, so it can finish
/// its recordings. Without `SA_RESTART`: a sleep or a wait in progress returns early (EINTR), and
/// its loop looks at the flag.
pub fn install_stop_handlers() -> Result<(), String> {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: the handler only stores to an atomic, which is async-signal-safe; the sigaction
        // is zero-initialised and then filled.
        let rc = unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = request_stop as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut())
        };
        if rc != 0 {
            return Err(format!(
                "cannot install the handler of signal {signal}: {}",
                std::io::Error::last_os_error()
            ));
        }
    }
    Ok(())
}

/// Now on `CLOCK_MONOTONIC`, ns. `CLOCK_MONOTONIC` is slewed by NTP but never jumps, so an
/// input's age is a plain difference of stamps.
pub fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write; CLOCK_MONOTONIC exists on every Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    debug_assert_eq!(rc, 0, "clock_gettime(CLOCK_MONOTONIC) cannot fail");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// Sleeps until `CLOCK_MONOTONIC` reaches `deadline_ns` (`clock_nanosleep` with `TIMER_ABSTIME`,
/// so a late wake-up never shifts a schedule); returns at once if it already has. A signal ends
/// the sleep early with `Err(EINTR)`; any other failure gives its error number (there is none for
/// a valid deadline).
pub fn sleep_until_ns(deadline_ns: u64) -> Result<(), i32> {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    // SAFETY: `ts` is a valid timespec; the remainder pointer may be null with TIMER_ABSTIME.
    // It returns the error number rather than setting errno.
    let rc = unsafe {
        libc::clock_nanosleep(
            libc::CLOCK_MONOTONIC,
            libc::TIMER_ABSTIME,
            &ts,
            std::ptr::null_mut(),
        )
    };
    if rc == 0 { Ok(()) } else { Err(rc) }
}

/// Exit status for usage, configuration and input errors (DESIGN §9).
pub const EXIT_BAD_INPUT: u8 = 2;
/// Exit status for runtime failures (DESIGN §9).
pub const EXIT_RUNTIME: u8 = 1;

/// Why a process ends without doing its job: one line, and the exit status it means.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    pub code: u8,
    pub message: String,
}

/// A usage, configuration or input error (exit 2).
pub fn bad_input(message: impl ToString) -> Failure {
    Failure {
        code: EXIT_BAD_INPUT,
        message: message.to_string(),
    }
}

/// A runtime failure (exit 1).
pub fn runtime(message: impl ToString) -> Failure {
    Failure {
        code: EXIT_RUNTIME,
        message: message.to_string(),
    }
}

/// A `--duration` value: seconds in (0, 1e7] (about 115 days), for clap's `value_parser`.
pub fn parse_duration_seconds(v: &str) -> Result<f64, String> {
    v.parse::<f64>()
        .ok()
        .filter(|d| d.is_finite() && *d > 0.0 && *d <= 1e7)
        .ok_or_else(|| format!("expects seconds in (0, 1e7], got {v:?}"))
}

/// `--incarnation K` as every process of a run takes it (flattened into each binary's command
/// line): the launcher's restart count.
#[derive(clap::Args, Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct IncarnationArg {
    /// The launcher's restart count: K > 0 resumes from what the earlier incarnations recorded in
    /// --out, and names this incarnation's files NAME.K.* so the earlier ones are kept
    #[arg(
        long = "incarnation",
        value_name = "K",
        default_value_t = 0,
        allow_hyphen_values = true
    )]
    pub incarnation: u32,
}

/// The command line of process `name`, parsed by clap into `T`, with swivel's conventions: `--help`
/// and `--version` print and exit 0 (`Err(ExitCode::SUCCESS)`); any other error is one line,
/// `name: <what is wrong>`, on stderr and exit 2.
pub fn parse_command_line<T: clap::Parser>(name: &str) -> Result<T, std::process::ExitCode> {
    T::try_parse().map_err(|e| {
        use clap::error::ErrorKind;
        if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
            let _ = e.print();
            return std::process::ExitCode::SUCCESS;
        }
        // clap's message up to its usage lines, as one line.
        let text = e.to_string();
        let what: Vec<&str> = text
            .lines()
            .map(str::trim)
            .take_while(|l| !l.starts_with("Usage:") && !l.starts_with("For more information"))
            .filter(|l| !l.is_empty())
            .collect();
        let what = what.join(" ");
        eprintln!("{name}: {}", what.trim_start_matches("error: "));
        std::process::ExitCode::from(EXIT_BAD_INPUT)
    })
}

/// Ends process `name`: its summary line, or `name: <failure>`, on stderr, and the exit status.
pub fn exit_with(name: &str, result: Result<String, Failure>) -> std::process::ExitCode {
    crate::transport::run_files::clean_up_if_orphaned();
    match result {
        Ok(summary) => {
            eprintln!("{summary}");
            std::process::ExitCode::SUCCESS
        }
        Err(f) => {
            eprintln!("{name}: {}", f.message);
            std::process::ExitCode::from(f.code)
        }
    }
}

/// Makes everything this process creates from now on owner-only (umask 077: directories 0700,
/// files 0600), including iceoryx2's shared memory and its `.global_mgmt`, which it would
/// otherwise create 0666. Every swivel binary calls it first: a run directory holds the robot's
/// map and trajectory, and a shared machine's other users must not read or alter its recordings
/// or its channels (issue 18 item 7).
pub fn create_files_owner_only() {
    // SAFETY: umask only changes this process's file-creation mask; it cannot fail.
    unsafe {
        libc::umask(0o077);
    }
}
