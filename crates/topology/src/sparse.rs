//! Sparse generators and their LU factors, for the analysis of large graphs.
//!
//! A *generator* is a matrix G with nonnegative off-diagonal entries and zero row sums: C of
//! (3.4), or D − I for D of (3.2) (D − I = diag(1/s)·C_α, s_i = α_ii + Σ_j α_ij). Deleting the
//! row and column of a root r from −G leaves a *grounded* matrix B: a Z-matrix (off-diagonal
//! entries ≤ 0) that is diagonally dominant by rows and nonsingular, because r reaches every node
//! (the grounded Laplacian of a graph is nonsingular iff the removed node is a root). B is then a
//! nonsingular M-matrix, and so is every symmetric permutation of it: Gaussian elimination
//! without pivoting runs through with positive pivots and every Schur complement is again an
//! M-matrix, which keeps it stable. [`GroundedLu`] factors B in a minimum-degree order, so that
//! rings, lines, trees and other graphs with small separators factor in near-linear time.

use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap};

use crate::error::AnalysisError;
use crate::graph::Digraph;

/// Graphs of at most this many agents are analysed densely (every eigenvalue, O(n³)); larger
/// ones by sparse shift-invert Arnoldi (the eigenvalues nearest zero).
pub const DENSE_LIMIT: usize = 256;

/// A generator G (zero row sums, nonnegative off-diagonal) stored by rows: row i lists the
/// senders j with G_ij > 0, sorted, and the diagonal is −Σ_j G_ij.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Generator {
    /// `row_start[i]..row_start[i + 1]` indexes `columns` and `values` for row i.
    row_start: Vec<usize>,
    columns: Vec<usize>,
    values: Vec<f64>,
    /// G_ii = −Σ_j G_ij (≤ 0).
    diagonal: Vec<f64>,
    /// Whether every link j → i has a link i → j of the same weight (σ_ij = σ_ji).
    symmetric_links: bool,
}

impl Generator {
    /// C of (3.4) with γ = 1: G_ij = σ_ij, the weight of the link j → i.
    pub(crate) fn continuous(graph: &Digraph) -> Self {
        Self::from_rows(graph, |_| 1.0)
    }

    /// D − I for D of (3.2): G_ij = α_ij / s_i with s_i = `row_totals[i]` = α_ii + Σ_j α_ij.
    pub(crate) fn discrete(graph: &Digraph, row_totals: &[f64]) -> Self {
        Self::from_rows(graph, |i| 1.0 / row_totals[i])
    }

    fn from_rows(graph: &Digraph, row_scale: impl Fn(usize) -> f64) -> Self {
        let n = graph.agents();
        let mut row_start = Vec::with_capacity(n + 1);
        let mut columns = Vec::with_capacity(graph.edges().len());
        let mut values = Vec::with_capacity(graph.edges().len());
        let mut diagonal = Vec::with_capacity(n);
        row_start.push(0);
        for i in 0..n {
            let scale = row_scale(i);
            let mut total = 0.0;
            for e in graph.in_neighbours(i) {
                columns.push(e.from);
                values.push(e.weight * scale);
                total += e.weight * scale;
            }
            diagonal.push(-total);
            row_start.push(columns.len());
        }
        let symmetric_links = graph
            .edges()
            .iter()
            .all(|e| graph.weight(e.to, e.from) == Some(e.weight));
        Self {
            row_start,
            columns,
            values,
            diagonal,
            symmetric_links,
        }
    }

    /// Number of rows.
    pub(crate) fn size(&self) -> usize {
        self.diagonal.len()
    }

    /// The off-diagonal entries of row i as (column, value).
    pub(crate) fn row(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let span = self.row_start[i]..self.row_start[i + 1];
        self.columns[span.clone()]
            .iter()
            .copied()
            .zip(self.values[span].iter().copied())
    }

    /// G_ii.
    pub(crate) fn diagonal(&self, i: usize) -> f64 {
        self.diagonal[i]
    }

    /// max_i |G_ii|: every eigenvalue of G lies in a Gershgorin disc centred at G_ii with radius
    /// |G_ii| (the off-diagonal row sum), so in the disc |λ + g| ≤ g for g = this value.
    pub(crate) fn largest_diagonal(&self) -> f64 {
        self.diagonal.iter().fold(0.0, |m, d| m.max(d.abs()))
    }

