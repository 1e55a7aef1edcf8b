//! The multi-process lockstep clock barrier (DESIGN §2): sim-bridge is the time master and steps
//! rt-core and the planner, one at a time, through a tick/done exchange over iceoryx2.
//!
//! Protocol, per member (`clock/<member>/tick` master → member, `clock/<member>/reply` member →
//! master, plus a wake-up event each way so that nobody spins):
//! 1. A member creates every port it needs, then says hello (its last stepped time, 0 when fresh)
//!    and, while it waits without a tick, repeats its latest reply: the hello until it has taken
//!    a step, then the `Done` of its last step. A master that starts or restarts later still
//!    hears it (either kind from an unknown process is a join), and a master that stalled after
//!    sending a step (SIGSTOP, a swapped-out machine) still finds that step's `Done` however long
//!    it stalled: the reply queue keeps its newest samples, and every repeat is the same `Done`.
//!    (Repeating the hello instead pushed the `Done` out of the 4-sample queue after 1 s, and
//!    master and members then waited on each other for ever: issue 18.)
//! 2. The master publishes everything due at instant `t`, then sends `Step(t)` to the first member
//!    due and waits for its `Done(t)`, then the next one (order sim → rt-core → planner). iceoryx2
//!    delivers a sample into the subscriber's queue inside `send`, so a member that has the tick
//!    sees exactly the messages published before it.
//! 3. A member that dies is noticed by its process disappearing (checked while the master waits);
//!    the master marks it absent and goes on without it. A restarted member says hello with a new
//!    incarnation and is stepped again from the next instant. A member notices a dead master the
//!    same way and keeps saying hello until a restarted master ticks it.
//! 4. At the end the master sends `End` to every present member.
//!
//! Liveness uses `/proc/<pid>/stat` (Linux; elsewhere `kill(pid, 0)` semantics are not available
//! without libc, so a process is taken as alive until its pid disappears from `/proc`).

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;

use crate::msg::clock::{ClockReply, ClockTick, ReplyKind, TickKind};
use crate::topic::{self, Topic};
use crate::transport::ipc::{IpcPublisher, IpcSubscriber, IpcTransport};
use crate::transport::{Publisher, Subscriber, Transport, TransportError};

/// How long a waiting side sleeps on its wake-up event before it looks again (stop flag, peer
/// liveness, hello), ms.
const WAIT_SLICE: Duration = Duration::from_millis(20);
/// How often a peer's process is checked while waiting for it.
const LIVENESS_PERIOD: Duration = Duration::from_millis(100);
/// How often a member without ticks repeats its hello.
const HELLO_PERIOD: Duration = Duration::from_millis(250);

/// The members the master steps, in stepping order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum MemberId {
    Control = 0,
    Planner = 1,
}

impl MemberId {
    /// Every member, in stepping order.
    pub const ALL: [MemberId; 2] = [MemberId::Control, MemberId::Planner];

    /// The process name, for logs.
    pub fn process_name(self) -> &'static str {
        match self {
            MemberId::Control => "rt-core",
            MemberId::Planner => "planner",
        }
    }

    fn topics(self) -> (Topic<ClockTick>, Topic<ClockReply>, &'static str) {
        match self {
            MemberId::Control => (
                topic::CLOCK_TICK_CONTROL,
                topic::CLOCK_REPLY_CONTROL,
                "clock/control/wake",
            ),
            MemberId::Planner => (
                topic::CLOCK_TICK_PLANNER,
                topic::CLOCK_REPLY_PLANNER,
                "clock/planner/wake",
            ),
        }
    }
}

/// The master's wake-up event name: every member notifies it.
const MASTER_WAKE: &str = "clock/master/wake";

/// What [`Member::wait`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Barrier {
    /// Step at this simulated time, then call [`Member::done`].
    Step(u64),
    /// The master ended the run.
    End,
    /// The stop flag was raised while waiting.
    Interrupted,
}

/// Whether process `pid` is running (not gone, not a zombie).
pub fn process_alive(pid: u32) -> bool {
    let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
        return !std::path::Path::new("/proc/self").exists();
    };
    // The state follows the parenthesised command name, which may itself contain ')'.
    match stat
        .rfind(')')
        .and_then(|i| stat[i + 1..].trim_start().chars().next())
    {
        Some('Z' | 'X' | 'x') => false,
        Some(_) => true,
        None => false,
    }
}

