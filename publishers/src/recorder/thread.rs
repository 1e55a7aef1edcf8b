//! The recorder's writer thread: drains the ring into a [`RecordingWriter`], off the real-time
//! thread.

use std::io::{Seek, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering, fence};
use std::thread::{self, JoinHandle};
use std::time::Duration;

use rtrb::{Consumer, RingBuffer};

use super::frame::{self, HEADER_LEN};
use super::producer::Lost;
use super::{RecorderProducer, RecordingError, RecordingWriter, TopicId};

/// How long the writer thread sleeps when it finds the ring empty. The ring must absorb this long
/// of pushes; polling (rather than waking the thread) keeps `push` free of syscalls.
const IDLE: Duration = Duration::from_millis(1);

/// What a finished recorder did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecorderStats {
    /// Messages written to the recording.
    pub written: u64,
    /// Messages lost because the ring was full.
    pub dropped: u64,
    /// Messages refused for an unknown topic or a payload of the wrong size.
    pub rejected: u64,
    /// Size of the finished recording in bytes.
    pub bytes: u64,
}

/// Starts recorders: a lock-free byte ring from the real-time thread to a writer thread.
pub struct Recorder;

impl Recorder {
    /// Moves `writer`, with its topics registered, to a new writer thread fed by a ring of
    /// `ring_bytes` bytes. Each message takes 32 bytes of frame header plus its payload there.
    pub fn spawn<W>(
        writer: RecordingWriter<W>,
        ring_bytes: usize,
    ) -> Result<(RecorderProducer, RecorderHandle), RecordingError>
    where
        W: Write + Seek + Send + 'static,
    {
        let payload_sizes: Box<[usize]> = writer.topics().map(|(_, size)| size).collect();
        let largest = writer.topics().max_by_key(|&(_, size)| size);
        if let Some((topic, size)) = largest
            && HEADER_LEN + size > ring_bytes
        {
            return Err(RecordingError::RingTooSmall {
                ring_bytes,
                frame_bytes: HEADER_LEN + size,
                topic: topic.to_owned(),
            });
        }
        let largest = largest.map_or(0, |(_, size)| size);
        let (tx, rx) = RingBuffer::new(ring_bytes);
        let stop = Arc::new(AtomicBool::new(false));
        let lost = Arc::new(Lost::default());
        let thread = thread::Builder::new()
            .name("swivel-recorder".into())
            .spawn({
                let stop = Arc::clone(&stop);
                move || run(writer, rx, &stop, largest)
            })?;
        let producer = RecorderProducer::new(tx, payload_sizes, Arc::clone(&lost));
        let handle = RecorderHandle {
            stop,
            lost,
            thread: Some(thread),
        };
        Ok((producer, handle))
    }
}

/// Messages written and the recording's size, as the writer thread reports them.
type Written = Result<(u64, u64), RecordingError>;

/// Ends a recorder. Dropping the handle (or the producer) ends it too, finishing the file.
pub struct RecorderHandle {
    stop: Arc<AtomicBool>,
    lost: Arc<Lost>,
    /// `None` once joined.
    thread: Option<JoinHandle<Written>>,
}

impl RecorderHandle {
    /// Writes everything pushed before this call, finishes the file and joins the writer thread.
    pub fn finish(mut self) -> Result<RecorderStats, RecordingError> {
        let (written, bytes) = self
            .stop_and_join()
            .expect("only finish and drop join, and finish consumes the handle")
            .map_err(|_| RecordingError::ThreadPanicked)??;
        Ok(RecorderStats {
            written,
            dropped: self.lost.dropped.load(Ordering::Relaxed),
            rejected: self.lost.rejected.load(Ordering::Relaxed),
            bytes,
        })
    }

    fn stop_and_join(&mut self) -> Option<thread::Result<Written>> {
        self.stop.store(true, Ordering::Release);
        self.thread.take().map(JoinHandle::join)
    }
}

impl Drop for RecorderHandle {
    fn drop(&mut self) {
        // The error, if any, has nowhere to go; `finish` is the way to see it.
        let _ = self.stop_and_join();
    }
}

/// The writer thread: pops frames until told to stop or the producer is gone, flushing whenever
/// the ring runs empty, so that a crash loses at most the open chunk.
fn run<W: Write + Seek>(
    mut writer: RecordingWriter<W>,
    mut ring: Consumer<u8>,
    stop: &AtomicBool,
    largest_payload: usize,
) -> Written {
    let mut payload = Vec::with_capacity(largest_payload);
    let mut written = 0;
    loop {
        // Decide before draining, so that the drain below sees everything pushed before the
        // stop or the producer's drop. The fence pairs with the release of the producer's
        // reference count, which `is_abandoned` reads relaxed.
        let ending = stop.load(Ordering::Acquire) || ring.is_abandoned();
        fence(Ordering::Acquire);
        let mut drained = 0;
        while let Some(header) = frame::pop(&mut ring, &mut payload) {
            writer.write(TopicId(header.topic), header.stamp_ns, header.seq, &payload)?;
            drained += 1;
        }
        written += drained;
        if ending {
            break;
        }
        if drained > 0 {
            writer.flush()?;
        } else {
            thread::sleep(IDLE);
        }
    }
    let mut w = writer.finish()?;
    let bytes = w.stream_position()?;
    Ok((written, bytes))
}
