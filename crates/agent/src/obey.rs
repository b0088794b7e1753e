//! The faults an agent applies to its own process when the launcher commands them
//! ([`wire::Command::Fault`], docs/PROTOCOL.md §9.14): how a kill or a freeze reaches an agent
//! on a host the launcher cannot signal (a run placed by Slurm). The effect is the one the
//! launcher's own signal has on a local agent: a kill ends the process at once (its links closed
//! by the kernel, no final status), a freeze stops every thread of it for a while.

use std::process::{Command, Stdio};

use wire::SelfFault;

/// What the thaw helper runs: stop the agent, sleep, continue it (`$1` the agent's pid, `$2`
/// the seconds). A stopped process cannot continue itself, so a child does it.
const FREEZE_SCRIPT: &str = "kill -STOP \"$1\"; sleep \"$2\"; kill -CONT \"$1\"";

/// Applies `fault` to this process.
pub fn obey(fault: SelfFault) {
    let pid = rustix::process::getpid();
    match fault {
        SelfFault::Kill => {
            tracing::warn!("killed by the launcher's command");
            if let Err(e) = rustix::process::kill_process(pid, rustix::process::Signal::KILL) {
                tracing::error!("cannot kill this process as commanded: {e}");
            }
        }
        SelfFault::Freeze { wall_ms } => {
            let secs = format!("{:.3}", wall_ms as f64 / 1000.0);
            tracing::warn!("frozen for {secs} s by the launcher's command");
            let helper = Command::new("/bin/sh")
                .args(["-c", FREEZE_SCRIPT, "flotilla-freeze"])
                .arg(pid.as_raw_nonzero().to_string())
                .arg(&secs)
                .stdin(Stdio::null())
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn();
            match helper {
                // Reaped once it has continued this process.
                Ok(mut helper) => {
                    std::thread::spawn(move || helper.wait());
                }
                Err(e) => tracing::error!("cannot start the freeze as commanded: {e}"),
            }
        }
    }
}
