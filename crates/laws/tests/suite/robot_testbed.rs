//! Sec. 5.3's testbed loop emulated (`scenarios/robot-tracking-testbed.toml`): both velocity
//! laws drive the robot through the PID wheel-velocity loop of Fig. 5.11 with vision noise, and
//! the backstepping cases of Figs. 5.15–5.18 run beside them. Checked: the loop is the kinematic
//! robot in the limit of a fast motor, its lag is felt, the claims give the verdicts the file
//! states (the discontinuous law's tracking not held through the loop), and the Figs. 5.17/5.18
//! switching claim rests on the backstepping cases' own series.

use laws::Scenario;
use laws::study::robot::{RobotPlant, RobotStudy, Wheels};
use laws::study::tracking::{CaseOutcome, CaseStep, TrackingOutcome};
use rundata::Collect;
use scenario::{At, NonNegative, Positive};

use crate::{shipped, study, study_mut};

/// The robot study of `s`.
fn robot(s: &Scenario) -> &RobotStudy {
    study(s).robot.as_deref().expect("the robot study")
}

/// The robot study of `s`, to change it.
fn robot_mut(s: &mut Scenario) -> &mut RobotStudy {
    study_mut(s).robot.as_deref_mut().expect("the robot study")
}

fn simulate(scenario: &Scenario) -> TrackingOutcome {
    robot(scenario).simulate(scenario, &mut Collect::default())
}

fn case<'a>(out: &'a TrackingOutcome, name: &str) -> &'a CaseOutcome {
    out.cases.iter().find(|c| c.name == name).expect("the case")
}

/// The testbed file with its wheel loop changed by `f`, cut to `seconds`.
fn with_wheels(seconds: f64, f: impl Fn(&mut Wheels)) -> Scenario {
    let mut s = shipped("robot-tracking-testbed.toml");
    s.run.duration = At::unwritten(Positive::known(seconds));
    f(robot_mut(&mut s)
        .wheels
        .as_deref_mut()
        .expect("the file has a wheel loop"));
    s
}

#[test]
fn a_fast_wheel_loop_is_the_kinematic_robot_and_the_lag_is_felt() {
    // A 0.1 ms motor under a pure integral loop with k_i·dt = 1 is deadbeat: the actual
    // velocities reach each command one plant step after it, so the saturation case moves as on
    // the kinematic robot, one step late (same noise stream).
    let fast = with_wheels(20.0, |w| {
        w.time_constant = Positive::known(1e-4);
        w.kp = NonNegative::known(0.0);
        w.ki = NonNegative::known(100.0);
        w.kd = NonNegative::known(0.0);
        w.voltage_limit = Positive::known(1e6);
    });
    let mut kinematic = fast.clone();
    for c in &mut robot_mut(&mut kinematic).cases {
        if *c.plant == RobotPlant::Wheels {
            *c.plant = RobotPlant::Kinematic;
        }
    }
    let (a, b) = (simulate(&fast), simulate(&kinematic));
    let (a, b) = (case(&a, "saturation"), case(&b, "saturation"));
    // The robot starts at rest behind the wheels; after the first updates both agree closely.
    let gap = a
        .steps
        .iter()
        .zip(&b.steps)
        .map(|(x, y)| (x.pose.x - y.pose.x).hypot(x.pose.y - y.pose.y))
        .fold(0.0, f64::max);
    assert!(
        gap < 5e-3,
        "largest distance between the two robots: {gap} m"
    );
    // The shipped loop's 50 ms motor: the actual speed lags the command after a jump.
    let out = simulate(&with_wheels(20.0, |_| {}));
    let sat = case(&out, "saturation");
    let lag = sat
        .steps
        .iter()
        .map(|s| (s.command.v - s.velocity.v).abs())
        .fold(0.0, f64::max);
    assert!(lag > 0.05, "largest |v^c − v^a| = {lag} m/s");
    assert_eq!(sat.steps[0].velocity.v, 0.0, "the robot starts at rest");
}

#[test]
fn the_testbed_file_gives_the_verdicts_it_states() {
    let scenario = shipped("robot-tracking-testbed.toml");
    let study = study(&scenario);
    let out = simulate(&scenario);
    for c in &out.claims {
        assert_eq!(
            Some(c.holds),
            study.expected(&c.id),
            "{}: {:?} vs {:?}",
            c.statement,
            c.value,
            c.limit
        );
    }
    let not_held: Vec<&str> = study
        .not_held
        .iter()
        .flat_map(|ids| ids.iter().map(|id| id.as_str()))
        .collect();
    assert_eq!(not_held, ["discontinuous-tracks"]);
    // Through the loop the discontinuous law is off by more than the 0.05 m band late in the
    // run, the saturation law is not.
    let tail = |c: &CaseOutcome| c.metrics.tail_max_position_error_m;
    assert!(tail(case(&out, "discontinuous")) > 0.05);
    assert!(tail(case(&out, "saturation")) < 0.05);
    // Figs. 5.17/5.18: the claim's numbers are the backstepping cases' total variations.
    let claim = out
        .claims
        .iter()
        .find(|c| c.id == "backstepping-discontinuous-switches-more-than-backstepping-saturation")
        .expect("the switching claim");
    let tv = |c: &CaseOutcome, f: fn(&CaseStep) -> f64| -> f64 {
        c.steps
            .windows(2)
            .map(|w| (f(&w[1]) - f(&w[0])).abs())
            .sum()
    };
    let dis = case(&out, "backstepping-discontinuous");
    let sat = case(&out, "backstepping-saturation");
    let torque = |s: &CaseStep| s.force_torque.unwrap_or_default().torque_n_m;
    assert_eq!(dis.metrics.torque_variation, Some(tv(dis, torque)));
    let number = |name: &str| {
        claim
            .numbers
            .iter()
            .find(|n| n.name == name)
            .unwrap_or_else(|| panic!("{name}"))
            .value
    };
    assert_eq!(
        number("backstepping-saturation: total variation of actual ω (rad/s)"),
        tv(sat, |s| s.velocity.omega)
    );
    assert!(claim.holds);
}
