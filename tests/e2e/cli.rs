//! The command line as a new user meets it: each error says its cause once, a closed pipe ends
//! a command quietly, and a run too long to hold is refused with the limit named.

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

/// `build.rs` links the executable at a fixed address on Linux with glibc unless `FLOTILLA_PIE=1`
/// was set at build time: the ELF header's type is `ET_EXEC` (2), not `ET_DYN` (3,
/// position-independent).
#[cfg(all(target_os = "linux", target_env = "gnu"))]
#[test]
fn the_executable_is_linked_at_a_fixed_address_unless_built_with_flotilla_pie() {
    let mut header = [0_u8; 18];
    std::fs::File::open(env!("CARGO_BIN_EXE_flotilla"))
        .and_then(|mut file| file.read_exact(&mut header))
        .expect("the ELF header of this build's executable");
    assert_eq!(&header[..4], b"\x7fELF", "not an ELF file");
    let elf_type = u16::from_le_bytes([header[16], header[17]]);
    let expected = if option_env!("FLOTILLA_PIE") == Some("1") {
        3
    } else {
        2
    };
    assert_eq!(
        elf_type,
        expected,
        "ELF type of {}",
        env!("CARGO_BIN_EXE_flotilla")
    );
}
