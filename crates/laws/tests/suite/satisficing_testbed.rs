//! Sec. 4.3.3's hardware test emulated (`scenarios/satisficing-spiral-testbed.toml`): F_U = 0.1,
//! the desired distance commanded to vary along the spiral, overhead-vision noise on the poses
//! the law sees. Checked: the distance follows its command, the claims give the verdicts the file
//! states, and the same file without the noise holds every claim (so what is not held is the
//! noise's doing).

use laws::Scenario;
use laws::study::satisficing::{SatisficingOutcome, SatisficingStudy};
use rundata::Collect;

use crate::{shipped, study, study_mut};

fn load() -> Scenario {
    shipped("satisficing-spiral-testbed.toml")
}

/// The spiral of `s`.
fn spiral(s: &Scenario) -> &SatisficingStudy {
    study(s).satisficing.as_deref().expect("the spiral")
}

fn simulate(scenario: &Scenario) -> SatisficingOutcome {
    spiral(scenario)
        .simulate(scenario, &mut Collect::default())
        .expect("runs")
}

fn without_noise(mut s: Scenario) -> Scenario {
    study_mut(&mut s)
        .satisficing
        .as_deref_mut()
        .expect("the spiral")
        .noise = None;
    s
}

#[test]
fn the_distance_follows_its_command_and_the_verdicts_are_the_files() {
    let scenario = load();
    let study = study(&scenario);
    let sat = spiral(&scenario);
    let changes = sat.formation().changes;
    assert!(sat.noise.is_some() && changes.as_slice().len() >= 2);
    let out = simulate(&scenario);
    // The commanded distance visits every value the file gives, and the robots follow it.
    let commanded: Vec<f64> = out.records.iter().map(|r| r.desired_distance).collect();
    for c in changes.as_slice() {
        assert!(
            commanded.iter().any(|d| (d - c.to_m).abs() < 1e-12),
            "{}",
            c.to_m
        );
    }
    let last = out.records.last().expect("records");
    assert!(last.relative_error() < 1e-3, "{}", last.relative_error());
    // The law saw noisy poses: its F differs from the true one.
    assert!(out.records.iter().any(|r| r.measure != r.true_measure));
    for c in &out.claims {
        assert_eq!(
            Some(c.holds),
            study.expected(&c.id),
            "{}: {:?}",
            c.statement,
            c.value
        );
    }
    let preserved = out
        .claims
        .iter()
        .find(|c| c.id == "formation-preserved")
        .expect("the claim");
    assert!(preserved.holds);
}

#[test]
fn without_the_noise_every_claim_holds() {
    let clean = without_noise(load());
    let out = simulate(&clean);
    for c in &out.claims {
        assert!(c.holds, "{}: {:?} vs {:?}", c.statement, c.value, c.limit);
    }
    assert!(out.records.iter().all(|r| r.measure == r.true_measure));
    // Starting above F_U, F fell below it and never rose above it again.
    assert!(out.metrics.initial_measure > out.metrics.f_upper);
    assert!(out.metrics.max_measure_after_below.expect("fell below") <= out.metrics.f_upper);
}
