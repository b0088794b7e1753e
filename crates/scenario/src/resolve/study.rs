//! `[study]`: the single-process worked examples of Sec. 4.3.3, 5.2.4 and 5.3.
//!
//! This module picks the example table, rejects the sections a study has no use for (it runs
//! in one process: no graph, links, per-agent timing, faults or consensus checks), and holds the
//! value checks and the pieces the examples share (reference, initial pose, noise, names). The
//! examples themselves are in `study/{satisficing, uav, robot}.rs`.

mod reference;
mod robot;
mod satisficing;
mod uav;

pub(super) use reference::reference;
pub(super) use uav::params as uav_params;

use std::ops::Range;

use control::disturbance::PoseNoise;
use control::trajectory::Pose;
use control::uav::TrackingError;

use super::check;
use crate::error::{ScenarioError, Source};
use crate::model::{Mode, Run};
use crate::raw::{Numbers, RawNoise, RawScenario, RawStudy, RawStudyInitial, Rows, S};
use crate::study_model::{InitialPose, Study, StudyKind};

/// The number of vehicles the study implies (for the scenario's agent count).
pub(crate) fn agents_hint(raw: &S<RawStudy>) -> Option<usize> {
    let s = raw.get_ref();
    Some(if s.satisficing.is_some() {
        2
    } else if let Some(u) = &s.uav {
        uav::case_count(u.get_ref())
    } else if let Some(r) = &s.robot {
        robot::case_count(r.get_ref())
    } else {
        // No example: `resolve` says so; one agent lets the sections before it resolve.
        1
    })
}

/// Resolves `[study]`; `scenario` is the whole file, for the sections a study must not have.
pub(crate) fn resolve(
    raw: &S<RawStudy>,
    scenario: &RawScenario,
    run: &Run,
    src: &Source,
) -> Result<Study, ScenarioError> {
    reject_network_sections(scenario, run, src)?;
    let s = raw.get_ref();
    let given: Vec<Range<usize>> = [
        s.satisficing.as_ref().map(|t| t.span()),
        s.uav.as_ref().map(|t| t.span()),
        s.robot.as_ref().map(|t| t.span()),
    ]
    .into_iter()
    .flatten()
    .collect();
    if given.len() > 1 {
        return Err(src.error(
            given[1].clone(),
            "[study] has more than one example: give exactly one of [study.satisficing], [study.uav] or [study.robot] (one file per example)",
        ));
    }
    let kind = if let Some(t) = &s.satisficing {
        StudyKind::Satisficing(satisficing::resolve(t, src)?)
    } else if let Some(t) = &s.uav {
        StudyKind::Uav(uav::resolve(t, run, src)?)
    } else if let Some(t) = &s.robot {
        StudyKind::Robot(robot::resolve(t, run, src)?)
    } else {
        return Err(src.error(
            raw.span(),
            "[study] names no example: add [study.satisficing] (Sec. 4.3.3), [study.uav] (Sec. 5.2.4) or [study.robot] (Sec. 5.3)",
        ));
    };
    Ok(Study {
        expect_claims: s.expect_claims.as_ref().is_none_or(|v| *v.get_ref()),
        kind,
    })
}

