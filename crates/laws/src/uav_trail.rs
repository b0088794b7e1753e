//! `[consensus]` + `[uavs]`: a fixed-wing UAV of Sec. 5.2 on every information-only agent,
//! flown in trail along one reference path, the agents' ξᵢ being the formation clock.
//!
//! Three layers (docs/SCENARIOS.md): the information layer is the consensus of `[consensus]` —
//! with `p = 1` and a common input (3.7), normally `u = 1`, ξᵢ is agent i's copy of the
//! formation's time along the path, agreed with its neighbours; the tracking layer is the
//! saturation controller (5.34)/(5.35) following agent i's slot of the path, the reference at
//! time `ξᵢ + (N − i)·spacing` (UAV 1 leads, UAV N flies the path's start); the plant is (5.3)
//! or the autopilot model (5.1) (`control::uav::UavAgent`). The UAV's limits, gains, autopilot
//! constants and reference are the tables of `[study.uav]` ([`crate::study::uav::params`]),
//! checked by the same code; the reference must lie inside the envelope (5.5).
//!
//! Its run folder is the consensus block of the clocks (`crate::information`) with the `uavs`
//! block and its plots: the UAVs' paths over the reference seen from above (the view of
//! Fig. 5.3), their position errors and commands over time (Figs. 5.4/5.5) with the clocks'
//! disagreement, and each clock against time — all computed from the samples alone, so that a
//! launch and the reference are summarised the same way.

use std::collections::BTreeMap;

use control::law::Law;
use control::uav::{
    AutopilotState, TrackingError, TrailUav, UavAgent, UavParams, VelocityCommand, VelocityPlant,
};
use rules::{Resumed, Schedule};
use rundata::figure::{BLACK, Line, Marker, Panel, RED, Shape, color};
use rundata::{Figure, Sample};
use scenario::{At, Measures, NonNegative, Numbers, Positive, ScenarioError, Source};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use crate::consensus::{self, Consensus, Scheme};
use crate::information;
use crate::study::Reference;
use crate::study::path::InitialPose;
use crate::study::uav::{Autopilot, UavGains, UavLimits, UavPlant, UavTables};
use crate::{
    Body, Compared, LawError, LawReport, LawSpec, Processes, RunView, Scenario, Tables, Theory,
};

/// Path time between consecutive UAVs (s) when `spacing` is not given.
pub const DEFAULT_SPACING_SECS: f64 = 5.0;

/// The tables of a UAV trail: `[consensus]` and `[uavs]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct UavTrailLaw {
    /// Information-only agents of chapter 3: each holds ξᵢ and runs (3.1), (3.3) or (3.7).
    pub consensus: At<Consensus>,
    /// A fixed-wing UAV of Sec. 5.2 on every agent, flown in trail on the agent's consensus
    /// state ξᵢ as its clock.
    pub uavs: At<Box<Uavs>>,
}

/// `[uavs]`: the UAV layers of an information-only scenario (`[consensus]` with p = 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Uavs {
    /// The plant: "kinematic", (5.3), or "autopilot", the first-order holds of (5.1).
    #[serde(default)]
    pub plant: UavPlant,
    /// The path time in seconds between consecutive UAVs (UAV i flies the reference at
    /// ξᵢ + (N − i)·spacing).
    #[serde(default = "spacing")]
    pub spacing: NonNegative,
    /// The error coordinates (5.6) [x_e, y_e, ψ_e] of the UAV's pose at t = 0 with respect to
    /// its slot's reference pose (m, m, rad), one row per UAV. Default: zeros.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_errors: Option<At<Vec<At<Numbers<3>>>>>,
    /// The airspeed of every UAV at t = 0 in m/s (autopilot plant). Default: the reference's
    /// speed at t = 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_speed: Option<At<Positive>>,
    /// 𝒰₁ (5.4) and the margins of (5.5).
    #[serde(default)]
    pub limits: At<UavLimits>,
    /// The CLF constants of Theorem 5.2.2 and the gains of Lemma 5.2.3.
    #[serde(default)]
    pub controller: UavGains,
    /// The autopilot constants of (5.1).
    #[serde(default)]
    pub autopilot: Autopilot,
    /// The reference as waypoints = [[x, y], …] with speeds, or start = [x, y, heading] with
    /// pieces = [[v, ω, duration], …].
    pub reference: At<Reference>,
}

fn spacing() -> NonNegative {
    NonNegative::known(DEFAULT_SPACING_SECS)
}

