//! Sec. 4.2.4 on the reference, through the shipped case files: the claims the text makes about
//! Figs. 4.6–4.9 for case 1 (no saturation, no formation feedback), case 2 (saturation, no
//! feedback), case 3 (saturation and feedback) and case 4 (feedback, no saturation). The same
//! claims are data (`laws::formation`'s claims, listed in each case file's `[claims]`, reported in
//! `summary.json`); the tests below assert them from the samples directly, and that the data
//! gives every file's stated verdict.

use std::sync::OnceLock;

use crate::spacecraft_support::*;

const CASES: [&str; 4] = [
    "spacecraft-nine-case1.toml",
    "spacecraft-nine-case2.toml",
    "spacecraft-nine-case3.toml",
    "spacecraft-nine-case4.toml",
];

/// The four runs, computed once (in parallel) for all the tests of this file.
fn cases() -> &'static [Run] {
    static RUNS: OnceLock<Vec<Run>> = OnceLock::new();
    RUNS.get_or_init(|| {
        std::thread::scope(|s| {
            let handles: Vec<_> = CASES.iter().map(|f| s.spawn(|| run_file(f))).collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        })
    })
}

/// Spacecraft #1, #4 and #7 of Fig. 4.7 (0-based).
const FIG_4_7: [usize; 3] = [0, 3, 6];

fn position_errors(run: &Run, agent: usize) -> Vec<(f64, f64)> {
    tracking(run, agent).iter().map(|t| (t.0, t.1)).collect()
}

fn attitude_errors(run: &Run, agent: usize) -> Vec<(f64, f64)> {
    tracking(run, agent).iter().map(|t| (t.0, t.2)).collect()
}

fn relative_component(run: &Run, k: usize) -> Vec<(f64, f64)> {
    relative(run).iter().map(|r| (r.0, r.1[k])).collect()
}

#[test]
fn the_case_files_differ_only_in_saturation_and_formation_feedback() {
    let runs = cases();
    let expected = [(false, false), (true, false), (true, true), (false, true)];
    for (r, (saturated, feedback)) in runs.iter().zip(expected) {
        let f = laws::formation::of(&r.scenario).unwrap().resolved();
        assert_eq!(
            (f.is_saturated(), f.has_formation_feedback()),
            (saturated, feedback),
            "{}",
            r.scenario.name
        );
        assert_eq!(f.agents(), 9);
        assert_eq!(f.patterns.len(), 1, "the 45° group rotation");
        // Sec. 4.2.4's masses and limits
        assert_eq!(f.vehicles[0].mass, 1500.0);
        assert!(f.vehicles[1..].iter().all(|v| v.mass == 150.0));
        if saturated {
            assert_eq!(f.vehicles[0].force_limit.unwrap().x, 2.0);
            assert_eq!(f.vehicles[0].torque_limit.unwrap().z, 0.0006);
            assert!(f.vehicles[1..].iter().all(|v| v.force_limit.unwrap().y == 1.0
                && v.torque_limit.unwrap().x == 0.0003));
        }
    }
    // Without their limits and their formation feedback, every case resolves to case 1.
    let normal = |s: &laws::Scenario| {
        let mut f = laws::formation::of(s).unwrap().clone();
        f.remove_limits();
        f.set_formation_feedback(nalgebra::Matrix3::zeros());
        (
            f.resolved().clone(),
            s.topology.clone(),
            s.timing.clone(),
            s.run.clone(),
        )
    };
    let base = normal(&runs[0].scenario);
    for r in &runs[1..] {
        assert!(
            normal(&r.scenario) == base,
            "{} differs elsewhere",
            r.scenario.name
        );
    }
}

#[test]
fn every_case_synchronises_its_coordination_vectors() {
    // Fig. 4.6: "each instantiation of the coordination vector is synchronized asymptotically in
    // all these cases"; large at first because the instantiations start at different times.
    for r in cases() {
        let c = coordination(r);
        let peak = max_of(c.iter().map(|p| p.1));
        let last = c.last().unwrap().1;
        assert!(
            peak > 1e-4,
            "{}: no start-time discrepancy {peak:e}",
            r.scenario.name
        );
        assert!(
            last < 1e-8,
            "{}: coordination error {last:e} at the end",
            r.scenario.name
        );
        assert!(
            r.outcome.patterns_completed == 1,
            "{}: rotation not completed",
            r.scenario.name
        );
    }
}

