//! The left eigenvector ν and the consensus equilibrium νᵀξ(0) (Lemma 3.3.2, Lemma 3.3.5 and
//! "Equilibrium Points" of Sec. 3.3.1).
//!
//! ν is computed on the roots only: the root component R receives no link from outside, so the
//! rows of C (or D − I) for R only involve R; solving the left null vector of that block and
//! setting ν = 0 elsewhere satisfies νᵀC = 0 on every column. Off the roots ν is therefore
//! *exactly* zero, as the text argues (a node's initial value enters the equilibrium iff it has a
//! directed path to every other node).
//!
//! Graphs of at most [`DENSE_LIMIT`] agents solve that block densely (nalgebra LU); larger ones
//! solve it through the sparse LU of the block grounded at one root ([`GroundedLu`]), in time
//! about linear in the block for rings, lines and trees, and never build an n×n matrix.

use nalgebra::{DMatrix, DVector};

use crate::error::AnalysisError;
use crate::graph::Digraph;
use crate::matrices::{continuous_matrix, discrete_matrix, discrete_row_totals};
use crate::sparse::DENSE_LIMIT;
use crate::sparse::{Generator, GroundedLu};

/// ν of the continuous scheme (3.3)/(3.4): νᵀC = 0, ν ≥ 0, Σν = 1, so that
/// e^{Ct} → 1νᵀ and every ξ_i(t) → νᵀξ(0) (Lemma 3.3.2). Zero exactly off the roots; positive
/// on them. The same for γC, any γ > 0. `None` if the graph has no spanning tree (the zero
/// eigenvalue is not simple and no single equilibrium exists).
///
/// ```
/// use topology::{Digraph, continuous_nu};
/// // 1 ⇄ 2 with σ_12 = 1.5, σ_21 = 2: ν = (4/7, 3/7).
/// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
/// let nu = continuous_nu(&g).unwrap();
/// assert!((nu[0] - 4.0 / 7.0).abs() < 1e-15 && (nu[1] - 3.0 / 7.0).abs() < 1e-15);
/// ```
pub fn continuous_nu(graph: &Digraph) -> Option<DVector<f64>> {
    let roots = graph.roots();
    if roots.is_empty() {
        return None;
    }
    if graph.agents() > DENSE_LIMIT {
        let nu = sparse_left_null_vector(&Generator::continuous(graph), &roots).ok()?;
        return Some(DVector::from_vec(nu));
    }
    left_null_vector_on(&continuous_matrix(graph, 1.0), &roots)
}

/// ν of the discrete scheme (3.1)/(3.2): νᵀD = νᵀ, ν ≥ 0, Σν = 1, so that D^k → 1νᵀ
/// (Lemma 3.3.5, Thm 3.3.5). `self_weights[i]` = α_ii > 0. Zero exactly off the roots.
///
/// In general it differs from [`continuous_nu`]: since D − I = diag(1/s)·C_α with
/// s_i = α_ii + Σ_j α_ij and C_α the matrix (3.4) built from the α weights,
/// ν_D,i ∝ ν_C,i · s_i. `Ok(None)` if the graph has no spanning tree.
///
/// ```
/// use topology::{Digraph, discrete_nu};
/// let g = Digraph::from_adjacency(&[vec![0.0, 1.5], vec![2.0, 0.0]]).unwrap();
/// // s = (1 + 1.5, 1 + 2): ν_D ∝ (4/7 · 2.5, 3/7 · 3) = (10/7, 9/7) → (10/19, 9/19).
/// let nu = discrete_nu(&g, &[1.0, 1.0]).unwrap().unwrap();
/// assert!((nu[0] - 10.0 / 19.0).abs() < 1e-15);
/// ```
pub fn discrete_nu(
    graph: &Digraph,
    self_weights: &[f64],
) -> Result<Option<DVector<f64>>, AnalysisError> {
    let n = graph.agents();
    if n > DENSE_LIMIT {
        let totals = discrete_row_totals(graph, self_weights)?;
        let roots = graph.roots();
        if roots.is_empty() {
            return Ok(None);
        }
        let nu = sparse_left_null_vector(&Generator::discrete(graph, &totals), &roots)?;
        return Ok(Some(DVector::from_vec(nu)));
    }
    let d = discrete_matrix(graph, self_weights)?;
    let roots = graph.roots();
    if roots.is_empty() {
        return Ok(None);
    }
    Ok(left_null_vector_on(&(d - DMatrix::identity(n, n)), &roots))
}

