//! Laws in Python (`[python]`, docs/EXTENDING.md "A law in Python"), as a researcher meets
//! them: the worked example equals the Rust law it copies; a law written from the contract
//! alone converges, a stepped launch writes `simulate`'s files byte for byte and a wall launch
//! agrees; a law that cannot start is a usage error (exit 2) from `validate`, `simulate` and
//! `launch` before any process starts, naming the file, the line and Python's message; a law
//! that fails during the run ends it with exit 3, named likewise, with the run folder written
//! and nothing left running; numpy and a virtual environment's packages are importable.

use std::path::{Path, PathBuf};

use crate::support::*;

/// Agent 2's Python law of the run-time failure raises at this tick.
const RAISING_TICK: u64 = 50;

/// Bounded consensus written from the issue's contract only: each agent moves toward its
/// neighbours by at most `bound` per component and second; `fail` makes agent 2 fail.
const BOUNDED: &str = r#"import math


class Bounded:
    def __init__(self, agent, initial, params):
        self.agent = agent
        self.xi = [float(x) for x in initial]
        self.bound = params["bound"]
        self.fail = params.get("fail", "")

    def state(self):
        if self.fail == "nan" and self.agent == 2 and self.ticks > 3:
            return [math.nan] * len(self.xi)
        if self.fail == "length" and self.agent == 2 and self.ticks > 3:
            return self.xi + [0.0]
        return self.xi

    def update(self, step, heard):
        self.ticks = step.tick
        if self.fail == "raise" and self.agent == 2 and step.tick == 50:
            raise ValueError("agent two gives up at tick %d" % step.tick)
        pull = [0.0] * len(self.xi)
        for h in heard:
            for c, own in enumerate(self.xi):
                d = h.value[c] - own
                pull[c] += h.weight * max(-self.bound, min(self.bound, d))
        self.xi = [x + step.h * p for x, p in zip(self.xi, pull)]

    ticks = 0
"#;

/// The line of `raise ValueError` in [`BOUNDED`].
const RAISE_LINE: usize = 21;

/// A ring of four agents running `class` of `module` with `params` for 10 s of 0.05 s ticks.
fn ring(dir: &Path, name: &str, module: &str, class: &str, params: &str) -> PathBuf {
    write_scenario(
        dir,
        &format!("{name}.toml"),
        &format!(
            r#"name = "{name}"
[run]
mode = "stepped"
dt = 0.05
duration = 10.0
[topology]
kind = "ring"
agents = 4
[python]
module = "{module}"
class = "{class}"
initial = [[0.0, 3.0], [1.0, -2.0], [4.0, 0.5], [2.0, 2.0]]
[python.params]
{params}
[expect]
consensus_within = 1e-2
"#
        ),
    )
}

/// The law's folder with [`BOUNDED`] in it.
fn outside_law(name: &str) -> RunDir {
    let dir = fresh_dir(name);
    std::fs::create_dir_all(&*dir).expect("law folder");
    std::fs::write(dir.join("bounded.py"), BOUNDED).expect("write the law");
    dir
}

#[test]
fn the_worked_example_is_the_rust_law_to_1e_12_in_every_row() {
    let python = fresh_dir("py-six");
    let rust = fresh_dir("py-six-rust");
    simulate(&repo("scenarios/python-consensus-six.toml"), &python, 0);
    simulate(&repo("scenarios/consensus-six.toml"), &rust, 0);
    let rows = |dir: &Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(dir.join("telemetry.csv"))
            .expect("telemetry.csv")
            .lines()
            .map(|l| l.split(',').map(str::to_owned).collect())
            .collect()
    };
    let (py, rs) = (rows(&python), rows(&rust));
    assert_eq!(py.len(), rs.len(), "as many rows");
    assert_eq!(py[0], rs[0], "the same columns");
    assert!(py.len() > 6 * 100, "{} rows", py.len());
    let mut largest = 0.0f64;
    for (a, b) in py.iter().zip(&rs).skip(1) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            match (x.parse::<f64>(), y.parse::<f64>()) {
                (Ok(x), Ok(y)) => largest = largest.max((x - y).abs()),
                _ => assert_eq!(x, y),
            }
        }
    }
    assert!(largest <= 1e-12, "largest difference {largest:e}");
    let topology = run(&[
        "topology",
        repo("scenarios/python-consensus-six.toml")
            .to_str()
            .unwrap(),
    ]);
    assert_eq!(topology.code(), 0, "{}", topology.stderr);
    assert!(
        topology.stdout.contains("theory: none") && topology.stdout.contains("cannot see"),
        "{}",
        topology.stdout
    );
}

