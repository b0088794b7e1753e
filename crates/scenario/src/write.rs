//! The resolved scenario written back as TOML, every default filled in, in the file's schema.
//!
//! Parsing the output again gives an equal [`Scenario`]. A single graph is written as an
//! adjacency matrix (row = receiver) up to [`ADJACENCY_MAX_AGENTS`] agents and as an edge list
//! above; the graphs of a switching set are always edge lists.

use std::fmt::Write as _;

use control::links::{Delay, LinkModel};
use topology::{Digraph, Switching};

use crate::model::{FaultKind, Heal, Mode, Scenario, Scheme};

mod formation;
mod study;
mod uavs;

/// Largest N for which graphs are written as matrices rather than edge lists.
pub(crate) const ADJACENCY_MAX_AGENTS: usize = 10;

impl Scenario {
    /// The scenario as TOML with every default filled in (what `flotilla validate` prints and
    /// the run folder keeps as `scenario.toml`). Parsing it again gives an equal scenario.
    ///
    /// ```
    /// use scenario::Scenario;
    /// let text = "name = \"pair\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
    /// let s = Scenario::from_toml_str(text, "pair.toml").unwrap();
    /// let resolved = s.to_resolved_toml();
    /// assert!(resolved.contains("dt = 0.01"));
    /// assert_eq!(Scenario::from_toml_str(&resolved, "resolved.toml").unwrap(), s);
    /// ```
    pub fn to_resolved_toml(&self) -> String {
        let mut out = String::new();
        let o = &mut out;
        line(
            o,
            "# Resolved scenario: every default filled in (docs/SCENARIOS.md).",
        );
        line(o, &format!("name = {}", string(&self.name)));
        if let Some(d) = &self.description {
            line(o, &format!("description = {}", string(d)));
        }

        line(o, "\n[run]");
        let mode = match self.run.mode {
            Mode::Stepped => "stepped",
            Mode::Wall => "wall",
        };
        line(o, &format!("mode = \"{mode}\""));
        line(o, &format!("dt = {}", num(self.run.dt)));
        line(o, &format!("duration = {}", num(self.run.duration)));
        line(o, &format!("seed = {}", self.run.seed));
        line(o, &format!("time_scale = {}", num(self.run.time_scale)));

        // A study runs in one process: it has no graph, links or per-agent timing.
        if self.study.is_none() {
            self.write_topology(o);
            self.write_links(o);

            line(o, "\n[timing]");
            line(
                o,
                &format!("periods = {}", per_agent(&self.timing.periods_secs)),
            );
            line(
                o,
                &format!(
                    "start_offsets = {}",
                    per_agent(&self.timing.start_offsets_secs)
                ),
            );
        }

        if let Some(c) = &self.consensus {
            line(o, "\n[consensus]");
            match c.scheme {
                Scheme::Continuous => {
                    line(o, "scheme = \"continuous\"");
                    line(o, &format!("gamma = {}", num(c.gamma)));
                }
                Scheme::Discrete => {
                    line(o, "scheme = \"discrete\"");
                    line(o, &format!("self_weight = {}", num(c.self_weight)));
                }
            }
            if c.components() == 1 {
                let xs: Vec<f64> = c.initial.iter().map(|r| r[0]).collect();
                line(o, &format!("initial = {}", list(&xs)));
            } else {
                line(o, "initial = [");
                for row in &c.initial {
                    line(o, &format!("  {},", list(row)));
                }
                line(o, "]");
            }
            if let Some(input) = &c.input {
                let parts: Vec<String> = input.iter().map(|f| string(f.source())).collect();
                line(o, &format!("input = [{}]", parts.join(", ")));
            }
        }

        if let Some(u) = &self.uavs {
            uavs::write(o, u);
        }

        if let Some(f) = &self.formation {
            formation::write(o, f, self.run.dt);
        }

        if let Some(study) = &self.study {
            study::write(o, study);
        }

        let e = &self.expect;
        // A study has no [expect] (its claims are its checks).
        if self.study.is_none() {
            line(o, "\n[expect]");
            let no_formation_checks = self.formation.as_ref().is_none_or(|f| f.expect.is_empty());
            if *e == crate::model::Expect::default() && no_formation_checks {
                line(o, "# no self-checks");
            }
        }
        let checks = [
            ("consensus_within", e.consensus_within),
            ("equilibrium_within", e.equilibrium_within),
            ("disagreement_above", e.disagreement_above),
            ("detection_within", e.detection_within_secs),
        ];
        for (key, v) in checks {
            if let Some(v) = v {
                line(o, &format!("{key} = {}", num(v)));
            }
        }
        if let Some(k) = e.agents_alive {
            line(o, &format!("agents_alive = {k}"));
        }
        if let Some(f) = &self.formation {
            formation::write_expect(o, &f.expect);
        }

        line(o, "\n[record]");
        line(o, &format!("every = {}", self.record.every));

        for f in &self.faults {
            line(o, "\n[[fault]]");
            match f.kind {
                FaultKind::Kill(i) => line(o, &format!("kind = \"kill\"\nagent = {}", i + 1)),
                FaultKind::Restart(i) => line(o, &format!("kind = \"restart\"\nagent = {}", i + 1)),
                FaultKind::KillSupervisor => line(o, "kind = \"kill-supervisor\""),
                FaultKind::RestartSupervisor => line(o, "kind = \"restart-supervisor\""),
            }
            line(o, &format!("at = {}", num(f.at)));
        }
        out
    }

