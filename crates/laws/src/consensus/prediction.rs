//! What theory predicts for a consensus scenario, where it predicts anything: the final value
//! (Lemma 3.3.2, Thm 3.3.3, Lemma 3.3.5, the leader case of Sec. 3.4.3, the asynchronous
//! schedule's hyperperiod map, link delays) and the asymptotic rate. Both runs — reference and
//! distributed — are compared against the same prediction, and `flotilla topology` prints it
//! from the same options ([`analysis_options`]): the law the agents run is decided once, by
//! `topology::GraphReport`.

use std::borrow::Cow;

use control::links::{Delay, LinkId};
use rules::Schedule;
use scenario::{FaultKind, Mode};
use topology::{
    AnalysisOptions, ContinuousSpectrum, DelayAnalysis, DelayedLaw, Digraph, DiscreteSpectrum, Edge, GraphReport,
    InputIntegral, LinkDelay, RunPrediction, SelfDelayMargins, SwitchingVerdict, UpdateSchedule,
};
use wire::AgentId;

use super::{Consensus, Scheme};
use crate::Scenario;
use crate::information::{DelayMargins, DelayPrediction, Prediction};

/// The predicted final value of every agent, or `None` where no single value follows from
/// theory (a switching set without a leader, dropout, noise or delays the analysis does not
/// model, faults, a law that does not converge).
///
/// - A **leader** (the union of the graph set has one root and it listens to nobody, Sec. 3.4.3,
///   Fig. 3.7/3.12): everyone follows the leader, whose own value moves only with the common
///   input: ξ_l(0) + Σ h u(t_k) over its updates. Holds under any switching, dropout, delay or
///   noise on followers' links, as long as the leader is never killed.
/// - Otherwise, on a fixed graph whose links and faults the analysis models, the prediction of
///   `topology::GraphReport` for the law the agents run ([`run_prediction`]): νᵀξ(0) for one
///   clock (Lemma 3.3.2/3.3.5), plus h Σ u(t_k) with a common input (Thm 3.3.3, sampled); the
///   limit of the hyperperiod map for different periods or offsets; the delayed law's value
///   with one fixed delay on every link.
pub fn predicted_final(scenario: &Scenario, law: &Consensus) -> Option<Prediction> {
    let schedule = Schedule::of(scenario);
    let verdict = SwitchingVerdict::of(scenario.topology.graphs()).ok()?;
    if let Some(leader) = verdict.leader.map(AgentId::from_index) {
        let killed = scenario
            .faults
            .iter()
            .any(|f| f.kind() == FaultKind::Kill(leader));
        if !killed {
            let mut value = law.initial()[leader.index()].clone();
            add_input(law, &schedule, leader, &mut value);
            return Some(Prediction {
                equilibrium: value,
                basis: format!(
                    "leader: agent {leader} listens to nobody and roots the union (Sec. 3.4.3)"
                ),
            });
        }
    }
    if scenario.topology.is_switching() || !unmodelled(scenario, law).is_empty() {
        return None;
    }
    let prediction = run_prediction(scenario, law)?;
    Some(Prediction {
        equilibrium: prediction.equilibrium?,
        basis: prediction.equilibrium_basis,
    })
}

/// The prediction of `topology::GraphReport` for the law the agents run on the scenario's
/// fixed graph (with what it ignores); `None` for switching sets and where the analysis has
/// none.
pub fn run_prediction(scenario: &Scenario, law: &Consensus) -> Option<RunPrediction> {
    if scenario.topology.is_switching() {
        return None;
    }
    run_prediction_on(&scenario.topology.graphs()[0], scenario, law)
}

/// [`run_prediction`] on `graph` in place of the scenario's.
fn run_prediction_on(
    graph: &Digraph,
    scenario: &Scenario,
    law: &Consensus,
) -> Option<RunPrediction> {
    GraphReport::new(graph, &analysis_options(scenario, law))
        .ok()?
        .prediction
}

