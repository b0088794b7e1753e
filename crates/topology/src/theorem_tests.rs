//! Property tests of chapter 3's lemmas and theorems on random digraphs (n in 2..8, random edge
//! sets, weights in [0.1, 3]).

use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

use crate::asynchronous::tests::iterate;
use crate::asynchronous::{AsynchronousAnalysis, UpdateSchedule};
use crate::delay::tests::{simulate, step};
use crate::delay::{DelayAnalysis, DelayedLaw, SelfDelayMargins};
use crate::double_integrator::DoubleIntegratorAnalysis;
use crate::equilibrium::{continuous_nu, discrete_nu};
use crate::graph::{Digraph, Edge};
use crate::matrices::{continuous_matrix, discrete_matrix, discrete_row_totals};
use crate::rate::{
    Certainty, ContinuousSpectrum, DiscreteSpectrum, SpectrumMethod, complex_eigenvalues,
};
use crate::schedule::{Schedule, Switching};
use crate::scheme::Scheme;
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

/// A random digraph on n in 260..360 agents with a spanning tree: a directed ring with random
/// weights in [0.5, 2], a few random chords with weights in [0.1, 3], and a random number of
/// ring links reversed into bidirectional ones. Its slowest eigenvalues are well separated, so
/// Arnoldi stops long before exhausting its Krylov space.
fn large_spanning_digraph() -> impl Strategy<Value = Digraph> {
    (260usize..360, 0usize..20, 0usize..50, any::<u64>()).prop_map(|(n, chords, reversed, seed)| {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut edges: Vec<Edge> = (0..n)
            .map(|i| Edge {
                from: i,
                to: (i + 1) % n,
                weight: rng.random_range(0.5..2.0),
            })
            .collect();
        for _ in 0..reversed {
            let i = rng.random_range(0..n);
            edges.push(Edge {
                from: (i + 1) % n,
                to: i,
                weight: rng.random_range(0.5..2.0),
            });
        }
        for _ in 0..chords {
            edges.push(Edge {
                from: rng.random_range(0..n),
                to: rng.random_range(0..n),
                weight: rng.random_range(0.1..3.0),
            });
        }
        let mut seen = std::collections::HashSet::new();
        edges.retain(|e| e.from != e.to && seen.insert((e.from, e.to)));
        Digraph::new(n, edges).unwrap()
    })
}

/// Whether a sparse estimate agrees with the dense exact value: equal to `tolerance` (relative)
/// when exact, on the right side of it when a bound.
fn agrees(estimate: crate::rate::Estimate, exact: f64, tolerance: f64) -> bool {
    let slack = tolerance * exact.abs();
    match estimate.certainty {
        Certainty::Exact => (estimate.value - exact).abs() <= slack,
        Certainty::LowerBound => estimate.value <= exact + slack,
        Certainty::UpperBound => estimate.value >= exact - slack,
    }
}

/// The Laplacian L = −C.
fn laplacian(g: &Digraph) -> DMatrix<f64> {
    -continuous_matrix(g, 1.0)
}

/// [[0, I], [−L, −γL]]: the continuous double-integrator law on (ξ, ζ).
fn double_integrator_matrix(l: &DMatrix<f64>, gamma: f64) -> DMatrix<f64> {
    let n = l.nrows();
    let mut m = DMatrix::zeros(2 * n, 2 * n);
    m.view_mut((0, n), (n, n))
        .copy_from(&DMatrix::identity(n, n));
    m.view_mut((n, 0), (n, n)).copy_from(&(-l));
    m.view_mut((n, n), (n, n)).copy_from(&(-l * gamma));
    m
}

/// The Laplacian acting on the differences to the last agent, δ_i = x_i − x_{n−1}: L̃ = E L R
/// with E = [I | −1] and R = [I; 0]. Since L1 = 0, E L = L̃ E, and L̃'s eigenvalues are L's
/// without one zero: the disagreement dynamics with the consensus direction quotiented out.
fn disagreement_laplacian(l: &DMatrix<f64>) -> DMatrix<f64> {
    let m = l.nrows() - 1;
    DMatrix::from_fn(m, m, |i, j| l[(i, j)] - l[(m, j)])
}

