//! What the resolved scenario holds: defaults, 0-based conversions, inheritance, ordering, and
//! the exact boundary of the step-size bound.

use control::links::{Delay, LinkId, LinkModel};
use laws::consensus::{Consensus, Scheme};
use laws::{AnyLaw, Scenario};
use scenario::{FaultKind, Heal, Mode};
use topology::{Digraph, Edge, Switching};
use wire::AgentId;

/// The `[consensus]` of `s`.
fn consensus(s: &Scenario) -> &Consensus {
    match &s.law {
        AnyLaw::Consensus(c) => &c.consensus,
        other => panic!("not a [consensus] scenario: {other:?}"),
    }
}

fn parse(text: &str) -> Scenario {
    Scenario::from_toml_str(text, "test.toml").unwrap_or_else(|e| panic!("{e}"))
}

const BASE: &str = "name = \"t\"\n[run]\nduration = 10.0\n";

#[test]
fn defaults_fill_every_section() {
    let s = parse(&format!("{BASE}[consensus]\ninitial = [0, 1, 2, 3]\n"));
    assert_eq!(s.run.mode, Mode::Stepped);
    assert_eq!(
        (s.run.dt(), s.run.seed, s.run.time_scale(), s.run.ticks()),
        (0.01, 0, 1.0, 1000)
    );
    assert_eq!(s.topology.agents(), 4);
    assert_eq!(
        s.topology.graphs(),
        [Digraph::bidirectional_ring(4, 1.0).unwrap()]
    );
    assert_eq!(
        (s.topology.switching().clone(), s.topology.heal),
        (Switching::Fixed, Heal::Bypass)
    );
    assert_eq!(s.links.default_model(), &LinkModel::PERFECT);
    assert!(s.links.overrides().is_empty());
    assert_eq!(s.timing.periods_secs(), [0.01; 4]);
    assert_eq!(s.timing.start_offsets_secs(), [0.0; 4]);
    let c = consensus(&s);
    assert_eq!(
        (c.scheme(), c.gamma(), c.self_weight(), c.components()),
        (Scheme::Continuous, 1.0, 1.0, 1)
    );
    assert!(!c.has_input());
    assert!(s.faults.is_empty());
    assert_eq!(s.expect, Default::default());
    assert_eq!(s.record.every(), 1);
}

#[test]
fn edges_and_overrides_are_converted_to_zero_based_and_inherit() {
    let s = parse(&format!(
        "{BASE}[topology]\nagents = 3\nedges = [[3, 1, 0.5], [1, 2, 2]]\n\
         [links]\ndropout = 0.2\ndelay = {{ min = 0.01, max = 0.03 }}\nnoise = 0.1\n\
         [[links.override]]\nfrom = 3\nto = 1\ndelay = 0.05\n\
         [consensus]\ninitial = [0, 1, 2]\n"
    ));
    let g = &s.topology.graphs()[0];
    assert_eq!(
        g.in_neighbours(0),
        &[Edge {
            from: 2,
            to: 0,
            weight: 0.5
        }]
    );
    assert_eq!(
        g.in_neighbours(1),
        &[Edge {
            from: 0,
            to: 1,
            weight: 2.0
        }]
    );
    let base = LinkModel {
        dropout: 0.2,
        delay: Delay::Uniform {
            min_secs: 0.01,
            max_secs: 0.03,
        },
        jitter_secs: 0.0,
        noise_std: 0.1,
    };
    assert_eq!(s.links.default_model(), &base);
    let over = LinkModel {
        delay: Delay::Fixed { secs: 0.05 },
        ..base
    };
    assert_eq!(s.links.model(LinkId { from: 2, to: 0 }), &over);
    assert_eq!(s.links.model(LinkId { from: 0, to: 1 }), &base);
}

#[test]
fn schedules_are_zero_based_and_faults_sorted_by_time() {
    let s = parse(&format!(
        "{BASE}[topology]\nagents = 2\ngraphs = [{{ kind = \"line\" }}, {{ kind = \"complete\" }}]\n\
         switching = {{ mode = \"schedule\", at = [0.0, 4.0], sequence = [2, 1] }}\n\
         [consensus]\ninitial = [0, 1]\n\
         [[fault]]\nkind = \"restart\"\nagent = 2\nat = 6.0\n\
         [[fault]]\nkind = \"kill\"\nagent = 2\nat = 3.0\n\
         [[fault]]\nkind = \"kill-supervisor\"\nat = 3.0\n"
    ));
    assert_eq!(
        s.topology.switching(),
        &Switching::Schedule {
            at: vec![0.0, 4.0],
            sequence: vec![1, 0]
        }
    );
    let kinds: Vec<(FaultKind, f64)> = s.faults.iter().map(|f| (f.kind(), f.at())).collect();
    assert_eq!(
        kinds,
        vec![
            (FaultKind::Kill(AgentId::from_index(1)), 3.0),
            (FaultKind::KillSupervisor, 3.0),
            (FaultKind::Restart(AgentId::from_index(1)), 6.0)
        ]
    );
}

