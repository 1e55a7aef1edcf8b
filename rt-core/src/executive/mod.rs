//! The real-time executive of the control process (DESIGN §2): a fixed-rate loop on absolute
//! `CLOCK_MONOTONIC` deadlines that drives the pure [`ControlNode`](crate::node::ControlNode) over
//! any [`Transport`](publishers::transport::Transport) (iceoryx2 between processes, in process for
//! tests), measures itself in hdrhistograms and reports `latency.json` and `.hgrm` files.
//!
//! One file per idea: [`clock`] (now, absolute sleep), [`privileges`] (SCHED_FIFO, mlockall,
//! pinning, timer slack), [`schedule`] (releases, skipping), [`miss_policy`] (hold, safe stop),
//! [`latency`] (the histograms), [`inbox`] and [`ports`] (bounded, non-blocking drain),
//! [`tick_record`], [`keyframe`] and [`recording`] (the recorder ring), [`published`] (what a tick
//! publishes, shared with replay), [`hook`] (tests and fault injection),
//! [`control_loop`] (the tick), [`rt_alloc`] (the RT thread's allocation pool), [`report`] and
//! [`hgrm`] (the outputs).

pub mod clock;
pub mod control_loop;
pub mod hgrm;
pub mod hook;
pub mod inbox;
pub mod keyframe;
pub mod latency;
pub mod miss_policy;
pub mod output_hash;
pub mod ports;
pub mod privileges;
pub mod published;
pub mod recording;
pub mod report;
pub mod rt_alloc;
pub mod schedule;
pub mod tick_record;

pub use control_loop::{
    ControlLoop, LoopCounters, LoopSettings, RT_ARENA_BYTES, RunLimit, RunReport, WARM_UP_TICKS,
};
pub use hook::{NoHook, TickHook, TickStart};
pub use keyframe::{KEYFRAME_INTERVAL_TICKS, Keyframe, RecordedClock, RecordingInfo};
pub use latency::{INPUTS, Input, LatencyBook};
pub use miss_policy::{MissPolicy, Mode};
pub use output_hash::OutputHash;
pub use privileges::{Grants, Privilege, RtSetup};
pub use recording::{DEFAULT_RING_BYTES, RecorderTopics, StartError, TickRecorder};
pub use report::{LATENCY_JSON, LatencyReport, hgrm_file_name, write_reports};
pub use rt_alloc::{
    RtAllocCounts, RtAllocError, RtAllocator, RtArenaGuard, arm_current_thread,
    current_thread_counts, system_allocations_on_rt_thread,
};
pub use schedule::Schedule;
pub use tick_record::TickRecord;