    /// Whether every eigenvalue of G is real. Both generators are G = diag(r)·K with r > 0
    /// (r = 1 for C, r_i = 1/s_i for D − I) and K_ij = σ_ij off the diagonal, K_ii = −Σ_j σ_ij;
    /// with symmetric links K is symmetric, and G is similar to the symmetric
    /// diag(r)^½ K diag(r)^½, so its spectrum is real (and in [−2g, 0] by Gershgorin).
    pub(crate) fn has_real_spectrum(&self) -> bool {
        self.symmetric_links
    }

    /// y = G x.
    #[cfg(test)]
    pub(crate) fn apply(&self, x: &[f64], y: &mut [f64]) {
        for (i, out) in y.iter_mut().enumerate() {
            *out = self.diagonal[i] * x[i] + self.row(i).map(|(j, v)| v * x[j]).sum::<f64>();
        }
    }
}

/// An LU factorisation P B Pᵀ = L U of the grounded matrix B = −G restricted to `nodes`
/// (every node but the chosen root of the block), with P a minimum-degree order.
#[derive(Debug, Clone)]
pub(crate) struct GroundedLu {
    /// The nodes of B in elimination order: `order[k]` is the node eliminated k-th.
    order: Vec<usize>,
    /// Position in `order` of each node of the generator, `usize::MAX` if not in B.
    position: Vec<usize>,
    /// Strictly lower part of L by rows (unit diagonal implied), in elimination positions.
    lower: Rows,
    /// Strictly upper part of U by rows, in elimination positions.
    upper: Rows,
    /// The pivots U_kk (> 0).
    pivots: Vec<f64>,
}

/// One row being eliminated: a dense work vector, its nonzero pattern, and the columns left of
/// the diagonal still to eliminate (smallest first).
struct RowAccumulator {
    work: Vec<f64>,
    present: Vec<bool>,
    pattern: Vec<usize>,
    pending: BinaryHeap<Reverse<usize>>,
}

impl RowAccumulator {
    fn new(m: usize) -> Self {
        Self {
            work: vec![0.0; m],
            present: vec![false; m],
            pattern: Vec::new(),
            pending: BinaryHeap::new(),
        }
    }

    /// Adds `value` at column j of row i.
    fn add(&mut self, j: usize, value: f64, i: usize) {
        if !self.present[j] {
            self.present[j] = true;
            self.pattern.push(j);
            if j < i {
                self.pending.push(Reverse(j));
            }
        }
        self.work[j] += value;
    }
}

/// Sparse rows: `start[k]..start[k + 1]` indexes `entries` for row k.
#[derive(Debug, Clone, Default)]
struct Rows {
    start: Vec<usize>,
    entries: Vec<(usize, f64)>,
}

impl Rows {
    fn row(&self, k: usize) -> &[(usize, f64)] {
        &self.entries[self.start[k]..self.start[k + 1]]
    }
}

impl GroundedLu {
    /// Factors B = −G on `nodes` (the rows and columns kept). The block must be closed (no row
    /// of `nodes` ∪ {root} has an entry outside it) and grounded at a root of it, which makes
    /// B a nonsingular M-matrix. A pivot that is not positive — impossible for such a block in
    /// exact arithmetic — is reported as [`AnalysisError::SingularGroundedMatrix`].
    pub(crate) fn new(generator: &Generator, nodes: &[usize]) -> Result<Self, AnalysisError> {
        let n = generator.size();
        let mut local = vec![usize::MAX; n];
        for (k, &v) in nodes.iter().enumerate() {
            local[v] = k;
        }
        let order_local = minimum_degree_order(generator, nodes, &local);
        let order: Vec<usize> = order_local.iter().map(|&k| nodes[k]).collect();
        let mut position = vec![usize::MAX; n];
        for (k, &v) in order.iter().enumerate() {
            position[v] = k;
        }
        let m = order.len();
        let mut lower = Rows {
            start: Vec::with_capacity(m + 1),
            entries: Vec::new(),
        };
        let mut upper = Rows {
            start: Vec::with_capacity(m + 1),
            entries: Vec::new(),
        };
        lower.start.push(0);
        upper.start.push(0);
        let mut pivots = Vec::with_capacity(m);
        // Row-wise (IKJ) elimination: row i of L and U from row i of B minus earlier U rows.
        let mut row = RowAccumulator::new(m);
        for (i, &node) in order.iter().enumerate() {
            row.add(i, -generator.diagonal(node), i);
            for (col, value) in generator.row(node) {
                let j = position[col];
                if j != usize::MAX {
                    row.add(j, -value, i);
                }
            }
            while let Some(Reverse(k)) = row.pending.pop() {
                let factor = row.work[k] / pivots[k];
                row.work[k] = 0.0;
                if factor == 0.0 {
                    continue;
                }
                lower.entries.push((k, factor));
                for &(j, u) in upper.row(k) {
                    row.add(j, -factor * u, i);
                }
            }
            let pivot = row.work[i];
            if !(pivot.is_finite() && pivot > 0.0) {
                return Err(AnalysisError::SingularGroundedMatrix { n: m });
            }
            pivots.push(pivot);
            row.pattern.sort_unstable();
            for &j in &row.pattern {
                if j > i && row.work[j] != 0.0 {
                    upper.entries.push((j, row.work[j]));
                }
                row.work[j] = 0.0;
                row.present[j] = false;
            }
            row.pattern.clear();
            lower.start.push(lower.entries.len());
            upper.start.push(upper.entries.len());
        }
        Ok(Self {
            order,
            position,
            lower,
            upper,
            pivots,
        })
    }

