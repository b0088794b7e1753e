//! `flotilla topology SCENARIO [--json]`: what theory says about the scenario's law on its graph
//! or switching set — chapter 3's analysis where the law asks for it, and otherwise, plainly,
//! that there is none (with the graph's own facts: spanning tree and roots).

use std::path::Path;

use anyhow::Context;
use laws::{Scenario, Theory};
use serde::Serialize;
use topology::{SwitchingReport, TopologyReport};

use crate::exit::{Failure, Outcome, RuntimeContext, UsageContext};
use crate::load;

/// What `topology` prints for a law without a prediction.
#[derive(Debug, Serialize)]
struct NoTheory {
    /// The law the agents run.
    law: &'static str,
    /// Always null: no prediction.
    theory: Option<()>,
    /// Why not.
    reason: String,
    /// Number of agents.
    agents: usize,
    /// Whether the union of the graphs has a spanning tree.
    has_spanning_tree: bool,
    /// The union's roots, 1-based.
    roots: Vec<usize>,
}

/// Prints the analysis as text, or as JSON with `--json`.
pub fn run(path: &Path, json: bool) -> Result<Outcome, Failure> {
    let scenario = load::scenario_file(path)?;
    let law = scenario.law.spec();
    match law.theory(&scenario) {
        Theory::Graph { options, notes } => {
            let report = analyse(&scenario, &options).or_usage()?;
            if json {
                let text = serde_json::to_string_pretty(&report)
                    .context("cannot serialise the report")
                    .or_runtime()?;
                crate::out::say!("{text}")?;
            } else {
                crate::out::say!("law: {}", law.name())?;
                crate::out::write(format_args!("{report}"))?;
                for note in &notes {
                    crate::out::say!("{note}")?;
                }
            }
        }
        Theory::None(reason) => {
            let union = scenario.topology.union();
            let none = NoTheory {
                law: law.name(),
                theory: None,
                reason,
                agents: scenario.topology.agents(),
                has_spanning_tree: union.has_spanning_tree(),
                roots: union.roots().iter().map(|r| r + 1).collect(),
            };
            if json {
                let text = serde_json::to_string_pretty(&none)
                    .context("cannot serialise the report")
                    .or_runtime()?;
                crate::out::say!("{text}")?;
            } else {
                let roots: Vec<String> = none.roots.iter().map(usize::to_string).collect();
                crate::out::say!(
                    "law: {}\ntheory: none — {}\n{} agents; spanning tree: {}; roots: {}",
                    none.law,
                    none.reason,
                    none.agents,
                    if none.has_spanning_tree { "yes" } else { "no" },
                    roots.join(", ")
                )?;
            }
        }
    }
    Ok(Outcome::Done)
}

/// The report of the analysis with the law's `options`: the fixed graph (a consensus law or
/// the double integrator), or the switching set with the realised schedule.
pub fn analyse(
    scenario: &Scenario,
    options: &topology::AnalysisOptions<'_>,
) -> anyhow::Result<TopologyReport> {
    let topo = &scenario.topology;
    if topo.is_switching() {
        let schedule = topo.schedule(&scenario.run);
        let report = SwitchingReport::new(
            topo.graphs(),
            Some(&schedule),
            scenario.run.dt(),
            options.initial,
            &options.ignored,
        )
        .context("cannot analyse the switching set")?;
        return Ok(TopologyReport::Switching(report));
    }
    TopologyReport::fixed(&topo.graphs()[0], options).context("cannot analyse the graph")
}
