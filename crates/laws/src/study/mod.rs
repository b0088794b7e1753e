//! `[study]`: the dissertation's worked examples, each run as a whole by `flotilla simulate`
//! (`LawSpec::simulate_alone`) and reported with the text's own numbers, its claims about the
//! figures checked on the run, and the figures themselves:
//!
//! | study | dissertation | what runs | module |
//! |---|---|---|---|
//! | `[study.satisficing]` | Sec. 4.3.3, Figs. 4.10–4.14, 4.16 | two unicycles in a spiral formation, satisficing controls (4.31) and the parameter law (4.30) | [`satisficing`] |
//! | `[study.uav]` | Sec. 5.2.4, Table 5.1, Figs. 5.3–5.7 | one UAV per case on a common reference: the saturation controller (5.34)/(5.35) and a baseline, over seeded sweeps | [`uav`] |
//! | `[study.robot]` | Sec. 5.3, Table 5.2, Figs. 5.12–5.21 | one robot per case: velocity laws (5.56)–(5.59), the PID wheel loop, nonsmooth backstepping (5.61)/(5.62) | [`robot`] |
//!
//! Each case (or robot) is one agent of the run, 0-based here, 1-based in files. The spiral
//! without overhead-vision noise also runs as one process per robot (`flotilla launch`); its
//! run folder is the study rebuilt from the robots' telemetry ([`satisficing::rebuild`]).
//! The other studies run in one process only.
//!
//! A study runs the example on its own: a `[study]` scenario has no graph, links, per-agent
//! timing, faults or `[expect]` (its claims are its checks, `expect_claims`).

pub mod path;
pub mod robot;
pub mod satisficing;
pub mod tracking;
pub mod uav;

#[cfg(test)]
mod tests;

pub use path::{Initial, InitialPose, Noise, Reference};

use std::ops::Range;

use control::law::Law;
use control::links::LinkModel;
use rules::{Resumed, Schedule};
use rundata::{Check, Claim, Event, EventKind, Observer, Sample};
use scenario::{At, Expect, GraphKind, Heal, Measures, Mode, ScenarioError, Source, Topology};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use crate::{
    Body, Compared, LawError, LawReport, LawSpec, Processes, Rebuilt, RunView, Scenario, Tables,
    Theory,
};

use robot::RobotStudy;
use satisficing::SatisficingStudy;
use uav::UavStudy;

/// The tables of a study scenario: `[study]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StudyLaw {
    /// One of the dissertation's worked examples, run in one process by `flotilla simulate`.
    pub study: At<Study>,
}

/// `[study]`: exactly one example table, and whether its claims are checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Whether the claims the study checks (the dissertation's statements about its figures)
    /// count as `[expect]` checks, so that a failed claim makes `flotilla simulate` exit 1.
    #[serde(default = "yes")]
    pub expect_claims: bool,
    /// The ids of the study's claims the run does not bear out: with expect_claims, each then
    /// checks that it is not held, and every other claim that it holds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_held: Option<At<Vec<At<String>>>>,
    /// The two-robot spiral formation of Sec. 4.3.3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub satisficing: Option<At<Box<SatisficingStudy>>>,
    /// UAV tracking with velocity and heading-rate constraints, Sec. 5.2.4.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uav: Option<At<Box<UavStudy>>>,
    /// Saturated tracking control of a mobile robot, Sec. 5.3.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<At<Box<RobotStudy>>>,
}

fn yes() -> bool {
    true
}

