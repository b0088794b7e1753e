//! [`Scenario`]: a scenario file read, checked and resolved — and written back.
//!
//! One set of types for the file and for the resolved scenario: each section is a serde type
//! whose fields check themselves as they are read ([`crate::value`]) and whose defaults serde
//! fills; what needs other keys is each section's `resolve` (which also fills in the defaults
//! that depend on them, such as the number of agents); the resolved scenario is written back
//! by `Serialize`. The law tables — every top-level table that is not a run-level section —
//! are read and checked by the registered laws ([`LawSet`]).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use toml::de::DeTable;

use crate::at::At;
use crate::claims::Claims;
use crate::error::{Invalid, ScenarioError, Source};
use crate::law_set::{LawSet, LawTables};
use crate::sections::{Chaos, Expect, Fault, Links, Record, Run, Timing, Topology, faults};

/// The largest scenario text [`Scenario::from_toml_str`] parses: 4 MiB. Parsing holds several
/// times the text's size (every value with its place in the file), so the bound keeps a
/// scenario's memory far below a gigabyte. The largest shipped scenario, the staggered
/// 1,000-agent ring, is 11 kB, and its resolved form 50 kB; a ring of
/// [`MAX_AGENTS`](crate::MAX_AGENTS) resolves to well under a megabyte.
pub const MAX_SCENARIO_BYTES: usize = 4 * 1024 * 1024;

/// A validated scenario, every default filled in (module doc). `L` is the set of laws the
/// build registers; the rest of Flotilla uses `laws::Scenario`.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario<L> {
    /// The scenario's name, used for run folders and the run id.
    pub name: String,
    /// Optional free text.
    pub description: Option<String>,
    /// `[run]`: time base, mode, seed.
    pub run: Run,
    /// `[topology]`: the graph or the switching set.
    pub topology: Topology,
    /// `[links]`: impairments per directed link.
    pub links: Links,
    /// `[timing]`: per-agent control periods and start offsets.
    pub timing: Timing,
    /// What the agents run: the law and its tables.
    pub law: L,
    /// `[[fault]]`: the fault schedule, sorted by time — the file's entries and those its
    /// `[chaos]` expands into (the scenario keeps no `[chaos]`: its resolved form holds the
    /// faults it made).
    pub faults: Vec<At<Fault>>,
    /// `[expect]`: self-checks.
    pub expect: Expect,
    /// `[record]`: what the run folder keeps.
    pub record: Record,
    /// `[claims]`: the text's claims the run checks.
    pub claims: Claims,
}

/// The run-level part of the file, as serde reads it (the law's tables are read by the law).
#[derive(Debug, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
struct RunLevel {
    /// The scenario's name: letters, digits, '-', '_' and '.' (it names the run folder and is
    /// part of every key expression of the run).
    name: At<Name>,
    /// Free text about the scenario.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    description: Option<String>,
    /// How time passes in the run.
    run: At<Run>,
    /// Who listens to whom.
    #[serde(default)]
    topology: Option<At<Topology>>,
    /// The impairments of the links.
    #[serde(default)]
    links: Option<Links>,
    /// When each agent updates.
    #[serde(default)]
    timing: Option<Timing>,
    /// The fault schedule: kills and restarts of agents and the supervisor.
    #[serde(rename = "fault", default, skip_serializing_if = "Vec::is_empty")]
    faults: Vec<At<Fault>>,
    /// Random faults at given rates, expanded from a seed into `[[fault]]` entries (the
    /// resolved scenario holds those and no `[chaos]`).
    #[serde(default)]
    chaos: Option<At<Chaos>>,
    /// The run's self-checks; a failed one makes the run exit 1.
    #[serde(default)]
    expect: Option<Expect>,
    /// What the run folder keeps.
    #[serde(default)]
    record: Option<At<Record>>,
    /// The dissertation's claims the run checks.
    #[serde(default)]
    claims: Option<At<Claims>>,
}

/// A scenario name: letters, digits, '-', '_' and '.' only.
#[derive(Debug, Clone, PartialEq, Serialize, JsonSchema)]
#[serde(transparent)]
#[schemars(transparent)]
struct Name(#[schemars(regex(pattern = r"^[A-Za-z0-9._-]+$"))] String);

impl<'de> Deserialize<'de> for Name {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let text = String::deserialize(d)?;
        let fine = !text.is_empty()
            && text
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.'));
        if fine {
            Ok(Name(text))
        } else {
            Err(serde::de::Error::custom(Invalid::value(
                format!("{text:?}"),
                "is not usable: expected letters, digits, '-', '_' or '.' only (it names the run folder and the run id)",
            )))
        }
    }
}

