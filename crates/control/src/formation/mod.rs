//! Group-level quantities of Sec. 4.2: weighted neighbour lists, the goal-seeking and
//! synchronisation errors `E_G`, `E_S`, the average coordination error of Fig. 4.6, the
//! Lyapunov function `V` of (4.12) ([`lyapunov()`], derivation in [`mod@lyapunov`]), the gain
//! design of Sec. 4.2.3 ([`design`]), one agent's whole control update ([`agent_update`], the
//! function the reference simulator and the agents share), and a helper that advances all N
//! instantiations in one loop ([`step_all`]).
//!
//! A graph is given as neighbour lists: `neighbours[i]` is the list of `(j, a_ij)` — agent `i`
//! listens to agent `j` with weight `a_ij` (0-based indices). The dissertation's bidirectional
//! ring is [`ring_neighbours`].

mod agent;
pub mod design;
pub mod lyapunov;
mod spacecraft_agent;

#[cfg(test)]
mod closed_loop_tests;

pub use agent::{AgentInput, AgentUpdate, agent_update};
pub use design::{DesignError, SecondOrderDesign};
pub use lyapunov::{
    AgentLyapunovInput, Lyapunov, lyapunov, spacecraft_lyapunov, virtual_structure_lyapunov,
};
pub use spacecraft_agent::{
    SpacecraftAgent, SpacecraftSetup, SpacecraftSnapshot, integrate_xi, received_xi,
};

use crate::virtual_structure::{self, CoordinationVector, FormationPattern, VirtualStructureGains};
use nalgebra::SVector;

/// Neighbour lists of a weighted graph: `lists[i] = [(j, a_ij), …]`, 0-based.
pub type NeighbourLists = [Vec<(usize, f64)>];

/// The bidirectional ring of Sec. 4.2.2 with weight 1: agent `i` listens to `i − 1` and `i + 1`
/// (mod N), exactly the two neighbour terms of (4.9)–(4.11). For N = 2 both terms refer to the
/// other agent (listed twice, as the printed formulas give); for N = 1 there are none. General
/// graphs come from the `topology` crate.
///
/// ```
/// let ring = control::formation::ring_neighbours(4);
/// assert_eq!(ring[0], vec![(3, 1.0), (1, 1.0)]);
/// ```
pub fn ring_neighbours(n: usize) -> Vec<Vec<(usize, f64)>> {
    (0..n)
        .map(|i| {
            if n < 2 {
                Vec::new()
            } else {
                vec![((i + n - 1) % n, 1.0), ((i + 1) % n, 1.0)]
            }
        })
        .collect()
}

/// Agent `i`'s weighted neighbour set `[(a_ij, &ξ_j)]`, in the order of `lists[i]` — the argument
/// [`virtual_structure::rate`] and [`virtual_structure::step`] take. Panics if an index in
/// `lists[i]` is out of range (a malformed graph is a programming error here; the scenario layer
/// validates graphs).
pub fn neighbour_values<'a>(
    i: usize,
    xis: &'a [CoordinationVector],
    lists: &NeighbourLists,
) -> Vec<(f64, &'a CoordinationVector)> {
    lists[i].iter().map(|&(j, a)| (a, &xis[j])).collect()
}

/// Advances every instantiation over one control period `h`, synchronously: each ξ_i is stepped
/// with [`virtual_structure::step`] from everyone's pre-step values, its own `e_Ti` =
/// `tracking_errors_sq[i]`. Bit-identical to calling `step` per agent with the same arguments.
pub fn step_all(
    xis: &[CoordinationVector],
    lists: &NeighbourLists,
    pattern: &FormationPattern,
    tracking_errors_sq: &[f64],
    gains: &VirtualStructureGains,
    h: f64,
) -> Vec<CoordinationVector> {
    (0..xis.len())
        .map(|i| {
            let neighbours = neighbour_values(i, xis, lists);
            virtual_structure::step(
                &xis[i],
                &neighbours,
                pattern,
                tracking_errors_sq[i],
                gains,
                h,
            )
        })
        .collect()
}

/// The goal-seeking error `E_G = Σ_i ‖ξ_i − ξ^d‖²` (Sec. 4.2.3), quaternion parts sign-aligned.
pub fn goal_seeking_error(xis: &[CoordinationVector], pattern: &FormationPattern) -> f64 {
    let goal = pattern.to_coordination_vector();
    xis.iter()
        .map(|xi| xi.difference(&goal).norm_squared())
        .sum()
}