    fn write_topology(&self, o: &mut String) {
        let t = &self.topology;
        line(o, "\n[topology]");
        line(o, &format!("agents = {}", t.agents));
        let heal = match t.heal {
            Heal::Bypass => "bypass",
            Heal::None => "none",
        };
        line(o, &format!("heal = \"{heal}\""));
        if t.graphs.len() == 1 && t.switching == Switching::Fixed {
            line(o, &graph_keys(&t.graphs[0]));
            return;
        }
        line(o, "graphs = [");
        for g in &t.graphs {
            line(o, &format!("  {{ {} }},", edge_list(g)));
        }
        line(o, "]");
        let sw = match &t.switching {
            Switching::Fixed => None,
            Switching::Random { dwell } => {
                Some(format!("{{ mode = \"random\", dwell = {} }}", list(dwell)))
            }
            Switching::Cycle { dwell } => {
                Some(format!("{{ mode = \"cycle\", dwell = {} }}", list(dwell)))
            }
            Switching::Schedule { at, sequence } => {
                let seq: Vec<String> = sequence.iter().map(|k| (k + 1).to_string()).collect();
                Some(format!(
                    "{{ mode = \"schedule\", at = {}, sequence = [{}] }}",
                    list(at),
                    seq.join(", ")
                ))
            }
        };
        if let Some(sw) = sw {
            line(o, &format!("switching = {sw}"));
        }
    }

    fn write_links(&self, o: &mut String) {
        line(o, "\n[links]");
        link_keys(o, &self.links.default);
        for (link, model) in &self.links.overrides {
            line(o, "\n[[links.override]]");
            line(
                o,
                &format!("from = {}\nto = {}", link.from + 1, link.to + 1),
            );
            link_keys(o, model);
        }
    }
}

/// The keys of one graph written directly in `[topology]`: an adjacency matrix (row =
/// receiver) for small N, an edge list above.
fn graph_keys(g: &Digraph) -> String {
    let n = g.agents();
    if n > ADJACENCY_MAX_AGENTS {
        return edge_list(g);
    }
    let rows: Vec<String> = (0..n)
        .map(|to| {
            let row: Vec<f64> = (0..n)
                .map(|from| g.weight(from, to).unwrap_or(0.0))
                .collect();
            format!("  {},", list(&row))
        })
        .collect();
    format!("adjacency = [\n{}\n]", rows.join("\n"))
}

/// `edges = [[from, to, weight], …]`, 1-based, on one line (as inline tables require).
fn edge_list(g: &Digraph) -> String {
    let edges: Vec<String> = g
        .edges()
        .iter()
        .map(|e| format!("[{}, {}, {}]", e.from + 1, e.to + 1, num(e.weight)))
        .collect();
    format!("edges = [{}]", edges.join(", "))
}

fn link_keys(o: &mut String, m: &LinkModel) {
    line(o, &format!("dropout = {}", num(m.dropout)));
    match m.delay {
        Delay::Fixed { secs } => line(o, &format!("delay = {}", num(secs))),
        Delay::Uniform { min_secs, max_secs } => line(
            o,
            &format!(
                "delay = {{ min = {}, max = {} }}",
                num(min_secs),
                num(max_secs)
            ),
        ),
    }
    line(o, &format!("jitter = {}", num(m.jitter_secs)));
    line(o, &format!("noise = {}", num(m.noise_std)));
}

/// One number for all agents when they agree, else the list.
fn per_agent(values: &[f64]) -> String {
    match values.first() {
        Some(&first) if values.iter().all(|&v| v == first) => num(first),
        _ => list(values),
    }
}

fn line(o: &mut String, s: &str) {
    let _ = writeln!(o, "{s}");
}

/// A finite f64 in TOML: Rust's shortest round-trip form (`0.1`, `40.0`, `1e-9`).
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn list(xs: &[f64]) -> String {
    let parts: Vec<String> = xs.iter().map(|&x| num(x)).collect();
    format!("[{}]", parts.join(", "))
}

/// A TOML basic string with escapes.
fn string(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}
