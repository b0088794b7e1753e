//! The agent runtime's integration tests, one binary: N agents (and a supervisor) as tasks on
//! the in-memory transport, against the reference.

mod finish_wait;
mod memory_formation;
mod memory_run;
mod rejection;

/// A bidirectional ring of three agents starting at ξ = 0, 0.5 and 1, `duration` seconds at
/// dt = 0.01, named `name`.
fn ring_of_three(name: &str, duration: f64) -> laws::Scenario {
    let text = format!(
        "name = \"{name}\"\n[run]\ndt = 0.01\nduration = {duration:?}\n\
         [topology]\nkind = \"bidirectional-ring\"\nagents = 3\n\
         [consensus]\ninitial = [0.0, 0.5, 1.0]\n"
    );
    laws::Scenario::from_toml_str(&text, &format!("{name}.toml")).unwrap()
}
