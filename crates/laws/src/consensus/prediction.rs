//! What theory predicts for a consensus scenario, where it predicts anything: the final value
//! (Lemma 3.3.2, Thm 3.3.3, Lemma 3.3.5, the leader case of Sec. 3.4.3) and the asymptotic
//! rate. Both runs — reference and distributed — are compared against the same prediction.

use control::links::LinkId;
use rules::Schedule;
use scenario::FaultKind;
use topology::{
    ContinuousSpectrum, DelayAnalysis, DelayedLaw, DiscreteSpectrum, SelfDelayMargins,
    SwitchingVerdict,
};
use wire::AgentId;

use super::{Consensus, Scheme};
use crate::Scenario;

/// A predicted final value and the result it rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// The value every live agent approaches.
    pub equilibrium: Vec<f64>,
    /// Which result gives it.
    pub basis: String,
}

/// The predicted final value of every agent, or `None` where no single value follows from
/// theory (a switching set without a leader, impairments on a fixed graph, agents with
/// different clocks, faults).
///
/// - A **leader** (the union of the graph set has one root and it listens to nobody, Sec. 3.4.3,
///   Fig. 3.7/3.12): everyone follows the leader, whose own value moves only with the common
///   input: ξ_l(0) + Σ h u(t_k) over its updates. Holds under any switching, dropout, delay or
///   noise on followers' links, as long as the leader is never killed.
/// - A **fixed graph** with a spanning tree, perfect links, one clock for all, no faults:
///   νᵀξ(0) with ν of C (3.4) for the continuous law (Lemma 3.3.2) or of D (3.2) for the
///   discrete one (Lemma 3.3.5), plus the common input's sum Σ h u(t_k) (Thm 3.3.3 for the
///   sampled law: νᵀ(I + hγC) = νᵀ, so νᵀξ grows by exactly h u(t_k) per update).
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
    if let Some(delayed) = predicted_delay(scenario, law) {
        if !delayed.converges {
            return None;
        }
        let basis = format!(
            "Σ_j c_j ξ_j(0), c from the left eigenvector for 1 of the {}-state sampled law with a uniform delay of {} ticks, {}",
            scenario.topology.agents() * (delayed.delay_ticks as usize + 1),
            delayed.delay_ticks,
            delayed.law_label()
        );
        return delayed
            .predicted
            .map(|equilibrium| Prediction { equilibrium, basis });
    }
    if scenario.topology.is_switching()
        || !scenario.faults.is_empty()
        || !all_links_perfect(scenario)
    {
        return None;
    }
    let n = scenario.topology.agents();
    let (periods, offsets) = (
        scenario.timing.periods_secs(),
        scenario.timing.start_offsets_secs(),
    );
    let same_clock = (1..n).all(|i| periods[i] == periods[0] && offsets[i] == offsets[0]);
    if !same_clock {
        return None;
    }
    let graph = &scenario.topology.graphs()[0];
    let (nu, basis) = match law.scheme() {
        Scheme::Continuous => (
            topology::continuous_nu(graph)?,
            "νᵀξ(0), ν the left eigenvector of C for 0 (Lemma 3.3.2)",
        ),
        Scheme::Discrete => (
            topology::discrete_nu(graph, &vec![law.self_weight(); n]).ok()??,
            "νᵀξ(0), ν the left eigenvector of D for 1 (Lemma 3.3.5)",
        ),
    };
    let mut value = topology::predicted_equilibrium(&nu, law.initial()).ok()?;
    let basis = if law.has_input() {
        add_input(law, &schedule, AgentId::from_index(0), &mut value);
        format!("{basis} plus Σ h·u(t_k) (Thm 3.3.3, sampled)")
    } else {
        basis.to_string()
    };
    Some(Prediction {
        equilibrium: value,
        basis,
    })
}

