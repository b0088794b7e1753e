//! Faults in the nine-spacecraft formation (docs/PROTOCOL.md §9.4) on the reference:
//! a killed vehicle leaves the completion predicate and the ring heals around it; a restarted
//! one resumes its spacecraft and its ξ_i where they were; a killed supervisor
//! leaves the agents holding their pattern, and a restarted one continues the sequence, skipping
//! and repeating nothing. Runs are exactly reproducible.

use crate::spacecraft_support::*;
use control::virtual_structure::CoordinationVector;
use rundata::EventKind;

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
fn a_restarted_spacecraft_resumes_its_state_and_its_xi_where_they_were() {
    let r = with_faults(
        "[[fault]]\nkind = \"kill\"\nagent = 4\nat = 100.3\n\n[[fault]]\nkind = \"restart\"\nagent = 4\nat = 150.2\n",
    );
    // fault ticks off the telemetry grid ([record] every = 5): they are recorded anyway
    let (kill, restart) = (1003, 1502);
    let four: Vec<&rundata::Sample> = r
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
    // ξ_4 resumes from its own last value (at most one update on), not from its neighbours'
    // values, which went on for 50 s
    let neighbour = r
        .out
        .samples
        .iter()
        .find(|s| s.tick == restart && s.agent.index() == 2)
        .map(xi)
        .expect("#3 at the restart");
    let (resumed, last) = (xi(after), xi(before));
    let moved = resumed.difference(&last).norm();
    let behind = last.difference(&neighbour).norm();
    assert!(
        moved < 0.1 * behind,
        "moved {moved:e}, neighbours {behind:e} ahead"
    );
    // and the formation still does both patterns and agrees at the end
    assert_eq!(kinds(&pattern_events(&r)), SEQUENCE);
    assert!(r.outcome.alive.iter().all(|a| *a));
    assert!(coordination(&r).last().unwrap().1 < 1e-3);
}

#[test]
fn a_spacecraft_restarted_mid_rotation_makes_no_excursion_and_delays_nothing() {
    // #4 down for 1.8 s in the middle of the 45° rotation, where the instances of ξ disagree
    // most; saturated at 1 N, a desired state that jumped would take minutes to reach.
    let (kill, restart) = (3003, 3021);
    let faulty = with_faults(
        "[[fault]]\nkind = \"kill\"\nagent = 4\nat = 300.3\n\n[[fault]]\nkind = \"restart\"\nagent = 4\nat = 302.1\n",
    );
    let clean = with_faults("");
    let tracking = |r: &Run, range: std::ops::Range<u64>| {
        r.out
            .samples
            .iter()
            .filter(|s| s.agent.index() == 3 && range.contains(&s.tick))
            .filter_map(|s| s.vehicle.as_ref().map(|v| v.tracking_error))
            .fold(0.0, f64::max)
    };
    let before = tracking(&faulty, 0..kill);
    let after = tracking(&faulty, restart..u64::MAX);
    assert!(
        after < before,
        "after the restart #4 stays within {after} m, below the start's {before} m"
    );
    let completion = |r: &Run| -> Vec<f64> {
        pattern_events(r)
            .into_iter()
            .filter(|(kind, _, _)| kind == "complete")
            .map(|(_, _, t)| t)
            .collect()
    };
    let (with_fault, without) = (completion(&faulty), completion(&clean));
    assert_eq!(with_fault.len(), 2, "{with_fault:?}");
    for (a, b) in with_fault.iter().zip(&without) {
        assert!(
            a - b <= 10.0,
            "patterns complete at {with_fault:?}, without the fault at {without:?}"
        );
    }
    eprintln!(
        "#4 restarted mid-rotation: largest tracking error after {after:.3} m (start {before:.3} m); \
         patterns complete at {with_fault:?} s, without the fault {without:?} s"
    );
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
