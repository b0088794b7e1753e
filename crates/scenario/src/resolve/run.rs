//! `[run]`: mode, dt, duration, seed, time_scale.

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::{Mode, Run};
use crate::raw::{RawMode, RawRun, S};

/// Default seconds of simulated time per tick.
pub const DEFAULT_DT: f64 = 0.01;

/// Resolves `[run]`; `duration` is required.
pub(crate) fn resolve(raw: Option<&S<RawRun>>, src: &Source) -> Result<Run, ScenarioError> {
    let Some(raw) = raw else {
        return Err(src.error(
            0..0,
            "missing section [run]: every scenario needs at least `[run]` with `duration = seconds`",
        ));
    };
    let r = raw.get_ref();
    let mode = match r.mode.as_ref().map(|m| *m.get_ref()) {
        None | Some(RawMode::Stepped) => Mode::Stepped,
        Some(RawMode::Wall) => Mode::Wall,
    };
    let dt = match &r.dt {
        Some(v) => check::positive(src, v, "dt", "the seconds of simulated time per tick")?,
        None => DEFAULT_DT,
    };
    let duration = match &r.duration {
        Some(v) => check::positive(src, v, "duration", "the simulated seconds of the run")?,
        None => {
            return Err(src.error(
                raw.span(),
                "missing key `duration` in [run]: give the simulated seconds of the run, e.g. duration = 40.0",
            ));
        }
    };
    if let Some(v) = &r.duration {
        if duration < dt {
            return Err(src.error(
                v.span(),
                format!("duration = {duration} s is shorter than one tick (dt = {dt} s): expected duration ≥ dt"),
            ));
        }
        check::whole_ticks(
            src,
            v,
            duration,
            "duration",
            dt,
            "a run is a whole number of ticks",
        )?;
    }
    let seed = r.seed.as_ref().map_or(0, |s| *s.get_ref());
    let time_scale = match &r.time_scale {
        Some(v) => check::positive(
            src,
            v,
            "time_scale",
            "simulated seconds per wall-clock second",
        )?,
        None => 1.0,
    };
    Ok(Run {
        mode,
        dt,
        duration,
        seed,
        time_scale,
    })
}
