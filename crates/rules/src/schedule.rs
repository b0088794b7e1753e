//! When, in ticks: the run's length, each agent's update period and start offset, the fault
//! ticks, the supervisor's check ticks and the ticks that get a telemetry row — resolved once
//! from the scenario, so that no loop divides by `dt` again.
//!
//! Time is the tick k = 0, 1, …, K with K = round(duration/dt) and t = k·dt. Agent i updates at
//! the ticks k ≥ o_i with (k − o_i) mod m_i = 0, where m_i = period_i/dt ≥ 1 and
//! o_i = start_offset_i/dt (whole numbers in stepped mode, validated); its step h is m_i·dt —
//! the staggered start times and 0.4–0.6 s sample times of Sec. 4.2.4, made reproducible. A
//! fault at `at` seconds happens at tick round(at/dt) (docs/PROTOCOL.md §9.1, §9.4).

pub use scenario::Checks;
use std::ops::Range;

use scenario::{FaultKind, LawSet, Mode, Scenario};
use wire::AgentId;

/// A fault resolved to its tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedFault {
    /// The tick at which it happens (stepped mode; in wall mode the tick its events carry).
    pub tick: u64,
    /// Its time in simulated seconds, as the scenario gives it.
    pub at_secs: f64,
    /// What happens.
    pub kind: FaultKind,
}

/// The schedule of a run in ticks (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Schedule {
    dt: f64,
    ticks: u64,
    every: u64,
    period_ticks: Vec<u64>,
    offset_ticks: Vec<u64>,
    faults: Vec<TimedFault>,
    /// Per agent, the ticks at which it is frozen, in order.
    frozen: Vec<Vec<Range<u64>>>,
    /// Per agent, the ticks at which its link is cut, in order.
    cut: Vec<Vec<Range<u64>>>,
    checks: Option<Checks>,
    telemetry_every_tick: bool,
}

impl Schedule {
    /// The schedule of `scenario`.
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\ndt = 0.1\nduration = 2.0\n[timing]\nperiods = [0.1, 0.3]\nstart_offsets = [0.0, 0.2]\n[consensus]\ninitial = [0.0, 1.0]\n[[fault]]\nkind = \"kill\"\nagent = 1\nat = 0.5\n";
    /// let scenario = laws::Scenario::from_toml_str(text, "s.toml").unwrap();
    /// let schedule = rules::Schedule::of(&scenario);
    /// let second = wire::AgentId::from_index(1);
    /// assert_eq!(schedule.ticks(), 20);
    /// assert!(!schedule.updates_at(second, 1));
    /// assert!(schedule.updates_at(second, 2) && schedule.updates_at(second, 5));
    /// assert!((schedule.step_secs(second) - 0.3).abs() < 1e-12);
    /// assert!(schedule.is_fault_tick(5));
    /// ```
    pub fn of<L: LawSet>(scenario: &Scenario<L>) -> Self {
        let dt = scenario.run.dt();
        let to_ticks = |secs: f64| (secs / dt).round().max(0.0) as u64;
        let stepped = scenario.run.mode == Mode::Stepped;
        let mut faults: Vec<TimedFault> = Vec::with_capacity(scenario.faults.len());
        for f in &scenario.faults {
            let tick = to_ticks(f.at());
            faults.push(TimedFault {
                tick,
                at_secs: f.at(),
                kind: f.kind(),
            });
            if let Some((kind, at_secs)) = f.end() {
                // Stepped: the stretch is wall time spent in the hold of its tick.
                let end = if stepped { tick } else { to_ticks(at_secs) };
                faults.push(TimedFault {
                    tick: end,
                    at_secs,
                    kind,
                });
            }
        }
        faults.sort_by_key(|f| f.tick);
        let n = scenario.topology.agents();
        let frozen = stretches(&faults, n, |k| match k {
            FaultKind::Freeze(a) => Some((a, true)),
            FaultKind::Thaw(a) => Some((a, false)),
            _ => None,
        });
        let cut = stretches(&faults, n, |k| match k {
            FaultKind::Partition(a) => Some((a, true)),
            FaultKind::Heal(a) => Some((a, false)),
            _ => None,
        });
        let (checks, telemetry_every_tick) =
            (scenario.law.checks(), scenario.law.telemetry_every_tick());
        Self {
            dt,
            ticks: scenario.run.ticks(),
            every: scenario.record.every().max(1),
            period_ticks: scenario
                .timing
                .periods_secs()
                .iter()
                .map(|&p| to_ticks(p).max(1))
                .collect(),
            offset_ticks: scenario
                .timing
                .start_offsets_secs()
                .iter()
                .map(|&o| to_ticks(o))
                .collect(),
            faults,
            frozen,
            cut,
            checks,
            telemetry_every_tick,
        }
    }

