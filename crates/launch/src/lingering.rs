//! What a process that outlives its SIGKILL is doing: each of its threads' state, the kernel
//! function it sleeps in and, where readable (root), its kernel stack — from
//! `/proc/<pid>/task/*`. A SIGKILLed thread exits as soon as it leaves an uninterruptible sleep
//! (state `D`), so these lines name what holds the process.

use std::fmt::Write as _;
use std::path::Path;

/// Kernel stack frames shown per thread.
const FRAMES_SHOWN: usize = 8;

/// One line per thread of process `pid`: `tid name state wchan=… stack=… | …`; a note instead
/// when `/proc` has no such process (it ended meanwhile, or this is not Linux).
///
/// ```
/// let text = launch::lingering::threads_of(std::process::id());
/// assert!(text.lines().count() >= 1, "{text}");
/// ```
pub fn threads_of(pid: u32) -> String {
    let tasks = Path::new("/proc").join(pid.to_string()).join("task");
    let Ok(entries) = std::fs::read_dir(&tasks) else {
        return format!("  (no {}: the process is gone)", tasks.display());
    };
    let mut tids: Vec<String> = entries
        .filter_map(Result::ok)
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    tids.sort();
    let mut text = String::new();
    for tid in tids {
        let dir = tasks.join(&tid);
        let read = |name: &str| std::fs::read_to_string(dir.join(name)).unwrap_or_default();
        let name = read("comm");
        let stat = read("stat");
        // The state follows the parenthesised name, which may itself hold spaces or ')'.
        let state = stat
            .rsplit_once(") ")
            .and_then(|(_, rest)| rest.split_whitespace().next())
            .unwrap_or("?");
        let wchan = read("wchan");
        let stack: Vec<String> = read("stack")
            .lines()
            .take(FRAMES_SHOWN)
            .map(|frame| frame.split_once("] ").map_or(frame, |(_, f)| f).to_owned())
            .collect();
        let _ = write!(text, "  {tid} {} {state} wchan={wchan}", name.trim());
        if !stack.is_empty() {
            let _ = write!(text, " stack={}", stack.join(" | "));
        }
        text.push('\n');
    }
    text
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_thread_of_this_process_gets_a_line_with_its_state() {
        let (started_tx, started) = std::sync::mpsc::channel();
        let worker = std::thread::Builder::new()
            .name("lingering-probe".into())
            .spawn(move || {
                // The thread names itself as it starts: only then is its line complete.
                started_tx.send(()).unwrap();
                std::thread::park_timeout(std::time::Duration::from_secs(5));
            })
            .unwrap();
        started.recv().unwrap();
        let text = threads_of(std::process::id());
        let line = text
            .lines()
            .find(|l| l.contains(" lingering-probe "))
            .unwrap_or_else(|| panic!("no line of the probe thread: {text}"));
        let state = line.split_whitespace().nth(2).unwrap_or_default();
        assert!(["R", "S"].contains(&state), "{line}");
        assert!(line.contains("wchan="), "{line}");
        worker.thread().unpark();
        worker.join().unwrap();
    }

    #[test]
    fn a_process_that_is_gone_is_named_as_such() {
        // PIDs never reach u32::MAX.
        assert!(threads_of(u32::MAX).contains("the process is gone"));
    }
}
