//! Helpers of the `launch_*` end-to-end tests: run the real `flotilla` binary in a fresh run
//! folder, read what it wrote, and check that no process it started is left.
//!
//! Every wait is for an event (a process exit, a file, a log line) with a generous hang guard;
//! nothing sleeps a fixed time to assume that something happened.

use std::io::{BufRead, BufReader, Lines, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdout, Command, ExitStatus, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use serde_json::Value;

/// How long any single wait may take before the test fails as hung.
pub const HANG_GUARD: Duration = Duration::from_secs(240);

/// The binary under test: this build's, or the one `FLOTILLA_E2E_BINARY` names (to measure
/// another build with the same tests).
pub fn flotilla() -> &'static str {
    static BINARY: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    BINARY.get_or_init(|| {
        std::env::var("FLOTILLA_E2E_BINARY")
            .unwrap_or_else(|_| env!("CARGO_BIN_EXE_flotilla").to_owned())
    })
}

/// The repository root (scenario files are given relative to it).
pub fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// A run folder path that does not exist yet, unique to this test and process.
pub fn fresh_dir(name: &str) -> RunDir {
    let base = Path::new(env!("CARGO_TARGET_TMPDIR")).join("launch-tests");
    std::fs::create_dir_all(&base).expect("create the test base folder");
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    let dir = base.join(format!("{name}-{}-{nanos:08x}", std::process::id()));
    assert!(!dir.exists(), "{} exists already", dir.display());
    RunDir(dir)
}

/// A test's run folder: deleted when the test passes, kept (with its logs and recording) when
/// it fails, so that a suite run does not leave a gigabyte of folders behind but a failure can
/// still be read.
#[derive(Debug)]
pub struct RunDir(PathBuf);

impl std::ops::Deref for RunDir {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for RunDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for RunDir {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("the failed test's run folder is kept: {}", self.0.display());
        } else if let Err(e) = std::fs::remove_dir_all(&self.0)
            && e.kind() != std::io::ErrorKind::NotFound
        {
            eprintln!("cannot remove the run folder {}: {e}", self.0.display());
        }
    }
}

/// What a finished `flotilla` process left.
#[derive(Debug)]
pub struct Finished {
    /// Its exit status.
    pub status: ExitStatus,
    /// Its stdout.
    pub stdout: String,
    /// Its stderr.
    pub stderr: String,
    /// Wall time it took.
    pub elapsed: Duration,
}

impl Finished {
    /// The exit code (panics on death by signal).
    pub fn code(&self) -> i32 {
        self.status
            .code()
            .unwrap_or_else(|| panic!("killed by a signal: {self:?}"))
    }
}

/// Starts `flotilla args…` with piped output.
pub fn start(args: &[&str]) -> Child {
    Command::new(flotilla())
        .args(args)
        .env("FLOTILLA_LOG", "info")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start flotilla")
}

/// Waits for `child` to end (at most [`HANG_GUARD`], then kills it and fails).
pub fn finish(mut child: Child) -> Finished {
    let started = Instant::now();
    let mut stdout = child.stdout.take().expect("piped stdout");
    let mut stderr = child.stderr.take().expect("piped stderr");
    let out = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stdout.read_to_string(&mut s);
        s
    });
    let err = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = stderr.read_to_string(&mut s);
        s
    });
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait for flotilla") {
            break status;
        }
        if started.elapsed() > HANG_GUARD {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "flotilla still ran after {HANG_GUARD:?}; stderr so far:\n{}",
                err.join().unwrap_or_default()
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Finished {
        status,
        stdout: out.join().unwrap_or_default(),
        stderr: err.join().unwrap_or_default(),
        elapsed: started.elapsed(),
    }
}

/// Runs `flotilla args…` to its end.
pub fn run(args: &[&str]) -> Finished {
    finish(start(args))
}

/// `flotilla launch SCENARIO --out DIR --progress lines`; asserts exit code `code`.
pub fn launch(scenario: &Path, out: &Path, code: i32) -> Finished {
    let scenario = scenario.to_str().expect("utf-8 path");
    let out_text = out.to_str().expect("utf-8 path");
    let finished = run(&["launch", scenario, "--out", out_text, "--progress", "lines"]);
    assert_eq!(
        finished.code(),
        code,
        "flotilla launch {scenario}\nstdout:\n{}\nstderr:\n{}",
        finished.stdout,
        finished.stderr
    );
    assert_no_process_left(out);
    finished
}

