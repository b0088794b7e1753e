//! The Lyapunov function `V = V_sp + V_Ft + V_Fr + V_Fe` of (4.12), generalised from the
//! bidirectional ring to a weighted neighbour set.
//!
//! For neighbour weights `a_ij` the coupling terms are summed as `½ Σ_i Σ_j a_ij (·)`, which for
//! symmetric weights (`a_ij = a_ji`) counts each undirected edge once — the printed
//! `Σ_i (·)_{i,i+1}` for the ring of weight 1:
//!
//! - `V_sp = Σ_i ½r̃_iᵀK_ri r̃_i + ½‖ṽ_i‖² + k_qi‖q̃_i‖² + ½ω̃_iᵀJ_iω̃_i`
//! - `V_Ft = ½ Σ_{edges} a_ij (r_Fi − r_Fj)ᵀK_S(r_Fi − r_Fj) + ½ Σ_i (r̃_Fiᵀ K_G r̃_Fi + ‖v_Fi‖²)`
//! - `V_Fr = Σ_{edges} a_ij k_S‖q_Fi − q_Fj‖² + Σ_i (k_G‖q̃_Fi‖² + ½ω_Fiᵀ J_F ω_Fi)`
//! - `V_Fe = ½ Σ_{edges} a_ij (λ_Fi − λ_Fj)ᵀK_S(λ_Fi − λ_Fj) + ½ Σ_i (λ̃_Fiᵀ K_G λ̃_Fi + ‖λ̇_Fi‖²)`
//!
//! **Why V̇ ≤ 0 still holds.** Differentiating an edge term gives
//! `a_ij (v_Fi − v_Fj)ᵀK_S(r_Fi − r_Fj)`; split between its two ends it is
//! `v_Fiᵀ a_ij K_S(r_Fi − r_Fj) + v_Fjᵀ a_ji K_S(r_Fj − r_Fi)` exactly when `a_ij = a_ji`, and these
//! cancel the `K_S` terms of (4.9) in `v_Fiᵀ f_Fi/m_F`. The `D_S` terms leave
//! `−Σ_{edges} a_ij (v_Fi − v_Fj)ᵀD_S(v_Fi − v_Fj) ≤ 0`, and `Γ_Gi` leaves `−Σ_i v_Fiᵀ Γ_Gi v_Fi ≤ 0`,
//! so `V̇_Ft ≤ 0` as (4.14). With Lemma 4.2.1 (`d/dt‖q_Fi − q_Fj‖² = (ω_Fi − ω_Fj)·q̂(q_Fj* q_Fi)`
//! and `q̂(q_Fi* q_Fj) = −q̂(q_Fj* q_Fi)`) the same bookkeeping gives (4.15), and (4.16) likewise.
//! The spacecraft part is (4.13) (see [`crate::spacecraft::GyroscopicTerm`] for the one caveat).
//! Directed (asymmetric) weights break the cancellation; no claim is made for them.
//!
//! All quaternion differences are sign-aligned, matching the controls, so `V` is continuous and
//! invariant under `q → −q` of any quaternion.

use super::NeighbourLists;
use crate::attitude;
use crate::spacecraft::{SpacecraftParams, SpacecraftState, TrackingGains};
use crate::virtual_structure::{CoordinationVector, FormationPattern, VirtualStructureGains};

/// The four parts of `V` (4.12).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Lyapunov {
    /// `V_sp`: spacecraft tracking.
    pub spacecraft: f64,
    /// `V_Ft`: virtual-structure translation.
    pub translation: f64,
    /// `V_Fr`: virtual-structure rotation.
    pub rotation: f64,
    /// `V_Fe`: virtual-structure expansion.
    pub expansion: f64,
}

impl Lyapunov {
    /// `V = V_sp + V_Ft + V_Fr + V_Fe`.
    pub fn total(&self) -> f64 {
        self.spacecraft + self.translation + self.rotation + self.expansion
    }
}

/// One spacecraft's share of `V_sp`: its state, desired state `X_i^d`, parameters and gains.
#[derive(Debug, Clone, Copy)]
pub struct AgentLyapunovInput<'a> {
    /// `X_i`.
    pub state: &'a SpacecraftState,
    /// `X_i^d` (from [`crate::spacecraft::desired_state`]).
    pub desired: &'a SpacecraftState,
    /// For `J_i`.
    pub params: &'a SpacecraftParams,
    /// For `K_ri`, `k_qi`.
    pub gains: &'a TrackingGains,
}

/// Spacecraft `i`'s term of `V_sp`: `½r̃ᵀK_r r̃ + ½‖ṽ‖² + k_q‖q̃‖² + ½ω̃ᵀJω̃` (4.12).
pub fn spacecraft_lyapunov(
    state: &SpacecraftState,
    desired: &SpacecraftState,
    params: &SpacecraftParams,
    gains: &TrackingGains,
) -> f64 {
    let r_err = state.position - desired.position;
    let v_err = state.velocity - desired.velocity;
    let q_err = attitude::aligned_difference(&state.attitude, &desired.attitude);
    let w_err = state.angular_velocity - desired.angular_velocity;
    0.5 * r_err.dot(&(gains.position_stiffness * r_err))
        + 0.5 * v_err.norm_squared()
        + gains.attitude_stiffness * q_err.norm_squared()
        + 0.5 * w_err.dot(&(params.inertia * w_err))
}

