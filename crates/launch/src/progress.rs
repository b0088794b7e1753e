//! Progress on the terminal while a launch runs: ticks done, agents alive, state messages per
//! second — an indicatif bar on a terminal, a plain line every few seconds otherwise (logs,
//! CI), or nothing.
//!
//! The figures come from the recorder: the ticks done are the lowest latest stamp among the
//! live agents; the state messages are estimated from the stamps (one `State` per agent per
//! tick, docs/PROTOCOL.md §9.2), so the rate needs no extra traffic. A wall run that falls
//! behind its clock says so from the agents' latest timing reports (`record::Behind`): the
//! late share, how far behind, and the `time_scale` to set.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

use laws::Scenario;
use record::{Behind, WallPace};

use crate::recorder::{RecordState, lock};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProgressMode {
    /// A bar if stderr is a terminal, lines otherwise.
    #[default]
    Auto,
    /// An indicatif bar on stderr.
    Bar,
    /// A plain line on stderr every few seconds.
    Lines,
    /// Nothing.
    Quiet,
}

/// How often the bar is refreshed.
const BAR_INTERVAL: Duration = Duration::from_millis(200);
/// The shortest interval over which the message rate is measured.
const RATE_WINDOW: Duration = Duration::from_secs(1);
/// How often a line is printed.
const LINE_INTERVAL: Duration = Duration::from_secs(2);

/// What the display shows at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Snapshot {
    /// Ticks every live agent has reached (the lowest latest stamp among them).
    pub ticks_done: u64,
    /// Agents whose liveliness token exists.
    pub alive: usize,
    /// `State` messages published so far, estimated from the stamps.
    pub states: u64,
    /// A wall run: how far behind its clock, from the latest timing reports.
    pub behind: Option<Behind>,
}

impl Snapshot {
    /// The figures of `state`.
    pub fn of(state: &RecordState) -> Self {
        Self::of_paced(state, None)
    }

    /// The figures of `state`, and for a wall run at `pace` how far behind it is.
    pub fn of_paced(state: &RecordState, pace: Option<WallPace>) -> Self {
        let ticks_done = state
            .agents
            .iter()
            .filter(|a| a.alive)
            .map(|a| a.life().latest_stamp.unwrap_or(0))
            .min()
            .unwrap_or(0);
        let states = state
            .agents
            .iter()
            .flat_map(|a| a.lives.iter())
            .filter_map(|l| l.latest_stamp.map(|s| s + 1))
            .sum();
        let behind = pace.and_then(|p| {
            let reports = state
                .agents
                .iter()
                .flat_map(|a| a.lives.iter())
                .filter_map(|l| l.timing.as_ref());
            Behind::of(reports, p)
        });
        Self {
            ticks_done,
            alive: state.agents.iter().filter(|a| a.alive).count(),
            states,
            behind,
        }
    }
}

/// The running display; [`Progress::finish`] stops it.
pub struct Progress {
    task: Option<(JoinHandle<()>, oneshot::Sender<()>)>,
}

impl Progress {
    /// Starts showing the progress of a run of `scenario`.
    pub fn start(mode: ProgressMode, state: Arc<Mutex<RecordState>>, scenario: &Scenario) -> Self {
        let total_ticks = scenario.run.ticks();
        let agents = scenario.topology.agents();
        let pace = WallPace::of(scenario);
        let mode = match mode {
            ProgressMode::Auto if std::io::stderr().is_terminal() => ProgressMode::Bar,
            ProgressMode::Auto => ProgressMode::Lines,
            other => other,
        };
        if mode == ProgressMode::Quiet {
            return Self { task: None };
        }
        let (stop_tx, mut stop_rx) = oneshot::channel();
        let task = tokio::spawn(async move {
            let bar = (mode == ProgressMode::Bar).then(|| new_bar(total_ticks));
            let interval = if bar.is_some() {
                BAR_INTERVAL
            } else {
                LINE_INTERVAL
            };
            let mut previous: Option<(Instant, u64)> = None;
            let mut rate: Option<f64> = None;
            loop {
                tokio::select! {
                    _ = &mut stop_rx => break,
                    () = tokio::time::sleep(interval) => {}
                }
                let now = Instant::now();
                let snapshot = Snapshot::of_paced(&lock(&state), pace);
                match previous {
                    // The rate is measured over at least RATE_WINDOW, so the bar's figure
                    // does not jump with every refresh.
                    Some((then, states)) if now.duration_since(then) >= RATE_WINDOW => {
                        let secs = now.duration_since(then).as_secs_f64();
                        rate = Some(snapshot.states.saturating_sub(states) as f64 / secs);
                        previous = Some((now, snapshot.states));
                    }
                    Some(_) => {}
                    None => previous = Some((now, snapshot.states)),
                }
                match &bar {
                    Some(bar) => {
                        bar.set_position(snapshot.ticks_done);
                        bar.set_message(format!(
                            "{}/{agents} agents alive, {} states/s{}",
                            snapshot.alive,
                            format_rate(rate),
                            behind_note(&snapshot)
                        ));
                    }
                    None => eprintln!("{}", line(&snapshot, total_ticks, agents, rate)),
                }
            }
            if let Some(bar) = bar {
                bar.finish_and_clear();
            }
        });
        Self {
            task: Some((task, stop_tx)),
        }
    }

