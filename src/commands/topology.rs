//! `flotilla topology SCENARIO [--json]`: what chapter 3 predicts for the scenario's graph or
//! switching set.

use std::path::Path;

use anyhow::Context;
use scenario::{Scenario, Scheme};
use topology::{AnalysisOptions, GraphReport, SwitchingReport, TopologyReport};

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
        println!("{text}");
    } else {
        match &report {
            TopologyReport::Fixed(r) => print!("{r}"),
            TopologyReport::Switching(r) => print!("{r}"),
        }
    }
    Ok(Outcome::Done)
}

/// The report for a scenario: its fixed graph, or its switching set with the realised schedule.
pub fn analyse(scenario: &Scenario) -> anyhow::Result<TopologyReport> {
    let topo = &scenario.topology;
    let initial = scenario.consensus.as_ref().map(|c| c.initial.as_slice());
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
    let scheme = match scenario.consensus.as_ref().map(|c| (c.scheme, c)) {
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
    };
    let report = GraphReport::new(&topo.graphs[0], &options).context("cannot analyse the graph")?;
    Ok(TopologyReport::Fixed(report))
}
