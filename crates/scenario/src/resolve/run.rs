//! `[run]`: mode, dt, duration, seed, time_scale, and the size limits of a run.

use std::ops::Range;

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::{Mode, Run};
use crate::raw::{RawMode, RawRun, S};
use crate::value::Given;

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

/// Resolves `[run]`; `duration` is required.
pub(crate) fn resolve(raw: Option<&S<RawRun>>, src: &Source) -> Result<Run, ScenarioError> {
    let Some(raw) = raw else {
        return Err(src.error(
            0..0,
            "missing section [run]: every scenario needs at least `[run]` with `duration = seconds`",
        ));
    };
    let r = raw.get_ref();
    let dt = r.dt.value_or(DEFAULT_DT);
    let Some(v) = &r.duration else {
        return Err(src.error(
            raw.span(),
            "missing key `duration` in [run]: give the simulated seconds of the run, e.g. duration = 40.0",
        ));
    };
    let duration = v.get_ref().get();
    if duration < dt {
        return Err(src.error(
            v.span(),
            format!("duration = {duration} s is shorter than one tick (dt = {dt} s): expected duration ≥ dt"),
        ));
    }
    let ticks = duration / dt;
    if ticks > MAX_TICKS as f64 {
        return Err(src.error(
            v.span(),
            format!(
                "duration = {duration} s with dt = {dt} s is {:e} ticks, more than the {MAX_TICKS} ticks a run may have (MAX_TICKS, what a 2-core machine runs in a working session): shorten the run or make dt ≥ {} s",
                ticks.round(),
                check::tidy(duration / MAX_TICKS as f64)
            ),
        ));
    }
    check::whole_ticks(
        src,
        v.span(),
        duration,
        dt,
        "a run is a whole number of ticks",
    )?;
    Ok(Run {
        mode: match r.mode.as_ref().map(|m| *m.get_ref()) {
            None | Some(RawMode::Stepped) => Mode::Stepped,
            Some(RawMode::Wall) => Mode::Wall,
        },
        dt,
        duration,
        seed: r.seed.as_ref().map_or(0, |s| *s.get_ref()),
        time_scale: r.time_scale.value_or(1.0),
    })
}

/// Refuses a run whose telemetry (one row per agent every `every` ticks, plus the first) would
/// exceed [`MAX_TELEMETRY_ROWS`]; the error points at `span` (`[record] every`, else
/// `duration`).
pub(crate) fn check_telemetry(
    run: &Run,
    agents: usize,
    every: u64,
    span: Range<usize>,
    src: &Source,
) -> Result<(), ScenarioError> {
    let ticks = run.ticks();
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
