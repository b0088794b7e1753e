//! What the bench measures of processes, from `/proc`: resident memory, proportional share and
//! threads of the processes a run starts (sampled while they live), and the CPU time of the
//! children this process has waited for.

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

/// The largest resident set and thread count seen per process, and which processes were seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Footprint {
    /// Processes sampled at least once; with none, every figure below is NaN.
    pub processes: usize,
    /// The largest resident set of any of them (its `VmHWM`, the kernel's own peak, which
    /// counts growth between samples too), MiB.
    pub peak_rss_mib: f64,
    /// The median over processes of each one's peak resident set (`VmHWM`), MiB.
    pub median_rss_mib: f64,
    /// The median over processes of each one's largest anonymous resident memory (`RssAnon`:
    /// heap, stacks — what each process adds; the rest of the resident set is the binary's and
    /// the libraries' pages, which every process of the run shares), MiB.
    pub median_anon_mib: f64,
    /// The median over processes of each one's proportional set size when its resident set was
    /// largest (`Pss` of `smaps_rollup`: its own pages plus, of each page it shares with k
    /// processes, 1/k — what the process costs the machine's memory, which its resident set
    /// does not say), MiB.
    pub median_pss_mib: f64,
    /// The most threads any of them had.
    pub max_threads: u64,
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
    thread: JoinHandle<BTreeMap<u32, Peaks>>,
}

/// What the sampler keeps of one process: the largest of each status field, and the
/// proportional set size at the sample where the resident set was largest.
#[derive(Debug, Default)]
struct Peaks {
    status: Status,
    pss_at_peak_kib: Option<u64>,
}

impl Sampler {
    /// Starts sampling `watch` every `every` ([`ROUTINE_SAMPLING`], [`FINE_SAMPLING`]).
    pub fn start(watch: Watch, every: Duration) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut peaks: BTreeMap<u32, Peaks> = BTreeMap::new();
            while !flag.load(Ordering::Relaxed) {
                for pid in watched(&watch) {
                    if let Some(now) = status_of(pid) {
                        let seen = peaks.entry(pid).or_default();
                        // `smaps_rollup` walks the page tables: read only when the resident
                        // set grows, which after the start is seldom.
                        if now.rss_kib > seen.status.rss_kib
                            && let Some(pss) = pss_kib_of(pid)
                        {
                            seen.pss_at_peak_kib = Some(pss);
                        }
                        seen.status = Status {
                            rss_kib: seen.status.rss_kib.max(now.rss_kib),
                            peak_rss_kib: seen.status.peak_rss_kib.max(now.peak_rss_kib),
                            anon_kib: seen.status.anon_kib.max(now.anon_kib),
                            threads: seen.status.threads.max(now.threads),
                        };
                    }
                }
                std::thread::sleep(every);
            }
            peaks
        });
        Self { stop, thread }
    }

    /// Stops and summarises.
    pub fn finish(self) -> Footprint {
        self.stop.store(true, Ordering::Relaxed);
        let peaks = self.thread.join().unwrap_or_default();
        summarise(&peaks)
    }
}

/// The footprint of what the sampler kept: medians over processes, and the largest.
fn summarise(peaks: &BTreeMap<u32, Peaks>) -> Footprint {
    // Sorted, of the processes that have the figure (a process that ended between its status
    // and its `smaps_rollup` has no share).
    let sorted_mib = |kib: &dyn Fn(&Peaks) -> Option<u64>| {
        let mut mib: Vec<f64> = peaks
            .values()
            .filter_map(|p| Some(kib(p)? as f64 / 1024.0))
            .collect();
        mib.sort_by(f64::total_cmp);
        mib
    };
    let median_of = |mib: &[f64]| mib.get(mib.len() / 2).copied().unwrap_or(f64::NAN);
    let rss = sorted_mib(&|p| Some(p.status.peak_rss_kib));
    let anon = sorted_mib(&|p| Some(p.status.anon_kib));
    let pss = sorted_mib(&|p| p.pss_at_peak_kib);
    Footprint {
        processes: peaks.len(),
        peak_rss_mib: rss.last().copied().unwrap_or(f64::NAN),
        median_rss_mib: median_of(&rss),
        median_anon_mib: median_of(&anon),
        median_pss_mib: median_of(&pss),
        max_threads: peaks.values().map(|p| p.status.threads).max().unwrap_or(0),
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

/// `Pss` of `/proc/<pid>/smaps_rollup`, KiB.
fn pss_kib_of(pid: u32) -> Option<u64> {
    field(&proc_file(pid, "smaps_rollup")?, "Pss:")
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
    fn this_process_has_a_proportional_share_within_its_resident_set() {
        let me = std::process::id();
        let status = status_of(me).expect("/proc/self/status");
        let pss = pss_kib_of(me).expect("/proc/self/smaps_rollup");
        assert!(pss > 0, "{pss}");
        // A proportional share counts each private page once and each shared page in part;
        // the resident set counts every page in full (the two reads are moments apart, so
        // allow the heap a little growth in between).
        assert!(
            pss <= status.rss_kib + 1024,
            "pss {pss} KiB, rss {} KiB",
            status.rss_kib
        );
        assert!(
            pss >= status.anon_kib / 2,
            "pss {pss} KiB, anon {} KiB",
            status.anon_kib
        );
    }

    #[test]
    fn the_footprint_is_the_median_process_and_its_share_at_its_peak() {
        let process = |rss_kib: u64, anon_kib: u64, threads: u64, pss_kib: Option<u64>| Peaks {
            status: Status {
                // A sample that missed the peak: the kernel's peak is what counts.
                rss_kib: rss_kib - 512,
                peak_rss_kib: rss_kib,
                anon_kib,
                threads,
            },
            pss_at_peak_kib: pss_kib,
        };
        let peaks = BTreeMap::from([
            (10, process(16 * 1024, 1024, 5, Some(3 * 1024))),
            (11, process(17 * 1024, 2048, 6, Some(4 * 1024))),
            (12, process(20 * 1024, 3072, 4, None)),
        ]);
        let footprint = summarise(&peaks);
        assert_eq!(footprint.processes, 3);
        assert_eq!(footprint.peak_rss_mib, 20.0);
        assert_eq!(footprint.median_rss_mib, 17.0);
        assert_eq!(footprint.median_anon_mib, 2.0);
        // Shares of 3 and 4 MiB, the third never read; of two, the upper.
        assert_eq!(footprint.median_pss_mib, 4.0);
        assert_eq!(footprint.max_threads, 6);
    }

    #[test]
    fn a_run_whose_processes_were_never_sampled_has_no_figures_not_zeros() {
        let footprint = summarise(&BTreeMap::new());
        assert_eq!(footprint.processes, 0);
        for figure in [
            footprint.peak_rss_mib,
            footprint.median_rss_mib,
            footprint.median_anon_mib,
            footprint.median_pss_mib,
        ] {
            assert!(figure.is_nan(), "{footprint:?}");
        }
    }
}