/// `flotilla simulate SCENARIO --out DIR`; asserts exit code `code`.
pub fn simulate(scenario: &Path, out: &Path, code: i32) -> Finished {
    let scenario = scenario.to_str().expect("utf-8 path");
    let finished = run(&["simulate", scenario, "--out", out.to_str().expect("utf-8")]);
    assert_eq!(finished.code(), code, "simulate: {}", finished.stderr);
    finished
}

/// `summary.json` of a run folder.
pub fn summary(dir: &Path) -> Value {
    let text = std::fs::read_to_string(dir.join("summary.json"))
        .unwrap_or_else(|e| panic!("{}/summary.json: {e}", dir.display()));
    serde_json::from_str(&text).expect("summary.json is JSON")
}

/// `events.jsonl` of a run folder.
pub fn events(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join("events.jsonl"))
        .expect("events.jsonl")
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON object per line"))
        .collect()
}

/// `consensus.final` of a summary.
pub fn finals(summary: &Value) -> Vec<Vec<f64>> {
    summary["consensus"]["final"]
        .as_array()
        .expect("consensus.final")
        .iter()
        .map(|row| {
            row.as_array()
                .expect("a row")
                .iter()
                .map(|x| x.as_f64().expect("a number"))
                .collect()
        })
        .collect()
}

/// The largest |a − b| over two `consensus.final` tables of the same shape.
pub fn largest_difference(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    assert_eq!(a.len(), b.len(), "different numbers of agents");
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| {
            assert_eq!(x.len(), y.len(), "different ξ dimensions");
            x.iter().zip(y).map(|(p, q)| (p - q).abs())
        })
        .fold(0.0, f64::max)
}

/// Asserts that a launch and a simulation of the same scenario agree: finals within 1e-12,
/// the same alive agents, ticks and message counters (sent, received, dropped).
pub fn assert_launch_equals_simulate(launched: &Value, simulated: &Value) {
    let difference = largest_difference(&finals(launched), &finals(simulated));
    assert!(
        difference <= 1e-12,
        "launch and simulate differ by {difference:e}\nlaunch: {:?}\nsimulate: {:?}",
        finals(launched),
        finals(simulated)
    );
    for key in ["agents", "agents_alive", "ticks", "final_time"] {
        assert_eq!(launched[key], simulated[key], "{key}");
    }
    assert_eq!(
        launched["consensus"]["alive"], simulated["consensus"]["alive"],
        "alive agents"
    );
    for counter in ["sent", "received", "dropped"] {
        assert_eq!(
            launched["messages"][counter], simulated["messages"][counter],
            "messages.{counter} (docs/PROTOCOL.md §9.2)"
        );
    }
    assert_eq!(launched["messages"]["rejected"], 0);
}

/// Asserts that two run folders hold byte-identical `telemetry.csv` and `events.jsonl` (a
/// stepped launch and `simulate` of one scenario, or two launches), naming the first line that
/// differs.
pub fn assert_same_run_files(a: &Path, b: &Path) {
    for file in ["telemetry.csv", "events.jsonl"] {
        let read = |dir: &Path| {
            std::fs::read_to_string(dir.join(file))
                .unwrap_or_else(|e| panic!("{}/{file}: {e}", dir.display()))
        };
        let (one, two) = (read(a), read(b));
        if one != two {
            let line = one
                .lines()
                .zip(two.lines())
                .position(|(x, y)| x != y)
                .unwrap_or(one.lines().count().min(two.lines().count()));
            panic!(
                "{file} differs between {} and {} from line {}:\n{:?}\n{:?}",
                a.display(),
                b.display(),
                line + 1,
                one.lines().nth(line),
                two.lines().nth(line)
            );
        }
    }
}

/// The child PIDs `launch` recorded in `<run>/logs/pids.json`.
pub fn child_pids(dir: &Path) -> Vec<(String, u32)> {
    let text = std::fs::read_to_string(dir.join("logs/pids.json"))
        .unwrap_or_else(|e| panic!("{}/logs/pids.json: {e}", dir.display()));
    let json: Value = serde_json::from_str(&text).expect("pids.json is JSON");
    json["children"]
        .as_array()
        .expect("children")
        .iter()
        .filter_map(|c| {
            Some((
                c["name"].as_str()?.to_owned(),
                u32::try_from(c["pid"].as_u64()?).ok()?,
            ))
        })
        .collect()
}

/// Whether process `pid` exists and is not a zombie.
pub fn is_running(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => !stat
            .rsplit(')')
            .next()
            .is_some_and(|rest| rest.trim_start().starts_with('Z')),
        Err(_) => false,
    }
}

