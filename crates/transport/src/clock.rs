//! The host's monotonic clock, for every process of a run: CLOCK_MONOTONIC in nanoseconds and
//! the identity of that clock (docs/PROTOCOL.md §9.6, §9.10).

use std::hash::{Hash, Hasher};

/// Nanoseconds on this host's monotonic clock.
///
/// ```
/// let (a, b) = (transport::clock::monotonic_ns(), transport::clock::monotonic_ns());
/// assert!(b >= a);
/// ```
pub fn monotonic_ns() -> u64 {
    let now = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    now.tv_sec as u64 * 1_000_000_000 + now.tv_nsec as u64
}

/// This host's monotonic clock: a hash of the kernel's boot id, which two processes share
/// exactly when they read the same CLOCK_MONOTONIC; 0 if the boot id cannot be read (0 matches
/// no clock).
pub fn clock_id() -> u64 {
    match std::fs::read_to_string("/proc/sys/kernel/random/boot_id") {
        Ok(id) => {
            let mut hasher = std::collections::hash_map::DefaultHasher::new();
            id.trim().hash(&mut hasher);
            hasher.finish().max(1)
        }
        Err(_) => 0,
    }
}
