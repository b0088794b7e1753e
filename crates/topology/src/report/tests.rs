//! Tests of the analysis report.
use super::*;
use crate::examples;
use crate::graph::Edge;
use crate::schedule::Switching;

fn six_vehicle_report(scheme: Scheme) -> GraphReport {
    let initial = examples::six_vehicles_initial();
    let options = AnalysisOptions {
        initial: Some(&initial),
        tolerance: Some(1e-3),
        ..AnalysisOptions::new(scheme, 0.01)
    };
    GraphReport::new(&examples::six_vehicles(), &options).unwrap()
}

#[test]
fn the_fixed_report_serializes_the_promised_keys() {
    let report = six_vehicle_report(Scheme::Continuous { gamma: 5.0 });
    let json = serde_json::to_value(TopologyReport::Fixed(report.clone())).unwrap();
    assert_eq!(json["kind"], "fixed");
    assert_eq!(json["scheme"], "continuous");
    assert_eq!(json["gamma"], 5.0);
    assert_eq!(json["has_spanning_tree"], true);
    assert_eq!(json["roots"], serde_json::json!([1, 2]));
    let predicted = json["predicted"].as_array().unwrap();
    assert!((predicted[0].as_f64().unwrap() - 1.3 / 7.0).abs() < 1e-15);
    assert!((predicted[1].as_f64().unwrap() - 2.0 / 7.0).abs() < 1e-15);
    assert_eq!(json["nu"].as_array().unwrap().len(), 6);
    let rate = json["convergence_rate"].as_f64().unwrap();
    assert!(
        (rate
            - 5.0
                * six_vehicle_report(Scheme::Continuous { gamma: 1.0 })
                    .convergence_rate
                    .unwrap())
        .abs()
            < 1e-12
    );
    assert!(json["sampled"]["factor_per_tick"].as_f64().unwrap() < 1.0);
    // Time to 1e-3 from the initial disagreement 1.0 at the continuous rate.
    let d0 = report.initial_disagreement.unwrap();
    assert!((d0 - 1.0).abs() < 1e-12);
    let t = report.time_to_tolerance_secs.unwrap();
    assert!((t - (d0 / 1e-3).ln() / rate).abs() < 1e-9);
    let text = report.to_string();
    assert!(
        text.contains("roots (agents reaching all others): 1, 2"),
        "{text}"
    );
    assert!(
        text.contains("predicted equilibrium νᵀξ(0) = [0.185714, 0.285714]"),
        "{text}"
    );
}

#[test]
fn the_discrete_report_uses_nu_of_d() {
    let report = six_vehicle_report(Scheme::Discrete { self_weight: 1.0 });
    let nu_d = discrete_nu(&examples::six_vehicles(), &[1.0; 6])
        .unwrap()
        .unwrap();
    assert_eq!(report.nu.as_deref(), Some(nu_d.as_slice()));
    let slem = report.slem.unwrap();
    assert!((report.convergence_rate.unwrap() - (-slem.ln() / 0.01)).abs() < 1e-9);
    assert_eq!(report.sampled, None);
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(
        (json["scheme"].as_str(), json["self_weight"].as_f64()),
        (Some("discrete"), Some(1.0))
    );
    assert!(report.to_string().contains("SLEM of D"));
}

