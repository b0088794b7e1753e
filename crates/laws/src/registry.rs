//! The registry's machinery: [`laws!`] makes, from the list of law types, the one enum of
//! what a scenario's agents run and its [`LawSet`](scenario::LawSet); [`choose`] decides which
//! law a file's tables describe.

use std::ops::Range;

use scenario::{LawTables, ScenarioError};

/// One registered law, for [`choose`]: its tables, how it is read, and its orphan message.
pub(crate) struct Candidate<L> {
    /// Its tables; the first names it.
    pub tables: &'static [&'static str],
    /// Reads it.
    pub read: fn(&LawTables<'_, '_>) -> Result<L, ScenarioError>,
    /// Why one of its tables needs the first.
    pub orphan: fn(&str, &[&str]) -> String,
}

/// The law the file's law tables describe (in registry order where several could):
///
/// 1. the laws whose first table is present are the candidates;
/// 2. a table that belongs to no candidate is refused where it is written, saying what it
///    needs;
/// 3. of the candidates that own every table present, the one with the fewest tables is read;
/// 4. otherwise two laws' tables are present: refused at the second.
pub(crate) fn choose<L>(
    tables: &LawTables<'_, '_>,
    candidates: &[Candidate<L>],
) -> Result<L, ScenarioError> {
    let src = tables.source();
    let present = tables.present();
    if present.is_empty() {
        return Err(src.error(
            0..0,
            "missing section [consensus]: a scenario says what its agents run, e.g. [consensus] initial = [[0.1], [0.2]] (or spacecraft in [vehicle], or a worked example in [study])",
        ));
    }
    let names: Vec<&str> = present.iter().map(|(name, _)| *name).collect();
    let named: Vec<&Candidate<L>> = candidates
        .iter()
        .filter(|c| names.contains(&c.tables[0]))
        .collect();
    for (table, span) in &present {
        if named.iter().any(|c| c.tables.contains(table)) {
            continue;
        }
        if let Some(owner) = candidates.iter().find(|c| c.tables.contains(table)) {
            let others: Vec<&str> = names.iter().copied().filter(|n| n != table).collect();
            return Err(src.error(span.clone(), (owner.orphan)(table, &others)));
        }
    }
    let covering = named
        .iter()
        .filter(|c| names.iter().all(|n| c.tables.contains(n)))
        .min_by_key(|c| c.tables.len());
    if let Some(law) = covering {
        return (law.read)(tables);
    }
    let first = named.first().map_or("", |c| c.tables[0]);
    let second = named.iter().map(|c| c.tables[0]).find(|t| *t != first);
    let span: Range<usize> = second.and_then(|t| tables.span(t)).unwrap_or(0..0);
    Err(src.error(
        span,
        format!(
            "a scenario has one agent section, but this one has [{first}] and [{}]: keep one of them",
            second.unwrap_or_default()
        ),
    ))
}

/// The registry: `laws! { Variant => module::Type, … }` declares each law's module
/// (`src/<module>.rs` or `src/<module>/mod.rs`) and makes [`crate::AnyLaw`], one variant per
/// law, with its `LawSet` (the scenario file's view) and [`crate::AnyLaw::spec`] (everyone
/// else's). Registering a law is one line of the list in `lib.rs`.
macro_rules! laws {
    ($($variant:ident => $module:ident :: $ty:ident),* $(,)?) => {
        $(pub mod $module;)*
        $crate::registry::laws!(@enum $($variant => $module::$ty),*);
    };
    (@enum $($variant:ident => $law:ty),*) => {
        /// What a scenario's agents run: one of the registered laws, with its section as the
        /// file gives it and every default filled in.
        #[derive(Debug, Clone, PartialEq, serde::Serialize)]
        #[serde(untagged)]
        pub enum AnyLaw {
            $(
                #[doc = concat!("`", stringify!($law), "`.")]
                $variant($law),
            )*
        }

        impl AnyLaw {
            /// What the rest of Flotilla asks of the law.
            pub fn spec(&self) -> &dyn $crate::LawSpec {
                match self {
                    $(AnyLaw::$variant(law) => law,)*
                }
            }
        }

        impl scenario::LawSet for AnyLaw {
            fn tables() -> Vec<&'static str> {
                let mut tables: Vec<&'static str> = Vec::new();
                $(tables.extend(<$law as $crate::Tables>::TABLES);)*
                let mut seen = std::collections::HashSet::new();
                tables.retain(|t| seen.insert(*t));
                tables
            }

            fn read(tables: &scenario::LawTables<'_, '_>) -> Result<Self, scenario::ScenarioError> {
                let candidates = [
                    $($crate::registry::Candidate {
                        tables: <$law as $crate::Tables>::TABLES,
                        read: |t| <$law as $crate::Tables>::read(t).map(AnyLaw::$variant),
                        orphan: <$law as $crate::Tables>::orphan,
                    },)*
                ];
                $crate::registry::choose(tables, &candidates)
            }

            fn schema(
                generator: &mut schemars::SchemaGenerator,
            ) -> serde_json::Map<String, serde_json::Value> {
                let mut properties = serde_json::Map::new();
                $(properties.extend(scenario::properties_of::<$law>(generator));)*
                properties
            }

            fn agents_hint(&self) -> Option<usize> {
                self.spec().agents_hint()
            }

            fn resolve(
                &self,
                scenario: &$crate::Scenario,
                src: &scenario::Source<'_>,
            ) -> Result<Self, scenario::ScenarioError> {
                match self {
                    $(AnyLaw::$variant(law) => {
                        <$law as $crate::Tables>::resolve(law, scenario, src).map(AnyLaw::$variant)
                    })*
                }
            }

            fn measures(&self) -> scenario::Measures {
                self.spec().measures()
            }

            fn check_claim(&self, claim: scenario::ClaimId) -> Result<(), String> {
                self.spec().check_claim(claim)
            }

            fn refuses_claims(&self) -> Option<String> {
                self.spec().refuses_claims()
            }

            fn checks(&self) -> Option<scenario::Checks> {
                self.spec().sequencer().map(|s| scenario::Checks {
                    every: s.check_every_ticks.max(1),
                    lookahead: s.lookahead_ticks.max(1),
                })
            }

            fn telemetry_every_tick(&self) -> bool {
                self.spec().telemetry_every_tick()
            }
        }
    };
}

pub(crate) use laws;
