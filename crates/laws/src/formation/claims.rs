//! The claims of Sec. 4.2.4 about Figs. 4.6–4.9: the four cases (saturation and formation
//! feedback, each on or off) and a sweep of K_F, measured from the samples of the run and of the
//! cases derived from its scenario, simulated beside it.
//!
//! A scenario is one case; the others are its scenario with the actuator limits removed and/or
//! the formation feedback K_F set to zero (the only ways the shipped case files differ), run by
//! the reference simulator the caller gives ([`RunView::simulate`]). The run's own case is
//! measured from its own samples, so a launched run reports its own numbers.
//!
//! Where the text's statement is qualitative ("much larger", "similar", "little difference") the
//! threshold that decides it is the project's choice, and the statement says which.

use std::collections::BTreeMap;

use rundata::{Claim, Event, EventKind, Sample};
use scenario::{ClaimCheck, ClaimId, Claims, FormationCase};

use super::series::{Snapshot, agent_series, integral, snapshots};
use crate::{AnyLaw, RunView, Scenario, Simulator};

/// "Much larger" (Fig. 4.7, case 2 against case 1): at least this factor, the project's choice.
const MUCH_LARGER: f64 = 1.5;
/// "Similar" (Fig. 4.7, case 3 against case 1): within this factor of case 1's maxima.
const SIMILAR: f64 = 1.05;
/// "Little difference" (case 4 against case 1): integrated position errors within this fraction.
const LITTLE_DIFFERENCE: f64 = 0.1;
/// A synchronised run's average coordination error at the end (Fig. 4.6).
const SYNCHRONISED: f64 = 1e-8;
/// Decayed errors and controls at the end (Figs. 4.7, 4.9): position (m), force (N), torque (N m).
const DECAYED_POSITION_M: f64 = 1e-6;
const DECAYED_FORCE_N: f64 = 1e-6;
const DECAYED_TORQUE_N_M: f64 = 1e-8;
/// The K_F sweep: multiples of the scenario's K_F (0 is no feedback), the project's choice.
pub const FEEDBACK_MULTIPLES: [f64; 4] = [0.0, 1.0, 4.0, 10.0];
/// Spacecraft #1, #4 and #7 of Fig. 4.7 (0-based).
const FIG_4_7: [usize; 3] = [0, 3, 6];

/// What the claims measure on one run.
#[derive(Debug, Clone, PartialEq)]
struct CaseMeasures {
    /// Largest and final average coordination error (1/N)Σ‖ξ_i − ξ̄‖.
    coordination_max: f64,
    coordination_final: f64,
    /// The coordination series and every ξ_i, bit for bit (to tell identical runs).
    fingerprint: u64,
    /// Per spacecraft: ∫‖r̃‖dt, ∫‖q̃‖dt, max ‖r̃‖, max ‖q̃‖.
    position_integral: Vec<f64>,
    attitude_integral: Vec<f64>,
    position_max: Vec<f64>,
    attitude_max: Vec<f64>,
    /// Largest ‖r̃‖ and control components at the end.
    final_position_max: f64,
    final_force_max: f64,
    final_torque_max: f64,
    /// Fig. 4.8: ∫ and max of the five relative errors.
    relative_integral: [f64; 5],
    relative_max: [f64; 5],
    /// τ_z of #1: seconds at its limit, and whether it is at the limit throughout 5–50 s.
    tau_z_saturated_s: f64,
    tau_z_saturated_early: bool,
    /// When pattern 1 completed (s).
    completion_s: Option<f64>,
}

