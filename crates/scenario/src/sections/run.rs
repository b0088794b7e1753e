//! `[run]`: the clock, the time base and the seed, and the size limits of a run.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::at::At;
use crate::check;
use crate::error::{ScenarioError, Source};
use crate::value::Positive;

/// Default seconds of simulated time per tick.
pub const DEFAULT_DT: f64 = 0.01;

/// The most ticks a run may have (duration / dt). A tick costs every agent a control update
/// and, in a launch, a round of messages; at the few million agent updates per second that one
/// core of a 2-core machine does, 10⁸ ticks of a small scenario is already a run of tens of
/// minutes, and a run far longer cannot end in a working session.
pub const MAX_TICKS: u64 = 100_000_000;

/// The most telemetry rows a run may record (agents × (ticks / `[record] every` + 1)). A row is
/// about a hundred bytes of CSV and, where the reference simulator keeps its records, about as
/// much memory: 10⁷ rows is a file of about a gigabyte, which a 24 GiB machine holds with room.
pub const MAX_TELEMETRY_ROWS: u64 = 10_000_000;

/// `[run]`: how time passes in the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Run {
    /// The clock of the run: "stepped" (logical ticks, exactly reproducible) or "wall" (every
    /// agent on its own timer).
    #[serde(default)]
    pub mode: Mode,
    /// The seconds of simulated time per tick.
    #[serde(default = "default_dt")]
    pub dt: At<Positive>,
    /// The simulated seconds of the run, a whole number of ticks.
    pub duration: At<Positive>,
    /// The seed of every random decision of the run (dropout, delays, noise, random
    /// switching).
    #[serde(default)]
    pub seed: u64,
    /// Simulated seconds per wall-clock second (wall mode).
    #[serde(default = "one")]
    pub time_scale: Positive,
}

fn default_dt() -> At<Positive> {
    At::unwritten(Positive::known(DEFAULT_DT))
}

fn one() -> Positive {
    Positive::known(1.0)
}

/// The clock of a run (docs/PROTOCOL.md §9).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    /// Logical ticks; exactly reproducible.
    #[default]
    Stepped,
    /// Each agent on its own timer.
    Wall,
}

impl Mode {
    /// The name as written in the file.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Stepped => "stepped",
            Mode::Wall => "wall",
        }
    }
}

impl Run {
    /// Seconds of simulated time per tick.
    pub fn dt(&self) -> f64 {
        self.dt.get()
    }

    /// Simulated seconds of the run.
    pub fn duration(&self) -> f64 {
        self.duration.get()
    }

    /// Simulated seconds per wall second.
    pub fn time_scale(&self) -> f64 {
        self.time_scale.get()
    }

    /// Number of ticks K = round(duration / dt); ticks run 0…K.
    pub fn ticks(&self) -> u64 {
        (self.duration() / self.dt()).round() as u64
    }

    /// The run is at least one tick and at most [`MAX_TICKS`], a whole number of ticks.
    pub(crate) fn validate(&self, src: &Source) -> Result<(), ScenarioError> {
        let (dt, duration) = (self.dt(), self.duration());
        let span = self.duration.span();
        if duration < dt {
            return Err(src.error(
                span,
                format!("duration = {duration} s is shorter than one tick (dt = {dt} s): expected duration ≥ dt"),
            ));
        }
        let ticks = duration / dt;
        if ticks > MAX_TICKS as f64 {
            return Err(src.error(
                span,
                format!(
                    "duration = {duration} s with dt = {dt} s is {:e} ticks, more than the {MAX_TICKS} ticks a run may have (MAX_TICKS, what a 2-core machine runs in a working session): shorten the run or make dt ≥ {} s",
                    ticks.round(),
                    check::tidy(duration / MAX_TICKS as f64)
                ),
            ));
        }
        check::whole_ticks(src, span, duration, dt, "a run is a whole number of ticks")
    }

    /// Refuses a run whose telemetry (one row per agent every `every` ticks, plus the first)
    /// would exceed [`MAX_TELEMETRY_ROWS`]; the error points at `span`.
    pub(crate) fn check_telemetry(
        &self,
        agents: usize,
        every: u64,
        span: std::ops::Range<usize>,
        src: &Source,
    ) -> Result<(), ScenarioError> {
        let ticks = self.ticks();
        let rows = agents as u64 * (ticks / every + 1);
        if rows <= MAX_TELEMETRY_ROWS {
            return Ok(());
        }
        // Rows each agent may have; `every` ≥ ticks / (that − 1) keeps within them.
        let per_agent = MAX_TELEMETRY_ROWS / agents.max(1) as u64;
        let needed = ticks.div_ceil(per_agent.saturating_sub(1).max(1));
        Err(src.error(
            span,
            format!(
                "{agents} agents × ({ticks} ticks / every = {every} + 1) = {rows} telemetry rows, more than the {MAX_TELEMETRY_ROWS} a run may record (MAX_TELEMETRY_ROWS, about a gigabyte of CSV): record every ≥ {needed} ticks in [record], or shorten the run"
            ),
        ))
    }
}
