//! The Python host under the reference simulator: a law in Python runs through the same
//! `control::law::Law` as a Rust law, hears what the reception rule delivers, adds its
//! `snapshot()` columns, and a failure stops the run at its agent and tick, located in its file.

use std::path::Path;

use laws::Scenario;
use reference::Outcome;
use rundata::Collect;

/// Runs `scenario` (with the law's module `module` written beside it) in the reference.
fn simulate(dir: &Path, module: &str, text: &str) -> (Scenario, Outcome, Collect) {
    python::install();
    std::fs::write(dir.join("law.py"), module).expect("write the law");
    let scenario = Scenario::from_toml_str_in(text, "law.toml", dir).expect("valid scenario");
    let scenario = laws::python::checked(scenario).expect("the class loads");
    let mut collect = Collect::default();
    let outcome = reference::simulate(&scenario, &mut collect).expect("runs");
    (scenario, outcome, collect)
}

const LINEAR: &str = r#"
class Linear:
    def __init__(self, agent, initial, params):
        self.agent = agent
        self.xi = list(initial)

    def state(self):
        return self.xi

    def update(self, step, heard):
        assert step.h == 0.1 and abs(step.time - 0.1 * step.tick) < 1e-12, step
        self.heard = [h.sender for h in heard]
        pull = [0.0] * len(self.xi)
        for h in heard:
            for c in range(len(self.xi)):
                pull[c] += h.weight * (h.value[c] - self.xi[c])
        self.xi = [x + step.h * (1.0 * p) for x, p in zip(self.xi, pull)]
        if self.agent == 3 and step.tick == 7 and self.fail:
            raise ZeroDivisionError("agent three at seven")

    fail = False

    def snapshot(self):
        return {"senders": float(sum(getattr(self, "heard", [])))}
"#;

fn scenario(law: &str) -> String {
    format!(
        r#"name = "host"
[run]
dt = 0.1
duration = 2.0
[topology]
adjacency = [[0.0, 1.0, 0.5], [1.0, 0.0, 0.0], [0.0, 2.0, 0.0]]
{law}
"#
    )
}

#[test]
fn a_python_law_is_the_rust_law_it_copies_bit_for_bit_and_adds_its_columns() {
    let dir = tempfile::tempdir().expect("temp dir");
    let initial = "initial = [[0.0, 1.0], [2.0, -1.0], [4.0, 0.5]]";
    let (python, outcome, py) = simulate(
        dir.path(),
        LINEAR,
        &scenario(&format!(
            "[python]\nmodule = \"law.py\"\nclass = \"Linear\"\n{initial}"
        )),
    );
    let Outcome::Agents(end) = outcome else {
        panic!("agents")
    };
    assert_eq!(end.stopped, None);
    assert_eq!(
        python.law.spec().columns(&python),
        ["xi_1", "xi_2", "senders"]
    );
    let rust = Scenario::from_toml_str(
        &scenario(&format!("[consensus]\nscheme = \"continuous\"\n{initial}")),
        "rust.toml",
    )
    .expect("valid");
    let mut rs = Collect::default();
    reference::simulate(&rust, &mut rs).expect("runs");
    assert_eq!(py.samples.len(), rs.samples.len());
    for (p, r) in py.samples.iter().zip(&rs.samples) {
        assert_eq!((p.agent, p.tick), (r.agent, r.tick));
        assert_eq!(p.xi[..2], r.xi[..], "agent {} tick {}", p.agent, p.tick);
    }
    // Agent 1 hears 2 and 3 (ids 1-based), agent 3 hears 2: the snapshot column says so.
    let last = |agent: u32| {
        py.samples
            .iter()
            .rev()
            .find(|s| s.agent.get() == agent)
            .map(|s| s.xi[2])
    };
    assert_eq!(
        (last(1), last(2), last(3)),
        (Some(5.0), Some(1.0), Some(2.0))
    );
}

#[test]
fn an_exception_stops_the_run_at_its_agent_and_tick_located_in_the_law_s_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let failing = LINEAR.replace("fail = False", "fail = True");
    let (_, outcome, collect) = simulate(
        dir.path(),
        &failing,
        &scenario("[python]\nmodule = \"law.py\"\nclass = \"Linear\"\ninitial = [0.0, 1.0, 2.0]"),
    );
    let Outcome::Agents(end) = outcome else {
        panic!("agents")
    };
    let stopped = end.stopped.expect("the run stopped");
    assert_eq!((stopped.agent.get(), stopped.tick), (3, 8));
    let file = dir.path().join("law.py");
    let said = format!(
        "{}:19: ZeroDivisionError: agent three at seven",
        file.display()
    );
    assert!(stopped.reason.contains(&said), "{}", stopped.reason);
    assert!(
        collect.samples.iter().all(|s| s.tick < 8),
        "nothing after the stop"
    );
}
