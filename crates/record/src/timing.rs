//! The `timing` block of `summary.json` (docs/RUN-FOLDER.md, docs/PROTOCOL.md §9.10): how well a
//! run kept time, from what each agent life reported in its status ([`wire::AgentTiming`]) —
//! or, for `flotilla simulate`, the reference loop's own pace.

use control::links::{Delay, LinkId, LinkModel};
use laws::Scenario;
use scenario::Mode;
use serde::Serialize;
use wire::{AgentId, AgentTiming, Quantiles, UpdateCounts};

/// The `timing` block.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimingSummary {
    /// What paced the ticks: "reference" (`flotilla simulate`), "stepped" or "wall".
    pub clock: &'static str,
    /// Ticks K of the run.
    pub ticks: u64,
    /// Wall seconds of the run.
    pub wall_seconds: f64,
    /// Ticks per wall second (K over the run's wall seconds).
    pub ticks_per_second: f64,
    /// The tick in which one agent worked longest (launched runs), and that agent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slowest_tick: Option<SlowestTick>,
    /// Of all updates due, the share late or missed (launched runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub late_or_missed_share: Option<f64>,
    /// Of all updates due, the share missed (launched runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub missed_share: Option<f64>,
    /// Wall runs: how far the run fell behind its clock and what to change ([`Behind`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub behind: Option<Behind>,
    /// Per agent (launched runs).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub agents: Vec<AgentTimingSummary>,
    /// Per directed link that carried values (launched runs).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub links: Vec<LinkTimingSummary>,
}

/// How far a wall run fell behind its clock (docs/PROTOCOL.md §9.10), from the agents' timing
/// reports: what the launcher shows while the run goes and the summary keeps.
///
/// A late update is still made with the values the reception rule names (§9.6), so falling
/// behind costs the run its pace first; only a neighbour more than a period behind is heard
/// stale. The way out is a smaller `time_scale`: the machine's delays (scheduling, other
/// work) are wall seconds, which a smaller scale makes a smaller share of each period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Behind {
    /// Of the updates due so far, the share late or missed.
    pub late_share: f64,
    /// The latest an update started after its due instant, in simulated seconds (wall
    /// lateness × `time_scale`): how far behind its clock the run fell at worst.
    pub lag_s: f64,
    /// The run's `time_scale`.
    pub time_scale: f64,
    /// The `time_scale` at which the updates' p99 lateness (in wall seconds, as measured)
    /// would be a tenth of the shortest period, so that 99 % of updates start on time; `None`
    /// when no update started late at all.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_scale_at_most: Option<f64>,
}

/// A wall run's pace, to say how far behind it is ([`Behind`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallPace {
    /// `[run] time_scale`.
    pub time_scale: f64,
    /// The shortest update period, simulated seconds.
    pub shortest_period_s: f64,
}

impl WallPace {
    /// The pace of `scenario` if it runs on the wall clock.
    pub fn of(scenario: &Scenario) -> Option<Self> {
        (scenario.run.mode == Mode::Wall).then(|| Self {
            time_scale: scenario.run.time_scale(),
            shortest_period_s: scenario
                .timing
                .periods_secs()
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min),
        })
    }
}

/// Above this late share the launcher says that a run falls behind, and what to change.
pub const BEHIND_LATE_SHARE: f64 = 0.01;