    /// The number of ticks K; ticks run 0…K.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }

    /// The tick length dt, seconds.
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The simulated time of tick `k`, seconds.
    pub fn time(&self, k: u64) -> f64 {
        k as f64 * self.dt
    }

    /// The tick nearest to simulated time `t` seconds (wall mode's time on the tick grid, for
    /// the graph in force and the stamps of its events).
    pub fn tick_at(&self, t: f64) -> u64 {
        (t / self.dt).round().max(0.0) as u64
    }

    /// Whether `agent` updates at tick `k` (its own period and start offset).
    pub fn updates_at(&self, agent: AgentId, k: u64) -> bool {
        let (m, o) = (self.period_ticks(agent), self.offset_ticks(agent));
        k >= o && (k - o).is_multiple_of(m)
    }

    /// `agent`'s period m_i in ticks, ≥ 1.
    pub fn period_ticks(&self, agent: AgentId) -> u64 {
        self.period_ticks.get(agent.index()).copied().unwrap_or(1)
    }

    /// `agent`'s start offset o_i in ticks.
    pub fn offset_ticks(&self, agent: AgentId) -> u64 {
        self.offset_ticks.get(agent.index()).copied().unwrap_or(0)
    }

    /// **The publication rule**: whether `agent`, whose current life began at `life_start` (0,
    /// or its rejoin tick), publishes its state at tick `k < K` — at the start of its life and
    /// at the tick after each of its updates, when its state has a new value. Between
    /// publications its neighbours use the latest one ([`Schedule::publication_for`]).
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\ndt = 0.1\nduration = 2.0\n[timing]\nperiods = [0.1, 0.3]\nstart_offsets = [0.0, 0.2]\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let s = rules::Schedule::of(&laws::Scenario::from_toml_str(text, "s.toml").unwrap());
    /// let second = wire::AgentId::from_index(1); // updates at 2, 5, 8, …
    /// let published: Vec<u64> = (0..10).filter(|&k| s.publishes_state_at(second, k, 0)).collect();
    /// assert_eq!(published, [0, 3, 6, 9]);
    /// ```
    pub fn publishes_state_at(&self, agent: AgentId, k: u64, life_start: u64) -> bool {
        k < self.ticks && (k == life_start || (k > life_start && self.updates_at(agent, k - 1)))
    }

    /// The tick of the message a receiver uses when it wants `agent`'s state at stamp `s`: the
    /// latest publication at or before `s` in the life that began at `life_start`; `None` when
    /// `s` precedes that life.
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\ndt = 0.1\nduration = 2.0\n[timing]\nperiods = [0.1, 0.3]\nstart_offsets = [0.0, 0.2]\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let s = rules::Schedule::of(&laws::Scenario::from_toml_str(text, "s.toml").unwrap());
    /// let second = wire::AgentId::from_index(1);
    /// assert_eq!(s.publication_for(second, 2, 0), Some(0));
    /// assert_eq!(s.publication_for(second, 5, 0), Some(3));
    /// assert_eq!(s.publication_for(second, 6, 0), Some(6));
    /// assert_eq!(s.publication_for(second, 6, 7), None);
    /// ```
    pub fn publication_for(&self, agent: AgentId, s: u64, life_start: u64) -> Option<u64> {
        if s < life_start {
            return None;
        }
        let (m, o) = (self.period_ticks(agent), self.offset_ticks(agent));
        // The latest update u ≤ s − 1 of the agent; its publication is u + 1.
        let last_update = s
            .checked_sub(1)
            .filter(|&before| before >= o)
            .map(|before| o + (before - o) / m * m);
        match last_update {
            Some(u) if u >= life_start => Some(u + 1),
            _ => Some(life_start),
        }
    }

    /// The longest period of any agent, in ticks: how far back a publication can lie behind
    /// the stamp a receiver wants.
    pub fn longest_period_ticks(&self) -> u64 {
        self.period_ticks.iter().copied().max().unwrap_or(1)
    }

    /// `agent`'s step h = m_i·dt in seconds.
    pub fn step_secs(&self, agent: AgentId) -> f64 {
        self.period_ticks(agent) as f64 * self.dt
    }

