//! A fingerprint of what the control node published, tick by tick, so that two runs can be checked
//! for bit-identical control outputs without keeping them: FNV-1a (64-bit) over the bytes of each
//! tick's motor command, state and status, in tick order.
//!
//! FNV-1a is not a cryptographic hash; it only has to make an accidental match of two different
//! output sequences negligible, and it needs no dependency and no allocation.

use publishers::Message;
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::state::State;

const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// The running fingerprint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputHash {
    value: u64,
    ticks: u64,
}

impl Default for OutputHash {
    fn default() -> Self {
        Self {
            value: OFFSET_BASIS,
            ticks: 0,
        }
    }
}

impl OutputHash {
    /// Folds in one tick's published outputs.
    pub fn add(&mut self, command: &MotorCommand, state: &State, status: &ControlStatus) {
        for bytes in [command.as_bytes(), state.as_bytes(), status.as_bytes()] {
            for &b in bytes {
                self.value = (self.value ^ u64::from(b)).wrapping_mul(PRIME);
            }
        }
        self.ticks += 1;
    }

    /// The fingerprint so far.
    pub fn value(&self) -> u64 {
        self.value
    }

    /// Ticks folded in.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The fingerprint as 16 hex digits, as reports print it.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn any_changed_bit_changes_the_fingerprint_and_order_matters() {
        let cmd: MotorCommand = bytemuck::Zeroable::zeroed();
        let state: State = bytemuck::Zeroable::zeroed();
        let status: ControlStatus = bytemuck::Zeroable::zeroed();
        let mut a = OutputHash::default();
        a.add(&cmd, &state, &status);
        let mut moved = cmd;
        moved.joint_rate = f64::from_bits(1);
        let mut b = OutputHash::default();
        b.add(&moved, &state, &status);
        assert_ne!(a.value(), b.value());

        let mut ab = OutputHash::default();
        ab.add(&cmd, &state, &status);
        ab.add(&moved, &state, &status);
        let mut ba = OutputHash::default();
        ba.add(&moved, &state, &status);
        ba.add(&cmd, &state, &status);
        assert_ne!(ab.value(), ba.value());
        assert_eq!(ab.ticks(), 2);
        assert_eq!(a.hex().len(), 16);
    }
}
