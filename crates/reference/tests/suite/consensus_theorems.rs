//! Chapter 3's theorems checked on the simulated law, on random digraphs (proptest):
//! a spanning tree ⇔ exactly one zero eigenvalue of C (Lemma 3.3.1) ⇔ the simulated
//! disagreement goes to zero (Thm 3.3.2), and then every agent ends at νᵀξ(0) (Lemma 3.3.2).

use laws::Scenario;
use proptest::prelude::*;
use reference::simulate_agents;
use rundata::Collect;
use topology::{ContinuousSpectrum, Digraph, Edge};

/// A random digraph on 2–6 agents: each ordered pair linked with probability ~0.3, weights in
/// [0.1, 3].
fn arb_graph() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64)>)> {
    (2usize..=6).prop_flat_map(|n| {
        let pairs: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|(i, j)| i != j)
            .collect();
        let count = pairs.len();
        (
            Just(n),
            Just(pairs),
            proptest::collection::vec(proptest::bool::weighted(0.3), count),
            proptest::collection::vec(0.1..3.0f64, count),
        )
            .prop_map(|(n, pairs, on, w)| {
                let edges = pairs
                    .iter()
                    .zip(on.iter().zip(&w))
                    .filter(|(_, (on, _))| **on)
                    .map(|(&(from, to), (_, &weight))| (from, to, weight))
                    .collect();
                (n, edges)
            })
    })
}

fn scenario_text(
    n: usize,
    edges: &[(usize, usize, f64)],
    initial: &[f64],
    dt: f64,
    ticks: u64,
) -> String {
    let mut rows = vec![vec![0.0; n]; n];
    for &(from, to, w) in edges {
        rows[to][from] = w;
    }
    let rows: Vec<String> = rows
        .iter()
        .map(|r| {
            format!(
                "[{}]",
                r.iter()
                    .map(|x| format!("{x:?}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    let init: Vec<String> = initial.iter().map(|x| format!("{x:?}")).collect();
    format!(
        "name = \"random\"\n[run]\ndt = {dt:?}\nduration = {:?}\n[topology]\nadjacency = [{}]\n[consensus]\ninitial = [{}]\n",
        ticks as f64 * dt,
        rows.join(", "),
        init.join(", ")
    )
}

fn graph(n: usize, edges: &[(usize, usize, f64)]) -> Digraph {
    Digraph::new(
        n,
        edges
            .iter()
            .map(|&(from, to, weight)| Edge { from, to, weight }),
    )
    .unwrap()
}

/// Each source component's own consensus value: where its agents end up.
fn source_limits(g: &Digraph, initial: &[f64]) -> Vec<f64> {
    g.source_components()
        .iter()
        .map(|component| {
            let index = |a: usize| component.iter().position(|&c| c == a);
            let inner: Vec<Edge> = g
                .edges()
                .iter()
                .filter_map(|e| {
                    Some(Edge {
                        from: index(e.from)?,
                        to: index(e.to)?,
                        weight: e.weight,
                    })
                })
                .collect();
            let sub = Digraph::new(component.len(), inner).unwrap();
            let nu = topology::continuous_nu(&sub).unwrap();
            component
                .iter()
                .enumerate()
                .map(|(k, &a)| nu[k] * initial[a])
                .sum()
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn spanning_tree_iff_simple_zero_iff_simulated_consensus_at_nu_xi0(
        (n, edges) in arb_graph(),
        initial in proptest::collection::vec(0.0..1.0f64, 6),
    ) {
        let initial = &initial[..n];
        let g = graph(n, &edges);
        let spectrum = ContinuousSpectrum::of(&g).unwrap();
        prop_assert_eq!(g.has_spanning_tree(), spectrum.zero_count() == 1, "Lemma 3.3.1");
        let max_in: f64 = (0..n).map(|i| g.in_neighbours(i).iter().map(|e| e.weight).sum::<f64>()).fold(0.0, f64::max);
        let dt = [0.05, 0.02, 0.01, 0.005].into_iter().find(|dt| dt * max_in < 0.5).unwrap();
        if g.has_spanning_tree() {
            let rate = spectrum.rate(1.0).unwrap();
            prop_assume!(rate > 0.05);
            let d0 = initial.iter().cloned().fold(f64::MIN, f64::max) - initial.iter().cloned().fold(f64::MAX, f64::min);
            let ticks = (((d0.max(1e-3) / 1e-8).ln() / rate) / dt).ceil() as u64 + 10;
            prop_assume!(ticks <= 200_000);
            let s = Scenario::from_toml_str(&scenario_text(n, &edges, initial, dt, ticks), "random.toml").unwrap();
            let end = simulate_agents(&s, &mut Collect::default()).unwrap();
            let nu = topology::continuous_nu(&g).unwrap();
            let predicted: f64 = (0..n).map(|i| nu[i] * initial[i]).sum();
            for xi in &end.final_xi {
                prop_assert!((xi[0] - predicted).abs() < 1e-6, "final {} vs νᵀξ(0) = {predicted}", xi[0]);
            }
        } else {
            let limits = source_limits(&g, initial);
            let spread = limits.iter().cloned().fold(f64::MIN, f64::max) - limits.iter().cloned().fold(f64::MAX, f64::min);
            prop_assume!(spread > 0.05);
            let s = Scenario::from_toml_str(&scenario_text(n, &edges, initial, dt, 20_000), "random.toml").unwrap();
            let end = simulate_agents(&s, &mut Collect::default()).unwrap();
            let finals: Vec<&[f64]> = end.final_xi.iter().map(Vec::as_slice).collect();
            let d = control::consensus::disagreement(finals);
            prop_assert!(d >= 0.5 * spread, "no spanning tree yet disagreement {d} (sources apart by {spread})");
        }
    }
}
