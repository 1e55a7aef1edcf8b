//! The input generator of `swivel fuzz`: seeded mutations of valid inputs, the way a coverage-blind
//! fuzzer (AFL's havoc stage, say) makes them: bit flips, boundary values written over fields,
//! bytes inserted, deleted, repeated or cut off, and for text numbers swapped for hostile ones and
//! lines dropped or repeated. Every input is a function of (seed, target, index) alone, so a
//! failure is reproduced by its index.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How a target's inputs may be changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// Exactly as long as the seed (a message: a subscriber only ever sees its type's size).
    Fixed,
    /// Any length up to the limit.
    Bytes,
    /// Text: as [`Shape::Bytes`], plus token- and line-level changes.
    Text,
}

/// Values at the edges of what a field can hold, as 8 little-endian bytes: NaN, ±∞, −0, the
/// largest and smallest doubles, a subnormal, and the integer extremes.
const WIDE: [u64; 14] = [
    0x7ff8_0000_0000_0000, // NaN
    0x7ff0_0000_0000_0000, // +inf
    0xfff0_0000_0000_0000, // -inf
    0x8000_0000_0000_0000, // -0.0 (and i64::MIN)
    0x7fef_ffff_ffff_ffff, // f64::MAX
    0xffef_ffff_ffff_ffff, // f64::MIN
    0x0010_0000_0000_0000, // f64::MIN_POSITIVE
    0x0000_0000_0000_0001, // the smallest subnormal
    0x3ff0_0000_0000_0000, // 1.0
    0xbff0_0000_0000_0000, // -1.0
    u64::MAX,
    0x7fff_ffff_ffff_ffff, // i64::MAX
    0x0000_0001_0000_0000, // 2^32
    0,
];

/// The same for 4-byte fields (counts, enumerations, f32).
const NARROW: [u32; 8] = [
    0,
    1,
    u32::MAX,
    0x8000_0000,
    0x7fff_ffff,
    256,
    65_535,
    0x7fc0_0000,
];

/// Numbers a text field could be given instead of its own.
const HOSTILE_NUMBERS: [&str; 16] = [
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "-0.0",
    "1e308",
    "1e309",
    "-1e309",
    "1e-320",
    "4294967296",
    "18446744073709551616",
    "9223372036854775807",
    "1000000000",
    "0x10",
    "1_000",
];

/// Bytes worth writing over one: boundaries and the characters that steer a text parser.
const BYTES: [u8; 16] = [
    0, 1, 0x7f, 0x80, 0xff, b'\n', b'\r', b' ', b'#', b'-', b'.', b'9', b'[', b']', b'"', b':',
];

/// A generator of one target's inputs.
pub struct Mutator<'a> {
    seeds: &'a [Vec<u8>],
    shape: Shape,
    max_len: usize,
}

impl<'a> Mutator<'a> {
    /// Inputs made from `seeds` (at least one), of at most `max_len` bytes unless `shape` is
    /// [`Shape::Fixed`].
    pub fn new(seeds: &'a [Vec<u8>], shape: Shape, max_len: usize) -> Self {
        assert!(
            !seeds.is_empty(),
            "a target needs a valid input to start from"
        );
        Self {
            seeds,
            shape,
            max_len,
        }
    }

    /// Input `index` of the stream keyed by `key` (the run's seed and the target's number).
    pub fn input(&self, key: u64, index: u64, out: &mut Vec<u8>) {
        let mut rng = ChaCha8Rng::seed_from_u64(mix(key, index));
        let seed = &self.seeds[rng.random_range(0..self.seeds.len())];
        out.clear();
        let roll = rng.random_range(0..32u32);
        if roll == 0 {
            // One in 32 is a seed as it is: the readers must take what is valid.
            out.extend_from_slice(seed);
            return;
        }
        if roll == 1 && self.shape != Shape::Fixed {
            // One in 32 is noise.
            let len = rng.random_range(0..=self.max_len.min(4096));
            out.extend((0..len).map(|_| self.random_byte(&mut rng)));
            return;
        }
        out.extend_from_slice(seed);
        // Mostly one or two changes, sometimes many: near-valid inputs reach deep code.
        let changes = 1 + rng.random_range(0..8u32).saturating_sub(4) * 2;
        for _ in 0..changes {
            self.change(&mut rng, out);
        }
        if self.shape != Shape::Fixed {
            out.truncate(self.max_len);
        }
    }

    /// Any byte, or for text a printable ASCII one (or a line break) but one time in 64.
    fn random_byte(&self, rng: &mut ChaCha8Rng) -> u8 {
        if self.shape != Shape::Text || rng.random_range(0..64u32) == 0 {
            return rng.random();
        }
        match rng.random_range(0..96u8) {
            95 => b'\n',
            c => b' ' + c,
        }
    }

