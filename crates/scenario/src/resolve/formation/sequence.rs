//! `[[pattern]]`, `[sequencer]` and the formation keys of `[expect]`: the pattern sequence
//! ξ^{d(k)} of Sec. 4.2.2, the discrete-event supervisor G, and the run's self-checks.

use std::ops::Range;

use control::sequencer::{SequencerConfig, Thresholds};
use control::virtual_structure::{CoordinationVector, FormationPattern};

use super::super::check;
use super::structure::expansion;
use super::values::{attitude, vector3};
use crate::error::{ScenarioError, Source};
use crate::formation_model::FormationExpect;
use crate::model::Run;
use crate::raw::{RawExpect, RawPattern, RawSequencer, S};
use crate::value::{Given, Number};

/// Default check interval C and lookahead L, in ticks.
const DEFAULT_CHECK_TICKS: u64 = 10;
/// Default completion thresholds.
const DEFAULT_THRESHOLD: f64 = 0.1;

/// The pattern sequence; parts not given are the previous pattern's (for the first, those of
/// agent 1's ξ(0)).
pub(crate) fn patterns(
    raw: &[S<RawPattern>],
    first_initial: &CoordinationVector,
    src: &Source,
) -> Result<Vec<FormationPattern>, ScenarioError> {
    if raw.is_empty() {
        return Err(src.error(
            0..0,
            "missing [[pattern]]: a formation needs at least one pattern ξ^d, e.g. [[pattern]] attitude = { axis = [0, 0, 1], angle_deg = 45 }",
        ));
    }
    let mut previous = FormationPattern::from(first_initial);
    let mut out = Vec::with_capacity(raw.len());
    for (k, p) in raw.iter().enumerate() {
        let key = format!("pattern {}", k + 1);
        let r = p.get_ref();
        let position = match &r.position {
            Some(v) => vector3(src, v, &format!("{key} position"), "r_F^d in metres")?,
            None => previous.position,
        };
        let q = match &r.attitude {
            Some(a) => attitude(src, a.span(), a.get_ref(), &format!("{key} attitude"))?,
            None => previous.attitude,
        };
        let lambda = match &r.expansion {
            Some(e) => expansion(src, e, &format!("{key} expansion"))?,
            None => previous.expansion,
        };
        previous = FormationPattern::new(position, q, lambda);
        out.push(previous);
    }
    Ok(out)
}

/// `[sequencer]` for `patterns` patterns; times in seconds, whole ticks of `dt`.
pub(crate) fn sequencer(
    raw: Option<&S<RawSequencer>>,
    patterns: usize,
    run: &Run,
    src: &Source,
) -> Result<SequencerConfig, ScenarioError> {
    let s = raw.map(|r| r.get_ref());
    let ticks = |v: Option<(Range<usize>, f64)>, default: u64| -> Result<u64, ScenarioError> {
        let Some((span, secs)) = v else {
            return Ok(default);
        };
        check::whole_ticks(src, span, secs, run.dt, "the supervisor decides on ticks")?;
        Ok((secs / run.dt).round() as u64)
    };
    let check_every_ticks = ticks(
        seconds(s.and_then(|s| s.check_every.as_ref())),
        DEFAULT_CHECK_TICKS,
    )?;
    let lookahead_ticks = ticks(
        seconds(s.and_then(|s| s.lookahead.as_ref())),
        check_every_ticks,
    )?;
    let hold_ticks = ticks(seconds(s.and_then(|s| s.hold.as_ref())), 0)?;
    let thresholds = Thresholds {
        goal: s
            .and_then(|s| s.goal_within.value())
            .unwrap_or(DEFAULT_THRESHOLD),
        sync: s
            .and_then(|s| s.sync_within.value())
            .unwrap_or(DEFAULT_THRESHOLD),
        tracking: s
            .and_then(|s| s.tracking_within.value())
            .unwrap_or(DEFAULT_THRESHOLD),
    };
    let config = SequencerConfig {
        patterns,
        check_every_ticks,
        lookahead_ticks,
        thresholds,
        hold_ticks,
    };
    config
        .validate()
        .map_err(|e| src.error(raw.map_or(0..0, |r| r.span()), format!("[sequencer]: {e}")))?;
    Ok(config)
}

/// A time key's span and seconds.
fn seconds<N: Number>(v: Option<&S<N>>) -> Option<(Range<usize>, f64)> {
    v.map(|v| (v.span(), v.get_ref().value()))
}

/// The formation keys of `[expect]`; the consensus keys are refused (they measure ξ of
/// information-only agents).
pub(crate) fn expect(
    raw: Option<&S<RawExpect>>,
    patterns: usize,
    src: &Source,
) -> Result<FormationExpect, ScenarioError> {
    let Some(raw) = raw else {
        return Ok(FormationExpect::default());
    };
    let e = raw.get_ref();
    for (key, v) in [
        ("consensus_within", &e.consensus_within),
        ("equilibrium_within", &e.equilibrium_within),
        ("disagreement_above", &e.disagreement_above),
    ] {
        if let Some(v) = v {
            return Err(src.error(
                v.span(),
                format!("{key} checks information-only agents ([consensus]); a formation checks patterns_completed, coordination_within and tracking_within"),
            ));
        }
    }
    let patterns_completed = match &e.patterns_completed {
        Some(v) => {
            let k = *v.get_ref();
            if k < 0 || k as u64 > patterns as u64 {
                return Err(src.error(
                    v.span(),
                    format!(
                        "patterns_completed = {k}: expected a number of patterns in 0…{patterns}"
                    ),
                ));
            }
            Some(k as usize)
        }
        None => None,
    };
    Ok(FormationExpect {
        patterns_completed,
        coordination_within: e.coordination_within.value(),
        tracking_within: e.tracking_within.value(),
    })
}