impl Uavs {
    /// The UAV's tables.
    pub fn tables(&self) -> UavTables<'_> {
        UavTables {
            limits: &self.limits,
            controller: &self.controller,
            autopilot: &self.autopilot,
        }
    }

    /// Table 5.1 with the file's keys written over it.
    pub fn params(&self) -> UavParams {
        self.tables().params()
    }

    /// Path time between consecutive UAVs (s).
    pub fn spacing_secs(&self) -> f64 {
        self.spacing.get()
    }

    /// Per UAV, the error coordinates (5.6) of its pose at t = 0 with respect to its slot's
    /// reference pose at t = 0.
    pub fn initial_errors(&self) -> Vec<TrackingError> {
        self.initial_errors
            .iter()
            .flat_map(|rows| rows.iter())
            .map(|row| {
                let [x_e, y_e, heading_e] = row.get();
                TrackingError {
                    x_e,
                    y_e,
                    heading_e,
                }
            })
            .collect()
    }

    /// Airspeed of every UAV at t = 0 (m/s): the kinematic plant flies the command exactly.
    pub fn initial_speed(&self) -> f64 {
        self.initial_speed
            .as_ref()
            .map_or_else(|| self.reference.trajectory().sample(0.0).v, |v| v.get())
    }

    /// The path time of UAV `agent`'s (0-based) slot when its clock reads `clock`:
    /// `clock + (N − 1 − agent)·spacing`.
    pub fn slot_time(&self, agent: usize, clock: f64) -> f64 {
        let n = self.initial_errors.as_ref().map_or(0, |rows| rows.len());
        clock + (n.saturating_sub(1 + agent)) as f64 * self.spacing_secs()
    }

    /// The plant every UAV flies: (5.3), or the autopilots (5.1) from the initial airspeed.
    pub fn velocity_plant(&self) -> VelocityPlant {
        self.plant.model(&self.params(), self.initial_speed())
    }

    /// UAV `agent`'s (0-based) state at t = 0 when its clock reads `clock`: its initial error
    /// (5.6) with respect to its slot's reference pose, at the initial airspeed.
    pub fn initial_state(&self, agent: usize, clock: f64) -> AutopilotState {
        let reference = self
            .reference
            .trajectory()
            .sample(self.slot_time(agent, clock))
            .pose;
        let error = self
            .initial_errors()
            .get(agent)
            .copied()
            .unwrap_or_default();
        AutopilotState {
            pose: InitialPose::Error(error).pose(&reference),
            v: self.initial_speed(),
        }
    }

    /// The section checked for `n` agents, with its defaults filled in (the errors, the
    /// airspeed).
    fn resolve(&self, n: usize, src: &Source) -> Result<Self, ScenarioError> {
        let params = self.tables().check(src)?;
        let mut out = self.clone();
        out.reference = At::new(
            self.reference.span(),
            self.reference
                .resolve(self.reference.span(), &params.envelope(), src)?,
        );
        match &self.initial_errors {
            Some(rows) if rows.len() != n => {
                return Err(src.error(
                    rows.span(),
                    format!(
                        "initial_errors has {} row(s) but the topology has {n} agents: give one [x_e, y_e, ψ_e] per UAV",
                        rows.len()
                    ),
                ));
            }
            Some(_) => {}
            None => {
                out.initial_errors =
                    Some(At::unwritten(vec![At::unwritten(Numbers::of([0.0; 3])); n]));
            }
        }
        match (self.plant, &self.initial_speed) {
            (UavPlant::Kinematic, Some(s)) => {
                return Err(src.error(
                    s.span(),
                    "`initial_speed` is the autopilot plant's airspeed at t = 0; the kinematic plant (5.3) flies v^c exactly — remove it or set plant = \"autopilot\"",
                ));
            }
            (UavPlant::Autopilot, None) => {
                let v = out.reference.trajectory().sample(0.0).v;
                out.initial_speed = Some(At::unwritten(Positive::known(v)));
            }
            _ => {}
        }
        Ok(out)
    }
}

