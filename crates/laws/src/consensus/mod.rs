//! `[consensus]`: the information-only agents of chapter 3 — the sampled continuous law (3.3),
//! with a common input (3.7), or the discrete law (3.1) — their section, their checks, what
//! theory predicts for them (Lemmas 3.3.2, 3.3.5, Thm 3.3.3, the leader of Sec. 3.4.3, link
//! delays) and their part of the run folder.

mod formula;
mod prediction;

pub use formula::{Formula, FormulaError};
pub use crate::information::{DelayMargins, DelayPrediction, Prediction};
pub use prediction::{
    analysis_options, expected_graph, ignored, input_integral,
    predicted_delay, predicted_final, predicted_rate, predicted_sampled_rate, run_prediction,
    update_schedule,
};

use std::sync::Arc;

use control::consensus::{ConsensusAgent, ConsensusScheme, InputSignal};
use control::law::Law;
use rules::{Resumed, Schedule};
use scenario::{
    At, FaultKind, Finite, Heal, Measures, Mode, OneOrList, Positive, ScenarioError, Source, check,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use wire::AgentId;

use crate::information::{self, Predictions};
use crate::{Compared, LawError, LawReport, LawSpec, Processes, RunView, Scenario, Tables, Theory};

/// About the most tick times at which an input formula is checked to be finite.
const INPUT_SAMPLES: u64 = 10_000;

/// The tables of a consensus scenario: `[consensus]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct ConsensusLaw {
    /// Information-only agents of chapter 3: each holds ξᵢ and runs (3.1), (3.3) or (3.7).
    pub consensus: At<Consensus>,
}

/// `[consensus]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Consensus {
    /// The update law: "continuous", (3.3) sampled at the agent's step (or (3.7) with an
    /// input), or "discrete", (3.1).
    #[serde(default)]
    pub scheme: At<Scheme>,
    /// The gain γ that multiplies C in (3.4): continuous scheme only (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<At<Positive>>,
    /// The weight α_ii of an agent's own value in (3.1): discrete scheme only (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub self_weight: Option<At<Positive>>,
    /// ξ_i(0) for every agent: one row of components per agent, or one number each for
    /// scalar states, e.g. initial = [[0.1, 0.2], [0.3, 0.4]].
    pub initial: At<Vec<At<OneOrList<Finite>>>>,
    /// The common input u(t) of (3.7): one formula of t per component (continuous scheme).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input: Option<At<Vec<At<Formula>>>>,
    /// Whether the agent uses its own value as old as its neighbours' (true) or its current
    /// one (false): with one fixed delay of d ticks on every link, ξ_i[k+1] = ξ_i[k] +
    /// hγ Σ_j σ_ij (ξ_j[k−d] − ξ_i[k−d]) (Olfati-Saber and Murray, IEEE TAC 2004).
    #[serde(default, skip_serializing_if = "is_false")]
    pub self_delay: At<bool>,
    #[serde(skip)]
    rows: Vec<Vec<f64>>,
}

fn is_false(b: &At<bool>) -> bool {
    !**b
}

/// Which consensus law the agents run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "kebab-case")]
pub enum Scheme {
    /// (3.3), or (3.7) with an input, sampled at the agent's step.
    #[default]
    Continuous,
    /// (3.1).
    Discrete,
}

impl Consensus {
    /// The update law.
    pub fn scheme(&self) -> Scheme {
        *self.scheme
    }

    /// γ (continuous scheme).
    pub fn gamma(&self) -> f64 {
        self.gamma.as_ref().map_or(1.0, |g| g.get())
    }

    /// α_ii (discrete scheme).
    pub fn self_weight(&self) -> f64 {
        self.self_weight.as_ref().map_or(1.0, |w| w.get())
    }

    /// ξ_i(0) per agent; every row has the same length p ≥ 1.
    pub fn initial(&self) -> &[Vec<f64>] {
        &self.rows
    }

    /// Dimension p of each information state.
    pub fn components(&self) -> usize {
        self.rows.first().map_or(0, Vec::len)
    }

