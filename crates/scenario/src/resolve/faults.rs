//! `[[fault]]`: the fault schedule — kill or restart an agent or the supervisor at a time.

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::{Fault, FaultKind, Mode, Run};
use crate::raw::{RawFault, RawFaultKind, S};
use wire::AgentId;

/// Resolves the fault list for `n` agents, sorted by time (entries at the same time keep the
/// file's order), and checks that the sequence makes sense: only a live process is killed,
/// and a restart follows an earlier kill of the same process.
pub(crate) fn resolve(
    raw: &[S<RawFault>],
    n: usize,
    run: &Run,
    src: &Source,
) -> Result<Vec<Fault>, ScenarioError> {
    let mut faults: Vec<(Fault, &S<RawFault>)> = Vec::with_capacity(raw.len());
    for f in raw {
        let r = f.get_ref();
        let kind_name = r.kind.get_ref().name();
        let agent = match (r.kind.get_ref(), &r.agent) {
            (RawFaultKind::Kill | RawFaultKind::Restart, Some(a)) => {
                Some(check::agent_id(src, a, n, None)?)
            }
            (RawFaultKind::Kill | RawFaultKind::Restart, None) => {
                return Err(src.error(
                    f.span(),
                    format!("kind = \"{kind_name}\" needs `agent = i`: the id (1…{n}) of the agent to {kind_name}"),
                ));
            }
            (_, Some(a)) => {
                return Err(src.error(
                    a.span(),
                    format!("kind = \"{kind_name}\" takes no `agent`: there is one supervisor"),
                ));
            }
            (_, None) => None,
        };
        let at = check::within_run(src, r.at.span(), r.at.get_ref().get(), run.duration)?;
        if run.mode == Mode::Stepped {
            let why = "in stepped mode faults happen on ticks";
            check::whole_ticks(src, r.at.span(), at, run.dt, why)?;
        }
        let kind = match (r.kind.get_ref(), agent) {
            (RawFaultKind::Kill, Some(a)) => FaultKind::Kill(a),
            (RawFaultKind::Restart, Some(a)) => FaultKind::Restart(a),
            (RawFaultKind::KillSupervisor, _) => FaultKind::KillSupervisor,
            (RawFaultKind::RestartSupervisor, _) => FaultKind::RestartSupervisor,
            // Invariant: kill and restart without an agent were rejected above.
            (RawFaultKind::Kill | RawFaultKind::Restart, None) => {
                unreachable!("agent checked above")
            }
        };
        faults.push((Fault { kind, at }, f));
    }
    faults.sort_by(|a, b| a.0.at.total_cmp(&b.0.at));
    check_sequence(&faults, n, src)?;
    Ok(faults.into_iter().map(|(f, _)| f).collect())
}

/// Who is down, and since when: index n is the supervisor.
fn check_sequence(
    faults: &[(Fault, &S<RawFault>)],
    n: usize,
    src: &Source,
) -> Result<(), ScenarioError> {
    let mut killed_at: Vec<Option<f64>> = vec![None; n + 1];
    for (f, raw) in faults {
        let (slot, who, killing) = match f.kind {
            FaultKind::Kill(a) => (a.index(), format!("agent {a}"), true),
            FaultKind::Restart(a) => (a.index(), format!("agent {a}"), false),
            FaultKind::KillSupervisor => (n, "the supervisor".to_string(), true),
            FaultKind::RestartSupervisor => (n, "the supervisor".to_string(), false),
        };
        let kind = raw.get_ref().kind.get_ref().name();
        match (killing, killed_at[slot]) {
            (true, None) => killed_at[slot] = Some(f.at),
            (true, Some(t)) => {
                return Err(src.error(
                    raw.span(),
                    format!("{kind} of {who} at {} s, but {who} was killed at {t} s and not restarted: restart it first", f.at),
                ));
            }
            (false, Some(t)) if t < f.at => killed_at[slot] = None,
            (false, _) => {
                let kill = if slot == n {
                    "kind = \"kill-supervisor\"".to_string()
                } else {
                    format!("kind = \"kill\", agent = {}", AgentId::from_index(slot))
                };
                return Err(src.error(
                    raw.span(),
                    format!(
                        "{kind} of {who} at {} s without an earlier kill: add a [[fault]] with {kill} at a time before {} s",
                        f.at, f.at
                    ),
                ));
            }
        }
    }
    Ok(())
}
