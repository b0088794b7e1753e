//! Sec. 4.2.3's illustrative example (Fig. 4.4) through the shipped
//! `scenarios/coordination-response.toml`: each agent one instantiation with its own Γ_Gi,
//! K_G = I, K_S = D_S = 0. The run is checked against the closed form of
//! r̃̈ + Γ r̃̇ + r̃ = 0, and the claims (`laws::virtual_structure`) give the verdicts the
//! file states, over at least three Γ_G, and turn when the responses are reordered.

use laws::virtual_structure::VirtualStructure;

use crate::spacecraft_support::{Run, parse, run, run_file, view};

fn law(run: &Run) -> &VirtualStructure {
    let laws::AnyLaw::VirtualStructure(v) = &run.scenario.law else {
        panic!("a [virtual_structure] scenario")
    };
    &v.virtual_structure
}

/// The claims the law checks on `run`.
fn claims(run: &Run) -> Vec<rundata::Claim> {
    run.scenario.law.spec().report(&view(run)).claims
}

/// r̃(t) of r̃̈ + γ r̃̇ + k r̃ = 0 from r̃(0) = 1 at rest.
fn exact(gamma: f64, k: f64, t: f64) -> f64 {
    let disc = gamma * gamma - 4.0 * k;
    if disc.abs() < 1e-12 {
        let a = gamma / 2.0;
        (1.0 + a * t) * (-a * t).exp()
    } else if disc < 0.0 {
        let (a, w) = (gamma / 2.0, (-disc).sqrt() / 2.0);
        (-a * t).exp() * ((w * t).cos() + a / w * (w * t).sin())
    } else {
        let (s1, s2) = ((-gamma + disc.sqrt()) / 2.0, (-gamma - disc.sqrt()) / 2.0);
        (s2 * (s1 * t).exp() - s1 * (s2 * t).exp()) / (s2 - s1)
    }
}

#[test]
fn every_instantiation_follows_the_damped_oscillator_of_its_gamma() {
    let r = run_file("coordination-response.toml");
    let v = law(&r);
    let gammas: Vec<f64> = v.goal_damping().collect();
    assert!(gammas.len() >= 3);
    for s in &r.out.samples {
        let i = s.agent.index();
        let want = v.initial_error(i) * exact(gammas[i], v.goal_stiffness.get(), s.time);
        assert!(
            (s.xi[0] - want).abs() < 1e-6,
            "Γ = {} at {} s: {} vs {want}",
            gammas[i],
            s.time,
            s.xi[0]
        );
    }
}

#[test]
fn the_file_gives_the_verdicts_its_claims_section_states() {
    let r = run_file("coordination-response.toml");
    let claims = claims(&r);
    assert_eq!(claims.len(), 3);
    for c in &claims {
        assert!(c.holds && c.as_expected(), "{}: {:?}", c.id, c.numbers);
    }
}

/// Three overdamped instantiations, Γ_G listed as `gammas`, checking the "slower" claim.
fn overdamped(gammas: [f64; 3]) -> Run {
    let text = format!(
        "name = \"o\"\n[run]\ndt = 0.01\nduration = 30.0\n[topology]\nagents = 3\nedges = []\n\
         [virtual_structure]\ngoal_damping = {gammas:?}\nsync_stiffness = 0.0\nsync_damping = 0.0\n\
         [claims]\nheld = [\"fig-4.4-larger-gamma-slower\"]\n"
    );
    run(parse(&text, "o.toml"))
}

#[test]
fn the_slower_claim_fails_when_the_responses_are_attributed_to_the_wrong_gamma() {
    let honest = overdamped([2.0, 4.0, 10.0]);
    let reversed = overdamped([10.0, 4.0, 2.0]);
    // The claim of `s`'s labels on the samples of `from`.
    let evaluate = |s: &laws::Scenario, from: &Run| {
        let view = laws::RunView {
            scenario: s,
            ..view(from)
        };
        s.law.spec().report(&view).claims
    };
    assert!(evaluate(&honest.scenario, &honest)[0].holds);
    // The reversed run's samples read with the honest run's labels: Γ = 2 now names the
    // slowest response.
    let wrong = &evaluate(&honest.scenario, &reversed)[0];
    assert!(!wrong.holds, "{:?}", wrong.numbers);
}
