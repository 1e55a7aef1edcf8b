//! The real-time setup reports what actually happened, on whatever machine runs the test (root
//! in a container may get SCHED_FIFO and mlockall, an unprivileged user not): the loop thread's
//! scheduling policy, the process's locked memory and the thread's CPU mask, observed with libc
//! from inside a tick, match the grants; the best-effort flag is exactly "some privilege asked for
//! was refused"; pinning to a CPU that does not exist is refused on every machine; and the thread
//! is restored after the run.

use std::collections::BTreeSet;
use std::sync::atomic::AtomicBool;

use model::config::Config;
use publishers::transport::RunId;
use publishers::transport::local::LocalTransport;
use rt_core::executive::{ControlLoop, RunLimit, RunReport, TickHook, TickStart};
use rt_core::node::ControlNode;

/// The calling thread's state as the kernel reports it.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Observed {
    fifo: bool,
    locked_kib: u64,
    cpus: BTreeSet<usize>,
}

fn observe() -> Observed {
    // SAFETY: queries of the calling thread into valid out-parameters.
    let (policy, cpus) = unsafe {
        let policy = libc::sched_getscheduler(0);
        let mut set: libc::cpu_set_t = std::mem::zeroed();
        assert_eq!(
            libc::sched_getaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &mut set),
            0
        );
        let cpus = (0..libc::CPU_SETSIZE as usize)
            .filter(|&c| libc::CPU_ISSET(c, &set))
            .collect();
        (policy, cpus)
    };
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let locked_kib = status
        .lines()
        .find_map(|l| l.strip_prefix("VmLck:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmLck in /proc/self/status");
    Observed {
        fifo: policy == libc::SCHED_FIFO,
        locked_kib,
        cpus,
    }
}

struct Watch(Option<Observed>);

impl TickHook for Watch {
    fn before_drain(&mut self, tick: &TickStart) {
        if tick.tick == 0 {
            self.0 = Some(observe());
        }
    }
}

fn run(config: &Config, label: &str) -> (RunReport, Observed) {
    let transport = LocalTransport::new(&RunId::new(label).unwrap());
    let node = ControlNode::new(config, [0.0; 3], 0.0).unwrap();
    let mut control = ControlLoop::new(config, node, &transport, None).unwrap();
    let mut watch = Watch(None);
    let report = control.run(
        RunLimit {
            duration_ns: None,
            max_ticks: Some(3),
        },
        &AtomicBool::new(false),
        &mut watch,
    );
    (report, watch.0.unwrap())
}

fn refused(p: &rt_core::executive::Privilege) -> bool {
    p.requested && !p.granted
}

// One test, so that no other run in this process locks or unlocks memory meanwhile.
#[test]
fn grants_and_the_best_effort_flag_match_what_the_kernel_did() {
    let before = observe();
    assert!(!before.fifo, "the test thread starts SCHED_OTHER");

    // The default configuration: SCHED_FIFO 80 and mlockall, no pinning.
    let config = Config::default();
    assert!(config.rt.lock_memory && config.rt.cpu_affinity.is_empty());
    let (report, seen) = run(&config, "priv-default");
    let g = &report.grants;
    eprintln!("default: {} ({seen:?})", g.describe());
    assert!(g.sched_fifo.requested && g.mlockall.requested && !g.cpu_affinity.requested);
    assert_eq!(g.sched_fifo.granted, seen.fifo);
    assert_eq!(g.mlockall.granted, seen.locked_kib > 0);
    assert_eq!(seen.cpus, before.cpus);
    assert_eq!(g.best_effort(), !seen.fifo || seen.locked_kib == 0);
    assert_eq!(g.sched_fifo.error.is_some(), !g.sched_fifo.granted);
    assert_eq!(g.mlockall.error.is_some(), !g.mlockall.granted);
    assert_eq!(observe(), before, "the thread was not restored");

    // Pinning to a CPU that no machine here has: refused everywhere, so best-effort everywhere.
    let mut config = Config::default();
    config.rt.lock_memory = false;
    config.rt.cpu_affinity = vec![1023];
    assert!(before.cpus.iter().all(|&c| c < 1023));
    let (report, seen) = run(&config, "priv-bad-cpu");
    let g = &report.grants;
    assert!(refused(&g.cpu_affinity), "{g:?}");
    assert!(!g.mlockall.requested && !g.mlockall.granted);
    assert!(g.best_effort());
    assert_eq!(seen.cpus, before.cpus, "a refused pin changed the mask");
    assert_eq!(seen.locked_kib, 0, "memory locked though not asked");
    assert_eq!(g.sched_fifo.granted, seen.fifo);
    assert_eq!(observe(), before);

    // Pinning to a CPU the thread may run on is granted and is what the kernel reports.
    let cpu = *before.cpus.iter().next().unwrap();
    config.rt.cpu_affinity = vec![cpu];
    let (report, seen) = run(&config, "priv-pin");
    let g = &report.grants;
    assert!(g.cpu_affinity.granted, "{g:?}");
    assert_eq!(seen.cpus, BTreeSet::from([cpu]));
    assert_eq!(g.best_effort(), !seen.fifo);
    assert_eq!(observe(), before);
}