/// The largest eigenvalue modulus of the sampled double-integrator law on the disagreement
/// subspace: [[I, hI], [−hL̃, I − hγL̃]].
fn sampled_disagreement_radius(l: &DMatrix<f64>, h: f64, gamma: f64) -> f64 {
    let reduced = disagreement_laplacian(l);
    let m = reduced.nrows();
    let mut a = DMatrix::identity(2 * m, 2 * m);
    a.view_mut((0, m), (m, m))
        .copy_from(&(DMatrix::identity(m, m) * h));
    a.view_mut((m, 0), (m, m)).copy_from(&(-&reduced * h));
    a.view_mut((m, m), (m, m))
        .copy_from(&(DMatrix::identity(m, m) - &reduced * (h * gamma)));
    complex_eigenvalues(&a)
        .unwrap()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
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

    /// On small graphs the sparse path exhausts its Krylov space: the same zero count, rate,
    /// Euler factor and SLEM as the dense Schur form, all exact.
    #[test]
    fn sparse_spectra_match_dense_ones_on_small_graphs(
        g in digraph(),
        own in proptest::collection::vec(0.1..3.0f64, 8),
        h in 0.01..0.3f64,
    ) {
        let dense = ContinuousSpectrum::dense(&g).unwrap();
        let sparse = ContinuousSpectrum::sparse(&g).unwrap();
        prop_assert_eq!(sparse.method(), SpectrumMethod::Sparse);
        prop_assert_eq!(sparse.zero_count(), dense.zero_count());
        prop_assert_eq!(sparse.rate(1.0).is_some(), dense.rate(1.0).is_some());
        if let (Some(r), Some(exact)) = (sparse.rate_estimate(1.0), dense.rate(1.0)) {
            prop_assert!(sparse.is_complete());
            prop_assert_eq!(r.certainty, Certainty::Exact);
            prop_assert!((r.value - exact).abs() <= 1e-9 * exact.max(1e-3), "{:?} vs {}", r, exact);
            let f = sparse.euler_factor_estimate(1.0, h).unwrap();
            let exact = dense.euler_factor(1.0, h).unwrap();
            prop_assert!((f.value - exact).abs() <= 1e-9, "{:?} vs {}", f, exact);
        }
        let weights = &own[..g.agents()];
        let dense = DiscreteSpectrum::dense(&g, weights).unwrap();
        let sparse = DiscreteSpectrum::sparse(&g, weights).unwrap();
        prop_assert_eq!(sparse.one_count(), dense.one_count());
        match (sparse.slem_estimate(), dense.slem()) {
            (Some(s), Some(exact)) => {
                prop_assert_eq!(s.certainty, Certainty::Exact);
                prop_assert!((s.value - exact).abs() <= 1e-9, "{:?} vs {}", s, exact);
            }
            (s, d) => prop_assert!(s.is_none() && d.is_none(), "{:?} vs {:?}", s, d),
        }
        // ν of the sparse solve against the dense one.
        if let Some(nu) = continuous_nu(&g) {
            let generator = crate::sparse::Generator::continuous(&g);
            let sparse = crate::equilibrium::sparse_left_null_vector(&generator, &g.roots()).unwrap();
            prop_assert!((DVector::from_vec(sparse) - nu).abs().max() < 1e-12);
        }
    }

    /// The double-integrator threshold (Yu, Chen and Cao 2010): at γ = γ*(1 + ε) every
    /// eigenvalue of [[0, I], [−L, −γL]] but the two zero ones has a negative real part, at
    /// γ*(1 − ε) at least one has a positive real part; with γ* = 0 any γ > 0 is stable.
    #[test]
    fn the_double_integrator_threshold_separates_stable_from_unstable(g in digraph()) {
        prop_assume!(g.has_spanning_tree());
        let analysis = DoubleIntegratorAnalysis::new(&g, 0.01).unwrap();
        let threshold = analysis.continuous_threshold.unwrap();
        let l = laplacian(&g);
        let eps = 0.02;
        let real_parts = |gamma: f64| {
            let mut values = complex_eigenvalues(&double_integrator_matrix(&l, gamma)).unwrap();
            values.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
            // The double zero of the consensus motion (a Jordan block: rounding spreads it to
            // about √ε·‖M‖).
            assert!(values[1].norm() < 1e-6, "{values:?}");
            values[2..].iter().map(|z| z.re).collect::<Vec<f64>>()
        };
        if threshold == 0.0 {
            prop_assert!(real_parts(0.05).iter().all(|&re| re < 0.0));
            return Ok(());
        }
        // How far the crossing roots sit from the axis at γ*(1 ± ε), by the per-eigenvalue
        // formula: skip graphs where that is within rounding of the 2n×2n eigenvalues.
        let margin = |gamma: f64| analysis.continuous_rate(gamma).unwrap().unwrap().abs();
        prop_assume!(margin(threshold * (1.0 + eps)) > 1e-7 && margin(threshold * (1.0 - eps)) > 1e-7);
        let above = real_parts(threshold * (1.0 + eps));
        prop_assert!(above.iter().all(|&re| re < 0.0), "γ*(1+ε) = {}: {:?}", threshold * (1.0 + eps), above);
        let below = real_parts(threshold * (1.0 - eps));
        prop_assert!(below.iter().any(|&re| re > 0.0), "γ*(1−ε) = {}: {:?}", threshold * (1.0 - eps), below);
    }

    /// The sampled range: a γ inside gives spectral radius < 1 on the disagreement subspace of
    /// [[I, hI], [−hL, I − hγL]], a γ just outside either end does not.
    #[test]
    fn the_sampled_double_integrator_range_is_where_the_radius_is_below_one(
        g in digraph(),
        h in 0.01..0.3f64,
    ) {
        prop_assume!(g.has_spanning_tree());
        let analysis = DoubleIntegratorAnalysis::new(&g, h).unwrap();
        let l = laplacian(&g);
        let Some((low, high)) = analysis.sampled_range else {
            // Empty: then no γ on a grid up to 2/(h·min Re ℓ) converges either.
            let top = 4.0 / (h * analysis.laplacian_eigenvalues.iter().map(|l| l.re).fold(f64::MAX, f64::min));
            for k in 1..200 {
                let gamma = top * k as f64 / 200.0;
                prop_assert!(sampled_disagreement_radius(&l, h, gamma) >= 1.0 - 1e-12, "γ = {gamma}");
            }
            return Ok(());
        };
        prop_assert!(low >= h && low < high);
        let eps = 1e-2;
        let factor = |gamma: f64| analysis.sampled_factor(gamma).unwrap().unwrap();
        prop_assume!((factor(low * (1.0 - eps)) - 1.0).abs() > 1e-9);
        prop_assume!((factor(high * (1.0 + eps)) - 1.0).abs() > 1e-9);
        let middle = (low + high) / 2.0;
        let inside = sampled_disagreement_radius(&l, h, middle);
        prop_assert!(inside < 1.0, "γ = {middle} in ({low}, {high}): radius {inside}");
        prop_assert!((inside - factor(middle)).abs() < 1e-9, "{inside} vs {}", factor(middle));
        for gamma in [low * (1.0 - eps), high * (1.0 + eps)] {
            let radius = sampled_disagreement_radius(&l, h, gamma);
            prop_assert!(radius > 1.0, "γ = {gamma} outside ({low}, {high}): radius {radius}");
        }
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(8))]

    /// On graphs of 260–360 agents Arnoldi stops early: an exact rate, factor or SLEM equals
    /// the dense one; a bound lies on its side of it.
    #[test]
    fn sparse_spectra_agree_with_dense_ones_on_large_graphs(
        g in large_spanning_digraph(),
        h in 0.005..0.1f64,
    ) {
        let dense = ContinuousSpectrum::dense(&g).unwrap();
        let sparse = ContinuousSpectrum::sparse(&g).unwrap();
        prop_assert_eq!((sparse.zero_count(), dense.zero_count()), (1, 1));
        let exact = dense.rate(1.0).unwrap();
        let r = sparse.rate_estimate(1.0).unwrap();
        prop_assert!(agrees(r, exact, 1e-7), "rate {:?} vs {}", r, exact);
        let exact = dense.euler_factor(1.0, h).unwrap();
        let f = sparse.euler_factor_estimate(1.0, h).unwrap();
        prop_assert!(agrees(f, exact, 1e-10), "factor {:?} vs {}", f, exact);
        let weights = vec![1.0; g.agents()];
        let exact = DiscreteSpectrum::dense(&g, &weights).unwrap().slem().unwrap();
        let s = DiscreteSpectrum::sparse(&g, &weights).unwrap().slem_estimate().unwrap();
        prop_assert!(agrees(s, exact, 1e-10), "SLEM {:?} vs {}", s, exact);
    }
}

