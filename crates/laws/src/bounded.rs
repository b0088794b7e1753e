//! `[bounded_consensus]`: consensus with bounded inputs, ξ̇ᵢ = Σⱼ aᵢⱼ sat_b(ξⱼ − ξᵢ), where
//! sat_b clips each component to [−b, b] — a law the dissertation does not have: each agent
//! moves towards its neighbours no faster than b per unit of link weight, as an actuator with a
//! rate limit would. Sampled by forward Euler at the agent's step h:
//!
//!   ξᵢ[k+1] = ξᵢ[k] + h Σⱼ aᵢⱼ sat_b(ξⱼ[k] − ξᵢ[k]).
//!
//! What theory says, plainly: sat_b(d) = θ d with θ ∈ (0, 1], so with h Σⱼ aᵢⱼ < 1 (checked)
//! every update is a convex combination of ξᵢ and the values it heard, and the disagreement
//! never grows; but the law is nonlinear, so chapter 3's ν and rates do not apply, and no limit
//! is predicted — except on a symmetric graph (aᵢⱼ = aⱼᵢ), one clock for all, perfect links and
//! no faults, where sat_b is odd and the sum Σᵢ ξᵢ is kept: the agents meet at the average of
//! ξ(0).
//!
//! This one file is the whole law: its section, its checks, the agents it builds, its columns
//! and its report (docs/EXTENDING.md walks through it).

use control::law::{Heard, Law, Snapshot, Step};
use rules::{Resumed, Schedule};
use scenario::{At, Finite, Measures, OneOrList, Positive, ScenarioError, Source, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use crate::consensus::Prediction;
use crate::information::{self, Predictions};
use crate::{Compared, LawError, LawReport, LawSpec, Processes, RunView, Scenario, Tables, Theory};

/// The tables of a bounded-input consensus scenario: `[bounded_consensus]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct BoundedConsensusLaw {
    /// Information-only agents running consensus with bounded inputs, ξ̇ᵢ = Σⱼ aᵢⱼ
    /// sat_b(ξⱼ − ξᵢ).
    pub bounded_consensus: At<BoundedConsensus>,
}

/// `[bounded_consensus]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BoundedConsensus {
    /// The saturation bound b > 0: each component of ξⱼ − ξᵢ counts at most b.
    pub bound: Positive,
    /// ξ_i(0) for every agent: one row of components per agent, or one number each for
    /// scalar states.
    pub initial: At<Vec<At<OneOrList<Finite>>>>,
    #[serde(skip)]
    rows: Vec<Vec<f64>>,
}

/// One agent of the law: its ξᵢ and the bound.
#[derive(Debug, Clone, PartialEq)]
pub struct BoundedAgent {
    xi: Vec<f64>,
    next: Vec<f64>,
    bound: f64,
    /// `max_j max_c |ξⱼ − ξᵢ|` over the values of the latest update.
    sync_error: f64,
}

impl BoundedAgent {
    /// An agent at `xi` with saturation bound `bound`.
    ///
    /// ```
    /// use control::law::{Heard, Law, Step};
    /// let mut agent = laws::bounded::BoundedAgent::new(vec![0.0], 0.5);
    /// let far = [Heard { sender: wire::AgentId::from_index(1), weight: 2.0, value: &[10.0] }];
    /// agent.update(&Step { tick: 0, time: 0.0, h: 0.1, pattern: 0 }, &far);
    /// assert_eq!(agent.state(), [0.1]); // 0 + 0.1 · 2 · sat(10) = 0.1 · 2 · 0.5
    /// ```
    pub fn new(xi: Vec<f64>, bound: f64) -> Self {
        Self {
            next: xi.clone(),
            xi,
            bound,
            sync_error: 0.0,
        }
    }
}

impl Law for BoundedAgent {
    fn state(&self) -> &[f64] {
        &self.xi
    }