/// `V_Ft`, `V_Fr`, `V_Fe` of (4.12) for all instantiations on the weighted graph `lists` (the
/// `spacecraft` field of the result is 0). Panics on an out-of-range neighbour index.
pub fn virtual_structure_lyapunov(
    xis: &[CoordinationVector],
    lists: &NeighbourLists,
    pattern: &FormationPattern,
    gains: &VirtualStructureGains,
) -> Lyapunov {
    let (k_s, k_s_att) = (&gains.sync_stiffness, gains.sync_attitude_stiffness);
    let (k_g, k_g_att, j_f) = (
        &gains.goal_stiffness,
        gains.goal_attitude_stiffness,
        &gains.virtual_inertia,
    );
    let mut v = Lyapunov::default();
    for (i, xi) in xis.iter().enumerate() {
        let r_err = xi.position - pattern.position;
        let l_err = xi.expansion - pattern.expansion;
        let q_err = attitude::aligned_difference(&xi.attitude, &pattern.attitude);
        v.translation += 0.5 * (r_err.dot(&(k_g * r_err)) + xi.velocity.norm_squared());
        v.rotation += k_g_att * q_err.norm_squared()
            + 0.5 * xi.angular_velocity.dot(&(j_f * xi.angular_velocity));
        v.expansion += 0.5 * (l_err.dot(&(k_g * l_err)) + xi.expansion_rate.norm_squared());
        // each ordered pair at half weight: each undirected edge once for symmetric weights
        for &(j, a) in &lists[i] {
            let other = &xis[j];
            let dr = xi.position - other.position;
            let dl = xi.expansion - other.expansion;
            let dq = attitude::aligned_difference(&xi.attitude, &other.attitude);
            v.translation += 0.5 * a * 0.5 * dr.dot(&(k_s * dr));
            v.rotation += 0.5 * a * k_s_att * dq.norm_squared();
            v.expansion += 0.5 * a * 0.5 * dl.dot(&(k_s * dl));
        }
    }
    v
}

/// The whole `V` of (4.12): the spacecraft terms of `agents` plus the virtual-structure terms.
pub fn lyapunov(
    agents: &[AgentLyapunovInput<'_>],
    xis: &[CoordinationVector],
    lists: &NeighbourLists,
    pattern: &FormationPattern,
    gains: &VirtualStructureGains,
) -> Lyapunov {
    let mut v = virtual_structure_lyapunov(xis, lists, pattern, gains);
    v.spacecraft = agents
        .iter()
        .map(|a| spacecraft_lyapunov(a.state, a.desired, a.params, a.gains))
        .sum();
    v
}

#[cfg(test)]
mod tests {
    use super::super::ring_neighbours;
    use super::*;
    use nalgebra::{Matrix3, UnitQuaternion, Vector3};

    #[test]
    fn ring_of_weight_one_reproduces_the_printed_sums() {
        let mut gains = VirtualStructureGains::uniform(1.0, 1.0);
        gains.sync_stiffness = Matrix3::identity() * 0.7;
        gains.sync_attitude_stiffness = 0.3;
        let xis: Vec<CoordinationVector> = (0..5)
            .map(|i| {
                let f = i as f64;
                let mut xi = CoordinationVector::at_rest(
                    Vector3::new(f, -f * f, 0.5),
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.3 * f),
                    Vector3::repeat(1.0 + 0.1 * f),
                );
                xi.velocity = Vector3::new(0.1 * f, 0.0, 0.0);
                xi
            })
            .collect();
        let pattern = FormationPattern::new(
            Vector3::zeros(),
            UnitQuaternion::identity(),
            Vector3::repeat(1.0),
        );
        let v = virtual_structure_lyapunov(&xis, &ring_neighbours(5), &pattern, &gains);
        let n = xis.len();
        let (mut ft, mut fr, mut fe) = (0.0, 0.0, 0.0);
        for i in 0..n {
            let (a, b) = (&xis[i], &xis[(i + 1) % n]);
            let dr = a.position - b.position;
            let dl = a.expansion - b.expansion;
            ft += 0.5 * 0.7 * dr.norm_squared()
                + 0.5 * (a.position.norm_squared() + a.velocity.norm_squared());
            let dq = (a.attitude.coords - b.attitude.coords).norm_squared();
            let qe = (a.attitude.coords - pattern.attitude.coords).norm_squared();
            fr += 0.3 * dq + qe;
            fe += 0.5 * 0.7 * dl.norm_squared()
                + 0.5 * (a.expansion - pattern.expansion).norm_squared();
        }
        assert!(
            (v.translation - ft).abs() < 1e-12,
            "{} vs {}",
            v.translation,
            ft
        );
        assert!((v.rotation - fr).abs() < 1e-12);
        assert!((v.expansion - fe).abs() < 1e-12);
        assert_eq!(v.total(), v.translation + v.rotation + v.expansion);
    }
}
