//! `[chaos]`: faults at random, on demand — kills (each followed by a restart), freezes,
//! partitions and supervisor kills at given rates, expanded from a seed into ordinary
//! `[[fault]]` entries ([`Chaos::expand`]). The resolved scenario holds those entries and no
//! `[chaos]`, so `flotilla validate` prints exactly what will be injected, the run folder's
//! `scenario.toml` says what was, and the reference (`flotilla simulate`) runs the same faults.
//!
//! The schedule is a pure function of the section, the run and the seed. Each kind of fault is
//! a Poisson process of its rate over the window, with its own random stream, so that changing
//! one rate leaves the other kinds' times alone. The candidates are then taken in time order;
//! each hits one agent drawn among those it may hit that are up for the whole stretch, and is
//! dropped when none is, or when `max_down` agents could be down during it: under heavy rates
//! fewer faults are injected than the rates ask for, never more agents are down at once.
//! Times are on the tick grid; a fault and its end both lie in the window.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use super::faults::{Fault, FaultName, down_stretches};
use super::run::Run;
use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::{NonNegative, Positive, WholeNumber};

/// The most faults a chaos schedule may expect (the rates over the window, all kinds
/// together): every fault is a line of the resolved scenario and, in a launch, a signal and a
/// wait; a run with more is not a test of recovery but of a machine that never recovers.
pub const MAX_CHAOS_FAULTS: f64 = 10_000.0;

/// `[chaos]`: random faults at given rates (module doc). Rates are per minute of simulated
/// time, for the agents together, over the window.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Chaos {
    /// The seed of the chaos schedule; by default `[run] seed`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Agent kills per minute of simulated time; each killed agent is restarted
    /// `restart_after` seconds later.
    #[serde(default)]
    pub kills_per_minute: At<NonNegative>,
    /// Simulated seconds from a kill to the restart of the agent.
    #[serde(default = "default_restart_after")]
    pub restart_after: At<Positive>,
    /// Agent freezes (SIGSTOP, then SIGCONT) per minute of simulated time.
    #[serde(default)]
    pub freezes_per_minute: At<NonNegative>,
    /// Simulated seconds a freeze lasts (keep it, over `[run] time_scale`, below the Zenoh
    /// lease, 10 s by default, or the frozen agent is lost: docs/PROTOCOL.md §9.12).
    #[serde(default = "default_freeze_for")]
    pub freeze_for: At<Positive>,
    /// Partitions (an agent's network link cut, then healed) per minute of simulated time;
    /// `flotilla launch --netns` runs them.
    #[serde(default)]
    pub partitions_per_minute: At<NonNegative>,
    /// Simulated seconds a partition lasts (below the lease, as `freeze_for`).
    #[serde(default = "default_partition_for")]
    pub partition_for: At<Positive>,
    /// Supervisor kills per minute of simulated time; each is restarted
    /// `supervisor_restart_after` seconds later. The supervisor does not count in `max_down`.
    #[serde(default)]
    pub supervisor_kills_per_minute: At<NonNegative>,
    /// Simulated seconds from a supervisor kill to its restart.
    #[serde(default = "default_restart_after")]
    pub supervisor_restart_after: At<Positive>,
    /// The agents chaos may hit (1-based ids); by default every agent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agents: Option<At<Vec<At<i64>>>>,
    /// The most agents down at once — killed and not restarted, frozen or partitioned — the
    /// `[[fault]]` entries of the file included; by default (N − 1)/2, so that a strict
    /// majority stays up (at least 1), and never N.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_down: Option<At<WholeNumber<1, { i64::MAX }>>>,
    /// The start of the window in which faults happen, simulated seconds; by default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<At<NonNegative>>,
    /// The end of the window, simulated seconds: every fault and its end (restart, thaw, heal)
    /// lie in [from, until]; by default the run's end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until: Option<At<Positive>>,
}

fn default_restart_after() -> At<Positive> {
    At::unwritten(Positive::known(5.0))
}

fn default_freeze_for() -> At<Positive> {
    At::unwritten(Positive::known(2.0))
}

