//! `[[fault]]`: the fault schedule — kill or restart an agent or the supervisor at a time, or
//! freeze an agent or cut its network link for a stretch of time (docs/PROTOCOL.md §9.4, §9.13).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use super::run::{Mode, Run};
use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::{Finite, Positive};

/// One `[[fault]]` entry: something that happens to a process of the run at a time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Fault {
    /// What happens: "kill" or "restart" an agent, "kill-supervisor" or
    /// "restart-supervisor", "freeze" an agent (SIGSTOP, then SIGCONT `for` seconds later) or
    /// "partition" it (its network link cut, healed `for` seconds later; `flotilla launch
    /// --netns`).
    pub kind: At<FaultName>,
    /// The agent to kill, restart, freeze or partition (1-based).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agent: Option<At<i64>>,
    /// A time in seconds: simulated time from the start of the run.
    pub at: At<Finite>,
    /// How long a freeze or a partition lasts, in simulated seconds (wall seconds are this /
    /// `[run] time_scale`; in stepped mode the stretch is spent inside the hold of its tick,
    /// docs/PROTOCOL.md §9.13). Keep it shorter than the Zenoh lease in wall seconds (10 s by
    /// default), or the agent is lost (§9.12).
    #[serde(rename = "for", default, skip_serializing_if = "Option::is_none")]
    pub lasts: Option<At<Positive>>,
}

/// `kind = "kill" | "restart" | "kill-supervisor" | "restart-supervisor" | "freeze" |
/// "partition"`.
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
    /// SIGSTOP an agent, SIGCONT it `for` seconds later.
    Freeze,
    /// Cut an agent's network link, heal it `for` seconds later.
    Partition,
}

impl FaultName {
    /// The name as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            FaultName::Kill => "kill",
            FaultName::Restart => "restart",
            FaultName::KillSupervisor => "kill-supervisor",
            FaultName::RestartSupervisor => "restart-supervisor",
            FaultName::Freeze => "freeze",
            FaultName::Partition => "partition",
        }
    }

    /// Whether the fault is a stretch with an end (`for = seconds`).
    pub fn is_stretch(self) -> bool {
        matches!(self, FaultName::Freeze | FaultName::Partition)
    }

    /// Whether the fault names an agent.
    pub fn takes_agent(self) -> bool {
        !matches!(
            self,
            FaultName::KillSupervisor | FaultName::RestartSupervisor
        )
    }
}

/// What a fault does, to whom. A freeze and a partition are written as one entry with a
/// duration; their ends (`Thaw`, `Heal`) are faults of the schedule too (`rules::Schedule`).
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
    /// SIGSTOP the agent.
    Freeze(AgentId),
    /// SIGCONT a frozen agent.
    Thaw(AgentId),
    /// Cut the agent's network link.
    Partition(AgentId),
    /// Bring a partitioned agent's link back.
    Heal(AgentId),
}

impl FaultKind {
    /// The agent the fault is applied to; `None` for the supervisor's.
    pub fn agent(self) -> Option<AgentId> {
        match self {
            FaultKind::Kill(a)
            | FaultKind::Restart(a)
            | FaultKind::Freeze(a)
            | FaultKind::Thaw(a)
            | FaultKind::Partition(a)
            | FaultKind::Heal(a) => Some(a),
            FaultKind::KillSupervisor | FaultKind::RestartSupervisor => None,
        }
    }

    /// The name of the fault in events and summaries (`kill`, `thaw`, …).
    pub fn name(self) -> &'static str {
        match self {
            FaultKind::Kill(_) => "kill",
            FaultKind::Restart(_) => "restart",
            FaultKind::KillSupervisor => "kill-supervisor",
            FaultKind::RestartSupervisor => "restart-supervisor",
            FaultKind::Freeze(_) => "freeze",
            FaultKind::Thaw(_) => "thaw",
            FaultKind::Partition(_) => "partition",
            FaultKind::Heal(_) => "heal",
        }
    }
}

