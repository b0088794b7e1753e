//! What the bench measures of processes, from `/proc`: resident memory, proportional share,
//! private memory and threads of the processes a run starts (sampled while they live), and the
//! CPU time of the children this process has waited for.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Child;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

/// How often the sampler looks at the processes of a run that lasts seconds or more.
pub const ROUTINE_SAMPLING: Duration = Duration::from_millis(100);

/// How often it looks at the few processes of a run that may last a tenth of a second (a
/// 1,000-tick ring of two), so that it sees them at all and close to their end.
pub const FINE_SAMPLING: Duration = Duration::from_millis(5);

/// Every how many samples the sampler reads the `smaps_rollup` of every process: the kernel
/// walks the page tables for it, which for a hundred processes at every sample would take the
/// run's CPU.
const SAMPLES_PER_SHARE_READING: u32 = 10;

/// What the processes of a run took: their resident sets and threads (the largest seen per
/// process), and their proportional shares and private memory at one moment when the most of
/// them ran at once.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Footprint {
    /// Processes sampled at least once; with none, every figure below is NaN.
    pub processes: usize,
    /// The largest resident set of any of them (its `VmHWM`, the kernel's own peak, which
    /// counts growth between samples too), MiB.
    pub peak_rss_mib: f64,
    /// The median over processes of each one's peak resident set (`VmHWM`), MiB.
    pub median_rss_mib: f64,
    /// The median over processes of each one's largest anonymous resident memory (`RssAnon`:
    /// heap, stacks), MiB.
    pub median_anon_mib: f64,
    /// The processes alive at the reading of `pss` and `private`: of the readings of every
    /// live process's `smaps_rollup`, the last one with the most processes alive.
    pub read_together: usize,
    /// Proportional set size (`Pss`: the process's own pages plus, of each page it shares with
    /// k processes, 1/k). Summed over the processes of a run it is the memory they take
    /// together, which the resident set, counting every shared page in full, does not say.
    pub pss: Spread,
    /// Private memory (`Private_Clean` + `Private_Dirty`): the pages no other process maps,
    /// what ending this one process would give back.
    pub private: Spread,
    /// The most threads any of them had.
    pub max_threads: u64,
}

/// One figure over processes, MiB (NaN when no process had it).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Spread {
    /// The mean over processes.
    pub mean_mib: f64,
    /// The median over processes.
    pub median_mib: f64,
    /// The largest.
    pub max_mib: f64,
}