/// The information layer must be a clock: the continuous scheme (3.7) on a scalar ξᵢ with a
/// common input.
fn check_clock(c: &At<Consensus>, src: &Source) -> Result<(), ScenarioError> {
    let written = |span: std::ops::Range<usize>| Some(span).filter(|s| *s != (0..0));
    if c.scheme() == Scheme::Discrete {
        return Err(src.error(
            written(c.scheme.span()).unwrap_or(c.span()),
            "scheme = \"discrete\" has no input, but the UAVs fly on ξᵢ as their formation clock, advanced by the common input of (3.7): use scheme = \"continuous\" with input = [\"1\"]",
        ));
    }
    let p = c.components();
    if p != 1 {
        return Err(src.error(
            written(c.initial.span()).unwrap_or(c.span()),
            format!("initial has {p} components per agent, but the UAVs fly on ξᵢ as their formation clock: give one component per agent, e.g. initial = [[0.0], [0.0], …] (p = 1, the path time in seconds)"),
        ));
    }
    if !c.has_input() {
        return Err(src.error(
            c.span(),
            "[consensus] has no `input`, but the UAVs fly on ξᵢ as their formation clock and the clock must advance: add input = [\"1\"] (the common input u = 1 of (3.7): one second of path time per second)",
        ));
    }
    Ok(())
}

impl Tables for UavTrailLaw {
    const TABLES: &'static [&'static str] = &["consensus", "uavs"];

    fn orphan(table: &str, others: &[&str]) -> String {
        let other = if others.contains(&"vehicle") {
            " (this one has [vehicle], whose spacecraft fly their own formation)"
        } else if others.contains(&"study") {
            " (this one has [study], a single-process example)"
        } else {
            ""
        };
        format!(
            "[{table}] flies a UAV on every information-only agent, on the agent's consensus state ξᵢ as its clock, so it needs [consensus]{other}: add [consensus] with initial = [[0.0], …] (one entry per agent) and input = [\"1\"], or remove [{table}]"
        )
    }

    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let consensus = At::new(
            self.consensus.span(),
            self.consensus.resolve(scenario, src)?,
        );
        check_clock(&consensus, src)?;
        let uavs = self.uavs.resolve(scenario.topology.agents(), src)?;
        Ok(Self {
            consensus,
            uavs: At::new(self.uavs.span(), Box::new(uavs)),
        })
    }
}

impl LawSpec for UavTrailLaw {
    fn name(&self) -> &'static str {
        "UAVs in trail on a consensus clock (Sec. 5.2, (3.7))"
    }

    fn agents_hint(&self) -> Option<usize> {
        Some(self.consensus.initial.len())
    }

    fn measures(&self) -> Measures {
        Measures::Information
    }

    fn processes(&self) -> Processes {
        Processes::Agents {
            state_len: self.consensus.components(),
        }
    }

    fn build(
        &self,
        scenario: &Scenario,
        _: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError> {
        let trail: &Uavs = &self.uavs;
        let clock = self
            .consensus
            .agent(agent, resumed, scenario.uniform_delay_ticks())
            .map_err(|_| LawError::Resume("ξ must be the agent's clock, one number".into()))?;
        let time = clock.state().first().copied().unwrap_or(0.0);
        let state = match resumed {
            None => trail.initial_state(agent.index(), time),
            Some(r) => r
                .vehicle_state
                .and_then(TrailUav::state_from_slice)
                .ok_or_else(|| {
                    LawError::Resume(
                        "the UAV's 4-number state [x, y, ψ, v], finite, is needed".into(),
                    )
                })?,
        };
        let uav = TrailUav::new(&trail.params(), trail.velocity_plant(), state);
        Ok(Box::new(UavAgent::new(
            clock,
            uav,
            trail.reference.trajectory().clone(),
            trail.slot_time(agent.index(), 0.0),
            scenario.run.dt(),
        )))
    }

    fn columns(&self, _: &Scenario) -> Vec<String> {
        [
            "clock",
            "x",
            "y",
            "psi",
            "v",
            "x_r",
            "y_r",
            "psi_r",
            "v_r",
            "v_c",
            "omega_c",
            "tracking_error",
            "goal_error",
            "sync_error",
        ]
        .map(String::from)
        .to_vec()
    }

    fn body(&self) -> Option<Body> {
        Some(Body::Planar)
    }

    fn compared(&self) -> Compared {
        // UAV state [x, y, ψ, v].
        Compared::Position(2)
    }

    fn report(&self, run: &RunView<'_>) -> LawReport {
        let mut report = LawReport::default();
        let predictions = consensus::predictions(run.scenario, &self.consensus);
        information::report(run, &predictions, &mut report);
        let trail: &Uavs = &self.uavs;
        report.block("uavs", &summary(run.scenario, trail, run.samples));
        report
            .figures
            .extend(figures(run.scenario, trail, run.samples));
        report
    }

    fn theory<'a>(&'a self, scenario: &'a Scenario) -> Theory<'a> {
        consensus::theory(scenario, &self.consensus)
    }
}