impl Behind {
    /// From the latest timing report of each agent life of a run at `pace`; `None` before
    /// any update was due.
    ///
    /// ```
    /// use wire::{AgentTiming, Quantiles, UpdateCounts};
    /// let report = AgentTiming {
    ///     updates: UpdateCounts { due: 100, done: 100, late: 8, missed: 2 },
    ///     lateness_s: Quantiles { count: 100, p50_s: 0.001, p99_s: 0.004, max_s: 0.02 },
    ///     ..AgentTiming::default()
    /// };
    /// let pace = record::WallPace { time_scale: 10.0, shortest_period_s: 0.4 };
    /// let behind = record::Behind::of([&report], pace).expect("updates were due");
    /// assert_eq!(behind.late_share, 0.1);
    /// assert!((behind.lag_s - 0.2).abs() < 1e-12); // 20 ms of wall at 10× is 0.2 s
    /// // p99 of 4 ms wall within a tenth of 0.4 s simulated: time_scale 10 at most.
    /// assert!((behind.time_scale_at_most.unwrap() - 10.0).abs() < 1e-9);
    /// ```
    pub fn of<'a>(
        reports: impl IntoIterator<Item = &'a AgentTiming>,
        pace: WallPace,
    ) -> Option<Self> {
        let WallPace {
            time_scale,
            shortest_period_s,
        } = pace;
        let (mut due, mut late, mut p99_s, mut max_s) = (0u64, 0u64, 0.0f64, 0.0f64);
        for r in reports {
            due += r.updates.due;
            late += r.updates.late + r.updates.missed;
            p99_s = p99_s.max(r.lateness_s.p99_s);
            max_s = max_s.max(r.lateness_s.max_s);
        }
        (due > 0).then(|| Self {
            late_share: late as f64 / due as f64,
            lag_s: max_s * time_scale,
            time_scale,
            time_scale_at_most: (p99_s > 0.0)
                .then(|| rules::LATE_AFTER_PERIOD_SHARE * shortest_period_s / p99_s),
        })
    }

    /// Whether the run falls behind enough to say so ([`BEHIND_LATE_SHARE`]).
    pub fn is_behind(&self) -> bool {
        self.late_share > BEHIND_LATE_SHARE
    }

    /// The run's state and what to change, in words.
    ///
    /// ```
    /// let b = record::Behind { late_share: 0.12, lag_s: 0.45, time_scale: 22.0, time_scale_at_most: Some(7.96) };
    /// assert_eq!(b.advice(), "12.0 % of updates late, up to 0.45 s behind the clock: set [run] time_scale to at most 7.9 (now 22)");
    /// let b = record::Behind { time_scale_at_most: Some(1.7000000000000002), ..b };
    /// assert!(b.advice().ends_with("at most 1.7 (now 22)"));
    /// let b = record::Behind { time_scale_at_most: Some(0.0567), ..b };
    /// assert!(b.advice().ends_with("at most 0.056 (now 22)"));
    /// ```
    pub fn advice(&self) -> String {
        let time_scale = self.time_scale;
        let state = format!(
            "{:.1} % of updates late, up to {:.2} s behind the clock",
            self.late_share * 100.0,
            self.lag_s
        );
        match self.time_scale_at_most {
            Some(most) if most < time_scale => {
                // Rounded down to two significant digits: advice that keeps inside the bound.
                let exponent = most.log10().floor() as i32 - 1;
                let most = (most / 10f64.powi(exponent)).floor() * 10f64.powi(exponent);
                let decimals = usize::try_from(-exponent).unwrap_or(0);
                format!(
                    "{state}: set [run] time_scale to at most {most:.decimals$} (now {time_scale})"
                )
            }
            _ => state,
        }
    }
}

/// The slowest tick of a launched run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SlowestTick {
    /// The tick.
    pub tick: u64,
    /// The agent that worked longest in it.
    pub agent: AgentId,
    /// Its working (not waiting) wall seconds in that tick.
    pub busy_s: f64,
}

/// One agent's timing over its lives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AgentTimingSummary {
    /// The agent.
    pub agent: AgentId,
    /// Process lives that reported timing.
    pub lives: usize,
    /// Ticks run, over its lives.
    pub ticks: u64,
    /// Wall seconds spent working rather than waiting.
    pub busy_s: f64,
    /// Updates due, done, late and missed.
    pub updates: UpdateCounts,
    /// Its period as the scenario sets it, in wall seconds (`period / time_scale`; stepped: the
    /// simulated period).
    pub nominal_period_s: f64,
    /// The wall seconds between the starts of its updates.
    pub period_s: Quantiles,
    /// Wall mode: how long after its due instant each update started.
    pub lateness_s: Quantiles,
}

impl AgentTimingSummary {
    /// Wall seconds of work per tick, on average: what a stepped run's pace is made of (its
    /// ticks wait for each other, so its periods are not the scenario's).
    pub fn busy_per_tick_s(&self) -> f64 {
        if self.ticks == 0 {
            0.0
        } else {
            self.busy_s / self.ticks as f64
        }
    }
}

/// The age of one directed link's values at use, beside the delay the scenario injects.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkTimingSummary {
    /// The sender.
    pub from: AgentId,
    /// The receiver.
    pub to: AgentId,
    /// Receive-side clock at use minus the sender's `sent_us`, wall seconds.
    pub age_s: Quantiles,
    /// The smallest and largest delay the scenario injects, simulated seconds.
    pub injected_delay_s: [f64; 2],
    /// The same in wall seconds (divided by `time_scale`; wall mode).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub injected_delay_wall_s: Option<[f64; 2]>,
}