/// The example a study runs, with its section.
#[derive(Debug, Clone, Copy)]
pub enum Example<'a> {
    /// `[study.satisficing]`.
    Satisficing(&'a SatisficingStudy),
    /// `[study.uav]`.
    Uav(&'a UavStudy),
    /// `[study.robot]`.
    Robot(&'a RobotStudy),
}

impl Study {
    /// The example (the first given; a resolved study has exactly one).
    pub fn example(&self) -> Option<Example<'_>> {
        if let Some(s) = &self.satisficing {
            Some(Example::Satisficing(s))
        } else if let Some(u) = &self.uav {
            Some(Example::Uav(u))
        } else {
            self.robot.as_ref().map(|r| Example::Robot(r))
        }
    }

    /// The study's name as summaries write it.
    pub fn name(&self) -> &'static str {
        match self.example() {
            Some(Example::Satisficing(_)) => satisficing::KIND,
            Some(Example::Uav(_)) => uav::KIND,
            Some(Example::Robot(_)) => robot::KIND,
            None => "study",
        }
    }

    /// Number of simulated vehicles: the two robots of the spiral, or one per case.
    pub fn vehicles(&self) -> usize {
        match self.example() {
            Some(Example::Satisficing(_)) => control::unicycle::SpiralFormation::ROBOTS,
            Some(Example::Uav(u)) => u.case_count(),
            Some(Example::Robot(r)) => r.case_count(),
            // No example: `resolve` says so; one agent lets the sections before it resolve.
            None => 1,
        }
    }

    /// The verdict the file states for the study's claim `id`: none without `expect_claims`.
    ///
    /// ```
    /// # let text = "name = \"r\"\n[run]\nduration = 1.0\n[study]\nnot_held = [\"a\"]\n[study.satisficing]\n";
    /// let s = laws::Scenario::from_toml_str(text, "r.toml").unwrap();
    /// let laws::AnyLaw::Study(law) = &s.law else { panic!("a study") };
    /// assert_eq!((law.study.expected("a"), law.study.expected("b")), (Some(false), Some(true)));
    /// ```
    pub fn expected(&self, id: &str) -> Option<bool> {
        self.expect_claims
            .then(|| !self.not_held_ids().any(|n| n == id))
    }

    fn not_held_ids(&self) -> impl Iterator<Item = &str> {
        self.not_held
            .iter()
            .flat_map(|l| l.iter().map(|s| s.as_str()))
    }

    /// The spiral, when it runs as one process per robot (without vision noise): what a
    /// launch rebuilds its run folder from ([`satisficing::launched_run`]).
    pub fn launched_spiral(&self) -> Option<&SatisficingStudy> {
        match self.example() {
            Some(Example::Satisficing(s)) if s.noise.is_none() => Some(s),
            _ => None,
        }
    }

    /// Whether the example runs as one process per vehicle (the spiral without vision noise).
    fn launched(&self) -> bool {
        self.launched_spiral().is_some()
    }

    /// Why the study cannot run as agent processes.
    fn one_process(&self) -> String {
        let study = match self.example() {
            Some(Example::Satisficing(_)) => "satisficing-spiral with [study.satisficing.noise]",
            _ => self.name(),
        };
        format!(
            "a [study] ({study}) runs in one process, not as agent processes (of the studies, only [study.satisficing] without overhead-vision noise does)"
        )
    }

    /// The study's claims into `report`: each with the verdict the file expects, and — with
    /// `expect_claims` — each a `claim:<id>` check, plus a failed check for an id of
    /// `not_held` the study does not have.
    pub(crate) fn claims_into(&self, claims: &[Claim], report: &mut LawReport) {
        let claims: Vec<Claim> = claims
            .iter()
            .map(|c| c.clone().expecting(self.expected(&c.id)))
            .collect();
        if self.expect_claims {
            for c in &claims {
                report.checks.push(Check {
                    name: format!("claim:{}", c.id),
                    limit: c.limit.unwrap_or(f64::NAN),
                    value: c.value,
                    passed: c.as_expected(),
                });
            }
            for id in self.not_held_ids() {
                if !claims.iter().any(|c| c.id == id) {
                    report.checks.push(Check {
                        name: format!(
                            "claim:{id} (listed in not_held, but the study has no such claim)"
                        ),
                        limit: f64::NAN,
                        value: None,
                        passed: false,
                    });
                }
            }
        }
        report.claims.extend(claims);
    }

    /// The section checked: the sections a study has no use for refused, exactly one
    /// example, `not_held` only with `expect_claims` and each id once; the example resolved.
    fn resolve(
        &self,
        span: Range<usize>,
        scenario: &Scenario,
        src: &Source,
    ) -> Result<Self, ScenarioError> {
        reject_network_sections(scenario, span.clone(), self.vehicles(), src)?;
        let given: Vec<Range<usize>> = [
            self.satisficing.as_ref().map(At::span),
            self.uav.as_ref().map(At::span),
            self.robot.as_ref().map(At::span),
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
        let mut out = self.clone();
        if let Some(t) = &self.satisficing {
            if t.noise.is_some() {
                // One overhead camera sees both robots: the noisy spiral runs in one process.
                one_process_clock(scenario, t.noise.as_ref().map_or(0..0, At::span), src)?;
            }
            out.satisficing = Some(At::new(t.span(), Box::new(t.resolve(src)?)));
        } else if let Some(t) = &self.uav {
            one_process_clock(scenario, t.span(), src)?;
            out.uav = Some(At::new(t.span(), Box::new(t.resolve(&scenario.run, src)?)));
        } else if let Some(t) = &self.robot {
            one_process_clock(scenario, t.span(), src)?;
            out.robot = Some(At::new(t.span(), Box::new(t.resolve(&scenario.run, src)?)));
        } else {
            return Err(src.error(
                span,
                "[study] names no example: add [study.satisficing] (Sec. 4.3.3), [study.uav] (Sec. 5.2.4) or [study.robot] (Sec. 5.3)",
            ));
        }
        if let Some(list) = &self.not_held {
            if !self.expect_claims {
                return Err(src.error(
                    list.span(),
                    "`not_held` states which claims the run does not bear out, which only means something when they are checks: remove it, or set expect_claims = true",
                ));
            }
            for (k, id) in list.iter().enumerate() {
                if list[..k].iter().any(|seen| **seen == **id) {
                    return Err(src.error(
                        id.span(),
                        format!(
                            "claim {:?} is listed twice in not_held: list it once",
                            &**id
                        ),
                    ));
                }
            }
        }
        Ok(out)
    }
}

/// A study runs the dissertation's example in one process: the sections about graphs, links,
/// per-agent timing, faults and consensus checks have nothing to act on. A resolved scenario
/// writes the defaults of those sections back, so what is refused is anything else: a graph
/// other than the default ring on the study's vehicles, impaired links, timing other than
/// one update per tick, faults and `[expect]` keys. The error points at the first key given,
/// else at `[study]`.
fn reject_network_sections(
    s: &Scenario,
    study: Range<usize>,
    vehicles: usize,
    src: &Source,
) -> Result<(), ScenarioError> {
    let refuse = |section: &str, span: Option<Range<usize>>| {
        Err(src.error(
            span.filter(|s| *s != (0..0)).unwrap_or(study.clone()),
            format!(
                "{section} does not apply to a [study]: a study runs the dissertation's example in one process, without a graph, links, per-agent timing or faults; remove {section}"
            ),
        ))
    };
    if let Some(span) = topology_given(&s.topology, vehicles) {
        return refuse("[topology]", span);
    }
    let links = &s.links;
    if links.default_model() != &LinkModel::PERFECT || !links.overrides.is_empty() {
        let span = links
            .overrides
            .first()
            .map(At::span)
            .or(Some(links.delay.span()));
        return refuse("[links]", span);
    }
    let t = &s.timing;
    let dt = s.run.dt();
    if t.periods_secs().iter().any(|&p| p != dt) || t.start_offsets_secs().iter().any(|&o| o != 0.0)
    {
        let span = t
            .periods
            .as_ref()
            .map(At::span)
            .into_iter()
            .chain(t.start_offsets.as_ref().map(At::span))
            .find(|s| *s != (0..0));
        return refuse("[timing]", span);
    }
    if let Some(f) = s.faults.first() {
        return refuse("[[fault]]", Some(f.span()));
    }
    if s.expect != Expect::default() {
        return Err(src.error(
            expect_span(&s.expect).unwrap_or(study),
            "[expect] checks consensus and faults, which a [study] does not have; the study checks the dissertation's claims itself — set `expect_claims = true` in [study] (the default) to make them checks",
        ));
    }
    Ok(())
}

/// Where a topology other than the default ring on `vehicles` agents is written (`Some(None)`
/// when it differs but no key says where), or `None` for the default.
fn topology_given(t: &Topology, vehicles: usize) -> Option<Option<Range<usize>>> {
    let spans = [
        t.agents.as_ref().map(At::span),
        t.adjacency.as_ref().map(At::span),
        t.kind.as_ref().map(At::span),
        t.weight.as_ref().map(At::span),
        t.bidirectional.as_ref().map(At::span),
        t.edges.as_ref().map(At::span),
        t.graphs.as_ref().map(At::span),
        t.switching.as_ref().map(At::span),
    ];
    let default = t.agents() == vehicles
        && t.kind.as_deref() == Some(&GraphKind::BidirectionalRing)
        && t.adjacency.is_none()
        && t.weight.is_none()
        && t.bidirectional.is_none()
        && t.edges.is_none()
        && t.graphs.is_none()
        && t.switching.is_none()
        && t.heal == Heal::default();
    (!default).then(|| {
        spans
            .into_iter()
            .flatten()
            .filter(|s| *s != (0..0))
            .min_by_key(|s| s.start)
    })
}

/// Where the first `[expect]` key is written.
fn expect_span(e: &Expect) -> Option<Range<usize>> {
    [
        e.consensus_within.as_ref().map(At::span),
        e.equilibrium_within.as_ref().map(At::span),
        e.disagreement_above.as_ref().map(At::span),
        e.agents_alive.as_ref().map(At::span),
        e.detection_within.as_ref().map(At::span),
        e.reference_within.as_ref().map(At::span),
        e.patterns_completed.as_ref().map(At::span),
        e.coordination_within.as_ref().map(At::span),
        e.tracking_within.as_ref().map(At::span),
    ]
    .into_iter()
    .flatten()
    .filter(|s| *s != (0..0))
    .min_by_key(|s| s.start)
}

/// The UAV and robot studies, and the spiral with vision noise, run in one process, in
/// `flotilla simulate`, on logical ticks; only the noiseless satisficing study is launched (one
/// process per robot) and may run on the wall clock. The error points at `span`, the table
/// that makes the study a one-process one (`[run] mode` carries no place of its own).
fn one_process_clock(s: &Scenario, span: Range<usize>, src: &Source) -> Result<(), ScenarioError> {
    if s.run.mode == Mode::Wall {
        return Err(src.error(
            span,
            "mode = \"wall\" applies to the satisficing study without [study.satisficing.noise] only, which `flotilla launch` runs as one process per robot; the UAV and robot studies, and the spiral seen by one noisy overhead camera, run in `flotilla simulate` on logical ticks: use mode = \"stepped\" (the default)",
        ));
    }
    Ok(())
}

/// A number the text states, and this run's value of it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TextNumber {
    /// What it is.
    pub quantity: String,
    /// As the text states it.
    pub text: String,
    /// This run's value (null where it does not apply).
    pub run: Option<f64>,
}

