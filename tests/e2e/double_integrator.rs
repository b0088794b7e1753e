//! Double-integrator consensus as agent processes: `flotilla launch` of the two shipped
//! scenarios exits as `flotilla simulate` does (0 above the γ threshold, 1 below) and writes the
//! same `telemetry.csv` and `events.jsonl`, byte for byte.

use crate::support::*;

#[test]
fn above_and_below_the_threshold_launch_exactly_as_they_simulate() {
    for (file, code) in [
        ("double-integrator-above.toml", 0),
        ("double-integrator-below.toml", 1),
    ] {
        let scenario = repo(&format!("scenarios/{file}"));
        let launched = fresh_dir(&format!("{file}-launch"));
        let simulated = fresh_dir(&format!("{file}-simulate"));
        launch(&scenario, &launched, code);
        simulate(&scenario, &simulated, code);
        assert_same_run_files(&launched, &simulated);
    }
}