impl Fault {
    /// A fault the code makes (the chaos schedule's): no place in the file.
    pub fn made(kind: FaultName, agent: Option<AgentId>, at: f64, lasts: Option<f64>) -> Self {
        Self {
            kind: At::unwritten(kind),
            agent: agent.map(|a| At::unwritten(i64::from(a.get()))),
            at: At::unwritten(Finite::known(at)),
            lasts: lasts.map(|s| At::unwritten(Positive::known(s))),
        }
    }

    /// What the fault does (for a stretch: its start). Agents were checked to be in 1…N when
    /// the scenario was read.
    pub fn kind(&self) -> FaultKind {
        let agent = self.agent_id();
        match *self.kind {
            FaultName::Kill => FaultKind::Kill(agent),
            FaultName::Restart => FaultKind::Restart(agent),
            FaultName::KillSupervisor => FaultKind::KillSupervisor,
            FaultName::RestartSupervisor => FaultKind::RestartSupervisor,
            FaultName::Freeze => FaultKind::Freeze(agent),
            FaultName::Partition => FaultKind::Partition(agent),
        }
    }

    /// The end of a stretch — a freeze's thaw, a partition's heal — and its simulated time in
    /// seconds; `None` for the other faults.
    pub fn end(&self) -> Option<(FaultKind, f64)> {
        let at = self.at() + self.lasts.as_ref()?.get();
        match *self.kind {
            FaultName::Freeze => Some((FaultKind::Thaw(self.agent_id()), at)),
            FaultName::Partition => Some((FaultKind::Heal(self.agent_id()), at)),
            _ => None,
        }
    }

    fn agent_id(&self) -> AgentId {
        self.agent
            .as_ref()
            .and_then(|a| u32::try_from(**a).ok())
            .and_then(AgentId::new)
            .unwrap_or(AgentId::from_index(0))
    }

    /// Simulated time of the fault, seconds.
    pub fn at(&self) -> f64 {
        self.at.get()
    }
}

/// Checks the fault list for `n` agents and sorts it by time (entries at the same time keep
/// the file's order); only a live process is killed, frozen or partitioned, a restart follows
/// an earlier kill of the same process, and a stretch ends within the run.
pub(crate) fn resolve(
    mut faults: Vec<At<Fault>>,
    n: usize,
    run: &Run,
    src: &Source,
) -> Result<Vec<At<Fault>>, ScenarioError> {
    for f in &faults {
        let name = f.kind.name();
        match (f.kind.takes_agent(), &f.agent) {
            (true, Some(a)) => {
                check::agent_id(src, a, n, None)?;
            }
            (true, None) => {
                return Err(src.error(
                    f.span(),
                    format!(
                        "kind = \"{name}\" needs `agent = i`: the id (1…{n}) of the agent to {name}"
                    ),
                ));
            }
            (false, Some(a)) => {
                return Err(src.error(
                    a.span(),
                    format!("kind = \"{name}\" takes no `agent`: there is one supervisor"),
                ));
            }
            (false, None) => {}
        }
        match (f.kind.is_stretch(), &f.lasts) {
            (true, None) => {
                return Err(src.error(
                    f.span(),
                    format!(
                        "kind = \"{name}\" needs `for = seconds`: how long the {name} lasts, in simulated seconds"
                    ),
                ));
            }
            (false, Some(lasts)) => {
                return Err(src.error(
                    lasts.span(),
                    format!(
                        "kind = \"{name}\" takes no `for`: only a freeze or a partition lasts a stretch"
                    ),
                ));
            }
            (true, Some(_)) | (false, None) => {}
        }
        let at = check::within_run(src, f.at.span(), f.at(), run.duration())?;
        if let (Some((_, end)), Some(lasts)) = (f.end(), &f.lasts)
            && end > run.duration()
        {
            return Err(src.error(
                lasts.span(),
                format!(
                    "the {name} at {at} s for {} s ends at {} s, after the run's end at {} s: shorten it",
                    lasts.get(),
                    check::tidy(end),
                    run.duration()
                ),
            ));
        }
        if run.mode == Mode::Stepped {
            let why = "in stepped mode faults happen on ticks";
            check::whole_ticks(src, f.at.span(), at, run.dt(), why)?;
        }
    }
    faults.sort_by(|a, b| a.at().total_cmp(&b.at()));
    check_sequence(&faults, n, src)?;
    Ok(faults)
}

