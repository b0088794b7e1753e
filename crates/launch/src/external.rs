//! External agents (`flotilla launch --external IDS`): agents whose processes someone else
//! starts, on other hosts. The launcher starts the supervisor and the other agents, tells how to
//! start each external one (the exact `flotilla agent …` command, through
//! [`crate::LaunchOptions::on_external`]) and waits for their liveliness tokens; the supervisor
//! then sends `Start` as usual, once all N tokens exist (docs/PROTOCOL.md §9.3).
//!
//! The launcher cannot signal a process on another host: it tells an external agent to kill or
//! freeze itself (`wire::Command::Fault`, docs/PROTOCOL.md §9.14). It cannot start one there,
//! nor cut its link, so a scenario that restarts or partitions an external agent is refused
//! before anything starts.

use std::collections::BTreeSet;
use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use laws::Scenario;
use scenario::FaultKind;
use wire::AgentId;

use crate::error::LaunchError;

/// How long the launcher waits for the external agents' tokens by default.
pub const DEFAULT_EXTERNAL_TIMEOUT: Duration = Duration::from_secs(600);

/// What the user must do for the external agents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExternalPlan {
    /// Per external agent, the arguments of its `flotilla` command (`agent --id 4 …`).
    pub commands: Vec<(AgentId, Vec<String>)>,
    /// The resolved scenario every process reads: copy it to each host.
    pub scenario_file: PathBuf,
    /// The certificate folder the external agents need (secure runs): copy `ca.pem` and each
    /// agent's own `agent-<i>.pem` and `agent-<i>.key` to its host.
    pub tls_dir: Option<PathBuf>,
    /// How long the launcher waits for them.
    pub timeout: Duration,
}

/// Called with the [`ExternalPlan`] once the run's router is up, before the wait.
#[derive(Clone)]
pub struct ExternalHook(pub Arc<dyn Fn(&ExternalPlan) + Send + Sync>);

impl fmt::Debug for ExternalHook {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ExternalHook")
    }
}

/// Parses a list of agent ids: numbers and ranges separated by commas, e.g. `4-6`, `4,5,6`,
/// `1,3-4`. Ids are 1-based and at most [`scenario::MAX_AGENTS`] (refused above it before any
/// range is expanded); duplicates are removed and the list is sorted.
///
/// ```
/// let ids = launch::parse_agent_ids("5,1-2")?;
/// assert_eq!(ids.iter().map(|a| a.get()).collect::<Vec<_>>(), vec![1, 2, 5]);
/// assert!(launch::parse_agent_ids("0").is_err());
/// assert!(launch::parse_agent_ids("1-4294967295").is_err());
/// # Ok::<(), String>(())
/// ```
pub fn parse_agent_ids(text: &str) -> Result<Vec<AgentId>, String> {
    let max = scenario::MAX_AGENTS;
    let number = |s: &str| -> Result<AgentId, String> {
        let s = s.trim();
        let digits = !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
        if !digits {
            return Err(format!("{s:?} is not an agent id (ids are 1, 2, …)"));
        }
        s.parse::<usize>()
            .ok()
            .filter(|&id| id <= max)
            .and_then(|id| u32::try_from(id).ok())
            .and_then(AgentId::new)
            .ok_or_else(|| {
                format!("agent id {s} is outside 1…{max} (scenario::MAX_AGENTS, the most agents a scenario may have)")
            })
    };
    // A set: at most MAX_AGENTS ids however many ranges repeat.
    let mut ids = BTreeSet::new();
    for part in text.split(',') {
        match part.split_once('-') {
            Some((from, to)) => {
                let (from, to) = (number(from)?, number(to)?);
                if from > to {
                    return Err(format!("the range {part:?} is empty"));
                }
                ids.extend((from.get()..=to.get()).filter_map(AgentId::new));
            }
            None => {
                ids.insert(number(part)?);
            }
        }
    }
    Ok(ids.into_iter().collect())
}