    /// Whether the agents share a common input u(t).
    pub fn has_input(&self) -> bool {
        self.input.is_some()
    }

    /// Whether the agents run the self-delayed law.
    pub fn self_delay(&self) -> bool {
        *self.self_delay
    }

    /// u(t) evaluated at `t`, written into `out` (zeros without an input).
    pub fn input_at(&self, t: f64, out: &mut [f64]) {
        match &self.input {
            Some(formulas) => {
                for (o, f) in out.iter_mut().zip(formulas.iter()) {
                    *o = f.eval(t);
                }
            }
            None => out.fill(0.0),
        }
    }

    /// The section checked against the scenario (`n` agents), defaults filled in.
    pub(crate) fn resolve(&self, scenario: &Scenario, src: &Source) -> Result<Self, ScenarioError> {
        let mut out = self.clone();
        let continuous_only = |key: &str, what: &str| {
            format!("`{key}` {what} and applies to scheme = \"continuous\" only")
        };
        match *self.scheme {
            Scheme::Discrete => {
                if let Some(v) = &self.gamma {
                    return Err(src.error(
                        v.span(),
                        "`gamma` scales C in (3.3) and applies to scheme = \"continuous\" only; the discrete scheme (3.1) uses `self_weight` and the link weights",
                    ));
                }
                if let Some(v) = &self.input {
                    return Err(src.error(
                        v.span(),
                        continuous_only("input", "is the common input u(t) of (3.7)"),
                    ));
                }
                if *self.self_delay {
                    return Err(src.error(
                        self.self_delay.span(),
                        continuous_only(
                            "self_delay",
                            "delays the agent's own value in the sampled continuous law (3.3)",
                        ),
                    ));
                }
                out.self_weight
                    .get_or_insert(At::unwritten(Positive::known(1.0)));
            }
            Scheme::Continuous => {
                if let Some(v) = &self.self_weight {
                    return Err(src.error(
                        v.span(),
                        "`self_weight` is α_ii of the discrete scheme (3.1) and applies to scheme = \"discrete\" only",
                    ));
                }
                out.gamma.get_or_insert(At::unwritten(Positive::known(1.0)));
            }
        }
        out.rows = check::rows(&self.initial, scenario.topology.agents(), "initial", src)?;
        if let Some(input) = &self.input {
            check_input(input, out.components(), scenario, src)?;
        }
        out.check_self_delay(scenario, src)?;
        stability(&out, scenario, src)?;
        Ok(out)
    }

    /// `self_delay = true` needs what it is defined by: the stepped clock and one fixed delay,
    /// a whole number of ticks, on every link.
    fn check_self_delay(&self, scenario: &Scenario, src: &Source) -> Result<(), ScenarioError> {
        if !*self.self_delay {
            return Ok(());
        }
        let span = self.self_delay.span();
        if scenario.run.mode == Mode::Wall {
            return Err(src.error(
                span,
                "`self_delay` delays the agent's own value by the link delay in ticks, which needs mode = \"stepped\"; in wall mode delays are per message",
            ));
        }
        let Some(secs) = scenario.links.uniform_fixed_delay_secs() else {
            return Err(src.error(
                span,
                "`self_delay` needs one fixed delay on every link (the agent delays its own value by it): give [links] delay = a number of seconds, no `jitter`, and no [[links.override]] with another delay",
            ));
        };
        let dt = scenario.run.dt();
        let ticks = secs / dt;
        if (ticks - ticks.round()).abs() > 1e-9 * ticks.max(1.0) {
            return Err(src.error(
                span,
                format!(
                    "`self_delay` needs the link delay to be a whole number of ticks, but delay = {} s is {} ticks of dt = {} s",
                    check::tidy(secs),
                    check::tidy(ticks),
                    check::tidy(dt)
                ),
            ));
        }
        Ok(())
    }