/// ln of the spread of ξ[k], k = 0…ticks, of a delayed law run as written (links skipped for
/// k < d), kept in range: every tick the whole history is shifted by a constant and scaled
/// by a positive number — both commute with the law, which is linear and sees differences only
/// — and the logarithm of the scale is carried along.
fn rescaled_log_spreads(
    g: &Digraph,
    law: DelayedLaw,
    kappa: f64,
    d: usize,
    initial: &[f64],
    ticks: usize,
) -> Vec<f64> {
    // history[j] = ξ[k − j], j = 0…d.
    let mut history: std::collections::VecDeque<Vec<f64>> =
        std::iter::repeat_n(initial.to_vec(), d + 1).collect();
    let mut log_scale = 0.0;
    let mut out = vec![spread(initial).ln()];
    for k in 0..ticks {
        let next = step(g, law, kappa, k < d, &history[0], &history[d]);
        history.pop_back();
        history.push_front(next);
        let centre = history[0][0];
        let size = history.iter().map(|x| spread(x)).fold(0.0, f64::max);
        if size == 0.0 {
            // Exact consensus in finitely many ticks: nothing left to measure.
            break;
        }
        for x in history.iter_mut() {
            x.iter_mut().for_each(|v| *v = (*v - centre) / size);
        }
        log_scale += size.ln();
        out.push(spread(&history[0]).ln() + log_scale);
    }
    out
}