/// Where a run's timing comes from.
#[derive(Debug, Clone, Copy)]
pub enum Timings<'a> {
    /// `flotilla simulate`: the reference loop, its pace only.
    Reference,
    /// `flotilla launch`.
    Launched {
        /// Each agent's lives (`[i]` for agent i + 1), the last report of each.
        lives: &'a [Vec<AgentTiming>],
        /// Wall seconds from `Start` to `Finish`: what ticks per second are counted over.
        run_seconds: f64,
    },
}

fn pace(clock: &'static str, scenario: &Scenario, wall_seconds: f64) -> TimingSummary {
    let ticks = scenario.run.ticks();
    TimingSummary {
        clock,
        ticks,
        wall_seconds,
        ticks_per_second: if wall_seconds > 0.0 {
            ticks as f64 / wall_seconds
        } else {
            0.0
        },
        slowest_tick: None,
        late_or_missed_share: None,
        missed_share: None,
        behind: None,
        agents: Vec::new(),
        links: Vec::new(),
    }
}

impl TimingSummary {
    /// The timing block of a run.
    ///
    /// ```
    /// # let text = "name = \"r\"\n[run]\nduration = 2.0\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let scenario = laws::Scenario::from_toml_str(text, "r.toml").unwrap();
    /// let t = record::TimingSummary::of(&scenario, 0.5, record::Timings::Reference);
    /// assert_eq!((t.clock, t.ticks, t.ticks_per_second), ("reference", 200, 400.0));
    /// ```
    pub fn of(scenario: &Scenario, wall_seconds: f64, timings: Timings<'_>) -> Self {
        match timings {
            Timings::Reference => pace("reference", scenario, wall_seconds),
            Timings::Launched { lives, run_seconds } => {
                Self::of_launch(scenario, run_seconds, lives)
            }
        }
    }

    /// The timing of a launched run from each agent's lives. Over several lives counts add up, `max` is the largest, and
    /// p50/p99 are those of the life with the most samples.
    fn of_launch(scenario: &Scenario, wall_seconds: f64, lives: &[Vec<AgentTiming>]) -> Self {
        let clock = match scenario.run.mode {
            Mode::Stepped => "stepped",
            Mode::Wall => "wall",
        };
        let mut summary = pace(clock, scenario, wall_seconds);
        let wall_scale = match scenario.run.mode {
            Mode::Stepped => None,
            Mode::Wall => Some(scenario.run.time_scale()),
        };
        let mut totals = UpdateCounts::default();
        for (index, agent_lives) in lives.iter().enumerate() {
            if agent_lives.is_empty() {
                continue;
            }
            let agent = AgentId::from_index(index);
            let updates = agent_lives.iter().fold(UpdateCounts::default(), |a, l| {
                let u = l.updates;
                UpdateCounts {
                    due: a.due + u.due,
                    done: a.done + u.done,
                    late: a.late + u.late,
                    missed: a.missed + u.missed,
                }
            });
            totals.due += updates.due;
            totals.late += updates.late;
            totals.missed += updates.missed;
            let period = scenario
                .timing
                .periods_secs()
                .get(index)
                .copied()
                .unwrap_or(0.0);
            summary.agents.push(AgentTimingSummary {
                agent,
                lives: agent_lives.len(),
                ticks: agent_lives.iter().map(|l| l.ticks).sum(),
                busy_s: agent_lives.iter().map(|l| l.busy_s).sum(),
                updates,
                nominal_period_s: period / wall_scale.unwrap_or(1.0),
                period_s: merged(agent_lives.iter().map(|l| l.period_s)),
                lateness_s: merged(agent_lives.iter().map(|l| l.lateness_s)),
            });
            for slow in agent_lives.iter().filter_map(|l| l.slowest_tick) {
                if summary.slowest_tick.is_none_or(|s| slow.busy_s > s.busy_s) {
                    summary.slowest_tick = Some(SlowestTick {
                        tick: slow.tick,
                        agent,
                        busy_s: slow.busy_s,
                    });
                }
            }
            let mut senders: Vec<AgentId> = agent_lives
                .iter()
                .flat_map(|l| l.links.iter().map(|link| link.from))
                .collect();
            senders.sort();
            senders.dedup();
            for from in senders {
                let ages = agent_lives
                    .iter()
                    .flat_map(|l| l.links.iter().filter(|link| link.from == from))
                    .map(|link| link.age_s);
                let model = scenario.links.model(LinkId {
                    from: from.index(),
                    to: index,
                });
                let injected = delay_range(model);
                summary.links.push(LinkTimingSummary {
                    from,
                    to: agent,
                    age_s: merged(ages),
                    injected_delay_s: injected,
                    injected_delay_wall_s: wall_scale.map(|s| injected.map(|d| d / s)),
                });
            }
        }
        if let Some(pace) = WallPace::of(scenario) {
            summary.behind = Behind::of(lives.iter().flatten(), pace);
        }
        if totals.due > 0 {
            let due = totals.due as f64;
            summary.late_or_missed_share = Some((totals.late + totals.missed) as f64 / due);
            summary.missed_share = Some(totals.missed as f64 / due);
        }
        summary
    }
}

