//! Sec. 4.3.3 through the shipped scenarios `satisficing-spiral.toml` (F(t₀) = 0.1 < F_U) and
//! `satisficing-spiral-above.toml` (F(t₀) = 0.43 > F_U), run by the study.

use control::satisficing::{ClassK, ControlWeight, SatisficingPoint};
use control::unicycle::off_axis_velocity;
use laws::Scenario;
use laws::study::satisficing::{SatisficingOutcome, SatisficingStudy, SpiralRecord};
use nalgebra::{Matrix2, Vector2};
use rundata::Collect;

use crate::{shipped, study};

fn run(name: &str) -> (Scenario, SatisficingStudy, SatisficingOutcome, Collect) {
    let scenario = shipped(name);
    let Some(spiral) = study(&scenario).satisficing.as_deref() else {
        panic!("{name} is not the satisficing study")
    };
    let spiral = (**spiral).clone();
    let mut out = Collect::default();
    let outcome = spiral
        .simulate(&scenario, &mut out)
        .unwrap_or_else(|e| panic!("{name}: {e}"));
    (scenario, spiral, outcome, out)
}

/// Checks (4.21)–(4.31) by hand for `f = 0`, `g = I`, `R = I`, `V = ½‖e‖²`, `l = σ(V)`: the
/// witness that `u ∈ S_R` has `b > b̲ = 2√(l‖e‖²)/‖e‖²`, `‖ν‖ < 1`, `eᵀν ≤ 0` and
/// `u = −½ b e + √(¼ b²‖e‖² − l) ν`.
fn assert_robustly_satisficing(study: &SatisficingStudy, record: &SpiralRecord) {
    assert_eq!(study.weight(), [1.0, 1.0], "the hand check assumes R = I");
    for (i, robot) in record.robots.iter().enumerate() {
        let e = Vector2::new(robot.z[0] - robot.desired[0], robot.z[1] - robot.desired[1]);
        let u = Vector2::new(robot.u[0], robot.u[1]);
        let v = 0.5 * e.norm_squared();
        let l = match study.cost() {
            ClassK::Square => v * v,
            other => other.eval(v),
        };
        let point = SatisficingPoint {
            dv_dx: e.transpose(),
            f: Vector2::zeros(),
            g: Matrix2::identity(),
            l,
            weight: ControlWeight::identity(),
        };
        let (b, nu) = point
            .robust_witness(&u)
            .unwrap_or_else(|| panic!("robot {}: u ∉ S_R at t = {}", i + 1, record.t_s));
        let c = e.norm_squared();
        let b_lower = 2.0 * (l * c).sqrt() / c;
        let rebuilt = -e * (0.5 * b) + nu * (0.25 * b * b * c - l).sqrt();
        assert!(
            b > b_lower && nu.norm() < 1.0 && e.dot(&nu) <= 1e-15,
            "t = {}",
            record.t_s
        );
        assert!(
            (rebuilt - u).norm() <= 1e-9 * (1.0 + u.norm()),
            "t = {}",
            record.t_s
        );
        assert!(robot.in_robust_set);
        // The unicycle's (v, ω) makes the off-axis point move with u: (v, Lω) = R(−φ) u.
        let moved = off_axis_velocity(&robot.pose, study.offset_m(), robot.command);
        assert!((moved - u).norm() <= 1e-12 * (1.0 + u.norm()));
    }
}

