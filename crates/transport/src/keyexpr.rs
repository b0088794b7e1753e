//! The subset of Zenoh key expressions Flotilla uses: chunks separated by `/`, where a chunk is
//! a literal, `*` (exactly one chunk) or `**` (zero or more chunks).
//!
//! [`check_key_expr`] accepts only what Zenoh accepts as a canonical key expression of this
//! subset, so that a key working with [`MemoryTransport`](crate::MemoryTransport) also works
//! with [`ZenohTransport`](crate::ZenohTransport). [`intersects`] is Zenoh's intersection for
//! this subset, verbatim chunks included: a chunk that starts with `@` is matched only by the
//! same chunk, never by `*` or `**`.

/// Why a key expression is refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyExprError {
    /// Empty expression.
    #[error("the key expression is empty")]
    Empty,
    /// Empty chunk: leading, trailing or doubled `/`.
    #[error("empty chunk (leading, trailing or doubled `/`)")]
    EmptyChunk,
    /// A reserved character (`#`, `?`, `$`) or a `*` inside a literal chunk.
    #[error("reserved character {0:?}; chunks are literals, `*` or `**`")]
    Reserved(char),
    /// A wildcard where a concrete key is required (publishers, tokens, queryables).
    #[error("wildcard in a key that must be concrete")]
    Wildcard,
    /// `**/**` or `**/*`: Zenoh requires the canonical forms `**` and `*/**`.
    #[error("non-canonical wildcard sequence; write `**` for `**/**` and `*/**` for `**/*`")]
    NotCanonical,
}

/// Checks a key expression; with `concrete`, wildcards are refused.
///
/// ```
/// use transport::check_key_expr;
/// assert!(check_key_expr("flotilla/r/state/*", false).is_ok());
/// assert!(check_key_expr("flotilla/r/state/*", true).is_err());
/// assert!(check_key_expr("flotilla//state", false).is_err());
/// ```
pub fn check_key_expr(key_expr: &str, concrete: bool) -> Result<(), KeyExprError> {
    if key_expr.is_empty() {
        return Err(KeyExprError::Empty);
    }
    let mut previous: Option<&str> = None;
    for chunk in key_expr.split('/') {
        if chunk.is_empty() {
            return Err(KeyExprError::EmptyChunk);
        }
        let wildcard = chunk == "*" || chunk == "**";
        if wildcard && concrete {
            return Err(KeyExprError::Wildcard);
        }
        if !wildcard && let Some(c) = chunk.chars().find(|c| matches!(c, '#' | '?' | '$' | '*')) {
            return Err(KeyExprError::Reserved(c));
        }
        if previous == Some("**") && wildcard {
            return Err(KeyExprError::NotCanonical);
        }
        previous = Some(chunk);
    }
    Ok(())
}

/// Whether two key expressions of this subset have a key in common (Zenoh's intersection).
///
/// ```
/// use transport::intersects;
/// assert!(intersects("a/*/c", "a/b/c"));
/// assert!(intersects("a/**", "a"));
/// assert!(intersects("a/**/z", "a/*/y/z"));
/// assert!(!intersects("a/*", "a/b/c"));
/// assert!(!intersects("a/**", "a/@v/c"));
/// assert!(intersects("a/@v/**", "a/@v/c"));
/// ```
pub fn intersects(left: &str, right: &str) -> bool {
    let left: Vec<&str> = left.split('/').collect();
    let right: Vec<&str> = right.split('/').collect();
    chunks_intersect(&left, &right)
}

/// Whether a chunk is verbatim: only the same chunk matches it.
fn verbatim(chunk: &str) -> bool {
    chunk.starts_with('@')
}

