//! Link delays on the simulated law, on random digraphs (proptest): with one fixed delay of d
//! ticks on every link, the reference — the law the agents run, through the reception rule —
//! does what `laws::consensus::predicted_delay` says from the augmented N·(d+1)-state system: it
//! converges exactly when the prediction says so, to the predicted value, and no slower than the
//! predicted rate;
//! for both the law the agents run by default (own value now) and the self-delayed one.

use laws::Scenario;
use laws::consensus::predicted_delay;
use proptest::prelude::*;
use reference::simulate_agents;
use rundata::Collect;

/// A digraph on 2–5 agents with a spanning tree: the line 1 → 2 → … → N (weights in [0.2, 2])
/// and each other ordered pair linked with probability ~0.3.
fn arb_graph() -> impl Strategy<Value = (usize, Vec<(usize, usize, f64)>)> {
    (2usize..=5).prop_flat_map(|n| {
        let pairs: Vec<(usize, usize)> = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .filter(|&(i, j)| i != j && j != i + 1)
            .collect();
        let count = pairs.len();
        (
            Just(n),
            Just(pairs),
            proptest::collection::vec(proptest::bool::weighted(0.3), count),
            proptest::collection::vec(0.2..2.0f64, count + n),
        )
            .prop_map(move |(n, pairs, on, w)| {
                let mut edges: Vec<(usize, usize, f64)> =
                    (0..n - 1).map(|i| (i, i + 1, w[count + i])).collect();
                edges.extend(
                    pairs
                        .iter()
                        .zip(on.iter().zip(&w))
                        .filter(|(_, (on, _))| **on)
                        .map(|(&(from, to), (_, &weight))| (from, to, weight)),
                );
                (n, edges)
            })
    })
}

const DT: f64 = 0.01;

fn scenario(
    n: usize,
    edges: &[(usize, usize, f64)],
    initial: &[f64],
    (gamma, d, self_delay): (f64, u64, bool),
    ticks: u64,
) -> Scenario {
    let mut rows = vec![vec![0.0; n]; n];
    for &(from, to, w) in edges {
        rows[to][from] = w;
    }
    let row = |r: &[f64]| {
        let parts: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", parts.join(", "))
    };
    let rows: Vec<String> = rows.iter().map(|r| row(r)).collect();
    let text = format!(
        "name = \"random\"\n[run]\ndt = {DT:?}\nduration = {:?}\n[topology]\nadjacency = [{}]\n\
         [links]\ndelay = {:?}\n[consensus]\ngamma = {gamma:?}\nself_delay = {self_delay}\ninitial = {}\n",
        ticks as f64 * DT,
        rows.join(", "),
        d as f64 * DT,
        row(initial),
    );
    Scenario::from_toml_str(&text, "random.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// The disagreement max_i ξ_i − min_i ξ_i at each tick.
fn disagreement(out: &Collect, n: usize) -> Vec<f64> {
    let ticks = out.samples.iter().map(|s| s.tick).max().unwrap_or(0) as usize + 1;
    let mut lo = vec![f64::INFINITY; ticks];
    let mut hi = vec![f64::NEG_INFINITY; ticks];
    for s in &out.samples {
        let k = s.tick as usize;
        lo[k] = lo[k].min(s.xi[0]);
        hi[k] = hi[k].max(s.xi[0]);
    }
    assert_eq!(out.samples.len(), n * ticks);
    hi.iter().zip(&lo).map(|(h, l)| h - l).collect()
}

/// The largest value of `d` over `window` — an envelope that does not see the oscillation of a
/// complex pair of dominant eigenvalues.
fn envelope(d: &[f64], window: std::ops::Range<usize>) -> f64 {
    d[window].iter().cloned().fold(0.0, f64::max)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn the_simulated_delayed_law_does_what_the_augmented_system_predicts(
        (n, edges) in arb_graph(),
        d in 1u64..=6,
        self_delay in proptest::bool::ANY,
        load in 0.1..0.9f64,
    ) {
        // A fixed, generic ξ(0): every mode of the augmented system is excited (a shrunk
        // initial state with zeros can leave the slowest mode out, and the run then decays faster
        // than the rate, which holds for generic initial states).
        let initial: Vec<f64> = (0..n).map(|i| (1.7 * i as f64 + 0.3).sin()).collect();
        let initial = initial.as_slice();
        let max_in = (0..n)
            .map(|i| edges.iter().filter(|e| e.1 == i).map(|e| e.2).sum::<f64>())
            .fold(0.0, f64::max);
        // h·γ·Σ_j σ_ij = load < 1 for the busiest agent (the bound validation enforces).
        let gamma = load / (DT * max_in);
        let probe = scenario(n, &edges, initial, (gamma, d, self_delay), 1);
        let laws::AnyLaw::Consensus(law) = &probe.law else {
            panic!("a [consensus] scenario")
        };
        let p = predicted_delay(&probe, &law.consensus).expect("a uniform fixed delay on a fixed graph");
        let factor = p.factor_per_tick.expect("N ≥ 2 with a spanning tree");
        // Decided runs only: neither stalled on the unit circle nor collapsed to round-off.
        prop_assume!((factor - 1.0).abs() > 2e-4 && factor > 0.8);
        prop_assert_eq!(p.converges, factor < 1.0);
        // e^−30: far enough for the slowest mode to dominate, above round-off.
        let e_folds = 30.0;
        let ticks = ((e_folds / factor.ln().abs()).ceil() as u64 + 4 * d + 20).min(150_000);
        prop_assume!(ticks < 150_000);
        let s = scenario(n, &edges, initial, (gamma, d, self_delay), ticks);
        let mut out = Collect::default();
        let end = simulate_agents(&s, &mut out).unwrap();
        let series = disagreement(&out, n);
        let d0 = series[0];
        prop_assume!(d0 > 1e-3);
        let k = ticks as usize;
        if p.converges {
            let predicted = p.predicted.clone().expect("a consensus value")[0];
            for xi in &end.final_xi {
                prop_assert!(
                    (xi[0] - predicted).abs() < 1e-4 * d0,
                    "final {} vs predicted {predicted} (d0 {d0}, factor {factor})", xi[0]
                );
            }
        } else {
            prop_assert!(series[k] > 1e3 * d0, "no growth: {} from {d0}", series[k]);
        }
        // The rate: the envelope's decay between the middle and the end of the run is no slower
        // than the second-largest eigenvalue modulus allows (asymptotically it is that modulus
        // for a generic ξ(0); with moduli clustered near it the slowest mode may not dominate
        // before round-off, and the run then decays faster — the shipped delay scenarios
        // match it within 1 %).
        let w = (k / 8).max(2 * d as usize + 2);
        let (a, b) = (envelope(&series, k / 2 - w..k / 2), envelope(&series, k - w..k));
        let measured = (b / a).ln() / (k - k / 2) as f64;
        let predicted = factor.ln();
        prop_assert!(
            measured <= predicted + 0.1 * predicted.abs(),
            "ln factor per tick: measured {measured}, predicted {predicted}"
        );
    }
}
