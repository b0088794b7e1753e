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
use crate::raw::{Positive, RawNoise, RawScenario, RawStudy, RawStudyInitial, Rows, S};
use crate::study_model::{InitialPose, Study, StudyKind};
use crate::value::Given;

/// The number of vehicles the study implies (for the scenario's agent count).
pub(crate) fn agents_hint(raw: &S<RawStudy>) -> Option<usize> {
    let s = raw.get_ref();
    Some(match (&s.satisficing, &s.uav, &s.robot) {
        (Some(_), _, _) => 2,
        (None, Some(u), _) => uav::case_count(u.get_ref()),
        (None, None, Some(r)) => robot::case_count(r.get_ref()),
        // No example: `resolve` says so; one agent lets the sections before it resolve.
        (None, None, None) => 1,
    })
}

/// Resolves `[study]`; `scenario` is the whole file, for the sections a study must not have.
pub(crate) fn resolve(
    raw: &S<RawStudy>,
    scenario: &RawScenario,
    run: &Run,
    src: &Source,
) -> Result<Study, ScenarioError> {
    reject_network_sections(scenario, src)?;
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
        if t.get_ref().noise.is_some() {
            // One overhead camera sees both robots: the noisy spiral runs in one process.
            one_process_clock(scenario, run, src)?;
        }
        StudyKind::Satisficing(satisficing::resolve(t, src)?)
    } else if let Some(t) = &s.uav {
        one_process_clock(scenario, run, src)?;
        StudyKind::Uav(uav::resolve(t, run, src)?)
    } else if let Some(t) = &s.robot {
        one_process_clock(scenario, run, src)?;
        StudyKind::Robot(robot::resolve(t, run, src)?)
    } else {
        return Err(src.error(
            raw.span(),
            "[study] names no example: add [study.satisficing] (Sec. 4.3.3), [study.uav] (Sec. 5.2.4) or [study.robot] (Sec. 5.3)",
        ));
    };
    let expect_claims = s.expect_claims.as_ref().is_none_or(|v| *v.get_ref());
    let mut not_held: Vec<String> = Vec::new();
    if let Some(list) = &s.not_held {
        if !expect_claims {
            return Err(src.error(
                list.span(),
                "`not_held` states which claims the run does not bear out, which only means something when they are checks: remove it, or set expect_claims = true",
            ));
        }
        for id in list.get_ref() {
            if not_held.contains(id.get_ref()) {
                return Err(src.error(
                    id.span(),
                    format!(
                        "claim {:?} is listed twice in not_held: list it once",
                        id.get_ref()
                    ),
                ));
            }
            not_held.push(id.get_ref().clone());
        }
    }
    Ok(Study {
        expect_claims,
        not_held,
        kind,
    })
}

/// A study runs the dissertation's example in one process (`flotilla simulate`): the sections
/// about graphs, links, per-agent timing, faults and consensus checks have nothing to act on.
fn reject_network_sections(raw: &RawScenario, src: &Source) -> Result<(), ScenarioError> {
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
    Ok(())
}

/// The UAV and robot studies, and the spiral with vision noise, run in one process, in
/// `flotilla simulate`, on logical ticks; only the noiseless satisficing study is launched (one
/// process per robot) and may run on the wall clock.
fn one_process_clock(raw: &RawScenario, run: &Run, src: &Source) -> Result<(), ScenarioError> {
    if run.mode == Mode::Wall {
        let span = raw
            .run
            .as_ref()
            .and_then(|r| r.get_ref().mode.as_ref().map(|m| m.span()))
            .unwrap_or(0..0);
        return Err(src.error(
            span,
            "mode = \"wall\" applies to the satisficing study without [study.satisficing.noise] only, which `flotilla launch` runs as one process per robot; the UAV and robot studies, and the spiral seen by one noisy overhead camera, run in `flotilla simulate` on logical ticks: use mode = \"stepped\" (the default)",
        ));
    }
    Ok(())
}

/// A list of at least `min` points `[x, y]`.
pub(super) fn points(
    src: &Source,
    v: &Rows<2>,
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
    Ok(rows.iter().map(|row| row.get_ref().get()).collect())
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

/// A control period: a whole number of ticks, at most the run.
pub(super) fn control_period(
    src: &Source,
    v: Option<&S<Positive>>,
    run: &Run,
) -> Result<f64, ScenarioError> {
    let Some(v) = v else { return Ok(run.dt) };
    let p = v.get_ref().get();
    let why = "the controller updates on ticks and holds its command in between";
    check::whole_ticks(src, v.span(), p, run.dt, why)?;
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
            let [x, y, h] = p.get_ref().get();
            Ok(InitialPose::Pose(Pose::new(x, y, h)))
        }
        (None, Some(e)) => {
            let [x_e, y_e, heading_e] = e.get_ref().get();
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
pub(super) fn noise(raw: Option<&S<RawNoise>>) -> Option<PoseNoise> {
    let n = raw?.get_ref();
    Some(PoseNoise {
        position_std_m: n.position.value_or(0.0),
        heading_std_rad: n.heading.value_or(0.0),
    })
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