impl Spread {
    /// Of `kib`, one figure per process; the median of an even count is the upper middle one.
    fn of_kib(kib: impl Iterator<Item = u64>) -> Self {
        let mut mib: Vec<f64> = kib.map(|k| k as f64 / 1024.0).collect();
        mib.sort_by(f64::total_cmp);
        let mean_mib = if mib.is_empty() {
            f64::NAN
        } else {
            mib.iter().sum::<f64>() / mib.len() as f64
        };
        Spread {
            mean_mib,
            median_mib: median_of_sorted(&mib),
            max_mib: mib.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// The middle value of sorted `mib` (the upper middle one of an even count; NaN when empty).
fn median_of_sorted(mib: &[f64]) -> f64 {
    mib.get(mib.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Which processes a sampler watches.
#[derive(Debug, Clone)]
pub enum Watch {
    /// The children of this pid whose first argument is this subcommand (`flotilla launch`'s
    /// agents: `agent`).
    ChildrenRunning { parent: u32, subcommand: String },
    /// Exactly these pids.
    Pids(Vec<u32>),
}

/// Samples `/proc` on a thread until stopped.
pub struct Sampler {
    stop: Arc<AtomicBool>,
    thread: JoinHandle<Samples>,
}

/// What the sampler keeps: each process's largest status figures, and the reading of shares
/// with the most processes alive (the latest of equals).
#[derive(Debug, Default)]
struct Samples {
    peaks: BTreeMap<u32, Status>,
    shares: BTreeMap<u32, Share>,
}

impl Sampler {
    /// Starts sampling `watch` every `every` ([`ROUTINE_SAMPLING`], [`FINE_SAMPLING`]).
    pub fn start(watch: Watch, every: Duration) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut samples = Samples::default();
            let mut since_shares = SAMPLES_PER_SHARE_READING;
            while !flag.load(Ordering::Relaxed) {
                let pids = watched(&watch);
                for &pid in &pids {
                    if let Some(now) = status_of(pid) {
                        let seen = samples.peaks.entry(pid).or_default();
                        *seen = Status {
                            rss_kib: seen.rss_kib.max(now.rss_kib),
                            peak_rss_kib: seen.peak_rss_kib.max(now.peak_rss_kib),
                            anon_kib: seen.anon_kib.max(now.anon_kib),
                            threads: seen.threads.max(now.threads),
                        };
                    }
                }
                // The first sample that sees processes reads their shares at once (a short
                // run may not last until the next reading).
                since_shares += 1;
                if since_shares >= SAMPLES_PER_SHARE_READING
                    || (samples.shares.is_empty() && !pids.is_empty())
                {
                    since_shares = 0;
                    let reading: BTreeMap<u32, Share> = pids
                        .iter()
                        .filter_map(|&pid| Some((pid, share_of(pid)?)))
                        .collect();
                    if !reading.is_empty() && reading.len() >= samples.shares.len() {
                        samples.shares = reading;
                    }
                }
                std::thread::sleep(every);
            }
            samples
        });
        Self { stop, thread }
    }

    /// Stops and summarises.
    pub fn finish(self) -> Footprint {
        self.stop.store(true, Ordering::Relaxed);
        let samples = self.thread.join().unwrap_or_default();
        summarise(&samples)
    }
}

/// The footprint of what the sampler kept: medians over processes, and the largest.
fn summarise(samples: &Samples) -> Footprint {
    let sorted_mib = |kib: &dyn Fn(&Status) -> u64| {
        let mut mib: Vec<f64> = samples
            .peaks
            .values()
            .map(|p| kib(p) as f64 / 1024.0)
            .collect();
        mib.sort_by(f64::total_cmp);
        mib
    };
    let rss = sorted_mib(&|p| p.peak_rss_kib);
    let anon = sorted_mib(&|p| p.anon_kib);
    Footprint {
        processes: samples.peaks.len(),
        peak_rss_mib: rss.last().copied().unwrap_or(f64::NAN),
        median_rss_mib: median_of_sorted(&rss),
        median_anon_mib: median_of_sorted(&anon),
        read_together: samples.shares.len(),
        pss: Spread::of_kib(samples.shares.values().map(|s| s.pss_kib)),
        private: Spread::of_kib(samples.shares.values().map(|s| s.private_kib)),
        max_threads: samples.peaks.values().map(|p| p.threads).max().unwrap_or(0),
    }
}

fn watched(watch: &Watch) -> Vec<u32> {
    match watch {
        Watch::Pids(pids) => pids.clone(),
        Watch::ChildrenRunning { parent, subcommand } => {
            let Ok(entries) = std::fs::read_dir("/proc") else {
                return Vec::new();
            };
            entries
                .filter_map(|e| e.ok()?.file_name().to_str()?.parse::<u32>().ok())
                .filter(|&pid| parent_of(pid) == Some(*parent))
                .filter(|&pid| first_argument(pid).as_deref() == Some(subcommand.as_str()))
                .collect()
        }
    }
}

/// The parent pid, from `/proc/<pid>/stat` (the field after the parenthesised name).
fn parent_of(pid: u32) -> Option<u32> {
    let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    let after_name = &stat[stat.rfind(')')? + 1..];
    after_name.split_whitespace().nth(1)?.parse().ok()
}

fn first_argument(pid: u32) -> Option<String> {
    let cmdline = std::fs::read(format!("/proc/{pid}/cmdline")).ok()?;
    let arg = cmdline.split(|&b| b == 0).nth(1)?;
    Some(String::from_utf8_lossy(arg).into_owned())
}

/// One sample of `/proc/<pid>/status`.
#[derive(Debug, Clone, Copy, Default)]
struct Status {
    /// `VmRSS`, KiB.
    rss_kib: u64,
    /// `VmHWM`: the largest `VmRSS` the process has had, KiB.
    peak_rss_kib: u64,
    /// `RssAnon`, KiB.
    anon_kib: u64,
    /// `Threads`.
    threads: u64,
}

/// `VmRSS`, `VmHWM`, `RssAnon` and `Threads` from `/proc/<pid>/status`.
fn status_of(pid: u32) -> Option<Status> {
    let status = proc_file(pid, "status")?;
    Some(Status {
        rss_kib: field(&status, "VmRSS:")?,
        peak_rss_kib: field(&status, "VmHWM:")?,
        anon_kib: field(&status, "RssAnon:")?,
        threads: field(&status, "Threads:")?,
    })
}

/// One reading of `/proc/<pid>/smaps_rollup`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Share {
    /// `Pss`, KiB.
    pss_kib: u64,
    /// `Private_Clean` + `Private_Dirty`, KiB.
    private_kib: u64,
}

/// `Pss` and private memory from `/proc/<pid>/smaps_rollup`, if the process still exists.
fn share_of(pid: u32) -> Option<Share> {
    let rollup = proc_file(pid, "smaps_rollup")?;
    Some(Share {
        pss_kib: field(&rollup, "Pss:")?,
        private_kib: field(&rollup, "Private_Clean:")? + field(&rollup, "Private_Dirty:")?,
    })
}

/// `/proc/<pid>/<name>`, if the process still exists.
fn proc_file(pid: u32, name: &str) -> Option<String> {
    std::fs::read_to_string(Path::new("/proc").join(pid.to_string()).join(name)).ok()
}

/// The number after `name` on its line of a `/proc` file of `Name: value [kB]` lines.
fn field(text: &str, name: &str) -> Option<u64> {
    text.lines()
        .find_map(|l| l.strip_prefix(name))
        .and_then(|rest| rest.split_whitespace().next()?.parse().ok())
}

/// CPU seconds (user + system) of every child of this process that has been waited for, and
/// of their waited-for descendants (`cutime + cstime` of `/proc/self/stat`).
pub fn children_cpu_seconds() -> anyhow::Result<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat")?;
    let after_name = &stat[stat
        .rfind(')')
        .ok_or_else(|| anyhow::anyhow!("odd /proc/self/stat"))?
        + 1..];
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    // After the name: state is field 3 of stat(5), so cutime (16) and cstime (17) are at 13, 14.
    let ticks = |i: usize| -> anyhow::Result<f64> {
        Ok(fields
            .get(i)
            .ok_or_else(|| anyhow::anyhow!("/proc/self/stat is short"))?
            .parse::<f64>()?)
    };
    let per_second = rustix::param::clock_ticks_per_second() as f64;
    Ok((ticks(13)? + ticks(14)?) / per_second)
}