/// The graph the agents run on in expectation, for the rates under dropout: each link's weight
/// times the probability that its message arrives, 1 − dropout (a link that loses every
/// message is absent). A lost message removes its link from that update (G_ij[k] = 0, the
/// switching-topology view of dropout of Sec. 3.1), and at a small step hγ the disagreement
/// decays at the rate of the mean of these switching graphs. The scenario's graph when no
/// link drops messages, for the discrete law (whose weights are renormalised over the values
/// that arrive) and for switching sets.
pub fn expected_graph<'a>(scenario: &'a Scenario, law: &Consensus) -> Cow<'a, Digraph> {
    let graph = &scenario.topology.graphs()[0];
    let arrives = |e: &Edge| {
        1.0 - scenario
            .links
            .model(LinkId {
                from: e.from,
                to: e.to,
            })
            .dropout
    };
    let lossy = graph.edges().iter().any(|e| arrives(e) < 1.0);
    if !lossy || law.scheme() == Scheme::Discrete || scenario.topology.is_switching() {
        return Cow::Borrowed(graph);
    }
    let edges = graph.edges().iter().filter(|e| arrives(e) > 0.0).map(|e| Edge {
        weight: e.weight * arrives(e),
        ..*e
    });
    Digraph::new(graph.agents(), edges).map_or(Cow::Borrowed(graph), Cow::Owned)
}

/// The options of the analysis of this consensus law: the tick, each agent's period and
/// offset, the delay the agents run with (one fixed delay of d ≥ 1 ticks on every link,
/// continuous scheme), the common input as the sampling integrates it, and what the analysis
/// leaves out.
pub fn analysis_options<'a>(scenario: &'a Scenario, law: &'a Consensus) -> AnalysisOptions<'a> {
    let scheme = match law.scheme() {
        Scheme::Discrete => topology::Scheme::Discrete {
            self_weight: law.self_weight(),
        },
        Scheme::Continuous => topology::Scheme::Continuous { gamma: law.gamma() },
    };
    AnalysisOptions {
        initial: Some(law.initial()),
        tolerance: Some(
            scenario
                .expect
                .consensus_within()
                .unwrap_or(crate::information::DEFAULT_TOLERANCE),
        ),
        updates: update_schedule(scenario),
        delay: modelled_delay(scenario, law),
        input: input_integral(scenario, law),
        ignored: ignored(scenario, modelled_delay(scenario, law).is_some()),
        ..AnalysisOptions::new(scheme, scenario.run.dt())
    }
}

/// One fixed delay of d ≥ 1 ticks on every link, for the continuous scheme without input:
/// the delayed law the agents run.
fn modelled_delay(scenario: &Scenario, law: &Consensus) -> Option<LinkDelay> {
    let d = scenario.uniform_delay_ticks().filter(|&d| d > 0)?;
    (law.scheme() == Scheme::Continuous && !law.has_input()).then_some(LinkDelay {
        ticks: d as usize,
        law: match law.self_delay() {
            true => DelayedLaw::SelfDelayed,
            false => DelayedLaw::NeighboursDelayed,
        },
    })
}

/// When each agent updates (`rules::Schedule`'s periods and offsets, in ticks).
pub fn update_schedule(scenario: &Scenario) -> Option<UpdateSchedule> {
    let schedule = Schedule::of(scenario);
    let agents = || AgentId::all(scenario.topology.agents());
    UpdateSchedule::new(
        agents().map(|a| schedule.period_ticks(a)).collect(),
        agents().map(|a| schedule.offset_ticks(a)).collect(),
    )
    .ok()
}

/// What the scenario has that the analysis of its law leaves out, one phrase each: the
/// link impairments it does not model (a delay is modelled when `delay_modelled`), the faults,
/// and in wall mode the wall clock's timing.
pub fn ignored(scenario: &Scenario, delay_modelled: bool) -> Vec<String> {
    let mut out = impairments(scenario, delay_modelled);
    out.extend(faults(scenario));
    if scenario.run.mode == Mode::Wall {
        out.push(
            "the wall clock: each agent fires its own timer and uses the newest value it \
             received; the prediction is of the stepped semantics of the same periods and offsets"
                .to_string(),
        );
    }
    out
}

/// What the summary's prediction cannot stand: impairments the analysis does not model, and
/// faults.
fn unmodelled(scenario: &Scenario, law: &Consensus) -> Vec<String> {
    let mut out = impairments(scenario, modelled_delay(scenario, law).is_some());
    out.extend(faults(scenario));
    out
}