/// The `uavs` block of the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UavsSummary {
    /// Path time between consecutive UAVs (s).
    pub spacing_secs: f64,
    /// Largest `max_i ξᵢ − min_i ξᵢ` over the agents recorded at any tick (s of clock).
    pub max_clock_disagreement_s: f64,
    /// The same at the last recorded tick.
    pub final_clock_disagreement_s: f64,
    /// Largest `‖p_r − p‖` of any UAV over the second half of the run (m).
    pub max_position_error_second_half_m: f64,
    /// Recorded commands outside 𝒰₁ (5.4), all UAVs (the controller keeps them inside).
    pub commands_outside_u1: usize,
    /// Each UAV.
    pub vehicles: Vec<UavSummary>,
}

/// One UAV over the run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct UavSummary {
    /// The agent.
    pub agent: AgentId,
    /// Largest `‖p_r − p‖` (m).
    pub max_position_error_m: f64,
    /// Largest `‖p_r − p‖` over the second half of the run (m).
    pub max_position_error_second_half_m: f64,
    /// `‖p_r − p‖` at its last sample (m).
    pub final_position_error_m: f64,
    /// Smallest and largest `v^c` (m/s).
    pub speed_command_range: [f64; 2],
    /// Largest `|ω^c|` (rad/s).
    pub max_turn_rate_command: f64,
}

/// One UAV record read back from a sample.
struct Point {
    t: f64,
    clock: f64,
    state: [f64; 4],
    reference: [f64; 4],
    command: [f64; 2],
    error: f64,
    sync: f64,
}

fn point(s: &Sample) -> Option<Point> {
    let v = s.vehicle.as_ref()?;
    let arr4 = |x: &[f64]| -> Option<[f64; 4]> { x.try_into().ok() };
    Some(Point {
        t: s.time,
        clock: *s.xi.first()?,
        state: arr4(&v.state)?,
        reference: arr4(&v.desired)?,
        command: v.controls.as_slice().try_into().ok()?,
        error: v.tracking_error,
        sync: v.sync_error,
    })
}

/// Each agent's points in time order.
fn per_agent(samples: &[Sample], n: usize) -> Vec<Vec<Point>> {
    let mut out: Vec<Vec<(u64, Point)>> = (0..n).map(|_| Vec::new()).collect();
    for s in samples {
        if let (Some(list), Some(p)) = (out.get_mut(s.agent.index()), point(s)) {
            list.push((s.tick, p));
        }
    }
    out.into_iter()
        .map(|mut l| {
            l.sort_by_key(|(tick, _)| *tick);
            l.into_iter().map(|(_, p)| p).collect()
        })
        .collect()
}

/// The `uavs` block of a run.
pub fn summary(scenario: &Scenario, trail: &Uavs, samples: &[Sample]) -> UavsSummary {
    let n = scenario.topology.agents();
    let half = scenario.run.duration() / 2.0;
    let agents = per_agent(samples, n);
    let limits = trail.params().limits;
    let max = |xs: &mut dyn Iterator<Item = f64>| xs.fold(0.0, f64::max);
    let vehicles: Vec<UavSummary> = agents
        .iter()
        .enumerate()
        .map(|(i, points)| UavSummary {
            agent: AgentId::from_index(i),
            max_position_error_m: max(&mut points.iter().map(|p| p.error)),
            max_position_error_second_half_m: max(&mut points
                .iter()
                .filter(|p| p.t >= half)
                .map(|p| p.error)),
            final_position_error_m: points.last().map_or(0.0, |p| p.error),
            speed_command_range: [
                points
                    .iter()
                    .map(|p| p.command[0])
                    .fold(f64::INFINITY, f64::min),
                max(&mut points.iter().map(|p| p.command[0])),
            ],
            max_turn_rate_command: max(&mut points.iter().map(|p| p.command[1].abs())),
        })
        .collect();
    let outside = agents
        .iter()
        .flatten()
        .filter(|p| {
            !limits.contains(VelocityCommand {
                v: p.command[0],
                omega: p.command[1],
            })
        })
        .count();
    // Clock disagreement per recorded tick, over the agents recorded at that tick.
    let mut by_tick: BTreeMap<u64, (f64, f64)> = BTreeMap::new();
    for s in samples.iter().filter(|s| s.vehicle.is_some()) {
        if let Some(&c) = s.xi.first() {
            let e = by_tick.entry(s.tick).or_insert((c, c));
            *e = (e.0.min(c), e.1.max(c));
        }
    }
    let spread: Vec<f64> = by_tick.values().map(|(lo, hi)| hi - lo).collect();
    UavsSummary {
        spacing_secs: trail.spacing_secs(),
        max_clock_disagreement_s: max(&mut spread.iter().copied()),
        final_clock_disagreement_s: spread.last().copied().unwrap_or(0.0),
        max_position_error_second_half_m: max(&mut vehicles
            .iter()
            .map(|v| v.max_position_error_second_half_m)),
        commands_outside_u1: outside,
        vehicles,
    }
}