    /// Solves B x = b, with b and x indexed by generator node (entries of nodes outside B are
    /// ignored in b and left untouched in x).
    pub(crate) fn solve(&self, b: &[f64], x: &mut [f64]) {
        let m = self.order.len();
        let mut y: Vec<f64> = self.order.iter().map(|&v| b[v]).collect();
        for k in 0..m {
            let s: f64 = self.lower.row(k).iter().map(|&(j, l)| l * y[j]).sum();
            y[k] -= s;
        }
        for k in (0..m).rev() {
            let s: f64 = self.upper.row(k).iter().map(|&(j, u)| u * y[j]).sum();
            y[k] = (y[k] - s) / self.pivots[k];
        }
        for (k, &v) in self.order.iter().enumerate() {
            x[v] = y[k];
        }
    }

    /// Solves Bᵀ x = b, indexed as in [`solve`](Self::solve).
    pub(crate) fn solve_transposed(&self, b: &[f64], x: &mut [f64]) {
        let m = self.order.len();
        let mut y: Vec<f64> = self.order.iter().map(|&v| b[v]).collect();
        // Uᵀ z = b: forward, column k of Uᵀ is row k of U.
        for k in 0..m {
            y[k] /= self.pivots[k];
            let yk = y[k];
            for &(j, u) in self.upper.row(k) {
                y[j] -= u * yk;
            }
        }
        // Lᵀ x = z: backward.
        for k in (0..m).rev() {
            let yk = y[k];
            for &(j, l) in self.lower.row(k) {
                y[j] -= l * yk;
            }
        }
        for (k, &v) in self.order.iter().enumerate() {
            x[v] = y[k];
        }
    }

    /// Whether `node` is one of B's rows.
    pub(crate) fn contains(&self, node: usize) -> bool {
        self.position.get(node).is_some_and(|&p| p != usize::MAX)
    }

    /// Nonzeros of L and U together (off the diagonal), a measure of the fill.
    #[cfg(test)]
    pub(crate) fn fill(&self) -> usize {
        self.lower.entries.len() + self.upper.entries.len()
    }
}

