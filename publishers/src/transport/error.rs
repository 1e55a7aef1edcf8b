//! What can go wrong creating or using a port. Each error names the service it concerns.

use thiserror::Error;

/// A transport failure.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum TransportError {
    #[error("invalid run id {0:?}: use 1-64 characters of [A-Za-z0-9_-]")]
    BadRunId(String),
    #[error("cannot create iceoryx2 node {node}: {reason}")]
    Node { node: String, reason: String },
    #[error("service {service}: {limit} is {max}, no more can be created")]
    Limit {
        service: String,
        limit: &'static str,
        max: usize,
    },
    #[error(
        "service {service}: cannot reserve shared memory for the publisher ({bytes} bytes of payload); \
         check /dev/shm space and RLIMIT_MEMLOCK"
    )]
    SharedMemory { service: String, bytes: usize },
    #[error("service {service}: exists with a different message type or layout")]
    IncompatibleType { service: String },
    #[error("service {service}: cannot open or create: {reason}")]
    Service { service: String, reason: String },
    #[error("service {service}: cannot create port: {reason}")]
    Port { service: String, reason: String },
    #[error("service {service}: send failed: {reason}")]
    Send { service: String, reason: String },
    #[error("service {service}: receive failed: {reason}")]
    Receive { service: String, reason: String },
}
