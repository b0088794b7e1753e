//! Closed-loop tests of Sec. 4.2.3–4.2.4: N spacecraft and N coordination-vector instantiations.
//!
//! - Theorem 4.2.1: the coupled continuous-time system (all 2N subsystems integrated together with
//!   one small common RK4 step, no saturation) makes V of (4.12) non-increasing at every step and
//!   drives E_G, E_S and Σ e_Ti to zero.
//! - The sampled-data loop the runtime runs (ξ_i stepped per control period with neighbours and
//!   e_Ti held, the plant stepped at dt with controls held) converges too, and reproduces the
//!   qualitative claims of Sec. 4.2.4 about saturation and formation feedback.

use super::*;
use crate::integrate::rk4_step;
use crate::spacecraft::{
    self, GyroscopicTerm, PlaceHolder, STATE_LEN, SpacecraftParams, SpacecraftState, TrackingGains,
};
use crate::virtual_structure::{
    CoordinationVector, FormationPattern, VirtualStructureGains, XI_LEN,
};
use nalgebra::{Matrix3, SVector, UnitQuaternion, Vector3};

const N: usize = 4;
const AGENT_LEN: usize = STATE_LEN + XI_LEN;
const JOINT_LEN: usize = N * AGENT_LEN;

struct Setup {
    places: Vec<PlaceHolder>,
    params: Vec<SpacecraftParams>,
    tracking: TrackingGains,
    gains: VirtualStructureGains,
    pattern: FormationPattern,
    lists: Vec<Vec<(usize, f64)>>,
    xis: Vec<CoordinationVector>,
    craft: Vec<SpacecraftState>,
}

fn setup(
    formation_feedback: f64,
    gyroscopic: GyroscopicTerm,
    lists: Vec<Vec<(usize, f64)>>,
) -> Setup {
    let places: Vec<PlaceHolder> = (0..N)
        .map(|i| {
            let a = i as f64 * std::f64::consts::FRAC_PI_2;
            let mut p = PlaceHolder::aligned(Vector3::new(
                2.0 * a.cos(),
                2.0 * a.sin(),
                if i == 0 { 1.0 } else { 0.0 },
            ));
            if i == 2 {
                p.attitude = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.5);
            }
            p
        })
        .collect();
    let params: Vec<SpacecraftParams> = (0..N)
        .map(|i| {
            let mut p = SpacecraftParams::unsaturated(
                if i == 0 { 10.0 } else { 2.0 },
                Vector3::new(1.0, 1.5, 2.0),
            );
            p.inertia[(0, 2)] = 0.2;
            p.inertia[(2, 0)] = 0.2;
            p
        })
        .collect();
    let tracking = TrackingGains {
        gyroscopic,
        ..TrackingGains::uniform(1.0, 2.0)
    };
    let mut gains = VirtualStructureGains::uniform(0.6, 1.2);
    gains.virtual_mass = 3.0;
    gains.virtual_inertia = Matrix3::from_diagonal(&Vector3::new(1.0, 1.3, 0.8));
    gains.sync_stiffness = Matrix3::identity() * 0.5;
    gains.sync_attitude_stiffness = 0.5;
    gains.sync_damping = Matrix3::identity() * 0.4;
    gains.formation_feedback = Matrix3::identity() * formation_feedback;
    let pattern = FormationPattern::new(
        Vector3::new(5.0, -3.0, 2.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_4),
        Vector3::new(1.2, 1.2, 1.0),
    );
    // instantiations started apart (as with different start times), spacecraft off their marks
    let xis: Vec<CoordinationVector> = (0..N)
        .map(|i| {
            let f = i as f64;
            let mut xi = CoordinationVector::at_rest(
                Vector3::new(0.3 * f, -0.2 * f, 0.1),
                UnitQuaternion::from_euler_angles(0.05 * f, -0.1, 0.2 * f),
                Vector3::new(1.0, 1.0 + 0.05 * f, 1.0),
            );
            xi.velocity = Vector3::new(0.1, 0.0, -0.05 * f);
            xi.angular_velocity = Vector3::new(0.0, 0.02 * f, -0.03);
            xi
        })
        .collect();
    let craft: Vec<SpacecraftState> = (0..N)
        .map(|i| {
            let d = spacecraft::desired_state(&xis[i], &places[i]);
            let f = i as f64;
            SpacecraftState {
                position: d.position + Vector3::new(0.5, -0.3 * f, 0.2),
                velocity: d.velocity + Vector3::new(0.0, 0.1, 0.0),
                attitude: d.attitude * UnitQuaternion::from_euler_angles(0.4 - 0.1 * f, 0.2, -0.3),
                angular_velocity: Vector3::new(0.05, -0.02 * f, 0.1),
            }
        })
        .collect();
    Setup {
        places,
        params,
        tracking,
        gains,
        pattern,
        lists,
        xis,
        craft,
    }
}