/// A wake-up event: one side notifies, the other sleeps on it.
fn event_service(
    transport: &IpcTransport,
    name: &str,
) -> Result<iceoryx2::service::port_factory::event::PortFactory<ipc::Service>, TransportError> {
    let service = transport.run().service_name(name);
    let fail = |reason: String| TransportError::Service {
        service: service.clone(),
        reason,
    };
    let service_name = ServiceName::new(&service).map_err(|e| fail(format!("{e:?}")))?;
    transport
        .node()
        .service_builder(&service_name)
        .event()
        .max_notifiers(4)
        .max_listeners(2)
        .open_or_create()
        .map_err(|e| fail(format!("{e:?}")))
}

/// A notifier of the wake-up event `name` of the transport's run (at most 4 notifiers and 2
/// listeners per event): the barrier's, or any other process's that sleeps on an event.
pub fn notifier_of(
    transport: &IpcTransport,
    name: &str,
) -> Result<Notifier<ipc::Service>, TransportError> {
    let factory = event_service(transport, name)?;
    factory
        .notifier_builder()
        .create()
        .map_err(|e| TransportError::Port {
            service: transport.run().service_name(name),
            reason: format!("{e:?}"),
        })
}

/// A listener of the wake-up event `name` of the transport's run (see [`notifier_of`]).
pub fn listener_of(
    transport: &IpcTransport,
    name: &str,
) -> Result<Listener<ipc::Service>, TransportError> {
    let factory = event_service(transport, name)?;
    factory
        .listener_builder()
        .create()
        .map_err(|e| TransportError::Port {
            service: transport.run().service_name(name),
            reason: format!("{e:?}"),
        })
}

/// Sleeps on `listener` for at most one wait slice. A signal interrupting the wait is not a
/// failure: the caller looks at its stop flag next.
fn sleep_on(
    listener: &Listener<ipc::Service>,
    name: &str,
    run: &crate::transport::RunId,
) -> Result<(), TransportError> {
    match listener.timed_wait(|_| {}, WAIT_SLICE) {
        Ok(_) | Err(ListenerWaitError::InterruptSignal) => Ok(()),
        Err(e) => Err(TransportError::Receive {
            service: run.service_name(name),
            reason: format!("{e:?}"),
        }),
    }
}

fn wake(notifier: &Notifier<ipc::Service>) {
    // A lost wake-up costs one wait slice, never correctness: the waiting side polls its
    // subscriber after every slice.
    let _ = notifier.notify();
}

/// One member's end of the barrier (rt-core, planner).
pub struct Member {
    ticks: IpcSubscriber<ClockTick>,
    replies: IpcPublisher<ClockReply>,
    listener: Listener<ipc::Service>,
    wake_master: Notifier<ipc::Service>,
    wake_name: &'static str,
    run: crate::transport::RunId,
    pid: u32,
    incarnation: u32,
    seq: u64,
    last_ns: u64,
    /// What the member repeats while it waits: `Hello` until its first step, then `Done`.
    repeat: ReplyKind,
    master_pid: Option<u32>,
}

impl Member {
    /// Joins the barrier as `id`. `last_ns` is the last step a previous incarnation took (0 when
    /// fresh): ticks at or before it are not taken. Create every other port of the process
    /// before this, so that the master's first step finds them connected.
    pub fn new(
        transport: &IpcTransport,
        id: MemberId,
        incarnation: u32,
        last_ns: u64,
    ) -> Result<Self, TransportError> {
        let (tick_topic, reply_topic, wake_name) = id.topics();
        let mut member = Self {
            ticks: transport.subscriber(tick_topic)?,
            replies: transport.publisher(reply_topic)?,
            listener: listener_of(transport, wake_name)?,
            wake_master: notifier_of(transport, MASTER_WAKE)?,
            wake_name,
            run: transport.run().clone(),
            pid: std::process::id(),
            incarnation,
            seq: 0,
            last_ns,
            repeat: ReplyKind::Hello,
            master_pid: None,
        };
        member.reply(ReplyKind::Hello, last_ns)?;
        Ok(member)
    }