/// `trajectories.png`, `tracking.png` and `clocks.png`.
fn figures(scenario: &Scenario, trail: &Uavs, samples: &[Sample]) -> Vec<Figure> {
    let agents = per_agent(samples, scenario.topology.agents());
    // The reference path over the whole span the slots cover.
    let trajectory = trail.reference.trajectory();
    let span = trail.slot_time(0, scenario.run.duration());
    let steps = 2000;
    let path: Vec<(f64, f64)> = (0..=steps)
        .map(|k| {
            let p = trajectory.sample(span * k as f64 / steps as f64).pose;
            (p.x, p.y)
        })
        .collect();
    let mut lines = vec![Line::solid("reference", BLACK, path)];
    let mut markers: Vec<Marker> = trail
        .reference
        .threats()
        .iter()
        .map(|t| Marker {
            at: (t[0], t[1]),
            shape: Shape::Diamond,
            color: RED,
        })
        .collect();
    for (i, points) in agents.iter().enumerate() {
        let c = color(i);
        lines.push(Line::solid(
            format!("UAV {}", AgentId::from_index(i)),
            c,
            points.iter().map(|p| (p.state[0], p.state[1])).collect(),
        ));
        for (p, shape) in [
            (points.first(), Shape::Circle),
            (points.last(), Shape::Square),
        ] {
            if let Some(p) = p {
                markers.push(Marker {
                    at: (p.state[0], p.state[1]),
                    shape,
                    color: c,
                });
            }
        }
        if let Some(p) = points.last() {
            markers.push(Marker {
                at: (p.reference[0], p.reference[1]),
                shape: Shape::Plus,
                color: c,
            });
        }
    }
    let paths = Figure::Plane {
        file: "trajectories.png".into(),
        title: format!(
            "{}: UAV paths in trail (start ○, end □, slot at the end +)",
            scenario.name
        ),
        axes: ("x (m)".into(), "y (m)".into()),
        lines,
        markers,
    };
    let series = |f: fn(&Point) -> f64| -> Vec<Line> {
        agents
            .iter()
            .enumerate()
            .map(|(i, points)| {
                Line::solid(
                    format!("UAV {}", AgentId::from_index(i)),
                    color(i),
                    points.iter().map(|p| (p.t, f(p))).collect(),
                )
            })
            .collect()
    };
    let limits = trail.params().limits;
    let tracking = Figure::TimePanels {
        file: "tracking.png".into(),
        title: format!(
            "{}: position errors, commands (inside U1) and clock agreement",
            scenario.name
        ),
        panels: vec![
            Panel {
                y_label: "‖p_r − p‖ (m)".into(),
                lines: series(|p| p.error),
                ..Panel::default()
            },
            Panel {
                y_label: "v^c (m/s)".into(),
                lines: series(|p| p.command[0]),
                limits: vec![
                    (limits.v_min, "v_min, v_max".into()),
                    (limits.v_max, String::new()),
                ],
                ..Panel::default()
            },
            Panel {
                y_label: "ω^c (rad/s)".into(),
                lines: series(|p| p.command[1]),
                limits: vec![
                    (limits.omega_max, "±ω_max".into()),
                    (-limits.omega_max, String::new()),
                ],
                ..Panel::default()
            },
            Panel {
                y_label: "clock sync error (s)".into(),
                lines: series(|p| p.sync),
                ..Panel::default()
            },
        ],
    };
    let clocks = Figure::TimePanels {
        file: "clocks.png".into(),
        title: format!("{}: each UAV's clock ξᵢ(t) − t", scenario.name),
        panels: vec![Panel {
            y_label: "ξᵢ − t (s)".into(),
            lines: series(|p| p.clock - p.t),
            ..Panel::default()
        }],
    };
    vec![paths, tracking, clocks]
}