/// The keys of the run-level part, in the order the file is written.
const RUN_LEVEL: [&str; 11] = [
    "name",
    "description",
    "run",
    "topology",
    "links",
    "timing",
    "fault",
    "chaos",
    "expect",
    "record",
    "claims",
];

impl<L: LawSet> Scenario<L> {
    /// Parses and validates a scenario written in TOML. `file_name` only labels errors
    /// (`file:line:column: message`); nothing is read from disk.
    pub fn from_toml_str(text: &str, file_name: &str) -> Result<Self, ScenarioError> {
        Self::parse(Source::new(file_name, text, Self::json_schema), text)
    }

    /// [`Scenario::from_toml_str`] for a file whose folder is `dir`: the paths the file gives
    /// (a Python law's module) are relative to it, and the resolved scenario names them joined
    /// to it (absolute when `dir` is), so that it reads the same from anywhere. `file_name`
    /// only labels errors.
    pub fn from_toml_str_in(
        text: &str,
        file_name: &str,
        dir: &std::path::Path,
    ) -> Result<Self, ScenarioError> {
        Self::parse(
            Source::new(file_name, text, Self::json_schema).in_dir(dir),
            text,
        )
    }

    fn parse(src: Source<'_>, text: &str) -> Result<Self, ScenarioError> {
        if text.len() > MAX_SCENARIO_BYTES {
            return Err(src.error(
                0..0,
                format!(
                    "the scenario is {} bytes, more than the {MAX_SCENARIO_BYTES} (4 MiB) a scenario may have (scenario::MAX_SCENARIO_BYTES)",
                    text.len()
                ),
            ));
        }
        let root = DeTable::parse(text).map_err(|e| src.toml_error(&e))?;
        let tables = L::tables();
        let mut run_level = DeTable::new();
        let mut law_entries = Vec::new();
        for (key, value) in root.get_ref() {
            let name = key.get_ref().as_ref();
            if RUN_LEVEL.contains(&name) {
                run_level.insert(key.clone(), value.clone());
            } else if tables.contains(&name) {
                law_entries.push((key, value));
            } else {
                let mut allowed: Vec<String> = RUN_LEVEL
                    .iter()
                    .chain(&tables)
                    .map(|k| format!("`{k}`"))
                    .collect();
                allowed.dedup();
                return Err(src.error(
                    key.span(),
                    format!(
                        "unknown key `{name}`: the keys allowed here are {}",
                        allowed.join(", ")
                    ),
                ));
            }
        }
        if !run_level.contains_key("run") {
            return Err(src.error(
                0..0,
                "missing section [run]: every scenario needs at least `[run]` with `duration = seconds`",
            ));
        }
        let raw = RunLevel::deserialize(toml::de::Deserializer::from(toml::Spanned::new(
            root.span(),
            run_level,
        )))
        .map_err(|e| src.toml_error(&e))?;
        let law = L::read(&LawTables::new(law_entries, &src))?;
        resolve(raw, law, &src)
    }

    /// The resolved scenario as TOML, in the same schema: every default filled in; parsing it
    /// gives back an equal scenario.
    pub fn to_resolved_toml(&self) -> String {
        let body = toml::to_string(self).unwrap_or_else(|e| {
            // Invariant: every section serializes (plain numbers, strings, lists and tables).
            unreachable!("the resolved scenario does not serialize: {e}")
        });
        format!(
            "# Resolved scenario: every default filled in (docs/SCENARIOS.md).\n{}",
            one_row_per_line(&body)
        )
    }

    /// The JSON Schema of a scenario file (JSON Schema draft 7), generated from the section
    /// types and their doc comments: what `flotilla schema` prints, for editors.
    pub fn json_schema() -> serde_json::Value {
        crate::schema::of::<RunLevel, L>()
    }

    /// A partial scenario, for a law's checks of its own section before it is resolved.
    pub fn with_law<M>(&self, law: M) -> Scenario<M> {
        Scenario {
            name: self.name.clone(),
            description: self.description.clone(),
            run: self.run.clone(),
            topology: self.topology.clone(),
            links: self.links.clone(),
            timing: self.timing.clone(),
            law,
            faults: self.faults.clone(),
            expect: self.expect.clone(),
            record: self.record.clone(),
            claims: self.claims.clone(),
        }
    }

    /// The uniform link delay in whole ticks (`[links] delay = d·dt` on every link, no jitter),
    /// rounded as the reception rule rounds it; `None` when delays are random or differ.
    pub fn uniform_delay_ticks(&self) -> Option<u64> {
        let secs = self.links.uniform_fixed_delay_secs()?;
        Some((secs / self.run.dt()).round().max(0.0) as u64)
    }
}