/// A minimum-degree elimination order of the symmetrised pattern of the block `nodes`
/// (`local[v]` = index of v in `nodes`, `usize::MAX` outside): repeatedly eliminate a node of
/// smallest current degree (ties by index), joining its neighbours into a clique.
fn minimum_degree_order(generator: &Generator, nodes: &[usize], local: &[usize]) -> Vec<usize> {
    let m = nodes.len();
    let mut adjacency: Vec<BTreeSet<usize>> = vec![BTreeSet::new(); m];
    for (a, &v) in nodes.iter().enumerate() {
        for (col, _) in generator.row(v) {
            let b = local[col];
            if b != usize::MAX && b != a {
                adjacency[a].insert(b);
                adjacency[b].insert(a);
            }
        }
    }
    let mut heap: BinaryHeap<Reverse<(usize, usize)>> =
        (0..m).map(|a| Reverse((adjacency[a].len(), a))).collect();
    let mut eliminated = vec![false; m];
    let mut order = Vec::with_capacity(m);
    while let Some(Reverse((degree, a))) = heap.pop() {
        if eliminated[a] || degree != adjacency[a].len() {
            continue;
        }
        eliminated[a] = true;
        order.push(a);
        let neighbours: Vec<usize> = std::mem::take(&mut adjacency[a]).into_iter().collect();
        for &b in &neighbours {
            adjacency[b].remove(&a);
        }
        for (k, &b) in neighbours.iter().enumerate() {
            for &c in &neighbours[k + 1..] {
                adjacency[b].insert(c);
                adjacency[c].insert(b);
            }
        }
        for &b in &neighbours {
            heap.push(Reverse((adjacency[b].len(), b)));
        }
    }
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::examples;
    use crate::graph::Edge;
    use crate::matrices::continuous_matrix;
    use nalgebra::{DMatrix, DVector};

    /// B = −C restricted to `nodes`, dense.
    fn dense_grounded(graph: &Digraph, nodes: &[usize]) -> DMatrix<f64> {
        let c = continuous_matrix(graph, 1.0);
        DMatrix::from_fn(nodes.len(), nodes.len(), |a, b| -c[(nodes[a], nodes[b])])
    }

    #[test]
    fn grounded_solves_match_dense_ones_on_the_six_vehicle_graph() {
        let g = examples::six_vehicles();
        let generator = Generator::continuous(&g);
        // Ground at root agent 1: every other agent.
        let nodes = [1, 2, 3, 4, 5];
        let lu = GroundedLu::new(&generator, &nodes).unwrap();
        let b_dense = dense_grounded(&g, &nodes);
        let rhs = [0.0, 0.3, -1.0, 2.0, 0.5, -0.7];
        let mut x = vec![f64::NAN; 6];
        lu.solve(&rhs, &mut x);
        assert!(x[0].is_nan(), "the root is not part of B");
        let dense = b_dense
            .clone()
            .lu()
            .solve(&DVector::from_iterator(5, nodes.iter().map(|&v| rhs[v])))
            .unwrap();
        for (k, &v) in nodes.iter().enumerate() {
            assert!(
                (x[v] - dense[k]).abs() < 1e-13,
                "node {v}: {} vs {}",
                x[v],
                dense[k]
            );
        }
        let mut xt = vec![0.0; 6];
        lu.solve_transposed(&rhs, &mut xt);
        let dense_t = b_dense
            .transpose()
            .lu()
            .solve(&DVector::from_iterator(5, nodes.iter().map(|&v| rhs[v])))
            .unwrap();
        for (k, &v) in nodes.iter().enumerate() {
            assert!((xt[v] - dense_t[k]).abs() < 1e-13, "node {v}");
        }
        assert!(lu.contains(3) && !lu.contains(0));
    }

    #[test]
    fn a_grounded_ring_factors_without_fill() {
        let g = Digraph::bidirectional_ring(1000, 1.0).unwrap();
        let generator = Generator::continuous(&g);
        let nodes: Vec<usize> = (1..1000).collect();
        let lu = GroundedLu::new(&generator, &nodes).unwrap();
        // A path: minimum degree eliminates from the ends, no fill beyond the 2·998 links.
        assert!(lu.fill() <= 2 * 998, "fill {}", lu.fill());
        // B x = b for b = B·1 (row sums: 1 for the two neighbours of the root, else 0).
        let mut b = vec![0.0; 1000];
        b[1] = 1.0;
        b[999] = 1.0;
        let mut x = vec![0.0; 1000];
        lu.solve(&b, &mut x);
        assert!(x[1..].iter().all(|v| (v - 1.0).abs() < 1e-10));
    }

    #[test]
    fn grounding_at_a_node_that_is_not_a_root_is_singular() {
        // 1 → 2: grounding at agent 2 leaves agent 1 with a zero row.
        let g = Digraph::new(
            2,
            [Edge {
                from: 0,
                to: 1,
                weight: 1.0,
            }],
        )
        .unwrap();
        let generator = Generator::continuous(&g);
        assert_eq!(
            GroundedLu::new(&generator, &[0]).unwrap_err(),
            AnalysisError::SingularGroundedMatrix { n: 1 }
        );
    }

    #[test]
    fn the_generator_applies_c_and_d_minus_i() {
        let g = examples::six_vehicles();
        let c = continuous_matrix(&g, 1.0);
        let x: Vec<f64> = (0..6).map(|i| (i as f64 * 0.7).sin()).collect();
        let mut y = vec![0.0; 6];
        Generator::continuous(&g).apply(&x, &mut y);
        let dense = &c * DVector::from_vec(x.clone());
        assert!((DVector::from_vec(y) - dense).abs().max() < 1e-14);
        let totals = crate::matrices::discrete_row_totals(&g, &[1.0; 6]).unwrap();
        let d = crate::matrices::discrete_matrix(&g, &[1.0; 6]).unwrap();
        let mut z = vec![0.0; 6];
        let generator = Generator::discrete(&g, &totals);
        generator.apply(&x, &mut z);
        let dense = (d - DMatrix::identity(6, 6)) * DVector::from_vec(x);
        assert!((DVector::from_vec(z) - dense).abs().max() < 1e-14);
        assert!(generator.largest_diagonal() < 1.0);
    }
}