    /// The fault schedule in ticks, in order (faults of one tick in the scenario's order).
    pub fn faults(&self) -> &[TimedFault] {
        &self.faults
    }

    /// The faults of tick `k`, in the scenario's order.
    pub fn faults_at(&self, k: u64) -> impl Iterator<Item = &TimedFault> {
        self.faults.iter().filter(move |f| f.tick == k)
    }

    /// Whether a fault falls on tick `k` (every stepped agent holds there).
    pub fn is_fault_tick(&self, k: u64) -> bool {
        self.faults.iter().any(|f| f.tick == k)
    }

    /// The faults grouped by tick, in order: what the launcher applies at each hold.
    pub fn fault_groups(&self) -> Vec<(u64, Vec<FaultKind>)> {
        let mut groups: Vec<(u64, Vec<FaultKind>)> = Vec::new();
        for fault in &self.faults {
            match groups.last_mut() {
                Some((tick, kinds)) if *tick == fault.tick => kinds.push(fault.kind),
                _ => groups.push((fault.tick, vec![fault.kind])),
            }
        }
        groups
    }

    /// Whether the supervisor is alive at `tick` under the fault schedule: faults at a tick take
    /// effect at that tick, before the supervisor's check of that tick.
    pub fn supervisor_alive_at(&self, tick: u64) -> bool {
        let mut alive = true;
        for f in self.faults.iter().take_while(|f| f.tick <= tick) {
            match f.kind {
                FaultKind::KillSupervisor => alive = false,
                FaultKind::RestartSupervisor => alive = true,
                FaultKind::Kill(_)
                | FaultKind::Restart(_)
                | FaultKind::Freeze(_)
                | FaultKind::Thaw(_)
                | FaultKind::Partition(_)
                | FaultKind::Heal(_) => {}
            }
        }
        alive
    }

    /// **The freeze rule** (docs/PROTOCOL.md §9.13): whether `agent` is frozen at tick `k` —
    /// from its freeze's tick to its thaw's, in wall mode. A frozen agent neither updates nor
    /// publishes (its neighbours hear its last state); its vehicle moves on with its controls
    /// held, as a wall process catching up on its ticks integrates it. In stepped mode the
    /// stretch is spent inside the hold of its tick, the barrier waits, and no tick is frozen.
    /// The reference applies it; an agent process that is frozen applies nothing.
    ///
    /// ```
    /// # let run = |mode: &str| format!("name = \"s\"\n[run]\nmode = \"{mode}\"\ndt = 0.1\nduration = 2.0\n[consensus]\ninitial = [0.0, 1.0]\n[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 0.5\nfor = 0.3\n");
    /// let second = wire::AgentId::from_index(1);
    /// let wall = rules::Schedule::of(&laws::Scenario::from_toml_str(&run("wall"), "s.toml").unwrap());
    /// let frozen: Vec<u64> = (0..20).filter(|&k| wall.frozen_at(second, k)).collect();
    /// assert_eq!(frozen, [5, 6, 7]);
    /// let stepped = rules::Schedule::of(&laws::Scenario::from_toml_str(&run("stepped"), "s.toml").unwrap());
    /// assert!((0..20).all(|k| !stepped.frozen_at(second, k)));
    /// ```
    pub fn frozen_at(&self, agent: AgentId, k: u64) -> bool {
        within(&self.frozen, agent, k)
    }

    /// **The partition rule** (docs/PROTOCOL.md §9.13): whether `agent`'s link is cut at tick
    /// `k` — from its partition's tick to its heal's, in wall mode (in stepped mode, as for a
    /// freeze, never). The reception rule hears nothing over a cut link, in either direction,
    /// as over a dead agent's ([`crate::Receiver::gather`]); both loops apply it.
    pub fn cut_at(&self, agent: AgentId, k: u64) -> bool {
        within(&self.cut, agent, k)
    }

    /// The supervisor's rhythm, for formations.
    pub fn checks(&self) -> Option<Checks> {
        self.checks
    }

    /// Whether the supervisor checks at tick `k`.
    pub fn is_check_tick(&self, k: u64) -> bool {
        self.checks.is_some_and(|c| k.is_multiple_of(c.every))
    }