    fn update(&mut self, step: &Step, heard: &[Heard<'_>]) {
        self.next.copy_from_slice(&self.xi);
        self.sync_error = 0.0;
        for h in heard.iter().filter(|h| h.value.len() == self.xi.len()) {
            for ((next, own), theirs) in self.next.iter_mut().zip(&self.xi).zip(h.value) {
                let d = theirs - own;
                self.sync_error = self.sync_error.max(d.abs());
                *next += step.h * h.weight * d.clamp(-self.bound, self.bound);
            }
        }
        std::mem::swap(&mut self.xi, &mut self.next);
    }

    fn snapshot(&self, _pattern: usize) -> Snapshot {
        Snapshot {
            xi: self.xi.clone(),
            vehicle: None,
            measures: wire::Measures {
                sync_error: self.sync_error,
                ..wire::Measures::default()
            },
        }
    }
}

impl Tables for BoundedConsensusLaw {
    const TABLES: &'static [&'static str] = &["bounded_consensus"];

    /// One row per agent, and the step bound h Σⱼ aᵢⱼ < 1 that makes each update a convex
    /// combination, on every graph an agent may see.
    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let b = &self.bounded_consensus;
        let mut out = (**b).clone();
        out.rows = check::rows(&b.initial, scenario.topology.agents(), "initial", src)?;
        for g in scenario.topology.graphs() {
            for (i, h) in scenario.timing.periods_secs().iter().enumerate() {
                let total: f64 = g.in_neighbours(i).iter().map(|e| e.weight).sum();
                if h * total >= 1.0 {
                    let a = AgentId::from_index(i);
                    return Err(src.error(
                        b.span(),
                        format!(
                            "the sampled bounded-input law is not a convex combination for agent {a}: h·Σ_j a_{a}j = {h} × {} ≥ 1; make its period or its in-weights smaller",
                            check::tidy(total)
                        ),
                    ));
                }
            }
        }
        Ok(Self {
            bounded_consensus: At::new(b.span(), out),
        })
    }
}

impl BoundedConsensusLaw {
    /// The average of ξ(0), where the sum Σᵢ ξᵢ is kept (module doc), and the result it rests
    /// on.
    fn prediction(&self, s: &Scenario) -> Option<Prediction> {
        let rows = &self.bounded_consensus.rows;
        let graph = match s.topology.graphs() {
            [g] => g,
            _ => return None,
        };
        let symmetric = graph
            .edges()
            .iter()
            .all(|e| graph.weight(e.to, e.from) == Some(e.weight));
        let periods = s.timing.periods_secs();
        let offsets = s.timing.start_offsets_secs();
        let one_clock = periods.iter().all(|&p| p == periods[0]) && offsets.iter().all(|&o| o == 0.0);
        let perfect = graph.edges().iter().all(|e| {
            s.links
                .model(control::links::LinkId { from: e.from, to: e.to })
                .is_perfect()
        });
        if !(symmetric && one_clock && perfect && s.faults.is_empty() && graph.has_spanning_tree()) {
            return None;
        }
        let n = rows.len() as f64;
        let average = (0..self.bounded_consensus.components())
            .map(|c| rows.iter().map(|r| r[c]).sum::<f64>() / n)
            .collect();
        Some(Prediction {
            equilibrium: average,
            basis: "the average of ξ(0): sat_b is odd and the graph symmetric, so Σᵢ ξᵢ is kept".into(),
        })
    }
}

impl BoundedConsensus {
    /// Dimension p of each information state.
    pub fn components(&self) -> usize {
        self.rows.first().map_or(0, Vec::len)
    }
}

