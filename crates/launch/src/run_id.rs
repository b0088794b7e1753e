//! The run id: `<scenario name>-<UTC timestamp>-<4 random hex digits>`, one Zenoh key chunk.
//!
//! Every key of a run lives under `flotilla/<run-id>/` (docs/PROTOCOL.md §2), so two launches
//! sharing one router never hear each other. The timestamp makes ids sortable and readable; the
//! random suffix separates launches started in the same second.

use wire::keys::{MAX_RUN_ID_BYTES, RunId, RunIdError};

/// Longest part of the scenario name kept in a run id (the rest of the id is 22 bytes).
const MAX_NAME_BYTES: usize = MAX_RUN_ID_BYTES - 32;

/// A fresh run id for `scenario_name`, from the current time and four random hex digits.
///
/// ```
/// let id = launch::new_run_id("consensus-six")?;
/// assert!(id.as_str().starts_with("consensus-six-"));
/// # Ok::<(), wire::keys::RunIdError>(())
/// ```
pub fn new_run_id(scenario_name: &str) -> Result<RunId, RunIdError> {
    let stamp = jiff::Timestamp::now()
        .strftime("%Y%m%dT%H%M%SZ")
        .to_string();
    run_id_from_parts(scenario_name, &stamp, rand::random::<u16>())
}

/// The run id `<name>-<stamp>-<suffix as 4 hex digits>`. Characters a key chunk cannot hold
/// (`/ * $ # ?`, whitespace, control characters) become `_`, and a very long name is cut, so
/// that any scenario name gives a valid id.
pub fn run_id_from_parts(name: &str, stamp: &str, suffix: u16) -> Result<RunId, RunIdError> {
    let mut safe = String::with_capacity(name.len());
    for c in name.chars() {
        if safe.len() + c.len_utf8() > MAX_NAME_BYTES {
            break;
        }
        let reserved = matches!(c, '/' | '*' | '$' | '#' | '?');
        safe.push(if reserved || c.is_whitespace() || c.is_control() {
            '_'
        } else {
            c
        });
    }
    if safe.is_empty() {
        safe.push_str("run");
    }
    RunId::new(&format!("{safe}-{stamp}-{suffix:04x}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_joined_with_a_four_digit_hex_suffix() {
        let id = run_id_from_parts("consensus-six", "20260101T000000Z", 0x0a1f).expect("valid");
        assert_eq!(id.as_str(), "consensus-six-20260101T000000Z-0a1f");
    }

    #[test]
    fn reserved_characters_and_spaces_are_replaced() {
        let id = run_id_from_parts("a/b c*d$e#f?g\th", "T", 1).expect("valid");
        assert_eq!(id.as_str(), "a_b_c_d_e_f_g_h-T-0001");
    }

    #[test]
    fn long_and_empty_names_still_give_valid_ids() {
        let long = "x".repeat(500);
        let id = run_id_from_parts(&long, "20260101T000000Z", 0xffff).expect("valid");
        assert!(id.as_str().len() <= MAX_RUN_ID_BYTES);
        let multibyte = "ξ".repeat(200);
        assert!(run_id_from_parts(&multibyte, "20260101T000000Z", 0).is_ok());
        let empty = run_id_from_parts("", "T", 2).expect("valid");
        assert_eq!(empty.as_str(), "run-T-0002");
    }

    #[test]
    fn fresh_ids_are_valid_and_differ_in_their_suffix() {
        let ids: Vec<String> = (0..16)
            .map(|_| new_run_id("demo").expect("valid").as_str().to_owned())
            .collect();
        assert!(ids.iter().all(|id| id.starts_with("demo-")));
        let mut distinct = ids.clone();
        distinct.sort();
        distinct.dedup();
        // 16 draws of 65 536 values: all equal only if the suffix is not random.
        assert!(distinct.len() > 1, "{ids:?}");
    }
}