/// The stretches of simulated time in which each process is down under `faults` (checked and
/// sorted): (slot, from, until), slot n the supervisor; a kill never followed by a restart is
/// down until `run_end`.
pub(crate) fn down_stretches(
    faults: &[At<Fault>],
    n: usize,
    run_end: f64,
) -> Vec<(usize, f64, f64)> {
    let mut stretches = Vec::new();
    let mut killed: Vec<Option<f64>> = vec![None; n + 1];
    for f in faults {
        let kind = f.kind();
        let slot = kind.agent().map_or(n, AgentId::index);
        match (kind, f.end()) {
            (_, Some((_, end))) => stretches.push((slot, f.at(), end)),
            (FaultKind::Kill(_) | FaultKind::KillSupervisor, None) => killed[slot] = Some(f.at()),
            (_, None) => {
                if let Some(from) = killed[slot].take() {
                    stretches.push((slot, from, f.at()));
                }
            }
        }
    }
    for (slot, from) in killed.into_iter().enumerate() {
        if let Some(from) = from {
            stretches.push((slot, from, run_end));
        }
    }
    stretches
}

/// A process's state in the fault schedule, for [`check_sequence`].
#[derive(Debug, Clone, Copy, PartialEq)]
enum Down {
    /// Killed at this time, not restarted yet.
    Killed(f64),
    /// Frozen or partitioned (the fault's name) from the first time to the second.
    Stretch(&'static str, f64, f64),
}

/// Who is down, and since when: index n is the supervisor. A process that is down is neither
/// killed, nor frozen, nor partitioned again; a restart follows a kill; a stretch's end
/// (`at + for`) frees the process from that time on.
fn check_sequence(faults: &[At<Fault>], n: usize, src: &Source) -> Result<(), ScenarioError> {
    let mut down: Vec<Option<Down>> = vec![None; n + 1];
    for f in faults {
        let kind = f.kind();
        let slot = kind.agent().map_or(n, AgentId::index);
        let who = kind
            .agent()
            .map_or_else(|| "the supervisor".to_string(), |a| format!("agent {a}"));
        let name = f.kind.name();
        let at = f.at();
        // A stretch that ended by now frees its process.
        if let Some(Down::Stretch(_, _, end)) = down[slot]
            && end <= at
        {
            down[slot] = None;
        }
        let restarting = matches!(kind, FaultKind::Restart(_) | FaultKind::RestartSupervisor);
        match (restarting, down[slot]) {
            (false, None) => {
                down[slot] = Some(match f.end() {
                    Some((_, end)) => Down::Stretch(name, at, end),
                    None => Down::Killed(at),
                });
            }
            (false, Some(Down::Killed(t))) => {
                return Err(src.error(
                    f.span(),
                    format!("{name} of {who} at {at} s, but {who} was killed at {t} s and not restarted: restart it first"),
                ));
            }
            (_, Some(Down::Stretch(what, from, end))) => {
                return Err(src.error(
                    f.span(),
                    format!("{name} of {who} at {at} s, during its {what} from {from} s to {end} s: move one of them"),
                ));
            }
            (true, Some(Down::Killed(t))) if t < at => down[slot] = None,
            (true, _) => {
                let kill = if slot == n {
                    "kind = \"kill-supervisor\"".to_string()
                } else {
                    format!("kind = \"kill\", agent = {}", AgentId::from_index(slot))
                };
                return Err(src.error(
                    f.span(),
                    format!(
                        "{name} of {who} at {at} s without an earlier kill: add a [[fault]] with {kill} at a time before {at} s"
                    ),
                ));
            }
        }
    }
    Ok(())
}
