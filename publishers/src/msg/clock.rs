//! The lockstep clock barrier's messages (DESIGN §2): the time master's tick to one member, and the
//! member's reply (done with a step, or hello when it joins or rejoins).

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::{Invalid, reserved_zero};

/// What a tick asks of a member.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum TickKind {
    /// Step at `now_ns`, then reply done.
    Step = 0,
    /// The run is over: stop and exit.
    End = 1,
}

/// What a member's reply says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ReplyKind {
    /// Finished the step at `now_ns`; everything it publishes for that step is sent.
    Done = 0,
    /// Ready to be stepped; `now_ns` is the last step it took (0 when fresh).
    Hello = 1,
}

/// The time master's tick to one member, `clock/<member>/tick`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.ClockTick")]
pub struct ClockTick {
    pub header: Header,
    /// Simulated time of the step, ns.
    pub now_ns: u64,
    /// [`TickKind`] wire value.
    pub kind: u32,
    /// Process id of the master, so a member can tell when it died.
    pub master_pid: u32,
    /// The master's incarnation (restarts of the sim so far).
    pub master_incarnation: u32,
    pub reserved: u32,
}

impl ClockTick {
    /// The kind, if the wire value is known.
    pub fn tick_kind(&self) -> Option<TickKind> {
        match self.kind {
            0 => Some(TickKind::Step),
            1 => Some(TickKind::End),
            _ => None,
        }
    }

    fn check(&self) -> Result<(), Invalid> {
        reserved_zero("reserved", self.reserved)?;
        if self.tick_kind().is_none() {
            return Err(Invalid::UnknownVariant {
                field: "kind",
                value: u64::from(self.kind),
            });
        }
        Ok(())
    }
}
impl_message!(ClockTick, "swivel.ClockTick");

/// A member's reply to the master, `clock/<member>/reply`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.ClockReply")]
pub struct ClockReply {
    pub header: Header,
    /// Done: the step finished; hello: the last step taken (0 when fresh), ns.
    pub now_ns: u64,
    /// [`ReplyKind`] wire value.
    pub kind: u32,
    /// Process id of the member.
    pub pid: u32,
    /// The member's incarnation (its restarts so far).
    pub incarnation: u32,
    pub reserved: u32,
}

impl ClockReply {
    /// The kind, if the wire value is known.
    pub fn reply_kind(&self) -> Option<ReplyKind> {
        match self.kind {
            0 => Some(ReplyKind::Done),
            1 => Some(ReplyKind::Hello),
            _ => None,
        }
    }

    fn check(&self) -> Result<(), Invalid> {
        reserved_zero("reserved", self.reserved)?;
        if self.reply_kind().is_none() {
            return Err(Invalid::UnknownVariant {
                field: "kind",
                value: u64::from(self.kind),
            });
        }
        Ok(())
    }
}
impl_message!(ClockReply, "swivel.ClockReply");
