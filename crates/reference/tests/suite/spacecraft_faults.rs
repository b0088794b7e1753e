//! Faults in the nine-spacecraft formation (docs/PROTOCOL.md §9.4) on the reference:
//! a killed vehicle leaves the completion predicate and the ring heals around it; a restarted
//! one resumes its spacecraft where it was and seeds ξ_i from its neighbours; a killed supervisor
//! leaves the agents holding their pattern, and a restarted one continues the sequence, skipping
//! and repeating nothing. Runs are exactly reproducible.

use crate::spacecraft_support::*;
use control::virtual_structure::CoordinationVector;
use reference::EventKind;

fn with_faults(faults: &str) -> Run {
    let text = format!("{}\n{faults}", text("spacecraft-nine.toml"));
    run(parse(&text, "spacecraft-nine-faults.toml"))
}

fn pattern_events(r: &Run) -> Vec<(String, usize, f64)> {
    r.out
        .events
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::PatternStart { index } => Some(("start".to_string(), index, e.time)),
            EventKind::PatternComplete { index } => Some(("complete".to_string(), index, e.time)),
            _ => None,
        })
        .collect()
}

fn kinds(events: &[(String, usize, f64)]) -> Vec<(&str, usize)> {
    events.iter().map(|(k, i, _)| (k.as_str(), *i)).collect()
}

const SEQUENCE: [(&str, usize); 4] = [("start", 1), ("complete", 1), ("start", 2), ("complete", 2)];

#[test]
fn a_restarted_spacecraft_resumes_where_it_was_and_seeds_xi_from_its_neighbours() {
    let r = with_faults(
        "[[fault]]\nkind = \"kill\"\nagent = 4\nat = 100.3\n\n[[fault]]\nkind = \"restart\"\nagent = 4\nat = 150.2\n",
    );
    // fault ticks off the telemetry grid ([record] every = 5): they are recorded anyway
    let (kill, restart) = (1003, 1502);
    let four: Vec<&reference::Sample> = r
        .out
        .samples
        .iter()
        .filter(|s| s.agent.index() == 3)
        .collect();
    assert!(
        four.iter().all(|s| s.tick <= kill || s.tick >= restart),
        "no telemetry while dead"
    );
    let at = |tick: u64| {
        four.iter()
            .find(|s| s.tick == tick)
            .unwrap_or_else(|| panic!("no sample at {tick}"))
    };
    let (before, after) = (at(kill), at(restart));
    // the crash of the flight computer does not move the spacecraft
    assert_eq!(
        state(before),
        state(after),
        "positions continuous across the restart"
    );
    // ξ_4 is seeded from its neighbours #3 and #5, not taken from its stale value
    let neighbours: Vec<CoordinationVector> = r
        .out
        .samples
        .iter()
        .filter(|s| s.tick == restart && (s.agent.index() == 2 || s.agent.index() == 4))
        .map(xi)
        .collect();
    assert_eq!(neighbours.len(), 2);
    let (seeded, stale) = (xi(after), xi(before));
    let spread = neighbours[0].difference(&neighbours[1]).norm();
    let to_neighbour = seeded.difference(&neighbours[0]).norm();
    let stale_gap = stale.difference(&neighbours[0]).norm();
    assert!(
        to_neighbour < stale_gap,
        "seed {to_neighbour:e} vs stale {stale_gap:e}"
    );
    assert!(
        to_neighbour <= spread + 1e-3,
        "seed {to_neighbour:e}, neighbour spread {spread:e}"
    );
    // and the formation still does both patterns and agrees at the end
    assert_eq!(kinds(&pattern_events(&r)), SEQUENCE);
    assert!(r.outcome.alive.iter().all(|a| *a));
    assert!(coordination(&r).last().unwrap().1 < 1e-3);
}

#[test]
fn a_dead_spacecraft_leaves_the_completion_predicate_and_the_ring_heals() {
    let r = with_faults("[[fault]]\nkind = \"kill\"\nagent = 6\nat = 50.0\n");
    assert!(!r.outcome.alive[5]);
    // its spacecraft and ξ froze at the kill; the others finish without it
    assert_eq!(kinds(&pattern_events(&r)), SEQUENCE);
    let last_tick = r.outcome.ticks;
    let live: Vec<CoordinationVector> = r
        .out
        .samples
        .iter()
        .filter(|s| s.tick == last_tick)
        .map(xi)
        .collect();
    assert_eq!(live.len(), 8);
    let spread = live
        .iter()
        .map(|x| x.difference(&live[0]).norm())
        .fold(0.0, f64::max);
    assert!(
        spread < 1e-3,
        "#5 and #7 listen to each other after the kill: spread {spread:e}"
    );
}

#[test]
fn a_killed_supervisor_holds_the_pattern_and_a_restarted_one_continues_the_sequence() {
    let r = with_faults(
        "[[fault]]\nkind = \"kill-supervisor\"\nat = 600.0\n\n[[fault]]\nkind = \"restart-supervisor\"\nat = 800.0\n",
    );
    let events = pattern_events(&r);
    assert_eq!(kinds(&events), SEQUENCE, "no pattern skipped or repeated");
    let undisturbed = pattern_events(&run_file("spacecraft-nine.toml"));
    // undisturbed, pattern 1 completes at about 713 s, inside the supervisor's outage
    assert!(
        undisturbed[1].2 > 600.0 && undisturbed[1].2 < 800.0,
        "{undisturbed:?}"
    );
    // with the outage nothing is decided before the restart, and the hold timer starts again
    let hold = 10.0;
    let completed = events[1].2;
    assert!(
        completed >= 800.0 + hold - 1e-9,
        "pattern 1 completed at {completed} s"
    );
    assert!(
        (events[2].2 - (completed + 0.5)).abs() < 1e-9,
        "lookahead of 0.5 s"
    );
    assert!(
        r.out
            .events
            .iter()
            .any(|e| e.kind == EventKind::KillSupervisor)
    );
    assert_eq!(r.outcome.patterns_completed, 2);
}

#[test]
fn the_same_scenario_gives_the_same_numbers() {
    let faults = "[[fault]]\nkind = \"kill\"\nagent = 2\nat = 30.0\n\n[[fault]]\nkind = \"restart\"\nagent = 2\nat = 31.0\n";
    let (a, b) = (with_faults(faults), with_faults(faults));
    assert_eq!(a.out.samples, b.out.samples);
    assert_eq!(a.out.events, b.out.events);
    assert_eq!(a.outcome, b.outcome);
}