    /// The last step taken, ns.
    pub fn last_ns(&self) -> u64 {
        self.last_ns
    }

    fn reply(&mut self, kind: ReplyKind, now_ns: u64) -> Result<(), TransportError> {
        let mut m: ClockReply = bytemuck::Zeroable::zeroed();
        m.header.stamp_ns = now_ns;
        m.header.seq = self.seq;
        m.now_ns = now_ns;
        m.kind = kind as u32;
        m.pid = self.pid;
        m.incarnation = self.incarnation;
        self.seq += 1;
        self.replies.send(&m)?;
        wake(&self.wake_master);
        Ok(())
    }

    /// Blocks until the master's next tick, the end of the run, or `stop`. While no tick comes it
    /// repeats its latest reply (see the module doc), so a master that (re)starts or stalls
    /// finds it.
    pub fn wait(&mut self, stop: &AtomicBool) -> Result<Barrier, TransportError> {
        let mut last_hello = Instant::now();
        loop {
            while let Some(tick) = self.ticks.try_recv()? {
                match tick.tick_kind() {
                    Some(TickKind::End) => return Ok(Barrier::End),
                    Some(TickKind::Step) if tick.now_ns > self.last_ns => {
                        self.master_pid = Some(tick.master_pid);
                        return Ok(Barrier::Step(tick.now_ns));
                    }
                    // A step already taken (a restarted master resending): answer it again.
                    Some(TickKind::Step) => self.reply(ReplyKind::Done, tick.now_ns)?,
                    None => {}
                }
            }
            if stop.load(Ordering::Relaxed) {
                return Ok(Barrier::Interrupted);
            }
            if last_hello.elapsed() >= HELLO_PERIOD {
                last_hello = Instant::now();
                self.reply(self.repeat, self.last_ns)?;
            }
            sleep_on(&self.listener, self.wake_name, &self.run)?;
        }
    }

    /// Reports the step at `now_ns` finished: everything it published is sent.
    pub fn done(&mut self, now_ns: u64) -> Result<(), TransportError> {
        self.last_ns = now_ns;
        self.repeat = ReplyKind::Done;
        self.reply(ReplyKind::Done, now_ns)
    }

    /// Whether the master that last ticked this member is still running (`None`: none yet).
    pub fn master_alive(&self) -> Option<bool> {
        self.master_pid.map(process_alive)
    }
}

/// Whether a member takes part in the steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Presence {
    /// Not heard from (not started yet, or died).
    Absent,
    /// Said hello: its process and incarnation.
    Present { pid: u32, incarnation: u32 },
}

/// Something the master noticed, for the log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BarrierEvent {
    /// A member said hello (first start or restart).
    Joined {
        member: MemberId,
        pid: u32,
        incarnation: u32,
        last_ns: u64,
    },
    /// A member's process is gone; the master goes on without it.
    Lost {
        member: MemberId,
        pid: u32,
        at_ns: u64,
    },
}

/// Outcome of stepping one member.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// It finished the step.
    Done,
    /// It is absent (was, or died while stepping).
    Absent,
    /// The stop flag was raised while waiting.
    Interrupted,
}

struct MemberPort {
    id: MemberId,
    ticks: IpcPublisher<ClockTick>,
    replies: IpcSubscriber<ClockReply>,
    wake: Notifier<ipc::Service>,
    presence: Presence,
    /// The last step the member reported in a hello.
    announced_ns: u64,
    seq: u64,
}

/// The time master's end of the barrier (sim-bridge).
pub struct Master {
    members: Vec<MemberPort>,
    listener: Listener<ipc::Service>,
    run: crate::transport::RunId,
    pid: u32,
    incarnation: u32,
    events: Vec<BarrierEvent>,
}

impl Master {
    /// The barrier with every member absent until it says hello.
    pub fn new(transport: &IpcTransport, incarnation: u32) -> Result<Self, TransportError> {
        let mut members = Vec::new();
        for id in MemberId::ALL {
            let (tick_topic, reply_topic, wake_name) = id.topics();
            members.push(MemberPort {
                id,
                ticks: transport.publisher(tick_topic)?,
                replies: transport.subscriber(reply_topic)?,
                wake: notifier_of(transport, wake_name)?,
                presence: Presence::Absent,
                announced_ns: 0,
                seq: 0,
            });
        }
        Ok(Self {
            members,
            listener: listener_of(transport, MASTER_WAKE)?,
            run: transport.run().clone(),
            pid: std::process::id(),
            incarnation,
            events: Vec::new(),
        })
    }

