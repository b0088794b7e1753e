//! [`LawSet`]: what the scenario file needs to know of the laws a build registers.
//!
//! The run-level sections (`[run]`, `[topology]`, `[links]`, `[timing]`, `[[fault]]`,
//! `[expect]`, `[record]`, `[claims]`) are this crate's; every other top-level table belongs to
//! a law, and the law's module (in the `laws` crate) reads and checks it. A scenario is
//! [`crate::Scenario<L>`] for the set `L` of registered laws; the registry implements this
//! trait once for all of them.

use std::fmt;
use std::ops::Range;

use schemars::SchemaGenerator;
use serde::Serialize;
use serde::de::DeserializeOwned;
use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::Scenario;
use crate::claims::ClaimId;
use crate::error::{ScenarioError, Source};

/// The laws of a build, as the scenario file sees them (module doc).
pub trait LawSet: Sized + Clone + fmt::Debug + PartialEq + Serialize {
    /// Every top-level table a law owns (`consensus`, `vehicle`, `pattern`, …).
    fn tables() -> Vec<&'static str>;

    /// The law the file's law tables describe; `tables` holds those tables only.
    fn read(tables: &LawTables<'_, '_>) -> Result<Self, ScenarioError>;

    /// The JSON Schema properties of every law's tables, by table name.
    fn schema(generator: &mut SchemaGenerator) -> serde_json::Map<String, serde_json::Value>;

    /// The number of agents the law's own section implies (its rows of initial states), used
    /// when `[topology]` does not say.
    fn agents_hint(&self) -> Option<usize>;

    /// The law's section checked against the rest of the scenario (`scenario` holds the
    /// section as read), with the defaults that depend on it filled in.
    fn resolve(&self, scenario: &Scenario<Self>, src: &Source<'_>) -> Result<Self, ScenarioError>;

    /// Which families of `[expect]` checks the law's runs can be judged by.
    fn measures(&self) -> Measures;

    /// Whether this law can check `claim` (`[claims]`), and if not, why.
    fn check_claim(&self, claim: ClaimId) -> Result<(), String>;

    /// Why `[claims]` may not be listed at all with this law, if so.
    fn refuses_claims(&self) -> Option<String> {
        None
    }

    /// The supervisor's rhythm, for laws with one (formations).
    fn checks(&self) -> Option<Checks> {
        None
    }

    /// Whether every tick of the run gets a telemetry row (a study rebuilt from telemetry).
    fn telemetry_every_tick(&self) -> bool {
        false
    }
}

/// The supervisor's rhythm (docs/PROTOCOL.md §9.7): it checks at every `every`-th tick, and a
/// decision taken at check tick c takes effect at c + `lookahead`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Checks {
    /// C, ticks between checks, ≥ 1.
    pub every: u64,
    /// L, ticks from a decision to its effect, ≥ 1.
    pub lookahead: u64,
}

/// The family of `[expect]` checks a law's runs produce numbers for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measures {
    /// Disagreement and equilibrium of information states (`consensus_within`,
    /// `equilibrium_within`, `disagreement_above`).
    Information,
    /// Patterns, coordination and tracking of vehicles in formation (`patterns_completed`,
    /// `coordination_within`, `tracking_within`).
    Formation,
    /// Neither: the law checks its runs its own way (a worked example's claims).
    Own,
}

/// The law tables of a scenario file, as parsed, for [`LawSet::read`].
pub struct LawTables<'a, 'i> {
    entries: Vec<(
        &'a Spanned<std::borrow::Cow<'i, str>>,
        &'a Spanned<DeValue<'i>>,
    )>,
    src: &'a Source<'a>,
}

impl<'a, 'i> LawTables<'a, 'i> {
    pub(crate) fn new(
        entries: Vec<(
            &'a Spanned<std::borrow::Cow<'i, str>>,
            &'a Spanned<DeValue<'i>>,
        )>,
        src: &'a Source<'a>,
    ) -> Self {
        Self { entries, src }
    }

    /// The tables present, in file order, with where each is written.
    pub fn present(&self) -> Vec<(&str, Range<usize>)> {
        let mut present: Vec<(&str, Range<usize>)> = self
            .entries
            .iter()
            .map(|(k, v)| (k.get_ref().as_ref(), table_span(k, v)))
            .collect();
        present.sort_by_key(|(_, span)| span.start);
        present
    }

    /// Where table `name` is written, if it is.
    pub fn span(&self, name: &str) -> Option<Range<usize>> {
        self.present()
            .into_iter()
            .find(|(k, _)| *k == name)
            .map(|(_, span)| span)
    }

    /// Reads `T` from the tables named `names` (a struct whose fields are those tables).
    pub fn read<T: DeserializeOwned>(&self, names: &[&str]) -> Result<T, ScenarioError> {
        let mut table = DeTable::new();
        let mut span: Option<Range<usize>> = None;
        for (k, v) in &self.entries {
            if names.contains(&k.get_ref().as_ref()) {
                table.insert((*k).clone(), (*v).clone());
                let s = table_span(k, v);
                span = Some(span.map_or(s.clone(), |t| t.start.min(s.start)..t.end.max(s.end)));
            }
        }
        let root = Spanned::new(span.unwrap_or(0..0), table);
        T::deserialize(toml::de::Deserializer::from(root)).map_err(|e| self.src.toml_error(&e))
    }

    /// The file's source, for errors.
    pub fn source(&self) -> &Source<'a> {
        self.src
    }
}

/// Where a top-level table is written: its header (or key) onwards.
fn table_span(
    key: &Spanned<std::borrow::Cow<'_, str>>,
    value: &Spanned<DeValue<'_>>,
) -> Range<usize> {
    let (k, v) = (key.span(), value.span());
    k.start.min(v.start)..k.end.max(v.end)
}