impl TextNumber {
    pub(crate) fn new(quantity: &str, text: &str, run: Option<f64>) -> Self {
        Self {
            quantity: quantity.to_string(),
            text: text.to_string(),
            run,
        }
    }
}

/// Which plot draws which figure of the dissertation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FigureNote {
    /// The figure's number, e.g. `"4.11"`.
    pub figure: String,
    /// The plot, relative to the run folder.
    pub file: String,
    /// What it shows.
    pub shows: String,
}

impl FigureNote {
    pub(crate) fn new(figure: &str, file: &str, shows: &str) -> Self {
        Self {
            figure: figure.to_string(),
            file: format!("plots/{file}"),
            shows: shows.to_string(),
        }
    }
}

/// Passes a study's samples to the observer, keeping the rows of the telemetry rule
/// ([`Schedule::records_at`]) and each vehicle's last update, and reports progress; starts and
/// ends the run's timeline.
pub(crate) struct Recorder<'a> {
    observer: &'a mut dyn Observer,
    schedule: Schedule,
    last: (f64, u64),
}

impl<'a> Recorder<'a> {
    /// Starts the timeline of a run of `vehicles` vehicles.
    fn start(scenario: &Scenario, vehicles: usize, observer: &'a mut dyn Observer) -> Self {
        observer.event(&Event {
            time: 0.0,
            tick: 0,
            kind: EventKind::Start { agents: vehicles },
        });
        Self {
            observer,
            schedule: Schedule::of(scenario),
            last: (0.0, 0),
        }
    }