impl LawSpec for BoundedConsensusLaw {
    fn name(&self) -> &'static str {
        "consensus with bounded inputs"
    }

    fn agents_hint(&self) -> Option<usize> {
        Some(self.bounded_consensus.initial.len())
    }

    fn measures(&self) -> Measures {
        Measures::Information
    }

    fn processes(&self) -> Processes {
        Processes::Agents {
            state_len: self.bounded_consensus.components(),
        }
    }

    fn build(
        &self,
        _: &Scenario,
        _: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError> {
        let b = &self.bounded_consensus;
        let xi = match resumed {
            Some(r) if r.xi.len() != b.components() => {
                return Err(LawError::Resume(format!(
                    "ξ has {} components, the scenario's ξ has {}",
                    r.xi.len(),
                    b.components()
                )));
            }
            Some(r) => r.xi.to_vec(),
            None => b.rows[agent.index()].clone(),
        };
        Ok(Box::new(BoundedAgent::new(xi, b.bound.get())))
    }

    fn compared(&self) -> Compared {
        Compared::Xi
    }

    fn report(&self, run: &RunView<'_>) -> LawReport {
        let predictions = Predictions {
            equilibrium: self.prediction(run.scenario),
            ..Predictions::default()
        };
        let mut report = LawReport::default();
        information::report(run, &predictions, &mut report);
        report
    }

    fn theory<'a>(&'a self, scenario: &'a Scenario) -> Theory<'a> {
        let average = match self.prediction(scenario) {
            Some(p) => format!(
                "; here the graph is symmetric with one clock, perfect links and no faults, so the agents meet at the average of ξ(0), {}",
                information::vector(&p.equilibrium)
            ),
            None => String::new(),
        };
        Theory::None(format!(
            "consensus with bounded inputs is nonlinear: with h·Σ_j a_ij < 1 each update is a convex combination and the disagreement never grows, but chapter 3's ν, equilibrium and rates do not apply{average}"
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` agents on an undirected ring (weight `w` both ways), `steps` synchronous updates of
    /// `h`; the states after each.
    fn ring(xi0: &[f64], bound: f64, w: f64, h: f64, steps: u64) -> Vec<Vec<f64>> {
        let n = xi0.len();
        let mut agents: Vec<BoundedAgent> =
            xi0.iter().map(|&x| BoundedAgent::new(vec![x], bound)).collect();
        for k in 0..steps {
            let published: Vec<Vec<f64>> = agents.iter().map(|a| a.state().to_vec()).collect();
            for (i, agent) in agents.iter_mut().enumerate() {
                let heard: Vec<Heard<'_>> = [(i + n - 1) % n, (i + 1) % n]
                    .into_iter()
                    .map(|j| Heard {
                        sender: AgentId::from_index(j),
                        weight: w,
                        value: &published[j],
                    })
                    .collect();
                let step = Step { tick: k, time: k as f64 * h, h, pattern: 0 };
                agent.update(&step, &heard);
            }
        }
        agents.iter().map(|a| a.state().to_vec()).collect()
    }

    #[test]
    fn one_update_is_the_sampled_equation() {
        let mut agent = BoundedAgent::new(vec![1.0, -1.0], 0.5);
        let a = [0.0, 3.0]; // differences −1 (clipped to −0.5) and 4 (clipped to 0.5)
        let b = [1.2, -1.1]; // differences 0.2 and −0.1, not clipped
        let heard = [
            Heard { sender: AgentId::from_index(1), weight: 2.0, value: &a },
            Heard { sender: AgentId::from_index(2), weight: 0.5, value: &b },
        ];
        agent.update(&Step { tick: 0, time: 0.0, h: 0.1, pattern: 0 }, &heard);
        let want = [1.0 + 0.1 * (2.0 * -0.5 + 0.5 * 0.2), -1.0 + 0.1 * (2.0 * 0.5 + 0.5 * -0.1)];
        for (x, w) in agent.state().iter().zip(want) {
            assert!((x - w).abs() < 1e-15, "{x} vs {w}");
        }
        assert_eq!(agent.snapshot(0).measures.sync_error, 4.0);
    }

    #[test]
    fn on_a_symmetric_graph_the_agents_meet_at_the_average_and_never_spread() {
        let xi0 = [0.0, 10.0, -4.0, 3.0, 8.0];
        let average = xi0.iter().sum::<f64>() / 5.0;
        let mut last_spread = f64::INFINITY;
        for steps in [1, 10, 100, 1_000, 20_000] {
            let states = ring(&xi0, 0.5, 1.0, 0.1, steps);
            let values: Vec<f64> = states.iter().map(|s| s[0]).collect();
            let sum: f64 = values.iter().sum();
            assert!((sum / 5.0 - average).abs() < 1e-9, "the sum moved: {sum}");
            let spread = values.iter().cloned().fold(f64::MIN, f64::max)
                - values.iter().cloned().fold(f64::MAX, f64::min);
            assert!(spread <= last_spread + 1e-12, "{spread} after {last_spread}");
            last_spread = spread;
        }
        assert!(last_spread < 1e-9, "{last_spread}");
    }

    #[test]
    fn far_apart_the_agents_move_at_the_bounded_speed() {
        // Agent 1 at 0 between two neighbours at 100: it moves h·(2·b) per step, not h·200.
        let states = ring(&[0.0, 100.0, 100.0], 0.5, 1.0, 0.1, 1);
        assert!((states[0][0] - 0.1 * 2.0 * 0.5).abs() < 1e-15);
    }
}
