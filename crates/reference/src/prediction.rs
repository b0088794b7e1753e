//! What theory predicts for a consensus scenario, where it predicts anything: the final value
//! (Lemma 3.3.2, Thm 3.3.3, Lemma 3.3.5, the leader case of Sec. 3.4.3) and the asymptotic
//! rate. Both runs — reference and distributed — are compared against the same prediction.

use control::links::LinkId;
use scenario::{Consensus, FaultKind, Scenario, Scheme};
use topology::{ContinuousSpectrum, DiscreteSpectrum, SwitchingVerdict};

use crate::timing::UpdateClock;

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
pub fn predicted_final(scenario: &Scenario) -> Option<Prediction> {
    let law = scenario.consensus.as_ref()?;
    let clock = UpdateClock::new(scenario);
    let verdict = SwitchingVerdict::of(&scenario.topology.graphs).ok()?;
    if let Some(leader) = verdict.leader {
        let killed = scenario
            .faults
            .iter()
            .any(|f| f.kind == FaultKind::Kill(leader));
        if !killed {
            let mut value = law.initial[leader].clone();
            add_input(scenario, law, &clock, leader, &mut value);
            return Some(Prediction {
                equilibrium: value,
                basis: format!(
                    "leader: agent {} listens to nobody and roots the union (Sec. 3.4.3)",
                    leader + 1
                ),
            });
        }
    }
    if scenario.topology.is_switching()
        || !scenario.faults.is_empty()
        || !all_links_perfect(scenario)
    {
        return None;
    }
    let n = scenario.topology.agents;
    let same_clock = (1..n).all(|i| {
        scenario.timing.periods_secs[i] == scenario.timing.periods_secs[0]
            && scenario.timing.start_offsets_secs[i] == scenario.timing.start_offsets_secs[0]
    });
    if !same_clock {
        return None;
    }
    let graph = &scenario.topology.graphs[0];
    let (nu, basis) = match law.scheme {
        Scheme::Continuous => (
            topology::continuous_nu(graph)?,
            "νᵀξ(0), ν the left eigenvector of C for 0 (Lemma 3.3.2)",
        ),
        Scheme::Discrete => (
            topology::discrete_nu(graph, &vec![law.self_weight; n]).ok()??,
            "νᵀξ(0), ν the left eigenvector of D for 1 (Lemma 3.3.5)",
        ),
    };
    let mut value = topology::predicted_equilibrium(&nu, &law.initial).ok()?;
    let basis = if law.input.is_some() {
        add_input(scenario, law, &clock, 0, &mut value);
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
pub fn predicted_rate(scenario: &Scenario) -> Option<f64> {
    let law = scenario.consensus.as_ref()?;
    if scenario.topology.is_switching() {
        return None;
    }
    let graph = &scenario.topology.graphs[0];
    match law.scheme {
        Scheme::Continuous => ContinuousSpectrum::of(graph).ok()?.rate(law.gamma),
        Scheme::Discrete => {
            let n = scenario.topology.agents;
            let slem = DiscreteSpectrum::of(graph, &vec![law.self_weight; n])
                .ok()?
                .slem()?;
            let h = scenario
                .timing
                .periods_secs
                .first()
                .copied()
                .unwrap_or(scenario.run.dt);
            (slem > 0.0).then(|| -slem.ln() / h)
        }
    }
}

/// The rate of the law as the agents actually run it: for the continuous law, the forward-Euler
/// factor max|1 + hγλ| per step h turned into 1/s (see `control::consensus`); for the discrete
/// law the same as [`predicted_rate`].
pub fn predicted_sampled_rate(scenario: &Scenario) -> Option<f64> {
    let law = scenario.consensus.as_ref()?;
    if scenario.topology.is_switching() {
        return None;
    }
    match law.scheme {
        Scheme::Continuous => {
            let h = scenario
                .timing
                .periods_secs
                .first()
                .copied()
                .unwrap_or(scenario.run.dt);
            let factor = ContinuousSpectrum::of(&scenario.topology.graphs[0])
                .ok()?
                .euler_factor(law.gamma, h)?;
            Some(topology::rate_of_factor(factor, h))
        }
        Scheme::Discrete => predicted_rate(scenario),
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

/// Adds agent `i`'s integral of the common input over its own updates, Σ h u(t_k), k < K.
fn add_input(
    scenario: &Scenario,
    law: &Consensus,
    clock: &UpdateClock,
    i: usize,
    value: &mut [f64],
) {
    if law.input.is_none() || law.scheme == Scheme::Discrete {
        return;
    }
    let dt = scenario.run.dt;
    let h = clock.step_secs(i);
    let mut u = vec![0.0; value.len()];
    for k in (0..scenario.run.ticks()).filter(|&k| clock.updates_at(i, k)) {
        law.input_at(k as f64 * dt, &mut u);
        for (v, du) in value.iter_mut().zip(&u) {
            *v += h * du;
        }
    }
}
