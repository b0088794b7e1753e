//! `flotilla topology SCENARIO [--json]`: what chapter 3 predicts for the scenario's graph or
//! switching set.

use std::path::Path;

use anyhow::Context;
use scenario::{Agents, ConsensusLaw, Scenario, Scheme};
use topology::{
    AnalysisOptions, DoubleIntegratorOptions, GraphReport, SwitchingReport, TopologyReport,
};

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;

/// Prints the analysis as text, or as JSON with `--json`.
pub fn run(path: &Path, json: bool) -> Result<Outcome, Failure> {
    let scenario = load::scenario_file(path)?;
    let report = analyse(&scenario).or_usage()?;
    if json {
        let text = serde_json::to_string_pretty(&report)
            .context("cannot serialise the report")
            .or_runtime()?;
        crate::out::say!("{text}")?;
    } else {
        match &report {
            TopologyReport::Fixed(r) => crate::out::write(format_args!("{r}"))?,
            TopologyReport::Switching(r) => crate::out::write(format_args!("{r}"))?,
        }
        if let Some(law) = delayed_law(&scenario) {
            crate::out::say!("the scenario's agents run the {law} law ([consensus] self_delay)")?;
        }
    }
    Ok(Outcome::Done)
}

/// The report for a scenario: its fixed graph, or its switching set with the realised schedule.
pub fn analyse(scenario: &Scenario) -> anyhow::Result<TopologyReport> {
    let topo = &scenario.topology;
    let law = scenario.agents.consensus();
    let initial = law.map(|c| c.initial.as_slice());
    let dt = scenario
        .timing
        .periods_secs
        .first()
        .copied()
        .unwrap_or(scenario.run.dt);
    if topo.is_switching() {
        let schedule = topo.schedule(&scenario.run);
        let report = SwitchingReport::new(&topo.graphs, Some(&schedule), scenario.run.dt, initial)
            .context("cannot analyse the switching set")?;
        return Ok(TopologyReport::Switching(report));
    }
    let scheme = match law.map(|c| (c.scheme, c)) {
        Some((Scheme::Discrete, c)) => topology::Scheme::Discrete {
            self_weight: c.self_weight,
        },
        Some((Scheme::Continuous, c)) => topology::Scheme::Continuous { gamma: c.gamma },
        None => topology::Scheme::Continuous { gamma: 1.0 },
    };
    let options = AnalysisOptions {
        scheme,
        dt,
        initial,
        tolerance: Some(
            scenario
                .expect
                .consensus_within
                .unwrap_or(record::DEFAULT_TOLERANCE),
        ),
        // The double-integrator law's γ threshold and sampled range, at its own γ.
        double_integrator: match &scenario.agents {
            Agents::Consensus {
                law: ConsensusLaw::DoubleIntegrator(d),
                ..
            } => Some(DoubleIntegratorOptions {
                gamma: Some(d.gamma),
            }),
            Agents::Consensus {
                law: ConsensusLaw::SingleIntegrator(_) | ConsensusLaw::VirtualStructure(_),
                ..
            }
            | Agents::Formation(_)
            | Agents::Study(_) => None,
        },
        // A uniform fixed link delay of d ≥ 1 ticks: both delayed laws and the margins.
        delay_ticks: match (&scenario.agents, scenario.uniform_delay_ticks()) {
            (
                Agents::Consensus {
                    law: ConsensusLaw::SingleIntegrator(c),
                    ..
                },
                Some(d),
            ) if d > 0 && c.scheme == Scheme::Continuous => Some(d as usize),
            _ => None,
        },
    };
    let report = GraphReport::new(&topo.graphs[0], &options).context("cannot analyse the graph")?;
    Ok(TopologyReport::Fixed(report))
}

/// Which delayed law a scenario with a uniform fixed link delay of d ≥ 1 ticks runs.
fn delayed_law(scenario: &Scenario) -> Option<&'static str> {
    let c = scenario.agents.consensus()?;
    let delayed = scenario.uniform_delay_ticks().is_some_and(|d| d > 0);
    (delayed && c.scheme == Scheme::Continuous).then_some(if c.self_delay {
        "self-delayed"
    } else {
        "neighbours-delayed"
    })
}
