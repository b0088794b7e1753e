//! Benchmark: the reference simulator on a 10,000-agent bidirectional ring for 1,000 ticks.
//!
//! The loop is O(edges) per tick (neighbour lists, no dense matrix), so this should take
//! seconds, not minutes. Run: `cargo bench -p reference --bench ring` (release profile).
//! Prints the wall time, ticks per second and nanoseconds per edge visit.

use std::time::Instant;

use laws::Scenario;
use reference::simulate_agents;
use rundata::{Event, Observer, Sample};

/// Counts what the run produces without storing it.
#[derive(Default)]
struct Count {
    samples: u64,
    events: u64,
}

impl Observer for Count {
    fn sample(&mut self, _: &Sample) {
        self.samples += 1;
    }
    fn event(&mut self, _: &Event) {
        self.events += 1;
    }
}

fn ring(agents: usize, ticks: u64) -> Scenario {
    let initial: Vec<String> = (0..agents)
        .map(|i| format!("{:?}", i as f64 / agents as f64))
        .collect();
    let text = format!(
        "name = \"ring-{agents}\"\n[run]\ndt = 0.01\nduration = {:?}\n[topology]\nkind = \"bidirectional-ring\"\nagents = {agents}\n[consensus]\ninitial = [{}]\n[record]\nevery = 100\n",
        ticks as f64 * 0.01,
        initial.join(", ")
    );
    match Scenario::from_toml_str(&text, "ring.toml") {
        Ok(s) => s,
        Err(e) => panic!("benchmark scenario invalid: {e}"),
    }
}

fn main() {
    for (agents, ticks) in [(1_000, 1_000), (10_000, 1_000)] {
        let scenario = ring(agents, ticks);
        let mut count = Count::default();
        let started = Instant::now();
        let end = match simulate_agents(&scenario, &mut count) {
            Ok(end) => end,
            Err(e) => panic!("{e}"),
        };
        let secs = started.elapsed().as_secs_f64();
        let edge_visits = 2.0 * agents as f64 * ticks as f64;
        println!(
            "ring of {agents:>6} agents, {ticks} ticks: {secs:.3} s wall, {:.0} ticks/s, {:.1} ns per edge visit, {} samples kept, {} received",
            ticks as f64 / secs,
            secs * 1e9 / edge_visits,
            count.samples,
            end.counters.received
        );
    }
}
