//! What each key means, for the messages about its value: `dt = 0 must be > 0: expected the
//! seconds of simulated time per tick`. One line per key (docs/SCENARIOS.md says more);
//! [`crate::error::Source::invalid`] looks a key up by its dotted path in the file.

/// Tables written in more than one place with the same keys: their paths are looked up as
/// the first one's.
const SAME_KEYS: &[(&str, &str)] = &[
    ("links.override.", "links."),
    ("topology.graphs.", "topology."),
    ("vehicle.override.", "vehicle."),
    ("uavs.limits.", "study.uav.limits."),
    ("uavs.controller.", "study.uav.controller."),
    ("uavs.autopilot.", "study.uav.autopilot."),
    ("uavs.reference.", "study.uav.reference."),
    ("study.robot.reference.", "study.uav.reference."),
    ("study.robot.noise.", "study.uav.noise."),
    ("study.robot.initial.pose", "study.uav.initial.pose"),
    ("study.robot.initial.error", "study.uav.initial.error"),
    ("study.robot.control_period", "study.uav.control_period"),
    ("study.robot.settle_tolerance", "study.uav.settle_tolerance"),
    ("study.robot.controller.gamma", "study.uav.controller.gamma"),
];

/// What the key at `path` (`links.override.noise`) holds, phrased to follow "expected".
pub(crate) fn of(path: &str) -> Option<&'static str> {
    let shared = SAME_KEYS
        .iter()
        .find_map(|(from, to)| path.strip_prefix(from).map(|rest| format!("{to}{rest}")));
    meaning(shared.as_deref().unwrap_or(path))
}