#[test]
fn kinds_build_the_topology_crate_graphs() {
    let cases = [
        ("kind = \"ring\"", Digraph::ring(4, 1.0)),
        (
            "kind = \"bidirectional-ring\", weight = 0.5",
            Digraph::bidirectional_ring(4, 0.5),
        ),
        ("kind = \"line\"", Digraph::line(4, 1.0)),
        (
            "kind = \"star\", bidirectional = true",
            Digraph::star(4, 1.0).map(|g| g.bidirectional()),
        ),
        ("kind = \"complete\", weight = 2", Digraph::complete(4, 2.0)),
    ];
    for (keys, expected) in cases {
        let text = format!(
            "{BASE}[topology]\nagents = 4\ngraphs = [{{ {keys} }}]\n[consensus]\ninitial = [0, 1, 2, 3]\n"
        );
        assert_eq!(
            parse(&text).topology.graphs(),
            [expected.unwrap()],
            "{keys}"
        );
    }
}

#[test]
fn the_step_bound_is_strict_and_per_agent_period() {
    // Agent 2 listens to agent 1 with weight 50: h·γ·σ = 0.01 · γ · 50.
    let text = |gamma: &str, periods: &str| {
        format!(
            "name = \"t\"\n[run]\nmode = \"wall\"\ndt = 0.001\nduration = 1.0\n[topology]\nagents = 2\nedges = [[1, 2, 50.0]]\n\
             [timing]\nperiods = {periods}\n[consensus]\ngamma = {gamma}\ninitial = [0, 1]\n"
        )
    };
    assert!(Scenario::from_toml_str(&text("1.99", "0.01"), "t.toml").is_ok());
    let e = Scenario::from_toml_str(&text("2.0", "0.01"), "t.toml").unwrap_err();
    assert!(e.message.contains("unstable for agent 2"), "{e}");
    assert!(e.message.contains("gamma < 2"), "{e}");
    // Agent 1 hears no one, so its long period does not matter; agent 2's does.
    assert!(Scenario::from_toml_str(&text("1.0", "[5.0, 0.019]"), "t.toml").is_ok());
    let e = Scenario::from_toml_str(&text("1.0", "[0.01, 0.02]"), "t.toml").unwrap_err();
    assert!(e.message.contains("Make h < 0.02 s"), "{e}");
    // The discrete scheme (3.1) has no step bound.
    let discrete = text("1.0", "1.0").replace("gamma = 1.0\n", "scheme = \"discrete\"\n");
    assert!(Scenario::from_toml_str(&discrete, "t.toml").is_ok());
}

#[test]
fn a_graph_without_a_spanning_tree_is_not_an_error() {
    let s = parse(&format!(
        "{BASE}[topology]\nagents = 3\nedges = []\n[consensus]\ninitial = [0, 1, 2]\n"
    ));
    assert!(!s.topology.graphs()[0].has_spanning_tree());
}

#[test]
fn the_leader_of_a_set_needs_a_spanning_tree() {
    let set = |edges: &str| {
        format!(
            "{BASE}[topology]\nagents = 3\ngraphs = [{edges}]\nswitching = {{ mode = \"cycle\", dwell = [1.0] }}\n\
             [consensus]\ninitial = [0, 1, 2]\n"
        )
    };
    assert_eq!(
        parse(&set("{ edges = [[1, 2, 1.0]] }, { edges = [[2, 3, 1.0]] }"))
            .topology
            .leader(),
        Some(0)
    );
    // Agents 1 and 3 both hear no one: no spanning tree, no leader.
    assert_eq!(
        parse(&set("{ edges = [[1, 2, 1.0]] }, { edges = [[3, 2, 1.0]] }"))
            .topology
            .leader(),
        None
    );
    // Everyone hears someone: no leader.
    assert_eq!(
        parse(&set("{ kind = \"ring\" }, { kind = \"line\" }"))
            .topology
            .leader(),
        None
    );
}

#[test]
fn integers_are_accepted_where_numbers_are_expected() {
    // dt = 1 s with the default ring would break the continuous step bound; use (3.1).
    let s = parse(
        "name = \"t\"\n[run]\ndt = 1\nduration = 10\n[links]\ndelay = 2\n\
         [consensus]\nscheme = \"discrete\"\nself_weight = 3\ninitial = [1, 2]\n",
    );
    assert_eq!(consensus(&s).self_weight(), 3.0);
    assert_eq!((s.run.dt(), s.run.duration()), (1.0, 10.0));
    assert_eq!(s.links.default_model().delay, Delay::Fixed { secs: 2.0 });
}
