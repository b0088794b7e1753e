//! The Flotilla scenario file: the run-level sections, the values that check themselves, the
//! errors that point at `file:line:column`, and the machinery every law's section uses.
//!
//! [`Scenario::from_toml_str`] turns the text of a scenario file into a validated
//! [`Scenario`] (every default filled in, graphs built), or a [`ScenarioError`] that names the
//! file, line and column and says what was expected; [`Scenario::to_resolved_toml`] writes it
//! back in the same schema, and [`Scenario::json_schema`] describes that schema for editors.
//! What the agents run is a law's, read through [`LawSet`] (the `laws` crate registers them).
//!
//! Pure: this crate parses text and never opens files; the binary reads them.

mod at;
pub mod check;
mod claims;
mod document;
mod error;
mod law_set;
mod meaning;
mod schema;
mod sections;
mod value;

pub use at::At;
pub use claims::{ClaimCheck, ClaimId, ClaimSubject, Claims, FormationCase};
pub use document::{MAX_SCENARIO_BYTES, Scenario};
pub use error::{Invalid, ScenarioError, Source};
pub use law_set::{Checks, LawSet, LawTables, Measures};
pub use schema::properties_of;
pub use sections::*;
pub use value::{
    AboveHalf, Checked, Count, EdgeWeight, Finite, Fixed, Fraction, Given, NoMore, NonNegative,
    Number, NumberOr, Numbers, OneOrList, OpenUnit, Positive, Probability, WholeNumber,
};