fn chunks_intersect(left: &[&str], right: &[&str]) -> bool {
    match (left.split_first(), right.split_first()) {
        (None, None) => true,
        (Some((&"**", left_rest)), _) => {
            chunks_intersect(left_rest, right)
                || right
                    .split_first()
                    .is_some_and(|(r, _)| !verbatim(r) && chunks_intersect(left, &right[1..]))
        }
        (_, Some((&"**", right_rest))) => {
            chunks_intersect(left, right_rest)
                || left
                    .split_first()
                    .is_some_and(|(l, _)| !verbatim(l) && chunks_intersect(&left[1..], right))
        }
        (Some((l, left_rest)), Some((r, right_rest))) => {
            let chunk_matches =
                l == r || ((*l == "*" || *r == "*") && !verbatim(l) && !verbatim(r));
            chunk_matches && chunks_intersect(left_rest, right_rest)
        }
        (None, Some(_)) | (Some(_), None) => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn single_star_matches_exactly_one_chunk() {
        assert!(intersects("flotilla/r/state/*", "flotilla/r/state/3"));
        assert!(!intersects("flotilla/r/state/*", "flotilla/r/state"));
        assert!(!intersects("flotilla/r/state/*", "flotilla/r/state/3/x"));
        assert!(!intersects("flotilla/r/state/*", "flotilla/r/status/3"));
    }

    #[test]
    fn double_star_matches_any_number_of_chunks() {
        for key in ["flotilla/r", "flotilla/r/a", "flotilla/r/a/b/c"] {
            assert!(intersects("flotilla/r/**", key), "{key}");
        }
        assert!(!intersects("flotilla/r/**", "flotilla/q/a"));
        assert!(intersects("**", "anything/at/all"));
        assert!(intersects("a/**/z", "a/z"));
        assert!(!intersects("a/**/z", "a/b/y"));
    }

    #[test]
    fn wildcards_never_match_a_verbatim_chunk() {
        assert!(!intersects("flotilla/**", "flotilla/r/@members/state/3"));
        assert!(!intersects("**", "flotilla/r/@members/state/3"));
        assert!(!intersects(
            "flotilla/*/*/state/3",
            "flotilla/r/@members/state/3"
        ));
        assert!(intersects(
            "flotilla/*/@members/state/*",
            "flotilla/r/@members/state/3"
        ));
        assert!(intersects(
            "flotilla/r/@members/**",
            "flotilla/r/@members/state/3"
        ));
        assert!(!intersects(
            "flotilla/r/@members/**",
            "flotilla/r/@other/state/3"
        ));
        assert!(intersects("flotilla/**", "flotilla/r/watch/telemetry"));
    }

    #[test]
    fn wildcards_on_both_sides_intersect() {
        assert!(intersects("a/*/c", "a/b/*"));
        assert!(intersects("a/**", "*/b"));
        assert!(!intersects("a/*", "b/**"));
    }

    #[test]
    fn checks_refuse_what_zenoh_refuses() {
        assert_eq!(check_key_expr("", false), Err(KeyExprError::Empty));
        assert_eq!(check_key_expr("/a", false), Err(KeyExprError::EmptyChunk));
        assert_eq!(check_key_expr("a/", false), Err(KeyExprError::EmptyChunk));
        assert_eq!(check_key_expr("a//b", false), Err(KeyExprError::EmptyChunk));
        assert_eq!(
            check_key_expr("a/b?x", false),
            Err(KeyExprError::Reserved('?'))
        );
        assert_eq!(
            check_key_expr("a/b*", false),
            Err(KeyExprError::Reserved('*'))
        );
        assert_eq!(
            check_key_expr("a/$*", false),
            Err(KeyExprError::Reserved('$'))
        );
        assert_eq!(
            check_key_expr("a/**/**", false),
            Err(KeyExprError::NotCanonical)
        );
        assert_eq!(
            check_key_expr("a/**/*", false),
            Err(KeyExprError::NotCanonical)
        );
        assert_eq!(check_key_expr("a/*", true), Err(KeyExprError::Wildcard));
        assert!(check_key_expr("a/*/**", false).is_ok());
        assert!(check_key_expr("flotilla/run-1/alive/agent/12", true).is_ok());
    }

    fn arb_chunk() -> impl Strategy<Value = String> {
        prop_oneof!["[ab]", Just("*".to_owned()), Just("**".to_owned())]
    }

    fn arb_expr() -> impl Strategy<Value = String> {
        prop::collection::vec(arb_chunk(), 1..5).prop_map(|chunks| chunks.join("/"))
    }

    fn arb_concrete() -> impl Strategy<Value = String> {
        prop::collection::vec("[ab]", 1..6).prop_map(|chunks| chunks.join("/"))
    }

    proptest! {
        #[test]
        fn intersection_is_symmetric(a in arb_expr(), b in arb_expr()) {
            prop_assert_eq!(intersects(&a, &b), intersects(&b, &a));
        }

        #[test]
        fn a_concrete_key_intersects_itself_and_double_star(key in arb_concrete()) {
            prop_assert!(intersects(&key, &key));
            prop_assert!(intersects("**", &key));
        }

        /// Two expressions intersect iff some concrete key matches both; checked by brute force
        /// over all concrete keys of up to 8 chunks from the alphabet {a, b}.
        #[test]
        fn intersection_agrees_with_brute_force(a in arb_expr(), b in arb_expr()) {
            let mut witness = false;
            let mut keys = vec![String::new()];
            for _ in 0..8 {
                let mut next = Vec::new();
                for k in &keys {
                    for c in ["a", "b"] {
                        let key = if k.is_empty() { c.to_owned() } else { format!("{k}/{c}") };
                        if intersects(&a, &key) && intersects(&b, &key) {
                            witness = true;
                        }
                        next.push(key);
                    }
                }
                keys = next;
            }
            // Expressions of at most 4 chunks that intersect share a key with at most as many
            // chunks as their non-`**` chunks together (≤ 8), so this brute force is complete.
            prop_assert_eq!(intersects(&a, &b), witness, "{} vs {}", a, b);
        }

        /// The same verdict as Zenoh's own intersection, verbatim chunks included.
        #[test]
        fn intersection_agrees_with_zenoh(
            a in prop::collection::vec(arb_chunk_or_verbatim(), 1..6),
            b in prop::collection::vec(arb_chunk_or_verbatim(), 1..6),
        ) {
            let (a, b) = (a.join("/"), b.join("/"));
            prop_assume!(check_key_expr(&a, false).is_ok() && check_key_expr(&b, false).is_ok());
            let zenoh = |k: &str| zenoh::key_expr::OwnedKeyExpr::new(k).expect("a canonical key");
            prop_assert_eq!(intersects(&a, &b), zenoh(&a).intersects(&zenoh(&b)), "{} vs {}", a, b);
        }
    }

    fn arb_chunk_or_verbatim() -> impl Strategy<Value = String> {
        prop_oneof![arb_chunk(), Just("@v".to_owned()), Just("@w".to_owned())]
    }
}