/// Waits (at most [`HANG_GUARD`]) until none of the processes in `<run>/logs/pids.json` runs.
pub fn assert_no_process_left(dir: &Path) {
    let pids = child_pids(dir);
    assert!(!pids.is_empty(), "pids.json lists no child");
    let started = Instant::now();
    loop {
        let left: Vec<&(String, u32)> = pids.iter().filter(|(_, pid)| is_running(*pid)).collect();
        if left.is_empty() {
            return;
        }
        assert!(
            started.elapsed() < HANG_GUARD,
            "still running after {HANG_GUARD:?}: {left:?}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Writes a scenario file into `dir` (created) and returns its path.
pub fn write_scenario(dir: &Path, name: &str, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).expect("scenario folder");
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write the scenario");
    path
}

/// Kills and reaps a child when dropped, so a failing test leaves no router or launcher.
pub struct Reaped(pub Child);

impl Drop for Reaped {
    fn drop(&mut self) {
        if self.0.try_wait().ok().flatten().is_none() {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

impl Reaped {
    /// Waits for the child to exit; fails the test once [`HANG_GUARD`] has passed since
    /// `started`.
    pub fn wait_within_guard(&mut self, started: Instant) -> ExitStatus {
        loop {
            if let Some(status) = self.0.try_wait().expect("wait for the launcher") {
                return status;
            }
            assert!(started.elapsed() < HANG_GUARD, "the launch hung");
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

/// A tokio runtime for a test's own Zenoh client.
pub fn runtime() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .expect("a tokio runtime")
}

/// `flotilla router ARGS` (ARGS with a `--listen` on a free port): the router, the endpoint its
/// first line names, and the rest of its standard output.
pub fn start_router(args: &[&str]) -> (Reaped, String, Lines<BufReader<ChildStdout>>) {
    let mut router = Command::new(flotilla())
        .arg("router")
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start flotilla router");
    let mut lines = BufReader::new(router.stdout.take().expect("piped stdout")).lines();
    let router = Reaped(router);
    let first = lines
        .next()
        .expect("the router prints its endpoint")
        .expect("utf-8");
    let endpoint = first
        .strip_prefix("flotilla router listening on ")
        .unwrap_or_else(|| panic!("unexpected first line {first:?}"))
        .to_owned();
    assert!(
        !endpoint.ends_with(":0"),
        "the free port is resolved: {endpoint}"
    );
    (router, endpoint, lines)
}

/// The lines of `stream`, read on a thread of their own.
pub fn lines_of(stream: impl Read + Send + 'static) -> mpsc::Receiver<String> {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stream).lines().map_while(Result::ok) {
            if tx.send(line).is_err() {
                break;
            }
        }
    });
    rx
}

/// No process of the run panicked (a panic message in any log).
pub fn assert_no_panic_in_logs(dir: &Path) {
    for entry in std::fs::read_dir(dir.join("logs")).expect("logs/") {
        let path = entry.expect("a log").path();
        if path.extension().is_some_and(|e| e == "log") {
            let log = std::fs::read_to_string(&path).expect("read a log");
            assert!(
                !log.contains("panicked"),
                "{} shows a panic:\n{log}",
                path.display()
            );
        }
    }
}

/// The `pattern-*` events of a run folder: (kind, pattern index, time).
pub fn pattern_events(dir: &Path) -> Vec<(String, u64, f64)> {
    events(dir)
        .iter()
        .filter_map(|e| {
            let kind = e["kind"].as_str()?;
            kind.starts_with("pattern-").then(|| {
                (
                    kind.to_owned(),
                    e["index"].as_u64().unwrap_or(0),
                    e["time"].as_f64().unwrap_or(-1.0),
                )
            })
        })
        .collect()
}

/// Each of a two-pattern sequence's patterns starts and completes exactly once, in order.
pub fn assert_every_pattern_once_in_order(dir: &Path) {
    let kinds: Vec<(String, u64)> = pattern_events(dir)
        .into_iter()
        .map(|(kind, index, _)| (kind, index))
        .collect();
    let expected: Vec<(String, u64)> = [
        ("pattern-start", 1),
        ("pattern-complete", 1),
        ("pattern-start", 2),
        ("pattern-complete", 2),
    ]
    .iter()
    .map(|(kind, index)| ((*kind).to_owned(), *index))
    .collect();
    assert_eq!(
        kinds, expected,
        "each pattern starts and completes exactly once, in order"
    );
}
