//! Prints the double-integrator threshold γ* and the sampled range at h = 0.01 s for the
//! shipped example graphs (directed rings of 4–6 agents with unit weights, the six-vehicle
//! graph of Sec. 3.3.1), with the rates on either side of the threshold; then the delay margins
//! of the self-delayed single-integrator law on the same graphs, and both delayed laws at one
//! delay. Run: `cargo run -p topology --example thresholds`.

use topology::{
    AnalysisOptions, DelayAnalysis, DelayedLaw, Digraph, DoubleIntegratorGraphReport, Scheme,
    SelfDelayMargins, examples,
};

fn main() {
    let h = 0.01;
    let mut graphs: Vec<(String, Digraph)> = (4..=6)
        .filter_map(|n| {
            Digraph::ring(n, 1.0)
                .ok()
                .map(|g| (format!("directed ring of {n}"), g))
        })
        .collect();
    graphs.push((
        "six vehicles (Sec. 3.3.1)".to_string(),
        examples::six_vehicles(),
    ));
    for (name, graph) in &graphs {
        println!("== {name}, h = {h} s");
        for gamma in [0.5, 2.0] {
            let options = AnalysisOptions::new(Scheme::DoubleIntegrator { gamma }, h);
            match DoubleIntegratorGraphReport::new(graph, &options) {
                Ok(report) => {
                    if let Some(d) = &report.analysis {
                        println!("{}", summary(d));
                    }
                }
                Err(e) => println!("analysis failed: {e}"),
            }
        }
    }
    let gamma = 5.0;
    graphs.push((
        "bidirectional ring of 6".to_string(),
        match Digraph::bidirectional_ring(6, 1.0) {
            Ok(g) => g,
            Err(e) => panic!("{e}"),
        },
    ));
    for (name, graph) in &graphs {
        println!(
            "== {name}: single integrator, γ = {gamma}, h = {h} s (hγ = {})",
            h * gamma
        );
        let margins = match SelfDelayMargins::new(graph) {
            Ok(Some(m)) => m,
            Ok(None) => {
                println!("no spanning tree");
                continue;
            }
            Err(e) => panic!("{e}"),
        };
        let largest = match margins.largest_delay_ticks(gamma, h) {
            Ok(Some(d)) => format!(
                "{d} ticks ({:.2} s; κ*({d}) = {:.6} > hγ ≥ κ*({}) = {:.6})",
                d as f64 * h,
                margins.sampled_gain(d),
                d + 1,
                margins.sampled_gain(d + 1)
            ),
            Ok(None) => "none: diverges even without delay".to_string(),
            Err(e) => format!("{e}"),
        };
        println!(
            "self delayed: continuous τ* = {:.6} s; sampled: largest delay {largest}",
            margins.continuous_secs(gamma)
        );
        for d in [10usize, 40] {
            for law in [DelayedLaw::NeighboursDelayed, DelayedLaw::SelfDelayed] {
                match DelayAnalysis::new(graph, law, gamma, h, d) {
                    Ok(a) => {
                        let value = a.predicted(&examples_initial(graph.agents()));
                        println!(
                            "  d = {d:>2} ticks, {law:?}: converges {}, factor {:.6} per tick, rate {:.4} /s, equilibrium of ξ_i(0) = i: {:?}",
                            a.converges(),
                            a.factor_per_tick.unwrap_or(f64::NAN),
                            a.rate_per_sec().unwrap_or(f64::NAN),
                            value.ok().flatten(),
                        );
                    }
                    Err(e) => println!("  d = {d}, {law:?}: {e}"),
                }
            }
        }
    }
}

/// ξ_i(0) = i (1-based), one component.
fn examples_initial(agents: usize) -> Vec<Vec<f64>> {
    (1..=agents).map(|i| vec![i as f64]).collect()
}

/// One line per γ: the threshold, the range and the rates.
fn summary(d: &topology::DoubleIntegratorReport) -> String {
    format!(
        "γ* = {:.6}, sampled range {:?}; at γ = {}: continuous {} (rate {:.5} /s), sampled {} (factor {:.8}, rate {:.5} /s)",
        d.continuous_threshold.unwrap_or(f64::NAN),
        d.sampled_range,
        d.gamma,
        if d.continuous_converges {
            "converges"
        } else {
            "diverges"
        },
        d.continuous_rate.unwrap_or(f64::NAN),
        if d.sampled_converges {
            "converges"
        } else {
            "diverges"
        },
        d.sampled_factor_per_tick.unwrap_or(f64::NAN),
        d.sampled_rate_per_sec.unwrap_or(f64::NAN),
    )
}
