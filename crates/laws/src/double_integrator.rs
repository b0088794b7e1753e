//! `[double_integrator]`: information-only agents running double-integrator consensus,
//! ξ̇ᵢ = ζᵢ, ζ̇ᵢ = −Σⱼ aᵢⱼ[(ξᵢ − ξⱼ) + γ(ζᵢ − ζⱼ)] (Ren, "On consensus algorithms for
//! double-integrator dynamics", IEEE TAC 2008 — the next step the dissertation's final chapter
//! names), sampled at each agent's own step (`control::double_integrator`), with its γ
//! threshold (`topology::DoubleIntegratorAnalysis`).

use control::double_integrator::DoubleIntegratorAgent;
use control::law::Law;
use rules::{Resumed, Schedule};
use scenario::{At, Finite, Measures, OneOrList, Positive, ScenarioError, Source, check};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use topology::DoubleIntegratorAnalysis;
use wire::AgentId;

use crate::information::{self, Predictions};
use crate::{Compared, LawError, LawReport, LawSpec, Processes, RunView, Scenario, Tables, Theory};

/// The tables of a double-integrator scenario: `[double_integrator]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct DoubleIntegratorLaw {
    /// Information-only agents running double-integrator consensus: each publishes [ξᵢ, ζᵢ].
    pub double_integrator: At<DoubleIntegrator>,
}

/// `[double_integrator]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DoubleIntegrator {
    /// The velocity gain γ of the double-integrator law.
    #[serde(default = "one")]
    pub gamma: Positive,
    /// ξ_i(0) for every agent: one row of components per agent, or one number each.
    pub initial: At<Vec<At<OneOrList<Finite>>>>,
    /// ζ_i(0) for every agent, of the dimension of ξ_i(0) (default: zeros).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial_rates: Option<At<Vec<At<OneOrList<Finite>>>>>,
    #[serde(skip)]
    rows: (Vec<Vec<f64>>, Vec<Vec<f64>>),
}

fn one() -> Positive {
    Positive::known(1.0)
}

impl DoubleIntegrator {
    /// Dimension p of each position ξᵢ (an agent publishes `[ξᵢ, ζᵢ]`, 2p numbers).
    pub fn components(&self) -> usize {
        self.rows.0.first().map_or(0, Vec::len)
    }

    /// γ.
    pub fn gamma(&self) -> f64 {
        self.gamma.get()
    }

    /// The analysis of the sampled law on a fixed graph with one step h for all.
    fn analysis(&self, scenario: &Scenario) -> Option<DoubleIntegratorAnalysis> {
        let periods = scenario.timing.periods_secs();
        let h = *periods.first()?;
        if scenario.topology.is_switching() || periods.iter().any(|&p| p != h) {
            return None;
        }
        DoubleIntegratorAnalysis::new(&scenario.topology.graphs()[0], h).ok()
    }
}

impl Tables for DoubleIntegratorLaw {
    const TABLES: &'static [&'static str] = &["double_integrator"];

    fn resolve(&self, scenario: &Scenario, src: &Source<'_>) -> Result<Self, ScenarioError> {
        let d = &self.double_integrator;
        let n = scenario.topology.agents();
        let initial = check::rows(&d.initial, n, "initial", src)?;
        let p = initial[0].len();
        let rates = match &d.initial_rates {
            None => vec![vec![0.0; p]; n],
            Some(v) => {
                let rates = check::rows(v, n, "initial_rates", src)?;
                if rates[0].len() != p {
                    return Err(src.error(
                        v.span(),
                        format!(
                            "initial_rates rows have {} component(s) but initial rows have {p}: ζ_i(0) has the dimension of ξ_i(0)",
                            rates[0].len()
                        ),
                    ));
                }
                rates
            }
        };
        let mut out = (**d).clone();
        out.initial_rates = Some(
            d.initial_rates
                .clone()
                .unwrap_or_else(|| check::written_rows(&rates)),
        );
        out.rows = (initial, rates);
        Ok(Self {
            double_integrator: At::new(d.span(), out),
        })
    }
}

