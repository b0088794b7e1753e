//! Theorem 4.2.1 on the reference: without saturation, the Lyapunov function V of (4.12) never
//! increases, tick by tick, along the nine-spacecraft run, and decays by orders of magnitude.
//!
//! The theorem is about the continuous-time loop; the run is put in its setting (every agent
//! updating at every tick, a common start, no link delay), so that only the sampling remains:
//! controls and neighbour values held over one plant step dt. That hold leaves a defect of order
//! dt³ per step, visible only where the dissipation −ṽᵀK_vṽ − … vanishes (the very first step,
//! from rest: about 2e-7 of V for dt = 0.1 s); each step may therefore exceed the previous V by at
//! most 1e-6 of it — a wrong sign anywhere in the laws would show as a far larger increase.

use crate::spacecraft_support::*;
use control::formation::{AgentLyapunovInput, lyapunov};
use control::spacecraft::SpacecraftState;
use control::virtual_structure::CoordinationVector;

/// Case 1 or case 4 of Sec. 4.2.4 in the synchronous, delay-free setting of the theorem.
fn synchronous(file: &str) -> Run {
    let text = crate::spacecraft_support::text(file)
        .replace(
            "periods = [0.5, 0.4, 0.6, 0.5, 0.4, 0.6, 0.5, 0.4, 0.6]",
            "periods = 0.1",
        )
        .replace(
            "start_offsets = [0.0, 0.7, 1.3, 0.2, 1.8, 0.9, 0.4, 1.5, 1.1]",
            "start_offsets = 0.0",
        )
        .replace("delay = { min = 0.1, max = 0.3 }", "delay = 0.0")
        .replace("duration = 2000.0", "duration = 600.0");
    assert!(text.contains("periods = 0.1") && text.contains("delay = 0.0"));
    run(parse(&text, file))
}

/// V of (4.12) at every tick.
fn v_series(run: &Run) -> Vec<(u64, f64)> {
    let f = laws::formation::of(&run.scenario).unwrap().resolved();
    let graph = &run.scenario.topology.graphs()[0];
    let n = f.agents();
    let lists: Vec<Vec<(usize, f64)>> = (0..n)
        .map(|i| {
            graph
                .in_neighbours(i)
                .iter()
                .map(|e| (e.from, e.weight))
                .collect()
        })
        .collect();
    by_tick(&run.out.samples)
        .iter()
        .map(|(k, v)| {
            assert_eq!(v.len(), n);
            let xis: Vec<CoordinationVector> = v.iter().map(|s| xi(s)).collect();
            let states: Vec<SpacecraftState> = v.iter().map(|s| state(s)).collect();
            let desired: Vec<SpacecraftState> = v.iter().map(|s| desired(s)).collect();
            let agents: Vec<AgentLyapunovInput<'_>> = (0..n)
                .map(|i| AgentLyapunovInput {
                    state: &states[i],
                    desired: &desired[i],
                    params: &f.vehicles[i],
                    gains: &f.tracking[i],
                })
                .collect();
            (
                *k,
                lyapunov(&agents, &xis, &lists, &f.patterns[0], &f.gains).total(),
            )
        })
        .collect()
}

fn assert_non_increasing(file: &str) {
    let r = synchronous(file);
    let f = laws::formation::of(&r.scenario).unwrap().resolved();
    assert!(!f.is_saturated(), "{file} must be unsaturated");
    let v = v_series(&r);
    let mut worst: f64 = f64::NEG_INFINITY;
    for w in v.windows(2) {
        let ((k0, v0), (k1, v1)) = (w[0], w[1]);
        worst = worst.max((v1 - v0) / v0);
        assert!(
            v1 <= v0 * (1.0 + 1e-6),
            "{file}: V increased from tick {k0} to {k1}: {v0:e} -> {v1:e}"
        );
    }
    let (first, last) = (v[0].1, v.last().unwrap().1);
    println!(
        "{file}: V {first:.4e} -> {last:.4e} over {} ticks; largest relative step {worst:.3e}",
        v.len()
    );
    assert!(
        last < 1e-4 * first,
        "{file}: V only fell from {first:e} to {last:e}"
    );
}

#[test]
fn v_never_increases_without_saturation_or_feedback() {
    assert_non_increasing("spacecraft-nine-case1.toml");
}

#[test]
fn v_never_increases_with_formation_feedback_and_no_saturation() {
    assert_non_increasing("spacecraft-nine-case4.toml");
}
