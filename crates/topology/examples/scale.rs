//! Times the whole fixed-graph analysis (spanning tree, ν, predicted equilibrium, rate, sampled
//! factor) of directed and bidirectional rings of 1,000 and 10,000 agents, for both schemes, and
//! prints the ratio. Run in release: `cargo run --release -p topology --example scale`.
//!
//! The analysis of graphs above `DENSE_LIMIT` agents is sparse (grounded LU and shift-invert
//! Arnoldi), so the 10,000-agent ring should take about ten times the 1,000-agent one.

use std::time::Instant;

use topology::{AnalysisOptions, Digraph, GraphReport, Scheme};

/// The tick, seconds.
const DT: f64 = 0.01;

/// The best of `repeats` wall-clock times of one analysis, in seconds, and its report.
fn time_analysis(graph: &Digraph, scheme: Scheme, repeats: usize) -> (f64, GraphReport) {
    let n = graph.agents();
    let initial: Vec<Vec<f64>> = (0..n).map(|i| vec![i as f64 / n as f64]).collect();
    let options = AnalysisOptions {
        initial: Some(&initial),
        tolerance: Some(1e-3),
        ..AnalysisOptions::new(scheme, DT)
    };
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..repeats {
        let start = Instant::now();
        let report = GraphReport::new(graph, &options);
        best = best.min(start.elapsed().as_secs_f64());
        last = Some(report);
    }
    match last {
        Some(Ok(report)) => (best, report),
        Some(Err(e)) => panic!("the analysis of a ring of {n} failed: {e}"),
        None => panic!("no repeat ran"),
    }
}

fn main() {
    // Either side of the dense limit: the last graph analysed densely, the first sparsely.
    for n in [topology::DENSE_LIMIT, topology::DENSE_LIMIT + 1] {
        let ring = match Digraph::ring(n, 1.0) {
            Ok(g) => g,
            Err(e) => panic!("ring of {n}: {e}"),
        };
        let (secs, report) = time_analysis(&ring, Scheme::Continuous { gamma: 1.0 }, 3);
        println!(
            "continuous, γ = 1: ring of {n:>6}: {:>9.3} ms ({:?} spectrum)",
            secs * 1e3,
            report.spectrum_method
        );
    }
    for (kind, bidirectional) in [("directed", false), ("bidirectional", true)] {
        for (scheme_name, scheme) in [
            ("continuous, γ = 1", Scheme::Continuous { gamma: 1.0 }),
            ("discrete, α_ii = 1", Scheme::Discrete { self_weight: 1.0 }),
        ] {
            compare_sizes(&format!("{kind} {scheme_name}"), bidirectional, scheme);
        }
    }
}

/// Times the rings of 1,000 and 10,000 agents and prints their rates against the closed forms.
fn compare_sizes(name: &str, bidirectional: bool, scheme: Scheme) {
    let mut times = Vec::new();
    for n in [1_000usize, 10_000] {
        let ring = match bidirectional {
            true => Digraph::bidirectional_ring(n, 1.0),
            false => Digraph::ring(n, 1.0),
        };
        let ring = match ring {
            Ok(g) => g,
            Err(e) => panic!("ring of {n}: {e}"),
        };
        let (secs, report) = time_analysis(&ring, scheme, 5);
        // Closed forms, θ = 2π/n. Directed: C = −L with L's eigenvalues 1 − e^{ikθ}, so the
        // rate is γ(1 − cos θ); D = (I + P)/2 has eigenvalues (1 + e^{ikθ})/2, SLEM cos(θ/2).
        // Bidirectional: L's eigenvalues 2 − 2cos kθ, rate γ(2 − 2cos θ); D = (I + P + Pᵀ)/3
        // has eigenvalues (1 + 2cos kθ)/3 ≥ −1/3, SLEM (1 + 2cos θ)/3.
        let theta = 2.0 * std::f64::consts::PI / n as f64;
        let closed_form = match (scheme, bidirectional) {
            (Scheme::Continuous { gamma }, false) => gamma * (1.0 - theta.cos()),
            (Scheme::Continuous { gamma }, true) => gamma * (2.0 - 2.0 * theta.cos()),
            (Scheme::Discrete { .. }, false) => -(theta / 2.0).cos().ln() / DT,
            (Scheme::Discrete { .. }, true) => -((1.0 + 2.0 * theta.cos()) / 3.0).ln() / DT,
            (Scheme::DoubleIntegrator { .. }, _) => f64::NAN,
        };
        println!(
            "{name}: ring of {n:>6}: {:>9.3} ms; rate {:.6e} /s ({:?}; closed form {:.6e}), \
             {} eigenvalues computed",
            secs * 1e3,
            report.convergence_rate.unwrap_or(f64::NAN),
            report.convergence_rate_certainty,
            closed_form,
            report.eigenvalues.len(),
        );
        times.push(secs);
    }
    println!("{name}: 10,000 / 1,000 = {:.2}", times[1] / times[0]);
}