impl LawSpec for DoubleIntegratorLaw {
    fn name(&self) -> &'static str {
        "double-integrator consensus"
    }

    fn agents_hint(&self) -> Option<usize> {
        Some(self.double_integrator.initial.len())
    }

    fn measures(&self) -> Measures {
        Measures::Information
    }

    fn processes(&self) -> Processes {
        Processes::Agents {
            state_len: 2 * self.double_integrator.components(),
        }
    }

    fn build(
        &self,
        _: &Scenario,
        _: &Schedule,
        agent: AgentId,
        resumed: Option<Resumed<'_>>,
    ) -> Result<Box<dyn Law>, LawError> {
        let d = &self.double_integrator;
        let i = agent.index();
        let len = 2 * d.components();
        match resumed {
            None => Ok(Box::new(DoubleIntegratorAgent::new(
                d.rows.0[i].clone(),
                d.rows.1[i].clone(),
                d.gamma(),
            ))),
            Some(r) if r.xi.len() == len => Ok(Box::new(DoubleIntegratorAgent::from_state(
                r.xi.to_vec(),
                d.gamma(),
            ))),
            Some(r) => Err(LawError::Resume(format!(
                "[ξ, ζ] has {} components, the scenario's has {len}",
                r.xi.len()
            ))),
        }
    }

    fn compared(&self) -> Compared {
        Compared::Xi
    }

    fn report(&self, run: &RunView<'_>) -> LawReport {
        let d = &self.double_integrator;
        let analysis = d.analysis(run.scenario);
        let predictions = Predictions {
            rate: analysis
                .as_ref()
                .and_then(|a| a.continuous_rate(d.gamma()).ok().flatten()),
            sampled_rate: analysis
                .as_ref()
                .and_then(|a| a.sampled_rate(d.gamma()).ok().flatten()),
            ..Predictions::default()
        };
        let mut report = LawReport::default();
        information::report(run, &predictions, &mut report);
        report
    }

    fn theory<'a>(&'a self, scenario: &'a Scenario) -> Theory<'a> {
        if scenario.topology.is_switching() {
            return Theory::None(
                "the double-integrator analysis is of one fixed graph; this scenario switches \
                 between graphs"
                    .to_string(),
            );
        }
        let options = topology::AnalysisOptions {
            tolerance: Some(
                scenario
                    .expect
                    .consensus_within()
                    .unwrap_or(information::DEFAULT_TOLERANCE),
            ),
            updates: crate::consensus::update_schedule(scenario),
            ignored: crate::consensus::ignored(scenario, false),
            ..topology::AnalysisOptions::new(
                topology::Scheme::DoubleIntegrator {
                    gamma: self.double_integrator.gamma(),
                },
                scenario.run.dt(),
            )
        };
        Theory::Graph {
            options,
            notes: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::AnyLaw;

    #[test]
    fn the_theory_is_the_double_integrator_law_at_its_own_gain() {
        let path = format!(
            "{}/../../scenarios/double-integrator-below.toml",
            env!("CARGO_MANIFEST_DIR")
        );
        let text = std::fs::read_to_string(path).unwrap();
        let s = Scenario::from_toml_str(&text, "double-integrator-below.toml").unwrap();
        let AnyLaw::DoubleIntegrator(law) = &s.law else {
            panic!("not a double integrator")
        };
        let Theory::Graph { options, .. } = law.theory(&s) else {
            panic!("no theory")
        };
        assert_eq!(
            options.scheme,
            topology::Scheme::DoubleIntegrator { gamma: 0.5 }
        );
        let report = topology::TopologyReport::fixed(&s.topology.graphs()[0], &options).unwrap();
        let topology::TopologyReport::DoubleIntegrator(r) = report else {
            panic!("not the double integrator's report")
        };
        assert!(!r.prediction.unwrap().converges);
    }
}