/// The synchronisation error for a weighted graph, `E_S = ½ Σ_i Σ_j a_ij ‖ξ_i − ξ_j‖²`: for
/// symmetric weights each undirected edge counts once, so the ring of weight 1 gives the
/// dissertation's `E_S = Σ_i ‖ξ_i − ξ_{i+1}‖²` (also for N = 2).
///
/// ```
/// use control::formation::{ring_neighbours, synchronization_error};
/// use control::virtual_structure::CoordinationVector;
/// use nalgebra::{UnitQuaternion, Vector3};
/// let at = |x: f64| CoordinationVector::at_rest(Vector3::new(x, 0.0, 0.0), UnitQuaternion::identity(), Vector3::repeat(1.0));
/// let xis = [at(0.0), at(1.0), at(3.0)];
/// // ring edges 1–2, 2–3, 3–1: 1² + 2² + 3²
/// assert_eq!(synchronization_error(&xis, &ring_neighbours(3)), 14.0);
/// ```
pub fn synchronization_error(xis: &[CoordinationVector], lists: &NeighbourLists) -> f64 {
    0.5 * lists
        .iter()
        .enumerate()
        .flat_map(|(i, list)| list.iter().map(move |&(j, a)| (i, j, a)))
        .map(|(i, j, a)| a * xis[i].difference(&xis[j]).norm_squared())
        .sum::<f64>()
}

/// The average coordination error of Fig. 4.6, `(1/N) Σ_i ‖ξ_i − ξ̄‖` with `ξ̄ = (1/N) Σ_i ξ_i`,
/// on the flat 19-vectors (quaternions in their stored canonical form `q̄ ≥ 0`). Zero for N = 0.
pub fn average_coordination_error(xis: &[CoordinationVector]) -> f64 {
    if xis.is_empty() {
        return 0.0;
    }
    let n = xis.len() as f64;
    let mean = xis
        .iter()
        .map(|x| x.to_vector())
        .sum::<SVector<f64, { virtual_structure::XI_LEN }>>()
        / n;
    xis.iter()
        .map(|x| (x.to_vector() - mean).norm())
        .sum::<f64>()
        / n
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    fn at(x: f64, yaw: f64) -> CoordinationVector {
        CoordinationVector::at_rest(
            Vector3::new(x, 0.0, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw),
            Vector3::repeat(1.0),
        )
    }

    #[test]
    fn ring_and_errors_follow_the_dissertation_definitions() {
        assert_eq!(ring_neighbours(1), vec![Vec::<(usize, f64)>::new()]);
        assert_eq!(
            ring_neighbours(2),
            vec![vec![(1, 1.0), (1, 1.0)], vec![(0, 1.0), (0, 1.0)]]
        );
        let xis = [at(0.0, 0.0), at(1.0, 0.2), at(-2.0, 0.1), at(0.5, -0.3)];
        let n = xis.len();
        let by_definition: f64 = (0..n)
            .map(|i| xis[i].difference(&xis[(i + 1) % n]).norm_squared())
            .sum();
        let e_s = synchronization_error(&xis, &ring_neighbours(n));
        assert!((e_s - by_definition).abs() < 1e-12);
        // N = 2: Σ_{i=1}^{2} ‖ξ_i − ξ_{i+1}‖² = 2‖ξ_1 − ξ_2‖²
        let two = [xis[0], xis[1]];
        let e2 = synchronization_error(&two, &ring_neighbours(2));
        assert!((e2 - 2.0 * two[0].difference(&two[1]).norm_squared()).abs() < 1e-12);

        let pattern = FormationPattern::from(&xis[0]);
        let e_g = goal_seeking_error(&xis, &pattern);
        let expected: f64 = xis
            .iter()
            .map(|x| x.difference(&xis[0]).norm_squared())
            .sum();
        assert_eq!(e_g, expected);
        assert!(e_g > 0.0);
    }

    #[test]
    fn average_coordination_error_is_zero_only_in_agreement() {
        let same = [at(1.0, 0.3); 5];
        assert!(average_coordination_error(&same) < 1e-15);
        let spread = [at(-1.0, 0.0), at(1.0, 0.0)];
        assert!((average_coordination_error(&spread) - 1.0).abs() < 1e-15);
        assert_eq!(average_coordination_error(&[]), 0.0);
    }

    #[test]
    fn step_all_is_bit_identical_to_per_agent_steps() {
        let xis = vec![at(0.0, 0.0), at(1.0, 0.2), at(-2.0, 0.1), at(0.5, -0.3)];
        let lists = ring_neighbours(4);
        let gains = VirtualStructureGains::uniform(1.0, 1.5);
        let pattern = FormationPattern::new(
            Vector3::new(3.0, 1.0, 0.0),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        let e_t = [0.1, 0.0, 2.0, 0.5];
        let all = step_all(&xis, &lists, &pattern, &e_t, &gains, 0.5);
        for i in 0..4 {
            // as an agent would: neighbours received (through the flat wire form) in list order
            let received: Vec<CoordinationVector> = lists[i]
                .iter()
                .map(|&(j, _)| CoordinationVector::from_slice(&xis[j].to_array()).unwrap())
                .collect();
            let neighbours: Vec<(f64, &CoordinationVector)> = lists[i]
                .iter()
                .zip(&received)
                .map(|(&(_, a), x)| (a, x))
                .collect();
            let own = virtual_structure::step(&xis[i], &neighbours, &pattern, e_t[i], &gains, 0.5);
            assert_eq!(own.to_array(), all[i].to_array());
        }
    }
}
