//! The real-time setup of the loop thread: SCHED_FIFO at the configured priority (through
//! `thread-priority`), `mlockall(MCL_CURRENT | MCL_FUTURE)`, pinning to the configured CPUs, and a
//! 1 ns timer slack. Each refused privilege is one line on stderr and makes the run best-effort
//! (reference §2.3: ros2_control's graceful fallback); the loop runs anyway.
//!
//! Call it on the loop thread once every port, buffer and helper thread exists: threads inherit
//! the scheduling policy of the thread that creates them, and `MCL_CURRENT` locks only what is
//! mapped. Dropping the [`RtSetup`] puts the thread's policy, affinity and slack back and unlocks
//! memory it locked, so a test thread leaves as it came.

use model::config::RtConfig;
use serde::Serialize;
use thread_priority::{
    RealtimeThreadSchedulePolicy, ThreadPriority, ThreadPriorityValue, ThreadSchedulePolicy,
    set_thread_priority_and_policy, thread_native_id,
};

/// One privilege: asked for, and what the kernel said.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Privilege {
    /// The configuration asked for it.
    pub requested: bool,
    /// It is in force.
    pub granted: bool,
    /// Why it was refused.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl Privilege {
    fn not_requested() -> Self {
        Self {
            requested: false,
            granted: false,
            error: None,
        }
    }

    fn outcome(result: Result<(), String>) -> Self {
        match result {
            Ok(()) => Self {
                requested: true,
                granted: true,
                error: None,
            },
            Err(e) => Self {
                requested: true,
                granted: false,
                error: Some(e),
            },
        }
    }

    /// Asked for and not granted.
    pub fn refused(&self) -> bool {
        self.requested && !self.granted
    }
}

/// What the real-time setup obtained.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Grants {
    /// SCHED_FIFO at [`priority`](Self::priority) (requested unless
    /// [`RtSetup::acquire_sched_other`]).
    pub sched_fifo: Privilege,
    /// The configured SCHED_FIFO priority.
    pub priority: u32,
    /// `mlockall(MCL_CURRENT | MCL_FUTURE)` (requested by `rt.lock_memory`).
    pub mlockall: Privilege,
    /// Pinning to [`cpus`](Self::cpus) (requested when `rt.cpu_affinity` is not empty).
    pub cpu_affinity: Privilege,
    /// The configured CPUs.
    pub cpus: Vec<usize>,
    /// The thread's timer slack is 1 ns (it matters only without SCHED_FIFO, and needs no
    /// privilege).
    pub timer_slack_1ns: bool,
}

impl Grants {
    /// Some privilege the configuration asked for was refused: the run's latencies are not
    /// real-time numbers and must not be compared with ones that are.
    pub fn best_effort(&self) -> bool {
        self.sched_fifo.refused() || self.mlockall.refused() || self.cpu_affinity.refused()
    }

    /// `SCHED_FIFO 80 + mlockall + cpu [1]`, or `SCHED_OTHER (best effort)`, for a summary line.
    pub fn describe(&self) -> String {
        let mut s = if self.sched_fifo.granted {
            format!("SCHED_FIFO {}", self.priority)
        } else {
            "SCHED_OTHER".to_owned()
        };
        if self.mlockall.granted {
            s.push_str(" + mlockall");
        }
        if self.cpu_affinity.granted {
            s.push_str(&format!(" + cpu {:?}", self.cpus));
        }
        s.push_str(if self.best_effort() {
            " (best effort)"
        } else {
            " (real time)"
        });
        s
    }
}

/// The thread's state before the setup.
struct Saved {
    policy: libc::c_int,
    param: libc::sched_param,
    affinity: Option<libc::cpu_set_t>,
    timer_slack: Option<libc::c_ulong>,
}

/// The loop thread in its real-time configuration; dropping it restores the thread.
pub struct RtSetup {
    grants: Grants,
    saved: Saved,
}

impl RtSetup {
    /// Applies `config` to the calling thread (and `mlockall` to the process), printing one line
    /// on stderr per refused privilege.
    pub fn acquire(config: &RtConfig) -> Self {
        Self::acquire_with(config, true)
    }

    /// As [`acquire`](Self::acquire) but leaves the thread SCHED_OTHER (with the 1 ns timer
    /// slack), without asking for SCHED_FIFO: the fallback of a refused FIFO, on purpose, so a
    /// benchmark can measure both.
    pub fn acquire_sched_other(config: &RtConfig) -> Self {
        Self::acquire_with(config, false)
    }

