//! `[[pattern]]` and `[sequencer]`: the pattern sequence ξ^{d(1)}, …, ξ^{d(K)} of Sec. 4.2.2
//! and the discrete-event supervisor G that moves the formation from one to the next, with the
//! check of `[expect] patterns_completed` against the number of patterns.

use control::sequencer::{SequencerConfig, Thresholds};
use control::virtual_structure::FormationPattern;
use scenario::{At, Expect, NonNegative, Positive, Run, ScenarioError, Source, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::pose::FormationPose;

/// The check interval C when `check_every` is absent, in ticks.
const DEFAULT_CHECK_TICKS: u64 = 10;

/// `[sequencer]`: when the supervisor checks, and when it calls a pattern complete.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sequencer {
    /// The seconds between the supervisor's checks: a whole number of ticks (default 10 ticks).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub check_every: Option<At<Positive>>,
    /// The seconds from a decision to the start of the next pattern: a whole number of ticks
    /// (default: check_every).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lookahead: Option<At<Positive>>,
    /// The seconds every agent must stay within the thresholds before a pattern is complete:
    /// a whole number of ticks (default 0, complete at the first check within them).
    #[serde(default)]
    pub hold: At<NonNegative>,
    /// The largest goal-seeking error ‖ξ_i − ξ^d‖ of a completed pattern.
    #[serde(default = "threshold")]
    pub goal_within: NonNegative,
    /// The largest synchronisation error ‖ξ_i − ξ_j‖ of a completed pattern.
    #[serde(default = "threshold")]
    pub sync_within: NonNegative,
    /// The largest tracking error ‖X_i − X_i^d‖ of a completed pattern.
    #[serde(default = "threshold")]
    pub tracking_within: NonNegative,
}

fn threshold() -> NonNegative {
    NonNegative::known(0.1)
}

impl Default for Sequencer {
    fn default() -> Self {
        Self {
            check_every: None,
            lookahead: None,
            hold: At::default(),
            goal_within: threshold(),
            sync_within: threshold(),
            tracking_within: threshold(),
        }
    }
}

/// The pattern sequence; the parts a pattern does not give are the previous pattern's (for the
/// first, those of agent 1's ξ(0)).
pub(crate) fn patterns(
    written: &[FormationPose],
    first_initial: FormationPattern,
    src: &Source,
) -> Result<Vec<FormationPattern>, ScenarioError> {
    if written.is_empty() {
        return Err(src.error(
            0..0,
            "missing [[pattern]]: a formation needs at least one pattern ξ^d, e.g. [[pattern]] attitude = { axis = [0, 0, 1], angle_deg = 45 }",
        ));
    }
    let mut previous = first_initial;
    let mut out = Vec::with_capacity(written.len());
    for (k, p) in written.iter().enumerate() {
        previous = p.over(&previous, src, &format!("pattern {} ", k + 1), "r_F^d")?;
        out.push(previous);
    }
    Ok(out)
}

/// `[sequencer]` for `patterns` patterns, with its defaults filled in, and the supervisor's
/// configuration in ticks of `run`.
pub(crate) fn sequencer(
    written: Option<&At<Sequencer>>,
    patterns: usize,
    run: &Run,
    src: &Source,
) -> Result<(At<Sequencer>, SequencerConfig), ScenarioError> {
    let dt = run.dt();
    let mut s = written.cloned().unwrap_or_default();
    let ticks = |v: &At<f64>| -> Result<u64, ScenarioError> {
        check::whole_ticks(src, v.span(), **v, dt, "the supervisor decides on ticks")?;
        Ok((**v / dt).round() as u64)
    };
    let seconds = |v: &At<Positive>| At::new(v.span(), v.get());
    let check_every_ticks = match &s.check_every {
        Some(v) => ticks(&seconds(v))?,
        None => DEFAULT_CHECK_TICKS,
    };
    let lookahead_ticks = match &s.lookahead {
        Some(v) => ticks(&seconds(v))?,
        None => check_every_ticks,
    };
    let hold_ticks = ticks(&At::new(s.hold.span(), s.hold.get()))?;
    let in_seconds = |ticks: u64| At::unwritten(Positive::known(ticks as f64 * dt));
    s.check_every
        .get_or_insert_with(|| in_seconds(check_every_ticks));
    s.lookahead
        .get_or_insert_with(|| in_seconds(lookahead_ticks));
    let config = SequencerConfig {
        patterns,
        check_every_ticks,
        lookahead_ticks,
        thresholds: Thresholds {
            goal: s.goal_within.get(),
            sync: s.sync_within.get(),
            tracking: s.tracking_within.get(),
        },
        hold_ticks,
    };
    config
        .validate()
        .map_err(|e| src.error(s.span(), format!("[sequencer]: {e}")))?;
    Ok((s, config))
}

/// `[expect] patterns_completed` is a number of patterns of the sequence.
pub(crate) fn check_expect(
    expect: &Expect,
    patterns: usize,
    src: &Source,
) -> Result<(), ScenarioError> {
    let Some(v) = &expect.patterns_completed else {
        return Ok(());
    };
    let k = **v;
    if k < 0 || k as u64 > patterns as u64 {
        return Err(src.error(
            v.span(),
            format!("patterns_completed = {k}: expected a number of patterns in 0…{patterns}"),
        ));
    }
    Ok(())
}