fn measure(scenario: &Scenario, samples: &[Sample], events: &[Event]) -> CaseMeasures {
    let snaps: Vec<Snapshot> = snapshots(samples, scenario);
    let n = scenario.topology.agents();
    let coordination: Vec<f64> = snaps.iter().map(Snapshot::coordination_error).collect();
    let mut fingerprint = Fingerprint::default();
    for c in &coordination {
        fingerprint.add(*c);
    }
    let mut by_tick: BTreeMap<(u64, usize), &Sample> = BTreeMap::new();
    for s in samples {
        by_tick.insert((s.tick, s.agent.index()), s);
    }
    for s in by_tick.values() {
        for x in &s.xi {
            fingerprint.add(*x);
        }
    }
    let mut m = CaseMeasures {
        coordination_max: coordination.iter().copied().fold(0.0, f64::max),
        coordination_final: coordination.last().copied().unwrap_or(f64::NAN),
        fingerprint: fingerprint.0,
        position_integral: vec![0.0; n],
        attitude_integral: vec![0.0; n],
        position_max: vec![0.0; n],
        attitude_max: vec![0.0; n],
        final_position_max: 0.0,
        final_force_max: 0.0,
        final_torque_max: 0.0,
        relative_integral: [0.0; 5],
        relative_max: [0.0; 5],
        tau_z_saturated_s: 0.0,
        tau_z_saturated_early: false,
        completion_s: events.iter().find_map(|e| match e.kind {
            EventKind::PatternComplete { index: 1 } => Some(e.time),
            _ => None,
        }),
    };
    for i in 0..n {
        let series = agent_series(samples, i);
        let position: Vec<(f64, f64)> = series
            .iter()
            .map(|(t, p)| (*t, p.position_error()))
            .collect();
        let attitude: Vec<(f64, f64)> = series
            .iter()
            .map(|(t, p)| (*t, p.attitude_error()))
            .collect();
        m.position_integral[i] = integral(&position);
        m.attitude_integral[i] = integral(&attitude);
        m.position_max[i] = position.iter().map(|p| p.1).fold(0.0, f64::max);
        m.attitude_max[i] = attitude.iter().map(|p| p.1).fold(0.0, f64::max);
        if let Some((_, last)) = series.last() {
            m.final_position_max = m.final_position_max.max(last.position_error());
            let (f, tau) = last.controls.split_at(3);
            m.final_force_max = f.iter().map(|x| x.abs()).fold(m.final_force_max, f64::max);
            m.final_torque_max = tau
                .iter()
                .map(|x| x.abs())
                .fold(m.final_torque_max, f64::max);
        }
        if i == 0 {
            let limit = super::of(scenario)
                .and_then(|f| f.resolved().vehicles.first()?.torque_limit)
                .map_or(f64::INFINITY, |l| l.z);
            let at_limit = |u: f64| u.abs() >= limit * (1.0 - 1e-12);
            m.tau_z_saturated_s = series
                .windows(2)
                .filter(|w| at_limit(w[0].1.controls[5]))
                .map(|w| w[1].0 - w[0].0)
                .sum();
            let early: Vec<f64> = series
                .iter()
                .filter(|(t, _)| *t > 5.0 && *t < 50.0)
                .map(|(_, p)| p.controls[5])
                .collect();
            m.tau_z_saturated_early = !early.is_empty() && early.iter().all(|u| at_limit(*u));
        }
    }
    let relative: Vec<(f64, [f64; 5])> = snaps
        .iter()
        .filter_map(|s| s.relative_errors().map(|r| (s.time, r)))
        .collect();
    for k in 0..5 {
        let series: Vec<(f64, f64)> = relative.iter().map(|(t, r)| (*t, r[k])).collect();
        m.relative_integral[k] = integral(&series);
        m.relative_max[k] = series.iter().map(|p| p.1).fold(0.0, f64::max);
    }
    m
}

/// FNV-1a over the bits of a sequence of numbers.
struct Fingerprint(u64);

