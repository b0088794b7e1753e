//! One unicycle robot of the satisficing formation of Sec. 4.3.3 as a process: its own copy
//! `s_i` of the formation parameter, its own robot and its robustly satisficing tracker (4.31)
//! — `control::unicycle::SatisficingAgent` — driven by the stepped loop.
//!
//! Its `State` carries `[s_i, β_i V_i, β_i ∂V_i/∂x_i ẋ_i, β_i ∂V_i/∂s]`: its parameter and its
//! share of the formation measure (4.29) at the tick. Each update adds the shares of this robot
//! and of the neighbours heard, in agent order, and advances `s_i` by (4.30)
//! (docs/PROTOCOL.md §9.8). Telemetry carries `ξ = [s_i]` and the record of
//! `flotilla simulate`'s study, and is published at every tick: the launcher rebuilds the
//! study's figures and claims from it.

use control::satisficing::{FormationTerms, SatisficingError};
use control::unicycle::{SatisficingAgent, TrackerOutput, summed_terms};
use scenario::{SatisficingStudy, Scenario, StudyKind};
use wire::{Measures, VehicleSample};

use crate::graph_view::GraphView;
use crate::law::{Law, UpdateCounters, Waiting};
use crate::mailbox::Mailbox;
use crate::receive::Receiver;

/// Components of a satisficing robot's `State`: `s` and the three terms of (4.29).
pub const SATISFICING_STATE_LEN: usize = 4;

/// One robot of the spiral formation (module doc).
#[derive(Debug, Clone)]
pub struct SatisficingRobot {
    me: usize,
    seed: u64,
    dt: f64,
    links: scenario::Links,
    robot: SatisficingAgent,
    /// The tracker at the current pose and `s_i`, or why it could not be formed.
    output: Result<TrackerOutput, SatisficingError>,
    /// `max_j |s_i − s_j|` over the neighbours of the latest update.
    sync_error: f64,
    counters: UpdateCounters,
}

impl SatisficingRobot {
    /// Robot `me` (0-based) of the scenario's `[study.satisficing]`; `None` for any other
    /// scenario.
    pub fn new(scenario: &Scenario, me: usize) -> Option<Self> {
        let study = satisficing_study(scenario)?;
        let robot = SatisficingAgent::of_closed_loop(&study.closed_loop())
            .get(me)
            .copied()?;
        Some(Self {
            me,
            seed: scenario.run.seed,
            dt: scenario.run.dt,
            links: scenario.links.clone(),
            output: robot.evaluate(),
            robot,
            sync_error: 0.0,
            counters: UpdateCounters::default(),
        })
    }

    fn receiver(&self) -> Receiver<'_> {
        Receiver {
            me: self.me,
            seed: self.seed,
            dt: self.dt,
            links: &self.links,
        }
    }

    fn own_terms(&self) -> FormationTerms {
        self.output.as_ref().map(|o| o.terms).unwrap_or_default()
    }
}

/// The `[study.satisficing]` of `scenario`, if it has one.
pub fn satisficing_study(scenario: &Scenario) -> Option<&SatisficingStudy> {
    match &scenario.study.as_ref()?.kind {
        StudyKind::Satisficing(s) => Some(s),
        _ => None,
    }
}

/// A neighbour's share of (4.29) and its `s_j`, from its `State`.
fn neighbour_share(value: &[f64]) -> Option<(f64, FormationTerms)> {
    match *value {
        [s, measure, rate_x, rate_s] => Some((
            s,
            FormationTerms {
                measure,
                rate_x,
                rate_s,
            },
        )),
        _ => None,
    }
}

impl Law for SatisficingRobot {
    fn xi(&self) -> Vec<f64> {
        let t = self.own_terms();
        vec![self.robot.s(), t.measure, t.rate_x, t.rate_s]
    }

    fn telemetry_xi(&self) -> Vec<f64> {
        vec![self.robot.s()]
    }

    fn telemetry_every_tick(&self) -> bool {
        true
    }

    fn updates_at(&self, _k: u64) -> bool {
        true
    }

    fn try_update(
        &mut self,
        k: u64,
        _pattern: usize,
        mailbox: &Mailbox,
        view: &mut GraphView,
    ) -> Result<(), Waiting> {
        let Ok(own) = self.output else {
            return Ok(()); // `failure` reports it; the loop stops.
        };
        let got = self.receiver().gather_live(k, view, mailbox)?;
        // Shares in agent order, this robot's own among them.
        let mut shares: Vec<(usize, f64, FormationTerms)> = got
            .senders
            .iter()
            .zip(&got.values)
            .filter_map(|(j, (_, v))| neighbour_share(v).map(|(s, t)| (*j, s, t)))
            .collect();
        shares.push((self.me, self.robot.s(), own.terms));
        shares.sort_by_key(|(j, _, _)| *j);
        let total = summed_terms(shares.iter().map(|(_, _, t)| t));
        self.sync_error = shares
            .iter()
            .map(|(_, s, _)| (s - self.robot.s()).abs())
            .fold(0.0, f64::max);
        self.counters.received += shares.len() as u64 - 1;
        self.counters.dropped += got.dropped;
        self.robot.update(&own, &total);
        Ok(())
    }

    fn advance(&mut self) {
        self.robot.advance(self.dt);
        self.output = self.robot.evaluate();
    }

    fn snapshot(&self, _pattern: usize) -> (Option<VehicleSample>, Measures) {
        let p = self.robot.pose();
        let goal_error = self.robot.law().s2 - self.robot.s();
        let (z, desired, controls, tracking_error) = match &self.output {
            Ok(o) => {
                // As the study records it: z^d = z − e, and ‖z − z^d‖ from those numbers.
                let desired = [o.z.x - o.error.x, o.z.y - o.error.y];
                (
                    [o.z.x, o.z.y],
                    desired.to_vec(),
                    vec![o.command.v, o.command.omega, o.u.x, o.u.y],
                    (o.z.x - desired[0]).hypot(o.z.y - desired[1]),
                )
            }
            Err(_) => ([f64::NAN; 2], Vec::new(), Vec::new(), f64::NAN),
        };
        let sample = VehicleSample {
            state: vec![p.x, p.y, p.heading, z[0], z[1]],
            desired,
            controls,
            tracking_error,
            goal_error,
            sync_error: self.sync_error,
        };
        let measures = Measures {
            goal_error,
            sync_error: self.sync_error,
            tracking_error,
        };
        (Some(sample), measures)
    }

    fn counters(&self) -> UpdateCounters {
        self.counters
    }

    fn failure(&self) -> Option<String> {
        self.output.as_ref().err().map(|e| {
            format!(
                "the satisficing control of robot {} does not exist at s = {}: {e}",
                self.me + 1,
                self.robot.s()
            )
        })
    }
}