#[test]
fn an_outside_law_converges_and_a_stepped_launch_is_simulate_byte_for_byte() {
    let law = outside_law("py-outside");
    let scenario = ring(&law, "bounded", "bounded.py", "Bounded", "bound = 2.0");
    let launched = fresh_dir("py-outside-launch");
    let simulated = fresh_dir("py-outside-simulate");
    launch(&scenario, &launched, 0);
    simulate(&scenario, &simulated, 0);
    assert_same_run_files(&launched, &simulated);
    let s = summary(&launched);
    assert_eq!(s["complete"], true, "{s}");
    let disagreement = s["consensus"]["max_disagreement"].as_f64().unwrap();
    assert!(disagreement < 1e-2, "{disagreement:e}");
}

/// The same law on the wall clock: each agent process updates on its own timer, hears what
/// arrived by then, and the ring still agrees (there is no byte-for-byte reference on the
/// wall clock: `[expect] consensus_within` is the check, as for a Rust law).
#[test]
fn on_the_wall_clock_the_outside_law_agrees_in_every_agent_process() {
    let law = outside_law("py-wall");
    let stepped = ring(&law, "bounded", "bounded.py", "Bounded", "bound = 2.0");
    let wall = std::fs::read_to_string(&stepped)
        .expect("the stepped scenario")
        .replace("mode = \"stepped\"", "mode = \"wall\"\ntime_scale = 4.0");
    let scenario = write_scenario(&law, "bounded-wall.toml", &wall);
    let launched = fresh_dir("py-wall-launch");
    let finished = launch(&scenario, &launched, 0);
    let s = summary(&launched);
    assert_eq!(
        (
            s["mode"].as_str(),
            s["agents_alive"].as_u64(),
            s["complete"].as_bool()
        ),
        (Some("wall"), Some(4), Some(true)),
        "{s}"
    );
    let disagreement = s["consensus"]["max_disagreement"].as_f64().unwrap();
    assert!(disagreement < 1e-2, "{disagreement:e}\n{}", finished.stdout);
}

#[test]
fn a_law_that_raises_at_tick_50_in_agent_2_ends_with_exit_3_naming_file_line_and_message() {
    let law = outside_law("py-raises");
    let scenario = ring(
        &law,
        "raises",
        "bounded.py",
        "Bounded",
        "bound = 2.0\nfail = \"raise\"",
    );
    let file = law.join("bounded.py");
    let said = format!(
        "{}:{RAISE_LINE}: ValueError: agent two gives up at tick {RAISING_TICK}",
        file.display()
    );
    let launched = fresh_dir("py-raises-launch");
    let finished = launch(&scenario, &launched, 3);
    assert!(
        finished.stderr.contains(&said) && finished.stderr.contains("agent 2"),
        "{said}\n{}",
        finished.stderr
    );
    let s = summary(&launched);
    assert_eq!(s["complete"], false, "{s}");
    let simulated = fresh_dir("py-raises-simulate");
    let finished = simulate(&scenario, &simulated, 3);
    assert!(finished.stderr.contains(&said), "{}", finished.stderr);
    assert!(
        finished.stderr.contains(&format!("tick {RAISING_TICK}")),
        "{}",
        finished.stderr
    );
    assert_eq!(summary(&simulated)["complete"], false);
}

#[test]
fn a_state_of_the_wrong_length_or_not_finite_ends_the_run_with_exit_3() {
    let law = outside_law("py-bad-state");
    for (fail, said) in [
        ("length", "state() returned 3 numbers; the state has 2"),
        ("nan", "state() returned NaN as component 1"),
    ] {
        let scenario = ring(
            &law,
            fail,
            "bounded.py",
            "Bounded",
            &format!("bound = 2.0\nfail = \"{fail}\""),
        );
        let simulated = fresh_dir("py-bad-state-simulate");
        let finished = simulate(&scenario, &simulated, 3);
        assert!(
            finished.stderr.contains(said) && finished.stderr.contains("bounded.py:11"),
            "{fail}: {}",
            finished.stderr
        );
        assert_eq!(summary(&simulated)["complete"], false);
    }
    let scenario = law.join("nan.toml");
    let launched = fresh_dir("py-nan-launch");
    let finished = launch(&scenario, &launched, 3);
    assert!(
        finished.stderr.contains("state() returned NaN"),
        "{}",
        finished.stderr
    );
}

