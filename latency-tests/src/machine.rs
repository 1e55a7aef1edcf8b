//! What machine the numbers came from: CPU model, CPU count, hypervisor, kernel and whether it is
//! PREEMPT_RT, read from `/proc` and `/sys` (reference §3.3: every latency report names its
//! kernel and CPU, so that numbers from different machines are never compared blindly).

use serde::Serialize;

/// The machine a benchmark ran on.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct Machine {
    /// `model name` of the first CPU in `/proc/cpuinfo`.
    pub cpu_model: String,
    /// Online CPUs.
    pub cpus: usize,
    /// Running under a hypervisor (the `hypervisor` CPU flag).
    pub virtualised: bool,
    /// `uname -r` and `-v`.
    pub kernel: String,
    /// `/sys/kernel/realtime` is 1, or the kernel's version names PREEMPT_RT.
    pub preempt_rt: bool,
}

impl Machine {
    /// This machine.
    pub fn detect() -> Self {
        let cpuinfo = std::fs::read_to_string("/proc/cpuinfo").unwrap_or_default();
        let field = |name: &str| {
            cpuinfo.lines().find_map(|l| {
                let (k, v) = l.split_once(':')?;
                (k.trim() == name).then(|| v.trim().to_owned())
            })
        };
        let release = read_trimmed("/proc/sys/kernel/osrelease");
        let version = read_trimmed("/proc/sys/kernel/version");
        Self {
            cpu_model: field("model name").unwrap_or_else(|| "unknown".to_owned()),
            cpus: online_cpus(),
            virtualised: field("flags").is_some_and(|f| f.split(' ').any(|x| x == "hypervisor")),
            preempt_rt: read_trimmed("/sys/kernel/realtime") == "1"
                || version.contains("PREEMPT_RT"),
            kernel: format!("{release} {version}").trim().to_owned(),
        }
    }

    /// `2-CPU AMD EPYC (virtualised), Linux 6.18 (not PREEMPT_RT)`, for a summary line.
    pub fn describe(&self) -> String {
        format!(
            "{}-CPU {}{}, Linux {} ({}PREEMPT_RT)",
            self.cpus,
            self.cpu_model,
            if self.virtualised {
                " (virtualised)"
            } else {
                ""
            },
            self.kernel.split(' ').next().unwrap_or(""),
            if self.preempt_rt { "" } else { "not " }
        )
    }
}

fn read_trimmed(path: &str) -> String {
    std::fs::read_to_string(path)
        .map(|s| s.trim().to_owned())
        .unwrap_or_default()
}

/// CPUs online (1 if that cannot be told).
pub fn online_cpus() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}