/// Kills and reaps `child` if it still runs (a bench step that failed half-way).
pub fn reap(child: &mut Child) {
    if matches!(child.try_wait(), Ok(None)) {
        let _ = child.kill();
    }
    let _ = child.wait();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn this_process_has_a_proportional_share_between_its_private_memory_and_its_resident_set() {
        let me = std::process::id();
        let status = status_of(me).expect("/proc/self/status");
        let share = share_of(me).expect("/proc/self/smaps_rollup");
        assert!(share.private_kib > 0, "{share:?}");
        // A proportional share counts each private page once and each shared page in part;
        // the resident set counts every page in full (the reads are moments apart, so allow
        // the heap a little growth in between).
        assert!(share.private_kib <= share.pss_kib + 1024, "{share:?}");
        assert!(
            share.pss_kib <= status.rss_kib + 1024,
            "{share:?}, rss {} KiB",
            status.rss_kib
        );
        assert!(
            share.private_kib >= status.anon_kib / 2,
            "{share:?}, anon {} KiB",
            status.anon_kib
        );
    }

    #[test]
    fn the_footprint_is_the_median_peak_and_the_spread_of_the_shares_read_together() {
        let status = |rss_kib: u64, anon_kib: u64, threads: u64| Status {
            // A sample that missed the peak: the kernel's peak is what counts.
            rss_kib: rss_kib - 512,
            peak_rss_kib: rss_kib,
            anon_kib,
            threads,
        };
        let share = |pss_mib: u64, private_mib: u64| Share {
            pss_kib: pss_mib * 1024,
            private_kib: private_mib * 1024,
        };
        let samples = Samples {
            peaks: BTreeMap::from([
                (10, status(16 * 1024, 1024, 5)),
                (11, status(17 * 1024, 2048, 6)),
                (12, status(20 * 1024, 3072, 4)),
            ]),
            // Process 12 had ended before the reading.
            shares: BTreeMap::from([(10, share(3, 1)), (11, share(5, 2))]),
        };
        let footprint = summarise(&samples);
        assert_eq!(footprint.processes, 3);
        assert_eq!(footprint.peak_rss_mib, 20.0);
        assert_eq!(footprint.median_rss_mib, 17.0);
        assert_eq!(footprint.median_anon_mib, 2.0);
        assert_eq!(footprint.read_together, 2);
        assert_eq!(
            footprint.pss,
            Spread {
                mean_mib: 4.0,
                // Of two, the upper.
                median_mib: 5.0,
                max_mib: 5.0
            }
        );
        assert_eq!(footprint.private.mean_mib, 1.5);
        assert_eq!(footprint.private.max_mib, 2.0);
        assert_eq!(footprint.max_threads, 6);
    }

    #[test]
    fn a_run_whose_processes_were_never_sampled_has_no_figures_not_zeros() {
        let footprint = summarise(&Samples::default());
        assert_eq!(footprint.processes, 0);
        assert_eq!(footprint.read_together, 0);
        for figure in [
            footprint.peak_rss_mib,
            footprint.median_rss_mib,
            footprint.median_anon_mib,
            footprint.pss.mean_mib,
            footprint.pss.median_mib,
            footprint.pss.max_mib,
            footprint.private.mean_mib,
            footprint.private.median_mib,
            footprint.private.max_mib,
        ] {
            assert!(figure.is_nan(), "{footprint:?}");
        }
    }
}