#[test]
fn a_law_that_cannot_start_exits_2_from_validate_simulate_and_launch_before_any_process() {
    let law = outside_law("py-cannot-start");
    let write = |name: &str, text: &str| std::fs::write(law.join(name), text).expect("write");
    write(
        "syntax.py",
        "class Bounded:\n    def state(self)\n        return []\n",
    );
    write("imports.py", "import flotilla_no_such_module\n");
    write(
        "missing.py",
        "class Bounded:\n    def __init__(self, agent, initial, params):\n        pass\n\n    def state(self):\n        return [0.0, 0.0]\n",
    );
    write(
        "raises.py",
        "class Bounded:\n    def __init__(self, agent, initial, params):\n        raise RuntimeError('no agent %d' % agent)\n\n    def state(self):\n        return initial\n\n    def update(self, step, heard):\n        pass\n",
    );
    let cases = [
        ("syntax.py", "Bounded", "syntax.py:2: SyntaxError"),
        (
            "imports.py",
            "Bounded",
            "imports.py:1: ModuleNotFoundError: No module named 'flotilla_no_such_module'",
        ),
        ("bounded.py", "Nowhere", "no class named Nowhere"),
        (
            "missing.py",
            "Bounded",
            "missing.py:1: class Bounded has no method update(self, step, heard)",
        ),
        (
            "raises.py",
            "Bounded",
            "raises.py:3: RuntimeError: no agent 1",
        ),
    ];
    for (module, class, said) in cases {
        let scenario = ring(&law, "cannot", module, class, "bound = 2.0");
        let path = scenario.to_str().unwrap();
        let out = law.join("run");
        for args in [
            vec!["validate", path],
            vec!["simulate", path, "--out", out.to_str().unwrap()],
            vec!["launch", path, "--out", out.to_str().unwrap()],
        ] {
            let finished = run(&args);
            assert_eq!(finished.code(), 2, "{args:?}: {}", finished.stderr);
            assert!(
                finished.stderr.contains(said),
                "{args:?}: expected {said:?} in\n{}",
                finished.stderr
            );
            assert!(
                !out.exists(),
                "{args:?} made a run folder: nothing may start"
            );
        }
    }
}

/// A law written with numpy, as most researchers' are: importable from the interpreter Flotilla
/// embeds, in the reference and in every agent process, with the stepped launch still
/// `simulate` byte for byte.
#[test]
fn a_law_written_with_numpy_runs_in_both_loops() {
    let numpy = std::process::Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !numpy {
        eprintln!("skipped: this machine's python3 has no numpy");
        return;
    }
    let law = outside_law("py-numpy");
    std::fs::write(
        law.join("numpy_law.py"),
        "import numpy as np\n\n\nclass NumpyConsensus:\n    def __init__(self, agent, initial, params):\n        self.xi = np.array(initial, dtype=float)\n\n    def state(self):\n        return self.xi.tolist()\n\n    def update(self, step, heard):\n        if heard:\n            weights = np.array([h.weight for h in heard])\n            values = np.array([h.value for h in heard])\n            self.xi = self.xi + step.h * (weights @ (values - self.xi))\n",
    )
    .expect("write the law");
    let scenario = ring(&law, "numpy", "numpy_law.py", "NumpyConsensus", "");
    let launched = fresh_dir("py-numpy-launch");
    let simulated = fresh_dir("py-numpy-simulate");
    simulate(&scenario, &simulated, 0);
    launch(&scenario, &launched, 0);
    assert_same_run_files(&launched, &simulated);
    let disagreement = summary(&launched)["consensus"]["max_disagreement"]
        .as_f64()
        .unwrap();
    assert!(disagreement < 1e-2, "{disagreement:e}");
}

#[test]
fn an_active_virtual_environment_s_packages_are_importable() {
    let law = outside_law("py-venv");
    let venv = law.join("venv");
    let made = std::process::Command::new("python3")
        .args(["-m", "venv", "--without-pip"])
        .arg(&venv)
        .status()
        .expect("python3 -m venv");
    assert!(made.success(), "python3 -m venv failed");
    let site = std::fs::read_dir(venv.join("lib"))
        .expect("venv/lib")
        .next()
        .expect("venv/lib/pythonX.Y")
        .expect("entry")
        .path()
        .join("site-packages");
    std::fs::write(site.join("flotilla_venv_only.py"), "GAIN = 1.0\n").expect("venv module");
    std::fs::write(
        law.join("venv_law.py"),
        "import sys\nimport flotilla_venv_only\n\n\nclass Venv:\n    def __init__(self, agent, initial, params):\n        self.xi = list(initial)\n        print('prefix', sys.prefix, file=sys.stderr)\n\n    def state(self):\n        return self.xi\n\n    def update(self, step, heard):\n        for c in range(len(self.xi)):\n            self.xi[c] += step.h * flotilla_venv_only.GAIN * sum(h.weight * (h.value[c] - self.xi[c]) for h in heard)\n",
    )
    .expect("write the law");
    let scenario = ring(&law, "venv", "venv_law.py", "Venv", "");
    let path = scenario.to_str().unwrap();
    let without = run(&["validate", path]);
    assert_eq!(without.code(), 2, "importable without the venv?");
    assert!(
        without
            .stderr
            .contains("No module named 'flotilla_venv_only'")
    );
    let out = fresh_dir("py-venv-simulate");
    let finished = std::process::Command::new(flotilla())
        .args(["simulate", path, "--out", out.to_str().unwrap()])
        .env("VIRTUAL_ENV", &venv)
        .output()
        .expect("simulate");
    let stderr = String::from_utf8_lossy(&finished.stderr);
    assert_eq!(finished.status.code(), Some(0), "{stderr}");
    assert!(
        stderr.contains(&format!("prefix {}", venv.display())),
        "{stderr}"
    );
}
