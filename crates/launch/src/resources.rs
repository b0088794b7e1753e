//! What N processes need, checked against what this machine and its limits allow before the
//! first spawn: memory at the measured footprint of one process, the launcher's file
//! descriptors (the embedded router's link and the watchdog pipe of every child), and threads
//! under the user's process limit. The soft descriptor limit is raised to what the run needs
//! where the hard limit allows; otherwise the launch is refused with the limit and the largest
//! N that fits, instead of driving the machine out of memory.
//!
//! The arithmetic ([`Needs`], [`Limits::refuse`]) is pure; [`Limits::of_this_machine`] reads
//! `/proc` and `getrlimit`.

/// Memory one more agent or supervisor process takes from `MemAvailable`: measured 2.0–2.1 MiB
/// (the 1,000-agent wall ring took 2,039–2,118 MiB, the launcher's 124–131 MiB included;
/// 2.7 MiB with a position-independent executable, docs/PERFORMANCE.md), rounded up with room.
/// Not the resident set of one process (about 7 MiB), most of which is the binary's pages,
/// shared by every process of the run.
pub const MEMORY_PER_PROCESS: u64 = 4 * 1024 * 1024;
/// Threads of one child process: 5 measured (one tokio worker, Zenoh's runtimes handed over),
/// with room for Zenoh's blocking pool.
pub const THREADS_PER_PROCESS: u64 = 8;
/// Descriptors the launcher holds per child: its router link, the watchdog pipe, and a spare.
pub const DESCRIPTORS_PER_PROCESS: u64 = 4;
/// Descriptors the launcher needs for itself: the run folder's files, its own Zenoh session,
/// the router's listener, the runtime.
pub const DESCRIPTORS_BASE: u64 = 256;
/// Memory the launcher needs for itself (its router, the recording buffers).
pub const MEMORY_BASE: u64 = 256 * 1024 * 1024;

/// What a run of `processes` local child processes needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Needs {
    /// Child processes on this host (agents not `--external`, and the supervisor).
    pub processes: u64,
}

impl Needs {
    /// Resident memory, bytes.
    pub fn memory(&self) -> u64 {
        MEMORY_BASE + self.processes * MEMORY_PER_PROCESS
    }
    /// The launcher's file descriptors.
    pub fn descriptors(&self) -> u64 {
        DESCRIPTORS_BASE + self.processes * DESCRIPTORS_PER_PROCESS
    }
    /// Threads of the children.
    pub fn threads(&self) -> u64 {
        self.processes * THREADS_PER_PROCESS
    }
}

/// What this machine allows; `None` where it could not be read (then it is not checked).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// `MemAvailable` of `/proc/meminfo`, bytes.
    pub memory_available: Option<u64>,
    /// The soft `RLIMIT_NOFILE`, after raising it as far as the run needs and the hard limit
    /// allows: the descriptors the launcher may open.
    pub descriptors: Option<u64>,
    /// The soft `RLIMIT_NPROC`: threads the user may have.
    pub threads_of_user: Option<u64>,
}

/// A run that does not fit on this machine.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{processes} processes do not fit on this machine: they need {need} of {what}, and {limit} is {have}; at most {largest_agents} agents fit (fewer agents, or run some with --external on other hosts)"
)]
pub struct DoesNotFit {
    /// The processes asked for.
    pub processes: u64,
    /// What does not suffice.
    pub what: &'static str,
    /// The limit's name.
    pub limit: &'static str,
    /// What the run needs, as text.
    pub need: String,
    /// What the limit allows, as text.
    pub have: String,
    /// The largest number of agents that fits (the supervisor counted as one more process).
    pub largest_agents: u64,
}

fn mib(bytes: u64) -> String {
    format!("{} MiB", bytes / (1024 * 1024))
}