/// Refuses external agents outside the scenario, and restarts and partitions of external agents.
pub(crate) fn check(scenario: &Scenario, external: &[AgentId]) -> Result<(), LaunchError> {
    let n = scenario.topology.agents();
    if let Some(outside) = external.iter().find(|a| a.index() >= n) {
        return Err(LaunchError::ExternalIds {
            detail: format!("agent {outside} is not in the scenario, which has {n} agents"),
        });
    }
    for fault in &scenario.faults {
        let kind = fault.kind();
        let Some(agent) = kind.agent() else {
            continue;
        };
        let needs_this_host = matches!(kind, FaultKind::Restart(_) | FaultKind::Partition(_));
        if needs_this_host && external.contains(&agent) {
            return Err(LaunchError::ExternalFault {
                agent,
                at: fault.at(),
            });
        }
    }
    Ok(())
}

/// Quotes one shell word if it needs it.
pub fn shell_word(word: &str) -> String {
    let plain = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./:=@+,%".contains(c));
    if plain {
        word.to_owned()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_and_ranges_parse_and_bad_ones_are_explained() {
        let ids =
            |t: &str| parse_agent_ids(t).map(|v| v.iter().map(|a| a.get()).collect::<Vec<_>>());
        assert_eq!(ids("4-6"), Ok(vec![4, 5, 6]));
        assert_eq!(ids("4,5,6"), Ok(vec![4, 5, 6]));
        assert_eq!(ids("6, 4,4"), Ok(vec![4, 6]));
        assert!(ids("6-4").unwrap_err().contains("empty"));
        assert!(ids("x").unwrap_err().contains("\"x\""));
        assert!(ids("0-2").unwrap_err().contains("outside 1…"));
        let max = scenario::MAX_AGENTS;
        assert_eq!(ids(&format!("{max}")).map(|v| v.len()), Ok(1));
        for too_big in [
            format!("{}", max + 1),
            "1-4294967295".into(),
            "1-99999999999999999999".into(),
        ] {
            let message = ids(&too_big).unwrap_err();
            assert!(
                message.contains(&format!("outside 1…{max}")),
                "{too_big}: {message}"
            );
        }
        let repeated = vec![format!("1-{max}"); 50].join(",");
        assert_eq!(ids(&repeated).map(|v| v.len()), Ok(max));
    }

    #[test]
    fn external_agents_may_be_killed_and_frozen_but_not_restarted_or_cut_off() {
        let with = |faults: &str| {
            let text = format!(
                "name = \"f\"\n[run]\nmode = \"wall\"\nduration = 4.0\n[topology]\nkind = \"bidirectional-ring\"\nagents = 3\n[consensus]\ninitial = [0.0, 1.0, 2.0]\n{faults}"
            );
            let scenario = Scenario::from_toml_str(&text, "f.toml").expect("a valid scenario");
            check(&scenario, &[AgentId::from_index(2)])
        };
        let kill = "[[fault]]\nkind = \"kill\"\nagent = 3\nat = 1.0\n";
        let freeze = "[[fault]]\nkind = \"freeze\"\nagent = 3\nat = 1.0\nfor = 0.5\n";
        let restart = "[[fault]]\nkind = \"restart\"\nagent = 3\nat = 2.0\n";
        let partition = "[[fault]]\nkind = \"partition\"\nagent = 3\nat = 1.0\nfor = 0.5\n";
        assert!(with(kill).is_ok());
        assert!(with(freeze).is_ok());
        let refused = with(&format!("{kill}{restart}")).expect_err("a restart elsewhere");
        assert!(
            matches!(refused, LaunchError::ExternalFault { at: 2.0, .. }),
            "{refused}"
        );
        assert!(with(partition).is_err());
        assert!(with(&kill.replace("agent = 3", "agent = 2")).is_ok());
    }

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_word("tcp/10.0.0.1:7447"), "tcp/10.0.0.1:7447");
        assert_eq!(shell_word("/a b/it's"), "'/a b/it'\\''s'");
    }
}