    /// **The telemetry rule**: whether an agent whose current life began at tick `life_start`
    /// (0, or its rejoin tick) gets a telemetry row at tick `k` — every `[record] every`-th
    /// tick, the last tick, every fault tick (a restart resumes from the state at the kill) and
    /// the tick it rejoined.
    ///
    /// ```
    /// # let text = "name = \"s\"\n[run]\ndt = 0.05\nduration = 10.0\n[record]\nevery = 10\n[consensus]\ninitial = [0.0, 1.0]\n[[fault]]\nkind = \"kill\"\nagent = 1\nat = 5.05\n";
    /// let s = rules::Schedule::of(&laws::Scenario::from_toml_str(text, "s.toml").unwrap());
    /// assert!(s.records_at(100, 0) && s.records_at(101, 0) && s.records_at(200, 0));
    /// assert!(!s.records_at(102, 0));
    /// assert!(s.records_at(150, 150)); // a rejoin tick
    /// ```
    pub fn records_at(&self, k: u64, life_start: u64) -> bool {
        k.is_multiple_of(self.every) || k == self.ticks || self.is_fault_tick(k) || k == life_start
    }

    /// Whether an agent publishes its telemetry at tick `k`: at every row of
    /// [`Schedule::records_at`], and at every tick for a launched study, whose figures the
    /// launcher rebuilds from all ticks (it keeps the rows of [`Schedule::records_at`]).
    pub fn publishes_telemetry_at(&self, k: u64, life_start: u64) -> bool {
        self.telemetry_every_tick || self.records_at(k, life_start)
    }
}

/// Per agent, the stretches [start, end) between the faults `edge` calls starts (`true`) and
/// ends (`false`), from the ordered schedule; an empty stretch (stepped mode) is left out.
fn stretches(
    faults: &[TimedFault],
    n: usize,
    edge: impl Fn(FaultKind) -> Option<(AgentId, bool)>,
) -> Vec<Vec<Range<u64>>> {
    let mut out: Vec<Vec<Range<u64>>> = vec![Vec::new(); n];
    let mut open: Vec<Option<u64>> = vec![None; n];
    for f in faults {
        let Some((agent, starts)) = edge(f.kind) else {
            continue;
        };
        let Some(slot) = open.get_mut(agent.index()) else {
            continue;
        };
        match (starts, slot.take()) {
            (true, _) => *slot = Some(f.tick),
            (false, Some(start)) if start < f.tick => out[agent.index()].push(start..f.tick),
            (false, _) => {}
        }
    }
    out
}

/// Whether tick `k` lies in one of `agent`'s stretches (ordered, apart).
fn within(stretches: &[Vec<Range<u64>>], agent: AgentId, k: u64) -> bool {
    let Some(list) = stretches.get(agent.index()) else {
        return false;
    };
    let after = list.partition_point(|r| r.start <= k);
    after > 0 && list[after - 1].contains(&k)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn schedule(extra: &str) -> Schedule {
        let text = format!(
            "name = \"s\"\n[run]\ndt = 0.1\nduration = 3.0\n[consensus]\ninitial = [0.0, 1.0, 2.0]\n{extra}"
        );
        Schedule::of(&laws::Scenario::from_toml_str(&text, "s.toml").expect("valid"))
    }

    #[test]
    fn faults_are_grouped_by_tick_in_the_scenarios_order() {
        let s = schedule(
            "[[fault]]\nkind = \"kill\"\nagent = 3\nat = 0.5\n[[fault]]\nkind = \"kill-supervisor\"\nat = 0.5\n[[fault]]\nkind = \"restart\"\nagent = 3\nat = 0.9\n",
        );
        let third = AgentId::from_index(2);
        assert_eq!(
            s.fault_groups(),
            vec![
                (5, vec![FaultKind::Kill(third), FaultKind::KillSupervisor]),
                (9, vec![FaultKind::Restart(third)]),
            ]
        );
        assert!(s.supervisor_alive_at(4) && !s.supervisor_alive_at(5));
        assert!(schedule("").fault_groups().is_empty());
    }

    #[test]
    fn the_supervisor_is_back_from_its_restart_tick() {
        let s = schedule(
            "[[fault]]\nkind = \"kill-supervisor\"\nat = 1.0\n[[fault]]\nkind = \"restart-supervisor\"\nat = 2.0\n",
        );
        let alive: Vec<bool> = [9, 10, 19, 20].map(|k| s.supervisor_alive_at(k)).to_vec();
        assert_eq!(alive, [true, false, false, true]);
    }

    #[test]
    fn an_agent_without_timing_updates_at_every_tick_with_step_dt() {
        let s = schedule("");
        let first = AgentId::from_index(0);
        assert!((0..=30).all(|k| s.updates_at(first, k)));
        assert!((s.step_secs(first) - 0.1).abs() < 1e-15);
        assert_eq!(s.checks(), None);
    }
}
