//! What the server accepts: every bound in one place (docs/serve.md lists them).

use std::time::Duration;

/// The server's bounds.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    /// Live sessions at most.
    pub sessions: usize,
    /// A session idle this long is closed.
    pub idle: Duration,
    /// When the store is full, a session idle this long may be replaced by a new one.
    pub evict_after: Duration,
    /// Largest request body, bytes.
    pub body_bytes: usize,
    /// Largest field magnitude, mT.
    pub field_mt: f64,
    /// Largest |angle| of a field direction or a psi, degrees.
    pub angle_deg: f64,
    /// Moves kept in a session's path (beyond: export and reset).
    pub history: usize,
    /// Tip-trace points kept per session.
    pub trace_points: usize,
    /// Events kept per session's log.
    pub events: usize,
    /// Longest robot accepted from a file, mm (bounds the rod model's size).
    pub robot_length_mm: f64,
    /// Most parts accepted in a robot file.
    pub robot_parts: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            sessions: 32,
            idle: Duration::from_secs(30 * 60),
            evict_after: Duration::from_secs(60),
            body_bytes: 256 * 1024,
            field_mt: 50.0,
            angle_deg: 720.0,
            history: 10_000,
            trace_points: 20_000,
            events: 2_000,
            robot_length_mm: 500.0,
            robot_parts: 64,
        }
    }
}
