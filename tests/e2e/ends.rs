//! Every end of a launch writes the run folder, the folder is nobody else's to steer, and the
//! run's socket is private (docs/RUN-FOLDER.md, docs/PROTOCOL.md §9.12, docs/SECURITY.md):
//!
//! - an agent frozen (SIGSTOP) past the lease is lost, and in wall mode rejoins; the run
//!   completes with the loss recorded and `flotilla replay` of the folder holds;
//! - a SIGKILL of the `--router` ends the run at once, incomplete, with the folder written, and
//!   so does a SIGHUP of the launcher;
//! - `--out` refuses what cannot be a run folder (exit 2, one line);
//! - as root: links planted by another user while a run writes receive nothing, and a run folder
//!   too long for a socket address still gets a Unix socket in a private folder, whatever that
//!   user squatted in /tmp, and no TCP listener.
//!
//! Root-only tests print why they are skipped when run as another user.

use std::os::unix::fs::{FileTypeExt, MetadataExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Instant;

use crate::support::*;

/// The uid of this process (from `/proc/self/status`).
fn my_uid() -> u32 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("Uid:"))
        .and_then(|ids| ids.split_whitespace().nth(1))
        .and_then(|euid| euid.parse().ok())
        .expect("an effective uid")
}

/// Whether the test may act as root; prints why it is skipped when not.
fn root_or_skip(test: &str) -> bool {
    let root = my_uid() == 0;
    if !root {
        eprintln!("{test}: skipped: needs root (to act as another user with setpriv)");
    }
    root
}

/// The user the root-only tests act as: `nobody`.
const OTHER: u32 = 65534;