/// From the file's sections to the scenario: each run-level section resolved in the order
/// the number of agents needs, then the law's own checks.
fn resolve<L: LawSet>(raw: RunLevel, law: L, src: &Source) -> Result<Scenario<L>, ScenarioError> {
    let run = raw.run.into_inner();
    run.validate(src)?;
    let topology_span = raw.topology.as_ref().map_or(0..0, At::span);
    let topology = raw
        .topology
        .map_or_else(Topology::default, At::into_inner)
        .resolve(topology_span, law.agents_hint(), &run, src)?;
    let n = topology.agents();
    let links = raw.links.unwrap_or_default().resolve(n, src)?;
    let timing = raw.timing.unwrap_or_default().resolve(n, &run, src)?;
    let mut faults = faults::resolve(raw.faults, n, &run, src)?;
    if let Some(chaos) = &raw.chaos {
        faults.extend(chaos.expand(n, &run, &faults, src)?);
        faults = faults::resolve(faults, n, &run, src)?;
    }
    let expect = raw.expect.unwrap_or_default();
    expect.validate(&topology, src)?;
    let record = raw.record.map_or_else(Record::default, At::into_inner);
    // The telemetry-size error points at `[record] every`, else at `duration`.
    let every_span = record.every.span();
    let span = if every_span == (0..0) {
        run.duration.span()
    } else {
        every_span
    };
    run.check_telemetry(n, record.every(), span, src)?;
    let (claims_span, claims) = raw.claims.map_or_else(
        || (None, Claims::default()),
        |c| (Some(c.span()), c.into_inner()),
    );
    let partial = Scenario {
        name: raw.name.into_inner().0,
        description: raw.description,
        run,
        topology,
        links,
        timing,
        law,
        faults,
        expect,
        record,
        claims: Claims::default(),
    };
    let law = partial.law.resolve(&partial, src)?;
    partial.expect.check_measures(law.measures(), src)?;
    let claims = claims.resolve(
        claims_span,
        law.refuses_claims(),
        |id| law.check_claim(id),
        src,
    )?;
    Ok(Scenario {
        law,
        claims,
        ..partial
    })
}

/// Lists of numeric rows (`adjacency`, `initial`, …) written one row per line.
fn one_row_per_line(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let rows = line.split_once(" = [[").and_then(|(key, rest)| {
            let inner = rest.strip_suffix("]]")?;
            let numeric = inner
                .chars()
                .all(|c| c.is_ascii_digit() || " .,-+e[]".contains(c));
            (numeric && !key.contains(['"', '{', '['])).then_some((key, inner))
        });
        match rows {
            Some((key, inner)) => {
                out.push_str(key);
                out.push_str(" = [\n");
                for row in inner.split("], [") {
                    out.push_str(&format!("  [{row}],\n"));
                }
                out.push_str("]\n");
            }
            None => {
                out.push_str(line);
                out.push('\n');
            }
        }
    }
    out
}

impl<L: Serialize> Serialize for Scenario<L> {
    /// The resolved scenario in the file's schema and order: the run-level sections, the law's
    /// tables after `[timing]`, then `[[fault]]`, `[expect]`, `[record]` and `[claims]`.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{Error, SerializeMap};
        let law = toml::Table::try_from(&self.law).map_err(S::Error::custom)?;
        let mut map = s.serialize_map(None)?;
        map.serialize_entry("name", &self.name)?;
        if let Some(d) = &self.description {
            map.serialize_entry("description", d)?;
        }
        map.serialize_entry("run", &self.run)?;
        map.serialize_entry("topology", &self.topology)?;
        map.serialize_entry("links", &self.links)?;
        map.serialize_entry("timing", &self.timing)?;
        for (key, value) in &law {
            map.serialize_entry(key, value)?;
        }
        if !self.faults.is_empty() {
            map.serialize_entry("fault", &self.faults)?;
        }
        if self.expect != Expect::default() {
            map.serialize_entry("expect", &self.expect)?;
        }
        map.serialize_entry("record", &self.record)?;
        if self.claims != Claims::default() {
            map.serialize_entry("claims", &self.claims)?;
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::one_row_per_line;

    #[test]
    fn lists_of_numeric_rows_get_one_row_per_line_and_nothing_else_changes() {
        let text = "adjacency = [[0.0, 1.5], [2.0, 0.0]]\nname = \"a = [[1]]\"\nx = [1.0, 2.0]\n";
        assert_eq!(
            one_row_per_line(text),
            "adjacency = [\n  [0.0, 1.5],\n  [2.0, 0.0],\n]\nname = \"a = [[1]]\"\nx = [1.0, 2.0]\n"
        );
        let parsed: toml::Table = toml::from_str(&one_row_per_line(text)).unwrap();
        assert_eq!(parsed, toml::from_str::<toml::Table>(text).unwrap());
    }
}
