//! The command line as a new user meets it: each error says its cause once, a closed pipe ends
//! a command quietly, a run too long to hold is refused with the limit named, and a run that
//! went right warns of nothing, with no colour codes in logs that go to a pipe or a file.

use std::io::Read;
use std::process::{Command, Stdio};

use crate::support::*;

/// How often `needle` occurs in `haystack`.
fn occurrences(haystack: &str, needle: &str) -> usize {
    haystack.matches(needle).count()
}

#[test]
fn an_occupied_run_folder_is_named_once_with_its_cause() {
    let dir = fresh_dir("occupied");
    std::fs::create_dir_all(&dir).expect("folder");
    std::fs::write(dir.join("something.txt"), "taken").expect("a file in it");
    let scenario = repo("scenarios/consensus-six.toml");
    let finished = run(&[
        "simulate",
        scenario.to_str().expect("utf-8"),
        "--out",
        dir.to_str().expect("utf-8"),
    ]);
    assert_eq!(finished.code(), 2, "{}", finished.stderr);
    assert_eq!(
        occurrences(&finished.stderr, "already exists"),
        1,
        "{}",
        finished.stderr
    );
    assert!(
        finished.stderr.contains("choose another --out folder"),
        "{}",
        finished.stderr
    );
}

#[test]
fn an_unwritable_run_folder_says_the_os_error_once() {
    let scenario = repo("scenarios/consensus-six.toml");
    let finished = run(&[
        "simulate",
        scenario.to_str().expect("utf-8"),
        "--out",
        "/proc/flotilla-cannot-write-here",
    ]);
    // A place where no folder can be made is the user's choice to change (docs/RUN-FOLDER.md).
    assert_eq!(finished.code(), 2, "{}", finished.stderr);
    assert_eq!(
        occurrences(&finished.stderr, "os error"),
        1,
        "{}",
        finished.stderr
    );
    assert_eq!(
        occurrences(&finished.stderr, "/proc/flotilla-cannot-write-here"),
        1,
        "{}",
        finished.stderr
    );
}