fn impairments(scenario: &Scenario, delay_modelled: bool) -> Vec<String> {
    let union = scenario.topology.union();
    let models: Vec<_> = union
        .edges()
        .iter()
        .map(|e| {
            scenario.links.model(LinkId {
                from: e.from,
                to: e.to,
            })
        })
        .collect();
    let largest = |f: &dyn Fn(&control::links::LinkModel) -> f64| {
        models.iter().map(|m| f(m)).fold(0.0, f64::max)
    };
    let mut out = Vec::new();
    let dropout = largest(&|m| m.dropout);
    if dropout > 0.0 {
        out.push(format!("message dropout (up to {dropout} per link)"));
    }
    let noise = largest(&|m| m.noise_std);
    if noise > 0.0 {
        out.push(format!("noise on the values received (σ up to {noise})"));
    }
    let delayed = models.iter().any(|m| {
        m.jitter_secs > 0.0
            || match m.delay {
                Delay::Fixed { secs } => secs > 0.0,
                _ => true,
            }
    });
    if delayed && !delay_modelled {
        out.push(
            "the link delays (the analysis models one fixed delay on every link, for the \
             continuous law without input, every agent at every tick)"
                .to_string(),
        );
    }
    out
}

fn faults(scenario: &Scenario) -> Vec<String> {
    scenario
        .faults
        .iter()
        .filter_map(|f| match f.kind() {
            FaultKind::Kill(a) => Some(format!("the kill of agent {a} at {} s", f.at())),
            FaultKind::Restart(a) => Some(format!("the restart of agent {a} at {} s", f.at())),
            FaultKind::Freeze(a) | FaultKind::Partition(a) => Some(format!(
                "the {} of agent {a} at {} s{}",
                f.kind.name(),
                f.at(),
                f.lasts.as_ref().map_or(String::new(), |d| format!(" for {} s", d.get()))
            )),
            FaultKind::KillSupervisor
            | FaultKind::RestartSupervisor
            | FaultKind::Thaw(_)
            | FaultKind::Heal(_) => None,
        })
        .collect()
}

/// The common input over the run as the agents' sampling integrates it, h Σ_k u(t_k) over the
/// updates of agent 1, and exactly, ∫u from its first update to the end (adaptive Simpson
/// quadrature on each tick); `None` without an input or for the discrete scheme.
pub fn input_integral(scenario: &Scenario, law: &Consensus) -> Option<InputIntegral> {
    if !law.has_input() || law.scheme() == Scheme::Discrete {
        return None;
    }
    let schedule = Schedule::of(scenario);
    let first = AgentId::from_index(0);
    let p = law.components();
    let mut sampled = vec![0.0; p];
    add_input(law, &schedule, first, &mut sampled);
    let start = schedule.offset_ticks(first);
    let end_secs = schedule.time(schedule.ticks());
    let mut u = vec![0.0; p];
    let exact = (0..p)
        .map(|c| {
            let mut f = |t: f64| {
                law.input_at(t, &mut u);
                u[c]
            };
            (start..schedule.ticks())
                .map(|k| integral(&mut f, schedule.time(k), schedule.time(k + 1)))
                .sum()
        })
        .collect();
    Some(InputIntegral {
        sampled,
        exact,
        end_secs,
    })
}

/// ∫_a^b f by adaptive Simpson quadrature to about 1e-13 (kinks such as |sin t|'s are
/// subdivided down to 2⁻³⁰ of the interval).
fn integral(f: &mut impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
    let (fa, fm, fb) = (f(a), f((a + b) / 2.0), f(b));
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    simpson(f, [a, b], [fa, fm, fb], whole, 1e-13, 30)
}

fn simpson(
    f: &mut impl FnMut(f64) -> f64,
    [a, b]: [f64; 2],
    [fa, fm, fb]: [f64; 3],
    whole: f64,
    tolerance: f64,
    depth: u32,
) -> f64 {
    let m = (a + b) / 2.0;
    let (flm, frm) = (f((a + m) / 2.0), f((m + b) / 2.0));
    let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
    let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
    let delta = left + right - whole;
    if depth == 0 || delta.abs() <= 15.0 * tolerance {
        return left + right + delta / 15.0;
    }
    simpson(f, [a, m], [fa, flm, fm], left, tolerance / 2.0, depth - 1)
        + simpson(f, [m, b], [fm, frm, fb], right, tolerance / 2.0, depth - 1)
}