    /// The agent `agent` running this law, from its initial state or `resumed`.
    pub fn agent(
        &self,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
        delay_ticks: Option<u64>,
    ) -> Result<ConsensusAgent, LawError> {
        let p = self.components();
        let xi = match resumed {
            Some(r) if r.xi.len() != p => {
                return Err(LawError::Resume(format!(
                    "ξ has {} components, the scenario's ξ has {p}",
                    r.xi.len()
                )));
            }
            Some(r) => r.xi.to_vec(),
            None => self.rows[agent.index()].clone(),
        };
        let scheme = match *self.scheme {
            Scheme::Continuous => ConsensusScheme::Continuous {
                gamma: self.gamma(),
            },
            Scheme::Discrete => ConsensusScheme::Discrete {
                self_weight: self.self_weight(),
            },
        };
        let input: Option<InputSignal> = self.input.as_ref().map(|_| {
            let law = self.clone();
            Arc::new(move |t: f64, out: &mut [f64]| law.input_at(t, out)) as InputSignal
        });
        let agent = ConsensusAgent::new(xi, scheme, input);
        // Validation gave a self-delayed law one fixed delay, in whole ticks, on every link.
        Ok(match delay_ticks {
            Some(d) if self.self_delay() => agent.with_self_delay(d),
            _ => agent,
        })
    }
}