    /// Whether `id` takes part in the steps.
    pub fn presence(&self, id: MemberId) -> Presence {
        self.members[id as usize].presence
    }

    /// Whether every member is present.
    pub fn all_present(&self) -> bool {
        self.members.iter().all(|m| m.presence != Presence::Absent)
    }

    /// What happened since the last call, oldest first.
    pub fn take_events(&mut self) -> std::vec::Drain<'_, BarrierEvent> {
        self.events.drain(..)
    }

    /// Takes the hellos waiting (members that started or restarted). Non-blocking.
    pub fn poll_joins(&mut self) -> Result<(), TransportError> {
        for i in 0..self.members.len() {
            while let Some(reply) = self.members[i].replies.try_recv()? {
                self.take_reply(i, &reply, None);
            }
        }
        Ok(())
    }

    /// Books one reply; returns whether it is member `i`'s done for `step_ns`. Any reply from a
    /// process not known as the member (a hello, or a repeated `Done` heard by a restarted
    /// master) is its join.
    fn take_reply(&mut self, i: usize, reply: &ClockReply, step_ns: Option<u64>) -> bool {
        let m = &mut self.members[i];
        let known = m.presence
            == Presence::Present {
                pid: reply.pid,
                incarnation: reply.incarnation,
            };
        match reply.reply_kind() {
            Some(ReplyKind::Hello | ReplyKind::Done) if !known => {
                m.presence = Presence::Present {
                    pid: reply.pid,
                    incarnation: reply.incarnation,
                };
                m.announced_ns = reply.now_ns;
                self.events.push(BarrierEvent::Joined {
                    member: m.id,
                    pid: reply.pid,
                    incarnation: reply.incarnation,
                    last_ns: reply.now_ns,
                });
                false
            }
            Some(ReplyKind::Done) => known && Some(reply.now_ns) == step_ns,
            _ => false,
        }
    }

    /// Waits until every member has said hello, for at most `timeout`; returns the latest step
    /// any of them reported (where a restarted master resumes), or `None` if `stop` was raised.
    pub fn gather(
        &mut self,
        timeout: Duration,
        stop: &AtomicBool,
    ) -> Result<Option<u64>, TransportError> {
        let started = Instant::now();
        loop {
            self.poll_joins()?;
            if stop.load(Ordering::Relaxed) {
                return Ok(None);
            }
            if self.all_present() || started.elapsed() >= timeout {
                let latest = self.members.iter().map(|m| m.announced_ns).max();
                return Ok(Some(latest.unwrap_or(0)));
            }
            sleep_on(&self.listener, MASTER_WAKE, &self.run)?;
        }
    }

    fn send_tick(&mut self, i: usize, kind: TickKind, now_ns: u64) -> Result<(), TransportError> {
        let m = &mut self.members[i];
        let mut tick: ClockTick = bytemuck::Zeroable::zeroed();
        tick.header.stamp_ns = now_ns;
        tick.header.seq = m.seq;
        tick.now_ns = now_ns;
        tick.kind = kind as u32;
        tick.master_pid = self.pid;
        tick.master_incarnation = self.incarnation;
        m.seq += 1;
        m.ticks.send(&tick)?;
        wake(&m.wake);
        Ok(())
    }

    /// Steps member `id` at `now_ns` and waits for it to finish. A member that dies meanwhile is
    /// marked absent; one that restarts meanwhile is sent the step again.
    pub fn step(
        &mut self,
        id: MemberId,
        now_ns: u64,
        stop: &AtomicBool,
    ) -> Result<StepOutcome, TransportError> {
        let i = id as usize;
        let Presence::Present { mut pid, .. } = self.members[i].presence else {
            return Ok(StepOutcome::Absent);
        };
        self.send_tick(i, TickKind::Step, now_ns)?;
        let mut last_check = Instant::now();
        loop {
            while let Some(reply) = self.members[i].replies.try_recv()? {
                if self.take_reply(i, &reply, Some(now_ns)) {
                    return Ok(StepOutcome::Done);
                }
                if let Presence::Present { pid: p, .. } = self.members[i].presence
                    && p != pid
                {
                    // Restarted while we waited: the new process has not seen this step.
                    pid = p;
                    self.send_tick(i, TickKind::Step, now_ns)?;
                }
            }
            if stop.load(Ordering::Relaxed) {
                return Ok(StepOutcome::Interrupted);
            }
            if last_check.elapsed() >= LIVENESS_PERIOD {
                last_check = Instant::now();
                if !process_alive(pid) {
                    self.members[i].presence = Presence::Absent;
                    self.events.push(BarrierEvent::Lost {
                        member: id,
                        pid,
                        at_ns: now_ns,
                    });
                    return Ok(StepOutcome::Absent);
                }
            }
            sleep_on(&self.listener, MASTER_WAKE, &self.run)?;
        }
    }

    /// Tells every present member the run is over.
    pub fn end(&mut self, now_ns: u64) -> Result<(), TransportError> {
        for i in 0..self.members.len() {
            if self.members[i].presence != Presence::Absent {
                self.send_tick(i, TickKind::End, now_ns)?;
            }
        }
        Ok(())
    }
}

