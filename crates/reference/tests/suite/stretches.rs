//! The reference's model of a freeze and a partition on the wall clock (docs/PROTOCOL.md
//! §9.13): a frozen agent makes no update and is heard at its last state; nothing crosses a
//! cut link; in stepped mode neither changes a number.

use laws::Scenario;
use rundata::{Collect, EventKind};
use wire::AgentId;

fn ring(mode: &str, faults: &str) -> Scenario {
    let text = format!(
        "name = \"s\"\n[run]\nmode = \"{mode}\"\ndt = 0.1\nduration = 6.0\n\
         [topology]\nkind = \"bidirectional-ring\"\nagents = 4\n\
         [consensus]\ninitial = [0.0, 1.0, 2.0, 3.0]\n{faults}"
    );
    Scenario::from_toml_str(&text, "s.toml").expect("valid")
}

/// Agent `agent`'s ξ at every tick (telemetry at every tick).
fn xi_of(out: &Collect, agent: u32) -> Vec<(u64, f64)> {
    out.samples
        .iter()
        .filter(|s| s.agent == AgentId::new(agent).expect("an id"))
        .map(|s| (s.tick, s.xi[0]))
        .collect()
}

fn simulate(s: &Scenario) -> Collect {
    let mut out = Collect::default();
    reference::simulate_agents(s, &mut out).expect("runs");
    out
}

#[test]
fn a_frozen_agent_holds_its_state_and_its_neighbours_hear_it_there() {
    let freeze = "[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 1.0\nfor = 2.0\n";
    let out = simulate(&ring("wall", freeze));
    let two = xi_of(&out, 2);
    let at = |k: u64| two.iter().find(|(t, _)| *t == k).expect("a row").1;
    // Frozen over ticks 10..30: its state does not move from its last update (tick 9).
    for k in 11..=30 {
        assert_eq!(at(k), at(10), "tick {k}");
    }
    assert_ne!(at(31), at(30), "it updates again after the thaw");
    let free = simulate(&ring("wall", ""));
    assert_ne!(xi_of(&free, 2)[20], two[20]);
    let kinds: Vec<&EventKind> = out.events.iter().map(|e| &e.kind).collect();
    let agent = AgentId::new(2).expect("an id");
    assert!(
        kinds.contains(&&EventKind::Freeze { agent })
            && kinds.contains(&&EventKind::Thaw { agent })
    );
}

#[test]
fn a_partitioned_agent_hears_nobody_and_nobody_hears_it() {
    let cut = "[[fault]]\nkind = \"partition\"\nagent = 1\nat = 1.0\nfor = 2.0\n";
    let out = simulate(&ring("wall", cut));
    let one = xi_of(&out, 1);
    // Agent 1 hears nobody: (3.3) with no neighbour leaves it where it is.
    let at = |k: u64| one.iter().find(|(t, _)| *t == k).expect("a row").1;
    for k in 11..=30 {
        assert_eq!(at(k), at(10), "tick {k}");
    }
    // The others, hearing nothing of agent 1, agree among themselves as a line 2-3-4 would.
    let line = simulate(&ring(
        "wall",
        "[[fault]]\nkind = \"partition\"\nagent = 1\nat = 1.0\nfor = 5.0\n",
    ));
    let four = xi_of(&line, 4);
    assert!((four[59].1 - xi_of(&line, 2)[59].1).abs() < 0.05);
}

#[test]
fn in_stepped_mode_a_freeze_and_a_partition_change_no_number() {
    let faults = "[[fault]]\nkind = \"freeze\"\nagent = 2\nat = 1.0\nfor = 2.0\n\
                  [[fault]]\nkind = \"partition\"\nagent = 3\nat = 2.0\nfor = 1.0\n";
    let with = simulate(&ring("stepped", faults));
    let without = simulate(&ring("stepped", ""));
    // The rows at the fault ticks (10, 20) are extra: the telemetry rule records fault ticks.
    let mut rows = with.samples.clone();
    rows.retain(|s| {
        without
            .samples
            .iter()
            .any(|w| w.tick == s.tick && w.agent == s.agent)
    });
    assert_eq!(rows, without.samples);
}