#[test]
fn below_f_upper_the_formation_stays_below_it_completes_and_then_settles() {
    let (scenario, study, out, collect) = run("satisficing-spiral.toml");
    let m = &out.metrics;
    let law = study.law();
    let f_u = law.f_upper;
    println!(
        "F(t0) = {:.4}: max F {:.6}, mean F/F_U while moving {:.4}, completion {:?} s, final F {:.3e}, max relative error {:.4} m",
        m.initial_measure,
        m.max_measure,
        m.mean_measure_ratio_while_moving,
        m.completion_time_s,
        m.final_measure,
        m.max_relative_error_m
    );
    assert!((out.records[0].measure - 0.1).abs() < 1e-12);
    // Lemma 4.3.1: F(t₀) ≤ F_U ⇒ F(t) ≤ F_U for all t.
    for r in &out.records {
        assert!(r.measure <= f_u, "F = {} > F_U at t = {}", r.measure, r.t_s);
    }
    // Fig. 4.11: F ≈ F_U while the formation is far from its goal.
    assert!(m.mean_measure_ratio_while_moving > 0.95);
    // s reaches s₂ in finite time, after which F decreases to zero.
    let k = out
        .records
        .iter()
        .position(|r| r.s >= law.s2)
        .expect("s never reached s₂");
    let completion = out.records[k].t_s;
    assert!(completion < scenario.run.duration() - 50.0, "{completion}");
    assert!(
        out.records[k..]
            .windows(2)
            .all(|w| w[1].measure <= w[0].measure)
    );
    assert!(out.records.last().unwrap().measure < 1e-4 * f_u);
    assert!(
        out.records[k..]
            .iter()
            .all(|r| r.s == law.s2 && r.s_dot == 0.0)
    );
    // s never decreases and stays in [s₁, s₂].
    assert!(out.records.windows(2).all(|w| w[1].s >= w[0].s));
    for r in out.records.iter().step_by(7) {
        assert_robustly_satisficing(&study, r);
    }
    // Every claim the study makes holds, and the run recorded both robots every 10th tick.
    for c in &out.claims {
        assert!(c.holds, "{}: {:?} vs {:?}", c.statement, c.value, c.limit);
    }
    assert_eq!(
        collect.samples.len(),
        2 * (scenario.run.ticks() as usize / 10 + 1)
    );
}

#[test]
fn above_f_upper_the_formation_falls_below_it_and_stays_below() {
    let (_, study, out, _) = run("satisficing-spiral-above.toml");
    let m = &out.metrics;
    let law = study.law();
    let f_u = law.f_upper;
    println!(
        "F(t0) = {:.4}: below F_U after {:?} s, max F after {:?}, completion {:?} s, final F {:.3e}",
        m.initial_measure,
        m.time_below_upper_s,
        m.max_measure_after_below,
        m.completion_time_s,
        m.final_measure
    );
    assert!((out.records[0].measure - 0.43).abs() < 1e-12);
    let below = out
        .records
        .iter()
        .position(|r| r.measure < f_u)
        .expect("F never fell below F_U");
    // Theorem 4.3.2: while F ≥ F_U, Ḟ < 0; once below F_U, F stays below.
    assert!(
        out.records[..=below]
            .windows(2)
            .all(|w| w[1].measure < w[0].measure)
    );
    assert!(out.records[below..].iter().all(|r| r.measure <= f_u));
    // "F decreases quickly": well before the formation has moved a tenth of the way.
    assert!(out.records[below].s < 0.1 * (law.s2 - law.s1));
    let k = out.records.iter().position(|r| r.s >= law.s2).unwrap();
    assert!(
        out.records[k..]
            .windows(2)
            .all(|w| w[1].measure <= w[0].measure)
    );
    assert!(out.records.last().unwrap().measure < 1e-4 * f_u);
    for r in out.records.iter().step_by(11) {
        assert_robustly_satisficing(&study, r);
    }
    assert!(out.claims.iter().all(|c| c.holds), "{:?}", out.claims);
}

#[test]
fn both_starts_complete_at_about_the_same_time_and_runs_repeat_exactly() {
    let (_, _, below, _) = run("satisficing-spiral.toml");
    let (_, _, above, _) = run("satisficing-spiral-above.toml");
    let (a, b) = (
        below.metrics.completion_time_s.unwrap(),
        above.metrics.completion_time_s.unwrap(),
    );
    // Figs. 4.11 and 4.13 show about the same completion time (the text: about 261 s).
    println!("completion: {a:.2} s (F(t0) = 0.1), {b:.2} s (F(t0) = 0.43)");
    assert!((a - b).abs() < 0.02 * a, "{a} vs {b}");
    assert!((200.0..330.0).contains(&a), "{a}");
    let (_, _, again, _) = run("satisficing-spiral.toml");
    assert_eq!(again, below);
}