    /// Ends the timeline at the last sample's time and tick.
    fn end(self) {
        let (time, tick) = self.last;
        self.observer.event(&Event {
            time,
            tick,
            kind: EventKind::End,
        });
    }

    /// An event at `time`, `tick`.
    pub(crate) fn event(&mut self, time: f64, tick: u64, kind: EventKind) {
        self.observer.event(&Event { time, tick, kind });
    }

    /// An update of one vehicle at tick `tick` (`last` for its final update); the sample is
    /// built only when it is kept.
    pub(crate) fn sample(&mut self, tick: u64, last: bool, build: impl FnOnce() -> Sample) {
        if self.schedule.records_at(tick, 0) || last {
            let sample = build();
            self.last = (self.last.0.max(sample.time), self.last.1.max(sample.tick));
            self.observer.sample(&sample);
        }
    }

    /// Progress of the main run, at tick `tick`.
    pub(crate) fn progress(&mut self, tick: u64) {
        self.observer.progress(tick, self.schedule.ticks());
    }
}

/// Runs `f` between the start and the end of a study's timeline.
pub(crate) fn run_alone<T>(
    scenario: &Scenario,
    vehicles: usize,
    observer: &mut dyn Observer,
    f: impl FnOnce(&mut Recorder<'_>) -> T,
) -> T {
    let mut recorder = Recorder::start(scenario, vehicles, observer);
    let out = f(&mut recorder);
    recorder.end();
    out
}

/// An observer that keeps nothing (a study's report recomputed from its own run).
struct Discard;

impl Observer for Discard {
    fn sample(&mut self, _: &Sample) {}
    fn event(&mut self, _: &Event) {}
}

impl StudyLaw {
    fn simulate(
        &self,
        scenario: &Scenario,
        observer: &mut dyn Observer,
    ) -> Result<LawReport, LawError> {
        let study = &*self.study;
        match study.example() {
            Some(Example::Satisficing(s)) => {
                let outcome = s.simulate(scenario, observer)?;
                Ok(s.report(study, &outcome))
            }
            Some(Example::Uav(u)) => Ok(u.report(study, &u.simulate(scenario, observer))),
            Some(Example::Robot(r)) => Ok(r.report(study, &r.simulate(scenario, observer))),
            None => Err(LawError::Study("[study] names no example".into())),
        }
    }
}

impl Tables for StudyLaw {
    const TABLES: &'static [&'static str] = &["study"];

    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let span = self.study.span();
        Ok(Self {
            study: At::new(span.clone(), self.study.resolve(span, scenario, src)?),
        })
    }
}

