//! swivel's latency benchmarks: IPC, loop jitter, NMPC timing and end to end, reported with
//! hdrhistogram.
