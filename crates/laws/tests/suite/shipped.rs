//! Every scenario shipped under `scenarios/` loads, round-trips and reproduces what its header
//! says (the walk covers files added later too); the chapter-3 files are checked against the
//! dissertation's data.

use std::fs;

use laws::consensus::{Consensus, Scheme};
use laws::{AnyLaw, Scenario};
use topology::{Digraph, Edge, Switching};

use crate::shipped as load;

/// The `[consensus]` of `s`.
fn consensus(s: &Scenario) -> &Consensus {
    match &s.law {
        AnyLaw::Consensus(c) => &c.consensus,
        other => panic!("{}: not a [consensus] scenario: {other:?}", s.name),
    }
}

#[test]
fn every_shipped_scenario_loads_round_trips_and_explains_itself() {
    let files = crate::shipped_files();
    assert!(files.len() >= 9, "only {} shipped scenarios", files.len());
    let schema_file = crate::schema_path()
        .canonicalize()
        .expect("docs/scenario.schema.json");
    for path in files {
        let file = path.file_name().unwrap().to_string_lossy().to_string();
        let text = fs::read_to_string(&path).unwrap();
        let mut lines = text.lines();
        let schema_line = lines.next().unwrap_or_default();
        let schema = schema_line.strip_prefix("#:schema ").unwrap_or_else(|| {
            panic!(
                "{file}: must start with `#:schema <path to docs/scenario.schema.json>`, the line editors read, not {schema_line:?}"
            )
        });
        assert_eq!(
            path.parent().unwrap().join(schema).canonicalize().ok(),
            Some(schema_file.clone()),
            "{file}: `#:schema {schema}` must name docs/scenario.schema.json relative to the file"
        );
        assert!(
            lines.next().is_some_and(|l| l.starts_with("# ")),
            "{file}: the schema line must be followed by a header comment saying what it reproduces"
        );
        let s = Scenario::from_toml_str(&text, &file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(
            format!("{}.toml", s.name),
            file,
            "the scenario name should match its file name"
        );
        let resolved = s.to_resolved_toml();
        let again = Scenario::from_toml_str(&resolved, "resolved.toml")
            .unwrap_or_else(|e| panic!("{file}: {e}\n{resolved}"));
        assert_eq!(again, s, "{file}: the resolved TOML changes the scenario");
    }
}

/// The off-diagonal entries of C in Sec. 3.3.1 (row = receiver).
const SIX: [[f64; 6]; 6] = [
    [0.0, 1.5, 0.0, 0.0, 0.0, 0.0],
    [2.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.9, 0.0, 0.0, 0.0, 1.9, 0.0],
    [0.0, 1.2, 0.0, 0.0, 0.0, 1.3],
    [0.0, 0.0, 1.4, 1.8, 0.0, 0.0],
    [0.0, 0.0, 0.0, 0.0, 0.7, 0.0],
];

fn six_graph(without_2_to_1: bool) -> Digraph {
    let mut rows: Vec<Vec<f64>> = SIX.iter().map(|r| r.to_vec()).collect();
    if without_2_to_1 {
        rows[0][1] = 0.0;
    }
    Digraph::from_adjacency(&rows).unwrap()
}

fn assert_six_initial(s: &Scenario) {
    let c = consensus(s);
    for (k, row) in c.initial().iter().enumerate() {
        let i = (k + 1) as f64;
        assert!((row[0] - (0.2 * i - 0.1)).abs() < 1e-12, "tau_{}(0)", k + 1);
        assert!((row[1] - 0.2 * i).abs() < 1e-12, "s_{}(0)", k + 1);
    }
}

#[test]
fn the_six_agent_examples_use_the_data_of_section_3_3_1() {
    for (file, gamma, leader, input) in [
        ("consensus-six.toml", 1.0, false, false),
        ("consensus-six-gamma5.toml", 5.0, false, false),
        ("consensus-six-leader.toml", 1.0, true, false),
        ("dynamic-consensus.toml", 1.0, false, true),
        ("dynamic-consensus-gamma5.toml", 5.0, false, true),
    ] {
        let s = load(file);
        let c = consensus(&s);
        assert_eq!(s.topology.graphs(), [six_graph(leader)], "{file}");
        assert!(!s.topology.is_switching(), "{file}");
        assert!(
            s.topology.graphs()[0].has_spanning_tree(),
            "{file}: Fig. 3.5 has a spanning tree"
        );
        assert_eq!(
            (c.scheme(), c.gamma()),
            (Scheme::Continuous, gamma),
            "{file}"
        );
        assert_six_initial(&s);
        assert_eq!(c.has_input(), input, "{file}");
        assert!(s.expect.consensus_within().is_some(), "{file}");
        if leader {
            // Fig. 3.7: A1 hears no one and is the only root.
            assert!(s.topology.graphs()[0].in_neighbours(0).is_empty());
            assert_eq!(s.topology.graphs()[0].roots(), vec![0]);
        } else {
            // Only A1 and A2 reach everyone (Sec. 3.3.1).
            assert_eq!(s.topology.graphs()[0].roots(), vec![0, 1]);
        }
        if input {
            let u = c.input.as_ref().unwrap();
            for t in [0.0, 0.4, 1.9, 3.3, 27.0] {
                assert!((u[0].eval(t) - t.sin().abs() / 5.0).abs() < 1e-15);
                assert!((u[1].eval(t) - t.cos().abs() / 4.0).abs() < 1e-15);
            }
        } else {
            assert!(
                s.expect.equilibrium_within().is_some(),
                "{file}: the fixed-graph examples check νᵀξ(0)"
            );
        }
    }
}

#[test]
fn the_switching_set_has_no_spanning_tree_per_graph_but_its_union_does() {
    for file in ["switching-five.toml", "switching-five-discrete.toml"] {
        let s = load(file);
        let t = &s.topology;
        assert_eq!((t.agents(), t.graphs().len()), (5, 5), "{file}");
        for (k, g) in t.graphs().iter().enumerate() {
            assert!(
                !g.has_spanning_tree(),
                "{file}: G_{} has a spanning tree",
                k + 1
            );
        }
        assert!(
            t.union().has_spanning_tree(),
            "{file}: the union of G_s must have a spanning tree"
        );
        // Fig. 3.10: the union is not strongly connected (so [35]'s condition fails).
        assert_ne!(
            t.union().roots().len(),
            5,
            "{file}: the union should not be strongly connected"
        );
        // G_1 holds the only link into agent 1, and it is 3 → 1.
        let into_1: Vec<(usize, Edge)> = t
            .graphs()
            .iter()
            .enumerate()
            .flat_map(|(k, g)| g.in_neighbours(0).iter().map(move |e| (k, *e)))
            .collect();
        assert_eq!(into_1.len(), 1, "{file}: links into agent 1: {into_1:?}");
        assert_eq!(
            (into_1[0].0, into_1[0].1.from),
            (0, 2),
            "{file}: expected 3 → 1 in G_1"
        );
        assert_eq!(t.leader(), None, "{file}: with G_1 there is no leader");
        let c = consensus(&s);
        assert_eq!(c.components(), 1, "{file}: scalar information states");
        for (k, row) in c.initial().iter().enumerate() {
            assert!(
                (row[0] - 0.2 * (k + 1) as f64).abs() < 1e-12,
                "{file}: xi_{}(0) = 0.2 i",
                k + 1
            );
        }
    }
}

#[test]
fn the_leader_sets_are_the_switching_set_without_g1() {
    for (file, base) in [
        ("switching-five-leader.toml", "switching-five.toml"),
        (
            "switching-five-leader-discrete.toml",
            "switching-five-discrete.toml",
        ),
    ] {
        let s = load(file);
        let full = load(base);
        assert_eq!(
            s.topology.graphs(),
            &full.topology.graphs()[1..],
            "{file}: G'_s = G_s without G_1"
        );
        assert!(s.topology.union().has_spanning_tree(), "{file}");
        assert_eq!(s.topology.leader(), Some(0), "{file}: agent 1 leads");
        assert_eq!(
            s.law, full.law,
            "{file}: same law and initial values as {base}"
        );
        assert!(
            s.expect.equilibrium_within().is_some(),
            "{file}: checks convergence to xi_1(0)"
        );
    }
}

#[test]
fn the_switching_rules_follow_section_3_4_4() {
    // Continuous: random graphs, dwell times from a finite set (Thm 3.4.2).
    let s = load("switching-five.toml");
    assert_eq!(consensus(&s).scheme(), Scheme::Continuous);
    assert!(matches!(s.topology.switching(), Switching::Random { dwell } if dwell.len() > 1));
    // Discrete (3.1) with T = 0.5 s: one tick per period and a new draw every tick.
    let d = load("switching-five-discrete.toml");
    assert_eq!(consensus(&d).scheme(), Scheme::Discrete);
    assert_eq!(d.run.dt(), 0.5);
    assert_eq!(
        d.topology.switching(),
        &Switching::Random { dwell: vec![0.5] }
    );
    let schedule = d.topology.schedule(&d.run);
    let starts: Vec<u64> = schedule
        .segments()
        .iter()
        .map(|seg| seg.start_tick)
        .collect();
    assert_eq!(
        starts,
        (0..starts.len() as u64).collect::<Vec<_>>(),
        "a switch every tick"
    );
    assert!(starts.len() as u64 >= d.run.ticks());
}