impl LawSpec for StudyLaw {
    fn name(&self) -> &'static str {
        match self.study.example() {
            Some(Example::Satisficing(_)) => "satisficing spiral (Sec. 4.3.3)",
            Some(Example::Uav(_)) => "UAV tracking (Sec. 5.2.4)",
            Some(Example::Robot(_)) => "robot tracking (Sec. 5.3)",
            None => "study",
        }
    }

    fn agents_hint(&self) -> Option<usize> {
        Some(self.study.vehicles())
    }

    fn measures(&self) -> Measures {
        Measures::Own
    }

    fn refuses_claims(&self) -> Option<String> {
        Some("[claims] lists claims about spacecraft formations (Sec. 4.2.4) and coordination-vector instantiations (Fig. 4.4); a [study] checks the claims about its own figures itself (`expect_claims` in [study])".into())
    }

    fn processes(&self) -> Processes {
        if self.study.launched() {
            Processes::Agents {
                state_len: control::unicycle::SATISFICING_STATE_LEN,
            }
        } else {
            Processes::OneProcess {
                why: self.study.one_process(),
            }
        }
    }

    fn build(
        &self,
        scenario: &Scenario,
        _: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError> {
        match self.study.example() {
            Some(Example::Satisficing(s)) if self.study.launched() => {
                s.robot(agent, resumed, scenario.run.dt())
            }
            _ => Err(LawError::OneProcess(self.study.one_process())),
        }
    }

    fn telemetry_every_tick(&self) -> bool {
        self.study.launched()
    }

    fn simulate_alone(
        &self,
        scenario: &Scenario,
        observer: &mut dyn Observer,
    ) -> Option<Result<LawReport, LawError>> {
        Some(self.simulate(scenario, observer))
    }

    /// A completed launch of the spiral: the rows the telemetry rule keeps and the pattern's
    /// events, as `flotilla simulate` writes them, with the study rebuilt from every tick.
    fn rebuild_launched(
        &self,
        scenario: &Scenario,
        samples: &[Sample],
        events: &[Event],
    ) -> Option<Result<Rebuilt, LawError>> {
        let study = &*self.study;
        let spiral = study.launched_spiral()?;
        let report = spiral.launched_report(study, scenario, samples);
        Some(
            satisficing::launched_run(spiral, scenario, samples, events.to_vec())
                .map(|(samples, events)| Rebuilt {
                    samples,
                    events,
                    report,
                })
                .map_err(|e| LawError::Study(e.to_string())),
        )
    }

    fn unreplayable(&self) -> Option<String> {
        Some("a [study] run: its summary comes from the study's own computation, not from the recorded messages alone, so replay cannot check it".into())
    }

    fn columns(&self, _: &Scenario) -> Vec<String> {
        match self.study.example() {
            Some(Example::Satisficing(_)) => satisficing::columns(),
            Some(Example::Uav(_)) => tracking::columns(2),
            Some(Example::Robot(_)) => tracking::columns(4),
            None => Vec::new(),
        }
    }

    fn body(&self) -> Option<Body> {
        Some(Body::Planar)
    }

    fn compared(&self) -> Compared {
        // UAV state [x, y, ψ, …], robot state [x, y, θ, …].
        Compared::Position(2)
    }

    /// A launched spiral's run folder: the study rebuilt from the robots' telemetry of every
    /// tick. A study that runs in one process reports its own run again.
    fn report(&self, run: &RunView<'_>) -> LawReport {
        let study = &*self.study;
        match study.example() {
            Some(Example::Satisficing(s)) if study.launched() => {
                s.launched_report(study, run.scenario, run.samples)
            }
            _ => self
                .simulate(run.scenario, &mut Discard)
                .unwrap_or_else(|e| LawReport {
                    lines: vec![format!("  the study could not run: {e}")],
                    ..LawReport::default()
                }),
        }
    }

    fn theory<'a>(&'a self, _: &'a Scenario) -> Theory<'a> {
        Theory::None(format!(
            "a [study] runs the dissertation's worked example ({}) in one process, without a graph: chapter 3's analysis does not describe it (its claims are checked on the run)",
            self.study.name()
        ))
    }
}
