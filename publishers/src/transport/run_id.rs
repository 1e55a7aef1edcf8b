//! The per-run prefix of every service name, so two runs on one machine never see each other's data.

use crate::transport::TransportError;

/// A run identifier: 1–64 characters of `[A-Za-z0-9_-]`.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RunId(String);

impl RunId {
    /// Longest run id accepted; keeps service names well inside iceoryx2's limits.
    pub const MAX_LEN: usize = 64;

    /// Checks and wraps `id`.
    pub fn new(id: &str) -> Result<Self, TransportError> {
        let ok = !id.is_empty()
            && id.len() <= Self::MAX_LEN
            && id
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
        if ok {
            Ok(RunId(id.to_owned()))
        } else {
            Err(TransportError::BadRunId(id.to_owned()))
        }
    }

    /// A run id unlikely to collide with any other on this machine: a label (cut to 24 characters),
    /// the process id and the time.
    /// For launchers and tests, never for nodes (it reads the clock).
    pub fn unique(label: &str) -> Result<Self, TransportError> {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map(|d| d.as_nanos())
            .unwrap_or(0);
        let label: String = label.chars().take(24).collect();
        Self::new(&format!("{label}-{}-{nanos:x}", std::process::id()))
    }

    /// The id as given.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// `swivel/<run-id>/<topic>`.
    pub fn service_name(&self, topic: &str) -> String {
        format!("swivel/{}/{topic}", self.0)
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_ids_are_checked() {
        assert!(RunId::new("run-1_a").is_ok());
        assert!(RunId::new("").is_err());
        assert!(RunId::new("a/b").is_err());
        assert!(RunId::new(&"x".repeat(65)).is_err());
        assert_eq!(
            RunId::new("r1").unwrap().service_name("imu/base"),
            "swivel/r1/imu/base"
        );
    }
}