    fn acquire_with(config: &RtConfig, sched_fifo: bool) -> Self {
        let saved = save();
        let cpu_affinity = if config.cpu_affinity.is_empty() {
            Privilege::not_requested()
        } else {
            Privilege::outcome(pin(&config.cpu_affinity))
        };
        let sched_fifo = if sched_fifo {
            Privilege::outcome(fifo(config.sched_priority))
        } else {
            Privilege::not_requested()
        };
        let mlockall = if config.lock_memory {
            Privilege::outcome(lock_memory())
        } else {
            Privilege::not_requested()
        };
        // SAFETY: PR_SET_TIMERSLACK takes an unsigned long and changes only this thread.
        let timer_slack_1ns =
            unsafe { libc::prctl(libc::PR_SET_TIMERSLACK, 1 as libc::c_ulong) } == 0;
        let grants = Grants {
            sched_fifo,
            priority: config.sched_priority,
            mlockall,
            cpu_affinity,
            cpus: config.cpu_affinity.clone(),
            timer_slack_1ns,
        };
        warn(&grants);
        Self { grants, saved }
    }

    pub fn grants(&self) -> &Grants {
        &self.grants
    }
}

impl Drop for RtSetup {
    fn drop(&mut self) {
        let s = &self.saved;
        // SAFETY: plain syscalls on this thread with values read from it before the setup.
        unsafe {
            if self.grants.mlockall.granted {
                libc::munlockall();
            }
            if self.grants.sched_fifo.granted {
                libc::pthread_setschedparam(libc::pthread_self(), s.policy, &s.param);
            }
            if let (true, Some(set)) = (self.grants.cpu_affinity.granted, &s.affinity) {
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), set);
            }
            if let (true, Some(slack)) = (self.grants.timer_slack_1ns, s.timer_slack) {
                libc::prctl(libc::PR_SET_TIMERSLACK, slack);
            }
        }
    }
}

fn warn(g: &Grants) {
    let refusals = [
        (
            &g.sched_fifo,
            "SCHED_FIFO",
            "running SCHED_OTHER with 1 ns timer slack",
        ),
        (&g.mlockall, "mlockall", "memory may be paged out"),
        (
            &g.cpu_affinity,
            "CPU pinning",
            "the loop may migrate between CPUs",
        ),
    ];
    for (p, what, consequence) in refusals {
        if let (true, Some(e)) = (p.refused(), &p.error) {
            eprintln!(
                "rt-core: warning: {what} refused ({e}); {consequence}: the run is best-effort"
            );
        }
    }
}

fn os_error(call: &str, errno: i32) -> String {
    format!("{call}: {}", std::io::Error::from_raw_os_error(errno))
}

fn save() -> Saved {
    // SAFETY: reads of this thread's own scheduling state into valid out-parameters.
    unsafe {
        let mut policy = libc::SCHED_OTHER;
        let mut param: libc::sched_param = std::mem::zeroed();
        libc::pthread_getschedparam(libc::pthread_self(), &mut policy, &mut param);
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        let affinity =
            (libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set) == 0)
                .then_some(set);
        let slack = libc::prctl(libc::PR_GET_TIMERSLACK);
        Saved {
            policy,
            param,
            affinity,
            timer_slack: (slack >= 0).then_some(slack as libc::c_ulong),
        }
    }
}

fn fifo(priority: u32) -> Result<(), String> {
    let value = u8::try_from(priority)
        .ok()
        .and_then(|p| ThreadPriorityValue::try_from(p).ok())
        .ok_or_else(|| format!("priority {priority} is outside 1-99"))?;
    set_thread_priority_and_policy(
        thread_native_id(),
        ThreadPriority::Crossplatform(value),
        ThreadSchedulePolicy::Realtime(RealtimeThreadSchedulePolicy::Fifo),
    )
    .map_err(|e| match e {
        thread_priority::Error::OS(errno) => os_error("pthread_setschedparam", errno),
        other => format!("{other:?}"),
    })
}

fn lock_memory() -> Result<(), String> {
    // SAFETY: mlockall takes flags only.
    if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
        Ok(())
    } else {
        Err(os_error(
            "mlockall",
            std::io::Error::last_os_error().raw_os_error().unwrap_or(0),
        ))
    }
}

fn pin(cpus: &[usize]) -> Result<(), String> {
    // SAFETY: a zeroed cpu_set_t is the empty set; the config bounds every CPU below CPU_SETSIZE.
    unsafe {
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        for &cpu in cpus {
            if cpu >= libc::CPU_SETSIZE as usize {
                return Err(format!("CPU {cpu} is beyond CPU_SETSIZE"));
            }
            libc::CPU_SET(cpu, &mut set);
        }
        if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0 {
            Ok(())
        } else {
            Err(os_error(
                &format!("sched_setaffinity to CPUs {cpus:?}"),
                std::io::Error::last_os_error().raw_os_error().unwrap_or(0),
            ))
        }
    }
}