/// A study runs the dissertation's example in one process (`flotilla simulate`): the sections
/// about graphs, links, per-agent timing, faults and consensus checks have nothing to act on.
fn reject_network_sections(
    raw: &RawScenario,
    run: &Run,
    src: &Source,
) -> Result<(), ScenarioError> {
    let unused = [
        ("[topology]", raw.topology.as_ref().map(|t| t.span())),
        ("[links]", raw.links.as_ref().map(|t| t.span())),
        ("[timing]", raw.timing.as_ref().map(|t| t.span())),
        ("[[fault]]", raw.fault.first().map(|t| t.span())),
    ];
    for (section, span) in unused {
        if let Some(span) = span {
            return Err(src.error(
                span,
                format!(
                    "{section} does not apply to a [study]: a study runs the dissertation's example in one process, without a graph, links, per-agent timing or faults; remove {section}"
                ),
            ));
        }
    }
    if let Some(e) = &raw.expect {
        return Err(src.error(
            e.span(),
            "[expect] checks consensus and faults, which a [study] does not have; the study checks the dissertation's claims itself — set `expect_claims = true` in [study] (the default) to make them checks",
        ));
    }
    if run.mode == Mode::Wall {
        let span = raw
            .run
            .as_ref()
            .and_then(|r| r.get_ref().mode.as_ref().map(|m| m.span()))
            .unwrap_or(0..0);
        return Err(src.error(
            span,
            "mode = \"wall\" does not apply to a [study]: studies run in `flotilla simulate` on logical ticks; use mode = \"stepped\" (the default)",
        ));
    }
    Ok(())
}

/// The condition a number must meet.
#[derive(Debug, Clone, Copy)]
pub(super) enum Rule {
    /// Any finite number.
    Finite,
    /// > 0.
    Positive,
    /// ≥ 0.
    NonNegative,
    /// In the open interval (0, 1).
    OpenUnit,
    /// In [0, 1).
    Fraction,
    /// > the bound.
    Above(f64),
}

/// A number from an optional key, or `default` when absent; `what` says what it is.
pub(super) fn number(
    src: &Source,
    v: Option<&S<f64>>,
    default: f64,
    key: &str,
    rule: Rule,
    what: &str,
) -> Result<f64, ScenarioError> {
    match v {
        Some(v) => required(src, v, key, rule, what),
        None => Ok(default),
    }
}

/// A number from a given key.
pub(super) fn required(
    src: &Source,
    v: &S<f64>,
    key: &str,
    rule: Rule,
    what: &str,
) -> Result<f64, ScenarioError> {
    let x = check::finite(src, v, key, what)?;
    let (ok, expected) = match rule {
        Rule::Finite => (true, String::new()),
        Rule::Positive => (x > 0.0, "> 0".to_string()),
        Rule::NonNegative => (x >= 0.0, "≥ 0".to_string()),
        Rule::OpenUnit => (x > 0.0 && x < 1.0, "in (0, 1)".to_string()),
        Rule::Fraction => ((0.0..1.0).contains(&x), "in [0, 1)".to_string()),
        Rule::Above(b) => (x > b, format!("> {b}")),
    };
    if ok {
        Ok(x)
    } else {
        Err(src.error(
            v.span(),
            format!("{key} = {x} must be {expected}: expected {what}"),
        ))
    }
}

/// Exactly `len` finite numbers.
pub(super) fn fixed_list<const N: usize>(
    src: &Source,
    v: &Numbers,
    key: &str,
    what: &str,
) -> Result<[f64; N], ScenarioError> {
    let items = v.get_ref();
    if items.len() != N {
        return Err(src.error(
            v.span(),
            format!("{key} has {} entries: expected {N}, {what}", items.len()),
        ));
    }
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(items) {
        *o = check::finite(src, x, key, what)?;
    }
    Ok(out)
}

/// A list of `[x, y]` points (at least `min` of them).
pub(super) fn points(
    src: &Source,
    v: &Rows,
    key: &str,
    min: usize,
) -> Result<Vec<[f64; 2]>, ScenarioError> {
    let rows = v.get_ref();
    if rows.len() < min {
        return Err(src.error(
            v.span(),
            format!(
                "{key} has {} point(s): expected at least {min}, each [x, y] in metres",
                rows.len()
            ),
        ));
    }
    rows.iter()
        .map(|row| fixed_list::<2>(src, row, key, "a point [x, y] in metres"))
        .collect()
}

