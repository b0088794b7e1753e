//! What the bench measures of processes, from `/proc`: resident memory and threads of the
//! processes a run starts (sampled while they live), and the CPU time of the children this
//! process has waited for.

use std::collections::BTreeMap;
use std::path::Path;
use std::process::Child;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

/// How often the sampler looks at the processes.
const SAMPLE_EVERY: Duration = Duration::from_millis(100);

/// The largest resident set and thread count seen per process, and which processes were seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Footprint {
    /// Processes sampled at least once.
    pub processes: usize,
    /// The largest resident set of any of them, MiB.
    pub peak_rss_mib: f64,
    /// The median over processes of each one's largest resident set, MiB.
    pub median_rss_mib: f64,
    /// The median over processes of each one's largest anonymous resident memory (`RssAnon`:
    /// heap, stacks — what each process adds; the rest of the resident set is the binary's and
    /// the libraries' pages, which every process of the run shares), MiB.
    pub median_anon_mib: f64,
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
    thread: JoinHandle<BTreeMap<u32, Status>>,
}

impl Sampler {
    /// Starts sampling `watch` every 100 ms.
    pub fn start(watch: Watch) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut peaks: BTreeMap<u32, Status> = BTreeMap::new();
            while !flag.load(Ordering::Relaxed) {
                for pid in watched(&watch) {
                    if let Some(now) = status_of(pid) {
                        let peak = peaks.entry(pid).or_default();
                        *peak = Status {
                            rss_kib: peak.rss_kib.max(now.rss_kib),
                            anon_kib: peak.anon_kib.max(now.anon_kib),
                            threads: peak.threads.max(now.threads),
                        };
                    }
                }
                std::thread::sleep(SAMPLE_EVERY);
            }
            peaks
        });
        Self { stop, thread }
    }

    /// Stops and summarises.
    pub fn finish(self) -> Footprint {
        self.stop.store(true, Ordering::Relaxed);
        let peaks = self.thread.join().unwrap_or_default();
        let sorted_mib = |kib: fn(&Status) -> u64| {
            let mut mib: Vec<f64> = peaks.values().map(|s| kib(s) as f64 / 1024.0).collect();
            mib.sort_by(f64::total_cmp);
            mib
        };
        let rss = sorted_mib(|s| s.rss_kib);
        let anon = sorted_mib(|s| s.anon_kib);
        Footprint {
            processes: peaks.len(),
            peak_rss_mib: rss.last().copied().unwrap_or(0.0),
            median_rss_mib: rss.get(rss.len() / 2).copied().unwrap_or(0.0),
            median_anon_mib: anon.get(anon.len() / 2).copied().unwrap_or(0.0),
            max_threads: peaks.values().map(|s| s.threads).max().unwrap_or(0),
        }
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
    /// `RssAnon`, KiB.
    anon_kib: u64,
    /// `Threads`.
    threads: u64,
}

/// `VmRSS`, `RssAnon` and `Threads` from `/proc/<pid>/status`.
fn status_of(pid: u32) -> Option<Status> {
    let status =
        std::fs::read_to_string(Path::new("/proc").join(pid.to_string()).join("status")).ok()?;
    let field = |name: &str| {
        status
            .lines()
            .find_map(|l| l.strip_prefix(name))
            .and_then(|rest| rest.split_whitespace().next()?.parse::<u64>().ok())
    };
    Some(Status {
        rss_kib: field("VmRSS:")?,
        anon_kib: field("RssAnon:")?,
        threads: field("Threads:")?,
    })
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