/// The smallest and largest delay of a link model, simulated seconds.
fn delay_range(model: &LinkModel) -> [f64; 2] {
    match model.delay {
        Delay::Fixed { secs } => [secs, secs + model.jitter_secs],
        Delay::Uniform { min_secs, max_secs } => [min_secs, max_secs + model.jitter_secs],
    }
}

/// Several lives' quantiles as one (module doc of [`TimingSummary::of_launch`]).
fn merged(parts: impl Iterator<Item = Quantiles>) -> Quantiles {
    let parts: Vec<Quantiles> = parts.filter(|q| q.count > 0).collect();
    let Some(largest) = parts.iter().max_by_key(|q| q.count) else {
        return Quantiles::default();
    };
    Quantiles {
        count: parts.iter().map(|q| q.count).sum(),
        p50_s: largest.p50_s,
        p99_s: largest.p99_s,
        max_s: parts.iter().map(|q| q.max_s).fold(0.0, f64::max),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wire::{LinkAge, SlowTick};

    fn scenario() -> Scenario {
        let text = "name = \"t\"\n[run]\nmode = \"wall\"\ndt = 0.1\nduration = 10.0\ntime_scale = 2.0\n[topology]\nkind = \"bidirectional-ring\"\nagents = 3\n[links]\ndelay = { min = 0.1, max = 0.3 }\n[timing]\nperiods = 0.5\n[consensus]\ngamma = 0.5\ninitial = [0.0, 1.0, 2.0]\n";
        Scenario::from_toml_str(text, "t.toml").expect("valid")
    }

    fn life(due: u64, missed: u64, max_age: f64, slow: (u64, f64)) -> AgentTiming {
        AgentTiming {
            ticks: 100,
            wall_s: 5.0,
            busy_s: 0.5,
            updates: UpdateCounts {
                due,
                done: due - missed,
                late: 1,
                missed,
            },
            period_s: Quantiles {
                count: due - missed,
                p50_s: 0.25,
                p99_s: 0.26,
                max_s: 0.3,
            },
            lateness_s: Quantiles::default(),
            links: vec![LinkAge {
                from: AgentId::new(2).unwrap(),
                age_s: Quantiles {
                    count: 10,
                    p50_s: 0.1,
                    p99_s: 0.15,
                    max_s: max_age,
                },
            }],
            slowest_tick: Some(SlowTick {
                tick: slow.0,
                busy_s: slow.1,
            }),
        }
    }

    #[test]
    fn lives_add_up_and_the_slowest_tick_and_link_delays_are_named() {
        let s = scenario();
        let lives = vec![
            vec![life(20, 0, 0.2, (7, 0.01)), life(10, 1, 0.4, (60, 0.03))],
            vec![],
            vec![life(20, 0, 0.1, (3, 0.02))],
        ];
        let t = TimingSummary::of_launch(&s, 5.0, &lives);
        assert_eq!(t.clock, "wall");
        assert_eq!(t.ticks_per_second, 20.0);
        assert_eq!(t.agents.len(), 2, "agent 2 reported nothing");
        let first = &t.agents[0];
        assert_eq!(
            (first.lives, first.updates.due, first.updates.missed),
            (2, 30, 1)
        );
        assert_eq!(first.nominal_period_s, 0.25);
        assert_eq!(first.period_s.count, 29);
        let slowest = t.slowest_tick.expect("reported");
        assert_eq!((slowest.tick, slowest.agent.get()), (60, 1));
        assert_eq!(t.missed_share, Some(1.0 / 50.0));
        assert_eq!(t.late_or_missed_share, Some(4.0 / 50.0));
        let link = &t.links[0];
        assert_eq!((link.from.get(), link.to.get()), (2, 1));
        assert_eq!(link.age_s.max_s, 0.4);
        assert_eq!(link.age_s.count, 20);
        assert_eq!(link.injected_delay_s, [0.1, 0.3]);
        assert_eq!(link.injected_delay_wall_s, Some([0.05, 0.15]));
    }
}