#[test]
fn the_double_integrator_section_is_there_only_when_asked_for() {
    let ring = Digraph::ring(5, 1.0).unwrap();
    let plain = AnalysisOptions::new(Scheme::Continuous { gamma: 1.0 }, 0.01);
    let report = GraphReport::new(&ring, &plain).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    assert!(json.get("double_integrator").is_none(), "{json}");
    assert!(!report.to_string().contains("double integrator"));
    for (gamma, converges) in [(0.5, false), (2.0, true)] {
        let asked = AnalysisOptions {
            double_integrator: Some(DoubleIntegratorOptions { gamma: Some(gamma) }),
            ..plain
        };
        let report = GraphReport::new(&ring, &asked).unwrap();
        let json = serde_json::to_value(&report).unwrap();
        let section = &json["double_integrator"];
        // Directed ring of 5: γ* = cot(π/5)/√2.
        let threshold = section["continuous_threshold"].as_f64().unwrap();
        let exact = 1.0 / (std::f64::consts::PI / 5.0).tan() / 2f64.sqrt();
        assert!((threshold - exact).abs() < 1e-12);
        assert_eq!(section["continuous_converges"], converges);
        assert_eq!(section["sampled_converges"], converges);
        assert_eq!(section["step_secs"], 0.01);
        let range = section["sampled_range"].as_array().unwrap();
        assert!(range[0].as_f64().unwrap() > threshold);
        let factor = section["sampled_factor_per_tick"].as_f64().unwrap();
        assert_eq!(factor < 1.0, converges, "{factor}");
        let text = report.to_string();
        assert!(
            text.contains("double integrator: consensus iff γ > 0.973249"),
            "{text}"
        );
        assert!(
            text.contains(if converges {
                "reaches consensus"
            } else {
                "diverges"
            }),
            "{text}"
        );
    }
}

#[test]
fn the_delay_section_reports_both_laws_and_the_margins() {
    let g = examples::six_vehicles();
    let initial = examples::six_vehicles_initial();
    let plain = AnalysisOptions {
        initial: Some(&initial),
        ..AnalysisOptions::new(Scheme::Continuous { gamma: 5.0 }, 0.01)
    };
    let report = GraphReport::new(&g, &plain).unwrap();
    assert!(
        serde_json::to_value(&report)
            .unwrap()
            .get("delay")
            .is_none()
    );
    let asked = AnalysisOptions {
        delay_ticks: Some(4),
        ..plain
    };
    let report = GraphReport::new(&g, &asked).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    let section = &json["delay"];
    assert_eq!(section["delay_ticks"], 4);
    assert!((section["gain_per_tick"].as_f64().unwrap() - 0.05).abs() < 1e-15);
    // Self delay: still νᵀξ(0); neighbour delay: moved.
    let own = section["self_delayed"]["predicted"][0].as_f64().unwrap();
    assert!((own - 1.3 / 7.0).abs() < 1e-14);
    let moved = section["neighbours_delayed"]["predicted"][0]
        .as_f64()
        .unwrap();
    assert!((moved - 1.3 / 7.0).abs() > 1e-3);
    assert_eq!(section["self_delayed"]["converges"], true);
    let margin = section["self_delayed_gain_margin"].as_f64().unwrap();
    assert!(margin > 0.05);
    let largest = section["self_delayed_largest_delay_ticks"]
        .as_u64()
        .unwrap();
    assert!(largest >= 4);
    let text = report.to_string();
    assert!(text.contains("delay of 4 ticks (0.04 s)"), "{text}");
    assert!(text.contains("self delayed: converges"), "{text}");
    let discrete = AnalysisOptions {
        scheme: Scheme::Discrete { self_weight: 1.0 },
        ..asked
    };
    assert_eq!(
        GraphReport::new(&g, &discrete),
        Err(AnalysisError::DelayNeedsContinuousScheme)
    );
}

#[test]
fn a_large_ring_is_analysed_sparsely_and_exactly() {
    let n = 2000;
    let ring = Digraph::ring(n, 1.0).unwrap();
    let initial: Vec<Vec<f64>> = (0..n).map(|i| vec![i as f64]).collect();
    let options = AnalysisOptions {
        initial: Some(&initial),
        tolerance: Some(1e-3),
        ..AnalysisOptions::new(Scheme::Continuous { gamma: 2.0 }, 0.01)
    };
    let report = GraphReport::new(&ring, &options).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["spectrum_method"], "sparse");
    assert_eq!(json["eigenvalues_complete"], false);
    assert_eq!(json["convergence_rate_certainty"], "exact");
    assert_eq!(json["sampled"]["factor_certainty"], "exact");
    let theta = 2.0 * std::f64::consts::PI / n as f64;
    let rate = report.convergence_rate.unwrap();
    assert!((rate - 2.0 * (1.0 - theta.cos())).abs() < 1e-8 * rate);
    // ν uniform: the mean of 0…n−1.
    let mean = (n - 1) as f64 / 2.0;
    assert!((report.predicted.as_ref().unwrap()[0] - mean).abs() < 1e-9 * mean);
    let text = report.to_string();
    assert!(text.contains("spectrum: sparse"), "{text}");
    assert!(!text.contains('≥'), "{text}");
    let discrete = GraphReport::new(
        &ring,
        &AnalysisOptions::new(Scheme::Discrete { self_weight: 1.0 }, 0.01),
    )
    .unwrap();
    assert_eq!(discrete.spectrum_method, SpectrumMethod::Sparse);
    assert!((discrete.slem.unwrap() - (theta / 2.0).cos()).abs() < 1e-12);
}

