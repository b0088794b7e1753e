//! `flotilla schema`: the JSON Schema of a scenario file, generated from the section types and
//! their doc comments (`docs/scenario.schema.json` is this output; editors that read Taplo's
//! `#:schema` line complete keys and show each key's doc with it).

use crate::exit::{Failure, Outcome};

/// Prints the schema to stdout.
pub fn run() -> Result<Outcome, Failure> {
    crate::out::write(format_args!("{}", laws::schema_text()))?;
    Ok(Outcome::Done)
}