fn pack(craft: &[SpacecraftState], xis: &[CoordinationVector]) -> SVector<f64, JOINT_LEN> {
    let mut x = SVector::<f64, JOINT_LEN>::zeros();
    for i in 0..N {
        x.fixed_rows_mut::<STATE_LEN>(i * AGENT_LEN)
            .copy_from(&craft[i].to_vector());
        x.fixed_rows_mut::<XI_LEN>(i * AGENT_LEN + STATE_LEN)
            .copy_from(&xis[i].to_vector());
    }
    x
}

fn unpack(x: &SVector<f64, JOINT_LEN>) -> (Vec<SpacecraftState>, Vec<CoordinationVector>) {
    (0..N)
        .map(|i| {
            let s = x.fixed_rows::<STATE_LEN>(i * AGENT_LEN).into_owned();
            let c = x
                .fixed_rows::<XI_LEN>(i * AGENT_LEN + STATE_LEN)
                .into_owned();
            (
                SpacecraftState::from_vector_unchecked(&s),
                CoordinationVector::from_vector_unchecked(&c),
            )
        })
        .unzip()
}

/// The coupled vector field of Theorem 4.2.1: (4.3)/(4.4) under (4.6)/(4.7), (4.8) under
/// (4.9)–(4.11), with X_i^d, Ẋ_i^d from (4.1)/(4.2).
fn joint_rate(s: &Setup, x: &SVector<f64, JOINT_LEN>) -> SVector<f64, JOINT_LEN> {
    let (craft, xis) = unpack(x);
    let mut out = SVector::<f64, JOINT_LEN>::zeros();
    for i in 0..N {
        let desired_state = spacecraft::desired_state(&xis[i], &s.places[i]);
        let e_t = spacecraft::tracking_error(&craft[i], &desired_state).squared_norm;
        let neighbours = neighbour_values(i, &xis, &s.lists);
        let xi_rate =
            crate::virtual_structure::rate(&xis[i], &neighbours, &s.pattern, e_t, &s.gains);
        let desired = spacecraft::desired(&xis[i], &xi_rate, &s.places[i]);
        let u = spacecraft::control(&craft[i], &desired, &s.params[i], &s.tracking);
        let craft_rate = spacecraft::plant_rate(&craft[i], &u, &s.params[i]);
        out.fixed_rows_mut::<STATE_LEN>(i * AGENT_LEN)
            .copy_from(&craft_rate.to_vector());
        out.fixed_rows_mut::<XI_LEN>(i * AGENT_LEN + STATE_LEN)
            .copy_from(&xi_rate.to_vector());
    }
    out
}

struct Measures {
    v: f64,
    e_g: f64,
    e_s: f64,
    tracking_sum: f64,
}

