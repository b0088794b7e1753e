//! The run's origin on this process's clock (docs/PROTOCOL.md §9.6, §9.10).

pub use transport::clock::{clock_id, monotonic_ns};
use wire::RunOrigin;

/// The origin of a run on this host's clock, now.
pub fn origin_now() -> RunOrigin {
    RunOrigin {
        clock: clock_id(),
        monotonic_ns: monotonic_ns(),
    }
}

/// Where the run's origin lies on this process's clock.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct RunClock {
    origin_ns: Option<u64>,
    clock: u64,
}

impl RunClock {
    pub(crate) fn new() -> Self {
        Self {
            origin_ns: None,
            clock: clock_id(),
        }
    }

    /// Takes the run's origin from `origin` if it is on this clock, else from now (a process
    /// on another host: its ticks then lag the others' by `Start`'s delivery time).
    pub(crate) fn start(&mut self, origin: RunOrigin) {
        self.origin_ns = Some(if origin.clock != 0 && origin.clock == self.clock {
            origin.monotonic_ns
        } else {
            monotonic_ns()
        });
    }

    /// Nanoseconds since the origin (0 before it).
    pub(crate) fn elapsed_ns(&self) -> u64 {
        self.origin_ns
            .map_or(0, |o| monotonic_ns().saturating_sub(o))
    }

    /// Microseconds since the origin, for a message's `sent_us` (0 before it).
    pub(crate) fn sent_us(&self) -> u64 {
        self.elapsed_ns() / 1_000
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_origin_on_this_clock_is_taken_as_it_is_and_a_foreign_one_is_replaced_by_now() {
        let mut clock = RunClock::new();
        assert_eq!(clock.elapsed_ns(), 0, "before the start");
        let earlier = monotonic_ns().saturating_sub(5_000_000_000);
        clock.start(RunOrigin {
            clock: clock_id(),
            monotonic_ns: earlier,
        });
        if clock_id() != 0 {
            assert!(clock.elapsed_ns() >= 5_000_000_000);
        }
        let mut foreign = RunClock::new();
        foreign.start(RunOrigin {
            clock: clock_id().wrapping_add(1).max(1),
            monotonic_ns: earlier,
        });
        assert!(foreign.elapsed_ns() < 5_000_000_000);
    }
}