/// The predicted consensus value νᵀξ(0) for vector-valued information states: `initial` has
/// one row ξ_i(0) ∈ ℝ^p per agent; the result has p components, Σ_i ν_i ξ_i(0).
///
/// ```
/// use topology::{continuous_nu, examples, predicted_equilibrium};
/// let nu = continuous_nu(&examples::six_vehicles()).unwrap();
/// let value = predicted_equilibrium(&nu, &examples::six_vehicles_initial()).unwrap();
/// assert!((value[0] - 1.3 / 7.0).abs() < 1e-15 && (value[1] - 2.0 / 7.0).abs() < 1e-15);
/// ```
pub fn predicted_equilibrium(
    nu: &DVector<f64>,
    initial: &[Vec<f64>],
) -> Result<Vec<f64>, AnalysisError> {
    let p = check_initial(initial, nu.len())?;
    let mut value = vec![0.0; p];
    for (weight, row) in nu.iter().zip(initial) {
        if *weight != 0.0 {
            for (v, x) in value.iter_mut().zip(row) {
                *v += weight * x;
            }
        }
    }
    Ok(value)
}

/// Checks one row of p finite components per agent; returns p.
pub(crate) fn check_initial(initial: &[Vec<f64>], agents: usize) -> Result<usize, AnalysisError> {
    if initial.len() != agents {
        return Err(AnalysisError::InitialRows {
            got: initial.len(),
            expected: agents,
        });
    }
    let p = initial.first().map_or(0, Vec::len);
    match initial
        .iter()
        .position(|row| row.len() != p || row.iter().any(|x| !x.is_finite()))
    {
        Some(row) => Err(AnalysisError::InitialRow { row, expected: p }),
        None => Ok(p),
    }
}

/// The nonnegative left null vector, summing to 1, of `generator` (a matrix with zero row sums
/// whose restriction to `roots` is irreducible and closed: no row of `roots` has an entry
/// outside `roots`), zero outside `roots`.
///
/// On the roots it solves Mᵀν_R = 0 with one equation replaced by Σν_R = 1 (nalgebra LU). The
/// replaced system is nonsingular because the null space of the irreducible block is one-
/// dimensional and ν_R is positive. Rounding-level negatives are clamped to zero and the vector
/// renormalised. `None` only if the solve is numerically singular, which finite positive
/// weights of ordinary magnitudes never produce.
fn left_null_vector_on(generator: &DMatrix<f64>, roots: &[usize]) -> Option<DVector<f64>> {
    let signed = left_null_vector_signed_on(generator, roots)?;
    let clamped = signed.map(|x| x.max(0.0));
    let total = clamped.sum();
    if !(total.is_finite() && total > 0.0) {
        return None;
    }
    Some(clamped / total)
}

/// The left null vector, summing to 1, of `generator` (zero row sums, its restriction to
/// `roots` closed and with a one-dimensional null space), zero outside `roots`, as solved:
/// Mᵀν_R = 0 on the roots with the last equation replaced by Σν_R = 1. Nothing is clamped, so
/// a generator with negative off-diagonal entries (a map that is not stochastic) keeps its true
/// signs. `None` if the solve is numerically singular.
pub(crate) fn left_null_vector_signed_on(
    generator: &DMatrix<f64>,
    roots: &[usize],
) -> Option<DVector<f64>> {
    let n = generator.nrows();
    let m = roots.len();
    let mut a = DMatrix::from_fn(m, m, |r, c| generator[(roots[c], roots[r])]);
    a.row_mut(m - 1).fill(1.0);
    let mut b = DVector::zeros(m);
    b[m - 1] = 1.0;
    let solution = a.lu().solve(&b)?;
    if solution.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mut nu = DVector::zeros(n);
    for (k, &r) in roots.iter().enumerate() {
        nu[r] = solution[k];
    }
    Some(nu)
}

