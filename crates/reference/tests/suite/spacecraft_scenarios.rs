//! Every shipped `scenarios/spacecraft-nine*.toml` meets its own `[expect]` on the reference
//! (measured here from the samples, independently of the recorder), and the default of
//! `flotilla launch` does both of its patterns.

use crate::spacecraft_support::*;

#[test]
fn every_spacecraft_scenario_meets_its_own_expectations() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        // The wall-clock variant is the default's formation on another clock: its launches are
        // checked against this reference in tests/e2e.
        .filter(|f| {
            f.starts_with("spacecraft-nine") && f.ends_with(".toml") && !f.contains("-wall")
        })
        .collect();
    files.sort();
    assert_eq!(files.len(), 5, "{files:?}");
    let runs: Vec<Run> = std::thread::scope(|s| {
        let handles: Vec<_> = files.iter().map(|f| s.spawn(|| run_file(f))).collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (file, r) in files.iter().zip(&runs) {
        let e = &r.scenario.expect;
        let completed = r.outcome.patterns_completed;
        assert!(
            completed >= e.patterns_completed().unwrap(),
            "{file}: {completed} patterns"
        );
        let coordination = coordination(r).last().unwrap().1;
        assert!(
            coordination <= e.coordination_within().unwrap(),
            "{file}: {coordination:e}"
        );
        let last_tick = r.outcome.ticks;
        let tracking = max_of(
            r.out
                .samples
                .iter()
                .filter(|s| s.tick == last_tick)
                .map(|s| s.vehicle.as_ref().unwrap().tracking_error),
        );
        assert!(
            tracking <= e.tracking_within().unwrap(),
            "{file}: {tracking:e}"
        );
        // every pattern that came into force was completed, in order, once
        let spans = &r.outcome.patterns;
        assert_eq!(
            spans.len(),
            laws::formation::of(&r.scenario)
                .unwrap()
                .resolved()
                .patterns
                .len(),
            "{file}"
        );
        for (k, span) in spans.iter().enumerate() {
            assert_eq!(span.index, k);
            assert!(
                span.complete_tick.is_some(),
                "{file}: pattern {} open",
                k + 1
            );
        }
        println!(
            "{file}: patterns done at {:?} s",
            spans
                .iter()
                .map(|s| s.complete_tick.unwrap() as f64 * 0.1)
                .collect::<Vec<_>>()
        );
    }
    let default = runs
        .iter()
        .find(|r| r.scenario.name == "spacecraft-nine")
        .unwrap();
    assert_eq!(
        default.outcome.patterns.len(),
        2,
        "rotation, then expansion"
    );
    assert!(
        default.outcome.ticks <= 12_000,
        "keep the launch default short"
    );
}