    /// Stops the display (clearing the bar).
    pub async fn finish(self) {
        if let Some((task, stop)) = self.task {
            let _ = stop.send(());
            let _ = task.await;
        }
    }
}

fn new_bar(total_ticks: u64) -> ProgressBar {
    let bar = ProgressBar::with_draw_target(Some(total_ticks), ProgressDrawTarget::stderr());
    let style = ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} ticks  {msg}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar());
    bar.set_style(style);
    bar
}

/// One plain progress line; `rate` is `None` until two snapshots have been taken.
pub fn line(snapshot: &Snapshot, total_ticks: u64, agents: usize, rate: Option<f64>) -> String {
    let percent = snapshot.ticks_done * 100 / total_ticks.max(1);
    format!(
        "launch: tick {}/{total_ticks} ({percent} %), {}/{agents} agents alive, {} states/s{}",
        snapshot.ticks_done,
        snapshot.alive,
        format_rate(rate),
        behind_note(snapshot)
    )
}

/// "; behind: …" when a wall run falls behind its clock, else nothing.
fn behind_note(snapshot: &Snapshot) -> String {
    match snapshot.behind {
        Some(b) if b.is_behind() => format!("; behind: {}", b.advice()),
        _ => String::new(),
    }
}

fn format_rate(rate: Option<f64>) -> String {
    rate.map_or_else(|| "—".to_owned(), |r| format!("{r:.0}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn id(n: u32) -> wire::AgentId {
        wire::AgentId::new(n).expect("agent ids start at 1")
    }
    use std::time::Instant;
    use transport::Alive;
    use wire::keys::{self, RunId};
    use wire::{Header, Message, Sender};

    #[test]
    fn a_wall_run_behind_its_clock_says_how_far_and_what_to_set() {
        let pace = WallPace {
            time_scale: 20.0,
            shortest_period_s: 0.4,
        };
        let mut state = RecordState::new(RunId::new("p").expect("run id"), 2);
        let at = |late, p99_s| wire::AgentTiming {
            updates: wire::UpdateCounts {
                due: 100,
                done: 100,
                late,
                missed: 0,
            },
            lateness_s: wire::Quantiles {
                count: 100,
                p50_s: 0.0,
                p99_s,
                max_s: 0.01,
            },
            ..wire::AgentTiming::default()
        };
        state.agents[0].lives[0].timing = Some(at(1, 0.0001));
        let quiet = Snapshot::of_paced(&state, Some(pace));
        assert!(!line(&quiet, 10, 2, None).contains("behind"));
        state.agents[1].lives[0].timing = Some(at(29, 0.004));
        let late = Snapshot::of_paced(&state, Some(pace));
        let text = line(&late, 10, 2, None);
        // 30 of 200 late; 10 ms wall at 20× is 0.2 s; p99 4 ms within 40 ms: time_scale 10.
        assert!(
            text.ends_with(
                "; behind: 15.0 % of updates late, up to 0.20 s behind the clock: set [run] time_scale to at most 10 (now 20)"
            ),
            "{text}"
        );
        // A stepped run never says so.
        let stepped = Snapshot::of(&state);
        assert!(!line(&stepped, 10, 2, None).contains("behind"));
    }

    #[test]
    fn the_slowest_live_agent_sets_the_ticks_done() {
        let run = RunId::new("p").expect("run id");
        let mut state = RecordState::new(run.clone(), 3);
        for (agent, stamp) in [(1, 40), (2, 25), (3, 7)] {
            let frame = wire::encode(&Message::Telemetry {
                header: Header::new("p", Sender::Agent(agent), stamp, 0.0),
                xi: vec![0.0],
                vehicle: None,
            });
            state.apply_sample(&keys::telemetry(&run, id(agent)), &frame, Instant::now());
        }
        for agent in [1, 2] {
            state.apply_alive(&Alive {
                key: keys::agent_alive(&run, id(agent)),
                alive: true,
            });
        }
        let snapshot = Snapshot::of(&state);
        // Agent 3 is not alive: it does not hold the count back.
        assert_eq!(snapshot.ticks_done, 25);
        assert_eq!(snapshot.alive, 2);
        assert_eq!(snapshot.states, 41 + 26 + 8);
        let text = line(&snapshot, 100, 3, Some(1234.4));
        assert_eq!(
            text,
            "launch: tick 25/100 (25 %), 2/3 agents alive, 1234 states/s"
        );
        let first = line(&snapshot, 100, 3, None);
        assert!(first.ends_with("2/3 agents alive, — states/s"), "{first}");
    }
}
