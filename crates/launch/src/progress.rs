//! Progress on the terminal while a launch runs: ticks done, agents alive, state messages per
//! second — an indicatif bar on a terminal, a plain line every few seconds otherwise (logs,
//! CI), or nothing.
//!
//! The figures come from the recorder: the ticks done are the lowest latest stamp among the
//! live agents; the state messages are estimated from the stamps (one `State` per agent per
//! tick, docs/PROTOCOL.md §9.2), so the rate needs no extra traffic.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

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
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Snapshot {
    /// Ticks every live agent has reached (the lowest latest stamp among them).
    pub ticks_done: u64,
    /// Agents whose liveliness token exists.
    pub alive: usize,
    /// `State` messages published so far, estimated from the stamps.
    pub states: u64,
}

impl Snapshot {
    /// The figures of `state`.
    pub fn of(state: &RecordState) -> Self {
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
        Self {
            ticks_done,
            alive: state.agents.iter().filter(|a| a.alive).count(),
            states,
        }
    }
}

/// The running display; [`Progress::finish`] stops it.
pub struct Progress {
    task: Option<(JoinHandle<()>, oneshot::Sender<()>)>,
}

impl Progress {
    /// Starts showing the progress of a run of `total_ticks` ticks and `agents` agents.
    pub fn start(
        mode: ProgressMode,
        state: Arc<Mutex<RecordState>>,
        total_ticks: u64,
        agents: usize,
    ) -> Self {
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
                let snapshot = Snapshot::of(&lock(&state));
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
                            "{}/{agents} agents alive, {} states/s",
                            snapshot.alive,
                            format_rate(rate)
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
        "launch: tick {}/{total_ticks} ({percent} %), {}/{agents} agents alive, {} states/s",
        snapshot.ticks_done,
        snapshot.alive,
        format_rate(rate)
    )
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
