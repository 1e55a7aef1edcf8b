//! Append-only MCAP recording of (topic, stamp, payload bytes), written off the real-time thread.