/// `input`: one formula of t per component, each finite over the run.
fn check_input(
    input: &At<Vec<At<Formula>>>,
    p: usize,
    scenario: &Scenario,
    src: &Source,
) -> Result<(), ScenarioError> {
    if input.len() != p {
        return Err(src.error(
            input.span(),
            format!(
                "input has {} formula(s) but the information state has {p} component(s): give one formula of t per component",
                input.len()
            ),
        ));
    }
    // Checked at the tick times (every `stride`-th tick for long runs) and at the end.
    let ticks = scenario.run.ticks();
    let stride = ticks.div_ceil(INPUT_SAMPLES).max(1);
    for f in input.iter() {
        for k in (0..=ticks).step_by(stride as usize).chain([ticks]) {
            let t = k as f64 * scenario.run.dt();
            let u = f.eval(t);
            if !u.is_finite() {
                return Err(src.error(
                    f.span(),
                    format!(
                        "input formula \"{}\" is {u} at t = {} s: u(t) must be finite over the whole run",
                        f.source(),
                        check::tidy(t)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The step-size bound of the sampled continuous law (3.3)/(3.7): one forward-Euler step of
/// length h gives ξ[k+1] = (I + hγC) ξ[k], whose row i is stochastic with a positive diagonal
/// exactly when h·γ·Σ_j σ_ij < 1 (`control::consensus`). Every agent's step h is its control
/// period; every graph the agent may see counts, including the graphs healed around killed
/// agents (bypass healing can add links into an agent).
fn stability(c: &Consensus, s: &Scenario, src: &Source) -> Result<(), ScenarioError> {
    if *c.scheme != Scheme::Continuous {
        return Ok(());
    }
    // Where to point: the gain, else the periods, else dt, else the section.
    let span = c
        .gamma
        .as_ref()
        .map(At::span)
        .filter(|s| *s != (0..0))
        .or_else(|| {
            s.timing
                .periods
                .as_ref()
                .map(At::span)
                .filter(|s| *s != (0..0))
        })
        .or_else(|| Some(s.run.dt.span()).filter(|s| *s != (0..0)))
        .unwrap_or_else(|| c.initial.span());
    let n = s.topology.agents();
    let many = s.topology.graphs().len() > 1;
    let gamma = c.gamma();
    // (dead agents, how they died) for the fault-free start and after each kill.
    let mut states: Vec<(Vec<bool>, String)> = vec![(vec![false; n], String::new())];
    let mut dead = vec![false; n];
    for f in &s.faults {
        match f.kind() {
            FaultKind::Kill(a) => {
                dead[a.index()] = true;
                if s.topology.heal == Heal::Bypass {
                    states.push((
                        dead.clone(),
                        format!(
                            ", healed by bypass after the kill of agent {a} at {} s",
                            f.at()
                        ),
                    ));
                }
            }
            FaultKind::Restart(a) => dead[a.index()] = false,
            FaultKind::KillSupervisor
            | FaultKind::RestartSupervisor
            | FaultKind::Freeze(_)
            | FaultKind::Thaw(_)
            | FaultKind::Partition(_)
            | FaultKind::Heal(_) => {}
        }
    }
    for (dead, how) in &states {
        for (k, g) in s.topology.graphs().iter().enumerate() {
            let healed;
            let g = if dead.iter().any(|&d| d) {
                healed = g.bypassing(dead);
                &healed
            } else {
                g
            };
            for i in (0..n).filter(|&i| !dead[i]) {
                let h = s.timing.periods_secs()[i];
                let sum: f64 = g.in_neighbours(i).iter().map(|e| e.weight).sum();
                let product = h * gamma * sum;
                if product >= 1.0 {
                    let graph = if many {
                        format!(" in graph {}", k + 1)
                    } else {
                        String::new()
                    };
                    let a = AgentId::from_index(i);
                    return Err(src.error(
                        span,
                        format!(
                            "the sampled continuous law (3.3) is unstable for agent {a}: h·γ·Σ_j σ_{a}j = {h} × {gamma} × {} = {} ≥ 1{graph}{how} \
                             (h is agent {a}'s control period in seconds, Σ_j σ_{a}j its total in-weight); each step must keep h·γ·Σ_j σ_ij < 1. \
                             Make h < {} s (dt, or its [timing] period), or gamma < {}, or the weights into agent {a} smaller",
                            check::tidy(sum),
                            check::tidy(product),
                            check::short(1.0 / (gamma * sum)),
                            check::short(1.0 / (h * sum)),
                        ),
                    ));
                }
            }
        }
    }
    Ok(())
}

impl Tables for ConsensusLaw {
    const TABLES: &'static [&'static str] = &["consensus"];

    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let consensus = self.consensus.resolve(scenario, src)?;
        Ok(Self {
            consensus: At::new(self.consensus.span(), consensus),
        })
    }
}

/// What theory predicts for a consensus run.
pub(crate) fn predictions(scenario: &Scenario, law: &Consensus) -> Predictions {
    Predictions {
        equilibrium: predicted_final(scenario, law),
        rate: predicted_rate(scenario, law),
        sampled_rate: predicted_sampled_rate(scenario, law),
        delay: predicted_delay(scenario, law),
        converges: information::windows_verdict(scenario),
    }
}

/// Chapter 3's analysis of the graph for this law: the options the summary's prediction uses
/// too, so that both say the same.
pub(crate) fn theory<'a>(scenario: &'a Scenario, law: &'a Consensus) -> Theory<'a> {
    let mut notes = Vec::new();
    let lossy = matches!(expected_graph(scenario, law), std::borrow::Cow::Owned(_));
    if let (true, Some(rate)) = (lossy, predicted_sampled_rate(scenario, law)) {
        notes.push(format!(
            "dropout: the run's summary predicts the rate of the expected graph, each weight times 1 − dropout: {rate:.6} 1/s"
        ));
    }
    Theory::Graph {
        options: analysis_options(scenario, law),
        notes,
    }
}

impl LawSpec for ConsensusLaw {
    fn name(&self) -> &'static str {
        match *self.consensus.scheme {
            Scheme::Continuous if self.consensus.has_input() => "dynamic consensus (3.7)",
            Scheme::Continuous => "consensus (3.3)",
            Scheme::Discrete => "discrete consensus (3.1)",
        }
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
        let law = self
            .consensus
            .agent(agent, resumed, scenario.uniform_delay_ticks())?;
        Ok(Box::new(law))
    }

    fn compared(&self) -> Compared {
        Compared::Xi
    }

    fn report(&self, run: &RunView<'_>) -> LawReport {
        let mut report = LawReport::default();
        let predictions = predictions(run.scenario, &self.consensus);
        information::report(run, &predictions, &mut report);
        report
    }

    fn theory<'a>(&'a self, scenario: &'a Scenario) -> Theory<'a> {
        theory(scenario, &self.consensus)
    }
}
