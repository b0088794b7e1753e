//! The dissertation's claims about its passages, checked on a run: one list for every kind of
//! scenario, which `summary.json` reports as `claims` and the terminal summary prints.
//!
//! - A scenario selects the claims of the passage it reproduces in `[claims]`, each under the
//!   verdict it says the run gives (`scenario::ClaimCheck`); [`evaluate`] measures them from the
//!   run's samples and events (and from the runs they compare with, derived from the scenario
//!   and simulated here): the Sec. 4.2.4 claims about Figs. 4.6–4.9 in [`formation`], the
//!   Fig. 4.4 claims about instantiations on their own in [`instantiations`].
//! - A `[study]` checks the claims about its figures itself (`crate::studies`); they are the
//!   same [`Claim`]s.
//!
//! A claim is a statement (quoted where the text says it), whether it holds, the numbers behind
//! the verdict, and the verdict the scenario expects; a claim that does not come out as expected
//! is a failed `claim:<id>` check of the run.

pub mod formation;
pub mod instantiations;

use rundata::Claim;

use scenario::{ClaimCheck, ClaimSubject, Scenario};

use crate::ReferenceError;
use rundata::{Event, Sample};

/// The claims `scenario` lists in `[claims]`, checked on its run (`samples`, `events`), each
/// with the verdict the file expects.
///
/// ```
/// let text = "name = \"s\"\n[run]\nduration = 1.0\n[consensus]\ninitial = [0.0, 1.0]\n";
/// let s = scenario::Scenario::from_toml_str(text, "s.toml").unwrap();
/// assert!(reference::claims::evaluate(&s, &[], &[]).unwrap().is_empty()); // lists none
/// ```
pub fn evaluate(
    scenario: &Scenario,
    samples: &[Sample],
    events: &[Event],
) -> Result<Vec<Claim>, ReferenceError> {
    let of = |subject: ClaimSubject| -> Vec<ClaimCheck> {
        scenario
            .claims
            .iter()
            .filter(|c| c.id.subject() == subject)
            .copied()
            .collect()
    };
    let formation_checks = of(ClaimSubject::Formation);
    let mut claims = if formation_checks.is_empty() {
        Vec::new()
    } else {
        formation::evaluate(scenario, &formation_checks, samples, events)?
    };
    claims.extend(instantiations::evaluate(
        scenario,
        &of(ClaimSubject::Instantiations),
        samples,
    ));
    // In the order the file lists them.
    let position = |key: &str| scenario.claims.iter().position(|c| c.id.key() == key);
    claims.sort_by_key(|c| position(&c.id));
    Ok(claims)
}