#[test]
fn without_a_spanning_tree_the_report_predicts_nothing() {
    let g = Digraph::new(
        3,
        [Edge {
            from: 0,
            to: 1,
            weight: 1.0,
        }],
    )
    .unwrap();
    let initial = vec![vec![0.0], vec![1.0], vec![2.0]];
    let options = AnalysisOptions {
        initial: Some(&initial),
        tolerance: Some(1e-3),
        ..AnalysisOptions::new(Scheme::Continuous { gamma: 1.0 }, 0.01)
    };
    let report = GraphReport::new(&g, &options).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    assert_eq!(json["has_spanning_tree"], false);
    assert_eq!(json["roots"], serde_json::json!([]));
    for key in [
        "nu",
        "predicted",
        "convergence_rate",
        "time_to_tolerance_secs",
    ] {
        assert!(json[key].is_null(), "{key} = {}", json[key]);
    }
    assert!(report.to_string().contains("spanning tree: no"));
    let bad = AnalysisOptions {
        scheme: Scheme::Continuous { gamma: -1.0 },
        ..options
    };
    assert_eq!(
        GraphReport::new(&g, &bad),
        Err(AnalysisError::BadGain { gamma: -1.0 })
    );
    let bad = AnalysisOptions {
        initial: Some(&initial[..2]),
        ..options
    };
    assert!(GraphReport::new(&g, &bad).is_err());
}

#[test]
fn the_switching_report_has_per_graph_and_union_verdicts() {
    let edge = |from, to| Edge {
        from,
        to,
        weight: 1.0,
    };
    let graphs = vec![
        Digraph::new(4, [edge(0, 1)]).unwrap(),
        Digraph::new(4, [edge(1, 2), edge(1, 3)]).unwrap(),
    ];
    let schedule = Schedule::realise(
        &Switching::Random {
            dwell: vec![0.5, 1.0],
        },
        2,
        0.1,
        200,
        9,
    );
    let initial: Vec<Vec<f64>> = (1..=4).map(|i| vec![i as f64, -(i as f64)]).collect();
    let report = SwitchingReport::new(&graphs, Some(&schedule), 0.1, Some(&initial)).unwrap();
    let json = serde_json::to_value(TopologyReport::Switching(report.clone())).unwrap();
    assert_eq!(json["kind"], "switching");
    assert_eq!(json["graphs"][0]["has_spanning_tree"], false);
    assert_eq!(json["graphs"][1]["roots"], serde_json::json!([]));
    assert_eq!(json["has_spanning_tree"], true);
    assert_eq!(json["roots"], serde_json::json!([1]));
    assert_eq!(json["leader"], 1);
    assert_eq!(json["nu"], serde_json::json!([1.0, 0.0, 0.0, 0.0]));
    assert_eq!(json["predicted"], serde_json::json!([1.0, -1.0]));
    assert!(json["convergence_rate"].is_null());
    let check = WindowCheck::of(&graphs, &schedule, 0.1).unwrap();
    assert_eq!(json["windows"]["window_count"], check.windows);
    assert!(check.windows > 0);
    let text = report.to_string();
    assert!(
        text.contains("graph 1: no spanning tree") && text.contains("leader: agent 1"),
        "{text}"
    );
}