fn measure(s: &Setup, craft: &[SpacecraftState], xis: &[CoordinationVector]) -> Measures {
    let desired: Vec<SpacecraftState> = (0..N)
        .map(|i| spacecraft::desired_state(&xis[i], &s.places[i]))
        .collect();
    let agents: Vec<AgentLyapunovInput<'_>> = (0..N)
        .map(|i| AgentLyapunovInput {
            state: &craft[i],
            desired: &desired[i],
            params: &s.params[i],
            gains: &s.tracking,
        })
        .collect();
    Measures {
        v: lyapunov(&agents, xis, &s.lists, &s.pattern, &s.gains).total(),
        e_g: goal_seeking_error(xis, &s.pattern),
        e_s: synchronization_error(xis, &s.lists),
        tracking_sum: (0..N)
            .map(|i| spacecraft::tracking_error(&craft[i], &desired[i]).squared_norm)
            .sum(),
    }
}

/// Runs the coupled loop and checks Theorem 4.2.1 at every step; returns (start, end) measures.
fn check_theorem(s: &Setup, h: f64, steps: usize) -> (Measures, Measures) {
    let mut x = pack(&s.craft, &s.xis);
    let start = measure(s, &s.craft, &s.xis);
    let mut v_prev = start.v;
    for k in 0..steps {
        x = rk4_step::<JOINT_LEN>(|_, x| joint_rate(s, x), 0.0, &x, h);
        let (craft, xis) = unpack(&x);
        let v = measure(s, &craft, &xis).v;
        assert!(
            v <= v_prev * (1.0 + 1e-9),
            "V increased at step {k}: {v_prev:e} -> {v:e}"
        );
        v_prev = v;
    }
    let (craft, xis) = unpack(&x);
    (start, measure(s, &craft, &xis))
}

fn assert_converged(start: &Measures, end: &Measures, factor: f64) {
    assert!(end.v < start.v * factor, "V: {:e} -> {:e}", start.v, end.v);
    assert!(
        end.e_g < start.e_g * factor,
        "E_G: {:e} -> {:e}",
        start.e_g,
        end.e_g
    );
    assert!(
        end.e_s < start.e_s * factor,
        "E_S: {:e} -> {:e}",
        start.e_s,
        end.e_s
    );
    assert!(
        end.tracking_sum < start.tracking_sum * factor,
        "Σe_T: {:e} -> {:e}",
        start.tracking_sum,
        end.tracking_sum
    );
}

#[test]
fn theorem_4_2_1_on_the_ring_without_formation_feedback() {
    let s = setup(0.0, GyroscopicTerm::Exact, ring_neighbours(N));
    let (start, end) = check_theorem(&s, 0.05, 800);
    assert_converged(&start, &end, 1e-4);
}

#[test]
fn theorem_4_2_1_on_the_ring_with_formation_feedback_and_the_printed_torque() {
    // K_ω = 2I dominates ½‖ω^d‖‖J‖ along this manoeuvre, so (4.7) as printed keeps V̇ ≤ 0.
    let s = setup(2.0, GyroscopicTerm::AsPrinted, ring_neighbours(N));
    let (start, end) = check_theorem(&s, 0.05, 800);
    assert_converged(&start, &end, 1e-3);
}

#[test]
fn theorem_4_2_1_on_a_symmetric_weighted_graph() {
    // complete graph on 4 with symmetric, unequal weights
    let w = |i: usize, j: usize| 0.3 + 0.2 * ((i + j) % 3) as f64;
    let lists: Vec<Vec<(usize, f64)>> = (0..N)
        .map(|i| (0..N).filter(|&j| j != i).map(|j| (j, w(i, j))).collect())
        .collect();
    let s = setup(1.0, GyroscopicTerm::Exact, lists);
    let (start, end) = check_theorem(&s, 0.05, 800);
    assert_converged(&start, &end, 1e-3);
}

/// Position-error statistics of a run: the largest `‖r_i − r_i^d‖` and `∫ Σ_i ‖r_i − r_i^d‖ dt`.
struct PositionErrors {
    worst: f64,
    integral: f64,
}