/// The asymptotic decay rate of the disagreement in 1/s, for a fixed graph with a spanning
/// tree: γ·min|Re λ| of C for the continuous law (of the [`expected_graph`] under dropout),
/// −ln(SLEM of D)/h for the discrete one. `None` for switching sets.
pub fn predicted_rate(scenario: &Scenario, law: &Consensus) -> Option<f64> {
    if scenario.topology.is_switching() {
        return None;
    }
    let graph = &scenario.topology.graphs()[0];
    match law.scheme() {
        Scheme::Continuous => {
            ContinuousSpectrum::of(&expected_graph(scenario, law)).ok()?.rate(law.gamma())
        }
        Scheme::Discrete => {
            let n = scenario.topology.agents();
            let slem = DiscreteSpectrum::of(graph, &vec![law.self_weight(); n])
                .ok()?
                .slem()?;
            let h = scenario
                .timing
                .periods_secs()
                .first()
                .copied()
                .unwrap_or(scenario.run.dt());
            (slem > 0.0).then(|| -slem.ln() / h)
        }
    }
}

/// The rate of the law as the agents actually run it ([`run_prediction`], on the
/// [`expected_graph`] under dropout): the forward-Euler factor max|1 + hγλ| per step h turned
/// into 1/s (see `control::consensus`), the hyperperiod map's |λ₂(P)| for different periods or
/// offsets, the delayed law's rate with one fixed delay on every link; for the discrete law
/// −ln(SLEM of D)/T. `None` for switching sets.
pub fn predicted_sampled_rate(scenario: &Scenario, law: &Consensus) -> Option<f64> {
    if scenario.topology.is_switching() {
        return None;
    }
    run_prediction_on(&expected_graph(scenario, law), scenario, law)?.rate_per_sec
}

/// Adds `agent`'s integral of the common input over its own updates, Σ h u(t_k), k < K.
fn add_input(law: &Consensus, schedule: &Schedule, agent: AgentId, value: &mut [f64]) {
    if !law.has_input() || law.scheme() == Scheme::Discrete {
        return;
    }
    let h = schedule.step_secs(agent);
    let mut u = vec![0.0; value.len()];
    for k in (0..schedule.ticks()).filter(|&k| schedule.updates_at(agent, k)) {
        law.input_at(schedule.time(k), &mut u);
        for (v, du) in value.iter_mut().zip(&u) {
            *v += h * du;
        }
    }
}