#[test]
fn cases_1_and_2_have_identical_coordination_errors_and_case_3_a_larger_maximum() {
    // "Case 1 and 2 are identical since the actuator saturation does not affect the dynamics of
    // the virtual structure when there is no formation feedback."
    let runs = cases();
    let (c1, c2, c3) = (
        coordination(&runs[0]),
        coordination(&runs[1]),
        coordination(&runs[2]),
    );
    assert_eq!(c1.len(), c2.len());
    assert_eq!(c1, c2, "bit-identical coordination errors");
    let xi = |r: &Run| {
        r.out
            .samples
            .iter()
            .map(|s| s.xi.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(xi(&runs[0]), xi(&runs[1]), "bit-identical ξ_i");
    // "The maximum average coordination error in case 3 is larger than that in the other two."
    let (m1, m3) = (
        max_of(c1.iter().map(|p| p.1)),
        max_of(c3.iter().map(|p| p.1)),
    );
    assert!(m3 > 2.0 * m1, "case 3 {m3:e} vs case 1 {m1:e}");
}

#[test]
fn saturation_makes_the_absolute_tracking_errors_of_case_2_much_larger_than_case_1() {
    // Fig. 4.7: "The absolute position and attitude tracking errors in case 2 are much larger
    // than those in the other two cases due to the actuator saturation."
    let runs = cases();
    for a in FIG_4_7 {
        let (p1, p2) = (position_errors(&runs[0], a), position_errors(&runs[1], a));
        let (q1, q2) = (attitude_errors(&runs[0], a), attitude_errors(&runs[1], a));
        let ratio = integral(&p2) / integral(&p1);
        let att = integral(&q2) / integral(&q1);
        println!(
            "#{}: ∫‖r̃‖ case 2 / case 1 = {ratio:.1}, ∫‖q̃‖ = {att:.1}",
            a + 1
        );
        assert!(ratio > 1.5 && att > 1.5, "#{}: {ratio} {att}", a + 1);
        if a != 0 {
            // the daughters fly the 390 m arcs: they fall far behind their place-holders
            let (m1, m2) = (
                max_of(p1.iter().map(|p| p.1)),
                max_of(p2.iter().map(|p| p.1)),
            );
            assert!(m2 > 10.0 * m1, "#{}: max {m2} vs {m1}", a + 1);
            assert!(ratio > 50.0, "#{}: {ratio}", a + 1);
        }
        // "the tracking errors in each case will decrease to zero asymptotically"
        for p in [&p1, &p2] {
            assert!(p.last().unwrap().1 < 1e-6);
        }
    }
}

#[test]
fn formation_feedback_brings_case_3_back_near_case_1_despite_saturation() {
    // "In case 3, with formation feedback, the absolute position and attitude tracking errors are
    // similar to those in case 1 even if there is actuator saturation."
    let runs = cases();
    for a in FIG_4_7 {
        let p: Vec<Vec<(f64, f64)>> = runs.iter().map(|r| position_errors(r, a)).collect();
        let q: Vec<Vec<(f64, f64)>> = runs.iter().map(|r| attitude_errors(r, a)).collect();
        let max = |s: &[(f64, f64)]| max_of(s.iter().map(|x| x.1));
        assert!(
            max(&p[2]) <= 1.05 * max(&p[0]),
            "#{}: max ‖r̃‖ {} vs {}",
            a + 1,
            max(&p[2]),
            max(&p[0])
        );
        assert!(max(&q[2]) <= 1.05 * max(&q[0]), "#{}: max ‖q̃‖", a + 1);
        let (i1, i2, i3) = (integral(&p[0]), integral(&p[1]), integral(&p[2]));
        let (j1, j2, j3) = (integral(&q[0]), integral(&q[1]), integral(&q[2]));
        println!(
            "#{}: ∫‖r̃‖ {i1:.1} / {i2:.1} / {i3:.1}, ∫‖q̃‖ {j1:.2} / {j2:.2} / {j3:.2} (cases 1/2/3)",
            a + 1
        );
        assert!(j3 < 0.5 * j2, "#{}: ∫‖q̃‖ {j3} vs case 2 {j2}", a + 1);
        if a == 0 {
            // the mothership sits on the rotation axis: its position error is only its initial
            // one, worked off at the same saturated rate in cases 2 and 3
            assert!(i3 <= i2 * (1.0 + 1e-9), "#1: ∫‖r̃‖ {i3} vs case 2 {i2}");
        } else {
            assert!(i3 < 3.0 * i1, "#{}: ∫‖r̃‖ {i3} vs case 1 {i1}", a + 1);
            assert!(i3 < 0.2 * i2, "#{}: ∫‖r̃‖ {i3} vs case 2 {i2}", a + 1);
        }
    }
    // "... but the system convergence time will become longer correspondingly"
    let done = |r: &Run| r.outcome.patterns[0].complete_tick.unwrap();
    assert!(done(&runs[2]) > done(&runs[0]));
    assert!(done(&runs[1]) > done(&runs[2]), "case 2 completes last");
}

#[test]
fn formation_feedback_keeps_the_relative_errors_of_case_3_below_case_2() {
    // Fig. 4.8: "the relative position tracking errors in case 2 are larger than those in the
    // other two cases ... In case 3, with formation feedback, the relative position errors are
    // smaller than those in case 2."
    let runs = cases();
    for k in 0..2 {
        let i: Vec<f64> = runs
            .iter()
            .map(|r| integral(&relative_component(r, k)))
            .collect();
        assert!(
            i[2] < 0.5 * i[1],
            "relative position {k}: case 3 {} vs case 2 {}",
            i[2],
            i[1]
        );
        assert!(
            i[0] < i[1],
            "relative position {k}: case 1 {} vs case 2 {}",
            i[0],
            i[1]
        );
    }
    let max = |r: &Run, k: usize| max_of(relative_component(r, k).iter().map(|x| x.1));
    assert!(max(&runs[2], 1) < max(&runs[1], 1));
    // Relative attitude errors of the pairs with the mothership (‖q1−q4‖, ‖q7−q1‖): case 3 far
    // below case 2. The text says case 3 is below both other cases; the run disagrees (not below
    // case 1, and ‖q4−q7‖ between two daughters, which lag alike in case 2, is smaller in case 2):
    // spacecraft-nine-case3.toml lists that claim as not held, and the next test checks it.
    for k in [2, 4] {
        let (i2, i3) = (
            integral(&relative_component(&runs[1], k)),
            integral(&relative_component(&runs[2], k)),
        );
        assert!(i3 < i2, "relative attitude {k}: case 3 {i3} vs case 2 {i2}");
    }
}

#[test]
fn case_4_differs_little_from_case_1() {
    // "there is little difference between this case and case 1"
    let runs = cases();
    for a in FIG_4_7 {
        let (i1, i4) = (
            integral(&position_errors(&runs[0], a)),
            integral(&position_errors(&runs[3], a)),
        );
        assert!((i4 - i1).abs() < 0.1 * i1, "#{}: {i4} vs {i1}", a + 1);
    }
}

#[test]
fn controls_decay_to_zero_and_never_exceed_their_limits() {
    // Fig. 4.9: "both the control force and control torque approach zero asymptotically".
    for r in cases() {
        let f = laws::formation::of(&r.scenario).unwrap().resolved();
        for i in 0..9 {
            let c = controls(r, i);
            let last = c.last().unwrap().1;
            assert!(
                last[..3].iter().all(|x| x.abs() < 1e-6),
                "{} #{}: {last:?}",
                r.scenario.name,
                i + 1
            );
            assert!(
                last[3..].iter().all(|x| x.abs() < 1e-8),
                "{} #{}: {last:?}",
                r.scenario.name,
                i + 1
            );
            let p = &f.vehicles[i];
            for (_, u) in &c {
                for k in 0..3 {
                    if let Some(l) = p.force_limit {
                        assert!(
                            u[k].abs() <= l[k],
                            "{} #{} f: {u:?}",
                            r.scenario.name,
                            i + 1
                        );
                    }
                    if let Some(l) = p.torque_limit {
                        assert!(
                            u[3 + k].abs() <= l[k],
                            "{} #{} τ: {u:?}",
                            r.scenario.name,
                            i + 1
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn tau_z_of_spacecraft_1_saturates_early_in_case_2_and_less_with_feedback() {
    // Fig. 4.9: "τ_z saturates in case 2 during the initial time period while this saturation is
    // mitigated with formation feedback introduced in case 3."
    let runs = cases();
    let limit = 0.0006;
    let saturated_secs = |r: &Run| {
        let c = controls(r, 0);
        c.windows(2)
            .filter(|w| w[0].1[5].abs() >= limit * (1.0 - 1e-12))
            .map(|w| w[1].0 - w[0].0)
            .sum::<f64>()
    };
    // the unsaturated law asks for more than the limit at the start
    let c1 = controls(&runs[0], 0);
    assert!(
        c1.iter()
            .take_while(|x| x.0 < 60.0)
            .any(|x| x.1[5].abs() > 2.0 * limit)
    );
    let c2 = controls(&runs[1], 0);
    let early = c2.iter().filter(|x| x.0 > 5.0 && x.0 < 50.0);
    assert!(
        early.clone().all(|x| x.1[5].abs() >= limit * (1.0 - 1e-12)),
        "τ_z at its limit early on"
    );
    let (s2, s3) = (saturated_secs(&runs[1]), saturated_secs(&runs[2]));
    println!("τ_z of #1 at its limit: case 2 {s2:.1} s, case 3 {s3:.1} s");
    assert!(s3 < 0.6 * s2, "case 3 {s3} s vs case 2 {s2} s");
}

#[test]
fn every_case_file_gives_the_verdicts_its_claims_section_states() {
    for r in cases() {
        let claims = laws::formation::claims(&view(r));
        assert_eq!(
            claims.len(),
            r.scenario.claims.checks().len(),
            "{}",
            r.scenario.name
        );
        for c in &claims {
            assert!(
                c.as_expected(),
                "{}: {} {} but the file says {:?}",
                r.scenario.name,
                c.id,
                if c.holds { "holds" } else { "does not hold" },
                c.expected
            );
        }
    }
    // Fig. 4.8's attitude claim, not held, with its numbers: ∫‖q1 − q4‖dt 1.14 / 62.2 / 6.97 and
    // ∫‖q4 − q7‖dt 1.23 / 1.93 / 4.14 for cases 1 / 2 / 3.
    let c3 = &cases()[2];
    let claims = laws::formation::claims(&view(c3));
    let attitude = claims
        .iter()
        .find(|c| c.id == "fig-4.8-case-3-relative-attitude-smallest")
        .expect("listed in case 3");
    assert!(!attitude.holds);
    let value = |name: &str| {
        attitude
            .numbers
            .iter()
            .find(|n| n.name == name)
            .unwrap_or_else(|| panic!("{name}"))
            .value
    };
    for (name, expected) in [
        ("∫‖q1 − q4‖dt, case 1 (s)", 1.14),
        ("∫‖q1 − q4‖dt, case 2 (s)", 62.2),
        ("∫‖q1 − q4‖dt, case 3 (s)", 6.97),
        ("∫‖q4 − q7‖dt, case 1 (s)", 1.23),
        ("∫‖q4 − q7‖dt, case 2 (s)", 1.93),
        ("∫‖q4 − q7‖dt, case 3 (s)", 4.14),
    ] {
        let v = value(name);
        assert!(
            (v - expected).abs() < 0.01 * expected,
            "{name}: {v} vs {expected}"
        );
    }
}

/// `run` with K_F replaced by `k_f` I.
fn with_feedback(run: &Run, k_f: f64) -> Run {
    let mut s = run.scenario.clone();
    if let laws::AnyLaw::Formation(f) = &mut s.law {
        f.set_formation_feedback(nalgebra::Matrix3::identity() * k_f);
    }
    s.claims = scenario::Claims::default();
    crate::spacecraft_support::run(s)
}

#[test]
fn a_larger_formation_feedback_slows_the_rotation_and_with_saturation_shrinks_the_errors() {
    // "When we increase the entries in the gain matrix K_F ..., the absolute tracking errors can
    // be decreased further but the system convergence time will become longer correspondingly":
    // K_F = 0, 0.05 (the case files), 0.2 and 0.5, with the limits of case 3 and without (case 4).
    let values = [0.0, 0.05, 0.2, 0.5];
    let runs = cases();
    let done = |r: &Run| r.outcome.patterns[0].complete_tick.unwrap() as f64 * r.scenario.run.dt();
    let total = |r: &Run| {
        (0..9)
            .map(|a| integral(&position_errors(r, a)))
            .sum::<f64>()
    };
    for (base, saturated) in [(&runs[2], true), (&runs[3], false)] {
        let swept: Vec<Run> = values.iter().map(|&k| with_feedback(base, k)).collect();
        let times: Vec<f64> = swept.iter().map(done).collect();
        let errors: Vec<f64> = swept.iter().map(total).collect();
        println!(
            "saturated {saturated}: K_F {values:?}: completed at {times:?} s, Σ∫‖r̃‖dt {errors:?} m s"
        );
        if saturated {
            // The errors shrink at every step. The time grows from K_F = 0.05 on; at K_F = 0
            // (case 2) the saturated spacecraft lag far behind and the rotation completes last.
            assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
            assert!(times[1..].windows(2).all(|w| w[1] > w[0]), "{times:?}");
            assert!(times[0] > times[3], "{times:?}");
        } else {
            // Without limits the time grows at every step, but Σ∫‖r̃‖dt, the initial errors
            // worked off at the trackers' own rate, grows a little: not "decreased further".
            assert!(times.windows(2).all(|w| w[1] > w[0]), "{times:?}");
            assert!(errors.windows(2).all(|w| w[1] > w[0]), "{errors:?}");
            assert!(errors[3] < 1.1 * errors[0], "{errors:?}");
        }
    }
}
