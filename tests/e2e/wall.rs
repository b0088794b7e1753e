//! Wall mode (docs/PROTOCOL.md §9.6): six agent processes on their own timers — control
//! periods 0.4–0.6 s, staggered start offsets — reach consensus, and their agreed value stays
//! within a stated tolerance of the reference (`flotilla simulate` of the same file, which runs
//! the same periods and offsets with the stepped semantics).
//!
//! The tolerance, and the measurements behind it, are in the header of
//! `scenarios/consensus-ring-wall.toml`: while every timer fires within 17 ms of wall time of its
//! nominal instant, the wall run makes the reference's updates in the reference's order and is
//! bit-identical to it (20 of 20 launches on the shared machine); a late timer swaps two
//! neighbours' updates and moves the agreed value by up to about 0.06 (at most 0.083 seen with
//! six busy loops on the two cores; at most 0.25 in a model with ±33 ms timer errors).

use crate::support::*;

/// The wall-mode scenario.
const SCENARIO: &str = "scenarios/consensus-ring-wall.toml";

/// (b) Largest allowed |final_i − reference final_i| for every agent i: 6 % of the initial
/// spread (max − min of ξ(0) = 5).
const TOLERANCE: f64 = 0.3;

/// (a) Largest allowed disagreement at the end (the scenario's `consensus_within`); the
/// reference ends at 7.4e-6.
const CONSENSUS_BOUND: f64 = 1e-4;

#[test]
fn wall_mode_ring_reaches_consensus_within_the_stated_tolerance_of_the_reference() {
    let scenario = repo(SCENARIO);
    let launched = fresh_dir("ring-wall-launch");
    let simulated = fresh_dir("ring-wall-simulate");
    // (c) `launch` also waits until no process it started is left.
    let finished = launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    let (l, s) = (summary(&launched), summary(&simulated));
    assert_eq!(l["mode"], "wall");
    assert_eq!(l["agents_alive"], 6);
    assert_eq!(l["expect"]["passed"], true, "{}", finished.stdout);
    assert_eq!(l["messages"]["rejected"], 0);

    // (a) consensus.
    let disagreement = l["consensus"]["max_disagreement"]
        .as_f64()
        .expect("max_disagreement");
    assert!(
        disagreement < CONSENSUS_BOUND,
        "the wall run ends with a disagreement of {disagreement:e} ≥ {CONSENSUS_BOUND:e}"
    );

    // (b) every agent's final value near the reference's.
    let (wall, reference) = (finals(&l), finals(&s));
    assert_eq!(wall.len(), 6);
    let reference_spread = reference
        .iter()
        .map(|row| row[0])
        .fold(f64::NEG_INFINITY, f64::max)
        - reference
            .iter()
            .map(|row| row[0])
            .fold(f64::INFINITY, f64::min);
    assert!(
        reference_spread < CONSENSUS_BOUND,
        "the reference itself agrees"
    );
    for (agent, (w, r)) in wall.iter().zip(&reference).enumerate() {
        let deviation = (w[0] - r[0]).abs();
        assert!(
            deviation <= TOLERANCE,
            "agent {}: wall {} vs reference {} (deviation {deviation:e} > {TOLERANCE})",
            agent + 1,
            w[0],
            r[0]
        );
    }
    eprintln!(
        "consensus-ring-wall: deviation from the reference {:e} (tolerance {TOLERANCE}), \
         disagreement {disagreement:e}, launch {:.1} s",
        largest_difference(&wall, &reference),
        finished.elapsed.as_secs_f64()
    );
}