impl Default for Fingerprint {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fingerprint {
    fn add(&mut self, x: f64) {
        for b in x.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
}

/// `scenario` as case `case` of Sec. 4.2.4: its limits kept or removed, its K_F kept or zero,
/// and K_F scaled by `feedback_multiple` when kept.
fn variant(scenario: &Scenario, case: FormationCase, feedback_multiple: f64) -> Scenario {
    let mut s = scenario.clone();
    s.name = format!("{}-as-case-{}", scenario.name, case.number());
    s.claims = Claims::default();
    if let AnyLaw::Formation(f) = &mut s.law {
        if !case.saturated() {
            f.remove_limits();
        }
        let multiple = if case.feedback() {
            feedback_multiple
        } else {
            0.0
        };
        f.set_formation_feedback(f.resolved().gains.formation_feedback * multiple);
    }
    s
}

/// The run of a derived scenario, measured.
fn simulate_measure(simulate: Simulator<'_>, scenario: &Scenario) -> Result<CaseMeasures, String> {
    let out = simulate(scenario).map_err(|e| {
        format!(
            "the derived scenario {} could not be simulated: {e}",
            scenario.name
        )
    })?;
    Ok(measure(scenario, &out.samples, &out.events))
}

/// The runs the claims compare, computed once each.
struct Cases<'a> {
    scenario: &'a Scenario,
    simulate: Simulator<'a>,
    this: FormationCase,
    measured: BTreeMap<FormationCase, CaseMeasures>,
    /// The K_F sweep, once computed: (multiple of K_F, measures).
    sweep: Option<Vec<(f64, CaseMeasures)>>,
}

impl<'a> Cases<'a> {
    fn get(&mut self, case: FormationCase) -> Result<&CaseMeasures, String> {
        if !self.measured.contains_key(&case) {
            let m = simulate_measure(self.simulate, &variant(self.scenario, case, 1.0))?;
            self.measured.insert(case, m);
        }
        // Inserted just above when it was missing.
        Ok(&self.measured[&case])
    }
}

/// Checks the formation claims `checks` on `run`, simulating the cases they compare it with;
/// a claim whose cases could not be simulated does not hold, and says why.
pub(crate) fn evaluate(run: &RunView<'_>, checks: &[ClaimCheck]) -> Vec<Claim> {
    let scenario = run.scenario;
    let Some(f) = super::of(scenario) else {
        return Vec::new();
    };
    let this = f.resolved().case();
    let mut cases = Cases {
        scenario,
        simulate: run.simulate,
        this,
        measured: BTreeMap::from([(this, measure(scenario, run.samples, run.events))]),
        sweep: None,
    };
    let mut claims = Vec::with_capacity(checks.len());
    for check in checks {
        let claim = match check.id {
            ClaimId::LargerFeedbackSlower => feedback_sweep(&mut cases, true),
            ClaimId::LargerFeedbackSmallerErrors => feedback_sweep(&mut cases, false),
            id => id
                .cases()
                .iter()
                .try_for_each(|&case| cases.get(case).map(|_| ()))
                .map(|()| {
                    compare(
                        id,
                        &cases.measured[&cases.this],
                        &cases.measured,
                        cases.this,
                    )
                }),
        };
        let claim = claim.unwrap_or_else(|why| {
            Claim::new(
                check.id.key(),
                format!("{}: not checked: {why}", check.id.passage()),
                false,
                None,
                None,
            )
        });
        claims.push(claim.expecting(Some(check.held)));
    }
    claims
}

/// A claim of `id` from the measured cases (every case it names is in `m`).
fn compare(
    id: ClaimId,
    own: &CaseMeasures,
    m: &BTreeMap<FormationCase, CaseMeasures>,
    this: FormationCase,
) -> Claim {
    use FormationCase::{Four, One, Three, Two};
    let case = |c: FormationCase| &m[&c];
    let key = id.key();
    let passage = id.passage();
    let sum = |v: &[f64]| FIG_4_7.iter().map(|&i| v[i]).sum::<f64>();
    match id {
        ClaimId::Fig46Synchronised => Claim::new(
            key,
            format!("{passage}: \"each instantiation of the coordination vector is synchronized asymptotically\" — the average coordination error (1/N)Σ‖ξ_i − ξ̄‖ at the end of case {} is below {SYNCHRONISED:e} (threshold: the project's choice)", this.number()),
            own.coordination_final < SYNCHRONISED,
            Some(own.coordination_final),
            Some(SYNCHRONISED),
        )
        .with_numbers([("largest average coordination error", own.coordination_max)]),
        ClaimId::Fig46Cases1And2Identical => Claim::new(
            key,
            format!("{passage}: \"Case 1 and 2 are identical since the actuator saturation ... does not affect the dynamics of the virtual structure when there is no formation feedback\" — coordination errors and every ξ_i bit for bit"),
            case(One).fingerprint == case(Two).fingerprint,
            None,
            None,
        )
        .with_numbers([
            ("largest average coordination error, case 1", case(One).coordination_max),
            ("largest average coordination error, case 2", case(Two).coordination_max),
        ]),
        ClaimId::Fig46Case3LargerMaximum => Claim::new(
            key,
            format!("{passage}: \"The maximum average coordination error in case 3 is larger than that in the other two cases\""),
            case(Three).coordination_max > case(One).coordination_max,
            Some(case(Three).coordination_max),
            Some(case(One).coordination_max),
        )
        .with_numbers([
            ("largest average coordination error, case 1 (= case 2)", case(One).coordination_max),
            ("largest average coordination error, case 3", case(Three).coordination_max),
        ]),
        ClaimId::Fig47ErrorsDecay => Claim::new(
            key,
            format!("{passage}: \"the tracking errors in each case will decrease to zero asymptotically\" — every ‖r_i − r_i^d‖ at the end of case {} below {DECAYED_POSITION_M:e} m (threshold: the project's choice); largest (m)", this.number()),
            own.final_position_max < DECAYED_POSITION_M,
            Some(own.final_position_max),
            Some(DECAYED_POSITION_M),
        ),
        ClaimId::Fig47Case2MuchLarger => {
            let (c1, c2) = (case(One), case(Two));
            let ratio = |a: &[f64], b: &[f64]| {
                FIG_4_7.iter().map(|&i| a[i] / b[i]).fold(f64::INFINITY, f64::min)
            };
            let position = ratio(&c2.position_integral, &c1.position_integral);
            let attitude = ratio(&c2.attitude_integral, &c1.attitude_integral);
            Claim::new(
                key,
                format!("{passage}: \"The absolute position and attitude tracking errors in case 2 are much larger than those in the other two cases due to the actuator saturation\" — ∫‖r̃‖dt and ∫‖q̃‖dt of #1, #4, #7 in case 2 at least {MUCH_LARGER}× case 1's (\"much larger\": the project's threshold); smallest ratio"),
                position.min(attitude) >= MUCH_LARGER,
                Some(position.min(attitude)),
                Some(MUCH_LARGER),
            )
            .with_numbers([
                ("Σ ∫‖r̃‖dt of #1, #4, #7, case 1 (m s)", sum(&c1.position_integral)),
                ("Σ ∫‖r̃‖dt of #1, #4, #7, case 2 (m s)", sum(&c2.position_integral)),
                ("Σ ∫‖q̃‖dt of #1, #4, #7, case 1 (s)", sum(&c1.attitude_integral)),
                ("Σ ∫‖q̃‖dt of #1, #4, #7, case 2 (s)", sum(&c2.attitude_integral)),
                ("smallest position ratio", position),
                ("smallest attitude ratio", attitude),
            ])
        }
        ClaimId::Fig47Case3SimilarToCase1 => {
            let (c1, c3) = (case(One), case(Three));
            let ratio = |a: &[f64], b: &[f64]| {
                FIG_4_7.iter().map(|&i| a[i] / b[i]).fold(0.0, f64::max)
            };
            let position = ratio(&c3.position_max, &c1.position_max);
            let attitude = ratio(&c3.attitude_max, &c1.attitude_max);
            Claim::new(
                key,
                format!("{passage}: \"In case 3, with formation feedback, the absolute position and attitude tracking errors are similar to those in case 1 even if there is actuator saturation\" — the largest ‖r̃‖ and ‖q̃‖ of #1, #4, #7 in case 3 within {SIMILAR}× case 1's (\"similar\": the project's threshold); largest ratio"),
                position.max(attitude) <= SIMILAR,
                Some(position.max(attitude)),
                Some(SIMILAR),
            )
            .with_numbers([
                ("largest position ratio, case 3 / case 1", position),
                ("largest attitude ratio, case 3 / case 1", attitude),
                ("Σ ∫‖r̃‖dt of #1, #4, #7, case 1 (m s)", sum(&c1.position_integral)),
                ("Σ ∫‖r̃‖dt of #1, #4, #7, case 3 (m s)", sum(&c3.position_integral)),
            ])
        }
        ClaimId::Fig48Case2RelativePositionLargest => {
            let (c1, c2, c3) = (case(One), case(Two), case(Three));
            let holds = (0..2).all(|k| {
                c2.relative_integral[k] > c1.relative_integral[k]
                    && c2.relative_integral[k] > c3.relative_integral[k]
            });
            Claim::new(
                key,
                format!("{passage}: \"the relative position tracking errors in case 2 are larger than those in the other two cases due to the control force saturation\" — ∫ of |‖r1 − r2‖ − ‖r1 − r6‖| and of |‖r3 − r7‖ − ‖r5 − r9‖| largest in case 2"),
                holds,
                None,
                None,
            )
            .with_numbers(relative_numbers(&[(1, c1), (2, c2), (3, c3)], 0..2))
        }
        ClaimId::Fig48Case3RelativePositionBelowCase2 => {
            let (c2, c3) = (case(Two), case(Three));
            Claim::new(
                key,
                format!("{passage}: \"In case 3, with formation feedback, the relative position errors are smaller than those in case 2\" — both ∫ of the relative position errors"),
                (0..2).all(|k| c3.relative_integral[k] < c2.relative_integral[k]),
                None,
                None,
            )
            .with_numbers(relative_numbers(&[(2, c2), (3, c3)], 0..2))
        }
        ClaimId::Fig48Case3RelativeAttitudeSmallest => {
            let (c1, c2, c3) = (case(One), case(Two), case(Three));
            let holds = (2..5).all(|k| {
                c3.relative_integral[k] < c1.relative_integral[k]
                    && c3.relative_integral[k] < c2.relative_integral[k]
            });
            Claim::new(
                key,
                format!("{passage}: \"The relative attitude errors in case 3 are even smaller than those in the other two cases due to the formation feedback\" — ∫‖q1 − q4‖dt, ∫‖q4 − q7‖dt and ∫‖q7 − q1‖dt smallest in case 3"),
                holds,
                None,
                None,
            )
            .with_numbers(relative_numbers(&[(1, c1), (2, c2), (3, c3)], 2..5))
        }
        ClaimId::Fig49ControlsDecay => Claim::new(
            key,
            format!("{passage}: \"both the control force and control torque approach zero asymptotically\" — every |f| below {DECAYED_FORCE_N:e} N and |τ| below {DECAYED_TORQUE_N_M:e} N m at the end of case {} (thresholds: the project's choice); largest |f| (N)", this.number()),
            own.final_force_max < DECAYED_FORCE_N && own.final_torque_max < DECAYED_TORQUE_N_M,
            Some(own.final_force_max),
            Some(DECAYED_FORCE_N),
        )
        .with_numbers([("largest |τ| at the end (N m)", own.final_torque_max)]),
        ClaimId::Fig49TauZSaturationMitigated => {
            let (c2, c3) = (case(Two), case(Three));
            Claim::new(
                key,
                format!("{passage}: \"τ_z saturates in case 2 during the initial time period while this saturation is mitigated with formation feedback introduced in case 3\" — τ_z of #1 at its limit throughout 5–50 s in case 2, and fewer seconds at its limit in case 3; seconds at the limit, case 3"),
                c2.tau_z_saturated_early && c3.tau_z_saturated_s < c2.tau_z_saturated_s,
                Some(c3.tau_z_saturated_s),
                Some(c2.tau_z_saturated_s),
            )
            .with_numbers([
                ("τ_z of #1 at its limit, case 2 (s)", c2.tau_z_saturated_s),
                ("τ_z of #1 at its limit, case 3 (s)", c3.tau_z_saturated_s),
            ])
        }
        ClaimId::Case4LittleDifferentFromCase1 => {
            let (c1, c4) = (case(One), case(Four));
            let worst = FIG_4_7
                .iter()
                .map(|&i| (c4.position_integral[i] - c1.position_integral[i]).abs() / c1.position_integral[i])
                .fold(0.0, f64::max);
            Claim::new(
                key,
                format!("{passage}: case 4 (feedback, no saturation): \"there is little difference between this case and case 1\" — ∫‖r̃‖dt of #1, #4, #7 within {} % of case 1's (\"little\": the project's threshold); largest relative difference", 100.0 * LITTLE_DIFFERENCE),
                worst < LITTLE_DIFFERENCE,
                Some(worst),
                Some(LITTLE_DIFFERENCE),
            )
            .with_numbers([
                ("Σ ∫‖r̃‖dt of #1, #4, #7, case 1 (m s)", sum(&c1.position_integral)),
                ("Σ ∫‖r̃‖dt of #1, #4, #7, case 4 (m s)", sum(&c4.position_integral)),
            ])
        }
        // Invariant: the K_F sweep is evaluated by `feedback_sweep`, and the Fig. 4.4 claims are
        // refused for a formation by its `check_claim`.
        ClaimId::LargerFeedbackSlower
        | ClaimId::LargerFeedbackSmallerErrors
        | ClaimId::Fig44LargerGammaSlower
        | ClaimId::Fig44LargerGammaLessOscillatory
        | ClaimId::Fig44LargeGammaStops => {
            unreachable!("claim {key} is not compared across formation cases")
        }
    }
}

/// The integrated relative errors `k` of each (case number, measures).
fn relative_numbers(
    cases: &[(usize, &CaseMeasures)],
    ks: std::ops::Range<usize>,
) -> Vec<(&'static str, f64)> {
    const NAMES: [[&str; 4]; 5] = [
        [
            "",
            "∫|‖r1 − r2‖ − ‖r1 − r6‖|dt, case 1 (m s)",
            "∫|‖r1 − r2‖ − ‖r1 − r6‖|dt, case 2 (m s)",
            "∫|‖r1 − r2‖ − ‖r1 − r6‖|dt, case 3 (m s)",
        ],
        [
            "",
            "∫|‖r3 − r7‖ − ‖r5 − r9‖|dt, case 1 (m s)",
            "∫|‖r3 − r7‖ − ‖r5 − r9‖|dt, case 2 (m s)",
            "∫|‖r3 − r7‖ − ‖r5 − r9‖|dt, case 3 (m s)",
        ],
        [
            "",
            "∫‖q1 − q4‖dt, case 1 (s)",
            "∫‖q1 − q4‖dt, case 2 (s)",
            "∫‖q1 − q4‖dt, case 3 (s)",
        ],
        [
            "",
            "∫‖q4 − q7‖dt, case 1 (s)",
            "∫‖q4 − q7‖dt, case 2 (s)",
            "∫‖q4 − q7‖dt, case 3 (s)",
        ],
        [
            "",
            "∫‖q7 − q1‖dt, case 1 (s)",
            "∫‖q7 − q1‖dt, case 2 (s)",
            "∫‖q7 − q1‖dt, case 3 (s)",
        ],
    ];
    let mut out = Vec::new();
    for k in ks {
        for (number, m) in cases {
            out.push((NAMES[k][*number], m.relative_integral[k]));
        }
    }
    out
}

/// "When we increase the entries in the gain matrix K_F to increase formation feedback, the
/// absolute tracking errors can be decreased further but the system convergence time will become
/// longer correspondingly": the scenario, its saturation kept, at K_F × [`FEEDBACK_MULTIPLES`]
/// (from K_F = 0, its case without feedback); `slower` checks the completion time of the first
/// pattern, otherwise Σ_i ∫‖r_i − r_i^d‖dt.
fn feedback_sweep(cases: &mut Cases<'_>, slower: bool) -> Result<Claim, String> {
    let saturated = cases.this.saturated();
    if cases.sweep.is_none() {
        let mut runs: Vec<(f64, CaseMeasures)> = Vec::with_capacity(FEEDBACK_MULTIPLES.len());
        for multiple in FEEDBACK_MULTIPLES {
            let m = if multiple == 0.0 {
                cases.get(FormationCase::of(saturated, false))?.clone()
            } else if multiple == 1.0 {
                cases.get(FormationCase::of(saturated, true))?.clone()
            } else {
                simulate_measure(
                    cases.simulate,
                    &variant(cases.scenario, FormationCase::of(saturated, true), multiple),
                )?
            };
            runs.push((multiple, m));
        }
        cases.sweep = Some(runs);
    }
    let runs = cases.sweep.as_deref().unwrap_or_default();
    let k_f =
        super::of(cases.scenario).map_or(0.0, |f| f.resolved().gains.formation_feedback[(0, 0)]);
    let total = |m: &CaseMeasures| m.position_integral.iter().sum::<f64>();
    let mut numbers: Vec<(String, f64)> = Vec::new();
    for (multiple, m) in runs {
        let at = format!("K_F = {}", multiple * k_f);
        numbers.push((
            format!("{at}: rotation completed at (s)"),
            m.completion_s.unwrap_or(f64::NAN),
        ));
        numbers.push((format!("{at}: Σ_i ∫‖r_i − r_i^d‖dt (m s)"), total(m)));
    }
    let (id, holds, what) = if slower {
        let holds = runs.windows(2).all(
            |w| matches!((w[0].1.completion_s, w[1].1.completion_s), (Some(a), Some(b)) if b > a),
        );
        (
            ClaimId::LargerFeedbackSlower,
            holds,
            "the first pattern completes later at every step",
        )
    } else {
        let holds = runs.windows(2).all(|w| total(&w[1].1) < total(&w[0].1));
        (
            ClaimId::LargerFeedbackSmallerErrors,
            holds,
            "Σ_i ∫‖r_i − r_i^d‖dt is smaller at every step",
        )
    };
    let limits = if saturated {
        "with this scenario's actuator limits"
    } else {
        "without actuator limits"
    };
    let mut claim = Claim::new(
        id.key(),
        format!(
            "{}: \"When we increase the entries in the gain matrix K_F to increase formation feedback, the absolute tracking errors can be decreased further but the system convergence time will become longer correspondingly\" — {limits}, K_F = {:?} × {k_f} (the multiples are the project's choice): {what}",
            id.passage(),
            FEEDBACK_MULTIPLES
        ),
        holds,
        None,
        None,
    );
    for (name, value) in &numbers {
        claim = claim.with_numbers([(name.as_str(), *value)]);
    }
    Ok(claim)
}