/// max_i ξ_i − min_i ξ_i.
fn spread(x: &[f64]) -> f64 {
    x.iter().cloned().fold(f64::MIN, f64::max) - x.iter().cloned().fold(f64::MAX, f64::min)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Both delayed laws against their direct simulation (links skipped for k < d): every agent
    /// ends at the predicted consensus value (to 1e-9), and the disagreement's envelope decays at
    /// the predicted factor per tick.
    #[test]
    fn delayed_laws_converge_where_and_how_fast_the_augmented_system_says(
        g in digraph(),
        d in 0usize..6,
        gain in 0.1..0.8f64,
        neighbours_delayed in any::<bool>(),
        initial in proptest::collection::vec(0.0..1.0f64, 8),
    ) {
        prop_assume!(g.has_spanning_tree());
        let initial = &initial[..g.agents()];
        let largest_in = (0..g.agents())
            .map(|i| g.in_neighbours(i).iter().map(|e| e.weight).sum::<f64>())
            .fold(0.0, f64::max);
        let (law, kappa) = match neighbours_delayed {
            true => (DelayedLaw::NeighboursDelayed, gain / largest_in),
            false => {
                let margin = SelfDelayMargins::new(&g).unwrap().unwrap().sampled_gain(d);
                (DelayedLaw::SelfDelayed, gain * margin)
            }
        };
        let analysis = DelayAnalysis::new(&g, law, kappa, 1.0, d).unwrap();
        let factor = analysis.factor_per_tick.unwrap();
        prop_assert!(factor < 1.0, "{:?} at hγ = {}: factor {}", law, kappa, factor);
        let per_tick = -factor.ln();
        prop_assume!(per_tick > 1e-3);
        let rows: Vec<Vec<f64>> = initial.iter().map(|&x| vec![x]).collect();
        let predicted = analysis.predicted(&rows).unwrap().unwrap()[0];
        // Settle: the disagreement falls by e^-40 from its start (or to rounding).
        let steps = (40.0 / per_tick).ceil() as usize + d + 50;
        let run = simulate(&g, law, kappa, d, initial, steps);
        for (i, x) in run[steps].iter().enumerate() {
            prop_assert!((x - predicted).abs() < 1e-9, "agent {}: {} vs predicted {}", i + 1, x, predicted);
        }
        // The rate, over a horizon long enough for the slowest mode to dominate: ln of the
        // disagreement's envelope (max spread over a quarter of the run) from the third and
        // fourth quarters. An initial state nearly orthogonal to the slowest mode lets faster
        // modes lead for a while (agent 4 alone off zero on a 4-agent graph, d = 4, read 2 %
        // fast over the second to fourth quarters of 400 / rate ticks), so the run is
        // 2000 / rate ticks long and the first half is left out.
        let ticks = ((2000.0 / per_tick).ceil() as usize).clamp(2000, 400_000);
        let log_spread = rescaled_log_spreads(&g, law, kappa, d, initial, ticks);
        prop_assume!(log_spread.len() == ticks + 1 && log_spread.iter().all(|x| x.is_finite()));
        let envelope = |from: usize, to: usize| {
            log_spread[from..to].iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        };
        let quarter = ticks / 4;
        let measured = (envelope(2 * quarter, 3 * quarter) - envelope(3 * quarter, 4 * quarter))
            / quarter as f64;
        prop_assert!(
            (measured - per_tick).abs() < 0.02 * per_tick,
            "{:?}, d = {}: measured {} per tick, predicted {}", law, d, measured, per_tick
        );
    }
}