/// The prediction for a consensus run with a uniform fixed delay of d ≥ 1 ticks on a fixed
/// graph, the continuous scheme without input, links otherwise perfect, every agent updating
/// at every tick from tick 0 and no faults; `None` otherwise (then [`predicted_final`] falls
/// back on the undelayed results).
///
/// ```
/// let text = "name = \"d\"\n[run]\ndt = 0.1\nduration = 1.0\n[topology]\nkind = \"line\"\nagents = 2\n\
///             [links]\ndelay = 0.3\n[consensus]\ninitial = [1.0, 5.0]\n";
/// let s = laws::Scenario::from_toml_str(text, "d.toml").unwrap();
/// let laws::AnyLaw::Consensus(c) = &s.law else { unreachable!() };
/// let p = laws::consensus::predicted_delay(&s, &c.consensus).unwrap();
/// assert_eq!(p.delay_ticks, 3);
/// assert_eq!(p.predicted, Some(vec![1.0])); // agent 2 follows agent 1, delay or not
/// assert!((p.factor_per_tick.unwrap() - 0.9).abs() < 1e-9); // ξ_2 ← 0.9ξ_2 + 0.1ξ_1[k−3]
/// ```
pub fn predicted_delay(scenario: &Scenario, law: &Consensus) -> Option<DelayPrediction> {
    let d = scenario.uniform_delay_ticks()?;
    let dt = scenario.run.dt();
    let every_tick = scenario
        .timing
        .periods_secs()
        .iter()
        .all(|&p| (p / dt - 1.0).abs() < 1e-9)
        && scenario
            .timing
            .start_offsets_secs()
            .iter()
            .all(|&o| o == 0.0);
    let otherwise_perfect = {
        let union = scenario.topology.union();
        union.edges().iter().all(|e| {
            let m = scenario.links.model(LinkId {
                from: e.from,
                to: e.to,
            });
            m.dropout == 0.0 && m.noise_std == 0.0
        })
    };
    if d == 0
        || law.scheme() != Scheme::Continuous
        || law.has_input()
        || scenario.topology.is_switching()
        || !scenario.faults.is_empty()
        || !every_tick
        || !otherwise_perfect
    {
        return None;
    }
    let graph = &scenario.topology.graphs()[0];
    let gamma = law.gamma();
    let delayed_law = if law.self_delay() {
        DelayedLaw::SelfDelayed
    } else {
        DelayedLaw::NeighboursDelayed
    };
    let h = dt;
    let analysis = DelayAnalysis::new(graph, delayed_law, gamma, h, d as usize).ok()?;
    let undelayed = topology::continuous_nu(graph)
        .and_then(|nu| topology::predicted_equilibrium(&nu, law.initial()).ok());
    let undelayed_rate_per_sec = ContinuousSpectrum::of(graph)
        .ok()
        .and_then(|spectrum| spectrum.euler_factor(gamma, h))
        .map(|factor| topology::rate_of_factor(factor, h));
    let margins = match delayed_law {
        DelayedLaw::NeighboursDelayed => None,
        DelayedLaw::SelfDelayed => {
            SelfDelayMargins::new(graph)
                .ok()
                .flatten()
                .map(|m| DelayMargins {
                    continuous_secs: m.continuous_secs(gamma),
                    sampled_gain: m.sampled_gain(d as usize),
                    largest_delay_ticks: m.largest_delay_ticks(gamma, h).ok().flatten(),
                })
        }
    };
    Some(DelayPrediction {
        law: delayed_law,
        delay_ticks: d,
        step_secs: h,
        gain_per_tick: h * gamma,
        converges: analysis.converges(),
        predicted: analysis.predicted(law.initial()).ok().flatten(),
        undelayed,
        factor_per_tick: analysis.factor_per_tick,
        rate_per_sec: analysis.rate_per_sec(),
        undelayed_rate_per_sec,
        margins,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AnyLaw;

    fn shipped(file: &str) -> Scenario {
        let path = format!("{}/../../scenarios/{file}", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).unwrap();
        Scenario::from_toml_str(&text, file).unwrap()
    }

    fn consensus(s: &Scenario) -> &Consensus {
        match &s.law {
            AnyLaw::Consensus(c) => &c.consensus,
            other => panic!("not a consensus scenario: {other:?}"),
        }
    }

    #[test]
    fn the_wall_ring_is_predicted_from_its_asynchronous_schedule() {
        let s = shipped("consensus-ring-wall.toml");
        let law = consensus(&s);
        let p = predicted_final(&s, law).unwrap();
        // The stepped reference ends at 2.694559 at 15 s, on its way to this limit.
        assert!((p.equilibrium[0] - 2.694562).abs() < 1e-6, "{p:?}");
        assert!(p.basis.contains("hyperperiod"), "{}", p.basis);
        let rate = predicted_sampled_rate(&s, law).unwrap();
        assert!((rate - 0.8756).abs() < 1e-3, "{rate}");
        let run = run_prediction(&s, law).unwrap();
        assert!(run.assumptions.ignored[0].contains("wall clock"));
    }

    #[test]
    fn the_common_input_is_summed_as_the_sampling_does_and_integrated_exactly() {
        let s = shipped("dynamic-consensus.toml");
        let law = consensus(&s);
        let input = input_integral(&s, law).unwrap();
        // ∫₀^40 |sin t|/5 dt: twelve arches of 2, then 1 − cos(40 − 12π).
        let pi = std::f64::consts::PI;
        let exact = (24.0 + 1.0 - (40.0 - 12.0 * pi).cos()) / 5.0;
        assert!(
            (input.exact[0] - exact).abs() < 1e-9,
            "{} vs {exact}",
            input.exact[0]
        );
        let first_order = input.sampled[0] - input.exact[0];
        assert!((first_order + 7.46e-4).abs() < 1e-5, "{first_order}");
        let p = predicted_final(&s, law).unwrap();
        let nu_xi = 1.3 / 7.0;
        assert!((p.equilibrium[0] - (nu_xi + input.sampled[0])).abs() < 1e-12);
        assert!(p.basis.contains("Thm 3.3.3"), "{}", p.basis);
    }

    #[test]
    fn a_diverging_law_has_no_predicted_final_value() {
        let s = shipped("consensus-ring-self-delay-above.toml");
        let law = consensus(&s);
        assert_eq!(predicted_final(&s, law), None);
        let run = run_prediction(&s, law).unwrap();
        assert!(!run.converges && run.equilibrium.is_none());
        assert!(run.rate_per_sec.unwrap() < 0.0);
    }
}