/// The runtime's sampled-data loop; returns the position errors seen and the final measures.
fn sampled_loop(
    s: &Setup,
    control_period: f64,
    plant_dt: f64,
    periods: usize,
) -> (PositionErrors, Measures) {
    let substeps = (control_period / plant_dt).round() as usize;
    let (mut craft, mut xis) = (s.craft.clone(), s.xis.clone());
    let mut errors_seen = PositionErrors {
        worst: 0.0,
        integral: 0.0,
    };
    for _ in 0..periods {
        let mut next_xis = Vec::with_capacity(N);
        let mut errors = Vec::with_capacity(N);
        for i in 0..N {
            let neighbours = neighbour_values(i, &xis, &s.lists);
            let update = agent_update(&AgentInput {
                xi: &xis[i],
                neighbours: &neighbours,
                pattern: &s.pattern,
                gains: &s.gains,
                place: &s.places[i],
                state: &craft[i],
                params: &s.params[i],
                tracking: &s.tracking,
                control_period,
            });
            let e = update.tracking_error;
            errors_seen.worst = errors_seen.worst.max(e.position);
            errors_seen.integral += e.position * control_period;
            errors.push(e.squared_norm);
            for _ in 0..substeps {
                craft[i] =
                    spacecraft::plant_step(&craft[i], &update.control, &s.params[i], plant_dt);
            }
            next_xis.push(update.next_xi);
        }
        // the all-N helper gives the same instantiations, bit for bit
        let all = step_all(
            &xis,
            &s.lists,
            &s.pattern,
            &errors,
            &s.gains,
            control_period,
        );
        assert!(
            all.iter()
                .zip(&next_xis)
                .all(|(a, b)| a.to_array() == b.to_array())
        );
        xis = next_xis;
    }
    (errors_seen, measure(s, &craft, &xis))
}

#[test]
fn sampled_data_loop_converges_and_formation_feedback_offsets_saturation() {
    let unsaturated = setup(0.0, GyroscopicTerm::AsPrinted, ring_neighbours(N));
    let start = measure(&unsaturated, &unsaturated.craft, &unsaturated.xis);
    let (err_case1, end1) = sampled_loop(&unsaturated, 0.1, 0.02, 600);
    assert_converged(&start, &end1, 1e-3);

    let saturate = |s: &mut Setup| {
        for p in &mut s.params {
            p.force_limit = Some(Vector3::repeat(0.4 * p.mass / 2.0));
            p.torque_limit = Some(Vector3::repeat(0.05));
        }
    };
    let mut case2 = setup(0.0, GyroscopicTerm::AsPrinted, ring_neighbours(N));
    saturate(&mut case2);
    let (err_case2, end2) = sampled_loop(&case2, 0.1, 0.02, 600);
    let mut case3 = setup(5.0, GyroscopicTerm::AsPrinted, ring_neighbours(N));
    saturate(&mut case3);
    let (err_case3, end3) = sampled_loop(&case3, 0.1, 0.02, 600);
    for end in [&end2, &end3] {
        assert!(end.tracking_sum < 1e-2 * start.tracking_sum && end.e_s < 1e-2 * start.e_s);
    }
    // Sec. 4.2.4: saturation makes tracking errors much larger (case 2 vs case 1); formation
    // feedback brings them back near the unsaturated ones (case 3)
    let (w1, w2, w3) = (err_case1.worst, err_case2.worst, err_case3.worst);
    assert!(w2 > 1.5 * w1, "saturation should hurt: worst {w2} vs {w1}");
    assert!(w3 < 0.5 * w2, "feedback should help: worst {w3} vs {w2}");
    let (i1, i2, i3) = (err_case1.integral, err_case2.integral, err_case3.integral);
    assert!(
        i3 < 0.5 * i2 && i1 < i2,
        "integrated errors: {i1} / {i2} / {i3}"
    );
}