impl Limits {
    /// The first limit `needs` exceeds, if any.
    ///
    /// ```
    /// use launch::resources::{Limits, Needs};
    /// let machine = Limits { memory_available: Some(24 << 30), descriptors: Some(1 << 20), threads_of_user: Some(95_000) };
    /// assert!(machine.refuse(Needs { processes: 1_001 }).is_none());
    /// let refused = machine.refuse(Needs { processes: 100_001 }).unwrap();
    /// assert_eq!(refused.limit, "MemAvailable");
    /// // (24 GiB - 256 MiB for the launcher) / 4 MiB = 6,080 processes, the supervisor one of them.
    /// assert_eq!(refused.largest_agents, 6_079);
    /// ```
    pub fn refuse(&self, needs: Needs) -> Option<DoesNotFit> {
        let largest = |have: u64, base: u64, each: u64| have.saturating_sub(base) / each;
        let checks = [
            (
                "memory",
                "MemAvailable",
                self.memory_available,
                needs.memory(),
                MEMORY_BASE,
                MEMORY_PER_PROCESS,
                mib as fn(u64) -> String,
            ),
            (
                "the launcher's file descriptors",
                "RLIMIT_NOFILE",
                self.descriptors,
                needs.descriptors(),
                DESCRIPTORS_BASE,
                DESCRIPTORS_PER_PROCESS,
                |n: u64| n.to_string(),
            ),
            (
                "threads",
                "RLIMIT_NPROC",
                self.threads_of_user,
                needs.threads(),
                0,
                THREADS_PER_PROCESS,
                |n: u64| n.to_string(),
            ),
        ];
        checks
            .into_iter()
            .find_map(|(what, limit, have, need, base, each, show)| {
                let have = have?;
                (need > have).then(|| DoesNotFit {
                    processes: needs.processes,
                    what,
                    limit,
                    need: show(need),
                    have: show(have),
                    largest_agents: largest(have, base, each).saturating_sub(1),
                })
            })
    }

    /// This machine's limits, raising the soft descriptor limit to `descriptors` (or the hard
    /// limit, if lower).
    pub fn of_this_machine(descriptors: u64) -> Self {
        use rustix::process::{Resource, getrlimit, setrlimit};
        let files = getrlimit(Resource::Nofile);
        if let Some(hard) = files.maximum
            && files.current.is_some_and(|soft| soft < descriptors)
        {
            let raised = rustix::process::Rlimit {
                current: Some(descriptors.min(hard)),
                maximum: Some(hard),
            };
            if let Err(e) = setrlimit(Resource::Nofile, raised) {
                tracing::warn!("cannot raise the soft descriptor limit: {e}");
            }
        }
        Self {
            memory_available: memory_available(),
            descriptors: getrlimit(Resource::Nofile).current,
            threads_of_user: getrlimit(Resource::Nproc).current,
        }
    }
}

/// `MemAvailable` of `/proc/meminfo`, bytes.
fn memory_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MACHINE: Limits = Limits {
        memory_available: Some(24 * 1024 * 1024 * 1024),
        descriptors: Some(4096),
        threads_of_user: Some(95_000),
    };

    #[test]
    fn each_limit_is_named_with_the_largest_run_that_fits() {
        let refused = MACHINE
            .refuse(Needs { processes: 1_200 })
            .expect("too many");
        assert_eq!(refused.limit, "RLIMIT_NOFILE");
        assert_eq!(
            refused.largest_agents,
            (4096 - DESCRIPTORS_BASE) / DESCRIPTORS_PER_PROCESS - 1
        );
        // The largest run that fits fits, one more does not.
        let fits = Needs {
            processes: refused.largest_agents + 1,
        };
        assert!(MACHINE.refuse(fits).is_none());
        let one_more = Needs {
            processes: fits.processes + 1,
        };
        assert!(MACHINE.refuse(one_more).is_some());
    }

    #[test]
    fn memory_is_checked_first_and_unknown_limits_not_at_all() {
        let refused = MACHINE
            .refuse(Needs {
                processes: 1_000_000,
            })
            .expect("too many");
        assert_eq!(refused.what, "memory");
        assert!(refused.to_string().contains("at most"), "{refused}");
        let unknown = Limits {
            memory_available: None,
            descriptors: None,
            threads_of_user: None,
        };
        assert!(
            unknown
                .refuse(Needs {
                    processes: 1_000_000
                })
                .is_none()
        );
    }

    #[test]
    fn this_machine_has_memory_and_limits() {
        let limits = Limits::of_this_machine(1024);
        assert!(limits.memory_available.is_some_and(|m| m > 0));
        assert!(limits.descriptors.is_some(), "{limits:?}");
    }
}