/// Runs `script` with `sh -c` as user and group [`OTHER`], without supplementary groups.
fn as_other_user(script: &str, args: &[&Path]) -> std::process::Output {
    let out = Command::new("setpriv")
        .args([
            &format!("--reuid={OTHER}"),
            &format!("--regid={OTHER}"),
            "--clear-groups",
            "sh",
            "-c",
            script,
            "sh",
        ])
        .args(args)
        .output()
        .expect("run setpriv");
    assert!(
        out.status.success(),
        "{script} as user {OTHER}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Whether user [`OTHER`] may enter `dir` (every folder above it searchable); prints why the
/// test is skipped when not.
fn other_user_can_enter(dir: &Path, test: &str) -> bool {
    let entered = Command::new("setpriv")
        .args([
            &format!("--reuid={OTHER}"),
            &format!("--regid={OTHER}"),
            "--clear-groups",
            "test",
            "-x",
        ])
        .arg(dir)
        .status()
        .is_ok_and(|s| s.success());
    if !entered {
        eprintln!(
            "{test}: skipped: user {OTHER} cannot enter {} (a folder above it is closed)",
            dir.display()
        );
    }
    entered
}

/// A `flotilla launch` whose stderr is read line by line.
struct Launch {
    child: Reaped,
    lines: mpsc::Receiver<String>,
    seen: Vec<String>,
}

impl Launch {
    /// Starts `flotilla ARGS` with info logs and progress lines on stderr.
    fn start(args: &[&str]) -> Self {
        let mut child = Command::new(flotilla())
            .args(args)
            .env("FLOTILLA_LOG", "info")
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start flotilla launch");
        let lines = lines_of(child.stderr.take().expect("piped stderr"));
        Self {
            child: Reaped(child),
            lines,
            seen: Vec::new(),
        }
    }

    /// Waits for a stderr line that `wanted` accepts and returns it.
    fn wait_for(&mut self, what: &str, wanted: impl Fn(&str) -> bool) -> String {
        loop {
            match self.lines.recv_timeout(HANG_GUARD) {
                Ok(line) => {
                    self.seen.push(line.clone());
                    if wanted(&line) {
                        return line;
                    }
                }
                Err(_) => panic!(
                    "no line with {what} before the hang guard (or stderr closed); stderr:\n{}",
                    self.seen.join("\n")
                ),
            }
        }
    }

    /// Waits for a progress line past tick `ticks` (`launch: tick K/N …`).
    fn wait_for_tick(&mut self, ticks: u64) {
        self.wait_for(&format!("progress past tick {ticks}"), |line| {
            line.strip_prefix("launch: tick ")
                .and_then(|rest| rest.split('/').next())
                .and_then(|k| k.parse::<u64>().ok())
                .is_some_and(|k| k > ticks)
        });
    }

    /// Waits for the launcher's exit; returns its exit code and its whole stderr.
    fn finish(mut self) -> (Option<i32>, String) {
        let status = self.child.wait_within_guard(Instant::now());
        // The reader thread drains the pipe until it closes.
        self.seen.extend(self.lines.iter());
        (status.code(), self.seen.join("\n"))
    }
}

/// Sends `signal` (`STOP`, `CONT`, `KILL`) to process `pid`.
fn signal(pid: u32, signal: &str) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .expect("run kill");
    assert!(status.success(), "kill -{signal} {pid}");
}

/// Resumes a frozen process when dropped, so that a failing test leaves no stopped process
/// (a stopped child cannot see its parent's end).
struct Thaw(u32);

impl Drop for Thaw {
    fn drop(&mut self) {
        let _ = Command::new("kill")
            .args(["-CONT", &self.0.to_string()])
            .status();
    }
}

/// The PID of child `name` (`agent-3`) from `<run>/logs/pids.json`.
fn pid_of(dir: &Path, name: &str) -> u32 {
    child_pids(dir)
        .into_iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{name} in pids.json"))
        .1
}

/// `flotilla replay DIR`'s exit code, its output in the message.
fn assert_replay_holds(dir: &Path) {
    let replayed = run(&["replay", dir.to_str().expect("utf-8")]);
    assert_eq!(
        replayed.code(),
        0,
        "replay of {}:\n{}{}",
        dir.display(),
        replayed.stdout,
        replayed.stderr
    );
}

/// The (tick, agent) of every row of `telemetry.csv`.
fn telemetry_rows(dir: &Path) -> Vec<(u64, u64)> {
    let text = std::fs::read_to_string(dir.join("telemetry.csv")).expect("telemetry.csv");
    text.lines()
        .skip(1)
        .map(|line| {
            let cells: Vec<&str> = line.split(',').collect();
            (
                cells[1].parse().expect("tick"),
                cells[2].parse().expect("agent"),
            )
        })
        .collect()
}

/// The ticks of the `kind` events (`lost`, `rejoin`) of `agent`.
fn event_ticks(dir: &Path, kind: &str, agent: u64) -> Vec<u64> {
    events(dir)
        .iter()
        .filter(|e| e["kind"] == kind && e["agent"] == agent)
        .map(|e| e["tick"].as_u64().expect("tick"))
        .collect()
}

#[test]
fn a_wall_agent_frozen_past_the_lease_is_lost_rejoins_and_the_run_completes() {
    let out = fresh_dir("frozen-wall");
    let fixture = repo("tests/fixtures/ends-wall-freeze.toml");
    let mut launch = Launch::start(&[
        "launch",
        fixture.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "lines",
        "--lease",
        "2",
    ]);
    launch.wait_for_tick(100);
    let frozen = pid_of(&out, "agent-3");
    let thaw = Thaw(frozen);
    signal(frozen, "STOP");
    let stopped = Instant::now();
    launch.wait_for("agent 3 declared lost", |l| {
        l.contains("agent 3's token vanished") && l.contains("it is lost")
    });
    let lost_after = stopped.elapsed();
    signal(frozen, "CONT");
    drop(thaw);
    launch.wait_for("agent 3 back", |l| l.contains("agent 3's token is back"));
    let (code, stderr) = launch.finish();
    assert_eq!(code, Some(0), "stderr:\n{stderr}");
    assert_no_process_left(&out);

    let lost = event_ticks(&out, "lost", 3);
    let rejoined = event_ticks(&out, "rejoin", 3);
    assert_eq!((lost.len(), rejoined.len()), (1, 1), "{:?}", events(&out));
    assert!(
        lost[0] < rejoined[0],
        "lost at {lost:?}, back at {rejoined:?}"
    );
    let s = summary(&out);
    assert_eq!(s["complete"], true, "{s:#}");
    assert_eq!(s["agents_alive"], 6);
    let last = s["ticks"].as_u64().expect("ticks");
    let rows = telemetry_rows(&out);
    let after: Vec<u64> = rows
        .iter()
        .filter(|(tick, agent)| *agent == 3 && *tick > rejoined[0])
        .map(|(tick, _)| *tick)
        .collect();
    assert!(
        after.last() == Some(&last),
        "agent 3 records again after its rejoin, to the last tick {last}: {:?}",
        after.last()
    );
    assert_replay_holds(&out);
    let missing =
        rows.iter().filter(|(_, a)| *a == 1).count() - rows.iter().filter(|(_, a)| *a == 3).count();
    eprintln!(
        "frozen wall agent: lost {:.2} s after SIGSTOP (lease 2 s), events lost at tick {} and rejoin at tick {}; agent 3 has {missing} rows fewer than agent 1",
        lost_after.as_secs_f64(),
        lost[0],
        rejoined[0]
    );
}

#[test]
fn a_stepped_agent_frozen_past_the_lease_is_lost_and_the_others_run_to_the_end() {
    let out = fresh_dir("frozen-stepped");
    let fixture = repo("tests/fixtures/ends-stepped-freeze.toml");
    let mut launch = Launch::start(&[
        "launch",
        fixture.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "lines",
        "--lease",
        "2",
    ]);
    launch.wait_for_tick(200);
    let frozen = pid_of(&out, "agent-3");
    let thaw = Thaw(frozen);
    signal(frozen, "STOP");
    launch.wait_for("agent 3 declared lost", |l| {
        l.contains("agent 3's token vanished") && l.contains("it is lost")
    });
    signal(frozen, "CONT");
    drop(thaw);
    let (code, stderr) = launch.finish();
    assert_eq!(code, Some(0), "stderr:\n{stderr}");
    assert_no_process_left(&out);

    let lost = event_ticks(&out, "lost", 3);
    assert_eq!(lost.len(), 1, "{:?}", events(&out));
    assert!(
        event_ticks(&out, "rejoin", 3).is_empty(),
        "no rejoin in stepped mode"
    );
    let s = summary(&out);
    assert_eq!(s["complete"], true, "{s:#}");
    assert_eq!(s["agents_alive"], 5);
    let last = s["ticks"].as_u64().expect("ticks");
    let rows = telemetry_rows(&out);
    for agent in [1, 2, 4, 5, 6] {
        assert!(
            rows.contains(&(last, agent)),
            "agent {agent} ran to the last tick {last}"
        );
    }
    assert_replay_holds(&out);
    eprintln!("frozen stepped agent: lost at tick {} of {last}", lost[0]);
}

#[test]
fn a_sigkill_of_the_router_ends_the_run_incomplete_with_its_folder_written() {
    let (mut router, endpoint, _router_lines) = start_router(&["--listen", "tcp/127.0.0.1:0"]);
    let out = fresh_dir("router-killed");
    let fixture = repo("tests/fixtures/ends-stepped-freeze.toml");
    let mut launch = Launch::start(&[
        "launch",
        fixture.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--router",
        &endpoint,
        "--progress",
        "lines",
    ]);
    launch.wait_for_tick(200);
    router.0.kill().expect("SIGKILL the router");
    let killed = Instant::now();
    router.0.wait().expect("reap the router");
    let (code, stderr) = launch.finish();
    let ended_after = killed.elapsed();
    assert_eq!(code, Some(3), "stderr:\n{stderr}");
    assert!(stderr.contains("lost the router"), "{stderr}");
    assert_no_process_left(&out);
    let s = summary(&out);
    assert_eq!(s["complete"], false, "{s:#}");
    let reason = s["reason"].as_str().expect("a reason");
    assert!(reason.contains("lost the router"), "{reason}");
    let last = s["last_tick_recorded"].as_u64().expect("last tick");
    assert!(last >= 200, "the telemetry up to the kill is kept: {last}");
    assert_eq!(
        events(&out).first().map(|e| e["kind"].clone()),
        Some("start".into())
    );
    assert_replay_holds(&out);
    eprintln!(
        "router SIGKILLed at tick {last}: the launcher exited {:.2} s later, folder written",
        ended_after.as_secs_f64()
    );
}

#[test]
fn a_sighup_ends_the_run_incomplete_with_its_folder_written() {
    let out = fresh_dir("sighup");
    let fixture = repo("tests/fixtures/ends-stepped-freeze.toml");
    let mut launch = Launch::start(&[
        "launch",
        fixture.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "lines",
    ]);
    launch.wait_for_tick(200);
    signal(launch.child.0.id(), "HUP");
    let (code, stderr) = launch.finish();
    assert_eq!(code, Some(3), "stderr:\n{stderr}");
    assert!(stderr.contains("interrupted by SIGHUP"), "{stderr}");
    assert_no_process_left(&out);
    let s = summary(&out);
    assert_eq!(
        (&s["complete"], &s["interrupted_by"], &s["reason"]),
        (
            &serde_json::Value::Bool(false),
            &serde_json::Value::from("SIGHUP"),
            &serde_json::Value::from("interrupted by SIGHUP")
        ),
        "{s:#}"
    );
    assert_replay_holds(&out);
}

#[test]
fn what_cannot_be_a_run_folder_is_a_usage_error_in_one_line() {
    let base = fresh_dir("bad-out");
    std::fs::create_dir_all(&base).expect("base");
    let scenario = repo("scenarios/consensus-six.toml");
    let file = base.join("a-file");
    std::fs::write(&file, "x").expect("a file");
    let full = base.join("full");
    std::fs::create_dir(&full).expect("folder");
    std::fs::write(full.join("x"), "x").expect("a file in it");
    let open = base.join("open");
    std::fs::create_dir(&open).expect("folder");
    std::fs::set_permissions(&open, std::fs::Permissions::from_mode(0o777)).expect("chmod");
    let refused = |out: &Path, cause: &str| {
        let finished = run(&[
            "launch",
            scenario.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ]);
        assert_eq!(finished.code(), 2, "{}: {}", out.display(), finished.stderr);
        let lines: Vec<&str> = finished.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "one line: {}", finished.stderr);
        assert!(lines[0].contains(cause), "{}", lines[0]);
    };
    refused(&file, "not a folder");
    refused(Path::new("/dev/null"), "not a folder");
    refused(&full, "not empty");
    refused(&open, "may write to it");
    assert_eq!(
        std::fs::read_dir(&open).expect("list").count(),
        0,
        "nothing written"
    );
    if !root_or_skip("a read-only file system") {
        return;
    }
    // A read-only tmpfs, mounted in a mount namespace of its own that ends with the launch.
    let mounted = base.join("read-only");
    std::fs::create_dir(&mounted).expect("mount point");
    let unshare = Command::new("unshare")
        .args([
            "-m",
            "sh",
            "-c",
            "mount -t tmpfs -o ro tmpfs \"$1\" && exec \"$2\" launch \"$3\" --out \"$1/run\"",
            "sh",
        ])
        .args([mounted.as_path(), Path::new(flotilla()), scenario.as_path()])
        .output()
        .expect("run unshare");
    let stderr = String::from_utf8_lossy(&unshare.stderr);
    if stderr.contains("mount:") || stderr.contains("unshare:") {
        eprintln!("a read-only file system: skipped: cannot mount one here: {stderr}");
        return;
    }
    assert_eq!(unshare.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("Read-only file system"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "one line: {stderr}");
}

#[test]
fn links_planted_by_another_user_while_a_run_writes_receive_nothing() {
    if !root_or_skip("links_planted_by_another_user_while_a_run_writes_receive_nothing") {
        return;
    }
    let base = fresh_dir("planted");
    std::fs::create_dir_all(&base).expect("base");
    if !other_user_can_enter(
        &base,
        "links_planted_by_another_user_while_a_run_writes_receive_nothing",
    ) {
        return;
    }
    // What root keeps to itself: a file only root may read or write.
    let secret = base.join("secret");
    std::fs::write(&secret, "root's own\n").expect("secret");
    std::fs::set_permissions(&secret, std::fs::Permissions::from_mode(0o600)).expect("chmod");
    let secret_before = std::fs::metadata(&secret).expect("metadata");
    // Stepped, so that its `[expect]` holds however busy the machine.
    let scenario = repo("scenarios/consensus-six.toml");

    // Their empty folder as --out: refused before anything is written.
    let theirs = base.join("theirs");
    std::fs::create_dir(&theirs).expect("folder");
    std::os::unix::fs::chown(&theirs, Some(OTHER), Some(OTHER)).expect("chown");
    let refused = run(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        theirs.to_str().expect("utf-8"),
    ]);
    assert_eq!(refused.code(), 2, "{}", refused.stderr);
    assert!(
        refused.stderr.contains(&format!("belongs to user {OTHER}")),
        "{}",
        refused.stderr
    );
    assert_eq!(std::fs::read_dir(&theirs).expect("list").count(), 0);

    // A run folder in a folder they own: while the run writes they move it away and put, where
    // it was, a folder of links to the secret under every name the run writes.
    let parent = base.join("their-parent");
    std::fs::create_dir(&parent).expect("parent");
    std::os::unix::fs::chown(&parent, Some(OTHER), Some(OTHER)).expect("chown");
    let out = parent.join("run");
    let mut launch = Launch::start(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "lines",
    ]);
    launch.wait_for_tick(10);
    assert!(out.join("logs").is_dir(), "the run writes its logs");
    let names = [
        "summary.json",
        "events.jsonl",
        "telemetry.csv",
        "run.mcap",
        "scenario.toml",
        "plots/timing.png",
        "plots/information-states.png",
        "logs/pids.json",
        "logs/agent-1.log",
        "zenoh/zenoh.sock",
    ];
    let plant = format!(
        "cd \"$1\" && mv run run.moved && mkdir run run/plots run/logs run/zenoh && for f in {}; do ln -s \"$2\" \"run/$f\"; done",
        names.join(" ")
    );
    as_other_user(&plant, &[&parent, &secret]);
    let (code, stderr) = launch.finish();
    assert_eq!(code, Some(0), "stderr:\n{stderr}");

    let moved = parent.join("run.moved");
    for name in names {
        let planted = out.join(name);
        let link = std::fs::symlink_metadata(&planted).expect("the planted link");
        assert!(link.file_type().is_symlink(), "{name} is still their link");
        assert_eq!(std::fs::read_link(&planted).expect("its target"), secret);
    }
    let secret_after = std::fs::metadata(&secret).expect("metadata");
    assert_eq!(
        std::fs::read_to_string(&secret).expect("read"),
        "root's own\n"
    );
    assert_eq!(
        (
            secret_after.len(),
            secret_after.mtime(),
            secret_after.mtime_nsec()
        ),
        (
            secret_before.len(),
            secret_before.mtime(),
            secret_before.mtime_nsec()
        ),
        "nothing was written through a link"
    );
    // The run's files went into the folder the launcher made, wherever it was moved.
    for name in ["summary.json", "events.jsonl", "telemetry.csv", "run.mcap"] {
        let meta = std::fs::symlink_metadata(moved.join(name)).expect(name);
        assert!(meta.is_file() && meta.uid() == 0, "{name}");
    }
    assert_eq!(summary(&moved)["complete"], true);
    assert_replay_holds(&moved);
}

