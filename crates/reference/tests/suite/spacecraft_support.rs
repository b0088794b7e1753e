//! Shared by the `spacecraft_*` tests: load a shipped scenario, run the formation reference, and
//! measure what Figs. 4.6–4.9 plot, straight from the samples.

use std::collections::BTreeMap;
use std::path::Path;

use control::attitude::aligned_distance;
use control::formation::average_coordination_error;
use control::spacecraft::SpacecraftState;
use control::virtual_structure::CoordinationVector;
use laws::Scenario;
use reference::{AgentsOutcome, simulate_agents};
use rundata::{Collect, Sample};

/// Reads `scenarios/<file>`.
pub fn text(file: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios")
        .join(file);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Parses scenario text.
pub fn parse(text: &str, name: &str) -> Scenario {
    Scenario::from_toml_str(text, name).unwrap_or_else(|e| panic!("{e}"))
}

/// One run: the outcome and everything recorded.
pub struct Run {
    pub scenario: Scenario,
    pub outcome: AgentsOutcome,
    pub out: Collect,
}

pub fn run(scenario: Scenario) -> Run {
    let mut out = Collect::default();
    let outcome = simulate_agents(&scenario, &mut out).expect("a formation scenario");
    Run {
        scenario,
        outcome,
        out,
    }
}

pub fn run_file(file: &str) -> Run {
    run(parse(&text(file), file))
}

/// The run as its law sees it for its part of the run folder (every agent alive at the end:
/// the shipped formations have no faults).
pub fn view(run: &Run) -> laws::RunView<'_> {
    laws::RunView {
        scenario: &run.scenario,
        samples: &run.out.samples,
        events: &run.out.events,
        alive: &run.outcome.alive,
        simulate: &reference::collect,
    }
}

/// Samples grouped by tick, agents in order.
pub fn by_tick(samples: &[Sample]) -> BTreeMap<u64, Vec<&Sample>> {
    let mut m: BTreeMap<u64, Vec<&Sample>> = BTreeMap::new();
    for s in samples {
        m.entry(s.tick).or_default().push(s);
    }
    for v in m.values_mut() {
        v.sort_by_key(|s| s.agent);
    }
    m
}

pub fn xi(s: &Sample) -> CoordinationVector {
    CoordinationVector::from_slice(&s.xi).unwrap()
}

pub fn state(s: &Sample) -> SpacecraftState {
    SpacecraftState::from_slice(&s.vehicle.as_ref().unwrap().state).unwrap()
}

pub fn desired(s: &Sample) -> SpacecraftState {
    SpacecraftState::from_slice(&s.vehicle.as_ref().unwrap().desired).unwrap()
}

/// Fig. 4.6: (time, (1/N) Σ ‖ξ_i − ξ̄‖) per tick with all N agents recorded.
pub fn coordination(run: &Run) -> Vec<(f64, f64)> {
    let n = run.scenario.topology.agents();
    by_tick(&run.out.samples)
        .values()
        .filter(|v| v.len() == n)
        .map(|v| {
            let xis: Vec<CoordinationVector> = v.iter().map(|s| xi(s)).collect();
            (v[0].time, average_coordination_error(&xis))
        })
        .collect()
}

/// Fig. 4.7: (time, ‖r_i − r_i^d‖, ‖q_i − q_i^d‖) of agent `agent` (0-based).
pub fn tracking(run: &Run, agent: usize) -> Vec<(f64, f64, f64)> {
    let mut v: Vec<(f64, f64, f64)> = run
        .out
        .samples
        .iter()
        .filter(|s| s.agent.index() == agent)
        .map(|s| {
            let (x, d) = (state(s), desired(s));
            (
                s.time,
                (x.position - d.position).norm(),
                aligned_distance(&x.attitude, &d.attitude),
            )
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

/// Fig. 4.8: per tick, |‖r1−r2‖ − ‖r1−r6‖|, |‖r3−r7‖ − ‖r5−r9‖| and ‖q1−q4‖, ‖q4−q7‖,
/// ‖q7−q1‖ (1-based agents as in the text).
pub fn relative(run: &Run) -> Vec<(f64, [f64; 5])> {
    let n = run.scenario.topology.agents();
    by_tick(&run.out.samples)
        .values()
        .filter(|v| v.len() == n)
        .map(|v| {
            let x: Vec<SpacecraftState> = v.iter().map(|s| state(s)).collect();
            let d = |a: usize, b: usize| (x[a - 1].position - x[b - 1].position).norm();
            let q = |a: usize, b: usize| aligned_distance(&x[a - 1].attitude, &x[b - 1].attitude);
            (
                v[0].time,
                [
                    (d(1, 2) - d(1, 6)).abs(),
                    (d(3, 7) - d(5, 9)).abs(),
                    q(1, 4),
                    q(4, 7),
                    q(7, 1),
                ],
            )
        })
        .collect()
}

/// Fig. 4.9: (time, [f_x, f_y, f_z, τ_x, τ_y, τ_z]) of agent `agent`.
pub fn controls(run: &Run, agent: usize) -> Vec<(f64, [f64; 6])> {
    let mut v: Vec<(f64, [f64; 6])> = run
        .out
        .samples
        .iter()
        .filter(|s| s.agent.index() == agent)
        .map(|s| {
            let c = &s.vehicle.as_ref().unwrap().controls;
            (s.time, [c[0], c[1], c[2], c[3], c[4], c[5]])
        })
        .collect();
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v
}

pub fn max_of(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(0.0, f64::max)
}

/// ∫ f dt by the rectangle rule over a time series.
pub fn integral(series: &[(f64, f64)]) -> f64 {
    series.windows(2).map(|w| w[1].1 * (w[1].0 - w[0].0)).sum()
}