/// The asymptotic decay rate of the disagreement in 1/s, for a fixed graph with a spanning
/// tree: γ·min|Re λ| of C for the continuous law, −ln(SLEM of D)/h for the discrete one.
/// `None` for switching sets.
pub fn predicted_rate(scenario: &Scenario, law: &Consensus) -> Option<f64> {
    if scenario.topology.is_switching() {
        return None;
    }
    let graph = &scenario.topology.graphs()[0];
    match law.scheme() {
        Scheme::Continuous => ContinuousSpectrum::of(graph).ok()?.rate(law.gamma()),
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

/// The rate of the law as the agents actually run it: for the continuous law, the forward-Euler
/// factor max|1 + hγλ| per step h turned into 1/s (see `control::consensus`), or with a uniform
/// link delay the rate of the delayed law ([`predicted_delay`]); for the discrete law the same
/// as [`predicted_rate`].
pub fn predicted_sampled_rate(scenario: &Scenario, law: &Consensus) -> Option<f64> {
    if scenario.topology.is_switching() {
        return None;
    }
    if let Some(delayed) = predicted_delay(scenario, law) {
        return delayed.rate_per_sec;
    }
    match law.scheme() {
        Scheme::Continuous => {
            let h = scenario
                .timing
                .periods_secs()
                .first()
                .copied()
                .unwrap_or(scenario.run.dt());
            let factor = ContinuousSpectrum::of(&scenario.topology.graphs()[0])
                .ok()?
                .euler_factor(law.gamma(), h)?;
            Some(topology::rate_of_factor(factor, h))
        }
        Scheme::Discrete => predicted_rate(scenario, law),
    }
}

fn all_links_perfect(scenario: &Scenario) -> bool {
    let union = scenario.topology.union();
    union.edges().iter().all(|e| {
        scenario
            .links
            .model(LinkId {
                from: e.from,
                to: e.to,
            })
            .is_perfect()
    })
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

/// What theory says of a run whose links all carry one fixed delay of d ≥ 1 ticks (the delay
/// Chapter 6 names as open work): the sampled law on the augmented N·(d+1)-state system
/// (`topology::DelayAnalysis`), and for the self-delayed law its delay margins.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayPrediction {
    /// The law the agents run: own value now (`[consensus] self_delay = false`) or d ticks old.
    pub law: DelayedLaw,
    /// d, ticks.
    pub delay_ticks: u64,
    /// The step h = dt, seconds.
    pub step_secs: f64,
    /// hγ.
    pub gain_per_tick: f64,
    /// Whether the delayed law reaches consensus (spanning tree, every other eigenvalue of the
    /// augmented matrix inside the unit circle).
    pub converges: bool,
    /// The consensus value of the delayed law, Σ_j c_j ξ_j(0).
    pub predicted: Option<Vec<f64>>,
    /// The value without delay, νᵀξ(0) (Lemma 3.3.2): what the delay moves it from.
    pub undelayed: Option<Vec<f64>>,
    /// The disagreement factor per tick (second-largest eigenvalue modulus).
    pub factor_per_tick: Option<f64>,
    /// −ln(factor)/h, 1/s.
    pub rate_per_sec: Option<f64>,
    /// The same law without delay, 1/s.
    pub undelayed_rate_per_sec: Option<f64>,
    /// The self-delayed law's margins (absent for the neighbour-delayed law, which has none
    /// while h·γ·Σ_j σ_ij ≤ 1: every update is then a convex combination of past values).
    pub margins: Option<DelayMargins>,
}

impl DelayPrediction {
    /// "own value now" or "own value d ticks old (self-delayed)".
    pub fn law_label(&self) -> &'static str {
        match self.law {
            DelayedLaw::NeighboursDelayed => "own value now, neighbours' d ticks old",
            DelayedLaw::SelfDelayed => {
                "own value as old as the neighbours' (self-delayed, Olfati-Saber and Murray 2004)"
            }
        }
    }
}

/// The delay margins of the self-delayed law on the scenario's graph.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayMargins {
    /// τ* (s): the continuous law ξ̇ = −γLξ(t − τ) converges iff τ < τ*; π/(2γλ_max(L)) on an
    /// undirected graph.
    pub continuous_secs: f64,
    /// κ*(d): the sampled law with this delay converges iff hγ < κ*(d).
    pub sampled_gain: f64,
    /// The largest delay (ticks) at which the sampled law at this hγ converges.
    pub largest_delay_ticks: Option<usize>,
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
