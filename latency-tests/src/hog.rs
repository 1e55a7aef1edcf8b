//! A CPU hog for the loaded measurements: a thread pinned to one CPU that never sleeps, sweeping a
//! buffer larger than the caches so that it also competes for the shared cache and memory; it
//! stops when dropped.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;

use model::config::RtConfig;
use rt_core::executive::RtSetup;

/// The hog's working set, bytes: beyond a core's L2, so its sweeps reach the shared cache and
/// memory.
const BUFFER_BYTES: usize = 8 << 20;

/// A running hog.
pub struct Hog {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl Hog {
    /// Starts a hog at SCHED_OTHER pinned to `cpu` (through rt-core's setup with `rt`'s other
    /// settings; unpinned, with a warning, if the kernel refuses).
    pub fn start(cpu: usize, rt: &RtConfig) -> Self {
        let rt = RtConfig {
            cpu_affinity: vec![cpu],
            lock_memory: false,
            ..rt.clone()
        };
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let thread = std::thread::Builder::new()
            .name("bench-hog".to_owned())
            .spawn(move || {
                let _setup = RtSetup::acquire_sched_other(&rt);
                let mut buf = vec![0u64; BUFFER_BYTES / 8];
                let mut x = 0u64;
                while !flag.load(Ordering::Relaxed) {
                    for v in buf.iter_mut().step_by(8) {
                        x = x
                            .wrapping_mul(6_364_136_223_846_793_005)
                            .wrapping_add(*v | 1);
                        *v = x;
                    }
                    std::hint::black_box(&mut buf);
                }
            })
            .expect("spawn the hog thread");
        Self {
            stop,
            thread: Some(thread),
        }
    }
}

impl Drop for Hog {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
