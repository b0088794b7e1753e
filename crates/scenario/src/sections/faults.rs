//! `[[fault]]`: the fault schedule — kill or restart an agent or the supervisor at a time.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use super::run::{Mode, Run};
use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::Finite;

/// One `[[fault]]` entry: something that happens to a process of the run at a time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fault {
    /// What happens: "kill" or "restart" an agent, "kill-supervisor" or
    /// "restart-supervisor".
    pub kind: At<FaultName>,
    /// The agent to kill or restart (1-based).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agent: Option<At<i64>>,
    /// A time in seconds: simulated time from the start of the run.
    pub at: At<Finite>,
}

/// `kind = "kill" | "restart" | "kill-supervisor" | "restart-supervisor"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum FaultName {
    /// SIGKILL an agent.
    Kill,
    /// Start a killed agent again.
    Restart,
    /// SIGKILL the supervisor.
    KillSupervisor,
    /// Start the supervisor again.
    RestartSupervisor,
}

impl FaultName {
    /// The name as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            FaultName::Kill => "kill",
            FaultName::Restart => "restart",
            FaultName::KillSupervisor => "kill-supervisor",
            FaultName::RestartSupervisor => "restart-supervisor",
        }
    }
}

/// What a fault does, to whom.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FaultKind {
    /// SIGKILL the agent.
    Kill(AgentId),
    /// Start the agent again.
    Restart(AgentId),
    /// SIGKILL the supervisor.
    KillSupervisor,
    /// Start the supervisor again.
    RestartSupervisor,
}

impl Fault {
    /// What the fault does. Agents were checked to be in 1…N when the scenario was read.
    pub fn kind(&self) -> FaultKind {
        let agent = || {
            self.agent
                .as_ref()
                .and_then(|a| u32::try_from(**a).ok())
                .and_then(AgentId::new)
                .unwrap_or(AgentId::from_index(0))
        };
        match *self.kind {
            FaultName::Kill => FaultKind::Kill(agent()),
            FaultName::Restart => FaultKind::Restart(agent()),
            FaultName::KillSupervisor => FaultKind::KillSupervisor,
            FaultName::RestartSupervisor => FaultKind::RestartSupervisor,
        }
    }

    /// Simulated time of the fault, seconds.
    pub fn at(&self) -> f64 {
        self.at.get()
    }
}

/// Checks the fault list for `n` agents and sorts it by time (entries at the same time keep
/// the file's order); only a live process is killed, and a restart follows an earlier kill of
/// the same process.
pub(crate) fn resolve(
    mut faults: Vec<At<Fault>>,
    n: usize,
    run: &Run,
    src: &Source,
) -> Result<Vec<At<Fault>>, ScenarioError> {
    for f in &faults {
        let name = f.kind.name();
        match (*f.kind, &f.agent) {
            (FaultName::Kill | FaultName::Restart, Some(a)) => {
                check::agent_id(src, a, n, None)?;
            }
            (FaultName::Kill | FaultName::Restart, None) => {
                return Err(src.error(
                    f.span(),
                    format!(
                        "kind = \"{name}\" needs `agent = i`: the id (1…{n}) of the agent to {name}"
                    ),
                ));
            }
            (_, Some(a)) => {
                return Err(src.error(
                    a.span(),
                    format!("kind = \"{name}\" takes no `agent`: there is one supervisor"),
                ));
            }
            (_, None) => {}
        }
        let at = check::within_run(src, f.at.span(), f.at(), run.duration())?;
        if run.mode == Mode::Stepped {
            let why = "in stepped mode faults happen on ticks";
            check::whole_ticks(src, f.at.span(), at, run.dt(), why)?;
        }
    }
    faults.sort_by(|a, b| a.at().total_cmp(&b.at()));
    check_sequence(&faults, n, src)?;
    Ok(faults)
}

/// Who is down, and since when: index n is the supervisor.
fn check_sequence(faults: &[At<Fault>], n: usize, src: &Source) -> Result<(), ScenarioError> {
    let mut killed_at: Vec<Option<f64>> = vec![None; n + 1];
    for f in faults {
        let (slot, who, killing) = match f.kind() {
            FaultKind::Kill(a) => (a.index(), format!("agent {a}"), true),
            FaultKind::Restart(a) => (a.index(), format!("agent {a}"), false),
            FaultKind::KillSupervisor => (n, "the supervisor".to_string(), true),
            FaultKind::RestartSupervisor => (n, "the supervisor".to_string(), false),
        };
        let kind = f.kind.name();
        let at = f.at();
        match (killing, killed_at[slot]) {
            (true, None) => killed_at[slot] = Some(at),
            (true, Some(t)) => {
                return Err(src.error(
                    f.span(),
                    format!("{kind} of {who} at {at} s, but {who} was killed at {t} s and not restarted: restart it first"),
                ));
            }
            (false, Some(t)) if t < at => killed_at[slot] = None,
            (false, _) => {
                let kill = if slot == n {
                    "kind = \"kill-supervisor\"".to_string()
                } else {
                    format!("kind = \"kill\", agent = {}", AgentId::from_index(slot))
                };
                return Err(src.error(
                    f.span(),
                    format!(
                        "{kind} of {who} at {at} s without an earlier kill: add a [[fault]] with {kill} at a time before {at} s"
                    ),
                ));
            }
        }
    }
    Ok(())
}