#[test]
fn a_closed_pipe_ends_the_command_quietly() {
    let scenario = repo("scenarios/consensus-six.toml");
    for args in [
        vec!["topology", scenario.to_str().expect("utf-8")],
        vec!["validate", scenario.to_str().expect("utf-8")],
    ] {
        let mut child = Command::new(flotilla())
            .args(&args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start flotilla");
        // Read one byte, then close the pipe, as `| head -c 1` does.
        let mut stdout = child.stdout.take().expect("piped stdout");
        let mut first = [0u8; 1];
        stdout.read_exact(&mut first).expect("some output");
        drop(stdout);
        let finished = child.wait_with_output().expect("flotilla ends");
        let stderr = String::from_utf8_lossy(&finished.stderr);
        assert_eq!(finished.status.code(), Some(0), "{args:?}: {stderr}");
        assert!(
            !stderr.contains("panicked") && !stderr.contains("Broken pipe"),
            "{args:?}: {stderr}"
        );
    }
}

#[test]
fn a_run_too_long_to_hold_is_refused_with_the_limit_named() {
    let dir = fresh_dir("too-long");
    let scenario = write_scenario(
        &dir,
        "too-long.toml",
        "name = \"too-long\"\n[run]\ndt = 1e-9\nduration = 1e6\n[consensus]\ninitial = [0.0, 1.0]\n",
    );
    let finished = run(&["validate", scenario.to_str().expect("utf-8")]);
    assert_eq!(finished.code(), 2, "{}", finished.stderr);
    assert!(
        finished.stderr.contains("too-long.toml:4:12")
            && finished.stderr.contains("100000000 ticks a run may have"),
        "{}",
        finished.stderr
    );
}

#[test]
fn a_launch_that_cannot_fit_on_this_machine_is_refused_before_anything_starts() {
    // scenario::MAX_AGENTS (10,000) processes need 40,260 of the launcher's descriptors, and
    // the launch runs under a hard limit of 1,024 (and about 39 GiB, more than most machines
    // this runs on have): refused by one limit or the other on any machine.
    let agents = 10_000;
    let dir = fresh_dir("does-not-fit");
    let initial = vec!["0.5"; agents].join(", ");
    let scenario = write_scenario(
        &dir,
        "huge.toml",
        &format!(
            "name = \"huge\"\n[run]\nduration = 0.01\n[topology]\nkind = \"bidirectional-ring\"\nagents = {agents}\n[consensus]\ninitial = [{initial}]\n"
        ),
    );
    let out = dir.join("run");
    let child = Command::new("sh")
        .args([
            "-c",
            "ulimit -n 1024 && exec \"$0\" \"$@\"",
            flotilla(),
            "launch",
            scenario.to_str().expect("utf-8"),
            "--out",
            out.to_str().expect("utf-8"),
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start flotilla under sh");
    let finished = finish(child);
    assert_eq!(finished.code(), 2, "{finished:?}");
    assert!(
        finished.stderr.contains("10001 processes do not fit")
            && (finished.stderr.contains("MemAvailable")
                || finished.stderr.contains("RLIMIT_NOFILE"))
            && finished.stderr.contains("agents fit"),
        "{}",
        finished.stderr
    );
    assert!(!out.exists(), "no run folder, no process: nothing started");
}

/// The executable is position-independent, so that address-space randomisation moves its code
/// and data too, not only the stack, the heap and the libraries: the ELF header's type is
/// `ET_DYN` (3), not `ET_EXEC` (2, linked at a fixed address).
#[cfg(target_os = "linux")]
#[test]
fn the_executable_is_position_independent() {
    let mut header = [0_u8; 18];
    std::fs::File::open(env!("CARGO_BIN_EXE_flotilla"))
        .and_then(|mut file| file.read_exact(&mut header))
        .expect("the ELF header of this build's executable");
    assert_eq!(&header[..4], b"\x7fELF", "not an ELF file");
    let elf_type = u16::from_le_bytes([header[16], header[17]]);
    assert_eq!(
        elf_type,
        3,
        "ELF type of {}",
        env!("CARGO_BIN_EXE_flotilla")
    );
}

/// A successful launch writes no warning and no error, and no process of it colours its log
/// lines when they go to a pipe (the launcher's stderr here) or a file (every child's log).
/// The log filter is the default one (warnings and errors; the Unix-socket link's errors only)
/// with our own crates' information lines added, so that there are lines to look at.
#[test]
fn a_successful_launch_warns_of_nothing_and_logs_no_colour_codes_into_pipes_or_files() {
    let dir = fresh_dir("quiet");
    let scenario = write_scenario(
        &dir,
        "ring.toml",
        "name = \"quiet\"\n[run]\nmode = \"stepped\"\ndt = 0.01\nduration = 2.0\n\
         [topology]\nkind = \"bidirectional-ring\"\nagents = 3\n\
         [consensus]\ninitial = [1.0, 2.0, 3.0]\n",
    );
    let out = dir.join("run");
    let child = Command::new(flotilla())
        .args(["launch", scenario.to_str().expect("utf-8"), "--out"])
        .arg(&out)
        .args(["--progress", "none"])
        .env(
            "FLOTILLA_LOG",
            "warn,zenoh_link_unixsock_stream=error,launch=info,supervisor=info,flotilla=info",
        )
        // Colour codes must stay out of pipes by themselves, not because of `NO_COLOR`.
        .env_remove("NO_COLOR")
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start flotilla launch");
    let finished = finish(child);
    assert_eq!(finished.code(), 0, "{}", finished.stderr);
    assert_no_process_left(&out);
    let mut logs = vec![("the launcher's stderr".to_owned(), finished.stderr.clone())];
    for entry in std::fs::read_dir(out.join("logs")).expect("the run's logs") {
        let path = entry.expect("a log").path();
        if path.extension().is_some_and(|e| e == "log") {
            let text = std::fs::read_to_string(&path).expect("a log file");
            logs.push((path.display().to_string(), text));
        }
    }
    // The launcher, the supervisor and three agents, each with its information lines.
    assert_eq!(logs.len(), 5, "{logs:#?}");
    for (name, text) in &logs {
        assert!(!text.contains('\x1b'), "colour codes in {name}:\n{text:?}");
        assert!(text.contains(" INFO "), "{name} has no log line:\n{text}");
        let loud: Vec<&str> = text
            .lines()
            .filter(|line| line.contains(" WARN ") || line.contains(" ERROR "))
            .collect();
        assert!(
            loud.is_empty(),
            "{name} of a run that went right: {loud:#?}"
        );
    }
}