/// A random undirected graph on n in 50..300 agents: a random spanning tree (agent i > 0 hears
/// a random earlier agent) and a few random chords, each link both ways with one weight in
/// [0.1, 3]; and random self weights α_ii in [0.1, 3] for D (3.2).
fn undirected_graph() -> impl Strategy<Value = (Digraph, Vec<f64>)> {
    (50usize..300, 0usize..40, any::<u64>()).prop_map(|(n, chords, seed)| {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let mut links: Vec<(usize, usize)> = (1..n).map(|i| (rng.random_range(0..i), i)).collect();
        for _ in 0..chords {
            links.push((rng.random_range(0..n), rng.random_range(0..n)));
        }
        let mut seen = std::collections::HashSet::new();
        links.retain(|&(a, b)| a != b && seen.insert((a.min(b), a.max(b))));
        let edges = links.into_iter().flat_map(|(a, b)| {
            let weight = rng.random_range(0.1..3.0);
            [
                Edge {
                    from: a,
                    to: b,
                    weight,
                },
                Edge {
                    from: b,
                    to: a,
                    weight,
                },
            ]
        });
        let graph = Digraph::new(n, edges.collect::<Vec<_>>()).unwrap();
        let own = (0..n).map(|_| rng.random_range(0.1..3.0)).collect();
        (graph, own)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(16))]

    /// With symmetric links the sparse path stops at the first converged Ritz value (a real
    /// spectrum: the eigenvalue nearest zero is the slowest). On undirected graphs of 50–300
    /// agents its rate is exact and equals the dense one to 1e-8 (relative); the Euler factor
    /// and the SLEM equal the dense ones to 1e-10 when exact and lie on their side when bounds.
    #[test]
    fn the_real_spectrum_path_agrees_with_the_dense_one_on_undirected_graphs(
        (g, own) in undirected_graph(),
        h in 0.005..0.5f64,
    ) {
        let dense = ContinuousSpectrum::dense(&g).unwrap();
        let sparse = ContinuousSpectrum::sparse(&g).unwrap();
        prop_assert_eq!((sparse.zero_count(), dense.zero_count()), (1, 1));
        let exact = dense.rate(1.0).unwrap();
        let r = sparse.rate_estimate(1.0).unwrap();
        prop_assert_eq!(r.certainty, Certainty::Exact);
        prop_assert!(agrees(r, exact, 1e-8), "rate {:?} vs {}", r, exact);
        prop_assert!(sparse.nonzero().iter().all(|l| l.im == 0.0));
        let exact = dense.euler_factor(1.0, h).unwrap();
        let f = sparse.euler_factor_estimate(1.0, h).unwrap();
        prop_assert!(agrees(f, exact, 1e-10), "factor {:?} vs {}", f, exact);
        let dense = DiscreteSpectrum::dense(&g, &own).unwrap();
        let sparse = DiscreteSpectrum::sparse(&g, &own).unwrap();
        let exact = dense.slem().unwrap();
        let s = sparse.slem_estimate().unwrap();
        prop_assert!(agrees(s, exact, 1e-10), "SLEM {:?} vs {}", s, exact);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// The asynchronous prediction against a direct iteration of the maps, tick by tick: on
    /// random graphs with random periods and offsets, every agent ends at the limit of the
    /// hyperperiod map (to 1e-9), and without a spanning tree nothing is predicted.
    #[test]
    fn asynchronous_schedules_converge_where_the_hyperperiod_map_says(
        g in digraph(),
        periods in proptest::collection::vec(1u64..5, 8),
        offsets in proptest::collection::vec(0u64..6, 8),
        gain in 0.1..0.95f64,
        discrete in any::<bool>(),
        initial in proptest::collection::vec(0.0..1.0f64, 8),
    ) {
        let n = g.agents();
        let schedule = UpdateSchedule::new(periods[..n].to_vec(), offsets[..n].to_vec()).unwrap();
        let dt = 0.1;
        // γ with h_i γ Σ_j σ_ij ≤ gain < 1 for every agent: every update a convex combination.
        let largest = (0..n)
            .map(|i| {
                let total: f64 = g.in_neighbours(i).iter().map(|e| e.weight).sum();
                schedule.period_ticks()[i] as f64 * dt * total
            })
            .fold(0.0, f64::max);
        let scheme = match (discrete, largest > 0.0) {
            (true, _) => Scheme::Discrete { self_weight: gain * 3.0 },
            (false, true) => Scheme::Continuous { gamma: gain / largest },
            (false, false) => Scheme::Continuous { gamma: 1.0 },
        };
        let analysis = AsynchronousAnalysis::new(&g, scheme, dt, &schedule).unwrap();
        if !g.has_spanning_tree() {
            prop_assert!(analysis.consensus_weights.is_none() && !analysis.converges());
            return Ok(());
        }
        let factor = analysis.factor_per_hyperperiod.unwrap();
        prop_assert!(factor < 1.0, "factor {}", factor);
        let per_period = -factor.ln();
        prop_assume!(per_period > 1e-2);
        let rows: Vec<Vec<f64>> = initial[..n].iter().map(|&x| vec![x]).collect();
        let limit = analysis.predicted(&rows).unwrap().unwrap()[0];
        let hyperperiods = (35.0 / per_period).ceil() as u64 + 2;
        let ticks = analysis.periodic_from_tick + hyperperiods * analysis.hyperperiod_ticks;
        prop_assume!(ticks < 2_000_000);
        let run = iterate(&g, scheme, dt, &schedule, &initial[..n], ticks);
        for (i, x) in run.iter().enumerate() {
            prop_assert!((x - limit).abs() < 1e-9, "agent {}: {} vs the limit {}", i + 1, x, limit);
        }
    }
}