fn default_partition_for() -> At<Positive> {
    At::unwritten(Positive::known(3.0))
}

/// The kinds of fault chaos injects, in the order candidates at one time are taken.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Kind {
    Kill,
    Freeze,
    Partition,
    KillSupervisor,
}

impl Kind {
    const ALL: [Kind; 4] = [
        Kind::Kill,
        Kind::Freeze,
        Kind::Partition,
        Kind::KillSupervisor,
    ];

    /// The random stream of the kind's times, and of the agents it hits.
    fn stream(self) -> u64 {
        match self {
            Kind::Kill => 1,
            Kind::Freeze => 2,
            Kind::Partition => 3,
            Kind::KillSupervisor => 4,
        }
    }
}

/// A candidate fault: its kind, start and end (simulated seconds, on the tick grid).
#[derive(Debug, Clone, Copy)]
struct Candidate {
    kind: Kind,
    from: f64,
    until: f64,
}

impl Chaos {
    /// The faults of this section for a run of `n` agents, around the file's own `faults`
    /// (checked and sorted): ordinary `[[fault]]` entries (module doc).
    pub(crate) fn expand(
        &self,
        n: usize,
        run: &Run,
        faults: &[At<Fault>],
        src: &Source,
    ) -> Result<Vec<At<Fault>>, ScenarioError> {
        let dt = run.dt();
        let grid = |secs: f64| (secs / dt).round() * dt;
        let (from, until) = self.window(run, src)?;
        let agents = self.agents(n, src)?;
        let max_down = self.max_down(n, src)?;
        let expected: f64 = Kind::ALL
            .iter()
            .map(|&k| self.rate(k).get() / 60.0 * (until - from))
            .sum();
        if expected > MAX_CHAOS_FAULTS {
            return Err(src.error(
                self.kills_per_minute.span(),
                format!(
                    "the rates of [chaos] over its window of {} s expect {} faults, more than the {MAX_CHAOS_FAULTS} a run may have (scenario::MAX_CHAOS_FAULTS): lower the rates or narrow the window",
                    check::tidy(until - from),
                    expected.round()
                ),
            ));
        }
        let seed = self.seed.unwrap_or(run.seed);
        let mut candidates: Vec<Candidate> = Vec::new();
        for kind in Kind::ALL {
            let per_second = self.rate(kind).get() / 60.0;
            let gaps = match Exp::new(per_second) {
                Ok(gaps) if per_second > 0.0 => gaps,
                _ => continue,
            };
            let lasts = grid(self.lasts(kind).get()).max(dt);
            let mut rng = rng(seed, kind.stream(), 0);
            let mut t = from;
            loop {
                t += gaps.sample(&mut rng);
                let start = grid(t);
                if start + lasts > until {
                    break;
                }
                if start < from.max(dt) {
                    continue; // rounded to before the window, or to the first tick
                }
                candidates.push(Candidate {
                    kind,
                    from: start,
                    until: start + lasts,
                });
            }
        }
        candidates.sort_by(|a, b| a.from.total_cmp(&b.from).then(a.kind.cmp(&b.kind)));
        let mut down = down_stretches(faults, n, run.duration());
        let mut picks: Vec<ChaCha8Rng> =
            Kind::ALL.iter().map(|k| rng(seed, k.stream(), 1)).collect();
        let mut made = Vec::new();
        for c in candidates {
            // Touching counts as overlapping: a process is up for a tick between two faults.
            let overlaps = |&(_, f, u): &(usize, f64, f64)| f <= c.until && u >= c.from;
            let slot = if c.kind == Kind::KillSupervisor {
                if down.iter().any(|d| d.0 == n && overlaps(d)) {
                    continue;
                }
                n
            } else {
                let busy = down.iter().filter(|d| d.0 < n && overlaps(d)).count();
                if busy >= max_down {
                    continue;
                }
                let free: Vec<AgentId> = agents
                    .iter()
                    .copied()
                    .filter(|a| !down.iter().any(|d| d.0 == a.index() && overlaps(d)))
                    .collect();
                if free.is_empty() {
                    continue;
                }
                let pick = &mut picks[c.kind.stream() as usize - 1];
                free[pick.random_range(0..free.len())].index()
            };
            down.push((slot, c.from, c.until));
            let agent = (slot < n).then(|| AgentId::from_index(slot));
            let lasts = c.until - c.from;
            let entries = match c.kind {
                Kind::Kill => vec![
                    Fault::made(FaultName::Kill, agent, c.from, None),
                    Fault::made(FaultName::Restart, agent, c.until, None),
                ],
                Kind::Freeze => vec![Fault::made(FaultName::Freeze, agent, c.from, Some(lasts))],
                Kind::Partition => {
                    vec![Fault::made(
                        FaultName::Partition,
                        agent,
                        c.from,
                        Some(lasts),
                    )]
                }
                Kind::KillSupervisor => vec![
                    Fault::made(FaultName::KillSupervisor, None, c.from, None),
                    Fault::made(FaultName::RestartSupervisor, None, c.until, None),
                ],
            };
            made.extend(entries.into_iter().map(At::unwritten));
        }
        Ok(made)
    }

