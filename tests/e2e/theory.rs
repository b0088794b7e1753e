//! What `flotilla topology` prints is the prediction for the law the scenario runs: the wall
//! ring's asynchronous schedule gets the limit of its hyperperiod map, which the stepped
//! reference reaches; dynamic consensus predicts with its input; the double-integrator report
//! leads with its own law; a diverging law gets no equilibrium; and `summary.json` predicts
//! what `topology` prints.

use serde_json::Value;

use crate::support::*;

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number, got {v}"))
}

/// `flotilla topology SCENARIO --json`, parsed.
fn topology_json(file: &str) -> Value {
    let scenario = repo(&format!("scenarios/{file}"));
    let out = run(&["topology", scenario.to_str().expect("utf-8"), "--json"]);
    assert_eq!(out.code(), 0, "{}", out.stderr);
    serde_json::from_str(&out.stdout).expect("JSON")
}

/// `flotilla topology SCENARIO` as text.
fn topology_text(file: &str) -> String {
    let scenario = repo(&format!("scenarios/{file}"));
    let out = run(&["topology", scenario.to_str().expect("utf-8")]);
    assert_eq!(out.code(), 0, "{}", out.stderr);
    out.stdout
}

#[test]
fn the_wall_ring_is_predicted_by_its_asynchronous_schedule_and_simulate_reaches_it() {
    let file = "consensus-ring-wall.toml";
    let report = topology_json(file);
    let prediction = &report["prediction"];
    assert_eq!(prediction["converges"], true, "{prediction}");
    let limit = number(&prediction["equilibrium"][0]);
    let schedule = prediction["assumptions"]["schedule"]
        .as_str()
        .expect("text");
    assert!(schedule.contains("asynchronous"), "{schedule}");
    assert!(
        report["sampled"].is_null(),
        "no synchronous sampled law: {report}"
    );
    let simulated = fresh_dir("theory-ring-wall-simulate");
    simulate(&repo(&format!("scenarios/{file}")), &simulated, 0);
    let s = summary(&simulated);
    for row in finals(&s) {
        assert!(
            (row[0] - limit).abs() < 1e-5,
            "simulate ends at {} but topology predicts {limit}",
            row[0]
        );
    }
    // The summary predicts what topology prints, with the rate of the same map.
    let c = &s["consensus"];
    assert_eq!(number(&c["predicted"][0]), limit);
    assert!(
        c["prediction_basis"]
            .as_str()
            .unwrap()
            .contains("hyperperiod")
    );
    assert_eq!(
        number(&c["predicted_sampled_rate"]),
        number(&prediction["rate_per_sec"])
    );
    let text = topology_text(file);
    assert!(
        text.contains(&format!("= [{limit:.6}]")) && !text.contains("h = 0.4 s"),
        "{text}"
    );
}

#[test]
fn dynamic_consensus_predicts_with_its_input() {
    let report = topology_json("dynamic-consensus-gamma5.toml");
    let input = &report["input"];
    let difference = number(&input["difference"][0]);
    // Forward Euler sums h u(t_k): first order in h, here 7.5e-4 off ∫u.
    assert!(
        difference.abs() > 1e-4 && difference.abs() < 1e-3,
        "{input}"
    );
    let predicted = &report["prediction"]["equilibrium"];
    let zeta_0 = number(&input["zeta_0"][0]);
    let sampled = number(&input["sampled_integral"][0]);
    assert!((number(&predicted[0]) - (zeta_0 + sampled)).abs() < 1e-12);
    let simulated = fresh_dir("theory-dynamic-simulate");
    simulate(
        &repo("scenarios/dynamic-consensus-gamma5.toml"),
        &simulated,
        0,
    );
    for row in finals(&summary(&simulated)) {
        for (x, p) in row.iter().zip(predicted.as_array().expect("a vector")) {
            assert!((x - number(p)).abs() < 1e-9, "final {x} vs predicted {p}");
        }
    }
    let text = topology_text("dynamic-consensus-gamma5.toml");
    assert!(
        text.contains("Thm 3.3.3") && text.contains("forward Euler") && text.contains("exact ∫u"),
        "{text}"
    );
}

#[test]
fn the_double_integrator_report_leads_with_its_own_law() {
    for (file, converges) in [
        ("double-integrator-above.toml", true),
        ("double-integrator-below.toml", false),
    ] {
        let report = topology_json(file);
        assert_eq!(report["kind"], "double_integrator", "{report}");
        assert_eq!(report["prediction"]["converges"], converges);
        assert!(report.get("nu").is_none() && report.get("convergence_rate").is_none());
        let text = topology_text(file);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "law: double-integrator consensus", "{text}");
        assert!(
            lines[4].starts_with("the agents run: the sampled double-integrator law"),
            "{text}"
        );
        assert!(
            !text.contains("γ = 1\n") && !text.contains("(3.3)"),
            "{text}"
        );
    }
}

#[test]
fn a_diverging_law_prints_no_equilibrium() {
    let file = "consensus-ring-self-delay-above.toml";
    let report = topology_json(file);
    let prediction = &report["prediction"];
    assert_eq!(prediction["converges"], false, "{prediction}");
    assert!(prediction["equilibrium"].is_null(), "{prediction}");
    assert!(report["delay"]["self_delayed"]["predicted"].is_null());
    let text = topology_text(file);
    let law_lines: Vec<&str> = text
        .lines()
        .filter(|l| l.contains("self delayed") || l.starts_with("  does not converge"))
        .collect();
    assert!(law_lines.len() >= 2, "{text}");
    assert!(
        law_lines.iter().all(|l| !l.contains("equilibrium")),
        "{law_lines:?}"
    );
    assert!(!text.contains("νᵀξ(0)"), "{text}");
}