/// A case or sweep name: non-empty, letters, digits, `-` and `_` only, unique among `seen`.
pub(super) fn name(
    src: &Source,
    v: &S<String>,
    seen: &[String],
    what: &str,
) -> Result<String, ScenarioError> {
    let text = v.get_ref();
    let fine = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_'));
    if !fine {
        return Err(src.error(
            v.span(),
            format!("name = {text:?} is not usable: expected letters, digits, '-' or '_' only (it labels {what} in the summary and the plots)"),
        ));
    }
    if seen.contains(text) {
        return Err(src.error(
            v.span(),
            format!("name = {text:?} is used twice: give every {what} its own name"),
        ));
    }
    Ok(text.clone())
}

/// A control period: > 0, a whole number of ticks, at most the run.
pub(super) fn control_period(
    src: &Source,
    v: Option<&S<f64>>,
    run: &Run,
) -> Result<f64, ScenarioError> {
    let Some(v) = v else { return Ok(run.dt) };
    let p = required(
        src,
        v,
        "control_period",
        Rule::Positive,
        "the controller period in seconds",
    )?;
    check::whole_ticks(
        src,
        v,
        p,
        "control_period",
        run.dt,
        "the controller updates on ticks and holds its command in between",
    )?;
    if p > run.duration {
        return Err(src.error(
            v.span(),
            format!(
                "control_period = {p} s is longer than the run ({} s): expected a period ≤ duration",
                run.duration
            ),
        ));
    }
    Ok(p)
}

/// `pose` or `error` of `[study.*.initial]` (default: on the reference, error 0).
pub(super) fn initial_pose(
    src: &Source,
    raw: Option<&S<RawStudyInitial>>,
) -> Result<InitialPose, ScenarioError> {
    let Some(raw) = raw else {
        return Ok(InitialPose::Error(TrackingError::default()));
    };
    let i = raw.get_ref();
    match (&i.pose, &i.error) {
        (Some(_), Some(e)) => Err(src.error(
            e.span(),
            "[initial] has both `pose` and `error`: give one of them",
        )),
        (Some(p), None) => {
            let [x, y, h] = fixed_list::<3>(
                src,
                p,
                "pose",
                "the pose [x, y, heading] at t = 0 (m, m, rad)",
            )?;
            Ok(InitialPose::Pose(Pose::new(x, y, h)))
        }
        (None, Some(e)) => {
            let [x_e, y_e, heading_e] = fixed_list::<3>(
                src,
                e,
                "error",
                "the error coordinates (5.6) [x_e, y_e, ψ_e] at t = 0 (m, m, rad)",
            )?;
            Ok(InitialPose::Error(TrackingError {
                x_e,
                y_e,
                heading_e,
            }))
        }
        (None, None) => Ok(InitialPose::Error(TrackingError::default())),
    }
}

/// `[study.*.noise]`.
pub(super) fn noise(
    src: &Source,
    raw: Option<&S<RawNoise>>,
) -> Result<Option<PoseNoise>, ScenarioError> {
    let Some(raw) = raw else { return Ok(None) };
    let n = raw.get_ref();
    Ok(Some(PoseNoise {
        position_std_m: number(
            src,
            n.position.as_ref(),
            0.0,
            "position",
            Rule::NonNegative,
            "the standard deviation of the noise on x and y, in metres",
        )?,
        heading_std_rad: number(
            src,
            n.heading.as_ref(),
            0.0,
            "heading",
            Rule::NonNegative,
            "the standard deviation of the noise on the heading, in radians",
        )?,
    }))
}

/// A disturbance table must be used by some case, and a case that asks for one needs it.
pub(super) fn check_used(
    src: &Source,
    table: Option<Range<usize>>,
    users: &[(bool, Range<usize>)],
    key: &str,
    table_name: &str,
) -> Result<(), ScenarioError> {
    match (table, users.iter().find(|(used, _)| *used)) {
        (Some(span), None) => Err(src.error(
            span,
            format!("[{table_name}] is given but no case uses it: add {key} = true to the cases that should see it, or remove the table"),
        )),
        (None, Some((_, span))) => Err(src.error(
            span.clone(),
            format!("{key} = true needs the table [{table_name}]: add it, or drop {key} = true"),
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests;
