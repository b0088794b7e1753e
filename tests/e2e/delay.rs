//! Link delays in launched runs: the delayed scenarios run as agent processes exactly as the
//! reference runs them (`telemetry.csv` and `events.jsonl` byte for byte), reach the equilibrium
//! `flotilla topology` predicts from the augmented sampled system within 1e-9, decay at the
//! predicted rate within 1 %, and the self-delayed law converges just below its delay margin
//! and not just above (exit 1).

use serde_json::Value;

use crate::support::*;

fn number(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("a number, got {v}"))
}

/// The launched run's measurements against the delayed law's prediction.
fn assert_as_predicted(summary: &Value, file: &str) {
    let c = &summary["consensus"];
    let d = &c["delay"];
    assert_eq!(d["predicted_converges"], true, "{file}: {d}");
    let predicted: Vec<f64> = d["predicted"]
        .as_array()
        .expect("a predicted equilibrium")
        .iter()
        .map(number)
        .collect();
    for row in finals(summary) {
        for (x, p) in row.iter().zip(&predicted) {
            assert!((x - p).abs() <= 1e-9, "{file}: final {x} vs predicted {p}");
        }
    }
    let (measured, rate) = (number(&c["measured_rate"]), number(&d["predicted_rate"]));
    assert!(
        ((measured - rate) / rate).abs() < 0.01,
        "{file}: measured rate {measured} vs predicted {rate}"
    );
    // The delay moves the equilibrium on the directed graph and slows convergence.
    let undelayed = number(&d["undelayed_rate"]);
    assert!(
        rate < 0.5 * undelayed,
        "{file}: {rate} vs {undelayed} without delay"
    );
}

#[test]
fn delayed_scenarios_launch_as_they_simulate_and_as_predicted() {
    for (file, code) in [
        ("consensus-six-delay.toml", 0),
        ("consensus-ring-self-delay-below.toml", 0),
        ("consensus-ring-self-delay-above.toml", 1),
    ] {
        let scenario = repo(&format!("scenarios/{file}"));
        let launched = fresh_dir(&format!("{file}-launch"));
        let simulated = fresh_dir(&format!("{file}-simulate"));
        launch(&scenario, &launched, code);
        simulate(&scenario, &simulated, code);
        assert_same_run_files(&launched, &simulated);
        let s = summary(&launched);
        if file == "consensus-six-delay.toml" {
            // The six-agent graph is directed: the delayed equilibrium is not ν^T ξ(0).
            let d = &s["consensus"]["delay"];
            let moved = (number(&d["predicted"][0]) - number(&d["undelayed"][0])).abs();
            assert!(moved > 1e-3, "{d}");
        }
        if code == 0 {
            assert_as_predicted(&s, file);
        } else {
            let d = &s["consensus"]["delay"];
            assert_eq!(d["predicted_converges"], false, "{file}: {d}");
            assert!(number(&d["predicted_rate"]) < 0.0);
            let measured = number(&s["consensus"]["measured_rate"]);
            let rate = number(&d["predicted_rate"]);
            assert!(
                ((measured - rate) / rate).abs() < 0.01,
                "{measured} vs {rate}"
            );
        }
    }
}

#[test]
fn topology_prints_the_delayed_prediction_and_the_margins() {
    let below = repo("scenarios/consensus-ring-self-delay-below.toml");
    let out = run(&["topology", below.to_str().expect("utf-8")]);
    assert_eq!(out.code(), 0, "{}", out.stderr);
    for part in [
        "link delay of 7 ticks (0.07 s), hγ = 0.05:",
        "self delayed: converges, factor 0.995802 per tick, rate 0.420704 /s; equilibrium [0.483333]",
        "converges iff hγ < 0.052264 at this delay; at this hγ up to 7 ticks; continuous law τ* = 0.078540 s",
        "the agents run: the sampled law (3.3) with every link 7 ticks late, own value delayed as much (self-delayed)",
    ] {
        assert!(
            out.stdout.contains(part),
            "missing {part:?} in\n{}",
            out.stdout
        );
    }
    let six = repo("scenarios/consensus-six-delay.toml");
    let json = run(&["topology", six.to_str().expect("utf-8"), "--json"]);
    let report: Value = serde_json::from_str(&json.stdout).expect("JSON");
    let delayed = &report["delay"]["neighbours_delayed"];
    assert_eq!(report["delay"]["delay_ticks"], 20);
    assert!(
        (number(&delayed["predicted"][0]) - 0.194737).abs() < 1e-6,
        "{delayed}"
    );
    assert!(
        (number(&delayed["rate_per_sec"]) - 0.645975).abs() < 1e-6,
        "{delayed}"
    );
}
