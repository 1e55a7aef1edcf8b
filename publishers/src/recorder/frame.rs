//! The byte layout of one message in the recorder's ring: a fixed header, then the payload.
//!
//! A frame is committed to the ring in one piece, so the writer thread sees all of it or none.
//! Frames may wrap around the end of the ring, so they are copied in and out of the ring's two
//! slices.

use rtrb::{Consumer, Producer};

/// Bytes of a frame header: topic (u16, then 6 zero bytes), payload length, stamp, seq, each a
/// little-endian u64 word.
pub(super) const HEADER_LEN: usize = 32;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct FrameHeader {
    pub topic: u16,
    pub stamp_ns: u64,
    pub seq: u64,
}

/// Writes one frame if the ring has room for all of it. No allocation, lock or syscall.
pub(super) fn push(ring: &mut Producer<u8>, header: FrameHeader, payload: &[u8]) -> bool {
    let Ok(mut chunk) = ring.write_chunk(HEADER_LEN + payload.len()) else {
        return false;
    };
    let mut words = [[0; 8]; HEADER_LEN / 8];
    words[0][..2].copy_from_slice(&header.topic.to_le_bytes());
    words[1] = (payload.len() as u64).to_le_bytes();
    words[2] = header.stamp_ns.to_le_bytes();
    words[3] = header.seq.to_le_bytes();
    let (first, second) = chunk.as_mut_slices();
    scatter(first, second, 0, words.as_flattened());
    scatter(first, second, HEADER_LEN, payload);
    chunk.commit_all();
    true
}

/// Takes the oldest frame off the ring, its payload into `payload`; `None` if the ring is empty.
pub(super) fn pop(ring: &mut Consumer<u8>, payload: &mut Vec<u8>) -> Option<FrameHeader> {
    let mut words = [[0; 8]; HEADER_LEN / 8];
    {
        // Peek at the header, without committing it, to learn the frame's length.
        let peek = ring.read_chunk(HEADER_LEN).ok()?;
        let (first, second) = peek.as_slices();
        gather(first, second, 0, words.as_flattened_mut());
    }
    let header = FrameHeader {
        topic: u16::from_le_bytes([words[0][0], words[0][1]]),
        stamp_ns: u64::from_le_bytes(words[2]),
        seq: u64::from_le_bytes(words[3]),
    };
    // Written from a usize by `push` in this process, so the cast is lossless.
    let len = u64::from_le_bytes(words[1]) as usize;
    // Frames are committed whole, so once a header is visible its payload is too.
    let chunk = ring.read_chunk(HEADER_LEN + len).ok()?;
    payload.resize(len, 0);
    let (first, second) = chunk.as_slices();
    gather(first, second, HEADER_LEN, payload);
    chunk.commit_all();
    Some(header)
}

/// Copies `src` into the ring slots `first ++ second`, starting `at` bytes in.
fn scatter(first: &mut [u8], second: &mut [u8], at: usize, src: &[u8]) {
    let (head_at, tail_at) = (at.min(first.len()), at.saturating_sub(first.len()));
    let (head, tail) = src.split_at((first.len() - head_at).min(src.len()));
    first[head_at..][..head.len()].copy_from_slice(head);
    second[tail_at..][..tail.len()].copy_from_slice(tail);
}

/// Copies the ring slots `first ++ second`, starting `at` bytes in, into `dst`.
fn gather(first: &[u8], second: &[u8], at: usize, dst: &mut [u8]) {
    let (head_at, tail_at) = (at.min(first.len()), at.saturating_sub(first.len()));
    let (head, tail) = dst.split_at_mut((first.len() - head_at).min(dst.len()));
    head.copy_from_slice(&first[head_at..][..head.len()]);
    tail.copy_from_slice(&second[tail_at..][..tail.len()]);
}

#[cfg(test)]
mod tests {
    use rtrb::RingBuffer;

    use super::*;

    #[test]
    fn frames_round_trip_across_the_end_of_the_ring() {
        // 100 bytes hold one 32 + 40 byte frame at a time, so every second frame wraps.
        let (mut tx, mut rx) = RingBuffer::new(100);
        let mut payload = Vec::new();
        for i in 0..10u8 {
            let header = FrameHeader {
                topic: u16::from(i) * 1000,
                stamp_ns: u64::from(i) << 40,
                seq: u64::MAX - u64::from(i),
            };
            let sent: Vec<u8> = (0..40).map(|b| b ^ i).collect();
            assert!(push(&mut tx, header, &sent));
            assert!(!push(&mut tx, header, &sent), "the ring holds one frame");
            assert_eq!(pop(&mut rx, &mut payload), Some(header));
            assert_eq!(payload, sent);
            assert_eq!(pop(&mut rx, &mut payload), None);
        }
    }
}