#[rustfmt::skip]
fn meaning(path: &str) -> Option<&'static str> {
    Some(match path {
        "run.dt" => "the seconds of simulated time per tick",
        "run.duration" => "the simulated seconds of the run",
        "run.time_scale" => "simulated seconds per wall-clock second",
        "topology.agents" => "the number of agents, at least 1",
        "topology.adjacency" => "a weight σ_ij (0 = no link)",
        "topology.weight" => "the weight of every link of the graph",
        "topology.switching.dwell" => "a dwell time in seconds",
        "topology.switching.at" => "a switch time in seconds",
        "links.delay" => "a delay in seconds",
        "links.delay.min" => "the smallest delay in seconds",
        "links.delay.max" => "the largest delay in seconds",
        "links.jitter" => "the largest extra delay in seconds",
        "links.noise" => "the standard deviation of the noise on received values",
        "timing.periods" => "a control period in seconds",
        "timing.start_offsets" => "a start offset in seconds",
        "consensus.gamma" => "the gain γ that multiplies C in (3.4)",
        "consensus.self_weight" => "the weight α_ii of an agent's own value in (3.1)",
        "consensus.initial" => "a component of ξ_i(0)",
        "consensus.self_delay" => "whether the agent uses its own value as old as its neighbours' (true) or its current one (false)",
        "double_integrator.gamma" => "the velocity gain γ of the double-integrator law",
        "double_integrator.initial" => "a component of ξ_i(0)",
        "double_integrator.initial_rates" => "a component of ζ_i(0)",
        "virtual_structure.goal_stiffness" => "K_G of (4.9), a number times I",
        "virtual_structure.goal_damping" => "Γ_Gi = D_G of (4.9) of one agent",
        "virtual_structure.sync_stiffness" => "K_S of (4.9), a number times I",
        "virtual_structure.sync_damping" => "D_S of (4.9), a number times I",
        "virtual_structure.initial_errors" => "r̃_Fx(0) of an agent",
        "fault.at" => "a time in seconds",
        "expect.consensus_within" => "the largest disagreement allowed at the end",
        "expect.equilibrium_within" => "the largest distance allowed from the predicted equilibrium",
        "expect.disagreement_above" => "the smallest disagreement required at the end",
        "expect.detection_within" => "the seconds within which each kill must be detected",
        "expect.reference_within" => "the largest distance allowed between a launched trajectory and the reference's",
        "expect.coordination_within" => "the largest average coordination error (1/N)Σ‖ξ_i − ξ̄‖ allowed at the end",
        "expect.tracking_within" => "the largest tracking error ‖X_i − X_i^d‖ allowed at the end",
        "record.every" => "a whole number of ticks ≥ 1",
        "vehicle.mass" => "the spacecraft's mass in kg",
        "vehicle.inertia" => "the inertia tensor J_i in kg m²",
        "vehicle.force_limit" => "a force limit in N per axis",
        "vehicle.torque_limit" => "a torque limit in N m per axis",
        "vehicle.tracking.rise_time" => "a rise time in seconds",
        "vehicle.tracking.damping_ratio" => "a damping ratio",
        "vehicle.tracking.position_stiffness" => "K_r of (4.6) in 1/s²",
        "vehicle.tracking.velocity_damping" => "K_v of (4.6) in 1/s",
        "vehicle.tracking.attitude_stiffness" => "k_q of (4.7) in N m",
        "vehicle.tracking.rate_damping" => "K_ω of (4.7) in N m s",
        "formation.places" => "a place-holder r_iF^d in metres",
        "formation.position_errors" => "a position error r_i(0) − r_i^d(0) in metres",
        "formation.gains.rise_time" => "a rise time in seconds",
        "formation.gains.damping_ratio" => "a damping ratio",
        "formation.gains.virtual_mass" => "the virtual mass m_F",
        "formation.gains.virtual_inertia" => "the virtual inertia J_F",
        "formation.gains.goal_stiffness" => "K_G of (4.9)/(4.11)",
        "formation.gains.goal_attitude_stiffness" => "k_G of (4.10)",
        "formation.gains.goal_damping" => "D_G of Γ_Gi = D_G + K_F e_Ti",
        "formation.gains.formation_feedback" => "K_F of Γ_Gi = D_G + K_F e_Ti",
        "formation.gains.sync_stiffness" => "K_S of (4.9)/(4.11)",
        "formation.gains.sync_attitude_stiffness" => "k_S of (4.10)",
        "formation.gains.sync_damping" => "D_S of (4.9)–(4.11)",
        "sequencer.check_every" => "the seconds between the supervisor's checks",
        "sequencer.lookahead" => "the seconds from a decision to the start of the next pattern",
        "sequencer.hold" => "the seconds every agent must stay within the thresholds",
        "sequencer.goal_within" => "the largest goal-seeking error ‖ξ_i − ξ^d‖ of a completed pattern",
        "sequencer.sync_within" => "the largest synchronisation error ‖ξ_i − ξ_j‖ of a completed pattern",
        "sequencer.tracking_within" => "the largest tracking error ‖X_i − X_i^d‖ of a completed pattern",
        "study.satisficing.separation" => "the desired distance between the two robots in metres",
        "study.satisficing.omega0" => "the rotation ω₀ of the formation per unit of s, in radians",
        "study.satisficing.s_range" => "[s₁, s₂]",
        "study.satisficing.f_upper" => "the bound F_U on the formation measure F",
        "study.satisficing.sigma" => "σ of the parameter law (4.30): a power p > 0 (V^p), \"square\" or \"identity\"",
        "study.satisficing.cost" => "σ_i of the state cost l_i = σ_i(V_i): a power p > 0 (V^p), \"square\" or \"identity\"",
        "study.satisficing.beta" => "the weight β_i of each robot in F (4.29)",
        "study.satisficing.v0" => "the nominal formation speed v₀ of (4.30) in m/s",
        "study.satisficing.delta" => "the small constant δ of (4.30)",
        "study.satisficing.offset" => "the distance L of the controlled point ahead of the wheel axis, in metres",
        "study.satisficing.kappa" => "κ in b_i = b̲_i + κ (4.31)",
        "study.satisficing.nu_fraction" => "the length ‖ν_i‖ < 1 of the robust direction in (4.31)",
        "study.satisficing.weight" => "the diagonal [r₁, r₂] of R_i, each > 0",
        "study.satisficing.initial_errors" => "one [dx, dy] per robot (m)",
        "study.satisficing.initial_headings" => "the headings φ₁, φ₂ at t₀ (rad)",
        "study.satisficing.initial_measure" => "the formation measure F(x(t₀), s(t₀)) the initial errors are scaled to",
        "study.uav.control_period" => "the controller period in seconds",
        "study.uav.settle_tolerance" => "the position error in metres under which a case counts as settled",
        "study.uav.limits.v_min" => "the stall speed v_min > 0 in m/s (5.4)",
        "study.uav.limits.v_max" => "the largest speed v_max > v_min in m/s (5.4)",
        "study.uav.limits.omega_max" => "the largest heading rate in rad/s (5.4)",
        "study.uav.limits.eps_v" => "the speed margin ε_v of (5.5) in m/s",
        "study.uav.limits.eps_omega" => "the heading-rate margin ε_ω of (5.5) in rad/s",
        "study.uav.controller.m" => "m > 0 of x̄₀ = m x₀ + x₁/π₁ (5.11)",
        "study.uav.controller.k1" => "k₁ > 1/2 of the CLF of Theorem 5.2.2",
        "study.uav.controller.gamma0" => "γ₀ > 0 of W (5.14)",
        "study.uav.controller.gamma1" => "γ₁ ∈ (0, 1) of W (5.14)",
        "study.uav.controller.gamma2" => "γ₂ ∈ (0, 1) of W (5.14)",
        "study.uav.controller.eta_omega" => "the heading-channel gain η_ω (Table 5.1's η₀) of (5.34)",
        "study.uav.controller.eta_v" => "the speed-channel gain η_v (Table 5.1's η₁) of (5.35)",
        "study.uav.autopilot.alpha_psi" => "the heading-hold constant α_ψ of (5.1) in 1/s",
        "study.uav.autopilot.alpha_v" => "the speed-hold constant α_v of (5.1) in 1/s",
        "study.uav.reference.waypoints" => "a point [x, y] in metres",
        "study.uav.reference.speeds" => "the speed of every leg in m/s, or one speed for all",
        "study.uav.reference.turn_radius" => "a radius in metres > 0, or \"tightest\" (the tightest turn the envelope allows)",
        "study.uav.reference.start" => "the pose [x, y, heading] at t = 0 (m, m, rad)",
        "study.uav.reference.pieces" => "a piece [v (m/s), ω (rad/s), duration (s)]",
        "study.uav.reference.threats" => "a point [x, y] in metres",
        "study.uav.initial.pose" => "the pose [x, y, heading] at t = 0 (m, m, rad)",
        "study.uav.initial.error" => "the error coordinates (5.6) [x_e, y_e, ψ_e] at t = 0 (m, m, rad)",
        "study.uav.initial.speed" => "the airspeed at t = 0 in m/s (autopilot plant)",
        "study.uav.noise.position" => "the standard deviation of the noise on x and y, in metres",
        "study.uav.noise.heading" => "the standard deviation of the noise on the heading, in radians",
        "study.uav.uncertainty.u0" => "the bound on |Δu₀| in rad/s (Lemma 5.2.5)",
        "study.uav.uncertainty.u1" => "the bound on |Δu₁| in m/s (Lemma 5.2.5)",
        "study.uav.case.natural_frequency" => "the natural frequency ω_n of the baseline's critically damped linearisation, in rad/s",
        "study.uav.case.nominal_speed" => "the speed in m/s the baseline's gains are designed for",
        "study.uav.case.gains" => "[K_x (1/s), K_y (1/m²), K_ψ (1/m)] of Kanayama's law, each > 0",
        "study.uav.sweep.count" => "the number of starting poses, 1…10000",
        "study.uav.sweep.position" => "the half-width of the position box in metres",
        "study.uav.sweep.heading" => "the half-width of the heading interval in radians",
        "study.robot.vehicle.mass" => "the robot's mass m in kg (5.44)",
        "study.robot.wheels.track_width" => "the distance b between the wheels in m (Fig. 5.11)",
        "study.robot.wheels.volts_per_speed" => "K_1 of Fig. 5.11, volts per m/s of wheel rim speed",
        "study.robot.wheels.time_constant" => "the time constant of each wheel motor in s",
        "study.robot.wheels.kp" => "the proportional gain of the wheel PID loop (Fig. 5.11)",
        "study.robot.wheels.ki" => "the integral gain of the wheel PID loop in 1/s (Fig. 5.11)",
        "study.robot.wheels.kd" => "the derivative gain of the wheel PID loop in s (Fig. 5.11)",
        "study.robot.wheels.voltage_limit" => "the largest motor voltage in V",
        "study.robot.vehicle.inertia" => "the robot's moment of inertia J in kg·m² (5.44)",
        "study.robot.limits.v_min" => "the smallest speed v_min > 0 in m/s (5.45)",
        "study.robot.limits.v_max" => "the largest speed v_max > v_min in m/s (5.45)",
        "study.robot.limits.omega_max" => "the largest turn rate in rad/s (5.45)",
        "study.robot.limits.eps_v1" => "ε_v1 of (5.47): v_r ≥ v_min + ε_v1, in m/s",
        "study.robot.limits.eps_v2" => "ε_v2 of (5.47): v_r ≤ v_max − ε_v2, in m/s",
        "study.robot.limits.eps_omega1" => "ε_ω1 of (5.47): ω_r ≥ −ω_max + ε_ω1, in rad/s",
        "study.robot.limits.eps_omega2" => "ε_ω2 of (5.47): ω_r ≤ ω_max − ε_ω2, in rad/s",
        "study.robot.limits.force_max" => "the largest force |F| in N",
        "study.robot.limits.torque_max" => "the largest torque |τ| in N·m",
        "study.robot.controller.lambda" => "λ > 0 of x̄₀ = λ x₀ + x₁/√(x₁² + x₂² + 1) (5.53)",
        "study.robot.controller.k" => "k > 1/2 of the CLF V₀ (5.55)",
        "study.robot.controller.eta_omega" => "the turn-rate gain η_ω of (5.59)",
        "study.robot.controller.eta_v" => "the speed gain η_v of (5.58)",
        "study.robot.controller.backstepping_gain" => "a number k (K = kI) or the diagonal [k_v, k_ω] of K in (5.61), each > 0",
        "study.robot.initial.speed" => "the dynamic robot's speed v(0) in m/s",
        "study.robot.initial.turn_rate" => "the dynamic robot's turn rate ω(0) in rad/s",
        "uavs.spacing" => "the path time in seconds between consecutive UAVs (UAV i flies the reference at ξᵢ + (N − i)·spacing)",
        "uavs.initial_errors" => "the error coordinates (5.6) [x_e, y_e, ψ_e] of the UAV's pose at t = 0 with respect to its slot's reference pose (m, m, rad)",
        "uavs.initial_speed" => "the airspeed of every UAV at t = 0 in m/s (autopilot plant)",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::of;

    #[test]
    fn tables_written_in_several_places_share_their_meanings() {
        assert_eq!(of("links.override.noise"), of("links.noise"));
        assert_eq!(of("uavs.controller.k1"), of("study.uav.controller.k1"));
        assert_eq!(
            of("study.robot.controller.gamma1"),
            of("study.uav.controller.gamma1")
        );
        assert_ne!(
            of("study.robot.controller.eta_v"),
            of("study.uav.controller.eta_v")
        );
        assert_eq!(of("run.dt"), Some("the seconds of simulated time per tick"));
        assert_eq!(of("no.such.key"), None);
    }
}
