//! Property tests of chapter 3's lemmas and theorems on random digraphs (n in 2..8, random edge
//! sets, weights in [0.1, 3]).

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

use crate::equilibrium::{continuous_nu, discrete_nu};
use crate::graph::{Digraph, Edge};
use crate::matrices::{continuous_matrix, discrete_matrix, discrete_row_totals};
use crate::rate::{ContinuousSpectrum, DiscreteSpectrum};
use crate::schedule::{Schedule, Switching};
use crate::switching_analysis::{SwitchingVerdict, WindowCheck};

/// A random digraph: n in 2..8, each ordered pair present with a random density, weights in
/// [0.1, 3].
fn digraph() -> impl Strategy<Value = Digraph> {
    (2usize..8)
        .prop_flat_map(|n| {
            let pairs = n * (n - 1);
            (
                Just(n),
                0.0..1.0f64,
                proptest::collection::vec((0.0..1.0f64, 0.1..3.0f64), pairs),
            )
        })
        .prop_map(|(n, density, draws)| {
            let pairs = (0..n)
                .flat_map(|a| (0..n).map(move |b| (a, b)))
                .filter(|(a, b)| a != b);
            let edges = pairs
                .zip(draws)
                .filter(|(_, (u, _))| *u < density)
                .map(|((from, to), (_, weight))| Edge { from, to, weight });
            Digraph::new(n, edges).unwrap()
        })
}

/// ‖M‖_∞, the largest absolute row sum.
fn inf_norm(m: &DMatrix<f64>) -> f64 {
    m.row_iter().map(|r| r.abs().sum()).fold(0.0, f64::max)
}