/// The physics step of every lockstep run, ns (DESIGN §2).
pub const PHYSICS_STEP_NS: u64 = 1_000_000;

/// Which member is due at which instant of a lockstep run. Both executives (in process and over
/// iceoryx2) use this one rule, so they step the nodes at the same instants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepSchedule {
    /// The control node's period, ns: a whole number of physics steps.
    pub control_period_ns: u64,
    /// The planner's period, ns (its node keeps its own slower rates inside).
    pub planner_period_ns: u64,
}

impl StepSchedule {
    /// The planner's executive period, ns: 100 Hz, the control rate by default, so a planner step
    /// sees each state the control node publishes.
    pub const PLANNER_PERIOD_NS: u64 = 10_000_000;

    /// The schedule for a control loop at `control_rate_hz`, its period rounded to whole physics
    /// steps (at least one).
    pub fn new(control_rate_hz: f64) -> Self {
        let steps = (1e9 / control_rate_hz / PHYSICS_STEP_NS as f64)
            .round()
            .max(1.0) as u64;
        Self {
            control_period_ns: steps * PHYSICS_STEP_NS,
            planner_period_ns: Self::PLANNER_PERIOD_NS,
        }
    }

    /// Whether `member` steps at `now_ns` (a multiple of the physics step).
    pub fn due(&self, member: MemberId, now_ns: u64) -> bool {
        let period = match member {
            MemberId::Control => self.control_period_ns,
            MemberId::Planner => self.planner_period_ns,
        };
        now_ns.is_multiple_of(period)
    }

    /// The first instant at or after `t_ns` at which every member is due: where a restarted
    /// master resumes, so the members keep their phase.
    pub fn align_up(&self, t_ns: u64) -> u64 {
        let period = lcm(self.control_period_ns, self.planner_period_ns);
        t_ns.div_ceil(period) * period
    }
}

fn lcm(a: u64, b: u64) -> u64 {
    fn gcd(a: u64, b: u64) -> u64 {
        if b == 0 { a } else { gcd(b, a % b) }
    }
    a / gcd(a, b) * b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_schedule_steps_on_whole_periods() {
        let s = StepSchedule::new(100.0);
        assert_eq!(s.control_period_ns, 10_000_000);
        assert!(s.due(MemberId::Control, 20_000_000));
        assert!(!s.due(MemberId::Control, 21_000_000));
        assert!(s.due(MemberId::Planner, 30_000_000));
        let odd = StepSchedule::new(150.0);
        assert_eq!(odd.control_period_ns, 7_000_000);
        assert_eq!(odd.align_up(1), 70_000_000);
        assert_eq!(s.align_up(10_000_000), 10_000_000);
        assert_eq!(s.align_up(10_000_001), 20_000_000);
    }

    #[test]
    fn this_process_is_alive_and_a_missing_one_is_not() {
        assert!(process_alive(std::process::id()));
        assert!(!process_alive(u32::MAX - 1));
    }
}
