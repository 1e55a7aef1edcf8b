//! The byte sink shared between the MCAP writer and the recording, so the recording can flush it
//! without closing the open chunk.
//!
//! `mcap::Writer::flush` always ends the current chunk, which would make chunk boundaries (and so
//! the file's bytes) depend on when the writer thread happened to find its ring empty. `mcap` owns
//! the sink and offers no other way to reach it, hence the shared handle. Only one thread ever
//! uses it, so the lock is never contended.

use std::io::{self, Seek, SeekFrom, Write};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

pub(super) struct SharedSink<W>(Arc<Mutex<W>>);

impl<W> SharedSink<W> {
    /// Returns the sink and a second handle to it (for the MCAP writer).
    pub(super) fn new(inner: W) -> (Self, Self) {
        let shared = Arc::new(Mutex::new(inner));
        (Self(Arc::clone(&shared)), Self(shared))
    }

    /// Unwraps the sink once the other handle has been dropped.
    pub(super) fn into_inner(self) -> W {
        Arc::into_inner(self.0)
            .expect("the MCAP writer's handle is dropped before the sink is unwrapped")
            .into_inner()
            .unwrap_or_else(PoisonError::into_inner)
    }

    // A poisoned lock only means an earlier write panicked; the sink itself is still usable and
    // the error, if any, is reported by the write that failed.
    fn lock(&self) -> MutexGuard<'_, W> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl<W: Write> Write for SharedSink<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.lock().write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.lock().write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.lock().flush()
    }
}

impl<W: Seek> Seek for SharedSink<W> {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        self.lock().seek(pos)
    }

    // Delegated so that a `BufWriter` answers from its buffer instead of flushing to seek.
    fn stream_position(&mut self) -> io::Result<u64> {
        self.lock().stream_position()
    }
}
