//! Tests of the analysis report.
use super::*;
use crate::asynchronous::tests::iterate;
use crate::delay::DelayedLaw;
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
    let predicted = json["prediction"]["equilibrium"].as_array().unwrap();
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
    assert_eq!(
        json["prediction"]["factor"],
        json["sampled"]["factor_per_tick"]
    );
    for key in ["model", "schedule", "delays", "ignored"] {
        assert!(!json["prediction"]["assumptions"][key].is_null(), "{key}");
        assert!(!json["assumptions"][key].is_null(), "{key}");
    }
    assert!(
        json["assumptions"]["model"]
            .as_str()
            .unwrap()
            .contains("not sampled")
    );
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
        text.contains("equilibrium νᵀξ(0), ν of C (Lemma 3.3.2), kept by the sampling: νᵀ(I + hγC) = νᵀ = [0.185714, 0.285714]"),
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
    let text = report.to_string();
    assert!(
        text.contains(&format!("disagreement factor {slem:.6} per 0.01 s"))
            && text.contains("the discrete law (3.1), every agent at once every 0.01 s"),
        "{text}"
    );
    assert!(!text.contains("not what the agents run"), "{text}");
}

#[test]
fn the_double_integrator_report_leads_with_its_own_law() {
    let ring = Digraph::ring(5, 1.0).unwrap();
    for (gamma, converges) in [(0.5, false), (2.0, true)] {
        let options = AnalysisOptions::new(Scheme::DoubleIntegrator { gamma }, 0.01);
        let report = TopologyReport::fixed(&ring, &options).unwrap();
        let json = serde_json::to_value(&report).unwrap();
        assert_eq!(json["kind"], "double_integrator");
        assert_eq!(json["gamma"], gamma);
        // No single-integrator analysis at all: no ν, no rate of γC.
        for key in ["nu", "convergence_rate", "sampled", "eigenvalues"] {
            assert!(json.get(key).is_none(), "{key}: {json}");
        }
        let section = &json["analysis"];
        // Directed ring of 5: γ* = cot(π/5)/√2.
        let threshold = section["continuous_threshold"].as_f64().unwrap();
        let exact = 1.0 / (std::f64::consts::PI / 5.0).tan() / 2f64.sqrt();
        assert!((threshold - exact).abs() < 1e-12);
        assert_eq!(section["continuous_converges"], converges);
        assert_eq!(section["sampled_converges"], converges);
        assert_eq!(json["prediction"]["converges"], converges);
        assert_eq!(section["step_secs"], 0.01);
        let range = section["sampled_range"].as_array().unwrap();
        assert!(range[0].as_f64().unwrap() > threshold);
        let factor = json["prediction"]["factor"].as_f64().unwrap();
        assert_eq!(factor < 1.0, converges, "{factor}");
        assert!(
            json["prediction"]["assumptions"]["model"]
                .as_str()
                .unwrap()
                .contains(&format!("double-integrator law at γ = {gamma}"))
        );
        let text = report.to_string();
        let lines: Vec<&str> = text.lines().collect();
        assert!(
            lines[1] == format!("scheme: double integrator, γ = {gamma}")
                && lines[3].starts_with("the agents run: the sampled double-integrator law"),
            "{text}"
        );
        assert!(
            lines[4].starts_with(if converges {
                "  converges: γ = 2 is inside the sampled range 0.988068 < γ < 99.995525"
            } else {
                "  does not converge: γ = 0.5 is outside the sampled range"
            }),
            "{text}"
        );
        assert!(
            text.contains("the continuous law: consensus iff γ > γ* = 0.973249"),
            "{text}"
        );
        assert!(
            !text.contains("continuous (3.3)") && !text.contains('ν'),
            "{text}"
        );
    }
    let consensus = AnalysisOptions::new(Scheme::Continuous { gamma: 1.0 }, 0.01);
    let report = GraphReport::new(&ring, &consensus).unwrap();
    assert!(!report.to_string().contains("double integrator"));
    assert_eq!(
        GraphReport::new(
            &ring,
            &AnalysisOptions::new(Scheme::DoubleIntegrator { gamma: 1.0 }, 0.01)
        ),
        Err(AnalysisError::NotAConsensusScheme)
    );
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
        delay: Some(LinkDelay {
            ticks: 4,
            law: DelayedLaw::NeighboursDelayed,
        }),
        ..plain.clone()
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
    assert_eq!(section["neighbours_delayed"]["run_by_agents"], true);
    assert_eq!(section["self_delayed"]["run_by_agents"], false);
    // The agents' law leads: the neighbour-delayed value, not νᵀξ(0).
    assert_eq!(json["prediction"]["equilibrium"][0].as_f64(), Some(moved));
    assert!(
        json["prediction"]["assumptions"]["delays"]
            .as_str()
            .unwrap()
            .contains("links skipped while k < d")
    );
    assert!(
        json["sampled"]["assumptions"]["ignored"][0]
            .as_str()
            .unwrap()
            .contains("link delay of 4 ticks")
    );
    // The six-vehicle graph is directed: τ* is the per-eigenvalue extension.
    assert!(
        section["self_delayed_continuous_margin_basis"]
            .as_str()
            .unwrap()
            .contains("per-eigenvalue extension")
    );
    let text = report.to_string();
    assert!(text.contains("delay of 4 ticks (0.04 s)"), "{text}");
    assert!(text.contains("self delayed: converges"), "{text}");
    assert!(text.contains("links skipped while k < d"), "{text}");
    assert!(
        text.contains("— the law the agents run") && !text.contains("νᵀξ(0)"),
        "{text}"
    );
    let discrete = AnalysisOptions {
        scheme: Scheme::Discrete { self_weight: 1.0 },
        ..asked.clone()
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
    let equilibrium = report.prediction.as_ref().unwrap().equilibrium.as_ref();
    assert!((equilibrium.unwrap()[0] - mean).abs() < 1e-9 * mean);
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
        "convergence_rate",
        "time_to_tolerance_secs",
        "sampled",
    ] {
        assert!(json[key].is_null(), "{key} = {}", json[key]);
    }
    assert_eq!(json["prediction"]["converges"], false);
    assert!(json["prediction"]["equilibrium"].is_null());
    assert!(report.to_string().contains("spanning tree: no"));
    let bad = AnalysisOptions {
        scheme: Scheme::Continuous { gamma: -1.0 },
        ..options.clone()
    };
    assert_eq!(
        GraphReport::new(&g, &bad),
        Err(AnalysisError::BadGain { gamma: -1.0 })
    );
    let bad = AnalysisOptions {
        initial: Some(&initial[..2]),
        ..options.clone()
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
    let ignored = ["dropout 0.1 on every link".to_string()];
    let report =
        SwitchingReport::new(&graphs, Some(&schedule), 0.1, Some(&initial), &ignored).unwrap();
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
    assert!(
        json["windows"]["frequently_enough_is"]
            .as_str()
            .unwrap()
            .contains("heuristic")
    );
    assert_eq!(
        json["assumptions"]["ignored"],
        serde_json::json!(["dropout 0.1 on every link"])
    );
    let text = report.to_string();
    assert!(
        text.contains("spanning tree frequently enough (heuristic:"),
        "{text}"
    );
    assert!(
        text.contains("graph 1: no spanning tree") && text.contains("leader: agent 1"),
        "{text}"
    );
}

/// The ring of `scenarios/consensus-ring-wall.toml`: periods 0.4/0.5/0.6 s, staggered offsets.
fn wall_ring() -> (Digraph, UpdateSchedule, Vec<Vec<f64>>) {
    let rows = [
        vec![0.0, 0.8, 0.0, 0.0, 0.0, 0.6],
        vec![0.8, 0.0, 0.6, 0.0, 0.0, 0.0],
        vec![0.0, 0.6, 0.0, 0.6, 0.0, 0.0],
        vec![0.0, 0.0, 0.6, 0.0, 0.8, 0.0],
        vec![0.0, 0.0, 0.0, 0.8, 0.0, 0.6],
        vec![0.6, 0.0, 0.0, 0.0, 0.6, 0.0],
    ];
    let schedule =
        UpdateSchedule::new(vec![40, 50, 60, 40, 50, 60], vec![50, 65, 70, 55, 60, 75]).unwrap();
    let initial = (0..6).map(|i| vec![f64::from(i)]).collect();
    (Digraph::from_adjacency(&rows).unwrap(), schedule, initial)
}

#[test]
fn an_asynchronous_schedule_gets_its_own_prediction_never_the_synchronous_one() {
    let (graph, schedule, initial) = wall_ring();
    let ignored = ["the wall clock's timing".to_string()];
    let options = AnalysisOptions {
        initial: Some(&initial),
        tolerance: Some(1e-4),
        updates: Some(schedule.clone()),
        ignored: ignored.to_vec(),
        ..AnalysisOptions::new(Scheme::Continuous { gamma: 1.0 }, 0.01)
    };
    let report = GraphReport::new(&graph, &options).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    let limit = json["prediction"]["equilibrium"][0].as_f64().unwrap();
    let flat: Vec<f64> = initial.iter().map(|r| r[0]).collect();
    let run = iterate(
        &graph,
        Scheme::Continuous { gamma: 1.0 },
        0.01,
        &schedule,
        &flat,
        20_000,
    );
    assert!(
        run.iter().all(|x| (x - limit).abs() < 1e-9),
        "{run:?} vs {limit}"
    );
    assert!((limit - 2.5).abs() > 0.1, "not νᵀξ(0) = 2.5: {limit}");
    assert!(json["sampled"].is_null(), "no synchronous sampled law");
    assert_eq!(json["asynchronous"]["hyperperiod_secs"].as_f64(), Some(6.0));
    let rate = json["prediction"]["rate_per_sec"].as_f64().unwrap();
    assert!(rate > 0.8 && rate < 0.95, "{rate}");
    assert_eq!(
        json["prediction"]["assumptions"]["ignored"],
        serde_json::json!(["the wall clock's timing"])
    );
    let text = report.to_string();
    assert!(
        text.contains(&format!("= [{limit:.6}]")) && text.contains("hyperperiod 6 s"),
        "{text}"
    );
    assert!(
        !text.contains("νᵀξ(0)") && !text.contains("h = 0.4") && !text.contains("2.500000"),
        "{text}"
    );
}

#[test]
fn the_common_input_is_predicted_with_how_the_sampling_integrates_it() {
    let initial = examples::six_vehicles_initial();
    let input = InputIntegral {
        sampled: vec![1.0, 2.0],
        exact: vec![0.999, 2.0005],
        end_secs: 40.0,
    };
    let options = AnalysisOptions {
        initial: Some(&initial),
        input: Some(input),
        ..AnalysisOptions::new(Scheme::Continuous { gamma: 5.0 }, 0.01)
    };
    let report = GraphReport::new(&examples::six_vehicles(), &options).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    let p = &json["prediction"];
    let value = p["equilibrium"][0].as_f64().unwrap();
    assert!((value - (1.3 / 7.0 + 1.0)).abs() < 1e-14, "{value}");
    assert_eq!(p["equilibrium_at_secs"], 40.0);
    let difference = json["input"]["difference"][0].as_f64().unwrap();
    assert!((difference - 1e-3).abs() < 1e-12);
    assert!(
        p["assumptions"]["model"]
            .as_str()
            .unwrap()
            .contains("first order in h")
    );
    let text = report.to_string();
    for part in [
        "every agent at t = 40 s: ζ(0) + h Σ_k u(t_k)",
        "Thm 3.3.3",
        "forward Euler",
        "the exact ∫u = [0.999000, 2.000500], difference [1.000e-3, -5.000e-4]",
    ] {
        assert!(text.contains(part), "{part:?} in {text}");
    }
}

#[test]
fn a_diverging_law_predicts_no_equilibrium() {
    // The self-delayed law on the bidirectional ring of 6 at hγ = 0.05 with d = 8 > 7 ticks.
    let ring = Digraph::bidirectional_ring(6, 1.0).unwrap();
    let initial: Vec<Vec<f64>> = [0.1, 0.9, 0.4, 0.7, 0.2, 0.6].map(|x| vec![x]).to_vec();
    let options = AnalysisOptions {
        initial: Some(&initial),
        tolerance: Some(1e-9),
        delay: Some(LinkDelay {
            ticks: 8,
            law: DelayedLaw::SelfDelayed,
        }),
        ..AnalysisOptions::new(Scheme::Continuous { gamma: 5.0 }, 0.01)
    };
    let report = GraphReport::new(&ring, &options).unwrap();
    let json = serde_json::to_value(&report).unwrap();
    let p = &json["prediction"];
    assert_eq!(p["converges"], false);
    assert!(p["equilibrium"].is_null() && p["time_to_tolerance_secs"].is_null());
    assert!(p["rate_per_sec"].as_f64().unwrap() < 0.0);
    assert!(json["delay"]["self_delayed"]["predicted"].is_null());
    let text = report.to_string();
    let self_line = text
        .lines()
        .find(|l| l.starts_with("  self delayed:"))
        .unwrap();
    assert!(
        self_line.contains("does not converge") && !self_line.contains("equilibrium"),
        "{self_line}"
    );
    assert!(
        !text.contains("νᵀξ(0)") && !text.contains("0.483333]\n  rate"),
        "{text}"
    );
    assert!(text.contains("  does not converge"), "{text}");
    // The ring is undirected: τ* is π/(2γλ_max).
    assert!(
        text.contains("π/(2γλ_max(L)), the undirected result"),
        "{text}"
    );
}

#[test]
fn a_schedule_too_long_to_analyse_gets_no_prediction_and_the_reason() {
    let ring = Digraph::ring(3, 1.0).unwrap();
    let initial = vec![vec![0.0], vec![1.0], vec![2.0]];
    let options = AnalysisOptions {
        initial: Some(&initial),
        updates: Some(UpdateSchedule::new(vec![997, 991, 983], vec![0, 0, 0]).unwrap()),
        ..AnalysisOptions::new(Scheme::Continuous { gamma: 1.0 }, 1e-4)
    };
    let report = GraphReport::new(&ring, &options).unwrap();
    assert!(report.prediction.is_none() && report.sampled.is_none());
    let why = report.no_prediction.as_deref().unwrap();
    assert!(why.contains("hyperperiod"), "{why}");
    assert!(
        report
            .to_string()
            .contains("  no prediction: the asynchronous prediction needs")
    );
}