/// 1νᵀ.
fn ones_nu(nu: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_fn(nu.len(), nu.len(), |_, j| nu[j])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Lemma 3.3.1: C has exactly one zero eigenvalue iff the graph has a spanning tree; in
    /// general the zero eigenvalue's multiplicity (from the Schur form, and the nullity from
    /// the SVD) is the number of source components, and every other eigenvalue lies in the open
    /// left half plane.
    #[test]
    fn spanning_tree_iff_simple_zero_eigenvalue(g in digraph()) {
        let spectrum = ContinuousSpectrum::of(&g).unwrap();
        let sources = g.source_components().len();
        prop_assert_eq!(spectrum.zero_count() == 1, g.has_spanning_tree());
        prop_assert_eq!(spectrum.zero_count(), sources);
        prop_assert!(spectrum.nonzero().iter().all(|l| l.re < 0.0), "{:?}", spectrum.eigenvalues());
        let c = continuous_matrix(&g, 1.0);
        let singular = c.clone().svd(false, false).singular_values;
        let largest = singular.max();
        let nullity = singular.iter().filter(|&&s| s <= 1e-9 * largest.max(f64::MIN_POSITIVE)).count();
        prop_assert_eq!(nullity, sources);
        prop_assert_eq!(c.rank(1e-9 * largest), g.agents() - sources);
    }

    /// Lemma 3.3.2 and "Equilibrium Points": ν ≥ 0, Σν = 1, νᵀC = 0, ν > 0 exactly on the roots
    /// and exactly 0 elsewhere; no ν without a spanning tree.
    #[test]
    fn nu_is_a_distribution_on_the_roots(g in digraph()) {
        let Some(nu) = continuous_nu(&g) else {
            prop_assert!(!g.has_spanning_tree());
            return Ok(());
        };
        let roots = g.roots();
        prop_assert!((nu.sum() - 1.0).abs() < 1e-12);
        for i in 0..g.agents() {
            if roots.contains(&i) {
                prop_assert!(nu[i] > 0.0, "ν_{} = {} on a root", i + 1, nu[i]);
            } else {
                prop_assert_eq!(nu[i], 0.0);
            }
        }
        let c = continuous_matrix(&g, 1.0);
        let residual = (nu.transpose() * &c).abs().max();
        prop_assert!(residual <= 1e-12 * inf_norm(&c), "νᵀC = {}", residual);
    }

    /// Thm 3.3.5 and Lemma 3.3.5: D is row-stochastic with a positive diagonal, νᵀD = νᵀ with
    /// ν_D,i ∝ ν_C,i·(α_ii + Σ_j α_ij), the eigenvalue 1 has the multiplicity of the source
    /// components, and SLEM < 1 with a spanning tree.
    #[test]
    fn d_is_stochastic_and_nu_d_is_its_fixed_point(
        g in digraph(),
        own in proptest::collection::vec(0.1..3.0f64, 8),
    ) {
        let weights = &own[..g.agents()];
        let d = discrete_matrix(&g, weights).unwrap();
        for i in 0..g.agents() {
            prop_assert!((d.row(i).sum() - 1.0).abs() < 1e-14);
            prop_assert!(d[(i, i)] > 0.0);
        }
        prop_assert!(d.iter().all(|&x| x >= 0.0));
        let spectrum = DiscreteSpectrum::of(&g, weights).unwrap();
        prop_assert_eq!(spectrum.one_count(), g.source_components().len());
        match discrete_nu(&g, weights).unwrap() {
            None => prop_assert!(!g.has_spanning_tree() && spectrum.slem().is_none()),
            Some(nu_d) => {
                prop_assert!((nu_d.transpose() * &d - nu_d.transpose()).abs().max() < 1e-13);
                prop_assert!(nu_d.iter().all(|&x| x >= 0.0) && (nu_d.sum() - 1.0).abs() < 1e-12);
                let nu_c = continuous_nu(&g).unwrap();
                let s = discrete_row_totals(&g, weights).unwrap();
                let scaled = DVector::from_iterator(s.len(), nu_c.iter().zip(&s).map(|(v, s)| v * s));
                let scaled = &scaled / scaled.sum();
                prop_assert!((&nu_d - scaled).abs().max() < 1e-12);
                let slem = spectrum.slem();
                prop_assert!(slem.is_none_or(|x| x < 1.0), "SLEM {:?}", slem);
            }
        }
    }

    /// Lemma 3.3.2: e^{Ct} is stochastic with a positive diagonal, and with a spanning tree
    /// e^{Ct} → 1νᵀ (matrix exponential), as does (I + hC)^k (repeated squaring).
    #[test]
    fn the_flow_converges_to_one_nu_transpose(g in digraph()) {
        let n = g.agents();
        let c = continuous_matrix(&g, 1.0);
        let flow = (&c * 0.7).exp();
        for i in 0..n {
            prop_assert!((flow.row(i).sum() - 1.0).abs() < 1e-12);
            prop_assert!(flow[(i, i)] > 0.0);
        }
        prop_assert!(flow.iter().all(|&x| x > -1e-15));
        let Some(nu) = continuous_nu(&g) else { return Ok(()) };
        let rate = ContinuousSpectrum::of(&g).unwrap().rate(1.0).unwrap();
        let limit = ones_nu(&nu);
        let t = 80.0 / rate;
        let late = (&c * t).exp();
        prop_assert!((&late - &limit).abs().max() < 1e-8, "e^(Ct) − 1νᵀ at t = {}", t);
        let h = 0.5 / (inf_norm(&c) / 2.0);
        let mut power = DMatrix::identity(n, n) + &c * h;
        let squarings = (80.0 / (h * rate)).log2().ceil() as u32;
        for _ in 0..squarings {
            power = &power * &power;
        }
        prop_assert!((&power - &limit).abs().max() < 1e-6, "(I + hC)^(2^{})", squarings);
    }

    /// Sec. 3.4: a spanning tree cut into pieces gives graphs none of which spans, whose union
    /// does, rooted at the tree's root alone (a leader, Fig. 3.12). Switching through them, the
    /// window check finds windows, and the exact flows e^{C_k τ} of Thm 3.4.2 drive every agent
    /// to the leader's value.
    #[test]
    fn pieces_of_a_tree_span_only_together(
        n in 3usize..8,
        order in Just(()).prop_perturb(|_, mut rng| {
            let mut v: Vec<usize> = (0..8).collect();
            for k in (1..8).rev() {
                v.swap(k, rng.random_range(0..=k));
            }
            v
        }),
        parents in proptest::collection::vec(0.0..1.0f64, 8),
        weights in proptest::collection::vec(0.1..3.0f64, 8),
        pieces in 2usize..4,
    ) {
        // Nodes in the order of `order` restricted to 0..n; each attaches to an earlier one.
        let nodes: Vec<usize> = order.into_iter().filter(|&v| v < n).collect();
        let tree: Vec<Edge> = (1..n)
            .map(|k| {
                let parent = nodes[(parents[k] * k as f64) as usize];
                Edge { from: parent, to: nodes[k], weight: weights[k] }
            })
            .collect();
        let pieces = pieces.min(n - 1);
        let graphs: Vec<Digraph> = (0..pieces)
            .map(|p| Digraph::new(n, tree.iter().copied().skip(p).step_by(pieces)).unwrap())
            .collect();
        let verdict = SwitchingVerdict::of(&graphs).unwrap();
        prop_assert!(verdict.graphs.iter().all(|v| !v.has_spanning_tree));
        prop_assert!(verdict.union.has_spanning_tree);
        prop_assert_eq!(verdict.leader, Some(nodes[0]));

        let dt = 0.1;
        let schedule = Schedule::realise(&Switching::Cycle { dwell: vec![1.0] }, pieces, dt, 2000, 0);
        let check = WindowCheck::of(&graphs, &schedule, dt).unwrap();
        prop_assert!(check.windows >= 1 && check.frequently_enough(), "{:?}", check);
        prop_assert!(check.longest_window_secs().unwrap() <= pieces as f64 * 1.0 + 1e-9);

        let mut cycle = DMatrix::identity(n, n);
        for g in &graphs {
            cycle = (continuous_matrix(g, 1.0) * 1.0).exp() * cycle;
        }
        for _ in 0..12 {
            cycle = &cycle * &cycle; // 4096 cycles
        }
        let leader = DMatrix::from_fn(n, n, |_, j| if j == nodes[0] { 1.0 } else { 0.0 });
        prop_assert!((cycle - leader).abs().max() < 1e-6);
    }
}