    fn change(&self, rng: &mut ChaCha8Rng, out: &mut Vec<u8>) {
        let ops = match self.shape {
            Shape::Fixed => 4,
            Shape::Bytes => 8,
            Shape::Text => 12,
        };
        if out.is_empty() {
            out.push(BYTES[rng.random_range(0..BYTES.len())]);
            return;
        }
        let len = out.len();
        let op = match rng.random_range(0..ops) {
            // Text: binary field values would only fail the UTF-8 check; numbers instead.
            1..=3 if self.shape == Shape::Text => 8 + rng.random_range(0..2),
            op => op,
        };
        match op {
            0 => {
                // Text stays ASCII: a reader's UTF-8 check is not what is being fuzzed.
                let bits = if self.shape == Shape::Text { 7 } else { 8 };
                let i = rng.random_range(0..len);
                out[i] ^= 1 << rng.random_range(0..bits);
            }
            1 => {
                let i = rng.random_range(0..len);
                out[i] = BYTES[rng.random_range(0..BYTES.len())];
            }
            2 => {
                // Aligned, as a field of a #[repr(C)] message is.
                let v = WIDE[rng.random_range(0..WIDE.len())].to_le_bytes();
                let at = rng.random_range(0..len.div_ceil(8)) * 8;
                for (k, b) in v.iter().enumerate() {
                    if let Some(x) = out.get_mut(at + k) {
                        *x = *b;
                    }
                }
            }
            3 => {
                let v = NARROW[rng.random_range(0..NARROW.len())].to_le_bytes();
                let at = rng.random_range(0..len.div_ceil(4)) * 4;
                for (k, b) in v.iter().enumerate() {
                    if let Some(x) = out.get_mut(at + k) {
                        *x = *b;
                    }
                }
            }
            4 => {
                let at = rng.random_range(0..=len);
                let n = rng.random_range(1..=16);
                let bytes: Vec<u8> = (0..n).map(|_| self.random_byte(rng)).collect();
                out.splice(at..at, bytes);
            }
            5 => {
                let at = rng.random_range(0..len);
                let n = rng.random_range(1..=(len - at).min(64));
                out.drain(at..at + n);
            }
            6 => {
                // A run of the input repeated in place: lengths and counts that disagree.
                let at = rng.random_range(0..len);
                let n = rng.random_range(1..=(len - at).min(256));
                let copy = out[at..at + n].to_vec();
                let to = rng.random_range(0..=len);
                out.splice(to..to, copy);
            }
            7 => {
                out.truncate(rng.random_range(0..len));
            }
            8 | 9 => replace_number(rng, out),
            10 => edit_line(rng, out, false),
            _ => edit_line(rng, out, true),
        }
    }
}

/// Replaces one number of a text with a hostile one.
fn replace_number(rng: &mut ChaCha8Rng, out: &mut Vec<u8>) {
    let starts: Vec<usize> = (0..out.len())
        .filter(|&i| out[i].is_ascii_digit() && (i == 0 || !out[i - 1].is_ascii_alphanumeric()))
        .collect();
    if starts.is_empty() {
        return;
    }
    let from = starts[rng.random_range(0..starts.len())];
    let to = (from..out.len())
        .find(|&i| {
            !matches!(
                out[i],
                b'0'..=b'9' | b'.' | b'e' | b'E' | b'-' | b'+' | b'_'
            )
        })
        .unwrap_or(out.len());
    let with = HOSTILE_NUMBERS[rng.random_range(0..HOSTILE_NUMBERS.len())];
    out.splice(from..to, with.bytes());
}

/// Removes one line, or repeats it (a key given twice, an array row too many).
fn edit_line(rng: &mut ChaCha8Rng, out: &mut Vec<u8>, repeat: bool) {
    let breaks: Vec<usize> = std::iter::once(0)
        .chain((0..out.len()).filter(|&i| out[i] == b'\n').map(|i| i + 1))
        .filter(|&i| i < out.len())
        .collect();
    let start = breaks[rng.random_range(0..breaks.len())];
    let end = (start..out.len())
        .find(|&i| out[i] == b'\n')
        .map_or(out.len(), |i| i + 1);
    if repeat {
        let line = out[start..end].to_vec();
        out.splice(end..end, line);
    } else {
        out.drain(start..end);
    }
}

/// SplitMix64 of the key and index: independent streams for nearby indexes.
fn mix(key: u64, index: u64) -> u64 {
    let mut z = key ^ index.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_input_depends_on_its_key_and_index_alone() {
        let seeds = vec![b"a = 1.5\nb = [1, 2]\n".to_vec()];
        let m = Mutator::new(&seeds, Shape::Text, 1024);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for i in 0..200 {
            m.input(7, i, &mut a);
            m.input(7, i, &mut b);
            assert_eq!(a, b);
        }
        let distinct: std::collections::BTreeSet<Vec<u8>> = (0..200)
            .map(|i| {
                m.input(7, i, &mut a);
                a.clone()
            })
            .collect();
        assert!(distinct.len() > 150, "{}", distinct.len());
    }

    #[test]
    fn fixed_inputs_keep_their_length_and_others_their_limit() {
        let seeds = vec![vec![0u8; 40]];
        let fixed = Mutator::new(&seeds, Shape::Fixed, 40);
        let free = Mutator::new(&seeds, Shape::Bytes, 48);
        let mut out = Vec::new();
        for i in 0..2000 {
            fixed.input(1, i, &mut out);
            assert_eq!(out.len(), 40);
            free.input(1, i, &mut out);
            assert!(out.len() <= 48);
        }
    }
}