    fn rate(&self, kind: Kind) -> &At<NonNegative> {
        match kind {
            Kind::Kill => &self.kills_per_minute,
            Kind::Freeze => &self.freezes_per_minute,
            Kind::Partition => &self.partitions_per_minute,
            Kind::KillSupervisor => &self.supervisor_kills_per_minute,
        }
    }

    fn lasts(&self, kind: Kind) -> &At<Positive> {
        match kind {
            Kind::Kill => &self.restart_after,
            Kind::Freeze => &self.freeze_for,
            Kind::Partition => &self.partition_for,
            Kind::KillSupervisor => &self.supervisor_restart_after,
        }
    }

    /// [from, until], inside the run, not empty.
    fn window(&self, run: &Run, src: &Source) -> Result<(f64, f64), ScenarioError> {
        let from = self.from.as_ref().map_or(0.0, |f| f.get());
        let until = self.until.as_ref().map_or(run.duration(), |u| u.get());
        if let Some(f) = &self.from {
            check::within_run(src, f.span(), from, run.duration())?;
        }
        if let Some(u) = &self.until {
            check::within_run(src, u.span(), until, run.duration())?;
            if until <= from {
                return Err(src.error(
                    u.span(),
                    format!("until = {until} s is not after from = {from} s: the window of [chaos] is empty"),
                ));
            }
        }
        Ok((from, until))
    }

    /// The agents chaos may hit, checked, in order, without repeats.
    fn agents(&self, n: usize, src: &Source) -> Result<Vec<AgentId>, ScenarioError> {
        let Some(list) = &self.agents else {
            return Ok(AgentId::all(n).collect());
        };
        let mut agents = Vec::new();
        for a in list.iter() {
            agents.push(check::agent_id(src, a, n, None)?);
        }
        agents.sort();
        agents.dedup();
        if agents.is_empty() {
            return Err(src.error(
                list.span(),
                "agents = [] leaves chaos nobody to hit: list some agents, or leave the key out for every agent",
            ));
        }
        Ok(agents)
    }

    /// `max_down`, below N.
    fn max_down(&self, n: usize, src: &Source) -> Result<usize, ScenarioError> {
        let Some(given) = &self.max_down else {
            return Ok((n.saturating_sub(1) / 2).max(1));
        };
        let k = usize::try_from(given.get()).unwrap_or(usize::MAX);
        if k >= n {
            return Err(src.error(
                given.span(),
                format!("max_down = {k} would let chaos take down all {n} agents at once: expected at most {}", n.saturating_sub(1)),
            ));
        }
        Ok(k)
    }
}

/// The generator of one stream of a chaos schedule: ChaCha8 seeded by the seed, on a stream of
/// its own for each kind and use, so that streams are independent.
fn rng(seed: u64, stream: u64, part: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x4348_414f_5321_0000); // "CHAOS!"
    rng.set_stream(stream * 2 + part);
    rng
}