/// The inodes of the TCP sockets listening on this host (`/proc/net/tcp`, `tcp6`).
fn tcp_listeners() -> Vec<u64> {
    let mut inodes = Vec::new();
    for table in ["/proc/net/tcp", "/proc/net/tcp6"] {
        let Ok(text) = std::fs::read_to_string(table) else {
            continue;
        };
        for line in text.lines().skip(1) {
            let fields: Vec<&str> = line.split_whitespace().collect();
            // `st` 0A is LISTEN; the inode is the tenth field.
            if fields.get(3) == Some(&"0A")
                && let Some(inode) = fields.get(9).and_then(|i| i.parse().ok())
            {
                inodes.push(inode);
            }
        }
    }
    inodes
}

/// The inodes of the sockets process `pid` holds open.
fn socket_inodes(pid: u32) -> Vec<u64> {
    std::fs::read_dir(format!("/proc/{pid}/fd"))
        .expect("the launcher's open files")
        .filter_map(|e| std::fs::read_link(e.ok()?.path()).ok())
        .filter_map(|target| {
            target
                .to_str()?
                .strip_prefix("socket:[")?
                .strip_suffix(']')?
                .parse()
                .ok()
        })
        .collect()
}

#[test]
fn a_run_folder_too_long_for_a_socket_still_runs_on_a_private_unix_socket_and_never_tcp() {
    if !root_or_skip(
        "a_run_folder_too_long_for_a_socket_still_runs_on_a_private_unix_socket_and_never_tcp",
    ) {
        return;
    }
    let base = fresh_dir("long-path");
    std::fs::create_dir_all(&base).expect("base");
    let out = base.join("r".repeat(60)).join("u".repeat(60));
    assert!(out.to_str().expect("utf-8").len() > 108);
    // Another user squats the names a launch used to fall back on for the next PIDs.
    let next_pid: u32 = std::fs::read_to_string("/proc/loadavg")
        .expect("/proc/loadavg")
        .split_whitespace()
        .last()
        .and_then(|p| p.parse().ok())
        .expect("the last PID");
    let squatted: Vec<PathBuf> = (next_pid..next_pid + 400)
        .flat_map(|pid| {
            (0..2).map(move |n| PathBuf::from(format!("/tmp/flotilla-{pid}-{n}.sock.lock")))
        })
        .collect();
    let _remove = RemoveFiles(squatted.clone());
    let list = squatted
        .iter()
        .map(|p| p.to_str().expect("utf-8"))
        .collect::<Vec<_>>()
        .join(" ");
    as_other_user(&format!("touch {list}"), &[]);

    let scenario = repo("scenarios/consensus-six.toml");
    let mut launch = Launch::start(&[
        "launch",
        scenario.to_str().expect("utf-8"),
        "--out",
        out.to_str().expect("utf-8"),
        "--progress",
        "lines",
    ]);
    let line = launch.wait_for("the router's endpoint", |l| {
        l.contains("embedded Zenoh router listening on")
    });
    let endpoint = line
        .split("listening on ")
        .nth(1)
        .expect("an endpoint")
        .trim()
        .to_owned();
    let socket = PathBuf::from(
        endpoint
            .strip_prefix("unixsock-stream/")
            .unwrap_or_else(|| panic!("a Unix socket, not {endpoint}")),
    );
    launch.wait_for_tick(10);
    assert!(
        socket.to_str().is_some_and(|p| p.len() <= 107),
        "{} fits a socket address",
        socket.display()
    );
    // The socket is in the run folder's `zenoh/`, which only root may enter.
    let folder = out.join("zenoh");
    let meta = std::fs::metadata(&folder).expect("the socket's folder");
    assert_eq!(
        (meta.permissions().mode() & 0o777, meta.uid()),
        (0o700, 0),
        "{} is root's alone",
        folder.display()
    );
    assert!(
        std::fs::symlink_metadata(folder.join("zenoh.sock"))
            .is_ok_and(|m| m.file_type().is_socket()),
        "the socket is there"
    );
    assert!(
        !squatted
            .iter()
            .any(|lock| lock.with_extension("") == socket),
        "{} is a name the other user squatted",
        socket.display()
    );
    let launcher = launch.child.0.id();
    let listening = tcp_listeners();
    let own: Vec<u64> = socket_inodes(launcher)
        .into_iter()
        .filter(|i| listening.contains(i))
        .collect();
    assert!(own.is_empty(), "the launcher listens on TCP: {own:?}");
    let (code, stderr) = launch.finish();
    assert_eq!(code, Some(0), "stderr:\n{stderr}");
    assert!(!stderr.contains("TCP loopback instead"), "{stderr}");
    assert!(
        !folder.exists(),
        "the socket's folder is removed at the end"
    );
    eprintln!("long run folder: socket {}", socket.display());
}

/// Removes the files when dropped (what a test created outside its folder).
struct RemoveFiles(Vec<PathBuf>);

impl Drop for RemoveFiles {
    fn drop(&mut self) {
        for path in &self.0 {
            let _ = std::fs::remove_file(path);
        }
    }
}