/// The nonnegative left null vector, summing to 1, of a sparse `generator` whose restriction to
/// `roots` is irreducible and closed (the root component), zero outside `roots`.
///
/// With ν_r = 1 at the first root r, the columns j ≠ r of νᵀG = 0 on the roots read
/// Bᵀν' = (G_rj)_j for B = −G on the other roots: a nonsingular M-matrix (the block grounded at
/// a node that reaches the whole block), so ν' ≥ 0. Column r then holds as well, since G's rows
/// sum to zero. Rounding-level negatives are clamped and the vector normalised.
pub(crate) fn sparse_left_null_vector(
    generator: &Generator,
    roots: &[usize],
) -> Result<Vec<f64>, AnalysisError> {
    let n = generator.size();
    let mut nu = vec![0.0; n];
    let Some((&r, others)) = roots.split_first() else {
        return Ok(nu);
    };
    nu[r] = 1.0;
    if !others.is_empty() {
        let lu = GroundedLu::new(generator, others)?;
        let mut rhs = vec![0.0; n];
        for (j, value) in generator.row(r) {
            if lu.contains(j) {
                rhs[j] = value;
            }
        }
        lu.solve_transposed(&rhs, &mut nu);
        nu[r] = 1.0;
    }
    let total: f64 = roots.iter().map(|&i| nu[i].max(0.0)).sum();
    if !(total.is_finite() && total > 0.0) {
        return Err(AnalysisError::SingularGroundedMatrix { n: roots.len() });
    }
    for &i in roots {
        nu[i] = nu[i].max(0.0) / total;
    }
    Ok(nu)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples;
    use crate::graph::Edge;

    #[test]
    fn the_six_vehicle_equilibrium_is_1_3_over_7_and_2_over_7() {
        let g = examples::six_vehicles();
        let nu = continuous_nu(&g).unwrap();
        assert!((nu[0] - 4.0 / 7.0).abs() < 1e-15, "ν_1 = {}", nu[0]);
        assert!((nu[1] - 3.0 / 7.0).abs() < 1e-15, "ν_2 = {}", nu[1]);
        assert!(
            nu.iter().skip(2).all(|&x| x == 0.0),
            "ν off the roots: {nu}"
        );
        let value = predicted_equilibrium(&nu, &examples::six_vehicles_initial()).unwrap();
        assert!((value[0] - 1.3 / 7.0).abs() < 1e-15, "τ* = {}", value[0]);
        assert!((value[1] - 2.0 / 7.0).abs() < 1e-15, "s* = {}", value[1]);
        // νᵀC = 0 on every column, for γ = 5 too.
        let residual = nu.transpose() * continuous_matrix(&g, 5.0);
        assert!(residual.abs().max() < 1e-14, "νᵀC = {residual}");
    }

    #[test]
    fn without_the_link_from_2_to_1_everyone_follows_agent_1() {
        let g = examples::six_vehicles_without_link_2_to_1();
        let nu = continuous_nu(&g).unwrap();
        assert_eq!(nu.as_slice(), &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let value = predicted_equilibrium(&nu, &examples::six_vehicles_initial()).unwrap();
        assert_eq!(value, vec![0.1, 0.2]); // τ_1(0), s_1(0), as Fig. 3.7 shows
    }

    #[test]
    fn the_discrete_nu_is_the_continuous_one_weighted_by_row_totals() {
        let g = examples::six_vehicles();
        let weights = [1.0, 2.0, 2.0, 1.0, 1.0, 3.0];
        let nu_c = continuous_nu(&g).unwrap();
        let nu_d = discrete_nu(&g, &weights).unwrap().unwrap();
        let s = discrete_row_totals(&g, &weights).unwrap();
        let scaled: Vec<f64> = nu_c.iter().zip(&s).map(|(v, s)| v * s).collect();
        let total: f64 = scaled.iter().sum();
        for i in 0..6 {
            assert!(
                (nu_d[i] - scaled[i] / total).abs() < 1e-14,
                "agent {}",
                i + 1
            );
        }
        assert!(
            (nu_d[0] - nu_c[0]).abs() > 1e-3,
            "ν_D should differ from ν_C here"
        );
        let d = discrete_matrix(&g, &weights).unwrap();
        assert!((nu_d.transpose() * &d - nu_d.transpose()).abs().max() < 1e-14);
    }

    #[test]
    fn the_sparse_nu_matches_the_dense_one() {
        let g = examples::six_vehicles();
        let weights = [1.0, 2.0, 2.0, 1.0, 1.0, 3.0];
        let roots = g.roots();
        let sparse = sparse_left_null_vector(&Generator::continuous(&g), &roots).unwrap();
        let dense = continuous_nu(&g).unwrap();
        assert!((DVector::from_vec(sparse) - &dense).abs().max() < 1e-15);
        let totals = discrete_row_totals(&g, &weights).unwrap();
        let sparse = sparse_left_null_vector(&Generator::discrete(&g, &totals), &roots).unwrap();
        let dense = discrete_nu(&g, &weights).unwrap().unwrap();
        assert!((DVector::from_vec(sparse.clone()) - &dense).abs().max() < 1e-15);
        assert!(sparse[2..].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn large_graphs_take_the_sparse_path_and_stay_exact() {
        // A directed ring of 3 000 feeding a line of 2 000: ν uniform on the ring, zero on the
        // line, and discrete ν ∝ continuous ν · row totals (Lemma 3.3.5).
        let ring = 3000;
        let n = ring + 2000;
        let mut edges: Vec<Edge> = (0..ring)
            .map(|i| Edge {
                from: i,
                to: (i + 1) % ring,
                weight: 1.0 + (i % 7) as f64,
            })
            .collect();
        edges.extend((ring..n).map(|i| Edge {
            from: i - 1,
            to: i,
            weight: 2.0,
        }));
        let g = Digraph::new(n, edges).unwrap();
        let nu = continuous_nu(&g).unwrap();
        // ν_i times the weight of the link into i is the same around a directed ring (column i
        // of νᵀC = 0 reads ν_{i+1}σ_{i+1,i} = ν_i σ_{i,i−1}).
        let balance: Vec<f64> = (0..ring)
            .map(|i| nu[i] * g.weight((i + ring - 1) % ring, i).unwrap())
            .collect();
        let (lo, hi) = balance
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &b| (lo.min(b), hi.max(b)));
        assert!(hi - lo < 1e-12 * hi, "balance from {lo} to {hi}");
        assert!((nu.sum() - 1.0).abs() < 1e-12);
        assert!(nu.iter().skip(ring).all(|&x| x == 0.0));
        let weights = vec![0.5; n];
        let nu_d = discrete_nu(&g, &weights).unwrap().unwrap();
        let s = discrete_row_totals(&g, &weights).unwrap();
        let scaled: Vec<f64> = (0..n).map(|i| nu[i] * s[i]).collect();
        let total: f64 = scaled.iter().sum();
        assert!((0..n).all(|i| (nu_d[i] - scaled[i] / total).abs() < 1e-15));
    }

    #[test]
    fn no_spanning_tree_means_no_nu() {
        let g = Digraph::new(3, []).unwrap();
        assert_eq!(continuous_nu(&g), None);
        assert_eq!(discrete_nu(&g, &[1.0; 3]), Ok(None));
    }

    #[test]
    fn malformed_initial_states_are_rejected() {
        let nu = DVector::from_vec(vec![0.5, 0.5]);
        assert_eq!(
            predicted_equilibrium(&nu, &[vec![1.0]]),
            Err(AnalysisError::InitialRows {
                got: 1,
                expected: 2
            })
        );
        let e = predicted_equilibrium(&nu, &[vec![1.0, 2.0], vec![1.0]]).unwrap_err();
        assert_eq!(
            e,
            AnalysisError::InitialRow {
                row: 1,
                expected: 2
            }
        );
        assert!(e.to_string().starts_with("row 2 of the initial state"));
        assert!(predicted_equilibrium(&nu, &[vec![1.0], vec![f64::INFINITY]]).is_err());
    }
}
